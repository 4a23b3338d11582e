//! Each reader on small in-test fixtures: what it accepts, and the error (with file, line and
//! column) for each kind of bad input. No shared data needed.

mod transcript_support;

use transcript_support::{read, seg};
use visema_formats::transcript::{self, ErrorKind, Format, ReadOptions, TimeUnit, Transcript};

const LONG: &str = "File type = \"ooTextFile\"
Object class = \"TextGrid\"

xmin = 0
xmax = 0.5
tiers? <exists>
size = 2
item []:
    item [1]:
        class = \"TextTier\"
        name = \"tones\"
        xmin = 0
        xmax = 0.5
        points: size = 1
        points [1]:
            number = 0.2
            mark = \"H*\"
    item [2]:
        class = \"IntervalTier\"
        name = \"segs\"
        xmin = 0
        xmax = 0.5
        intervals: size = 3
        intervals [1]:
            xmin = 0
            xmax = 0.1
            text = \"\"
        intervals [2]:
            xmin = 0.1
            xmax = 0.3
            text = \"say \"\"a\"\"\" ! a comment
        intervals [3]:
            xmin = 0.3
            xmax = 0.5
            text = \"b\"
";

#[test]
fn textgrid_long_format_with_point_tier_escaped_quotes_and_comment() {
    let t = read("x.TextGrid", LONG).expect("valid");
    // The only interval tier is chosen; the point tier is skipped.
    assert_eq!(
        t.segments,
        [
            seg(0.0, 0.1, ""),
            seg(0.1, 0.3, "say \"a\""),
            seg(0.3, 0.5, "b")
        ]
    );
}

#[test]
fn textgrid_in_utf8_bom_utf16le_utf16be_and_crlf_reads_the_same() {
    let want = read("x.TextGrid", LONG).expect("plain");
    let crlf = LONG.replace('\n', "\r\n");
    let mut bom = vec![0xEF, 0xBB, 0xBF];
    bom.extend_from_slice(crlf.as_bytes());
    let mut le = vec![0xFF, 0xFE];
    let mut be = vec![0xFE, 0xFF];
    for u in crlf.encode_utf16() {
        le.extend_from_slice(&u.to_le_bytes());
        be.extend_from_slice(&u.to_be_bytes());
    }
    let o = ReadOptions::new("x.TextGrid");
    for bytes in [crlf.as_bytes().to_vec(), bom, le.clone(), be] {
        assert_eq!(transcript::read(&bytes, &o).expect("variant"), want);
    }
    // BOM-less UTF-16 starting with an ASCII character is recognised too.
    assert_eq!(transcript::read(&le[2..], &o).expect("no bom"), want);
}

#[test]
fn textgrid_short_format() {
    let short = "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\n0\n0.3\n<exists>\n1\n\"IntervalTier\"\n\"phones\"\n0\n0.3\n2\n0\n0.1\n\"a\"\n0.1\n0.3\n\"\"\n";
    let t = read("s.TextGrid", short).expect("short");
    assert_eq!(t.segments, [seg(0.0, 0.1, "a"), seg(0.1, 0.3, "")]);
}

/// The TextGrid with one interval replaced, for error tests.
fn grid_with(interval: &str) -> String {
    LONG.replace("            xmin = 0.1\n            xmax = 0.3\n", interval)
}

