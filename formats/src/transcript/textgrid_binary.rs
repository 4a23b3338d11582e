//! Praat binary TextGrid, what Praat writes with "Save as binary file".
//!
//! The layout (all numbers big-endian), as Praat 6 writes it:
//!
//! ```text
//! "ooBinaryFile"                       12 bytes, no length
//! class name                           w8 string: "TextGrid"
//! xmin, xmax                           f64, f64 (seconds)
//! tiers exist                          1 byte: 1, or 0 for no tiers at all
//! number of tiers                      i32 (only when they exist)
//! per tier:
//!   class name                         w8 string: "IntervalTier" or "TextTier"
//!   name                               w16 string
//!   xmin, xmax                         f64, f64
//!   number of intervals / points       i32
//!   per interval: xmin, xmax, text     f64, f64, w16 string
//!   per point: time, mark              f64, w16 string
//! ```
//!
//! A w16 string is a u16 length then that many bytes, one character each (ASCII); or the
//! marker `0xFFFF`, a u16 number of *characters*, and those characters as UTF-16 code units
//! (two units for a character beyond U+FFFF). A w8 string is the same with a u8 length and the
//! marker `0xFF`.
//!
//! Errors point at the byte offset where the value that is wrong (or cut off) starts; the
//! caller turns it into line 1, column = offset + 1. Nothing is reserved beyond what the
//! remaining bytes can hold, so a corrupt count cannot make the reader allocate more than the
//! input's size.

use super::Transcript;
use super::error::{ErrorKind, LocatedError};
use super::textgrid::{Tier, interval_item, object_class, pick, tier_class};
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

/// The first bytes of every binary Praat file.
pub(crate) const MAGIC: &[u8] = b"ooBinaryFile";

/// Smallest encoding of an interval (two f64 and an empty w16 string), bytes.
const MIN_INTERVAL: usize = 8 + 8 + 2;

/// A cursor over the file's bytes.
struct Reader<'a> {
    b: &'a [u8],
    i: usize,
}

impl<'a> Reader<'a> {
    fn remaining(&self) -> usize {
        self.b.len().saturating_sub(self.i)
    }

