//! JSON written by forced aligners: Gentle (lowerquality/gentle) and the Montreal Forced Aligner
//! (`mfa align ... --output_format json`), read through `transcript::read` like any other
//! transcription. The fixtures are written by hand in the layout those tools write (Gentle:
//! sorted keys, four-space indent; MFA: Python's `json.dump(..., indent=4)`). One test builds an
//! MFA JSON file from a real MFA alignment vendored in `testdata/phones/mfa-en`.

mod transcript_support;

use std::panic::{AssertUnwindSafe, catch_unwind};
use transcript_support::{Rng, assert_valid_times, map_lenient, read, read_tier, seg};
use visema_formats::phone::{self, Alphabet, MapError, MapWarning};
use visema_formats::transcript::{
    self, ErrorKind, Format, ReadOptions, Transcript, TranscriptError,
};

/// "I saw the cat." aligned by Gentle: "saw" was not found in the audio (no times), a pause
/// lies between "I" (ends 0.27 s) and "the" (starts 0.50 s).
const GENTLE: &str = r#"{
    "transcript": "I saw the cat.",
    "words": [
        {
            "alignedWord": "i",
            "case": "success",
            "end": 0.27,
            "endOffset": 1,
            "phones": [
                {
                    "duration": 0.15,
                    "phone": "ay_S"
                }
            ],
            "start": 0.12,
            "startOffset": 0,
            "word": "I"
        },
        {
            "case": "not-found-in-audio",
            "endOffset": 5,
            "startOffset": 2,
            "word": "saw"
        },
        {
            "alignedWord": "the",
            "case": "success",
            "end": 0.61,
            "endOffset": 9,
            "phones": [
                {
                    "duration": 0.05,
                    "phone": "dh_B"
                },
                {
                    "duration": 0.06,
                    "phone": "ah_E"
                }
            ],
            "start": 0.5,
            "startOffset": 6,
            "word": "the"
        },
        {
            "alignedWord": "cat",
            "case": "success",
            "end": 0.93,
            "endOffset": 13,
            "phones": [
                {
                    "duration": 0.09,
                    "phone": "k_B"
                },
                {
                    "duration": 0.15,
                    "phone": "ae_I"
                },
                {
                    "duration": 0.08,
                    "phone": "t_E"
                }
            ],
            "start": 0.61,
            "startOffset": 10,
            "word": "cat"
        }
    ]
}
"#;

#[test]
fn gentle_words_become_timed_phones_without_position_suffixes() {
    assert_eq!(
        transcript::detect_format(GENTLE.as_bytes(), "aligned"),
        Some(Format::Json)
    );
    let t = read("align.json", GENTLE).expect("gentle");
    // Exact values: the boundaries are sums of decimal durations (0.61 + 0.09 is
    // 0.7000000000000001 in binary), rounded to the nanosecond so they equal the decimals.
    assert_eq!(
        t.segments,
        [
            seg(0.12, 0.27, "ay"),
            seg(0.5, 0.55, "dh"),
            seg(0.55, 0.61, "ah"),
            seg(0.61, 0.7, "k"),
            seg(0.7, 0.85, "ae"),
            seg(0.85, 0.93, "t"),
        ]
    );
    // Content decides, not the name: the same bytes under another name read the same.
    assert_eq!(read("noext", GENTLE).expect("no extension"), t);

    let seq = phone::map_transcript(&t, None).expect("maps strictly");
    assert_eq!(
        seq.alphabet,
        Alphabet::Arpabet,
        "lowercase ARPAbet detected"
    );
    let got: Vec<(&str, f64, f64)> = seq
        .phones
        .iter()
        .map(|p| (p.phone, p.start, p.end))
        .collect();
    assert_eq!(
        got,
        [
            ("_", 0.0, 0.12),
            ("aɪ", 0.12, 0.27),
            ("_", 0.27, 0.5),
            ("ð", 0.5, 0.55),
            ("ʌ", 0.55, 0.61),
            ("k", 0.61, 0.7),
            ("æ", 0.7, 0.85),
            ("t", 0.85, 0.93),
        ],
        "the gap left by the unaligned word is a pause"
    );
    assert!(seq.warnings.is_empty(), "{:?}", seq.warnings);
}

