//! ARPAbet (CMU dictionary, TIMIT, HTS/Festival label sets) onto the canonical inventory.
//!
//! Case-insensitive; a label may hold several symbols separated by white space. A trailing
//! stress digit `0`/`1`/`2` is dropped, except that it chooses the reduced vowel for `AH0` (ə,
//! else ʌ) and `ER0` (ɚ, else ɝ). Diphthongs are one phone: `AY` aɪ, `AW` aʊ, `EY` eɪ, `OW` oʊ,
//! `OY` ɔɪ. Pauses: `sil`, `sp`, `spn`, `pau`, `h#`, `epi`.

fn symbol(s: &str, stress: Option<u8>) -> Option<&'static [&'static str]> {
    Some(match s {
        "AA" => &["ɑ"],
        "AE" => &["æ"],
        "AH" if stress == Some(0) => &["ə"],
        "AH" => &["ʌ"],
        "AO" => &["ɔ"],
        "AW" => &["aʊ"],
        "AX" => &["ə"],
        "AXR" => &["ɚ"],
        "AY" => &["aɪ"],
        "EH" => &["ɛ"],
        "ER" if stress == Some(0) => &["ɚ"],
        "ER" => &["ɝ"],
        "EY" => &["eɪ"],
        "IH" | "IX" => &["ɪ"],
        "IY" => &["i"],
        "OW" => &["oʊ"],
        "OY" => &["ɔɪ"],
        "UH" => &["ʊ"],
        "UW" | "UX" => &["u"],
        "B" => &["b"],
        "CH" => &["tʃ"],
        "D" => &["d"],
        "DH" => &["ð"],
        "DX" => &["ɾ"],
        "EL" => &["l"],
        "EM" => &["m"],
        "EN" | "NX" => &["n"],
        "ENG" | "NG" => &["ŋ"],
        "F" => &["f"],
        "G" => &["g"],
        "HH" | "H" | "HV" => &["h"],
        "JH" => &["dʒ"],
        "K" => &["k"],
        "L" => &["l"],
        "M" => &["m"],
        "N" => &["n"],
        "P" => &["p"],
        "Q" => &["ʔ"],
        "R" => &["ɹ"],
        "S" => &["s"],
        "SH" => &["ʃ"],
        "T" => &["t"],
        "TH" => &["θ"],
        "V" => &["v"],
        "W" | "WH" => &["w"],
        "Y" => &["j"],
        "Z" => &["z"],
        "ZH" => &["ʒ"],
        "SIL" | "SP" | "SPN" | "PAU" | "H#" | "EPI" => &["_"],
        _ => return None,
    })
}

/// Whether `s` (upper case, no digit) is an ARPAbet symbol.
pub(crate) fn is_symbol(s: &str) -> bool {
    symbol(s, None).is_some()
}

/// Parses an ARPAbet label; `Err(char index)` at the first symbol not understood.
pub(crate) fn parse(label: &str) -> Result<alloc::vec::Vec<&'static str>, usize> {
    let mut out = alloc::vec::Vec::new();
    let base = label.as_ptr() as usize;
    for word in label.split_whitespace() {
        let at = word.as_ptr() as usize - base;
        let err = || label.get(..at).map_or(0, |p| p.chars().count());
        if !word.is_ascii() || word.len() > 8 {
            return Err(err());
        }
        let up = word.to_ascii_uppercase();
        let (sym, stress) = match up.as_bytes().last() {
            Some(d @ b'0'..=b'2') if up.len() > 1 => {
                (up.get(..up.len() - 1).unwrap_or(""), Some(d - b'0'))
            }
            _ => (up.as_str(), None),
        };
        out.extend_from_slice(symbol(sym, stress).ok_or_else(err)?);
    }
    Ok(out)
}
