//! A transcript's segments as timed canonical phones.

use super::{Alphabet, PAUSE, detect, map};
use crate::transcript::Transcript;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt;

/// One canonical phone with its time span (seconds).
#[derive(Debug, Clone, PartialEq)]
pub struct TimedPhone {
    /// The canonical phone (see [`super::INVENTORY`], [`super::DIPHTHONGS`]); `_` for a pause.
    pub phone: &'static str,
    /// Start, seconds.
    pub start: f64,
    /// End, seconds (`end > start`).
    pub end: f64,
    /// 0-based index of the transcript segment it comes from; `None` for a pause filling a gap
    /// between segments (or before the first).
    pub segment: Option<usize>,
}

/// A transcript label the alphabet does not know, with where it is.
#[derive(Debug, Clone, PartialEq)]
pub struct UnknownLabel {
    /// 0-based segment index.
    pub index: usize,
    /// Segment start, seconds.
    pub start: f64,
    /// Segment end, seconds.
    pub end: f64,
    /// The label.
    pub label: String,
    /// 0-based character index of the first symbol not understood.
    pub at: usize,
}

impl fmt::Display for UnknownLabel {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "segment {} ({:.3}-{:.3} s): \"{}\" (from character {})",
            self.index + 1,
            self.start,
            self.end,
            self.label,
            self.at
        )
    }
}

/// Something [`map_transcript_with`] did that the caller may want to tell the user.
#[derive(Debug, Clone, PartialEq)]
pub enum MapWarning {
    /// Lenient mode: an unknown label, replaced by a pause for its span.
    Unknown(UnknownLabel),
    /// A zero-duration segment, dropped (it cannot be shown).
    ZeroDuration {
        /// 0-based segment index.
        index: usize,
        /// Its time, seconds.
        time: f64,
        /// Its label.
        label: String,
    },
}

impl fmt::Display for MapWarning {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MapWarning::Unknown(u) => write!(f, "unknown label, shown as a pause: {u}"),
            MapWarning::ZeroDuration { index, time, label } => write!(
                f,
                "segment {} (\"{label}\") at {time:.3} s has zero duration: dropped",
                index + 1
            ),
        }
    }
}

/// Why a transcript could not be mapped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum MapError {
    /// Strict mode: labels the alphabet does not know (all of them, in order).
    #[error("{} label(s) unknown in {alphabet}: {}", .unknown.len(), list(.unknown))]
    UnknownLabels {
        /// The alphabet used.
        alphabet: Alphabet,
        /// Every unknown label.
        unknown: Vec<UnknownLabel>,
    },
    /// A transcript built in code with times the readers would have rejected.
    #[error("segment {} has invalid times ({start} - {end} s): times must be finite, non-negative, sorted and not overlapping", .index + 1)]
    InvalidTimes {
        /// 0-based segment index.
        index: usize,
        /// Its start, seconds.
        start: f64,
        /// Its end, seconds.
        end: f64,
    },
}

fn list(u: &[UnknownLabel]) -> String {
    let mut s = String::new();
    for (i, x) in u.iter().take(8).enumerate() {
        if i > 0 {
            s.push_str("; ");
        }
        let _ = fmt::Write::write_fmt(&mut s, format_args!("{x}"));
    }
    if u.len() > 8 {
        s.push_str("; ...");
    }
    s
}

/// The result of mapping a transcript.
#[derive(Debug, Clone, PartialEq)]
pub struct PhoneSequence {
    /// The alphabet used (given or detected).
    pub alphabet: Alphabet,
    /// The phones, in time order, contiguous from time 0 (gaps filled with `_`), adjacent pauses
    /// merged, each with `end > start`.
    pub phones: Vec<TimedPhone>,
    /// What was dropped or replaced (zero-duration segments; unknown labels in lenient mode).
    pub warnings: Vec<MapWarning>,
}

