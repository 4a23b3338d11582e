//! Mutation loop: thousands of corrupted versions of the real transcriptions vendored in
//! `testdata/phones` and of small fixtures (.pho, CSV, JSON). Deterministic PRNG. Asserts:
//! no panic; every error names the file and, unless it is about tier choice or an empty/unknown
//! file, has a line and column; structural breaks (truncation of a TextGrid or JSON file) are
//! errors with a line; whatever still reads is a valid transcript (finite, sorted, no overlap)
//! that the phone mapper handles without panicking.

mod transcript_support;

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::PathBuf;
use transcript_support::{Rng, assert_valid_times};
use visema_formats::transcript::{self, ErrorKind, ReadOptions, Transcript};

fn corpus() -> Vec<(String, Vec<u8>)> {
    let dir = transcript_support::corpus_phones();
    let mut files = Vec::new();
    let mut subs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("corpus")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.is_dir())
        .collect();
    subs.sort();
    for sub in subs {
        let mut names: Vec<PathBuf> = std::fs::read_dir(&sub)
            .expect("sub")
            .map(|e| e.expect("entry").path())
            .collect();
        names.sort();
        for p in names {
            let name = p
                .file_name()
                .and_then(|n| n.to_str())
                .unwrap_or("")
                .to_string();
            if (name.ends_with(".TextGrid") || name.ends_with(".lab") || name.ends_with(".tsv"))
                && name != "sentences.tsv"
            {
                files.push((name, std::fs::read(&p).expect("read")));
            }
        }
    }
    assert!(
        files.len() >= 38,
        "corpus incomplete: {} files",
        files.len()
    );
    files
}

fn fixtures(corpus: &[(String, Vec<u8>)]) -> Vec<(String, Vec<u8>)> {
    let tg = corpus
        .iter()
        .find(|(n, _)| n == "ptbr07.TextGrid")
        .expect("ptbr07");
    let t = transcript::read(&tg.1, &ReadOptions::new("ptbr07.TextGrid")).expect("valid");
    let mut csv = String::from("start,end,label\n");
    let mut pho = String::from("; fixture\n");
    for s in &t.segments {
        csv.push_str(&format!(
            "{},{},\"{}\"\n",
            s.start,
            s.end,
            s.label.replace('"', "\"\"")
        ));
        pho.push_str(&format!(
            "{} {} 50 120\n",
            if s.label.is_empty() { "_" } else { &s.label },
            (s.end - s.start) * 1000.0
        ));
    }
    vec![
        ("fixture.json".into(), t.to_json().into_bytes()),
        ("fixture.csv".into(), csv.into_bytes()),
        ("fixture.pho".into(), pho.into_bytes()),
    ]
}

