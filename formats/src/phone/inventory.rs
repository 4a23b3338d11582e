//! The canonical phone inventory (see `ARCHITECTURE.md`, formats::phone).
//!
//! Canonical phones are IPA strings in NFC, `g` (U+0067) for the voiced velar stop, with no
//! stress, length or other diacritics except the nasal tilde. Nasal vowels use the precomposed
//! letter where Unicode has one (`ĩ ẽ õ ũ`) and base + U+0303 otherwise (`ɐ̃ ɪ̃ ʊ̃`).

/// Consonants (including the affricates `tʃ dʒ` and the glides `w j`).
pub const CONSONANTS: &[&str] = &[
    "p", "b", "m", "f", "v", "t", "d", "n", "s", "z", "ʃ", "ʒ", "l", "ʎ", "ɲ", "k", "g", "ɾ", "x",
    "ɣ", "h", "ʁ", "χ", "r", "tʃ", "dʒ", "w", "j", "ŋ", "θ", "ð", "ɹ", "ʔ",
];
/// Nasal glides (offglides of nasal diphthongs written as consonants, e.g. X-SAMPA `w~`).
pub const NASAL_GLIDES: &[&str] = &["w\u{303}", "j\u{303}"];
/// Oral monophthongs.
pub const ORAL_VOWELS: &[&str] = &[
    "i", "e", "ɛ", "a", "ɔ", "o", "u", "ɪ", "ɐ", "ʊ", "ə", "æ", "ʌ", "ɑ", "ɒ", "ɚ", "ɝ", "y",
];
/// Nasal monophthongs (precomposed where Unicode has the letter, else base + U+0303).
pub const NASAL_VOWELS: &[&str] = &["ĩ", "ẽ", "ɐ\u{303}", "õ", "ũ", "ɪ\u{303}", "ʊ\u{303}"];
/// Diphthongs: a nucleus vowel followed by an offglide (`ɪ ʊ ə`, nasal `ɪ̃ ʊ̃`).
pub const DIPHTHONGS: &[&str] = &[
    "iʊ",
    "iə",
    "eɪ",
    "eʊ",
    "eə",
    "ɛɪ",
    "ɛʊ",
    "ɛə",
    "aɪ",
    "aʊ",
    "aə",
    "ɔɪ",
    "ɔʊ",
    "ɔə",
    "oɪ",
    "oʊ",
    "oə",
    "uɪ",
    "uə",
    "ɪʊ",
    "ɪə",
    "ɐɪ",
    "ɐʊ",
    "ɐə",
    "ʊɪ",
    "ʊə",
    "əɪ",
    "əʊ",
    "æɪ",
    "æʊ",
    "æə",
    "ʌɪ",
    "ʌʊ",
    "ʌə",
    "ɑɪ",
    "ɑʊ",
    "ɑə",
    "ɒɪ",
    "ɒʊ",
    "ɒə",
    "ĩʊ\u{303}",
    "ẽɪ\u{303}",
    "ẽʊ\u{303}",
    "ɐ\u{303}ɪ\u{303}",
    "ɐ\u{303}ʊ\u{303}",
    "õɪ\u{303}",
    "õʊ\u{303}",
    "ũɪ\u{303}",
];
/// Every single phone: the pause `_`, consonants, vowels, nasal glides (not the diphthongs).
pub const INVENTORY: &[&str] = &[
    "_",
    "p",
    "b",
    "m",
    "f",
    "v",
    "t",
    "d",
    "n",
    "s",
    "z",
    "ʃ",
    "ʒ",
    "l",
    "ʎ",
    "ɲ",
    "k",
    "g",
    "ɾ",
    "x",
    "ɣ",
    "h",
    "ʁ",
    "χ",
    "r",
    "tʃ",
    "dʒ",
    "w",
    "j",
    "ŋ",
    "θ",
    "ð",
    "ɹ",
    "ʔ",
    "i",
    "e",
    "ɛ",
    "a",
    "ɔ",
    "o",
    "u",
    "ɪ",
    "ɐ",
    "ʊ",
    "ə",
    "æ",
    "ʌ",
    "ɑ",
    "ɒ",
    "ɚ",
    "ɝ",
    "y",
    "ĩ",
    "ẽ",
    "ɐ\u{303}",
    "õ",
    "ũ",
    "ɪ\u{303}",
    "ʊ\u{303}",
    "w\u{303}",
    "j\u{303}",
];

/// The pause.
pub const PAUSE: &str = "_";

