//! Praat binary TextGrids ("Save as binary file"). With Praat on PATH, our own TextGrids in
//! `assets/utterances` and the real TextGrids vendored in `testdata/phones` are saved binary by
//! Praat at test time, and the binary reader must give exactly the text reader's transcript
//! (same f64 times, same labels, same tier choice) for each. A hand-written binary file checks
//! the UTF-16 string path and the errors without Praat, and is checked against Praat when
//! present. Without Praat the Praat parts are reported as skipped (`visema_testkit::skip`: on
//! the real stderr, and a failure under `CI=true`).

mod transcript_support;

use transcript_support::{assert_valid_times, seg};

use std::path::{Path, PathBuf};
use std::process::Command;
use visema_formats::transcript::{
    self, ErrorKind, Format, ReadOptions, Transcript, TranscriptError,
};

/// Praat runs here, or what is missing.
fn praat() -> Result<(), visema_testkit::Missing> {
    visema_testkit::tool("praat", &["--version"], "apt-get install praat")
}

/// Runs Praat on a script that reads each `from` and saves it as `cmd` ("Save as binary
/// file" or "Save as text file") to `to`.
fn praat_convert(dir: &Path, pairs: &[(PathBuf, PathBuf)], cmd: &str) {
    let mut script = String::new();
    for (from, to) in pairs {
        script.push_str(&format!(
            "Read from file: \"{}\"\n{cmd}: \"{}\"\nRemove\n",
            from.display(),
            to.display()
        ));
    }
    let path = dir.join("convert.praat");
    std::fs::write(&path, script).expect("script");
    let out = Command::new("praat")
        .arg("--run")
        .arg(&path)
        .output()
        .expect("run praat");
    assert!(
        out.status.success(),
        "praat failed: {}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
}

fn read(bytes: &[u8], name: &str, tier: Option<&str>) -> Result<Transcript, TranscriptError> {
    transcript::read(
        bytes,
        &ReadOptions {
            tier: tier.map(String::from),
            ..ReadOptions::new(name)
        },
    )
}

/// The tier names of a TextGrid (asked of the reader: an unknown tier lists them).
fn tier_names(bytes: &[u8]) -> Vec<String> {
    match read(bytes, "x.TextGrid", Some("\u{1}no such tier")) {
        Err(TranscriptError {
            kind: ErrorKind::TierNotFound { available, .. },
            ..
        }) => available
            .iter()
            .filter_map(|a| {
                a.strip_prefix('"')?
                    .rsplit_once("\" (")
                    .map(|(n, _)| n.to_string())
            })
            .collect(),
        other => panic!("expected TierNotFound, got {other:?}"),
    }
}

fn text_grids() -> Vec<PathBuf> {
    let mut out = visema_testkit::asset_files("utterances", "TextGrid");
    // Every folder is in the repository: one that cannot be listed is a failure, not fewer files.
    let mut add = |dir: PathBuf| {
        let rd = std::fs::read_dir(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
        let mut v: Vec<PathBuf> = rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|e| e == "TextGrid"))
            .collect();
        v.sort();
        out.extend(v);
    };
    let corpus = transcript_support::corpus_phones();
    let rd = std::fs::read_dir(&corpus).expect("the corpus folder lists");
    let mut subs: Vec<PathBuf> = rd.filter_map(|e| e.ok().map(|e| e.path())).collect();
    subs.sort();
    for s in subs {
        add(s);
    }
    out
}