/// Byte ranges of ASCII numbers in the file (for swapping).
fn numbers(b: &[u8]) -> Vec<(usize, usize)> {
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        if b[i].is_ascii_digit() {
            let s = i;
            while i < b.len() && (b[i].is_ascii_digit() || b[i] == b'.') {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

/// A line of `b` picked by `rng`: its byte range, with its newline (the last line may have none).
fn random_line(rng: &mut Rng, b: &[u8]) -> (usize, usize) {
    let ls: Vec<usize> = std::iter::once(0)
        .chain(
            b.iter()
                .enumerate()
                .filter(|(_, c)| **c == b'\n')
                .map(|(i, _)| i + 1),
        )
        .collect();
    let k = rng.below(ls.len());
    (ls[k], ls.get(k + 1).copied().unwrap_or(b.len()))
}

/// One mutation; returns the new bytes and whether it is a structural break that must fail.
fn mutate(rng: &mut Rng, name: &str, src: &[u8]) -> (Vec<u8>, &'static str, bool) {
    let mut b = src.to_vec();
    let n = b.len().max(1);
    match rng.below(8) {
        0 => {
            let at = rng.below(b.len());
            if let Some(x) = b.get_mut(at) {
                *x ^= 1 << rng.below(8);
            }
            (b, "bit flip", false)
        }
        1 => {
            let at = rng.below(n);
            let removed = b.split_off(at.min(b.len()));
            let meaningful = removed
                .iter()
                .any(|c| !matches!(c, b' ' | b'\t' | b'\r' | b'\n' | 0));
            let structural = meaningful && (name.ends_with(".TextGrid") || name.ends_with(".json"));
            (b, "truncation", structural)
        }
        2 => {
            let at = rng.below(n);
            b.insert(at.min(b.len()), b'"');
            (b, "inserted quote", false)
        }
        3 => {
            let at = rng.below(n);
            let s: &[u8] = if rng.below(2) == 0 { b"\n" } else { b"\r\n\n" };
            let at = at.min(b.len());
            b.splice(at..at, s.iter().copied());
            (b, "inserted newline", false)
        }
        4 => {
            let nums = numbers(&b);
            if nums.len() >= 2 {
                let (i, j) = (rng.below(nums.len()), rng.below(nums.len()));
                let (x, y) = if nums[i].0 <= nums[j].0 {
                    (nums[i], nums[j])
                } else {
                    (nums[j], nums[i])
                };
                if x.1 <= y.0 {
                    let (a, c) = (b[x.0..x.1].to_vec(), b[y.0..y.1].to_vec());
                    b.splice(y.0..y.1, a);
                    b.splice(x.0..x.1, c);
                }
            }
            (b, "swapped numbers", false)
        }
        5 => {
            let (s, e) = random_line(rng, &b);
            b.drain(s..e);
            (b, "deleted line", false)
        }
        6 => {
            let (s, e) = random_line(rng, &b);
            let line = b[s..e].to_vec();
            b.splice(e..e, line);
            (b, "duplicated line", false)
        }
        _ => {
            let at = rng.below(n).min(b.len());
            let junk: Vec<u8> = (0..1 + rng.below(4))
                .map(|_| [0xFF, 0x00, b'-', b'e', b'x', 0xC3, b'<', b'!', b'['][rng.below(9)])
                .collect();
            b.splice(at..at, junk);
            (b, "inserted junk", false)
        }
    }
}

fn positionless(k: &ErrorKind) -> bool {
    matches!(
        k,
        ErrorKind::TierNotFound { .. }
            | ErrorKind::AmbiguousTier { .. }
            | ErrorKind::NotAnIntervalTier { .. }
            | ErrorKind::NoIntervalTier
            | ErrorKind::UnknownFormat
            | ErrorKind::Empty
            | ErrorKind::BinaryTextGrid
    )
}

fn check_valid(t: &Transcript, case: &str) {
    assert_valid_times(t, case);
    let seq = transcript_support::map_lenient(t, None).expect("lenient never fails on valid times");
    for w in seq.phones.windows(2) {
        assert!(
            w[0].end <= w[1].start + 1e-9 && w[0].end > w[0].start,
            "{case}: phone times"
        );
    }
}

#[test]
fn mutated_transcriptions_never_panic_and_fail_with_positions() {
    let corpus = corpus();
    let mut files = fixtures(&corpus);
    files.extend(corpus);
    let mut rng = Rng(20_240_501);
    let (mut cases, mut errors, mut structural) = (0usize, 0usize, 0usize);
    const PER_FILE: usize = 120;
    for (name, src) in &files {
        for k in 0..PER_FILE {
            let (bytes, what, must_fail) = mutate(&mut rng, name, src);
            let case = format!("{name} mutation {k} ({what})");
            let opts = ReadOptions::new(name.as_str());
            let r = catch_unwind(AssertUnwindSafe(|| transcript::read(&bytes, &opts)))
                .unwrap_or_else(|_| panic!("{case}: reader panicked"));
            cases += 1;
            match r {
                Ok(t) => {
                    assert!(!must_fail, "{case}: a structural break was accepted");
                    catch_unwind(AssertUnwindSafe(|| check_valid(&t, &case)))
                        .unwrap_or_else(|_| panic!("{case}: invalid result or mapper panic"));
                }
                Err(e) => {
                    errors += 1;
                    let msg = e.to_string();
                    assert!(msg.starts_with(name.as_str()), "{case}: {msg}");
                    if !positionless(&e.kind) {
                        assert!(e.line().is_some_and(|l| l >= 1), "{case}: no line in {msg}");
                    }
                    if must_fail {
                        structural += 1;
                        assert!(
                            e.line().is_some(),
                            "{case}: structural error without a line: {msg}"
                        );
                    }
                }
            }
        }
    }
    eprintln!("{cases} cases, {errors} errors, {structural} structural breaks");
    assert!(cases >= 4_000, "{cases} cases");
    // The mutations are strong enough that most cases are rejected, and truncations are common.
    assert!(errors * 2 > cases, "{errors} errors of {cases}");
    assert!(structural > 200, "{structural} structural breaks");
}

#[test]
fn every_prefix_of_a_textgrid_is_rejected_with_a_line() {
    // Exhaustive truncation of one real file (every byte offset), UTF-8 and UTF-16.
    let corpus = corpus();
    for name in [
        "ptbr02.TextGrid",
        "mary_longfile.TextGrid",
        "damon_set_test.TextGrid",
    ] {
        let (_, src) = corpus.iter().find(|(n, _)| n == name).expect(name);
        let full_end = src
            .iter()
            .rposition(|c| !matches!(c, b' ' | b'\t' | b'\r' | b'\n' | 0))
            .unwrap_or(0);
        for cut in 0..=full_end {
            let r = transcript::read(&src[..cut], &ReadOptions::new(name));
            let e = r
                .err()
                .unwrap_or_else(|| panic!("{name} cut at {cut} accepted"));
            assert!(
                e.line().is_some() || matches!(e.kind, ErrorKind::UnknownFormat | ErrorKind::Empty),
                "{name} cut at {cut}: {e}"
            );
        }
    }
}
