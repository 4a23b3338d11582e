//! Every real transcription vendored in `testdata/phones` parses, with segment counts and
//! first/last times pinned from the files themselves (read with grep/wc when these tests were
//! written).

mod transcript_support;

use std::path::PathBuf;
use visema_formats::transcript::{self, ErrorKind, Format, ReadOptions, Transcript};

fn phones_dir() -> PathBuf {
    transcript_support::corpus_phones()
}

use transcript_support::read_corpus as read;

/// (file, tier, segment count, first start s, last end s).
const PINNED: &[(&str, Option<&str>, usize, f64, f64)] = &[
    ("espeak-ptbr/ptbr01.TextGrid", None, 25, 0.0, 1.879),
    ("espeak-ptbr/ptbr02.TextGrid", None, 16, 0.0, 1.206),
    ("espeak-ptbr/ptbr03.TextGrid", None, 26, 0.0, 1.832),
    ("espeak-ptbr/ptbr04.TextGrid", None, 22, 0.0, 1.911),
    ("espeak-ptbr/ptbr05.TextGrid", None, 24, 0.0, 1.793),
    ("espeak-ptbr/ptbr06.TextGrid", None, 24, 0.0, 1.792),
    ("espeak-ptbr/ptbr07.TextGrid", None, 39, 0.0, 3.168),
    ("espeak-ptbr/ptbr08.TextGrid", None, 27, 0.0, 1.799),
    ("espeak-ptbr/ptbr09.TextGrid", None, 28, 0.0, 2.169),
    ("espeak-ptbr/ptbr10.TextGrid", None, 30, 0.0, 2.324),
    ("espeak-ptbr/ptbr11.TextGrid", None, 32, 0.0, 2.539),
    ("espeak-ptbr/ptbr12.TextGrid", None, 32, 0.0, 2.543),
    ("espeak-ptbr/ptbr13.TextGrid", None, 28, 0.0, 2.039),
    ("espeak-ptbr/ptbr14.TextGrid", None, 33, 0.0, 2.606),
    ("espeak-ptbr/ptbr01.tsv", None, 26, 0.0, 1.879),
    ("espeak-ptbr/ptbr02.tsv", None, 16, 0.038, 1.206),
    ("espeak-ptbr/ptbr03.tsv", None, 28, 0.0, 1.832),
    ("espeak-ptbr/ptbr04.tsv", None, 23, 0.0, 1.911),
    ("espeak-ptbr/ptbr05.tsv", None, 25, 0.0, 1.793),
    ("espeak-ptbr/ptbr06.tsv", None, 25, 0.0, 1.792),
    ("espeak-ptbr/ptbr07.tsv", None, 39, 0.011, 3.168),
    ("espeak-ptbr/ptbr08.tsv", None, 28, 0.0, 1.799),
    ("espeak-ptbr/ptbr09.tsv", None, 29, 0.0, 2.169),
    ("espeak-ptbr/ptbr10.tsv", None, 30, 0.011, 2.324),
    ("espeak-ptbr/ptbr11.tsv", None, 33, 0.012, 2.539),
    ("espeak-ptbr/ptbr12.tsv", None, 35, 0.048, 2.543),
    ("espeak-ptbr/ptbr13.tsv", None, 29, 0.0, 2.039),
    ("espeak-ptbr/ptbr14.tsv", None, 35, 0.011, 2.606),
    ("hts-lab-en/arctic_a0009_phone.lab", None, 40, 0.0, 3.075),
    ("hts-lab-en/arctic_a0009_state.lab", None, 40, 0.0, 3.075),
    ("mfa-en/mfa_michael.TextGrid", None, 18, 0.0, 1.358685),
    ("mfa-en/short_segments.TextGrid", None, 7, 0.0, 1.0),
    ("mfa-en/vietnamese_utf16.TextGrid", None, 3, 0.0, 1.0),
    (
        "praatio-en/bobby_phones.TextGrid",
        None,
        15,
        0.0124716553288,
        1.194625,
    ),
    (
        "praatio-en/bobby_words.TextGrid",
        Some("word"),
        6,
        0.0124716553288,
        1.18979591837,
    ),
    (
        "praatio-en/damon_set_test.TextGrid",
        None,
        18,
        0.0,
        0.9166213152,
    ),
    ("praatio-en/mary.TextGrid", None, 16, 0.0, 1.869687),
    ("praatio-en/mary_longfile.TextGrid", None, 16, 0.0, 1.869687),
];