#[test]
fn gentle_disfluencies_are_read_and_oov_words_are_unknown_labels() {
    // "um" is heard but not in the transcript (Gentle's not-found-in-transcript, which has times
    // and phones); "Xyzzy" is out of Gentle's vocabulary (one `oov_S` phone); a word without a
    // case but with times is read too, its end given as a duration.
    let text = r#"{"transcript": "Xyzzy yes",
"words": [
{"case": "not-found-in-transcript", "end": 0.4, "phones": [{"duration": 0.1, "phone": "ah_B"}, {"duration": 0.1, "phone": "m_E"}], "start": 0.2, "word": "um"},
{"alignedWord": "<unk>", "case": "success", "end": 0.9, "phones": [{"duration": 0.4, "phone": "oov_S"}], "start": 0.5, "word": "Xyzzy"},
{"duration": 0.2, "phones": [{"duration": 0.2, "phone": "sil"}], "start": 1.0, "word": "yes"}
]}"#;
    let t = read("dis.json", text).expect("gentle");
    assert_eq!(
        t.segments,
        [
            seg(0.2, 0.3, "ah"),
            seg(0.3, 0.4, "m"),
            seg(0.5, 0.9, "oov"),
            seg(1.0, 1.2, "sil"),
        ]
    );
    // Strict mapping names the out-of-vocabulary word's phone; lenient shows it as a pause.
    match phone::map_transcript(&t, Some(Alphabet::Arpabet)) {
        Err(MapError::UnknownLabels { unknown, .. }) => {
            assert_eq!(unknown.len(), 1);
            assert_eq!(unknown[0].label, "oov");
            assert_eq!(unknown[0].index, 2);
        }
        other => panic!("expected an unknown label, got {other:?}"),
    }
    let lenient = map_lenient(&t, Some(Alphabet::Arpabet)).expect("lenient");
    assert!(matches!(lenient.warnings.as_slice(), [MapWarning::Unknown(u)] if u.label == "oov"));
    assert!(
        lenient
            .phones
            .iter()
            .any(|p| p.phone == "_" && p.start <= 0.5 && p.end >= 0.9)
    );
}

#[test]
fn gentle_phones_within_a_millisecond_of_the_word_end_are_clamped_to_it() {
    // 0.5 + 0.05 + 0.0505 = 0.6005: half a millisecond past the end, as rounded durations give.
    let text = r#"{"words": [
{"case": "success", "word": "go", "start": 0.5, "end": 0.6, "phones": [{"phone": "g_B", "duration": 0.05}, {"phone": "ow_E", "duration": 0.0505}]},
{"case": "success", "word": "on", "start": 0.6, "end": 0.7, "phones": [{"phone": "aa_B", "duration": 0.05}, {"phone": "n_E", "duration": 0.05}]}
]}"#;
    let t = read("clamp.json", text).expect("within tolerance");
    assert_eq!(
        t.segments,
        [
            seg(0.5, 0.55, "g"),
            seg(0.55, 0.6, "ow"),
            seg(0.6, 0.65, "aa"),
            seg(0.65, 0.7, "n"),
        ]
    );
}