#[test]
fn praat_binary_files_read_exactly_as_their_text() {
    let grids = text_grids();
    assert!(
        grids.len() >= 4,
        "our own assets/utterances TextGrids are missing"
    );
    visema_testkit::require!(
        "Praat's binary TextGrids of the corpus read as their text",
        praat()
    );
    let dir = visema_testkit::scratch("tgbin-praat");
    let pairs: Vec<(PathBuf, PathBuf)> = grids
        .iter()
        .enumerate()
        .map(|(i, g)| (g.clone(), dir.join(format!("{i}.bin"))))
        .collect();
    // Praat reading our TextGrids at all also checks that they are valid Praat files.
    praat_convert(&dir, &pairs, "Save as binary file");
    let mut compared = 0;
    for (text_path, bin_path) in &pairs {
        let text = std::fs::read(text_path).expect("text");
        let bin = std::fs::read(bin_path).expect("binary");
        assert!(bin.starts_with(b"ooBinaryFile"), "{}", bin_path.display());
        let name = text_path.display().to_string();
        // Default tier choice, then every tier by name: same transcript or same error.
        let mut tiers: Vec<Option<String>> = vec![None];
        tiers.extend(tier_names(&text).into_iter().map(Some));
        assert_eq!(tier_names(&bin), tier_names(&text), "{name}");
        for tier in &tiers {
            let t = read(&text, &name, tier.as_deref());
            let b = read(&bin, &name, tier.as_deref());
            match (&t, &b) {
                (Ok(t), Ok(b)) => {
                    assert!(!t.segments.is_empty(), "{name}");
                    assert_eq!(t, b, "{name} tier {tier:?}");
                    compared += 1;
                }
                (Err(te), Err(be)) => assert_eq!(te.kind, be.kind, "{name} tier {tier:?}"),
                _ => panic!("{name} tier {tier:?}: text {t:?} vs binary {b:?}"),
            }
        }
        // Detection needs no extension.
        assert_eq!(
            transcript::detect_format(&bin, "noext"),
            Some(Format::TextGrid)
        );
    }
    assert!(compared >= grids.len(), "compared {compared} tiers");
    // Truncating a real Praat file anywhere is an error at line 1, never a panic.
    let bin = std::fs::read(&pairs[0].1).expect("binary");
    for n in 0..bin.len() {
        let e = read(&bin[..n], "cut.TextGrid", None).expect_err("truncated");
        assert!(e.pos.is_some_and(|p| p.line == 1), "{n}: {e}");
    }
    let _ = std::fs::remove_dir_all(&dir);
}

/// Binary-file writing helpers, from the layout documented in `textgrid_binary.rs`.
fn w8(out: &mut Vec<u8>, s: &str) {
    out.push(s.len() as u8);
    out.extend_from_slice(s.as_bytes());
}

fn w16(out: &mut Vec<u8>, s: &str) {
    if s.is_ascii() {
        out.extend_from_slice(&(s.len() as u16).to_be_bytes());
        out.extend_from_slice(s.as_bytes());
    } else {
        out.extend_from_slice(&[0xFF, 0xFF]);
        out.extend_from_slice(&(s.chars().count() as u16).to_be_bytes());
        for u in s.encode_utf16() {
            out.extend_from_slice(&u.to_be_bytes());
        }
    }
}

fn f64be(out: &mut Vec<u8>, v: f64) {
    out.extend_from_slice(&v.to_be_bytes());
}

fn i32be(out: &mut Vec<u8>, v: i32) {
    out.extend_from_slice(&v.to_be_bytes());
}

/// A tier's header: its class, its name, its time span (0 to 0.5 s, the grid's) and how many
/// intervals or points follow.
fn tier_header(out: &mut Vec<u8>, class: &str, name: &str, count: i32) {
    w8(out, class);
    w16(out, name);
    f64be(out, 0.0);
    f64be(out, 0.5);
    i32be(out, count);
}

/// A TextGrid with a word tier, a point tier and a phone tier (not first, to test the
/// choice), whose labels need UTF-16: a combining tilde and a character beyond U+FFFF.
fn hand_made() -> Vec<u8> {
    let mut b = b"ooBinaryFile".to_vec();
    w8(&mut b, "TextGrid");
    f64be(&mut b, 0.0);
    f64be(&mut b, 0.5);
    b.push(1);
    i32be(&mut b, 3);
    // Tier 1: words.
    tier_header(&mut b, "IntervalTier", "words", 1);
    f64be(&mut b, 0.0);
    f64be(&mut b, 0.5);
    w16(&mut b, "mãe");
    // Tier 2: points.
    tier_header(&mut b, "TextTier", "accents", 1);
    f64be(&mut b, 0.25);
    w16(&mut b, "H*");
    // Tier 3: phones.
    tier_header(&mut b, "IntervalTier", "phones", 4);
    for (s, e, l) in [
        (0.0, 0.1, "m"),
        (0.1, 0.3, "ɐ̃"),
        (0.3, 0.4, " 𝄞j "),
        (0.4, 0.5, ""),
    ] {
        f64be(&mut b, s);
        f64be(&mut b, e);
        w16(&mut b, l);
    }
    b
}

