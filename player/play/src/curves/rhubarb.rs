//! Rhubarb Lip Sync's mouth cues, in the three text formats its documentation specifies (TSV,
//! JSON, XML), so that the importers written for Rhubarb (Moho, Spine, After Effects, Godot...)
//! read our animation.
//!
//! **Shapes** (Rhubarb's A–F basic, G H X extended): each unit of speech gets one shape from its
//! context viseme ([`shape_of`]); the cue of a unit runs from halfway between the previous
//! unit's release and its target to halfway between its release and the next unit's target (the
//! shape shown is the one whose target is nearest in time); equal neighbours merge.
//!
//! | our viseme / phone | shape |
//! |---|---|
//! | pause (`rest`) | X (idle) |
//! | bilabial closure (p b m) | A (lips closed) |
//! | labiodental contact (f v) | G (upper teeth on the lower lip) |
//! | l ʎ lasting 70 ms or more | H (tongue raised behind the teeth) |
//! | a vowel with rounding ≥ 0.4: chin down ≤ 4 mm (u ʊ w) / more (o ɔ) | F / E |
//! | an unrounded vowel with chin down ≥ 9 mm (a) | D |
//! | an unrounded vowel with chin down ≥ 4.5 mm (ɛ e ɐ) | C |
//! | another vowel (i ɪ j) | B |
//! | a consonant in a rounded context (rounding ≥ 0.6: k3 l3 ʃ2 ...) | F |
//! | a consonant with the jaw lowered for /a/ (chin ≥ 5 mm: t2 k2 l2 ...) | C |
//! | another consonant | B (teeth together, lips slightly apart) |
//!
//! Rounding and chin drop as in [`super::oculus`]. Shapes left out with `--extended-shapes`
//! become Rhubarb's own nearest basic shape: G → A, H → C, X → A.
//!
//! **Times** are centiseconds, as Rhubarb's: every boundary is rounded to 0.01 s, the end is the
//! duration truncated to 0.01 s, cues are contiguous from 0.00 s to the end, and a cue that
//! rounds to nothing is dropped.

use visema_formats::lang::{ClassKind, LanguageTable, Viseme};
use visema_player::{Player, Stream};

use super::CurvesError;
use super::oculus::{chin_down, rounding};

/// One mouth cue: a shape from `start_cs` to `end_cs` (centiseconds).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Cue {
    /// Start, 0.01 s.
    pub start_cs: u32,
    /// End, 0.01 s.
    pub end_cs: u32,
    /// `A`..`H` or `X`.
    pub shape: char,
}

/// A Rhubarb result: the sound file's path, the duration and the contiguous cues.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Animation {
    /// The recording's path (empty when there is none).
    pub sound_file: String,
    /// Duration, 0.01 s.
    pub duration_cs: u32,
    /// Contiguous cues from 0 to `duration_cs`.
    pub cues: Vec<Cue>,
}

/// Which extended shapes (G, H, X) may appear, as Rhubarb's `--extendedShapes`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Extended {
    /// G allowed.
    pub g: bool,
    /// H allowed.
    pub h: bool,
    /// X allowed.
    pub x: bool,
}

impl Default for Extended {
    fn default() -> Self {
        Extended {
            g: true,
            h: true,
            x: true,
        }
    }
}

impl Extended {
    /// Parses an `--extended-shapes` value (`GHX`, `GX`, `` ...).
    pub fn parse(s: &str) -> Result<Extended, CurvesError> {
        let mut e = Extended {
            g: false,
            h: false,
            x: false,
        };
        for c in s.chars() {
            match c.to_ascii_uppercase() {
                'G' => e.g = true,
                'H' => e.h = true,
                'X' => e.x = true,
                _ => return Err(CurvesError::ExtendedShapes(s.to_string())),
            }
        }
        Ok(e)
    }

    /// A shape, or Rhubarb's basic replacement when it is left out.
    pub fn apply(self, shape: char) -> char {
        match shape {
            'G' if !self.g => 'A',
            'H' if !self.h => 'C',
            'X' if !self.x => 'A',
            s => s,
        }
    }
}

