//! espeak-ng's phoneme mnemonics onto the canonical phones (IPA, `formats::phone`).
//!
//! The Brazilian Portuguese voice's mnemonics are read by the espeak alphabet of
//! `visema_formats::phone` (its module docs give the choices). The English voices reuse many of
//! the same names with other sounds (`a` is æ in English, a in Portuguese) and add their own
//! (`3:` ɝ, `@2` ə, `A@` ɑɹ ...), so [`EnglishUs`](Dialect::EnglishUs) looks in its own table
//! first and falls back to the shared reader. Where espeak-ng 1.51's IPA output is not the sound
//! the English voice makes, the sound wins: `r` is ɹ (the English `r` phoneme is an
//! approximant), `t#` is the flap ɾ, `w#` (ʍ) is w, nasalised loan vowels lose the tilde the
//! inventory has no letter for (`A~` ɑ, `O~` ɔ).
//!
//! Every phoneme of espeak-ng 1.51's `pt` table (with `base2` and `base1`) and `en-us` table
//! (with `en` and `base1`) maps; `tests` checks the lists read from the installed `phontab`, and
//! the feature tests check what real synthesis of varied text emits.

use visema_formats::phone::{self, Alphabet};

/// Whose mnemonics these are.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Dialect {
    /// `pt`, `pt-br` and other voices whose names the Portuguese reading fits.
    Portuguese,
    /// `en-us` and the other English voices.
    EnglishUs,
}

impl Dialect {
    /// The dialect of an espeak voice name (`en`, `en-us`, `en-gb-x-rp` are English).
    pub fn of_voice(voice: &str) -> Dialect {
        let v = voice.to_ascii_lowercase();
        if v == "en" || v.starts_with("en-") || v.starts_with("en_") {
            Dialect::EnglishUs
        } else {
            Dialect::Portuguese
        }
    }
}

/// English-voice mnemonics whose sound differs from the Portuguese reading, or that it lacks.
fn english(m: &str) -> Option<&'static [&'static str]> {
    Some(match m {
        "a" | "a2" | "aa" | "a#2" => &["æ"],
        "a#" | "@" | "@2" | "@-" | "@#" => &["ə"],
        "@5" => &["ʊ"],
        "@L" => &["ə", "l"],
        "3" | "IR" => &["ɚ"],
        "3:" => &["ɝ"],
        "I" | "I2" | "I#" | "I2#" => &["ɪ"],
        "i" | "i:" => &["i"],
        "E" | "E#" | "E2" | "e#" => &["ɛ"],
        "e" | "e:" => &["e"],
        "0" | "0#" | "A:" | "A#" | "A" | "A~" => &["ɑ"],
        "02" | "V" => &["ʌ"],
        "VR" => &["ʌ", "ɹ"],
        "O" | "O2" | "O:" | "O~" => &["ɔ"],
        "o" | "o:" => &["o"],
        "oU" | "oU#" => &["oʊ"],
        "u" | "u:" => &["u"],
        "U" => &["ʊ"],
        "aU" => &["aʊ"],
        "aI" => &["aɪ"],
        "eI" => &["eɪ"],
        "OI" => &["ɔɪ"],
        "A@" => &["ɑ", "ɹ"],
        "O@" => &["ɔ", "ɹ"],
        "o@" => &["o", "ɹ"],
        "e@" => &["ɛ", "ɹ"],
        "i@" => &["iə"],
        "i@3" => &["ɪ", "ɹ"],
        "U@" => &["ʊ", "ɹ"],
        "aI@" => &["aɪ", "ə"],
        "aI3" => &["aɪ", "ɚ"],
        "aU@" => &["aʊ", "ɚ"],
        "r" | "r-" => &["ɹ"],
        "t#" => &["ɾ"],
        "t2" => &["t"],
        "d#" => &["d"],
        "z#" | "z/2" => &["z"],
        "w#" => &["w"],
        "l" | "L" | "l-" => &["l"],
        "n-" => &["n"],
        "m-" => &["m"],
        "N-" => &["ŋ"],
        _ => return None,
    })
}

/// Control entries of espeak's base table that are never sounds (its phoneme events never carry
/// them as sounds): pause-like markers.
fn is_marker(m: &str) -> bool {
    m.is_empty() || m.starts_with('_') || matches!(m, "||" | "1" | "#X1")
}

/// The canonical phones of one espeak mnemonic (`["_"]` for a pause), or `None` when it is not
/// known: the caller reports it (it is never silently dropped).
pub fn canonical(mnemonic: &str, dialect: Dialect) -> Option<Vec<&'static str>> {
    let m = mnemonic.trim();
    // `t#` is a pause-class entry of espeak's base table, a sound (the flap) only in English.
    if is_marker(m) || (dialect == Dialect::Portuguese && m == "t#") {
        return Some(vec![phone::PAUSE]);
    }
    if dialect == Dialect::EnglishUs
        && let Some(p) = english(m)
    {
        return Some(p.to_vec());
    }
    phone::map(m, Alphabet::Espeak).ok()
}

