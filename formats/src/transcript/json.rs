//! Transcriptions in JSON: the player's own schema and the output of two forced aligners, told
//! apart by their keys. A small JSON parser of our own (no `std` needed) gives every error a line
//! and column; nesting deeper than 32 levels is rejected. Times are seconds throughout.
//!
//! **The player's JSON** (what [`super::Transcript::to_json`] writes):
//!
//! ```json
//! {"format":"visema-transcript","version":1,"segments":[
//! {"start":0,"end":0.093,"label":"ʊ"},
//! {"start":0.093,"end":0.155,"label":"x"}
//! ]}
//! ```
//!
//! `label` is a string (empty for a pause). `format` and `version` are optional (if present they
//! must be `"visema-transcript"` and `1`), other keys are ignored, and a bare array of segment
//! objects is accepted too. An object with a `segments`, `format` or `version` key is read as
//! this schema.
//!
//! **Gentle** (lowerquality/gentle, `align.py` or its web service): an object with `transcript`
//! and `words`, each word
//! `{"case":"success","word":"the","alignedWord":"the","start":0.3,"end":0.53,
//! "phones":[{"phone":"dh_B","duration":0.07},{"phone":"ah_E","duration":0.16}]}`.
//! One segment per phone: the phones follow each other from the word's `start`, each lasting its
//! `duration`; the boundaries (sums of decimals) are rounded to the nearest nanosecond, and one
//! that passes the word's `end` by at most 1 ms is moved back to it (more than 1 ms is an
//! error naming the word). The label is the phone without Gentle's word-position suffix
//! (`_B`, `_I`, `_E`, `_S`), case kept: `dh_B` gives `dh`, `oov_S` gives `oov` (Gentle's
//! phone for a word missing from its dictionary, which no alphabet maps). Words with
//! `"case":"success"` and `"not-found-in-transcript"` (sounds heard but not in the text, e.g.
//! "um", which carry times and phones) are read; words of any other case
//! (`"not-found-in-audio"`: no times) are skipped, and so are words with no `case` and no
//! `start`. A read word needs `start`, `end` (or `duration`) and at least one phone. Gaps
//! between words are pauses. An object with `words` or `transcript` (and no `segments`) is read
//! as this schema; one with only a `transcript` (Gentle aligned nothing) is an empty
//! transcription.
//!
//! **Montreal Forced Aligner** (`mfa align ... --output_format json`): an object with `start`,
//! `end` and `tiers`, an object from tier name to `{"type":"interval","entries":[[start, end,
//! "label"], ...]}`. Tier names are `words` and `phones`, or `<speaker> - words` and
//! `<speaker> - phones` when the file has several speakers. praatio's JSON (`"type":
//! "IntervalTier"`) and its `textgrid_json` variant (`tiers` an array of `{"name", "class",
//! "entries"}`) are read the same way. The tier read is the one named by the tier option (exact
//! name, else case-insensitive), else the one named `phones` (case-insensitive), else the only
//! interval tier whose name ends with `phones`; otherwise the error lists the tiers. A tier
//! whose `type`/`class` is not `interval`/`IntervalTier` (e.g. a point tier) is never chosen.
//! Each entry is a segment (labels trimmed; empty ones are pauses). An object with `tiers` is
//! read as this schema.
//!
//! Any other JSON is an [`ErrorKind::UnknownJsonSchema`] error naming the three schemas.

use super::error::{AlignedWord, ErrorKind, Fail, abridge};
use super::textgrid::named_tier;
use super::{Located, OVERLAP_EPS, Segment, Transcript, validate};
use alloc::boxed::Box;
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

/// A member of a parsed object: key, key offset, value, value offset.
type Member = (String, usize, Value, usize);

/// Which schema an object follows, from its keys.
enum Schema {
    Player,
    Gentle,
    Mfa,
    Unknown,
}

