//! HTK/HTS label files.
//!
//! One `start end label [more fields]` per line; fields after the label (HTK scores, auxiliary
//! labels) are ignored, and only the first level of a multi-level file (levels separated by
//! `///`) is read. Times are integers in 100 ns units; if any time of the file has a decimal
//! point or an exponent, the file's times are read as seconds (the convention of wavesurfer and
//! Audacity label files that share the `.lab` extension).
//!
//! Full-context labels (`p1^p2-p3+p4=p5@...`) give their current phone (between the first `-`
//! and the following `+`). State-level files (labels ending in `[2]`..`[9]`) have one line per
//! HMM state; consecutive lines with the same label, increasing state numbers and touching
//! times are merged into one segment per phone.

use super::error::{ErrorKind, Fail, abridge};
use super::{Located, Segment, Transcript, text, validate};
use alloc::string::String;
use alloc::vec::Vec;

struct Line<'a> {
    start: (&'a str, usize),
    end: (&'a str, usize),
    label: &'a str,
}

/// Splits off a trailing HTK state index `[n]` (n in 2..=9).
fn state_of(label: &str) -> (&str, Option<u8>) {
    let b = label.as_bytes();
    if let [.., b'[', d @ b'2'..=b'9', b']'] = b {
        let base = label.get(..label.len() - 3).unwrap_or(label);
        return (base, Some(d - b'0'));
    }
    (label, None)
}

/// The current phone of a full-context label, or the label itself.
fn current_phone(label: &str) -> &str {
    if let Some(minus) = label.find('-') {
        let after = label.get(minus + 1..).unwrap_or("");
        if let Some(plus) = after.find('+') {
            return after.get(..plus).unwrap_or("");
        }
    }
    label
}

pub(crate) fn read(s: &str) -> Result<Transcript, Fail> {
    let mut lines = Vec::new();
    let mut seconds = false;
    for (off, line) in text::lines(s) {
        let t = line.trim();
        if t.is_empty() {
            continue;
        }
        if t == "///" {
            break;
        }
        if t.starts_with("#!MLF!#") {
            return Err(Fail::at(off, ErrorKind::MasterLabelFile));
        }
        let f: Vec<(usize, &str)> = text::fields(off, line).collect();
        let is_num = |x: &str| text::number(x, 0).is_ok();
        match f.as_slice() {
            [(a, sa), (b, sb), (_, label), ..] if is_num(sa) && is_num(sb) => {
                seconds |= [sa, sb].iter().any(|x| x.contains(['.', 'e', 'E']));
                lines.push(Line {
                    start: (sa, *a),
                    end: (sb, *b),
                    label,
                });
            }
            _ => return Err(line_error(&f, t)),
        }
    }
    if lines.is_empty() {
        return Err(Fail::nowhere(ErrorKind::Empty));
    }
    let time = |(x, at): (&str, usize)| -> Result<f64, Fail> {
        let v = text::number(x, at)?;
        Ok(if seconds { v } else { v / 1e7 })
    };
    let mut items: Vec<Located> = Vec::new();
    // Label (without state index) and state number of the last pushed item, for merging.
    let mut last: Option<(&str, u8)> = None;
    for l in lines {
        let start = time(l.start)?;
        let end = time(l.end)?;
        let (base, state) = state_of(l.label);
        if let (Some(st), Some((prev_base, prev_st)), Some(prev)) = (state, last, items.last_mut())
            && prev_base == base
            && st > prev_st
            && (start - prev.seg.end).abs() < 1e-9
        {
            prev.seg.end = end;
            prev.end_at = l.end.1;
            last = Some((base, st));
            continue;
        }
        last = state.map(|st| (base, st));
        items.push(Located {
            seg: Segment {
                start,
                end,
                label: String::from(current_phone(base)),
            },
            start_at: l.start.1,
            end_at: l.end.1,
        });
    }
    validate(items, "segment")
}

/// The error for a line that is not `start end label`: a garbage number where a time should be,
/// or a line without times or label.
fn line_error(f: &[(usize, &str)], line: &str) -> Fail {
    let missing = |at: usize| {
        Fail::at(
            at,
            ErrorKind::MissingTimes {
                found: abridge(line),
            },
        )
    };
    let Some(&(a, sa)) = f.first() else {
        return Fail::nowhere(ErrorKind::Empty);
    };
    if !looks_numeric(sa) {
        return missing(a);
    }
    if let Err(e) = text::number(sa, a) {
        return e;
    }
    match f.get(1) {
        Some(&(b, sb)) if looks_numeric(sb) => match text::number(sb, b) {
            Err(e) => e,
            Ok(_) => missing(a),
        },
        _ => missing(a),
    }
}

/// Whether a field was probably meant as a number (starts like one).
fn looks_numeric(s: &str) -> bool {
    s.bytes()
        .next()
        .is_some_and(|b| b.is_ascii_digit() || b == b'-' || b == b'+' || b == b'.')
}
