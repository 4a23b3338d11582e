//! Phone mapping of the real transcriptions vendored in `testdata/phones`.

mod transcript_support;

use visema_formats::phone::{self, Alphabet, MapError, MapWarning};
use visema_formats::transcript::Transcript;

fn read(rel: &str, tier: Option<&str>) -> Transcript {
    transcript_support::read_corpus(rel, tier).unwrap_or_else(|e| panic!("{e}"))
}

fn labels(t: &Transcript) -> impl Iterator<Item = &str> {
    t.segments.iter().map(|s| s.label.as_str())
}

#[test]
fn espeak_and_phones_tiers_of_every_ptbr_textgrid_map_without_unknown_labels() {
    for n in 1..=14 {
        let rel = format!("espeak-ptbr/ptbr{n:02}.TextGrid");
        let es = read(&rel, Some("espeak"));
        let ipa = read(&rel, Some("phones"));
        assert_eq!(phone::detect(labels(&es)), Alphabet::Espeak, "{rel}");
        assert_eq!(phone::detect(labels(&ipa)), Alphabet::Ipa, "{rel}");
        let se = phone::map_transcript(&es, None).unwrap_or_else(|e| panic!("{rel} espeak: {e}"));
        let si = phone::map_transcript(&ipa, None).unwrap_or_else(|e| panic!("{rel} phones: {e}"));
        assert!(se.warnings.is_empty() && si.warnings.is_empty(), "{rel}");
        for p in se.phones.iter().chain(&si.phones) {
            assert!(
                phone::is_canonical(p.phone),
                "{rel}: {} not canonical",
                p.phone
            );
            assert!(p.end > p.start);
        }
        // Label by label the two tiers agree, except where this project reads espeak's
        // mnemonics differently from espeak's own IPA: `R` (cluster r) is the tap ɾ, and `;`
        // (linking glide, no IPA in the phones tier) is j.
        for (a, b) in es.segments.iter().zip(&ipa.segments) {
            let pa = phone::map(&a.label, Alphabet::Espeak).expect("espeak label");
            let pb = phone::map(&b.label, Alphabet::Ipa).expect("ipa label");
            match a.label.as_str() {
                "R" => assert_eq!((pa.as_slice(), pb.as_slice()), (&["ɾ"][..], &["r"][..])),
                ";" => assert_eq!((pa.as_slice(), pb.as_slice()), (&["j"][..], &["_"][..])),
                _ => assert_eq!(pa, pb, "{rel}: espeak {:?} vs ipa {:?}", a.label, b.label),
            }
        }
    }
}

#[test]
fn espeak_diphthongs_nasals_and_affricates_are_one_phone_each() {
    let es = read("espeak-ptbr/ptbr04.TextGrid", Some("espeak"));
    let seq = phone::map_transcript(&es, Some(Alphabet::Espeak)).expect("map");
    let got: Vec<&str> = seq.phones.iter().map(|p| p.phone).collect();
    // "A mãe comeu pão com feijão e sim"
    assert!(got.contains(&"ɐ\u{303}ʊ\u{303}"), "{got:?}");
    assert!(got.contains(&"eʊ"), "{got:?}");
    // One phone per non-pause interval: nothing was split.
    let non_pause = es.segments.iter().filter(|s| !s.is_pause()).count();
    assert_eq!(
        seq.phones.iter().filter(|p| p.phone != "_").count(),
        non_pause
    );
    for p in &seq.phones {
        if let Some(i) = p.segment {
            assert_eq!((p.start, p.end), (es.segments[i].start, es.segments[i].end));
        }
    }
}

#[test]
fn espeak_tsv_maps_to_the_same_phones_as_its_textgrid() {
    for n in 1..=14 {
        let tsv = read(&format!("espeak-ptbr/ptbr{n:02}.tsv"), None);
        let tg = read(&format!("espeak-ptbr/ptbr{n:02}.TextGrid"), Some("espeak"));
        let a = phone::map_transcript(&tsv, None).expect("tsv");
        let b = phone::map_transcript(&tg, None).expect("tg");
        assert_eq!(a.alphabet, Alphabet::Espeak);
        let pa: Vec<_> = a.phones.iter().map(|p| p.phone).collect();
        let pb: Vec<_> = b.phones.iter().map(|p| p.phone).collect();
        assert_eq!(pa, pb, "ptbr{n:02}");
        for (x, y) in a.phones.iter().zip(&b.phones) {
            assert!((x.start - y.start).abs() < 1e-9 && (x.end - y.end).abs() < 1e-9);
        }
        // The TSV's zero-length final `_` is reported, not silently kept.
        assert!(
            a.warnings
                .iter()
                .all(|w| matches!(w, MapWarning::ZeroDuration { .. })),
            "{:?}",
            a.warnings
        );
    }
}