#[test]
fn textgrid_errors_name_file_line_and_column() {
    // Interval 2 ends before it starts: the message points at its xmax (line 30, column 20).
    let e = read(
        "ptbr01.TextGrid",
        &grid_with("            xmin = 0.455\n            xmax = 0.310\n"),
    )
    .expect_err("end before start");
    assert_eq!(
        e.to_string(),
        "ptbr01.TextGrid:30:20: interval 2 ends (0.310 s) before it starts (0.455 s)"
    );
    let e = read(
        "g.TextGrid",
        &grid_with("            xmin = 0.05\n            xmax = 0.3\n"),
    )
    .expect_err("overlap");
    assert!(matches!(e.kind, ErrorKind::Overlap { index: 2, .. }), "{e}");
    assert_eq!((e.line(), e.pos.map(|p| p.column)), (Some(29), Some(20)));
    let e = read(
        "g.TextGrid",
        &grid_with("            xmin = -0.1\n            xmax = 0.3\n"),
    )
    .expect_err("negative");
    assert!(matches!(e.kind, ErrorKind::NegativeTime { .. }), "{e}");
    let e = read(
        "g.TextGrid",
        &grid_with("            xmin = 0.1\n            xmax = NaN\n"),
    )
    .expect_err("nan");
    assert!(e.to_string().starts_with("g.TextGrid:30:"), "{e}");
    let e = read(
        "g.TextGrid",
        &grid_with("            xmin = 0.1\n            xmax = 0.3.3\n"),
    )
    .expect_err("garbage");
    assert_eq!(e.to_string(), "g.TextGrid:30:20: not a number: `0.3.3`");
    let e = read(
        "g.TextGrid",
        &grid_with("            xmin = 0.1\n            xmax = 1e999\n"),
    )
    .expect_err("inf");
    assert!(matches!(e.kind, ErrorKind::NotFinite { .. }), "{e}");
    // Unterminated string: points at the opening quote.
    let e =
        read("g.TextGrid", &LONG.replace("text = \"b\"", "text = \"b")).expect_err("unterminated");
    assert!(matches!(e.kind, ErrorKind::UnterminatedString), "{e}");
    assert_eq!((e.line(), e.pos.map(|p| p.column)), (Some(35), Some(20)));
    // Truncated: fewer intervals than announced.
    let cut = &LONG[..LONG.find("intervals [3]").expect("fixture")];
    let e = read("g.TextGrid", cut).expect_err("truncated");
    assert!(matches!(e.kind, ErrorKind::UnexpectedEof { .. }), "{e}");
    assert!(e.line().is_some());
    // Not a TextGrid at all.
    let e = read("g.TextGrid", "hello").expect_err("junk");
    assert_eq!(e.line(), Some(1));
    // A binary TextGrid cut off after its class name.
    let e = transcript::read(b"ooBinaryFile\x08TextGrid", &ReadOptions::new("b.TextGrid"))
        .expect_err("binary");
    assert!(
        matches!(e.kind, ErrorKind::UnexpectedEof { .. }) && e.line() == Some(1),
        "{e}"
    );
    // Unsorted (the second interval starts before the first one).
    let e = read(
        "g.TextGrid",
        &LONG
            .replace(
                "            xmin = 0\n            xmax = 0.1\n",
                "            xmin = 0.2\n            xmax = 0.25\n",
            )
            .replace(
                "xmin = 0.1\n            xmax = 0.3",
                "xmin = 0.1\n            xmax = 0.15",
            ),
    )
    .expect_err("unsorted");
    assert!(
        matches!(e.kind, ErrorKind::Unsorted { index: 2, .. }),
        "{e}"
    );
}

#[test]
fn encoding_errors_have_positions() {
    let mut bad = LONG.as_bytes().to_vec();
    let at = LONG.find("\"b\"").expect("fixture") + 1;
    bad[at] = 0xFF;
    let e = transcript::read(&bad, &ReadOptions::new("e.TextGrid")).expect_err("invalid utf-8");
    assert!(
        matches!(e.kind, ErrorKind::InvalidUtf8 { offset } if offset == at),
        "{e}"
    );
    assert_eq!(
        e.to_string().split(':').take(3).collect::<Vec<_>>(),
        ["e.TextGrid", "35", "21"]
    );
    let mut odd = vec![0xFF, 0xFE];
    for u in "File type".encode_utf16() {
        odd.extend_from_slice(&u.to_le_bytes());
    }
    odd.push(b'x');
    let e = transcript::read(&odd, &ReadOptions::new("o.TextGrid")).expect_err("odd");
    assert!(matches!(e.kind, ErrorKind::OddUtf16Length { .. }), "{e}");
    assert_eq!(e.line(), Some(1));
    let lone = [0xFF, 0xFE, b'a', 0, b'\n', 0, 0x00, 0xD8, b'b', 0];
    let e = transcript::read(&lone, &ReadOptions::new("s.TextGrid")).expect_err("surrogate");
    assert!(
        matches!(e.kind, ErrorKind::InvalidUtf16 { offset: 6 }),
        "{e}"
    );
    assert_eq!(e.line(), Some(2));
}

