//! The player's JSON:
//!
//! ```json
//! {"format":"visema-transcript","version":1,"segments":[
//! {"start":0,"end":0.093,"label":"ʊ"},
//! {"start":0.093,"end":0.155,"label":"x"}
//! ]}
//! ```
//!
//! `start` and `end` are seconds, `label` a string (empty for a pause). When reading, `format`
//! and `version` are optional (if present they must be `"visema-transcript"` and `1`), other
//! keys are ignored, and a bare array of segment objects is accepted too. A small JSON parser of
//! our own (no `std` needed) gives every error a line and column; nesting deeper than 32 levels
//! is rejected.

use super::error::{ErrorKind, Fail, abridge};
use super::{Located, Segment, Transcript, validate};
use alloc::format;
use alloc::string::String;
use alloc::vec::Vec;
use core::fmt::Write;

/// The value of `"format"`.
const FORMAT_NAME: &str = "visema-transcript";

pub(crate) fn write(t: &Transcript) -> String {
    let mut s = String::from("{\"format\":\"visema-transcript\",\"version\":1,\"segments\":[");
    for (i, seg) in t.segments.iter().enumerate() {
        s.push_str(if i == 0 { "\n" } else { ",\n" });
        s.push_str("{\"start\":");
        number(&mut s, seg.start);
        s.push_str(",\"end\":");
        number(&mut s, seg.end);
        s.push_str(",\"label\":");
        string(&mut s, &seg.label);
        s.push('}');
    }
    s.push_str("\n]}\n");
    s
}

fn number(s: &mut String, v: f64) {
    if v.is_finite() {
        // `Display` for f64 prints the shortest decimal that parses back to the same value.
        let _ = write!(s, "{v}");
    } else {
        s.push_str("null");
    }
}

fn string(s: &mut String, v: &str) {
    s.push('"');
    for c in v.chars() {
        match c {
            '"' => s.push_str("\\\""),
            '\\' => s.push_str("\\\\"),
            '\n' => s.push_str("\\n"),
            '\r' => s.push_str("\\r"),
            '\t' => s.push_str("\\t"),
            c if (c as u32) < 0x20 => {
                let _ = write!(s, "\\u{:04x}", c as u32);
            }
            c => s.push(c),
        }
    }
    s.push('"');
}

/// A parsed JSON value with the byte offset where it starts.
enum Value {
    Null,
    Bool,
    Num(f64),
    Str(String),
    Arr(Vec<(Value, usize)>),
    Obj(Vec<(String, usize, Value, usize)>),
}

const MAX_DEPTH: usize = 32;

struct P<'a> {
    s: &'a [u8],
    i: usize,
}

fn err(at: usize, detail: impl Into<String>) -> Fail {
    Fail::at(
        at,
        ErrorKind::Json {
            detail: detail.into(),
        },
    )
}