#[test]
fn english_corpus_files_map_in_their_alphabets() {
    // (file, tier, alphabet detect must find)
    let cases = [
        ("hts-lab-en/arctic_a0009_phone.lab", None, Alphabet::Arpabet),
        ("hts-lab-en/arctic_a0009_state.lab", None, Alphabet::Arpabet),
        ("mfa-en/mfa_michael.TextGrid", None, Alphabet::Ipa),
        ("praatio-en/mary.TextGrid", None, Alphabet::Ipa),
        ("praatio-en/damon_set_test.TextGrid", None, Alphabet::XSampa),
    ];
    for (rel, tier, alphabet) in cases {
        let t = read(rel, tier);
        assert_eq!(phone::detect(labels(&t)), alphabet, "{rel}");
        let seq = phone::map_transcript(&t, None).unwrap_or_else(|e| panic!("{rel}: {e}"));
        assert_eq!(seq.alphabet, alphabet);
        assert!(seq.phones.first().is_some_and(|p| p.start == 0.0));
        assert!((seq.phones.last().map_or(0.0, |p| p.end) - t.end()).abs() < 1e-12);
    }
    let mfa = read("mfa-en/mfa_michael.TextGrid", None);
    let seq = phone::map_transcript(&mfa, Some(Alphabet::Ipa)).expect("mfa");
    let got: Vec<&str> = seq.phones.iter().map(|p| p.phone).collect();
    // montreal forced aligner: tʲ -> t, ɫ -> l, aj -> aɪ (one phone).
    assert_eq!(
        got,
        [
            "m", "ɑ", "n", "t", "ɹ", "i", "ɒ", "l", "f", "ɒ", "ɹ", "s", "t", "ə", "l", "aɪ", "n",
            "ɚ"
        ]
    );
    let hts = read("hts-lab-en/arctic_a0009_phone.lab", None);
    let seq = phone::map_transcript(&hts, None).expect("hts");
    let got: Vec<&str> = seq.phones.iter().take(5).map(|p| p.phone).collect();
    assert_eq!(got, ["_", "h", "i", "t", "ɝ"]);
}

#[test]
fn unknown_labels_are_reported_with_index_and_time() {
    // bobby_phones has "PT", which is not ARPAbet.
    let t = read("praatio-en/bobby_phones.TextGrid", None);
    assert_eq!(phone::detect(labels(&t)), Alphabet::Arpabet);
    let e = phone::map_transcript(&t, None).expect_err("PT is unknown");
    let MapError::UnknownLabels { alphabet, unknown } = &e else {
        panic!("{e}")
    };
    assert_eq!(*alphabet, Alphabet::Arpabet);
    assert_eq!(unknown.len(), 1);
    assert_eq!((unknown[0].index, unknown[0].label.as_str()), (7, "PT"));
    assert_eq!(unknown[0].start, t.segments[7].start);
    assert!(
        e.to_string().contains("segment 8 (0.521-0.658 s): \"PT\""),
        "{e}"
    );
    // Lenient: a pause in its place and a warning; the rest maps.
    let seq = transcript_support::map_lenient(&t, None).expect("lenient");
    assert_eq!(seq.warnings.len(), 1);
    assert!(matches!(&seq.warnings[0], MapWarning::Unknown(u) if u.index == 7));
    let pt = seq
        .phones
        .iter()
        .find(|p| p.segment == Some(7))
        .expect("segment 7");
    assert_eq!(pt.phone, "_");
    // Words are not phones: short_segments' "blah2" is unknown in IPA, espeak and ARPAbet (X-SAMPA,
    // where every ASCII character is a symbol, reads it as b l a h ø).
    let w = read("mfa-en/short_segments.TextGrid", None);
    for a in [Alphabet::Ipa, Alphabet::Espeak, Alphabet::Arpabet] {
        if let Err(MapError::UnknownLabels { unknown, .. }) = phone::map_transcript(&w, Some(a)) {
            assert!(unknown.iter().any(|u| u.label == "blah2"));
        } else {
            panic!("{a}: words mapped as phones");
        }
    }
}
