//! Praat TextGrid, long and short text formats.
//!
//! Both formats are the same sequence of values (strings, numbers, `<exists>` flags); the long
//! format adds `key = ` labels and `item [1]:` headings, which the lexer skips, as Praat does.
//! Strings are `"..."` with `""` for a quote inside; `!` starts a comment to the end of the line.

use super::error::{ErrorKind, LocatedError, abridge};
use super::{LocatedSegment, Segment, Transcript, text, validate};
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;

enum Token<'a> {
    Str(String),
    Num(&'a str),
    Flag(&'a str),
    /// A bare word where a value belongs.
    Word(&'a str),
    Eof,
}

struct Lexer<'a> {
    s: &'a str,
    i: usize,
}

impl<'a> Lexer<'a> {
    fn peek_byte(&self) -> Option<u8> {
        self.s.as_bytes().get(self.i).copied()
    }

    /// Next value token and its byte offset.
    fn next(&mut self) -> Result<(Token<'a>, usize), LocatedError> {
        let b = self.s.as_bytes();
        loop {
            let Some(c) = self.peek_byte() else {
                return Ok((Token::Eof, self.i));
            };
            let start = self.i;
            match c {
                b' ' | b'\t' | b'\r' | b'\n' | b'=' | b':' | b'?' => self.i += 1,
                b'!' => {
                    while self.peek_byte().is_some_and(|c| c != b'\n') {
                        self.i += 1;
                    }
                }
                b'[' => {
                    // `item [1]:` headings: skip to the closing bracket on this line.
                    while let Some(c) = self.peek_byte() {
                        self.i += 1;
                        if c == b']' || c == b'\n' {
                            break;
                        }
                    }
                }
                b'"' => {
                    self.i += 1;
                    let mut out = String::new();
                    loop {
                        let rest = self.s.get(self.i..).unwrap_or("");
                        let Some(q) = rest.find('"') else {
                            return Err(LocatedError::at(start, ErrorKind::UnterminatedString));
                        };
                        out.push_str(rest.get(..q).unwrap_or(""));
                        self.i += q + 1;
                        if self.peek_byte() == Some(b'"') {
                            out.push('"');
                            self.i += 1;
                        } else {
                            return Ok((Token::Str(out), start));
                        }
                    }
                }
                b'<' => {
                    while self.peek_byte().is_some_and(|c| c != b'>' && c != b'\n') {
                        self.i += 1;
                    }
                    if self.peek_byte() != Some(b'>') {
                        return Err(LocatedError::at(start, ErrorKind::UnterminatedFlag));
                    }
                    self.i += 1;
                    return Ok((Token::Flag(self.s.get(start..self.i).unwrap_or("")), start));
                }
                b'0'..=b'9' | b'-' | b'+' | b'.' => {
                    while self
                        .peek_byte()
                        .is_some_and(|c| !c.is_ascii_whitespace() && c != b'!' && c != b'"')
                    {
                        self.i += 1;
                    }
                    return Ok((Token::Num(self.s.get(start..self.i).unwrap_or("")), start));
                }
                c if c.is_ascii_alphabetic() => {
                    while b
                        .get(self.i)
                        .is_some_and(|c| c.is_ascii_alphanumeric() || *c == b'_')
                    {
                        self.i += 1;
                    }
                    // A key (`xmin =`, `intervals:`, `tiers?`, `item [`, `File type`) is
                    // skipped; a bare word where a value belongs (`NaN`, `inf`) is returned.
                    let mut j = self.i;
                    while b.get(j).is_some_and(|c| *c == b' ' || *c == b'\t') {
                        j += 1;
                    }
                    let key = b.get(j).is_some_and(|c| {
                        matches!(c, b'=' | b':' | b'?' | b'[') || c.is_ascii_alphabetic()
                    });
                    if !key {
                        return Ok((Token::Word(self.s.get(start..self.i).unwrap_or("")), start));
                    }
                }
                _ => {
                    // Anything else (stray punctuation, non-ASCII outside strings) is garbage.
                    let rest = self.s.get(start..).unwrap_or("");
                    let word: String = rest.chars().take_while(|c| !c.is_whitespace()).collect();
                    return Err(LocatedError::at(
                        start,
                        ErrorKind::Expected {
                            expected: "a number, a \"string\" or a <flag>",
                            found: abridge(&word),
                        },
                    ));
                }
            }
        }
    }
}

fn describe(t: &Token<'_>) -> String {
    match t {
        Token::Str(s) => format!("\"{}\"", abridge(s)),
        Token::Num(n) => format!("number {}", abridge(n)),
        Token::Flag(f) => abridge(f),
        Token::Word(w) => format!("`{}`", abridge(w)),
        Token::Eof => String::from("end of file"),
    }
}

struct Parser<'a> {
    lx: Lexer<'a>,
}