#[test]
fn hand_made_binary_with_utf16_labels_and_tier_choice() {
    let b = hand_made();
    let t = read(&b, "h.TextGrid", None).expect("hand-made");
    assert_eq!(
        t.segments,
        vec![
            seg(0.0, 0.1, "m"),
            seg(0.1, 0.3, "ɐ̃"),
            seg(0.3, 0.4, "𝄞j"),
            seg(0.4, 0.5, ""),
        ]
    );
    let w = read(&b, "h.TextGrid", Some("WORDS")).expect("words");
    assert_eq!(w.segments, vec![seg(0.0, 0.5, "mãe")]);
    let e = read(&b, "h.TextGrid", Some("accents")).expect_err("point tier");
    assert!(matches!(e.kind, ErrorKind::NotAnIntervalTier { .. }), "{e}");
    let e = read(&b, "h.TextGrid", Some("tones")).expect_err("no tier");
    assert!(
        matches!(&e.kind, ErrorKind::TierNotFound { available, .. } if available.len() == 3),
        "{e}"
    );
    // Without a phone-named tier and with two interval tiers: ambiguous, as in text.
    let renamed = {
        let mut r = b.clone();
        let at = r.windows(6).rposition(|w| w == b"phones").expect("fixture");
        r[at..at + 6].copy_from_slice(b"sounds");
        r
    };
    let e = read(&renamed, "h.TextGrid", None).expect_err("ambiguous");
    assert!(matches!(e.kind, ErrorKind::AmbiguousTier { .. }), "{e}");

    visema_testkit::require!("the hand-made binary TextGrid against Praat's own", praat());
    // Praat reads the hand-made file; its text version reads the same through the text reader.
    let dir = visema_testkit::scratch("tgbin-hand");
    let bin = dir.join("hand.TextGrid");
    std::fs::write(&bin, &b).expect("write");
    let txt = dir.join("hand-text.TextGrid");
    praat_convert(&dir, &[(bin.clone(), txt.clone())], "Save as text file");
    let text = std::fs::read(&txt).expect("text");
    assert_eq!(read(&text, "hand-text.TextGrid", None).expect("text"), t);
    // And Praat's own binary of it is byte for byte the hand-made one.
    let again = dir.join("again.TextGrid");
    praat_convert(&dir, &[(txt, again.clone())], "Save as binary file");
    assert_eq!(std::fs::read(&again).expect("again"), b);
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn truncation_at_every_length_is_an_error_with_its_byte_position() {
    let b = hand_made();
    for n in 0..b.len() {
        let e = read(&b[..n], "cut.TextGrid", None).expect_err("truncated");
        let pos = e.pos.expect("position");
        assert_eq!(pos.line, 1, "{n}: {e}");
        // The position is at or before the cut: where the cut-off value starts.
        assert!(pos.column as usize <= n + 1, "{n}: {e}");
        assert!(e.to_string().starts_with("cut.TextGrid:1:"), "{e}");
        if n >= 12 {
            assert!(
                matches!(e.kind, ErrorKind::UnexpectedEof { .. }),
                "{n}: {e}"
            );
        }
    }
    // Cut right after the first interval's start time: the message names the interval's end.
    let first = 12 + 9 + 16 + 1 + 4 + 13 + 7 + 16 + 4;
    let e = read(&b[..first + 8], "cut.TextGrid", Some("words")).expect_err("cut");
    assert_eq!(
        e.to_string(),
        format!(
            "cut.TextGrid:1:{}: unexpected end of file: expected interval xmax",
            first + 9
        )
    );
}

#[test]
fn corrupt_values_are_typed_errors_at_their_offset() {
    let b = hand_made();
    let err = |m: &[u8]| read(m, "c.TextGrid", None).expect_err("corrupt");
    let col = |e: &TranscriptError| e.pos.map(|p| p.column as usize - 1);
    // Not a TextGrid class.
    let mut m = b.clone();
    m[13..21].copy_from_slice(b"TextGrap");
    let e = err(&m);
    assert!(matches!(e.kind, ErrorKind::BadHeader { .. }) && col(&e) == Some(12));
    // A bad <exists> byte.
    let mut m = b.clone();
    m[37] = 7;
    let e = err(&m);
    assert!(
        matches!(e.kind, ErrorKind::Expected { .. }) && col(&e) == Some(37),
        "{e}"
    );
    // A negative tier count.
    let mut m = b.clone();
    m[38..42].copy_from_slice(&(-1i32).to_be_bytes());
    assert!(matches!(err(&m).kind, ErrorKind::BadCount { .. }));
    // A huge interval count: an end-of-file error, not an allocation.
    let mut m = b.clone();
    let at = m.windows(6).rposition(|w| w == b"phones").expect("fixture") + 6 + 16;
    m[at..at + 4].copy_from_slice(&i32::MAX.to_be_bytes());
    assert!(matches!(err(&m).kind, ErrorKind::UnexpectedEof { .. }));
    // An unknown tier class.
    let mut m = b.clone();
    m[43..55].copy_from_slice(b"IntervalTeer");
    let e = err(&m);
    assert!(
        matches!(e.kind, ErrorKind::Expected { .. }) && col(&e) == Some(42),
        "{e}"
    );
    // Bytes after the last tier.
    let mut m = b.clone();
    m.push(0);
    let e = err(&m);
    assert!(matches!(e.kind, ErrorKind::Expected { .. }) && col(&e) == Some(b.len()));
    // A lone surrogate in a UTF-16 label.
    let mut m = b.clone();
    let at = m
        .windows(2)
        .position(|w| w == [0xD8, 0x34])
        .expect("fixture");
    m[at + 2..at + 4].copy_from_slice(&[0x00, 0x41]);
    let e = err(&m);
    assert!(matches!(e.kind, ErrorKind::InvalidUtf16 { .. }) && col(&e) == Some(at + 2));
    // A NaN time is reported like the text reader's.
    let mut m = b.clone();
    let phones = m.windows(6).rposition(|w| w == b"phones").expect("fixture");
    let t = phones + 6 + 16 + 4 + 8;
    m[t..t + 8].copy_from_slice(&f64::NAN.to_be_bytes());
    let e = err(&m);
    assert!(
        matches!(e.kind, ErrorKind::NotFinite { .. }) && col(&e) == Some(t),
        "{e}"
    );
    // Intervals out of order are validated like text ones.
    // (the second interval, 0.1 to 0.3 s, made to end at 0.05 s).
    let mut m = b.clone();
    m[t + 19..t + 27].copy_from_slice(&0.05f64.to_be_bytes());
    assert!(matches!(err(&m).kind, ErrorKind::EndBeforeStart { .. }));
    // A binary file read as another format says so.
    let e = transcript::read(
        &b,
        &ReadOptions {
            format: Some(Format::Json),
            ..ReadOptions::new("x.json")
        },
    )
    .expect_err("forced format");
    assert!(matches!(e.kind, ErrorKind::BinaryTextGrid));
}

#[test]
fn byte_mutations_never_panic_and_what_reads_is_valid() {
    let b = hand_made();
    let mut state = 0x1234_5678_9ABC_DEF0u64;
    let mut next = || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for i in 0..5000 {
        let mut m = b.clone();
        for _ in 0..1 + next() % 4 {
            let at = (next() % m.len() as u64) as usize;
            match next() % 4 {
                0 => m[at] = next() as u8,
                1 => m[at] ^= 1 << (next() % 8),
                2 => {
                    m.remove(at);
                }
                _ => m.insert(at, [0xFF, 0x00, 0x7F, 0xD8][(next() % 4) as usize]),
            }
        }
        if !m.starts_with(b"ooBinaryFile") {
            continue;
        }
        let r = std::panic::catch_unwind(|| read(&m, "m.TextGrid", None));
        match r {
            Err(_) => panic!("mutation {i} panicked"),
            Ok(Ok(t)) => assert_valid_times(&t, &format!("mutation {i}")),
            Ok(Err(e)) => assert!(e.to_string().starts_with("m.TextGrid"), "{e}"),
        }
    }
}