#[test]
fn gentle_errors_name_the_word_and_its_line() {
    // Phones lasting 0.13 s in a 0.1 s word.
    let overrun = r#"{"transcript": "go",
"words": [
{"case": "success", "word": "ok", "start": 0.1, "end": 0.3, "phones": [{"phone": "ow_B", "duration": 0.1}, {"phone": "k_E", "duration": 0.1}]},
{"case": "success", "word": "go", "start": 0.5, "end": 0.6, "phones": [{"phone": "g_B", "duration": 0.05}, {"phone": "ow_E", "duration": 0.08}]}
]}"#;
    let e = read("over.json", overrun).expect_err("overrun");
    assert!(
        matches!(&e.kind, ErrorKind::PhonesOverrunWord { word, .. } if word.index == 2 && word.word == "go"),
        "{e}"
    );
    assert_eq!(e.pos.map(|p| (p.line, p.column)), Some((4, 1)), "{e}");
    assert_eq!(
        e.to_string(),
        "over.json:4:1: word 2 (\"go\", 0.500-0.600 s): its phones last until 0.630 s, past the word's end"
    );

    // Aligned in time, but no phones: an error, not a silent gap.
    for phones in [r#""phones": [], "#, ""] {
        let text = format!(
            "{{\"words\": [\n{{\"case\": \"not-found-in-audio\", \"word\": \"a\"}},\n  {{\"case\": \"success\", {phones}\"start\": 1.5, \"end\": 1.75, \"word\": \"b\"}}\n]}}"
        );
        let e = read("nophones.json", &text).expect_err("no phones");
        assert!(
            matches!(&e.kind, ErrorKind::WordWithoutPhones { word }
                if word.index == 2 && word.word == "b" && word.start == 1.5 && word.end == 1.75),
            "{e}"
        );
        assert_eq!(e.pos.map(|p| (p.line, p.column)), Some((3, 3)), "{e}");
    }

    // A success word with no start, and words overlapping in time.
    let e = read(
        "nostart.json",
        "{\"words\": [\n{\"case\": \"success\", \"word\": \"x\", \"end\": 1, \"phones\": []}]}",
    )
    .expect_err("no start");
    assert!(matches!(e.kind, ErrorKind::Json { .. }), "{e}");
    assert_eq!(e.line(), Some(2));
    let e = read(
        "overlap.json",
        "{\"words\": [\n{\"case\": \"success\", \"start\": 0, \"end\": 0.2, \"phones\": [{\"phone\": \"a_S\", \"duration\": 0.2}]},\n{\"case\": \"success\", \"start\": 0.1, \"end\": 0.3, \"phones\": [{\"phone\": \"b_S\", \"duration\": 0.2}]}]}",
    )
    .expect_err("overlap");
    assert!(matches!(e.kind, ErrorKind::Overlap { index: 2, .. }), "{e}");
    assert_eq!(e.line(), Some(3));
}

/// "the cat" aligned by MFA with an ARPAbet model: a leading silence, stress digits.
const MFA: &str = r#"{
    "start": 0,
    "end": 1.2,
    "tiers": {
        "words": {
            "type": "interval",
            "entries": [
                [
                    0.3,
                    0.53,
                    "the"
                ],
                [
                    0.53,
                    0.84,
                    "cat"
                ]
            ]
        },
        "phones": {
            "type": "interval",
            "entries": [
                [
                    0.0,
                    0.3,
                    ""
                ],
                [
                    0.3,
                    0.37,
                    "DH"
                ],
                [
                    0.37,
                    0.53,
                    "AH0"
                ],
                [
                    0.53,
                    0.62,
                    "K"
                ],
                [
                    0.62,
                    0.76,
                    "AE1"
                ],
                [
                    0.76,
                    0.84,
                    "T"
                ],
                [
                    0.84,
                    1.2,
                    "sil"
                ]
            ]
        }
    }
}"#;

#[test]
fn mfa_reads_the_phones_tier_or_the_chosen_one() {
    let t = read("utt.json", MFA).expect("mfa");
    assert_eq!(
        t.segments,
        [
            seg(0.0, 0.3, ""),
            seg(0.3, 0.37, "DH"),
            seg(0.37, 0.53, "AH0"),
            seg(0.53, 0.62, "K"),
            seg(0.62, 0.76, "AE1"),
            seg(0.76, 0.84, "T"),
            seg(0.84, 1.2, "sil"),
        ]
    );
    let seq = phone::map_transcript(&t, None).expect("maps");
    assert_eq!(seq.alphabet, Alphabet::Arpabet);
    let got: Vec<&str> = seq.phones.iter().map(|p| p.phone).collect();
    assert_eq!(got, ["_", "ð", "ə", "k", "æ", "t", "_"]);

    let words = read_tier("utt.json", MFA, "words").expect("words tier");
    assert_eq!(
        words.segments,
        [seg(0.3, 0.53, "the"), seg(0.53, 0.84, "cat")]
    );
    // Case-insensitive when no tier has the exact name.
    assert_eq!(read_tier("utt.json", MFA, "WORDS").expect("WORDS"), words);
    let e = read_tier("utt.json", MFA, "syllables").expect_err("missing tier");
    match &e.kind {
        ErrorKind::TierNotFound { wanted, available } => {
            assert_eq!(wanted, "syllables");
            assert_eq!(
                available,
                &["\"words\" (interval)", "\"phones\" (interval)"]
            );
        }
        other => panic!("{other:?}"),
    }
}

