//! IPA labels onto the canonical inventory.
//!
//! Normalisation: stress `ˈ ˌ '`, length `ː ˑ :`, syllable and linking marks `. ‿ | ‖`, tie
//! bars, tone letters and every combining diacritic except the nasal tilde are dropped
//! (syllabic `n̩` -> `n`, non-syllabic `i̯` -> `i`, dental `t̪` -> `t`, voiceless `ʁ̥` -> `ʁ`);
//! modifier letters (`ʰ ʲ ʷ ˠ ˤ`) are dropped (`tʲ` -> `t`), except the rhotic hook after a
//! schwa (`ə˞` -> `ɚ`). The tilde (combining U+0303 or precomposed `ã ẽ ĩ õ ũ ỹ`) nasalises the
//! vowel or glide before it; `ã` is `ɐ̃`. `ɡ` (U+0261) is `g`. Letters outside the inventory map
//! to the nearest member by place of articulation and lip shape, the features a viseme shows:
//!
//! | in | out | in | out | in | out |
//! |---|---|---|---|---|---|
//! | ɫ ɬ ɮ ɭ ʟ | l | ɽ ɺ | ɾ | ɻ | ɹ |
//! | ʀ | ʁ | ɦ ħ ʕ ʜ | h | ʡ | ʔ |
//! | c q | k | ɟ ɢ ʄ ɠ | g | ɴ | ŋ |
//! | ɳ | n | ɱ | m | ʋ | v |
//! | β ʙ ɓ | b | ɸ | p | ɗ | d |
//! | ç ʝ | j | ɕ ʂ ɧ | ʃ | ʑ ʐ | ʒ |
//! | ɥ ʍ | w | ɰ | ɣ | ɨ ɩ ᵻ | i, ɪ |
//! | ʉ ɯ ᵿ ɷ | u, ʊ | ɤ ø ɵ | o | œ ɞ | ɔ |
//! | ɶ | ɒ | ɘ ɜ | ə | ʏ | y |
//! | ʧ ʨ | tʃ | ʤ ʥ | dʒ | ʦ ʣ | t s, d z |
//! | ñ | ɲ | á à â ä å | a | (likewise é í ó ú) | e i o u |
//!
//! English IPA as written by the Montreal Forced Aligner (`aj aw ej ow ɔj`, `tʲ`, `ɫ`, `ɚ`) maps
//! as it should: `aj` is the diphthong `aɪ`.