#[test]
fn htk_labels_in_100ns_full_context_states_and_seconds() {
    let lab =
        "0 1300000 sil\n1300000 2050000 x^sil-hh+iy=t@1_2/A:0\n2050000 2700000 iy 0.5 extra\n";
    let t = read("a.lab", lab).expect("lab");
    assert_eq!(
        t.segments,
        [
            seg(0.0, 0.13, "sil"),
            seg(0.13, 0.205, "hh"),
            seg(0.205, 0.27, "iy")
        ]
    );
    let states =
        "0 100 a-b+c[2]\n100 200 a-b+c[3]\n200 300 a-b+c[4]\n300 400 b-c+d[2]\n400 500 b-c+d[3]\n";
    let t = read("s.lab", states).expect("states");
    assert_eq!(
        t.segments,
        [seg(0.0, 300e-7, "b"), seg(300e-7, 500e-7, "c")]
    );
    // Decimal times: seconds (wavesurfer-style .lab).
    let t = read("w.lab", "0.0 0.25 a\n0.25 0.5 b\n").expect("seconds");
    assert_eq!(t.segments[1], seg(0.25, 0.5, "b"));
    // A label without times, a garbage time, a missing label, overlap.
    let e = read("a.lab", "0 100 a\nsil\n").expect_err("no times");
    assert_eq!(
        e.to_string(),
        "a.lab:2:1: label line needs `start end label` (times in 100 ns); found only `sil`"
    );
    let e = read("a.lab", "0 100 a\n100 2x0 b\n").expect_err("garbage");
    assert_eq!(e.to_string(), "a.lab:2:5: not a number: `2x0`");
    let e = read("a.lab", "0 100\n").expect_err("no label");
    assert!(matches!(e.kind, ErrorKind::MissingTimes { .. }));
    let e = read("a.lab", "0 100 a\n50 200 b\n").expect_err("overlap");
    assert!(
        matches!(e.kind, ErrorKind::Overlap { index: 2, .. }) && e.line() == Some(2),
        "{e}"
    );
    // A master label file whose only entry has no closing `.`.
    let e = read("a.lab", "#!MLF!#\n\"*/a.lab\"\n").expect_err("mlf");
    assert!(matches!(e.kind, ErrorKind::MlfUnterminated { .. }), "{e}");
}

#[test]
fn mbrola_pho_accumulates_durations_and_ignores_pitch_and_comments() {
    let pho = "; papai\n_ 50\np 80 0 120 100 118\na 120 50 130\n\np 70 ; comment after\naI 200\n#\n_ 100\n";
    let t = read("p.pho", pho).expect("pho");
    let want = [
        seg(0.0, 0.05, "_"),
        seg(0.05, 0.13, "p"),
        seg(0.13, 0.25, "a"),
        seg(0.25, 0.32, "p"),
        seg(0.32, 0.52, "aI"),
        seg(0.52, 0.62, "_"),
    ];
    assert_eq!(t.segments.len(), want.len());
    for (a, b) in t.segments.iter().zip(&want) {
        assert_eq!(a.label, b.label);
        assert!(
            (a.start - b.start).abs() < 1e-12 && (a.end - b.end).abs() < 1e-12,
            "{a:?}"
        );
    }
    assert!(t.segments[0].is_pause() && t.segments[5].is_pause());
    let e = read("p.pho", "a 100\nb 5o\n").expect_err("garbage");
    assert_eq!(e.to_string(), "p.pho:2:3: not a number: `5o`");
    let e = read("p.pho", "a 100 50\n").expect_err("odd pitch");
    assert!(matches!(e.kind, ErrorKind::OddPitchPairs) && e.line() == Some(1));
    let e = read("p.pho", "a -100\n").expect_err("negative");
    assert!(matches!(e.kind, ErrorKind::NegativeTime { .. }));
    let e = read("p.pho", "a\n").expect_err("no duration");
    assert!(matches!(e.kind, ErrorKind::MissingDuration));
}

#[test]
fn csv_and_tsv_with_headers_units_and_quotes() {
    let csv = "start,end,label\n0,0.1,a\n0.1,0.25,\"b,c\"\n0.3,0.4,\"say \"\"x\"\"\"\n";
    let t = read("t.csv", csv).expect("csv");
    assert_eq!(
        t.segments,
        [
            seg(0.0, 0.1, "a"),
            seg(0.1, 0.25, "b,c"),
            seg(0.3, 0.4, "say \"x\"")
        ]
    );
    let tsv = "start_ms\tend_ms\tphoneme\tipa\n0\t93\tU\tʊ\n93\t155\tx\tx\n155\t155\t_\t\n";
    let t = read("t.tsv", tsv).expect("tsv ms");
    assert_eq!(t.segments[1], seg(0.093, 0.155, "x"));
    assert_eq!(t.segments[2], seg(0.155, 0.155, "_"));
    // Choose another label column; force milliseconds.
    let mut o = ReadOptions::new("t.tsv");
    o.tier = Some("ipa".into());
    assert_eq!(
        transcript::read(tsv.as_bytes(), &o).expect("ipa").segments[0].label,
        "ʊ"
    );
    let mut o = ReadOptions::new("x.csv");
    o.time_unit = Some(TimeUnit::Milliseconds);
    let t = transcript::read(b"xmin;duration;text\n100;50;a\n", &o).expect("semicolon");
    assert_eq!(t.segments.len(), 1);
    assert!((t.segments[0].start - 0.1).abs() < 1e-12 && (t.segments[0].end - 0.15).abs() < 1e-12);
    // Errors.
    let e = read("t.csv", "begin,finish,label\n0,1,a\n").expect_err("no end");
    assert!(
        e.to_string()
            .starts_with("t.csv:1:1: no end column in the header (columns: begin, finish, label)"),
        "{e}"
    );
    let e = read("t.csv", "0,1,a\n").expect_err("no header");
    assert!(matches!(e.kind, ErrorKind::MissingHeader));
    let e = read("t.csv", "start,end,label\n0,0.1,a\n0.2\n").expect_err("short row");
    assert!(
        matches!(e.kind, ErrorKind::TooFewFields { .. }) && e.line() == Some(3),
        "{e}"
    );
    let e = read("t.csv", "start,end,label\n0,0.1,\"a\n").expect_err("unterminated");
    assert!(matches!(e.kind, ErrorKind::UnterminatedField) && e.line() == Some(2));
    let e = read("t.csv", "start,end,label\n0.2,0.1,a\n").expect_err("end<start");
    assert_eq!(
        e.to_string(),
        "t.csv:2:5: segment 1 ends (0.100 s) before it starts (0.200 s)"
    );
}