fn two_speakers() -> String {
    let tier = |entries: &str| format!("{{\"type\": \"interval\", \"entries\": [{entries}]}}");
    format!(
        "{{\"start\": 0, \"end\": 2.0, \"tiers\": {{\n\"alice - words\": {},\n\"alice - phones\": {},\n\"bob - words\": {},\n\"bob - phones\": {}\n}}}}",
        tier("[0.1, 0.4, \"hi\"]"),
        tier("[0.1, 0.2, \"HH\"], [0.2, 0.4, \"AY1\"]"),
        tier("[1.0, 1.3, \"yo\"]"),
        tier("[1.0, 1.1, \"Y\"], [1.1, 1.3, \"OW1\"]"),
    )
}

#[test]
fn mfa_with_several_speakers_needs_a_tier_choice() {
    let text = two_speakers();
    let e = read("two.json", &text).expect_err("ambiguous");
    let ErrorKind::AmbiguousTier { available } = &e.kind else {
        panic!("{e}");
    };
    assert_eq!(
        available,
        &[
            "\"alice - words\" (interval)",
            "\"alice - phones\" (interval)",
            "\"bob - words\" (interval)",
            "\"bob - phones\" (interval)"
        ]
    );
    let msg = e.to_string();
    assert!(
        msg.contains("alice - phones") && msg.contains("bob - phones"),
        "{msg}"
    );
    let bob = read_tier("two.json", &text, "bob - phones").expect("bob");
    assert_eq!(bob.segments, [seg(1.0, 1.1, "Y"), seg(1.1, 1.3, "OW1")]);

    // One speaker's tiers under a speaker name: the only phones tier is taken.
    let one = text
        .lines()
        .filter(|l| !l.starts_with("\"bob"))
        .collect::<Vec<_>>()
        .join("\n")
        .replace("]},\n}", "]}\n}");
    let alice = read("one.json", &one).unwrap_or_else(|e| panic!("{e}\n{one}"));
    assert_eq!(alice.segments, [seg(0.1, 0.2, "HH"), seg(0.2, 0.4, "AY1")]);
}

#[test]
fn praatio_json_variants_and_point_tiers() {
    // praatio's "json" (type IntervalTier / TextTier) and "textgrid_json" (tiers as a list).
    let json = r#"{"start": 0, "end": 1, "tiers": {
"tones": {"type": "TextTier", "entries": [[0.2, "H*"]]},
"phones": {"type": "IntervalTier", "entries": [[0, 0.5, "a"], [0.5, 1, "b"]]}}}"#;
    let t = read("p.json", json).expect("praatio json");
    assert_eq!(t.segments, [seg(0.0, 0.5, "a"), seg(0.5, 1.0, "b")]);
    let e = read_tier("p.json", json, "tones").expect_err("point tier");
    assert!(
        matches!(&e.kind, ErrorKind::NotAnIntervalTier { name } if name == "tones"),
        "{e}"
    );

    let tg_json = r#"{"xmin": 0, "xmax": 1, "tiers": [
{"class": "TextTier", "name": "tones", "xmin": 0, "xmax": 1, "entries": [[0.2, "H*"]]},
{"class": "IntervalTier", "name": "segs", "xmin": 0, "xmax": 1, "entries": [[0, 0.25, "x"]]},
{"class": "IntervalTier", "name": "spk - phones", "xmin": 0, "xmax": 1, "entries": [[0.25, 1, "y"]]}]}"#;
    let t = read("tg.json", tg_json).expect("textgrid_json");
    assert_eq!(t.segments, [seg(0.25, 1.0, "y")]);
    let t = read_tier("tg.json", tg_json, "segs").expect("segs");
    assert_eq!(t.segments, [seg(0.0, 0.25, "x")]);
}

