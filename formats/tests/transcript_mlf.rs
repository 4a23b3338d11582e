//! HTK master label files (`#!MLF!#`): choosing the entry with `ReadOptions::item`, each entry
//! read as a `.lab` file (state-level lines merged, scores and word labels ignored), errors at
//! their real line in the whole file, and no panic on any prefix or byte mutation.

mod transcript_support;

use transcript_support::{Rng, assert_valid_times, seg};
use visema_formats::transcript::{
    self, ErrorKind, Format, ReadOptions, Transcript, TranscriptError,
};

/// Three entries as HVite writes them: state level with scores and the model name on the
/// first state line (`-f`), model level with word labels and scores (`-m`), and a plain one.
const MLF: &str = "#!MLF!#
\"*/sa1.rec\"
0 1000000 sil[2] -512.25 sil -1480.5
1000000 1500000 sil[3] -300.5
1500000 2000000 sil[4] -250.0
2000000 2600000 b[2] -410.1 b -900.7
2600000 3000000 b[3] -290.6
3000000 3500000 b[4] -200.0
.
\"*/sa2.rec\"
0 3000000 sil -1081.604736 SIL 0.0
3000000 4200000 f -1081.604736 FOUR 30.000000
4200000 5300000 ao -903.821350
5300000 5900000 r -665.931641
5900000 5900000 sp -0.103585
.
\"*/sx3.lab\"
0 2500000 m
2500000 4000000 a
.
";

fn opts(item: Option<&str>) -> ReadOptions {
    ReadOptions {
        item: item.map(String::from),
        ..ReadOptions::new("align.mlf")
    }
}

fn read(text: &str, item: Option<&str>) -> Result<Transcript, TranscriptError> {
    transcript::read(text.as_bytes(), &opts(item))
}

fn segs(t: &Transcript) -> Vec<(f64, f64, &str)> {
    t.segments
        .iter()
        .map(|s| (s.start, s.end, s.label.as_str()))
        .collect()
}

#[test]
fn each_entry_reads_like_its_own_lab_file() {
    let t = read(MLF, Some("sa1")).expect("sa1");
    // State lines merged into one segment per model; scores and model names ignored.
    assert_eq!(segs(&t), vec![(0.0, 0.2, "sil"), (0.2, 0.35, "b")]);
    let t = read(MLF, Some("sa2")).expect("sa2");
    assert_eq!(
        segs(&t),
        vec![
            (0.0, 0.3, "sil"),
            (0.3, 0.42, "f"),
            (0.42, 0.53, "ao"),
            (0.53, 0.59, "r"),
            (0.59, 0.59, "sp"),
        ]
    );
    let t = read(MLF, Some("sx3")).expect("sx3");
    assert_eq!(segs(&t), vec![(0.0, 0.25, "m"), (0.25, 0.4, "a")]);
    // The same lines as a .lab file give the same segments.
    let lab = MLF
        .split("\"*/sx3.lab\"\n")
        .nth(1)
        .and_then(|r| r.strip_suffix(".\n"))
        .expect("fixture");
    let as_lab = transcript::read(lab.as_bytes(), &ReadOptions::new("sx3.lab")).expect("lab");
    assert_eq!(as_lab, t);
}

#[test]
fn item_matching_by_stem_wildcards_and_the_items_own_stem() {
    // The item's own stem: a path or a file name with another extension finds the entry.
    for item in ["sx3", "data/sx3.wav", "sx3.lab"] {
        let t = read(MLF, Some(item)).expect(item);
        assert_eq!(t.segments[0].label, "m", "{item}");
    }
    // An HTK wildcard pattern matches any item it covers; the first matching entry wins.
    let wild = "#!MLF!#\n\"*/sa?.lab\"\n0 100 x\n.\n\"*\"\n0 100 y\n.\n";
    assert_eq!(read(wild, Some("sa7")).expect("sa7").segments[0].label, "x");
    assert_eq!(
        read(wild, Some("other")).expect("other").segments[0].label,
        "y"
    );
    // Unquoted patterns and Windows separators; CRLF line ends.
    let bare = "#!MLF!#\r\nc:\\data\\u1.lab\r\n0 100 a\r\n.\r\n";
    assert_eq!(read(bare, Some("u1")).expect("bare").segments[0].label, "a");
    // One entry: no item needed.
    let one = "#!MLF!#\n\"*/only.lab\"\n0 1000000 a\n.\n";
    assert_eq!(segs(&read(one, None).expect("one")), vec![(0.0, 0.1, "a")]);
}

