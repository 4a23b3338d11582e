//! Shared last step of every alphabet: a label's canonical units become the phones of the label.
//!
//! * `t ʃ` and `d ʒ` next to each other are the affricates `tʃ dʒ` (one phone);
//! * a vowel followed by an offglide in the same label is one diphthong: the offglide is a close
//!   vowel or glide (`i ɪ j` -> `ɪ`, `u ʊ w` -> `ʊ`) or `ə`; a glide counts only when no vowel
//!   follows it (`aj` is a diphthong, `aja` is `a j a`). If either part is nasal, both are
//!   (`ẽ` + `j̃` -> `ẽɪ̃`). A nucleus and offglide of the same quality (`iɪ`, `uʊ`) collapse into
//!   the nucleus;
//! * two identical monophthongs in a row collapse into one (`aa` -> `a`, length written twice);
//! * pauses inside a label with other phones are dropped; a label of only pauses is `_`.

use super::inventory::{DIPHTHONGS, NASAL_GLIDES, PAUSE, is_monophthong, nasal_of};
use alloc::string::String;
use alloc::vec::Vec;

/// (oral offglide, nasal?, glide?) for a unit that can close a diphthong.
fn offglide(g: &str) -> Option<(&'static str, bool, bool)> {
    Some(match g {
        "ɪ" | "i" => ("ɪ", false, false),
        "ʊ" | "u" => ("ʊ", false, false),
        "ə" => ("ə", false, false),
        "j" => ("ɪ", false, true),
        "w" => ("ʊ", false, true),
        "ĩ" | "ɪ\u{303}" => ("ɪ", true, false),
        "ũ" | "ʊ\u{303}" => ("ʊ", true, false),
        "j\u{303}" => ("ɪ", true, true),
        "w\u{303}" => ("ʊ", true, true),
        _ => return None,
    })
}

fn is_nasal_unit(p: &str) -> bool {
    super::inventory::NASAL_VOWELS.contains(&p) || NASAL_GLIDES.contains(&p)
}

/// The diphthong (or collapsed monophthong) of nucleus `v` and offglide `g`, if they make one.
fn merge(v: &'static str, g: &str) -> Option<&'static str> {
    if !is_monophthong(v) {
        return None;
    }
    let (off, g_nasal, _) = offglide(g)?;
    let nasal = g_nasal || is_nasal_unit(v);
    let (nucleus, off) = if nasal {
        (nasal_of(v)?, nasal_of(off)?)
    } else {
        (v, off)
    };
    const COLLAPSE: [(&str, &str); 9] = [
        ("i", "ɪ"),
        ("ɪ", "ɪ"),
        ("u", "ʊ"),
        ("ʊ", "ʊ"),
        ("ə", "ə"),
        ("ĩ", "ɪ\u{303}"),
        ("ɪ\u{303}", "ɪ\u{303}"),
        ("ũ", "ʊ\u{303}"),
        ("ʊ\u{303}", "ʊ\u{303}"),
    ];
    if COLLAPSE.contains(&(nucleus, off)) {
        return Some(nucleus);
    }
    let mut s = String::with_capacity(nucleus.len() + off.len());
    s.push_str(nucleus);
    s.push_str(off);
    DIPHTHONGS.iter().find(|d| **d == s).copied()
}

/// Turns the canonical units of one label into its phones (see the module docs).
pub(crate) fn finish(units: &[&'static str]) -> Vec<&'static str> {
    let real: Vec<&'static str> = units.iter().copied().filter(|u| *u != PAUSE).collect();
    if real.is_empty() {
        return if units.is_empty() {
            Vec::new()
        } else {
            alloc::vec![PAUSE]
        };
    }
    // Affricates.
    let mut a: Vec<&'static str> = Vec::with_capacity(real.len());
    for u in real {
        match (a.last().copied(), u) {
            (Some("t"), "ʃ") => {
                a.pop();
                a.push("tʃ");
            }
            (Some("d"), "ʒ") => {
                a.pop();
                a.push("dʒ");
            }
            _ => a.push(u),
        }
    }
    // Diphthongs and doubled vowels.
    let mut out: Vec<&'static str> = Vec::with_capacity(a.len());
    let mut i = 0;
    while let Some(&u) = a.get(i) {
        if let Some(&next) = a.get(i + 1) {
            if is_monophthong(u) && next == u {
                // Doubled vowel: keep one and look at what follows it again.
                i += 1;
                continue;
            }
            let glide_before_vowel = offglide(next).is_some_and(|(_, _, glide)| glide)
                && a.get(i + 2).is_some_and(|p| super::inventory::is_vowel(p));
            if !glide_before_vowel && let Some(d) = merge(u, next) {
                out.push(d);
                i += 2;
                continue;
            }
        }
        out.push(u);
        i += 1;
    }
    out
}