/// The shape of one unit: viseme `v` (`None` = pause) of phone `phone` lasting `dur_s`.
pub fn shape_of(table: &LanguageTable, v: Option<&Viseme>, phone: &str, dur_s: f64) -> char {
    let Some(v) = v else { return 'X' };
    if v.closure {
        return 'A';
    }
    if v.aperture_mm.is_some() {
        return 'G';
    }
    if matches!(phone, "l" | "ʎ" | "ɫ") && dur_s >= 0.07 {
        return 'H';
    }
    let chin = chin_down(v);
    let round = rounding(v);
    let vowel = table
        .class_of(phone)
        .and_then(|c| table.classes.get(usize::from(c.0)))
        .map(|c| c.kind == ClassKind::Vowel)
        .unwrap_or_else(|| visema_formats::phone::is_vowel(phone));
    if vowel {
        if round >= 0.4 {
            if chin <= 4.0 { 'F' } else { 'E' }
        } else if chin >= 9.0 {
            'D'
        } else if chin >= 4.5 {
            'C'
        } else {
            'B'
        }
    } else if round >= 0.6 {
        'F'
    } else if chin >= 5.0 {
        'C'
    } else {
        'B'
    }
}

/// The cues of a stream lasting `duration_s` (module docs).
pub fn cues(
    player: &Player,
    stream: &Stream,
    duration_s: f64,
    extended: Extended,
    sound_file: &str,
) -> Animation {
    let table = player.table();
    // (target, release, shape) of every unit, in time order.
    let mut units: Vec<(f64, f64, char)> = Vec::new();
    for tv in stream.visemes() {
        let v = table
            .viseme_index(tv.viseme)
            .and_then(|i| table.visemes.get(usize::from(i.0)));
        let s = extended.apply(shape_of(table, v, tv.phone, tv.end_s - tv.start_s));
        units.push((tv.target_s, tv.release_s.max(tv.target_s), s));
    }
    let end_cs = (duration_s.max(0.0) * 100.0 + 1e-9)
        .floor()
        .min(u32::MAX as f64) as u32;
    let idle = extended.apply('X');
    let mut cues: Vec<Cue> = Vec::new();
    let cs = |t: f64| (t * 100.0).round().clamp(0.0, end_cs as f64) as u32;
    for (k, &(target, release, shape)) in units.iter().enumerate() {
        let from = match k {
            0 => 0.0,
            _ => 0.5 * (units[k - 1].1 + target),
        };
        let to = match units.get(k + 1) {
            Some(n) => 0.5 * (release + n.0),
            None => duration_s,
        };
        push(&mut cues, cs(from), cs(to), shape);
    }
    // Whatever the units do not cover (no phones, or audio longer than the speech) is idle.
    let covered = cues.last().map_or(0, |c| c.end_cs);
    if covered < end_cs || cues.is_empty() {
        push(&mut cues, covered, end_cs, idle);
    }
    if cues.is_empty() {
        // Rhubarb's own rule: at least one (zero-length) cue.
        cues.push(Cue {
            start_cs: 0,
            end_cs: 0,
            shape: idle,
        });
    }
    Animation {
        sound_file: sound_file.to_string(),
        duration_cs: end_cs,
        cues,
    }
}

/// Appends a cue after the last (clipped to start where it ends), merging an equal shape.
fn push(cues: &mut Vec<Cue>, start_cs: u32, end_cs: u32, shape: char) {
    let start_cs = cues.last().map_or(start_cs, |c| c.end_cs);
    if end_cs <= start_cs {
        return;
    }
    match cues.last_mut() {
        Some(c) if c.shape == shape => c.end_cs = end_cs,
        _ => cues.push(Cue {
            start_cs,
            end_cs,
            shape,
        }),
    }
}

/// Centiseconds as Rhubarb writes times: seconds with two decimals.
fn time(cs: u32) -> String {
    format!("{}.{:02}", cs / 100, cs % 100)
}

fn xml_escape(s: &str, attribute: bool) -> String {
    let mut o = String::new();
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' if attribute => o.push_str("&quot;"),
            c => o.push(c),
        }
    }
    o
}

/// Rhubarb's TSV: one `start<TAB>shape` line per cue, then the end time with the closed
/// mouth (X, or A without X).
pub fn to_tsv(a: &Animation, extended: Extended) -> String {
    let mut s = String::new();
    for c in &a.cues {
        s.push_str(&format!("{}\t{}\n", time(c.start_cs), c.shape));
    }
    s.push_str(&format!(
        "{}\t{}\n",
        time(a.duration_cs),
        extended.apply('X')
    ));
    s
}