impl<'a> Parser<'a> {
    fn wrong(expected: &'static str, t: Token<'_>, at: usize) -> LocatedError {
        match t {
            Token::Eof => LocatedError::at(at, ErrorKind::UnexpectedEof { expected }),
            other => LocatedError::at(
                at,
                ErrorKind::Expected {
                    expected,
                    found: describe(&other),
                },
            ),
        }
    }

    fn string(&mut self, expected: &'static str) -> Result<(String, usize), LocatedError> {
        match self.lx.next()? {
            (Token::Str(s), at) => Ok((s, at)),
            (t, at) => Err(Self::wrong(expected, t, at)),
        }
    }

    fn number(&mut self, expected: &'static str) -> Result<(f64, usize), LocatedError> {
        match self.lx.next()? {
            (Token::Num(n) | Token::Word(n), at) => Ok((text::number(n, at)?, at)),
            (t, at) => Err(Self::wrong(expected, t, at)),
        }
    }

    fn count(&mut self, expected: &'static str) -> Result<usize, LocatedError> {
        match self.lx.next()? {
            (Token::Num(n), at) => n
                .parse::<usize>()
                .map_err(|_| LocatedError::at(at, ErrorKind::BadCount { text: abridge(n) })),
            (t, at) => Err(Self::wrong(expected, t, at)),
        }
    }
}

/// A tier as read, before one is chosen; shared with the binary reader
/// ([`super::textgrid_binary`]), whose `LocatedSegment` offsets are byte offsets in the file.
pub(super) struct Tier {
    /// The tier name as the file has it.
    pub name: String,
    /// `IntervalTier` (true) or `TextTier` (false; `items` is then empty).
    pub interval: bool,
    /// The intervals, with where their times are.
    pub items: Vec<LocatedSegment>,
}

/// Reads the interval tier chosen by `tier` (see [`super::ReadOptions::tier`]).
pub(crate) fn read(s: &str, tier: Option<&str>) -> Result<Transcript, LocatedError> {
    let mut p = Parser {
        lx: Lexer { s, i: 0 },
    };
    let (ft, at) = p.string("\"ooTextFile\"")?;
    if ft != "ooTextFile" && ft != "ooTextFile short" {
        return Err(LocatedError::at(
            at,
            ErrorKind::BadHeader {
                detail: "File type must be \"ooTextFile\"",
            },
        ));
    }
    let (class, at) = p.string("\"TextGrid\"")?;
    object_class(&class, at)?;
    p.number("the TextGrid xmin")?;
    p.number("the TextGrid xmax")?;
    let ntiers = match p.lx.next()? {
        (Token::Flag("<exists>"), _) => p.count("the number of tiers")?,
        (Token::Flag("<absent>"), _) => 0,
        (t, at) => return Err(Parser::wrong("<exists> or <absent>", t, at)),
    };
    let mut tiers = Vec::new();
    for _ in 0..ntiers {
        tiers.push(read_tier(&mut p)?);
    }
    // Anything after the last tier would mean the counts are wrong.
    match p.lx.next()? {
        (Token::Eof, _) => {}
        (t, at) => {
            return Err(Parser::wrong("end of file after the last tier", t, at));
        }
    }
    pick(tiers, tier)
}

/// Chooses the tier (see [`super::ReadOptions::tier`]) and validates its intervals: the last
/// step of both TextGrid readers, text and binary.
pub(super) fn pick(tiers: Vec<Tier>, wanted: Option<&str>) -> Result<Transcript, LocatedError> {
    let chosen = choose(&tiers, wanted)?;
    let Some(t) = tiers.into_iter().nth(chosen) else {
        return Err(LocatedError::nowhere(ErrorKind::NoIntervalTier));
    };
    validate(t.items, "interval")
}