/// The mnemonics among `names` that have no mapping, sorted, each once.
pub fn unknown<'a>(names: impl IntoIterator<Item = &'a str>, dialect: Dialect) -> Vec<String> {
    let mut u: Vec<String> = names
        .into_iter()
        .filter(|m| canonical(m, dialect).is_none())
        .map(str::to_string)
        .collect();
    u.sort();
    u.dedup();
    u
}

/// The IPA label of a mnemonic (its canonical phones joined), what the TextGrid's phones tier
/// shows; empty for a pause.
pub fn ipa_label(mnemonic: &str, dialect: Dialect) -> Option<String> {
    let p = canonical(mnemonic, dialect)?;
    Some(if p == [phone::PAUSE] {
        String::new()
    } else {
        p.concat()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The sound phonemes of espeak-ng 1.51's tables, read from its `phontab` (the `pt` table
    /// with `base2`, `base1`; `en-us` with `en`, `base1`), stress marks and virtual phonemes left
    /// out. Both tables start with the same phonemes in the same order (`BASE1`, inherited from
    /// `base1`); `PT_OWN` and `EN_US_OWN` are what follows in each.
    const BASE1: &[&str] = &[
        "_", "_:", "_!", "@", "@-", "||", "*", "1", "#X1", "?", "_^_", "_X1", "_|", "_::", "t#",
        "_;_", "r", "a", "e", "i", ";", "o", "u", "m-", "n-", "N-", "r-", "l-", "r/", "t", "p",
        "k", "n", "R", "R2", "R3", "r\"", "l", "l/", "j", "w", "l/2", "l/3", "l^", "l.", "L/", "L",
        "h", "m", "n.", "n^", "N", "**", "r.", "b", "d", "d[", "t[", "dZ", "tS", "dZ;", "tS;", "J",
        "c", "g", "B", "f", "v", "v#", "D", "T", "z", "s", "Z", "S", "z.", "s.", "z;", "s;", "Z;",
        "S;", "J^", "C", "Q", "x", "Q^", "Q\"", "q", "l#", "X",
    ];
    const PT_OWN: &[&str] = &[
        "a/", "E", "O", "U", "y", "Y", "aU", "eU", "iU", "aI", "eI", "EI", "oI", "uI", "w2", "ts",
        "I", "e~", "i~", "o~", "u~", "&~", "&U~", "oI~", "&", "&/", "A", "i/", "OI", "EU", "s#",
    ];
    const EN_US_OWN: &[&str] = &[
        "t2", "d#", "z#", "3", "z/2", "I2", "w#", "@2", "@5", "U", "@L", "a#", "a2", "aa", "A:",
        "E", "E#", "E2", "I", "I#", "I2#", "0", "0#", "02", "O2", "V", "A@", "A#", "3:", "i:",
        "O:", "O", "O@", "o@", "u:", "aU", "oU", "oU#", "aI", "eI", "OI", "e@", "i@", "i@3", "U@",
        "aI@", "aI3", "aU@", "IR", "VR", "o:", "A~", "O~", "e:", "e#", "a#2", "@#",
    ];

    #[test]
    fn every_phoneme_of_both_tables_maps() {
        for (own, d) in [
            (PT_OWN, Dialect::Portuguese),
            (EN_US_OWN, Dialect::EnglishUs),
        ] {
            let table: Vec<&str> = BASE1.iter().chain(own).copied().collect();
            let missing: Vec<&str> = table
                .iter()
                .copied()
                .filter(|m| canonical(m, d).is_none())
                .collect();
            assert!(missing.is_empty(), "{d:?}: unmapped {missing:?}");
            for m in &table {
                for p in canonical(m, d).unwrap_or_default() {
                    assert!(phone::is_canonical(p), "{d:?} {m} -> {p} is not canonical");
                }
            }
        }
    }

    #[test]
    fn voice_specific_readings() {
        assert_eq!(canonical("a", Dialect::EnglishUs).unwrap(), ["æ"]);
        assert_eq!(canonical("a", Dialect::Portuguese).unwrap(), ["a"]);
        assert_eq!(canonical("&U~", Dialect::Portuguese).unwrap(), ["ɐ̃ʊ̃"]);
        assert_eq!(canonical("3:", Dialect::EnglishUs).unwrap(), ["ɝ"]);
        assert_eq!(canonical("_:", Dialect::EnglishUs).unwrap(), ["_"]);
        assert_eq!(ipa_label("tS", Dialect::Portuguese).unwrap(), "tʃ");
        assert_eq!(ipa_label("_", Dialect::Portuguese).unwrap(), "");
        assert!(canonical("9", Dialect::Portuguese).is_none());
        assert!(canonical("ʘ", Dialect::EnglishUs).is_none());
        assert_eq!(Dialect::of_voice("en-us"), Dialect::EnglishUs);
        assert_eq!(Dialect::of_voice("pt-br"), Dialect::Portuguese);
    }
}