#[test]
fn json_round_trip_is_exact_and_deterministic() {
    let t = Transcript {
        segments: vec![
            seg(0.0, 0.1, ""),
            seg(0.1, 0.30000000000000004, "ɐ̃ʊ̃"),
            seg(1.0 / 3.0, 2.5e-7 + 0.4, "say \"x\"\\\n\t\u{1}"),
            seg(0.5, 0.5, "_"),
        ],
    };
    let json = t.to_json();
    assert_eq!(json, t.to_json());
    assert!(json.starts_with("{\"format\":\"visema-transcript\",\"version\":1,\"segments\":[\n{\"start\":0,\"end\":0.1,\"label\":\"\"},"), "{json}");
    let back = read("t.json", &json).expect("read back");
    assert_eq!(back, t);
    // Detected from content too, whatever the name.
    assert_eq!(
        transcript::detect_format(json.as_bytes(), "noext"),
        Some(Format::Json)
    );
    // A bare array; unknown keys ignored.
    let t2 = read(
        "a.json",
        "[{\"start\":0,\"end\":1e-1,\"label\":\"a\",\"conf\":0.9}]",
    )
    .expect("array");
    assert_eq!(t2.segments, [seg(0.0, 0.1, "a")]);
}

#[test]
fn json_errors_have_positions() {
    let cases: [(&str, &str); 9] = [
        (
            "{\"segments\":[{\"start\":0,\"end\":0.1,\"label\":\"a\"},\n{\"start\":0.05,\"end\":0.2,\"label\":\"b\"}]}",
            "2:10",
        ),
        ("{\"segments\":[{\"start\":0,\"end\":0.1}]}", "1:14"),
        (
            "{\"segments\":[{\"start\":0,\"end\":0.1,\"label\":\"a}]}",
            "1:43",
        ),
        (
            "{\"segments\":[{\"start\":01,\"end\":0.1,\"label\":\"a\"}]}",
            "1:23",
        ),
        (
            "{\"segments\":[{\"start\":null,\"end\":0.1,\"label\":\"a\"}]}",
            "1:23",
        ),
        (
            "{\"segments\":[{\"start\":0,\"end\":0.1,\"label\":5}]}",
            "1:43",
        ),
        ("{\"segments\":[]}  x", "1:18"),
        ("{\"version\":2,\"segments\":[]}", "1:12"),
        (
            "{\"segments\":[{\"start\":0,\"start\":1,\"end\":2,\"label\":\"a\"}]}",
            "1:25",
        ),
    ];
    for (text, at) in cases {
        let e = read("j.json", text).expect_err(text);
        let pos = e.pos.map(|p| p.to_string()).unwrap_or_default();
        assert_eq!(pos, at, "{text}: {e}");
    }
    let deep = "[".repeat(10_000);
    let e = read("d.json", &deep).expect_err("deep");
    assert!(matches!(e.kind, ErrorKind::JsonTooDeep), "{e}");
}

#[test]
fn gaps_are_allowed_and_zero_duration_segments_kept() {
    let t = read(
        "g.csv",
        "start,end,label\n0.1,0.2,a\n0.5,0.5,b\n0.7,0.9,c\n",
    )
    .expect("gaps");
    assert_eq!(t.segments.len(), 3);
    assert_eq!(t.segments[1].duration(), 0.0);
}

#[test]
fn unknown_format_and_empty_inputs() {
    let e = read("noext", "just words here\n").expect_err("unknown");
    assert!(matches!(e.kind, ErrorKind::UnknownFormat));
    for name in ["e.lab", "e.pho", "e.csv"] {
        let e = read(name, "\n\n").expect_err("empty");
        assert!(matches!(e.kind, ErrorKind::Empty), "{name}: {e}");
    }
    assert_eq!(Format::from_name("TextGrid"), Some(Format::TextGrid));
    assert_eq!(
        Format::from_extension("a/b/c.TEXTGRID"),
        Some(Format::TextGrid)
    );
}