/// Options of [`map_transcript_with`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MapOptions {
    /// The alphabet; `None` detects it ([`detect`]).
    pub alphabet: Option<Alphabet>,
    /// `true`: unknown labels are replaced by pauses and reported as warnings. `false` (strict):
    /// any unknown label is an error listing all of them.
    pub lenient: bool,
}

/// Maps a transcript onto timed canonical phones, strictly: an unknown label is an error that
/// lists every unknown label with its segment index and time. See [`map_transcript_with`].
pub fn map_transcript(
    t: &Transcript,
    alphabet: Option<Alphabet>,
) -> Result<PhoneSequence, MapError> {
    map_transcript_with(
        t,
        &MapOptions {
            alphabet,
            lenient: false,
        },
    )
}

/// Tolerance when comparing segment boundaries, seconds.
const EPS: f64 = 1e-9;

/// Maps a transcript onto timed canonical phones.
///
/// * the alphabet is `opts.alphabet` or detected from all labels;
/// * a label giving several phones splits its segment into equal parts (a diphthong or an
///   affricate label is one phone);
/// * a gap before the first segment or between segments becomes a pause `_`; adjacent pauses are
///   merged;
/// * zero-duration segments are dropped with a [`MapWarning::ZeroDuration`];
/// * unknown labels: an error in strict mode; in lenient mode a pause and a warning.
///
/// Cost: linear in the number of segments.
pub fn map_transcript_with(t: &Transcript, opts: &MapOptions) -> Result<PhoneSequence, MapError> {
    let alphabet = opts
        .alphabet
        .unwrap_or_else(|| detect(t.segments.iter().map(|s| s.label.as_str())));
    let mut phones: Vec<TimedPhone> = Vec::with_capacity(t.segments.len() + 1);
    let mut warnings = Vec::new();
    let mut unknown = Vec::new();
    let mut cursor = 0.0f64;
    let push = |phones: &mut Vec<TimedPhone>, p: TimedPhone| {
        if p.phone == PAUSE
            && let Some(last) = phones.last_mut()
            && last.phone == PAUSE
        {
            last.end = p.end;
            return;
        }
        phones.push(p);
    };
    for (index, seg) in t.segments.iter().enumerate() {
        let (start, end) = (seg.start, seg.end);
        if !(start.is_finite()
            && end.is_finite()
            && start >= 0.0
            && end >= start
            && start >= cursor - EPS)
        {
            return Err(MapError::InvalidTimes { index, start, end });
        }
        if end - start <= EPS {
            warnings.push(MapWarning::ZeroDuration {
                index,
                time: start,
                label: seg.label.clone(),
            });
            continue;
        }
        if start > cursor + EPS {
            push(
                &mut phones,
                TimedPhone {
                    phone: PAUSE,
                    start: cursor,
                    end: start,
                    segment: None,
                },
            );
        }
        // Start exactly where the previous phone ended (absorbs the tolerance).
        let start = start.max(cursor);
        cursor = end;
        let mapped = match map(&seg.label, alphabet) {
            Ok(p) => p,
            Err(e) => {
                let u = UnknownLabel {
                    index,
                    start,
                    end,
                    label: seg.label.clone(),
                    at: e.at,
                };
                if opts.lenient {
                    warnings.push(MapWarning::Unknown(u));
                    alloc::vec![PAUSE]
                } else {
                    unknown.push(u);
                    continue;
                }
            }
        };
        let n = mapped.len() as f64;
        for (k, phone) in mapped.iter().enumerate() {
            let a = start + (end - start) * (k as f64) / n;
            let b = if k + 1 == mapped.len() {
                end
            } else {
                start + (end - start) * ((k + 1) as f64) / n
            };
            push(
                &mut phones,
                TimedPhone {
                    phone,
                    start: a,
                    end: b,
                    segment: Some(index),
                },
            );
        }
    }
    if !unknown.is_empty() {
        return Err(MapError::UnknownLabels { alphabet, unknown });
    }
    Ok(PhoneSequence {
        alphabet,
        phones,
        warnings,
    })
}
