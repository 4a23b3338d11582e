//! The phone alphabets and the mapping of one label onto canonical phones (see the parent
//! module's docs): [`Alphabet`], [`map`], [`detect`]. Behind the `transcript` feature.

use super::PAUSE;
use crate::transcript::is_pause_label;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// A phone alphabet a transcription's labels may be written in.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Alphabet {
    /// IPA (Unicode), normalised (stress, length, diacritics dropped; see the `ipa` module docs).
    Ipa,
    /// X-SAMPA, with the Brazilian Portuguese conventions (`6` ɐ, `4` ɾ, `R` ʁ, `~` nasal).
    XSampa,
    /// espeak-ng phoneme mnemonics of the pt-br voice (`&` ɐ, `*` ɾ, `aI`, `&U~`, `n^`, `_:`).
    Espeak,
    /// ARPAbet for English (CMU/TIMIT/HTS; stress digits dropped; case-insensitive).
    Arpabet,
}

impl Alphabet {
    /// All alphabets, in the order [`detect`] prefers them on a tie.
    pub const ALL: [Alphabet; 4] = [
        Alphabet::Ipa,
        Alphabet::Espeak,
        Alphabet::XSampa,
        Alphabet::Arpabet,
    ];

    /// The command-line name: `ipa`, `xsampa`, `espeak`, `arpabet`.
    pub fn name(self) -> &'static str {
        match self {
            Alphabet::Ipa => "ipa",
            Alphabet::XSampa => "xsampa",
            Alphabet::Espeak => "espeak",
            Alphabet::Arpabet => "arpabet",
        }
    }

    /// Parses a command-line name (case-insensitive; also `x-sampa`, `sampa`, `espeak-ng`,
    /// `arpa`, `cmu`).
    pub fn from_name(s: &str) -> Option<Alphabet> {
        Some(match s.trim().to_ascii_lowercase().as_str() {
            "ipa" => Alphabet::Ipa,
            "xsampa" | "x-sampa" | "sampa" => Alphabet::XSampa,
            "espeak" | "espeak-ng" => Alphabet::Espeak,
            "arpabet" | "arpa" | "cmu" => Alphabet::Arpabet,
            _ => return None,
        })
    }
}

impl fmt::Display for Alphabet {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// A label that is not a phone (or phones) of the alphabet.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("\"{label}\" is not a phone label of {alphabet} (not understood from character {at})")]
pub struct UnknownPhone {
    /// The label.
    pub label: String,
    /// The alphabet it was read in.
    pub alphabet: Alphabet,
    /// 0-based character index in the label of the first symbol that was not understood.
    pub at: usize,
}

/// Maps one label onto canonical phones (see the module docs). Pauses give `["_"]`. Cost:
/// linear in the label length.
pub fn map(label: &str, alphabet: Alphabet) -> Result<Vec<&'static str>, UnknownPhone> {
    let l = label.trim();
    if is_pause_label(l) {
        return Ok(alloc::vec![PAUSE]);
    }
    let parsed = match alphabet {
        Alphabet::Ipa => super::ipa::parse(l),
        Alphabet::XSampa => super::xsampa::parse(l),
        Alphabet::Espeak => super::espeak::parse(l),
        Alphabet::Arpabet => super::arpabet::parse(l),
    };
    let unknown = |at| UnknownPhone {
        label: String::from(label),
        alphabet,
        at,
    };
    let phones = super::units::finish(&parsed.map_err(unknown)?);
    if phones.is_empty() {
        // Only marks (e.g. a lone stress mark): nothing to say.
        return Err(unknown(0));
    }
    Ok(phones)
}

/// The longest symbol (3, 2 or 1 bytes) of an ASCII alphabet that `label` has at byte `i`, with
/// its phones and its length in bytes.
fn longest_symbol(
    label: &str,
    i: usize,
    symbol: fn(&str) -> Option<&'static [&'static str]>,
) -> Option<(&'static [&'static str], usize)> {
    [3usize, 2, 1]
        .into_iter()
        .find_map(|len| label.get(i..i + len).and_then(symbol).map(|us| (us, len)))
}