impl P<'_> {
    fn ws(&mut self) {
        while self
            .s
            .get(self.i)
            .is_some_and(|c| matches!(c, b' ' | b'\t' | b'\r' | b'\n'))
        {
            self.i += 1;
        }
    }

    fn found(&self) -> String {
        match self.s.get(self.i) {
            None => String::from("end of file"),
            Some(_) => {
                let rest = core::str::from_utf8(self.s.get(self.i..).unwrap_or(&[])).unwrap_or("");
                format!(
                    "`{}`",
                    abridge(rest.split_whitespace().next().unwrap_or(""))
                )
            }
        }
    }

    fn value(&mut self, depth: usize) -> Result<(Value, usize), Fail> {
        self.ws();
        let at = self.i;
        if depth > MAX_DEPTH {
            return Err(Fail::at(at, ErrorKind::JsonTooDeep));
        }
        let v = match self.s.get(self.i) {
            Some(b'{') => {
                self.i += 1;
                let mut members = Vec::new();
                self.ws();
                if self.s.get(self.i) == Some(&b'}') {
                    self.i += 1;
                } else {
                    loop {
                        self.ws();
                        let kat = self.i;
                        if self.s.get(self.i) != Some(&b'"') {
                            return Err(err(
                                kat,
                                format!("expected a key string, found {}", self.found()),
                            ));
                        }
                        let k = self.string()?;
                        self.ws();
                        if self.s.get(self.i) != Some(&b':') {
                            return Err(err(
                                self.i,
                                format!("expected `:`, found {}", self.found()),
                            ));
                        }
                        self.i += 1;
                        let (v, vat) = self.value(depth + 1)?;
                        members.push((k, kat, v, vat));
                        self.ws();
                        match self.s.get(self.i) {
                            Some(b',') => self.i += 1,
                            Some(b'}') => {
                                self.i += 1;
                                break;
                            }
                            _ => {
                                return Err(err(
                                    self.i,
                                    format!("expected `,` or `}}`, found {}", self.found()),
                                ));
                            }
                        }
                    }
                }
                Value::Obj(members)
            }
            Some(b'[') => {
                self.i += 1;
                let mut items = Vec::new();
                self.ws();
                if self.s.get(self.i) == Some(&b']') {
                    self.i += 1;
                } else {
                    loop {
                        items.push(self.value(depth + 1)?);
                        self.ws();
                        match self.s.get(self.i) {
                            Some(b',') => self.i += 1,
                            Some(b']') => {
                                self.i += 1;
                                break;
                            }
                            _ => {
                                return Err(err(
                                    self.i,
                                    format!("expected `,` or `]`, found {}", self.found()),
                                ));
                            }
                        }
                    }
                }
                Value::Arr(items)
            }
            Some(b'"') => Value::Str(self.string()?),
            Some(b't') | Some(b'f') | Some(b'n') => {
                let rest = self.s.get(self.i..).unwrap_or(&[]);
                let (word, v) = if rest.starts_with(b"true") {
                    ("true", Value::Bool)
                } else if rest.starts_with(b"false") {
                    ("false", Value::Bool)
                } else if rest.starts_with(b"null") {
                    ("null", Value::Null)
                } else {
                    return Err(err(at, format!("unexpected {}", self.found())));
                };
                self.i += word.len();
                v
            }
            Some(c) if *c == b'-' || c.is_ascii_digit() => {
                let start = self.i;
                while self.s.get(self.i).is_some_and(|c| {
                    c.is_ascii_digit() || matches!(c, b'-' | b'+' | b'.' | b'e' | b'E')
                }) {
                    self.i += 1;
                }
                let text =
                    core::str::from_utf8(self.s.get(start..self.i).unwrap_or(&[])).unwrap_or("");
                if !json_number_syntax(text.as_bytes()) {
                    return Err(Fail::at(
                        start,
                        ErrorKind::BadNumber {
                            text: abridge(text),
                        },
                    ));
                }
                let v: f64 = text.parse().map_err(|_| {
                    Fail::at(
                        start,
                        ErrorKind::BadNumber {
                            text: abridge(text),
                        },
                    )
                })?;
                Value::Num(v)
            }
            None => {
                return Err(Fail::at(
                    at,
                    ErrorKind::UnexpectedEof {
                        expected: "a JSON value",
                    },
                ));
            }
            Some(_) => return Err(err(at, format!("unexpected {}", self.found()))),
        };
        Ok((v, at))
    }

    /// A string starting at the opening quote.
    fn string(&mut self) -> Result<String, Fail> {
        let open = self.i;
        self.i += 1;
        let mut out = String::new();
        loop {
            let Some(&c) = self.s.get(self.i) else {
                return Err(Fail::at(open, ErrorKind::UnterminatedString));
            };
            match c {
                b'"' => {
                    self.i += 1;
                    return Ok(out);
                }
                b'\\' => {
                    let esc_at = self.i;
                    let e = self.s.get(self.i + 1).copied();
                    self.i += 2;
                    match e {
                        Some(b'"') => out.push('"'),
                        Some(b'\\') => out.push('\\'),
                        Some(b'/') => out.push('/'),
                        Some(b'b') => out.push('\u{8}'),
                        Some(b'f') => out.push('\u{c}'),
                        Some(b'n') => out.push('\n'),
                        Some(b'r') => out.push('\r'),
                        Some(b't') => out.push('\t'),
                        Some(b'u') => {
                            let hi = self.hex4(esc_at)?;
                            let cp = if (0xD800..0xDC00).contains(&hi) {
                                if self.s.get(self.i) != Some(&b'\\')
                                    || self.s.get(self.i + 1) != Some(&b'u')
                                {
                                    return Err(err(esc_at, "unpaired surrogate in \\u escape"));
                                }
                                self.i += 2;
                                let lo = self.hex4(esc_at)?;
                                if !(0xDC00..0xE000).contains(&lo) {
                                    return Err(err(esc_at, "unpaired surrogate in \\u escape"));
                                }
                                0x10000 + ((hi - 0xD800) << 10) + (lo - 0xDC00)
                            } else {
                                hi
                            };
                            let ch = char::from_u32(cp)
                                .ok_or_else(|| err(esc_at, "invalid \\u escape"))?;
                            out.push(ch);
                        }
                        _ => return Err(err(esc_at, "invalid escape in string")),
                    }
                }
                c if c < 0x20 => {
                    return Err(err(
                        self.i,
                        "control character (e.g. a line break) inside a string",
                    ));
                }
                _ => {
                    // Copy one UTF-8 character (the input is valid UTF-8 text).
                    let len = match c {
                        0x00..=0x7F => 1,
                        0xC0..=0xDF => 2,
                        0xE0..=0xEF => 3,
                        _ => 4,
                    };
                    let chunk = self.s.get(self.i..self.i + len).unwrap_or(&[]);
                    match core::str::from_utf8(chunk) {
                        Ok(t) if !t.is_empty() => out.push_str(t),
                        _ => return Err(err(self.i, "invalid text in string")),
                    }
                    self.i += len;
                }
            }
        }
    }

    fn hex4(&mut self, esc_at: usize) -> Result<u32, Fail> {
        let h = self.s.get(self.i..self.i + 4).unwrap_or(&[]);
        let t = core::str::from_utf8(h).unwrap_or("");
        if t.len() != 4 || !t.bytes().all(|b| b.is_ascii_hexdigit()) {
            return Err(err(esc_at, "\\u escape needs four hex digits"));
        }
        self.i += 4;
        u32::from_str_radix(t, 16).map_err(|_| err(esc_at, "bad \\u escape"))
    }
}