fn schema(members: &[Member]) -> Schema {
    let has = |key: &str| members.iter().any(|m| m.0 == key);
    if has("segments") || has("format") || has("version") {
        Schema::Player
    } else if has("words") || has("transcript") {
        Schema::Gentle
    } else if has("tiers") {
        Schema::Mfa
    } else {
        Schema::Unknown
    }
}

/// The error for JSON that is none of the schemas read, at the root value.
fn unknown_schema(root: &Value, at: usize) -> Fail {
    let found = match root {
        Value::Obj(members) if members.is_empty() => String::from("an empty object"),
        Value::Obj(members) => {
            let mut s = String::from("an object with keys ");
            for (i, m) in members.iter().take(5).enumerate() {
                if i > 0 {
                    s.push_str(", ");
                }
                s.push('"');
                s.push_str(&abridge(&m.0));
                s.push('"');
            }
            if members.len() > 5 {
                s.push_str(", ...");
            }
            s
        }
        other => String::from(kind_name(other)),
    };
    Fail::at(at, ErrorKind::UnknownJsonSchema { found })
}

/// Stores a member's value in its slot; a second occurrence of the key is an error.
fn set<T>(slot: &mut Option<T>, value: T, key: &str, kat: usize) -> Result<(), Fail> {
    if slot.is_some() {
        return Err(err(kat, format!("duplicate key \"{key}\"")));
    }
    *slot = Some(value);
    Ok(())
}

/// A Gentle word as errors name it.
fn aligned_word(index: usize, name: &str, start: f64, end: f64) -> Box<AlignedWord> {
    Box::new(AlignedWord {
        index,
        word: abridge(name),
        start,
        end,
    })
}

/// A time or duration in seconds: a number (`null` is reported as a time that is not finite).
fn seconds(key: &str, v: Value, vat: usize) -> Result<(f64, usize), Fail> {
    match v {
        Value::Num(x) => Ok((x, vat)),
        Value::Null => Err(Fail::at(
            vat,
            ErrorKind::NotFinite {
                text: String::from("null"),
            },
        )),
        other => Err(err(
            vat,
            format!(
                "\"{key}\" must be a number (seconds), found {}",
                kind_name(&other)
            ),
        )),
    }
}

/// A string member.
fn text_of(key: &str, v: Value, vat: usize) -> Result<String, Fail> {
    match v {
        Value::Str(s) => Ok(s),
        other => Err(err(
            vat,
            format!("\"{key}\" must be a string, found {}", kind_name(&other)),
        )),
    }
}

/// Reads JSON text in any of the schemas of the module docs. `tier` chooses the tier of a
/// Montreal Forced Aligner file (ignored by the other schemas).
pub(crate) fn read(s: &str, tier: Option<&str>) -> Result<Transcript, Fail> {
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
    match root {
        Value::Arr(items) => player_segments(items),
        Value::Obj(members) => match schema(&members) {
            Schema::Player => player(members, root_at),
            Schema::Gentle => gentle(members),
            Schema::Mfa => mfa(members, root_at, tier),
            Schema::Unknown => Err(unknown_schema(&Value::Obj(members), root_at)),
        },
        other => Err(unknown_schema(&other, root_at)),
    }
}

/// The player's schema, as an object.
fn player(members: Vec<Member>, root_at: usize) -> Result<Transcript, Fail> {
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
            ("segments", Value::Arr(items)) => set(&mut segs, items, "segments", kat)?,
            ("segments", other) => {
                return Err(err(
                    vat,
                    format!("\"segments\" must be an array, found {}", kind_name(&other)),
                ));
            }
            _ => {}
        }
    }
    player_segments(segs.ok_or_else(|| err(root_at, "no \"segments\" array"))?)
}