/// Reads a label of an ASCII alphabet (X-SAMPA, espeak) into canonical units: at each byte,
/// `mark` first says how many bytes of marks (stress, length, diacritics) stand there
/// (`Ok(0)`: none), and may change the units read so far (a nasal tilde); otherwise the
/// longest symbol of `symbol` is read. `Err(char index)` at the first non-ASCII character or
/// symbol not understood (`mark` returns its error as a byte index).
pub(super) fn read_ascii_symbols(
    label: &str,
    symbol: fn(&str) -> Option<&'static [&'static str]>,
    mut mark: impl FnMut(&[u8], usize, &mut Vec<&'static str>) -> Result<usize, usize>,
) -> Result<Vec<&'static str>, usize> {
    let mut out: Vec<&'static str> = Vec::new();
    let b = label.as_bytes();
    let mut i = 0usize;
    while let Some(&c) = b.get(i) {
        if !c.is_ascii() {
            return Err(label.get(..i).map_or(0, |p| p.chars().count()));
        }
        let skip = mark(b, i, &mut out)?;
        if skip > 0 {
            i += skip;
            continue;
        }
        let (us, len) = longest_symbol(label, i, symbol).ok_or(i)?;
        out.extend_from_slice(us);
        i += len;
    }
    Ok(out)
}

/// Position of an alphabet in [`Alphabet::ALL`].
fn idx(a: Alphabet) -> usize {
    Alphabet::ALL.iter().position(|x| *x == a).unwrap_or(0)
}

/// Guesses the alphabet of a transcription's labels. Deterministic:
///
/// 1. any label with a non-ASCII character: [`Alphabet::Ipa`] (the other three are ASCII);
/// 2. otherwise each alphabet scores the number of (non-pause) labels it reads as exactly one
///    phone, the usual shape of a phone transcription (this tells `hh`, `iy` in ARPAbet from
///    IPA, which would read them as two phones);
/// 3. a tie goes to the alphabet with more of its tell-tale labels: espeak `& * n^ l^ &~ &U~ @-
///    s# ; y` (`y` is espeak's reduced i in pt-br), X-SAMPA symbols with `6 4 { } \ `` or
///    `J L` alone, ARPAbet symbols of two or more letters or with a stress digit;
/// 4. a remaining tie goes to the first of [`Alphabet::ALL`] (IPA, espeak, X-SAMPA, ARPAbet):
///    plain ASCII letters read as IPA, and a pt-br label set that espeak and X-SAMPA both read
///    (`a e i o u p b t d k g f v s z S Z m n l x R U`) is taken as espeak, the project's own
///    source of timings.
///
/// No labels (or only pauses) give [`Alphabet::Ipa`].
pub fn detect<'a, I: IntoIterator<Item = &'a str>>(labels: I) -> Alphabet {
    let mut score = [0usize; 4];
    let mut tells = [0usize; 4];
    for raw in labels {
        let l = raw.trim();
        if is_pause_label(l) {
            continue;
        }
        if !l.is_ascii() {
            return Alphabet::Ipa;
        }
        for (k, a) in Alphabet::ALL.iter().enumerate() {
            if map(l, *a).is_ok_and(|p| p.len() == 1) {
                score[k] += 1;
            }
        }
        if matches!(
            l,
            "&" | "*" | "n^" | "l^" | "&~" | "&U~" | "@-" | "s#" | ";" | "y"
        ) {
            tells[idx(Alphabet::Espeak)] += 1;
        }
        if l.contains(['6', '4', '{', '}', '\\', '`']) || l == "J" || l == "L" {
            tells[idx(Alphabet::XSampa)] += 1;
        }
        let up = l.to_ascii_uppercase();
        let bare = up.trim_end_matches(['0', '1', '2']);
        if super::arpabet::is_symbol(bare) && (bare.len() >= 2 || bare.len() < up.len()) {
            tells[idx(Alphabet::Arpabet)] += 1;
        }
    }
    let mut best = 0usize;
    for k in 1..4 {
        if (score[k], tells[k]) > (score[best], tells[best]) {
            best = k;
        }
    }
    Alphabet::ALL[best]
}
