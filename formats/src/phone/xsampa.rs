//! X-SAMPA labels (with the conventions of Brazilian Portuguese transcriptions) onto the
//! canonical inventory.
//!
//! Symbols are read longest first (`r\`` before `r\` before `r`). Brazilian Portuguese:
//! `6` ɐ, `E` ɛ, `O` ɔ, `S` ʃ, `Z` ʒ, `J` ɲ, `L` ʎ, `4` ɾ (tap), `r` r, `R` ʁ, `x` x, `X` χ,
//! `h` h (the strong-r family), `tS` `dZ` affricates, `~` (or `_~`) nasalises the symbol before it
//! (`6~` ɐ̃, `e~` ẽ, `a~` ɐ̃, `w~` w̃, `j~` j̃), so `6~w~` is the diphthong `ɐ̃ʊ̃`. The rest of
//! X-SAMPA maps like the IPA letter it stands for (see [`super::ipa`]): `@` ə, `{` æ, `V` ʌ,
//! `A` ɑ, `Q` ɒ, `I` ɪ, `U` ʊ, `@\`` ɚ, `3\`` ɝ, `T` θ, `D` ð, `r\` ɹ, `N` ŋ, `G` ɣ, `?` ʔ, ...
//! Stress (`"` `%` `'`), length (`:` `:\`), syllabic `=`, boundaries (`.` `-` `|`) and `_x`
//! diacritics other than `_~` are dropped.

fn symbol(s: &str) -> Option<&'static [&'static str]> {
    Some(match s {
        // three characters
        "r\\`" => &["ɹ"],
        // two characters
        "tS" => &["tʃ"],
        "dZ" => &["dʒ"],
        "ts" => &["t", "s"],
        "dz" => &["d", "z"],
        "t`" => &["t"],
        "d`" => &["d"],
        "n`" => &["n"],
        "s`" => &["ʃ"],
        "z`" => &["ʒ"],
        "r`" => &["ɾ"],
        "l`" => &["l"],
        "@`" => &["ɚ"],
        "3`" => &["ɝ"],
        "r\\" => &["ɹ"],
        "R\\" => &["ʁ"],
        "J\\" => &["g"],
        "G\\" => &["g"],
        "N\\" => &["ŋ"],
        "B\\" => &["b"],
        "p\\" => &["p"],
        "j\\" => &["j"],
        "X\\" => &["h"],
        "?\\" => &["h"],
        "h\\" => &["h"],
        "K\\" => &["l"],
        "v\\" => &["v"],
        "M\\" => &["ɣ"],
        "L\\" => &["l"],
        "s\\" => &["ʃ"],
        "z\\" => &["ʒ"],
        "x\\" => &["ʃ"],
        "l\\" => &["ɾ"],
        "@\\" => &["ə"],
        "3\\" => &["ɔ"],
        "I\\" => &["ɪ"],
        "U\\" => &["ʊ"],
        // one character: the IPA letters they are (see `super::ipa`)
        "i" | "y" | "u" | "e" | "o" | "a" | "p" | "b" | "t" | "d" | "c" | "k" | "g" | "q" | "m"
        | "n" | "r" | "f" | "v" | "s" | "z" | "x" | "h" | "j" | "l" | "w" => {
            return super::ipa::letter_of(s);
        }
        // one character: vowels
        "1" => &["i"],
        "}" => &["u"],
        "M" => &["u"],
        "I" => &["ɪ"],
        "Y" => &["y"],
        "U" => &["ʊ"],
        "2" => &["o"],
        "8" => &["o"],
        "7" => &["o"],
        "E" => &["ɛ"],
        "9" => &["ɔ"],
        "3" => &["ə"],
        "V" => &["ʌ"],
        "O" => &["ɔ"],
        "{" => &["æ"],
        "6" => &["ɐ"],
        "&" => &["ɒ"],
        "A" => &["ɑ"],
        "Q" => &["ɒ"],
        "@" => &["ə"],
        // one character: consonants
        "?" => &["ʔ"],
        "F" => &["m"],
        "J" => &["ɲ"],
        "N" => &["ŋ"],
        "4" => &["ɾ"],
        "B" => &["b"],
        "P" => &["v"],
        "T" => &["θ"],
        "D" => &["ð"],
        "S" => &["ʃ"],
        "Z" => &["ʒ"],
        "C" => &["j"],
        "G" => &["ɣ"],
        "X" => &["χ"],
        "R" => &["ʁ"],
        "K" => &["l"],
        "L" => &["ʎ"],
        "5" => &["l"],
        "W" => &["w"],
        "H" => &["w"],
        _ => return None,
    })
}

/// Parses an X-SAMPA label; `Err(char index)` at the first symbol not understood.
pub(crate) fn parse(label: &str) -> Result<alloc::vec::Vec<&'static str>, usize> {
    super::alphabet::read_ascii_symbols(label, symbol, |b, i, out| {
        Ok(match b[i] {
            b'~' => {
                super::inventory::nasalise_last(out);
                1
            }
            b'"' | b'%' | b'\'' | b'=' | b'.' | b'-' | b'|' | b' ' | b'\t' => 1,
            b':' if b.get(i + 1) == Some(&b'\\') => 2,
            b':' => 1,
            // Diacritic `_x` (or `_?\`); `_~` nasalises.
            b'_' => match b.get(i + 1) {
                Some(b'~') => {
                    super::inventory::nasalise_last(out);
                    2
                }
                Some(b'?') if b.get(i + 2) == Some(&b'\\') => 3,
                Some(_) => 2,
                None => return Err(i),
            },
            _ => 0,
        })
    })
}