    /// The next `n` bytes; an end-of-file error at the current offset when fewer remain.
    fn take(&mut self, n: usize, expected: &'static str) -> Result<&'a [u8], LocatedError> {
        let end = self
            .i
            .checked_add(n)
            .filter(|&e| e <= self.b.len())
            .ok_or_else(|| LocatedError::at(self.i, ErrorKind::UnexpectedEof { expected }))?;
        let out = self.b.get(self.i..end).unwrap_or(&[]);
        self.i = end;
        Ok(out)
    }

    fn array<const N: usize>(&mut self, expected: &'static str) -> Result<[u8; N], LocatedError> {
        let at = self.i;
        let s = self.take(N, expected)?;
        s.try_into()
            .map_err(|_| LocatedError::at(at, ErrorKind::UnexpectedEof { expected }))
    }

    fn u8(&mut self, expected: &'static str) -> Result<u8, LocatedError> {
        Ok(self.array::<1>(expected)?[0])
    }

    fn u16(&mut self, expected: &'static str) -> Result<u16, LocatedError> {
        self.array(expected).map(u16::from_be_bytes)
    }

    /// A count stored as i32; negative counts are errors.
    fn count(&mut self, expected: &'static str) -> Result<usize, LocatedError> {
        let at = self.i;
        let n = i32::from_be_bytes(self.array(expected)?);
        usize::try_from(n).map_err(|_| {
            LocatedError::at(
                at,
                ErrorKind::BadCount {
                    text: format!("{n}"),
                },
            )
        })
    }

    /// An f64 and its offset (not yet checked for finiteness).
    fn f64(&mut self, expected: &'static str) -> Result<(f64, usize), LocatedError> {
        let at = self.i;
        Ok((f64::from_be_bytes(self.array(expected)?), at))
    }

    /// An f64 that must be finite (the TextGrid's and tiers' domains, point times).
    fn finite(&mut self, expected: &'static str) -> Result<f64, LocatedError> {
        let (v, at) = self.f64(expected)?;
        if !v.is_finite() {
            return Err(LocatedError::at(
                at,
                ErrorKind::NotFinite {
                    text: format!("{v}"),
                },
            ));
        }
        Ok(v)
    }

    /// A w8 (`wide == false`) or w16 (`wide == true`) string and its offset.
    fn string(
        &mut self,
        wide: bool,
        expected: &'static str,
    ) -> Result<(String, usize), LocatedError> {
        let at = self.i;
        let (len, escaped) = if wide {
            let n = self.u16(expected)?;
            if n == 0xFFFF {
                (usize::from(self.u16(expected)?), true)
            } else {
                (usize::from(n), false)
            }
        } else {
            let n = self.u8(expected)?;
            if n == 0xFF {
                (usize::from(self.u8(expected)?), true)
            } else {
                (usize::from(n), false)
            }
        };
        if !escaped {
            // One byte per character; Praat takes each byte as the code point of the same
            // value, so a stray byte >= 0x80 reads as Latin-1, as in Praat.
            let bytes = self.take(len, expected)?;
            return Ok((bytes.iter().map(|&c| char::from(c)).collect(), at));
        }
        // At least two bytes per character: refuse before allocating for a length the file
        // cannot hold.
        if len.saturating_mul(2) > self.remaining() {
            return Err(LocatedError::at(
                self.i,
                ErrorKind::UnexpectedEof { expected },
            ));
        }
        let mut out = String::with_capacity(len);
        for _ in 0..len {
            let unit_at = self.i;
            let unit = self.u16(expected)?;
            let c = match unit {
                0xD800..=0xDBFF => {
                    let low_at = self.i;
                    let low = self.u16(expected)?;
                    if !(0xDC00..=0xDFFF).contains(&low) {
                        return Err(LocatedError::at(
                            low_at,
                            ErrorKind::InvalidUtf16 { offset: low_at },
                        ));
                    }
                    let v = 0x1_0000 + ((u32::from(unit) & 0x3FF) << 10) + (u32::from(low) & 0x3FF);
                    char::from_u32(v)
                }
                _ => char::from_u32(u32::from(unit)),
            };
            let c = c.ok_or_else(|| {
                LocatedError::at(unit_at, ErrorKind::InvalidUtf16 { offset: unit_at })
            })?;
            out.push(c);
        }
        Ok((out, at))
    }
}

/// Reads a binary TextGrid and returns the interval tier chosen by `tier` (see
/// [`super::ReadOptions::tier`]); the same tier choice and validation as the text reader.
/// Error offsets are byte offsets in `b`. Cost: linear in the file size.
pub(crate) fn read(b: &[u8], tier: Option<&str>) -> Result<Transcript, LocatedError> {
    let mut r = Reader { b, i: 0 };
    let magic = r.take(MAGIC.len(), "\"ooBinaryFile\"")?;
    if magic != MAGIC {
        return Err(LocatedError::at(
            0,
            ErrorKind::BadHeader {
                detail: "a binary Praat file starts with \"ooBinaryFile\"",
            },
        ));
    }
    let (class, at) = r.string(false, "the object class \"TextGrid\"")?;
    object_class(&class, at)?;
    r.finite("the TextGrid xmin")?;
    r.finite("the TextGrid xmax")?;
    let at = r.i;
    let ntiers = match r.u8("the tiers <exists> byte")? {
        0 => 0,
        1 => r.count("the number of tiers")?,
        other => {
            return Err(LocatedError::at(
                at,
                ErrorKind::Expected {
                    expected: "the tiers <exists> byte (0 or 1)",
                    found: format!("byte {other}"),
                },
            ));
        }
    };
    let mut tiers = Vec::new();
    for _ in 0..ntiers {
        tiers.push(read_tier(&mut r)?);
    }
    if r.remaining() > 0 {
        return Err(LocatedError::at(
            r.i,
            ErrorKind::Expected {
                expected: "end of file after the last tier",
                found: format!("{} more bytes", r.remaining()),
            },
        ));
    }
    pick(tiers, tier)
}

fn read_tier(r: &mut Reader<'_>) -> Result<Tier, LocatedError> {
    let (class, at) = r.string(false, "a tier class (\"IntervalTier\" or \"TextTier\")")?;
    let interval = tier_class(&class, at)?;
    let (name, _) = r.string(true, "the tier name")?;
    r.finite("the tier xmin")?;
    r.finite("the tier xmax")?;
    let n = r.count("the number of intervals/points")?;
    let mut items = Vec::new();
    if interval {
        items.reserve(n.min(r.remaining() / MIN_INTERVAL));
        for _ in 0..n {
            let (start, start_at) = r.f64("interval xmin")?;
            let (end, end_at) = r.f64("interval xmax")?;
            let (label, _) = r.string(true, "interval text")?;
            items.push(interval_item((start, start_at), (end, end_at), &label));
        }
    } else {
        for _ in 0..n {
            r.finite("point time")?;
            r.string(true, "point mark")?;
        }
    }
    Ok(Tier {
        name,
        interval,
        items,
    })
}