#[test]
fn several_entries_without_item_and_unknown_item_list_the_stems() {
    let e = read(MLF, None).expect_err("several");
    assert_eq!(
        e.to_string(),
        "align.mlf: the MLF has several entries; name one (the item option) of: sa1, sa2, sx3"
    );
    let e = read(MLF, Some("nope")).expect_err("unknown");
    assert!(
        matches!(&e.kind, ErrorKind::MlfItemNotFound { wanted, stems, more: 0 }
            if &**wanted == "nope" && stems == &["sa1", "sa2", "sx3"]),
        "{e}"
    );
    // Many entries: the first 10 stems, then how many more.
    let mut big = String::from("#!MLF!#\n");
    for i in 0..25 {
        big.push_str(&format!("\"*/u{i:02}.lab\"\n0 100 a\n.\n"));
    }
    let e = read(&big, None).expect_err("many");
    let msg = e.to_string();
    assert!(
        msg.ends_with("u00, u01, u02, u03, u04, u05, u06, u07, u08, u09, ... (15 more)"),
        "{msg}"
    );
    assert!(read(&big, Some("u24")).is_ok());
}

#[test]
fn directory_references_are_an_error_naming_the_entry() {
    let mlf =
        "#!MLF!#\n\"*/a.lab\" -> labs/a\n\"*/b.lab\" => \"other dir\"\n\"*/c.lab\"\n0 100 c\n.\n";
    let e = read(mlf, Some("a")).expect_err("->");
    assert_eq!(
        e.to_string(),
        "align.mlf:2:1: MLF entry \"*/a.lab\" refers to the directory `labs/a` (-> or =>); read the label file from there instead"
    );
    let e = read(mlf, Some("b")).expect_err("=>");
    assert!(
        matches!(&e.kind, ErrorKind::MlfDirectoryEntry { dir, .. } if dir == "other dir"),
        "{e}"
    );
    assert_eq!(e.line(), Some(3));
    // An immediate entry in the same file still reads.
    assert_eq!(read(mlf, Some("c")).expect("c").segments[0].label, "c");
}

#[test]
fn structural_errors_have_their_line_in_the_whole_file() {
    // No final `.`: the error names the entry and points at the end of the file.
    let e = read("#!MLF!#\n\"*/a.lab\"\n0 100 a\n", None).expect_err("no dot");
    assert!(
        matches!(&e.kind, ErrorKind::MlfUnterminated { pattern } if pattern == "*/a.lab"),
        "{e}"
    );
    assert_eq!(e.line(), Some(4));
    // A garbage label line inside the chosen entry: its real line and column.
    let bad = MLF.replace("4200000 5300000 ao", "4200000 53x0000 ao");
    let e = read(&bad, Some("sa2")).expect_err("garbage number");
    assert_eq!(e.to_string(), "align.mlf:13:9: not a number: `53x0000`");
    let bad = MLF.replace("2500000 4000000 a\n", "2500000 4000000 a\njunk here\n");
    let e = read(&bad, Some("sx3")).expect_err("garbage line");
    assert!(matches!(e.kind, ErrorKind::MissingTimes { .. }), "{e}");
    assert_eq!(e.line(), Some(20));
    // An overlap inside an entry: the line of the offending segment.
    let bad = MLF.replace("5300000 5900000 r", "5000000 5900000 r");
    let e = read(&bad, Some("sa2")).expect_err("overlap");
    assert!(
        matches!(e.kind, ErrorKind::Overlap { index: 4, .. }) && e.line() == Some(14),
        "{e}"
    );
    // A label line where an entry pattern belongs.
    let e = read("#!MLF!#\n0 100 a\n.\n", None).expect_err("no pattern");
    assert!(matches!(e.kind, ErrorKind::Expected { .. }), "{e}");
    assert_eq!(e.line(), Some(2));
    // Junk after a pattern.
    let e = read("#!MLF!#\n\"*/a.lab\" junk\n0 100 a\n.\n", None).expect_err("junk");
    assert_eq!(
        (e.line(), e.pos.map(|p| p.column)),
        (Some(2), Some(11)),
        "{e}"
    );
    // An unterminated quoted pattern.
    let e = read("#!MLF!#\n\"*/a.lab\n0 100 a\n.\n", None).expect_err("quote");
    assert!(matches!(e.kind, ErrorKind::UnterminatedString), "{e}");
    // An entry without label lines.
    let e = read("#!MLF!#\n\"*/a.lab\"\n.\n", None).expect_err("empty entry");
    assert!(matches!(e.kind, ErrorKind::MlfEmptyEntry { .. }) && e.line() == Some(2));
    // A header inside an entry; a header that is not the first line of a .lab file.
    let e = read("#!MLF!#\n\"*/a.lab\"\n0 100 a\n#!MLF!#\n.\n", None).expect_err("inner");
    assert!(matches!(e.kind, ErrorKind::MasterLabelFile) && e.line() == Some(4));
    let e = transcript::read(b"0 100 a\n#!MLF!#\n", &ReadOptions::new("x.lab")).expect_err("lab");
    assert!(matches!(e.kind, ErrorKind::MasterLabelFile) && e.line() == Some(2));
    // An MLF with no entries.
    assert!(matches!(
        read("#!MLF!#\n", None).expect_err("none").kind,
        ErrorKind::Empty
    ));
}