#[test]
fn mfa_entry_errors_have_lines() {
    let cases: [(&str, u32); 4] = [
        // Two fields instead of three.
        (
            "{\"tiers\": {\"phones\": {\"type\": \"interval\", \"entries\": [\n[0, 0.1, \"a\"],\n[0.1, \"b\"]]}}}",
            3,
        ),
        // Overlap.
        (
            "{\"tiers\": {\"phones\": {\"entries\": [\n[0, 0.2, \"a\"],\n[0.1, 0.3, \"b\"]]}}}",
            3,
        ),
        // A label that is not a string.
        (
            "{\"tiers\": {\"phones\": {\"entries\": [\n[0, 0.2, 7]]}}}",
            2,
        ),
        // A tier without entries.
        ("{\"tiers\": {\n\"phones\": {\"type\": \"interval\"}}}", 2),
    ];
    for (text, line) in cases {
        let e = read("bad.json", text).expect_err(text);
        assert_eq!(e.line(), Some(line), "{text}: {e}");
    }
}

#[test]
fn unknown_json_is_an_error_naming_the_schemas_read() {
    for (text, found) in [
        (
            "\n  {\"items\": [1, 2], \"meta\": {}}",
            "an object with keys \"items\", \"meta\"",
        ),
        ("\n  {}", "an empty object"),
        ("\n  42", "a number"),
    ] {
        let e = read("x.json", text).expect_err(text);
        assert!(
            matches!(&e.kind, ErrorKind::UnknownJsonSchema { found: f } if f == found),
            "{text}: {e}"
        );
        assert_eq!(e.pos.map(|p| (p.line, p.column)), Some((2, 3)), "{e}");
        let msg = e.to_string();
        for name in ["player", "Gentle", "Montreal Forced Aligner"] {
            assert!(msg.contains(name), "{msg}");
        }
    }
    // The player's own schema is still read, with its errors.
    let e = read("p.json", "{\"version\": 1}").expect_err("no segments");
    assert!(matches!(&e.kind, ErrorKind::Json { detail } if detail.contains("segments")));
    // Gentle output of an empty alignment (Gentle omits "words" when there are none).
    let t = read("g.json", "{\"transcript\": \"\"}").expect("empty gentle");
    assert!(t.segments.is_empty());
}

/// Index just past the last non-white-space byte.
fn content_end(b: &[u8]) -> usize {
    b.iter()
        .rposition(|c| !c.is_ascii_whitespace())
        .map_or(0, |i| i + 1)
}

fn read_no_panic(name: &str, bytes: &[u8], case: &str) -> Result<Transcript, TranscriptError> {
    let opts = ReadOptions::new(name);
    catch_unwind(AssertUnwindSafe(|| transcript::read(bytes, &opts)))
        .unwrap_or_else(|_| panic!("{case}: reader panicked"))
}

#[test]
fn every_truncation_of_the_fixtures_is_an_error_with_a_line() {
    let two = two_speakers();
    for (name, src) in [
        ("gentle.json", GENTLE),
        ("mfa.json", MFA),
        ("two.json", two.as_str()),
    ] {
        let b = src.as_bytes();
        let end = content_end(b);
        for len in 0..b.len() {
            let case = format!("{name} cut at {len}");
            let r = read_no_panic(name, &b[..len], &case);
            if len < end {
                let e = r.expect_err(&case);
                if len > 0 {
                    assert!(e.line().is_some(), "{case}: no line in {e}");
                }
            }
        }
    }
}

