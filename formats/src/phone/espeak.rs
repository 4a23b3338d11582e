//! espeak-ng phoneme mnemonics (Brazilian Portuguese voice `pt-br`) onto the canonical inventory.
//!
//! The table covers every phoneme of espeak-ng 1.51's `pt` phoneme table and the `base2`,
//! `base1` and `consonants` tables it inherits (read from `espeak-ng-data/phontab` and checked
//! with `espeak-ng -v pt-br --ipa "[[...]]"`). Where espeak's own IPA is wrong for Brazilian
//! Portuguese we follow the language:
//!
//! * `&` is `ɐ` (espeak prints æ), `y` is the reduced `ɪ` (espeak prints y), `&/` is `a`;
//! * `R` is the `r` of consonant clusters (`pR'atU` prato, `bRaz'iU` Brasil), a tap in Brazilian
//!   Portuguese: `ɾ` (espeak prints r); `*` and `**` are `ɾ`; `x` is the strong r `x`; `r` (coda
//!   r, `m'ar`) is `r`; `r"` `Q"` are `ʁ`, `h` is `h`;
//! * `N` after a vowel is espeak's nasal coda (`s'iN` sim, `b'eIN` bem). It is mapped to `ŋ`, as
//!   espeak's IPA does, so it keeps its own time slot; it is not folded into the vowel because
//!   the phone mapper keeps the synthesizer's timing as it is. A language table should treat `ŋ`
//!   after a vowel as that vowel's nasal coda (no visible closure);
//! * `;` is espeak's short linking glide (IPA `ʲ`, between vowels as in `'i;a`): `j`;
//! * diphthongs are one label and one phone (`aI` aɪ, `eU` eʊ, `&U~` ɐ̃ʊ̃, `oI~` õɪ̃);
//!   a trailing `~` nasalises the whole label's vowels;
//! * `s#` is `z` (espeak's IPA), `ts` `dz` give two phones, `tS` `dZ` (and `tS;` `dZ;`) one;
//! * labels starting with `_` (`_` `_:` `_!` `_|` ...) and `||` are pauses; stress marks `' , %`
//!   and length `:` are dropped.

fn symbol(s: &str) -> Option<&'static [&'static str]> {
    Some(match s {
        // three characters
        "dZ;" => &["dʒ"],
        "tS;" => &["tʃ"],
        "l/2" | "l/3" => &["l"],
        // two characters
        "tS" => &["tʃ"],
        "dZ" => &["dʒ"],
        "ts" => &["t", "s"],
        "dz" => &["d", "z"],
        "n^" => &["ɲ"],
        "l^" => &["ʎ"],
        "n." => &["n"],
        "l." | "l/" | "L/" | "l#" | "l-" => &["l"],
        "m-" => &["m"],
        "n-" => &["n"],
        "N-" => &["ŋ"],
        "r-" | "r." => &["ɹ"],
        "r/" | "R2" | "R3" => &["r"],
        "r\"" | "Q\"" => &["ʁ"],
        "**" => &["ɾ"],
        "s#" => &["z"],
        "v#" => &["v"],
        "d[" => &["d"],
        "t[" => &["t"],
        "J^" => &["j"],
        "Q^" => &["ɣ"],
        "z;" | "Z;" | "z." => &["ʒ"],
        "s;" | "S;" | "s." => &["ʃ"],
        "@-" => &["ə"],
        "&/" | "a/" => &["a"],
        "i/" => &["j"],
        "w2" => &["w"],
        "k#" | "k-" | "kh" => &["k"],
        "p-" | "ph" => &["p"],
        "t-" | "c2" => &["t"],
        "s2" => &["s"],
        // one character: the IPA letters they are (see `super::ipa`)
        "a" | "e" | "i" | "o" | "u" | "p" | "b" | "t" | "d" | "k" | "c" | "q" | "g" | "f" | "v"
        | "s" | "z" | "x" | "h" | "m" | "n" | "l" | "r" | "j" | "w" => {
            return super::ipa::letter_of(s);
        }
        // one character: vowels
        "&" => &["ɐ"],
        "A" => &["ɑ"],
        "E" => &["ɛ"],
        "I" => &["ɪ"],
        "y" => &["ɪ"],
        "Y" => &["o"],
        "O" => &["ɔ"],
        "U" => &["ʊ"],
        "@" => &["ə"],
        // one character: consonants
        "B" => &["b"],
        "J" => &["g"],
        "T" => &["θ"],
        "D" => &["ð"],
        "S" => &["ʃ"],
        "Z" => &["ʒ"],
        "C" => &["j"],
        "X" => &["χ"],
        "Q" => &["ɣ"],
        "N" => &["ŋ"],
        "L" => &["l"],
        "R" => &["ɾ"],
        "*" => &["ɾ"],
        ";" => &["j"],
        "?" => &["ʔ"],
        _ => return None,
    })
}

/// Parses an espeak-ng mnemonic label; `Err(char index)` at the first symbol not understood.
pub(crate) fn parse(label: &str) -> Result<alloc::vec::Vec<&'static str>, usize> {
    let mut nasal = false;
    let mut out = super::alphabet::read_ascii_symbols(label, symbol, |b, i, _| {
        Ok(match b[i] {
            b'~' => {
                nasal = true;
                1
            }
            b'\'' | b',' | b'%' | b'=' | b':' | b' ' | b'\t' => 1,
            _ => 0,
        })
    })?;
    if nasal {
        // espeak writes the tilde once, after the label's vowels (`&U~`, `oI~`, `&~`).
        for u in out.iter_mut() {
            if super::inventory::is_monophthong(u)
                && let Some(n) = super::inventory::nasal_of(u)
            {
                *u = n;
            }
        }
    }
    Ok(out)
}
