//! What the transcript and phone tests share: a deterministic PRNG for mutation loops, the real
//! transcriptions vendored in `testdata/phones`, reading a fixture string, building the segments
//! a test expects, the check every transcript that reads must pass, and the lenient mapping.

#![allow(dead_code, reason = "each test file uses the part it needs")]

use std::path::PathBuf;
use visema_formats::phone::{self, Alphabet, MapError, MapOptions, PhoneSequence};
use visema_formats::transcript::{self, ReadOptions, Segment, Transcript, TranscriptError};

/// The tests' deterministic PRNG (SplitMix64), for the mutation loops.
#[allow(unused_imports, reason = "not every test file uses it")]
pub use visema_testkit::Rng;

/// `testdata/phones`: the real timed transcriptions vendored in the repository (espeak-ng
/// pt-BR, praatio, MFA, HTS), one folder per set with its SOURCE and licence.
pub fn corpus_phones() -> PathBuf {
    visema_testkit::testdata("phones")
}

/// Reads the fixture `text` as the file `name` (its extension may decide the format).
pub fn read(name: &str, text: &str) -> Result<Transcript, TranscriptError> {
    transcript::read(text.as_bytes(), &ReadOptions::new(name))
}

/// Reads the tier `tier` of the fixture `text`, as the file `name`.
pub fn read_tier(name: &str, text: &str, tier: &str) -> Result<Transcript, TranscriptError> {
    let mut o = ReadOptions::new(name);
    o.tier = Some(tier.into());
    transcript::read(text.as_bytes(), &o)
}

/// The segment `label` from `start` to `end` (s).
pub fn seg(start: f64, end: f64, label: &str) -> Segment {
    Segment {
        start,
        end,
        label: label.into(),
    }
}

/// Asserts what every transcript a reader returns holds, whatever the input: finite times, no
/// segment before 0 s or ending before it starts, none starting before the previous one ends
/// (1 ns of rounding allowed). `case` names the input in a failure.
#[track_caller]
pub fn assert_valid_times(t: &Transcript, case: &str) {
    for (i, s) in t.segments.iter().enumerate() {
        assert!(
            s.start.is_finite() && s.end.is_finite() && s.start >= 0.0 && s.end >= s.start,
            "{case}: segment {i} {s:?}"
        );
        if i > 0 {
            assert!(
                s.start >= t.segments[i - 1].end - 1e-9,
                "{case}: overlap at {i}"
            );
        }
    }
}

/// Reads the corpus file `rel` (a path below `testdata/phones`), its tier `tier` or the default
/// one. A file that cannot be read fails the test.
pub fn read_corpus(rel: &str, tier: Option<&str>) -> Result<Transcript, TranscriptError> {
    let path = corpus_phones().join(rel);
    let bytes = std::fs::read(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut o = ReadOptions::new(rel);
    o.tier = tier.map(String::from);
    transcript::read(&bytes, &o)
}

/// Maps `t` leniently (unknown labels become pauses, with a warning) in `alphabet`, or the
/// detected one.
pub fn map_lenient(t: &Transcript, alphabet: Option<Alphabet>) -> Result<PhoneSequence, MapError> {
    phone::map_transcript_with(
        t,
        &MapOptions {
            alphabet,
            lenient: true,
        },
    )
}