#[test]
fn mutated_fixtures_never_panic_and_what_reads_is_valid() {
    let two = two_speakers();
    let mut rng = Rng(0x6A50_11FE);
    let (mut oks, mut errs) = (0usize, 0usize);
    for (name, src) in [
        ("gentle.json", GENTLE),
        ("mfa.json", MFA),
        ("two.json", two.as_str()),
    ] {
        let digits: Vec<usize> = src
            .bytes()
            .enumerate()
            .filter(|(_, c)| c.is_ascii_digit())
            .map(|(i, _)| i)
            .collect();
        for k in 0..1500 {
            let mut b = src.as_bytes().to_vec();
            let what = match rng.below(5) {
                0 => {
                    let at = rng.below(b.len());
                    b[at] ^= 1 << rng.below(8);
                    "bit flip"
                }
                1 => {
                    let at = rng.below(b.len());
                    b.remove(at);
                    "deleted byte"
                }
                2 => {
                    let at = rng.below(b.len() + 1);
                    let junk = [b'"', b'[', b'{', b',', b'-', b'9', b'e', 0xC3, 0xFF, b'}'];
                    b.insert(at, junk[rng.below(junk.len())]);
                    "inserted byte"
                }
                3 => {
                    // A changed digit: times and durations move, order may break.
                    let at = digits[rng.below(digits.len())];
                    b[at] = b'0' + rng.below(10) as u8;
                    "changed digit"
                }
                _ => {
                    let at = digits[rng.below(digits.len())];
                    b.splice(at..at, *b"1e3");
                    "scaled number"
                }
            };
            let case = format!("{name} mutation {k} ({what})");
            match read_no_panic(name, &b, &case) {
                Ok(t) => {
                    oks += 1;
                    assert_valid_times(&t, &case);
                    catch_unwind(AssertUnwindSafe(|| map_lenient(&t, None)))
                        .unwrap_or_else(|_| panic!("{case}: mapper panicked"))
                        .unwrap_or_else(|e| panic!("{case}: lenient mapping failed: {e}"));
                }
                Err(e) => {
                    errs += 1;
                    let msg = e.to_string();
                    assert!(msg.starts_with(name), "{case}: {msg}");
                    let positionless = matches!(
                        e.kind,
                        ErrorKind::TierNotFound { .. }
                            | ErrorKind::AmbiguousTier { .. }
                            | ErrorKind::NotAnIntervalTier { .. }
                    );
                    if !positionless {
                        assert!(e.line().is_some(), "{case}: no line in {msg}");
                    }
                }
            }
        }
    }
    eprintln!("{oks} read, {errs} rejected");
    // Both outcomes occur: the mutations are neither all fatal nor all harmless.
    assert!(oks > 300 && errs > 1500, "{oks} read, {errs} rejected");
}

/// The tiers as MFA's JSON export writes them: `[begin, end, label]` per entry, floats in
/// Python's shortest form (Rust's `Display` for f64 is the same shortest round-trip form).
fn mfa_json(tiers: &[(&str, &Transcript)], end: f64) -> String {
    let mut s = format!("{{\n    \"start\": 0,\n    \"end\": {end},\n    \"tiers\": {{");
    for (i, (name, t)) in tiers.iter().enumerate() {
        if i > 0 {
            s.push(',');
        }
        s.push_str(&format!(
            "\n        \"{name}\": {{\n            \"type\": \"interval\",\n            \"entries\": ["
        ));
        for (j, seg) in t.segments.iter().enumerate() {
            if j > 0 {
                s.push(',');
            }
            assert!(
                !seg.label.contains(['"', '\\']),
                "fixture label needs escaping"
            );
            s.push_str(&format!(
                "\n                [\n                    {},\n                    {},\n                    \"{}\"\n                ]",
                seg.start, seg.end, seg.label
            ));
        }
        s.push_str("\n            ]\n        }");
    }
    s.push_str("\n    }\n}");
    s
}

#[test]
fn a_real_mfa_alignment_reads_the_same_as_json_and_as_textgrid() {
    let file = "mfa-en/mfa_michael.TextGrid";
    let phones = transcript_support::read_corpus(file, None).expect("phones tier");
    let words = transcript_support::read_corpus(file, Some("words")).expect("words tier");
    assert_eq!(phones.segments.len(), 18, "the file's phones tier");
    assert_eq!(words.segments.len(), 3, "the file's words tier");

    let json = mfa_json(&[("words", &words), ("phones", &phones)], phones.end());
    let from_json = read("mfa_michael.json", &json).expect("mfa json");
    assert_eq!(from_json, phones);
    assert_eq!(
        read_tier("mfa_michael.json", &json, "words").expect("words"),
        words
    );
    // IPA phones from MFA's english_mfa model map as IPA.
    let seq = phone::map_transcript(&from_json, None).expect("maps");
    assert_eq!(seq.alphabet, Alphabet::Ipa);
    assert_eq!(seq.phones.first().map(|p| p.phone), Some("m"));
}