/// Rhubarb's JSON: `metadata` (`soundFile`, `duration`) and contiguous `mouthCues`, laid out
/// as Rhubarb lays them out.
pub fn to_json(a: &Animation) -> String {
    let mut s = String::from("{\n  \"metadata\": {\n");
    s.push_str(&format!(
        "    \"soundFile\": {},\n    \"duration\": {}\n  }},\n  \"mouthCues\": [\n",
        // serde_json writes the string literal, quotes and escapes included.
        serde_json::Value::from(a.sound_file.as_str()),
        time(a.duration_cs)
    ));
    let cues: Vec<String> = a
        .cues
        .iter()
        .map(|c| {
            format!(
                "    {{ \"start\": {}, \"end\": {}, \"value\": \"{}\" }}",
                time(c.start_cs),
                time(c.end_cs),
                c.shape
            )
        })
        .collect();
    s.push_str(&cues.join(",\n"));
    s.push_str("\n  ]\n}\n");
    s
}

/// Rhubarb's XML: `rhubarbResult` with `metadata` and `mouthCues`, two-space indentation.
pub fn to_xml(a: &Animation) -> String {
    let mut s = String::from("<?xml version=\"1.0\" encoding=\"utf-8\"?>\n<rhubarbResult>\n");
    s.push_str(&format!(
        "  <metadata>\n    <soundFile>{}</soundFile>\n    <duration>{}</duration>\n  </metadata>\n  <mouthCues>\n",
        xml_escape(&a.sound_file, false),
        time(a.duration_cs)
    ));
    for c in &a.cues {
        s.push_str(&format!(
            "    <mouthCue start=\"{}\" end=\"{}\">{}</mouthCue>\n",
            time(c.start_cs),
            time(c.end_cs),
            c.shape
        ));
    }
    s.push_str("  </mouthCues>\n</rhubarbResult>\n");
    s
}

// ---- reading back (what an importer does; the round-trip tests use it) ----

fn bad(what: impl Into<String>) -> CurvesError {
    CurvesError::Parse(what.into())
}

/// A time in seconds as centiseconds.
fn parse_time(s: &str) -> Result<u32, CurvesError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| bad(format!("{s:?} is not a time")))?;
    if !(0.0..4.0e7).contains(&v) {
        return Err(bad(format!("time {s} out of range")));
    }
    Ok((v * 100.0).round() as u32)
}

fn parse_shape(s: &str) -> Result<char, CurvesError> {
    let mut it = s.trim().chars();
    match (it.next(), it.next()) {
        (Some(c @ ('A'..='H' | 'X')), None) => Ok(c),
        _ => Err(bad(format!("{s:?} is not a Rhubarb shape (A-H, X)"))),
    }
}

/// Checks contiguity from 0 to the duration.
fn checked(a: Animation) -> Result<Animation, CurvesError> {
    let mut at = 0;
    for c in &a.cues {
        if c.start_cs != at || c.end_cs < c.start_cs {
            return Err(bad(format!(
                "mouth cues are not contiguous at {}",
                time(c.start_cs)
            )));
        }
        at = c.end_cs;
    }
    if at != a.duration_cs {
        return Err(bad(format!(
            "the last cue ends at {}, not at the duration {}",
            time(at),
            time(a.duration_cs)
        )));
    }
    Ok(a)
}

/// Reads Rhubarb's TSV (the sound file is not in it).
pub fn from_tsv(text: &str) -> Result<Animation, CurvesError> {
    let mut rows = Vec::new();
    for line in text.lines().filter(|l| !l.trim().is_empty()) {
        let (t, s) = line
            .split_once('\t')
            .ok_or_else(|| bad(format!("{line:?} is not 'time<TAB>shape'")))?;
        rows.push((parse_time(t)?, parse_shape(s)?));
    }
    let (&(end, _), cues) = rows
        .split_last()
        .ok_or_else(|| bad("no lines (the last line marks the end)"))?;
    let mut out = Vec::new();
    for (k, &(start, shape)) in cues.iter().enumerate() {
        let next = cues.get(k + 1).map_or(end, |r| r.0);
        out.push(Cue {
            start_cs: start,
            end_cs: next,
            shape,
        });
    }
    checked(Animation {
        sound_file: String::new(),
        duration_cs: end,
        cues: out,
    })
}