#[test]
fn every_corpus_transcription_parses_with_pinned_counts_and_times() {
    for &(rel, tier, count, first, last) in PINNED {
        let t = read(rel, tier).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(t.segments.len(), count, "{rel}: segment count");
        assert!(
            (t.segments[0].start - first).abs() < 1e-9,
            "{rel}: first start {}",
            t.segments[0].start
        );
        assert!((t.end() - last).abs() < 1e-9, "{rel}: last end {}", t.end());
        for w in t.segments.windows(2) {
            assert!(w[0].end <= w[1].start + 1e-9, "{rel}: overlap");
        }
    }
}

#[test]
fn no_corpus_transcription_is_left_untested() {
    // Every TextGrid / .lab / .tsv of the corpus (sentences.tsv is a sentence list, not timings)
    // must be in the pinned table above.
    let dir = phones_dir();
    let mut found = Vec::new();
    for sub in std::fs::read_dir(&dir).expect("corpus dir") {
        let sub = sub.expect("entry").path();
        if !sub.is_dir() {
            continue;
        }
        for f in std::fs::read_dir(&sub).expect("sub dir") {
            let p = f.expect("entry").path();
            let name = p
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_string();
            let is_transcript =
                name.ends_with(".TextGrid") || name.ends_with(".lab") || name.ends_with(".tsv");
            if is_transcript && name != "sentences.tsv" {
                let sub_name = sub.file_name().and_then(|n| n.to_str()).unwrap_or("");
                found.push(format!("{sub_name}/{name}"));
            }
        }
    }
    found.sort();
    assert!(found.len() >= 38, "corpus looks incomplete: {found:?}");
    for f in &found {
        assert!(
            PINNED.iter().any(|p| p.0 == f),
            "{f} is not pinned in PINNED"
        );
    }
}

#[test]
fn espeak_textgrid_tiers_and_their_labels() {
    let phones = read("espeak-ptbr/ptbr01.TextGrid", None).expect("phones tier");
    let espeak = read("espeak-ptbr/ptbr01.TextGrid", Some("espeak")).expect("espeak tier");
    let labels = |t: &Transcript| {
        t.segments
            .iter()
            .map(|s| s.label.clone())
            .collect::<Vec<_>>()
    };
    assert_eq!(phones.segments.len(), espeak.segments.len());
    assert_eq!(&labels(&phones)[..4], ["ʊ", "x", "a", "t"]);
    assert_eq!(
        &labels(&espeak)[..8],
        ["U", "x", "a", "t", "U", "x", "o", "eU"]
    );
    // The last interval is a pause: empty text, kept as an empty label.
    assert_eq!(phones.segments.last().map(|s| s.label.as_str()), Some(""));
    assert!(phones.segments.last().is_some_and(|s| s.is_pause()));
    for (a, b) in phones.segments.iter().zip(&espeak.segments) {
        assert_eq!((a.start, a.end), (b.start, b.end));
    }
}

#[test]
fn short_long_and_utf16_versions_of_mary_read_the_same() {
    // mary.TextGrid: short format, UTF-8, CRLF. mary_longfile.TextGrid: long format, UTF-16 BE.
    let short = read("praatio-en/mary.TextGrid", None).expect("short");
    let long = read("praatio-en/mary_longfile.TextGrid", None).expect("long");
    assert_eq!(short, long);
    assert_eq!(short.segments[2].label, "ə");
    assert_eq!(short.segments[12].label, "œ");
    // Its point tier cannot be chosen.
    let e = read("praatio-en/mary.TextGrid", Some("pitch")).expect_err("point tier");
    assert!(matches!(e.kind, ErrorKind::NotAnIntervalTier { .. }), "{e}");
}

#[test]
fn utf16_crlf_file_keeps_its_vietnamese_text() {
    let t = read("mfa-en/vietnamese_utf16.TextGrid", None).expect("utf16");
    let text = &t.segments[1].label;
    assert!(
        text.starts_with("ở địa bàn") && text.ends_with("ngoài rừng"),
        "{text}"
    );
    assert!(t.segments[0].is_pause() && t.segments[2].is_pause());
}

#[test]
fn tier_choice_errors_list_the_tiers() {
    let e =
        read("praatio-en/bobby_words.TextGrid", None).expect_err("two tiers, none named phones");
    let msg = e.to_string();
    assert!(matches!(e.kind, ErrorKind::AmbiguousTier { .. }), "{msg}");
    assert!(
        msg.starts_with("praatio-en/bobby_words.TextGrid: "),
        "{msg}"
    );
    assert!(
        msg.contains("\"word\" (IntervalTier)") && msg.contains("\"phrase\" (IntervalTier)"),
        "{msg}"
    );
    let e = read("mfa-en/mfa_michael.TextGrid", Some("syllables")).expect_err("no such tier");
    assert!(matches!(e.kind, ErrorKind::TierNotFound { .. }));
    assert!(
        e.to_string()
            .contains("\"words\" (IntervalTier), \"phones\" (IntervalTier)"),
        "{e}"
    );
    // Case-insensitive fallback.
    assert_eq!(
        read("mfa-en/mfa_michael.TextGrid", Some("WORDS"))
            .expect("words")
            .segments
            .len(),
        3
    );
    // damon's phone tier is called "phons" among six interval tiers.
    let d = read("praatio-en/damon_set_test.TextGrid", None).expect("phons");
    assert_eq!(d.segments[2].label, "eI");
}