#[test]
fn pasted_mlfs_and_detection_by_content_and_extension() {
    // Two MLFs pasted together: the second header is skipped.
    let two = format!("{MLF}#!MLF!#\n\"*/extra.lab\"\n0 100 z\n.\n");
    assert_eq!(
        read(&two, Some("extra")).expect("pasted").segments[0].label,
        "z"
    );
    // Detected from the content whatever the name, and from the `.mlf` extension.
    assert_eq!(
        transcript::detect_format(MLF.as_bytes(), "x.txt"),
        Some(Format::HtkLab)
    );
    assert_eq!(Format::from_extension("out.MLF"), Some(Format::HtkLab));
    assert_eq!(Format::from_name("mlf"), Some(Format::HtkLab));
    // With a BOM, and in UTF-16: still an MLF.
    let mut bom = b"\xEF\xBB\xBF".to_vec();
    bom.extend_from_slice(MLF.as_bytes());
    let t = transcript::read(&bom, &opts(Some("sx3"))).expect("bom");
    assert_eq!(t.segments.len(), 2);
    let mut utf16 = vec![0xFF, 0xFE];
    for u in MLF.encode_utf16() {
        utf16.extend_from_slice(&u.to_le_bytes());
    }
    let t = transcript::read(&utf16, &opts(Some("sa1"))).expect("utf16");
    assert_eq!(t.segments[1], seg(0.2, 0.35, "b"));
}

/// Whatever reads is a valid transcript; whatever fails names the file.
fn check(bytes: &[u8], item: Option<&str>, case: &str) {
    let r = std::panic::catch_unwind(|| transcript::read(bytes, &opts(item)));
    match r {
        Err(_) => panic!("{case}: panicked"),
        Ok(Ok(t)) => assert_valid_times(&t, case),
        Ok(Err(e)) => assert!(e.to_string().starts_with("align.mlf"), "{case}: {e}"),
    }
}

#[test]
fn every_prefix_and_byte_mutations_never_panic() {
    let b = MLF.as_bytes();
    for n in 0..=b.len() {
        for item in [None, Some("sa1"), Some("sa2"), Some("sx3")] {
            check(&b[..n], item, &format!("prefix {n} {item:?}"));
        }
    }
    // A cut inside an entry is an error when that entry is read (no closing `.`).
    let cut = &MLF[..MLF.find("4200000 5300000").expect("fixture")];
    assert!(read(cut, Some("sa2")).is_err());
    let mut rng = Rng(7);
    let junk = [
        b'.', b'"', b'\n', b'-', b'>', b'=', b'[', b'9', 0xFF, 0xC3, b'\\', b' ',
    ];
    for i in 0..3000 {
        let mut m = b.to_vec();
        for _ in 0..1 + rng.next_u64() % 3 {
            let at = (rng.next_u64() % m.len() as u64) as usize;
            match rng.next_u64() % 3 {
                0 => m[at] = junk[(rng.next_u64() % junk.len() as u64) as usize],
                1 => {
                    m.remove(at);
                }
                _ => m.insert(at, junk[(rng.next_u64() % junk.len() as u64) as usize]),
            }
        }
        let item = [None, Some("sa1"), Some("sa2"), Some("sx3")][i % 4];
        check(&m, item, &format!("mutation {i}"));
    }
}