/// JSON number grammar: `-? (0 | [1-9][0-9]*) (. [0-9]+)? ([eE] [+-]? [0-9]+)?`.
fn json_number_syntax(b: &[u8]) -> bool {
    let mut i = 0;
    let digits = |i: &mut usize| {
        let s = *i;
        while b.get(*i).is_some_and(|c| c.is_ascii_digit()) {
            *i += 1;
        }
        *i > s
    };
    if b.get(i) == Some(&b'-') {
        i += 1;
    }
    if b.get(i) == Some(&b'0') {
        i += 1;
    } else if !digits(&mut i) {
        return false;
    }
    if b.get(i) == Some(&b'.') {
        i += 1;
        if !digits(&mut i) {
            return false;
        }
    }
    if matches!(b.get(i), Some(b'e') | Some(b'E')) {
        i += 1;
        if matches!(b.get(i), Some(b'+') | Some(b'-')) {
            i += 1;
        }
        if !digits(&mut i) {
            return false;
        }
    }
    i == b.len()
}

fn kind_name(v: &Value) -> &'static str {
    match v {
        Value::Null => "null",
        Value::Bool => "a boolean",
        Value::Num(..) => "a number",
        Value::Str(_) => "a string",
        Value::Arr(_) => "an array",
        Value::Obj(_) => "an object",
    }
}

pub(crate) fn read(s: &str) -> Result<Transcript, Fail> {
    let mut p = P {
        s: s.as_bytes(),
        i: 0,
    };
    let (root, root_at) = p.value(0)?;
    p.ws();
    if p.i < s.len() {
        return Err(err(
            p.i,
            format!("trailing text after the JSON value: {}", p.found()),
        ));
    }
    let segs = match root {
        Value::Arr(items) => items,
        Value::Obj(members) => {
            let mut segs = None;
            for (k, kat, v, vat) in members {
                match (k.as_str(), v) {
                    ("format", Value::Str(f)) if f == FORMAT_NAME => {}
                    ("format", _) => {
                        return Err(err(vat, format!("\"format\" must be \"{FORMAT_NAME}\"")));
                    }
                    ("version", Value::Num(1.0)) => {}
                    ("version", _) => {
                        return Err(err(vat, "unsupported \"version\" (this reader knows 1)"));
                    }
                    ("segments", Value::Arr(items)) => {
                        if segs.is_some() {
                            return Err(err(kat, "duplicate key \"segments\""));
                        }
                        segs = Some(items);
                    }
                    ("segments", other) => {
                        return Err(err(
                            vat,
                            format!("\"segments\" must be an array, found {}", kind_name(&other)),
                        ));
                    }
                    _ => {}
                }
            }
            segs.ok_or_else(|| err(root_at, "no \"segments\" array"))?
        }
        other => {
            return Err(err(
                root_at,
                format!(
                    "expected an object with \"segments\", found {}",
                    kind_name(&other)
                ),
            ));
        }
    };
    let mut items = Vec::with_capacity(segs.len());
    for (n, (v, at)) in segs.into_iter().enumerate() {
        let Value::Obj(members) = v else {
            return Err(err(
                at,
                format!(
                    "segment {} must be an object, found {}",
                    n + 1,
                    kind_name(&v)
                ),
            ));
        };
        let (mut start, mut end, mut label) = (None, None, None);
        for (k, kat, v, vat) in members {
            let slot = match k.as_str() {
                "start" => &mut start,
                "end" => &mut end,
                "label" => {
                    if label.is_some() {
                        return Err(err(kat, "duplicate key \"label\""));
                    }
                    match v {
                        Value::Str(s) => label = Some(s),
                        other => {
                            return Err(err(
                                vat,
                                format!("\"label\" must be a string, found {}", kind_name(&other)),
                            ));
                        }
                    }
                    continue;
                }
                _ => continue,
            };
            if slot.is_some() {
                return Err(err(kat, format!("duplicate key \"{k}\"")));
            }
            match v {
                Value::Num(x) => *slot = Some((x, vat)),
                Value::Null => {
                    return Err(Fail::at(
                        vat,
                        ErrorKind::NotFinite {
                            text: String::from("null"),
                        },
                    ));
                }
                other => {
                    return Err(err(
                        vat,
                        format!(
                            "\"{k}\" must be a number (seconds), found {}",
                            kind_name(&other)
                        ),
                    ));
                }
            }
        }
        let missing = |what: &str| err(at, format!("segment {} has no \"{what}\"", n + 1));
        let (start, start_at) = start.ok_or_else(|| missing("start"))?;
        let (end, end_at) = end.ok_or_else(|| missing("end"))?;
        let label = label.ok_or_else(|| missing("label"))?;
        items.push(Located {
            seg: Segment { start, end, label },
            start_at,
            end_at,
        });
    }
    validate(items, "segment")
}