#[test]
fn hts_state_level_labels_merge_into_the_phone_level_segments() {
    let phone = read("hts-lab-en/arctic_a0009_phone.lab", None).expect("phone");
    let state = read("hts-lab-en/arctic_a0009_state.lab", None).expect("state");
    assert_eq!(phone, state);
    let labels: Vec<&str> = phone
        .segments
        .iter()
        .take(6)
        .map(|s| s.label.as_str())
        .collect();
    assert_eq!(labels, ["sil", "hh", "iy", "t", "er", "n"]);
    assert!(
        (phone.segments[1].start - 0.13).abs() < 1e-12
            && (phone.segments[1].end - 0.205).abs() < 1e-12
    );
}

#[test]
fn espeak_tsv_and_textgrid_agree_on_times() {
    // The TSV has one row per synthesizer event (zero-length ones included); the TextGrid drops
    // zero-length events. Every TextGrid interval boundary is a TSV row boundary.
    for n in 1..=14 {
        let tg = read(&format!("espeak-ptbr/ptbr{n:02}.TextGrid"), Some("espeak")).expect("tg");
        let tsv = read(&format!("espeak-ptbr/ptbr{n:02}.tsv"), None).expect("tsv");
        let rows: Vec<_> = tsv.segments.iter().filter(|s| s.end > s.start).collect();
        let intervals: Vec<_> = tg.segments.iter().filter(|s| !s.label.is_empty()).collect();
        let labelled: Vec<_> = rows.iter().filter(|s| !s.label.starts_with('_')).collect();
        assert_eq!(labelled.len(), intervals.len(), "ptbr{n:02}");
        for (a, b) in labelled.iter().zip(&intervals) {
            assert_eq!(a.label, b.label, "ptbr{n:02}");
            assert!(
                (a.start - b.start).abs() < 1e-9 && (a.end - b.end).abs() < 1e-9,
                "ptbr{n:02} {}",
                a.label
            );
        }
    }
}

#[test]
fn formats_are_detected_from_content_and_extension() {
    let dir = phones_dir();
    let tg = std::fs::read(dir.join("espeak-ptbr/ptbr01.TextGrid")).expect("read");
    let lab = std::fs::read(dir.join("hts-lab-en/arctic_a0009_phone.lab")).expect("read");
    let tsv = std::fs::read(dir.join("espeak-ptbr/ptbr01.tsv")).expect("read");
    let u16 = std::fs::read(dir.join("praatio-en/mary_longfile.TextGrid")).expect("read");
    for (what, bytes, name, want) in [
        ("ptbr01.TextGrid", &tg, "no_extension", Format::TextGrid),
        ("mary_longfile.TextGrid", &u16, "x.txt", Format::TextGrid),
        ("arctic_a0009_phone.lab", &lab, "x", Format::HtkLab),
        ("ptbr01.tsv", &tsv, "x", Format::Delimited),
        ("arctic_a0009_phone.lab", &lab, "x.lab", Format::HtkLab),
    ] {
        assert_eq!(
            transcript::detect_format(bytes, name),
            Some(want),
            "{what} named {name:?}"
        );
    }
    // Content without a name reads the same as with its name.
    let a = transcript::read(&lab, &ReadOptions::new("")).expect("lab");
    assert_eq!(a.segments.len(), 40);
    // An explicit format overrides detection: the TSV read as HTK is an error, not a guess.
    let mut o = ReadOptions::new("ptbr01.tsv");
    o.format = Some(Format::HtkLab);
    let e = transcript::read(&tsv, &o).expect_err("tsv as htk");
    assert_eq!(e.line(), Some(1), "{e}");
}

#[test]
fn every_corpus_transcription_round_trips_through_json() {
    for &(rel, tier, ..) in PINNED {
        let t = read(rel, tier).unwrap_or_else(|e| panic!("{rel}: {e}"));
        let json = t.to_json();
        let back = transcript::read(json.as_bytes(), &ReadOptions::new("rt.json"))
            .unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(back, t, "{rel}");
        assert_eq!(back.to_json(), json, "{rel}: writing is deterministic");
    }
}