/// Removes commas that come right before a closing bracket (outside strings): Rhubarb's
/// documentation shows one after the last cue.
fn strip_trailing_commas(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut in_str = false;
    let mut escaped = false;
    let chars: Vec<char> = text.chars().collect();
    for (i, &c) in chars.iter().enumerate() {
        if in_str {
            out.push(c);
            if escaped {
                escaped = false;
            } else if c == '\\' {
                escaped = true;
            } else if c == '"' {
                in_str = false;
            }
            continue;
        }
        if c == '"' {
            in_str = true;
        }
        if c == ',' {
            let next = chars[i + 1..].iter().find(|c| !c.is_whitespace());
            if matches!(next, Some(']') | Some('}')) {
                continue;
            }
        }
        out.push(c);
    }
    out
}

/// Reads Rhubarb's JSON.
pub fn from_json(text: &str) -> Result<Animation, CurvesError> {
    let v: serde_json::Value = serde_json::from_str(&strip_trailing_commas(text))
        .map_err(|e| bad(format!("not JSON: {e}")))?;
    let num = |v: &serde_json::Value, what: &str| -> Result<u32, CurvesError> {
        let x = v
            .as_f64()
            .ok_or_else(|| bad(format!("{what} is not a number")))?;
        parse_time(&x.to_string())
    };
    let meta = &v["metadata"];
    let sound_file = meta["soundFile"]
        .as_str()
        .ok_or_else(|| bad("metadata.soundFile is missing"))?
        .to_string();
    let duration_cs = num(&meta["duration"], "metadata.duration")?;
    let list = v["mouthCues"]
        .as_array()
        .ok_or_else(|| bad("mouthCues is missing"))?;
    let mut cues = Vec::new();
    for c in list {
        cues.push(Cue {
            start_cs: num(&c["start"], "start")?,
            end_cs: num(&c["end"], "end")?,
            shape: parse_shape(c["value"].as_str().unwrap_or(""))?,
        });
    }
    checked(Animation {
        sound_file,
        duration_cs,
        cues,
    })
}

fn xml_unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&quot;", "\"")
        .replace("&apos;", "'")
        .replace("&amp;", "&")
}

/// The text between `<tag>` and `</tag>`, the first after `from`.
fn element<'a>(text: &'a str, tag: &str) -> Option<&'a str> {
    let open = format!("<{tag}>");
    let close = format!("</{tag}>");
    let a = text.find(&open)? + open.len();
    let b = a + text[a..].find(&close)?;
    Some(&text[a..b])
}

/// An attribute's value inside one start tag.
fn attribute<'a>(tag: &'a str, name: &str) -> Option<&'a str> {
    let mut rest = tag;
    while let Some(i) = rest.find(name) {
        let after = rest[i + name.len()..].trim_start();
        let before_ok = i == 0 || rest[..i].ends_with(char::is_whitespace);
        if before_ok && let Some(v) = after.strip_prefix('=') {
            let v = v.trim_start();
            let q = v.chars().next()?;
            if q == '"' || q == '\'' {
                let end = v[1..].find(q)?;
                return Some(&v[1..1 + end]);
            }
        }
        rest = &rest[i + name.len()..];
    }
    None
}

/// Reads Rhubarb's XML.
pub fn from_xml(text: &str) -> Result<Animation, CurvesError> {
    let root = element(text, "rhubarbResult").ok_or_else(|| bad("no <rhubarbResult>"))?;
    let meta = element(root, "metadata").ok_or_else(|| bad("no <metadata>"))?;
    let sound_file = xml_unescape(element(meta, "soundFile").unwrap_or(""));
    let duration_cs = parse_time(element(meta, "duration").ok_or_else(|| bad("no <duration>"))?)?;
    let list = element(root, "mouthCues").ok_or_else(|| bad("no <mouthCues>"))?;
    let mut cues = Vec::new();
    let mut rest = list;
    while let Some(i) = rest.find("<mouthCue") {
        let tag_end = rest[i..]
            .find('>')
            .ok_or_else(|| bad("unterminated <mouthCue>"))?;
        let tag = &rest[i..i + tag_end];
        let body_start = i + tag_end + 1;
        let close = rest[body_start..]
            .find("</mouthCue>")
            .ok_or_else(|| bad("no </mouthCue>"))?;
        let attr = |n: &str| attribute(tag, n).ok_or_else(|| bad(format!("<mouthCue> has no {n}")));
        cues.push(Cue {
            start_cs: parse_time(&xml_unescape(attr("start")?))?,
            end_cs: parse_time(&xml_unescape(attr("end")?))?,
            shape: parse_shape(&rest[body_start..body_start + close])?,
        });
        rest = &rest[body_start + close..];
    }
    checked(Animation {
        sound_file,
        duration_cs,
        cues,
    })
}