fn read_tier(p: &mut Parser<'_>) -> Result<Tier, LocatedError> {
    let (class, at) = p.string("a tier class (\"IntervalTier\" or \"TextTier\")")?;
    let interval = tier_class(&class, at)?;
    let (name, _) = p.string("the tier name")?;
    p.number("the tier xmin")?;
    p.number("the tier xmax")?;
    let n = p.count("the number of intervals/points")?;
    let mut items = Vec::new();
    for _ in 0..n {
        if interval {
            let (start, start_at) = p.number("interval xmin")?;
            let (end, end_at) = p.number("interval xmax")?;
            let (label, _) = p.string("interval text")?;
            items.push(interval_item((start, start_at), (end, end_at), &label));
        } else {
            p.number("point time")?;
            p.string("point mark")?;
        }
    }
    Ok(Tier {
        name,
        interval,
        items,
    })
}

/// Checks a TextGrid's object class (the string at `at`): it must start with `TextGrid`.
/// Shared with the binary reader.
pub(super) fn object_class(class: &str, at: usize) -> Result<(), LocatedError> {
    if !class.starts_with("TextGrid") {
        return Err(LocatedError::at(
            at,
            ErrorKind::BadHeader {
                detail: "Object class must be \"TextGrid\"",
            },
        ));
    }
    Ok(())
}

/// Whether a tier class (the string at `at`) is an interval tier (`IntervalTier`) or a point
/// tier (`TextTier`); anything else is an error. Shared with the binary reader.
pub(super) fn tier_class(class: &str, at: usize) -> Result<bool, LocatedError> {
    match class {
        "IntervalTier" => Ok(true),
        "TextTier" => Ok(false),
        _ => Err(LocatedError::at(
            at,
            ErrorKind::Expected {
                expected: "\"IntervalTier\" or \"TextTier\"",
                found: format!("\"{}\"", abridge(class)),
            },
        )),
    }
}

/// An interval as read: its start and end (s) with where they stand, and its text (trimmed,
/// as Praat pads labels). Shared with the binary reader.
pub(super) fn interval_item(
    (start, start_at): (f64, usize),
    (end, end_at): (f64, usize),
    label: &str,
) -> LocatedSegment {
    LocatedSegment {
        seg: Segment {
            start,
            end,
            label: String::from(label.trim()),
        },
        start_at,
        end_at,
    }
}

/// Preferred names for the default tier, in order.
const DEFAULT_TIERS: [&str; 7] = [
    "phones", "phone", "phons", "phonemes", "phoneme", "segments", "segment",
];

/// The index of the tier named `wanted` (exact name, else case-insensitive) among tiers given
/// as `(name, is an interval tier)`: an error if there is none (listing `available()`) or if it
/// is a point tier. Shared by every reader with named tiers.
pub(crate) fn named_tier<'t>(
    tiers: impl Iterator<Item = (&'t str, bool)> + Clone,
    wanted: &str,
    available: impl FnOnce() -> Vec<String>,
) -> Result<usize, LocatedError> {
    let found = tiers.clone().position(|t| t.0 == wanted).or_else(|| {
        tiers
            .clone()
            .position(|t| t.0.trim().eq_ignore_ascii_case(wanted.trim()))
    });
    match found.map(|i| (i, tiers.clone().nth(i).is_some_and(|t| t.1))) {
        Some((i, true)) => Ok(i),
        Some((_, false)) => Err(LocatedError::nowhere(ErrorKind::NotAnIntervalTier {
            name: String::from(wanted),
        })),
        None => Err(LocatedError::nowhere(ErrorKind::TierNotFound {
            wanted: String::from(wanted),
            available: available(),
        })),
    }
}

fn choose(tiers: &[Tier], wanted: Option<&str>) -> Result<usize, LocatedError> {
    let available = || -> Vec<String> {
        tiers
            .iter()
            .map(|t| {
                let class = if t.interval {
                    "IntervalTier"
                } else {
                    "TextTier"
                };
                format!("\"{}\" ({class})", t.name)
            })
            .collect()
    };
    if let Some(w) = wanted {
        return named_tier(
            tiers.iter().map(|t| (t.name.as_str(), t.interval)),
            w,
            available,
        );
    }
    for name in DEFAULT_TIERS {
        if let Some(i) = tiers
            .iter()
            .position(|t| t.interval && t.name.trim().eq_ignore_ascii_case(name))
        {
            return Ok(i);
        }
    }
    let mut intervals = tiers.iter().enumerate().filter(|(_, t)| t.interval);
    match (intervals.next(), intervals.next()) {
        (Some((i, _)), None) => Ok(i),
        (None, _) => Err(LocatedError::nowhere(ErrorKind::NoIntervalTier)),
        _ => Err(LocatedError::nowhere(ErrorKind::AmbiguousTier {
            available: available(),
        })),
    }
}