/// The player's segment objects.
fn player_segments(segs: Vec<(Value, usize)>) -> Result<Transcript, Fail> {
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
            match k.as_str() {
                "start" => set(&mut start, seconds(&k, v, vat)?, &k, kat)?,
                "end" => set(&mut end, seconds(&k, v, vat)?, &k, kat)?,
                "label" => {
                    if label.is_some() {
                        return Err(err(kat, "duplicate key \"label\""));
                    }
                    label = Some(text_of(&k, v, vat)?);
                }
                _ => {}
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

/// How far (seconds) a Gentle word's phones may run past the word's end before it is an error;
/// up to this much, the phone boundaries are moved back to the word's end.
const GENTLE_OVERRUN: f64 = 1e-3;

/// A time rounded to the nearest nanosecond, which removes the binary noise of summed decimal
/// durations (`0.5 + 0.05` gives `0.55`, as written in the file). Times of 52 days or more (and
/// non-finite ones) are returned as they are. Written without `f64::round`, which `core` lacks.
fn round_ns(t: f64) -> f64 {
    let x = t * 1e9;
    // 4.5e15 < 2^53: the integer part fits an i64 and converts back exactly.
    if !(x > -4.5e15 && x < 4.5e15) {
        return t;
    }
    let whole = x as i64;
    let frac = x - whole as f64;
    let n = if frac >= 0.5 {
        whole + 1
    } else if frac <= -0.5 {
        whole - 1
    } else {
        whole
    };
    n as f64 / 1e9
}

/// A Gentle phone label without its word-position suffix (`dh_B` -> `dh`), trimmed.
fn gentle_phone(label: &str) -> &str {
    let t = label.trim();
    match t.rsplit_once('_') {
        Some((base, "B" | "I" | "E" | "S")) if !base.is_empty() => base,
        _ => t,
    }
}

/// Gentle's output (see the module docs).
fn gentle(members: Vec<Member>) -> Result<Transcript, Fail> {
    let mut words = None;
    for (k, kat, v, vat) in members {
        if k == "words" {
            match v {
                Value::Arr(items) => set(&mut words, items, "words", kat)?,
                other => {
                    return Err(err(
                        vat,
                        format!("\"words\" must be an array, found {}", kind_name(&other)),
                    ));
                }
            }
        }
    }
    let mut items = Vec::new();
    for (n, (w, wat)) in words.unwrap_or_default().into_iter().enumerate() {
        let index = n + 1;
        let Value::Obj(fields) = w else {
            return Err(err(
                wat,
                format!("word {index} must be an object, found {}", kind_name(&w)),
            ));
        };
        let (mut case, mut word, mut aligned) = (None, None, None);
        let (mut start, mut end, mut duration, mut phones) = (None, None, None, None);
        for (k, kat, v, vat) in fields {
            match k.as_str() {
                "case" => set(&mut case, text_of(&k, v, vat)?, &k, kat)?,
                "word" => set(&mut word, text_of(&k, v, vat)?, &k, kat)?,
                "alignedWord" => set(&mut aligned, text_of(&k, v, vat)?, &k, kat)?,
                "start" => set(&mut start, seconds(&k, v, vat)?, &k, kat)?,
                "end" => set(&mut end, seconds(&k, v, vat)?, &k, kat)?,
                "duration" => set(&mut duration, seconds(&k, v, vat)?, &k, kat)?,
                "phones" => {
                    let list = match v {
                        Value::Arr(list) => list,
                        Value::Null => Vec::new(),
                        other => {
                            return Err(err(
                                vat,
                                format!("\"phones\" must be an array, found {}", kind_name(&other)),
                            ));
                        }
                    };
                    set(&mut phones, list, &k, kat)?;
                }
                _ => {}
            }
        }
        let read_it = match case.as_deref() {
            Some("success") | Some("not-found-in-transcript") => true,
            Some(_) => false,
            None => start.is_some(),
        };
        if !read_it {
            continue;
        }
        let name = word.or(aligned).unwrap_or_default();
        let missing = |what: &str| {
            err(
                wat,
                format!(
                    "word {index} (\"{}\") is aligned but has no \"{what}\"",
                    abridge(&name)
                ),
            )
        };
        let (start, _) = start.ok_or_else(|| missing("start"))?;
        let (end, end_at) = match (end, duration) {
            (Some(e), _) => e,
            (None, Some((d, dat))) => (start + d, dat),
            (None, None) => return Err(missing("end")),
        };
        if end < start {
            return Err(Fail::at(
                end_at,
                ErrorKind::EndBeforeStart {
                    what: "word",
                    index,
                    start,
                    end,
                },
            ));
        }
        let phones = phones.unwrap_or_default();
        if phones.is_empty() {
            return Err(Fail::at(
                wat,
                ErrorKind::WordWithoutPhones {
                    word: aligned_word(index, &name, start, end),
                },
            ));
        }
        let (mut t, mut sum) = (start, 0.0f64);
        for (pn, (pv, pat)) in phones.into_iter().enumerate() {
            let Value::Obj(pf) = pv else {
                return Err(err(
                    pat,
                    format!(
                        "phone {} of word {index} must be an object, found {}",
                        pn + 1,
                        kind_name(&pv)
                    ),
                ));
            };
            let (mut label, mut dur) = (None, None);
            for (k, kat, v, vat) in pf {
                match k.as_str() {
                    "phone" => set(&mut label, text_of(&k, v, vat)?, &k, kat)?,
                    "duration" => set(&mut dur, seconds(&k, v, vat)?, &k, kat)?,
                    _ => {}
                }
            }
            let missing = |what: &str| {
                err(
                    pat,
                    format!("phone {} of word {index} has no \"{what}\"", pn + 1),
                )
            };
            let label = label.ok_or_else(|| missing("phone"))?;
            let (d, dat) = dur.ok_or_else(|| missing("duration"))?;
            sum += d;
            let mut e = round_ns(start + sum);
            if e > end + GENTLE_OVERRUN + OVERLAP_EPS {
                return Err(Fail::at(
                    wat,
                    ErrorKind::PhonesOverrunWord {
                        word: aligned_word(index, &name, start, end),
                        phones_end: e,
                    },
                ));
            }
            if e > end {
                e = end;
            }
            items.push(Located {
                seg: Segment {
                    start: t,
                    end: e,
                    label: String::from(gentle_phone(&label)),
                },
                start_at: pat,
                end_at: dat,
            });
            t = e;
        }
    }
    validate(items, "phone")
}

/// One tier of a Montreal Forced Aligner (or praatio) JSON file.
struct MfaTier {
    name: String,
    /// The `type`/`class` as written (`interval` when absent), for messages.
    kind: String,
    interval: bool,
    entries: Vec<(Value, usize)>,
}

/// A tier from its name and its object (`type`/`class`, `entries`; `name` in praatio's
/// `textgrid_json`, where `name` is `None`).
fn mfa_tier(name: Option<String>, v: Value, vat: usize) -> Result<MfaTier, Fail> {
    let Value::Obj(fields) = v else {
        return Err(err(
            vat,
            format!("a tier must be an object, found {}", kind_name(&v)),
        ));
    };
    let (mut kind, mut entries, mut own_name) = (None, None, None);
    for (k, kat, v, vat) in fields {
        match k.as_str() {
            "type" | "class" => set(&mut kind, text_of(&k, v, vat)?, "type", kat)?,
            "name" if name.is_none() => set(&mut own_name, text_of(&k, v, vat)?, &k, kat)?,
            "entries" => match v {
                Value::Arr(list) => set(&mut entries, list, &k, kat)?,
                other => {
                    return Err(err(
                        vat,
                        format!("\"entries\" must be an array, found {}", kind_name(&other)),
                    ));
                }
            },
            _ => {}
        }
    }
    let name = match name.or(own_name) {
        Some(n) => n,
        None => return Err(err(vat, "tier has no \"name\"")),
    };
    let Some(entries) = entries else {
        return Err(err(
            vat,
            format!("tier \"{}\" has no \"entries\" array", abridge(&name)),
        ));
    };
    let kind = kind.unwrap_or_else(|| String::from("interval"));
    let interval =
        kind.eq_ignore_ascii_case("interval") || kind.eq_ignore_ascii_case("IntervalTier");
    Ok(MfaTier {
        name,
        kind,
        interval,
        entries,
    })
}

/// Whether `name` ends with `phones`, ignoring ASCII case.
fn ends_with_phones(name: &str) -> bool {
    let n = name.trim();
    n.len() >= 6
        && n.get(n.len() - 6..)
            .is_some_and(|s| s.eq_ignore_ascii_case("phones"))
}

/// The tier to read (see the module docs).
fn choose_tier(tiers: &[MfaTier], wanted: Option<&str>) -> Result<usize, Fail> {
    let available = || -> Vec<String> {
        tiers
            .iter()
            .map(|t| format!("\"{}\" ({})", t.name, t.kind))
            .collect()
    };
    if let Some(w) = wanted {
        return named_tier(
            tiers.iter().map(|t| (t.name.as_str(), t.interval)),
            w,
            available,
        );
    }
    if let Some(i) = tiers
        .iter()
        .position(|t| t.interval && t.name.trim().eq_ignore_ascii_case("phones"))
    {
        return Ok(i);
    }
    let mut phones = tiers
        .iter()
        .enumerate()
        .filter(|(_, t)| t.interval && ends_with_phones(&t.name));
    match (phones.next(), phones.next()) {
        (Some((i, _)), None) => Ok(i),
        _ => Err(Fail::nowhere(ErrorKind::AmbiguousTier {
            available: available(),
        })),
    }
}

/// The Montreal Forced Aligner's JSON (see the module docs).
fn mfa(members: Vec<Member>, root_at: usize, wanted: Option<&str>) -> Result<Transcript, Fail> {
    let mut tiers_v = None;
    for (k, kat, v, vat) in members {
        if k == "tiers" {
            set(&mut tiers_v, (v, vat), "tiers", kat)?;
        }
    }
    let (tv, tat) = tiers_v.ok_or_else(|| err(root_at, "no \"tiers\""))?;
    let mut tiers = Vec::new();
    match tv {
        Value::Obj(list) => {
            for (name, _, v, vat) in list {
                tiers.push(mfa_tier(Some(name), v, vat)?);
            }
        }
        Value::Arr(list) => {
            for (v, vat) in list {
                tiers.push(mfa_tier(None, v, vat)?);
            }
        }
        other => {
            return Err(err(
                tat,
                format!(
                    "\"tiers\" must be an object (or an array), found {}",
                    kind_name(&other)
                ),
            ));
        }
    }
    let i = choose_tier(&tiers, wanted)?;
    let Some(tier) = tiers.into_iter().nth(i) else {
        return Err(Fail::nowhere(ErrorKind::NoIntervalTier));
    };
    let mut items = Vec::with_capacity(tier.entries.len());
    for (n, (v, at)) in tier.entries.into_iter().enumerate() {
        let bad = || {
            err(
                at,
                format!(
                    "entry {} of tier \"{}\" must be [start, end, \"label\"]",
                    n + 1,
                    abridge(&tier.name)
                ),
            )
        };
        let Value::Arr(parts) = v else {
            return Err(bad());
        };
        let mut parts = parts.into_iter();
        let (Some((s, sat)), Some((e, eat)), Some((l, lat)), None) =
            (parts.next(), parts.next(), parts.next(), parts.next())
        else {
            return Err(bad());
        };
        let (start, start_at) = seconds("start", s, sat)?;
        let (end, end_at) = seconds("end", e, eat)?;
        let label = match l {
            Value::Str(l) => String::from(l.trim()),
            other => {
                return Err(err(
                    lat,
                    format!("the label must be a string, found {}", kind_name(&other)),
                ));
            }
        };
        items.push(Located {
            seg: Segment { start, end, label },
            start_at,
            end_at,
        });
    }
    validate(items, "interval")
}