/// One input character as canonical units (most give one; `ʦ` gives two).
fn letter(c: char) -> Option<&'static [&'static str]> {
    Some(match c {
        'p' => &["p"],
        'b' | 'β' | 'ʙ' | 'ɓ' => &["b"],
        'm' | 'ɱ' => &["m"],
        'f' => &["f"],
        'ɸ' => &["p"],
        'v' | 'ʋ' => &["v"],
        't' => &["t"],
        'd' | 'ɗ' => &["d"],
        'n' | 'ɳ' => &["n"],
        's' => &["s"],
        'z' => &["z"],
        'ʃ' | 'ɕ' | 'ʂ' | 'ɧ' => &["ʃ"],
        'ʒ' | 'ʑ' | 'ʐ' => &["ʒ"],
        'l' | 'ɫ' | 'ɬ' | 'ɮ' | 'ɭ' | 'ʟ' => &["l"],
        'ʎ' => &["ʎ"],
        'ɲ' | 'ñ' => &["ɲ"],
        'k' | 'c' | 'q' => &["k"],
        'g' | 'ɡ' | 'ɟ' | 'ɢ' | 'ʄ' | 'ɠ' | 'ʛ' => &["g"],
        'ɾ' | 'ɽ' | 'ɺ' => &["ɾ"],
        'x' => &["x"],
        'ɣ' | 'ɰ' => &["ɣ"],
        'h' | 'ɦ' | 'ħ' | 'ʕ' | 'ʜ' | 'ʢ' => &["h"],
        'ʁ' | 'ʀ' => &["ʁ"],
        'χ' => &["χ"],
        'r' => &["r"],
        'w' | 'ɥ' | 'ʍ' => &["w"],
        'j' | 'ç' | 'ʝ' => &["j"],
        'ŋ' | 'ɴ' => &["ŋ"],
        'θ' => &["θ"],
        'ð' => &["ð"],
        'ɹ' | 'ɻ' => &["ɹ"],
        'ʔ' | 'ʡ' => &["ʔ"],
        'ʧ' | 'ʨ' => &["tʃ"],
        'ʤ' | 'ʥ' => &["dʒ"],
        'ʦ' => &["t", "s"],
        'ʣ' => &["d", "z"],
        'i' | 'ɨ' | 'í' | 'ì' | 'î' | 'ï' => &["i"],
        'ɪ' | 'ɩ' | 'ᵻ' => &["ɪ"],
        'e' | 'é' | 'è' | 'ê' | 'ë' => &["e"],
        'ɛ' => &["ɛ"],
        'a' | 'á' | 'à' | 'â' | 'ä' | 'å' => &["a"],
        'ɔ' | 'œ' | 'ɞ' => &["ɔ"],
        'o' | 'ɤ' | 'ø' | 'ɵ' | 'ó' | 'ò' | 'ô' | 'ö' => &["o"],
        'u' | 'ʉ' | 'ɯ' | 'ú' | 'ù' | 'û' | 'ü' => &["u"],
        'ʊ' | 'ᵿ' | 'ɷ' => &["ʊ"],
        'ɐ' => &["ɐ"],
        'ə' | 'ɘ' | 'ɜ' => &["ə"],
        'æ' => &["æ"],
        'ʌ' => &["ʌ"],
        'ɑ' => &["ɑ"],
        'ɒ' | 'ɶ' => &["ɒ"],
        'ɚ' => &["ɚ"],
        'ɝ' => &["ɝ"],
        'y' | 'ʏ' | 'ý' | 'ÿ' => &["y"],
        // Precomposed nasal vowels.
        'ã' => &["ɐ\u{303}"],
        'ẽ' => &["ẽ"],
        'ĩ' => &["ĩ"],
        'õ' => &["õ"],
        'ũ' => &["ũ"],
        'ỹ' => &["ĩ"],
        _ => return None,
    })
}

/// The IPA letter `s` (one character) as canonical units: what a symbol of an ASCII alphabet
/// (X-SAMPA, espeak) means when it is written as the IPA letter it stands for.
pub(super) fn letter_of(s: &str) -> Option<&'static [&'static str]> {
    let mut cs = s.chars();
    match (cs.next(), cs.next()) {
        (Some(c), None) => letter(c),
        _ => None,
    }
}

/// Marks that carry nothing a viseme needs.
fn ignored(c: char) -> bool {
    matches!(
        c,
        'ˈ' | 'ˌ' | '\'' | '’' | 'ˑ' | 'ː' | ':' | '.' | '‿' | '|' | '‖' | '-' | '͜' | '͡'
    ) || c.is_whitespace()
        // Combining diacritics (the nasal tilde is handled before this is asked).
        || ('\u{0300}'..='\u{036F}').contains(&c)
        || ('\u{1AB0}'..='\u{1AFF}').contains(&c)
        || ('\u{1DC0}'..='\u{1DFF}').contains(&c)
        || ('\u{20D0}'..='\u{20FF}').contains(&c)
        // Spacing modifier letters (ʰ ʲ ʷ ˠ ˤ, tone letters) and superscripts (ᵊ ⁿ).
        || ('\u{02B0}'..='\u{02FF}').contains(&c)
        || ('\u{1D2C}'..='\u{1D6A}').contains(&c)
        || ('\u{2070}'..='\u{209F}').contains(&c)
}

/// Parses an IPA label into canonical units; `Err(char index)` at the first character that is
/// not understood.
pub(crate) fn parse(label: &str) -> Result<alloc::vec::Vec<&'static str>, usize> {
    let mut out: alloc::vec::Vec<&'static str> = alloc::vec::Vec::new();
    for (i, c) in label.chars().enumerate() {
        if c == '\u{303}' {
            // Nasal tilde: nasalise the vowel or glide before it; on a consonant it is dropped.
            super::inventory::nasalise_last(&mut out);
            continue;
        }
        if c == '\u{2DE}' {
            // Rhotic hook: ə˞ is ɚ.
            if let Some(last) = out.last_mut()
                && *last == "ə"
            {
                *last = "ɚ";
            }
            continue;
        }
        if let Some(us) = letter(c) {
            out.extend_from_slice(us);
        } else if !ignored(c) {
            return Err(i);
        }
    }
    Ok(out)
}