/// The static canonical string equal to `s` (a single phone or a diphthong), if `s` is one.
pub fn canonical(s: &str) -> Option<&'static str> {
    INVENTORY
        .iter()
        .chain(DIPHTHONGS.iter())
        .find(|p| **p == s)
        .copied()
}

/// Whether `p` is a canonical phone: in [`INVENTORY`] or one of the [`DIPHTHONGS`].
pub fn is_canonical(p: &str) -> bool {
    canonical(p).is_some()
}

/// Whether `p` is a vowel: a monophthong (oral or nasal) or a diphthong.
pub fn is_vowel(p: &str) -> bool {
    is_monophthong(p) || DIPHTHONGS.contains(&p)
}

/// Whether `p` is a monophthong (oral or nasal vowel, not a diphthong).
pub fn is_monophthong(p: &str) -> bool {
    ORAL_VOWELS.contains(&p) || NASAL_VOWELS.contains(&p)
}

/// Whether `p` is a diphthong of [`DIPHTHONGS`].
pub fn is_diphthong(p: &str) -> bool {
    DIPHTHONGS.contains(&p)
}

/// Whether `p` is a consonant (including the glides `w j` and nasal glides `w̃ j̃`).
pub fn is_consonant(p: &str) -> bool {
    CONSONANTS.contains(&p) || NASAL_GLIDES.contains(&p)
}

/// Whether `p` is the pause `_`.
pub fn is_pause(p: &str) -> bool {
    p == PAUSE
}

/// Whether `p` is nasal (a nasal vowel, nasal diphthong or nasal glide; not the nasal stops).
pub fn is_nasal(p: &str) -> bool {
    NASAL_VOWELS.contains(&p)
        || NASAL_GLIDES.contains(&p)
        || (DIPHTHONGS.contains(&p)
            && split_diphthong(p).is_some_and(|(a, _)| NASAL_VOWELS.contains(&a)))
}

/// Splits a diphthong into its nucleus and offglide, both vowels of the inventory
/// (`"ɐ̃ʊ̃"` -> `("ɐ̃", "ʊ̃")`); `None` for anything that is not one of [`DIPHTHONGS`].
pub fn split_diphthong(p: &str) -> Option<(&str, &str)> {
    if !DIPHTHONGS.contains(&p) {
        return None;
    }
    // The nucleus is the longest monophthong prefix whose rest is a monophthong too.
    (1..p.len()).rev().find_map(|i| {
        let (a, b) = (p.get(..i)?, p.get(i..)?);
        (is_monophthong(a) && is_monophthong(b)).then_some((a, b))
    })
}

/// Nasalises the last unit read, when it has a nasal form (a vowel or glide); a tilde on
/// anything else (or on nothing) is dropped. Shared by the IPA and X-SAMPA readers.
#[cfg(feature = "transcript")]
pub(crate) fn nasalise_last(units: &mut [&'static str]) {
    if let Some(last) = units.last_mut()
        && let Some(n) = nasal_of(last)
    {
        *last = n;
    }
}

/// The nasal counterpart of a vowel or glide (`a` -> `ɐ̃`, `ɛ` -> `ẽ`, `j` -> `j̃`); nasal ones
/// map to themselves; `None` for consonants and vowels without a nasal counterpart (`ɚ ɝ`).
/// Used by the alphabets (the `transcript` feature).
#[cfg(feature = "transcript")]
pub(crate) fn nasal_of(p: &str) -> Option<&'static str> {
    let n = match p {
        "i" | "y" | "ĩ" => "ĩ",
        "ɪ" | "ɪ\u{303}" => "ɪ\u{303}",
        "e" | "ɛ" | "ẽ" => "ẽ",
        "a" | "ɐ" | "ɑ" | "æ" | "ʌ" | "ə" | "ɐ\u{303}" => "ɐ\u{303}",
        "o" | "ɔ" | "ɒ" | "õ" => "õ",
        "u" | "ũ" => "ũ",
        "ʊ" | "ʊ\u{303}" => "ʊ\u{303}",
        "j" | "j\u{303}" => "j\u{303}",
        "w" | "w\u{303}" => "w\u{303}",
        _ => {
            let (a, b) = split_diphthong(p)?;
            let (na, nb) = (nasal_of(a)?, nasal_of(b)?);
            return DIPHTHONGS
                .iter()
                .find(|d| d.strip_prefix(na) == Some(nb))
                .copied();
        }
    };
    Some(n)
}
