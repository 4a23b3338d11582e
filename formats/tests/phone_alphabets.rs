//! The canonical inventory and each alphabet's mapping onto it, on hand-written labels.

mod transcript_support;

use visema_formats::phone::{self, Alphabet, DIPHTHONGS, INVENTORY, MapError, MapWarning};
use visema_formats::transcript::{Segment, Transcript};

fn m(label: &str, a: Alphabet) -> Vec<&'static str> {
    phone::map(label, a).unwrap_or_else(|e| panic!("{e}"))
}

/// Asserts that each label of `cases` maps in `a` to its phones (a failure names the label).
#[track_caller]
fn assert_maps(a: Alphabet, cases: &[(&str, &[&str])]) {
    for (label, want) in cases {
        assert_eq!(m(label, a), *want, "{a}: {label:?}");
    }
}

#[test]
fn inventory_is_as_in_the_architecture_and_consistent() {
    // The phones ARCHITECTURE.md lists.
    let listed = "_ p b m f v t d n s z ʃ ʒ l ʎ ɲ k g ɾ x ɣ h ʁ χ r tʃ dʒ w j ŋ θ ð ɹ ʔ i e ɛ a ɔ \
                  o u ɪ ɐ ʊ ə æ ʌ ɑ ɒ ɚ ɝ y ĩ ẽ ɐ\u{303} õ ũ w\u{303} j\u{303}";
    for p in listed.split_whitespace() {
        assert!(INVENTORY.contains(&p), "{p} missing");
    }
    // NFC: the precomposed nasal letters, never base + tilde where a precomposed letter exists.
    for p in INVENTORY.iter().chain(DIPHTHONGS) {
        for bad in [
            "i\u{303}", "e\u{303}", "o\u{303}", "u\u{303}", "a\u{303}", "\u{261}",
        ] {
            assert!(!p.contains(bad), "{p:?} is not NFC/canonical");
        }
    }
    for p in INVENTORY {
        let kinds = [
            phone::is_pause(p),
            phone::is_vowel(p),
            phone::is_consonant(p),
        ];
        assert_eq!(
            kinds.iter().filter(|k| **k).count(),
            1,
            "{p} must be exactly one of pause/vowel/consonant"
        );
    }
    for d in DIPHTHONGS {
        let (a, b) = phone::split_diphthong(d).unwrap_or_else(|| panic!("{d} does not split"));
        assert!(phone::is_monophthong(a) && phone::is_monophthong(b), "{d}");
        assert_eq!(format!("{a}{b}"), *d);
        assert!(phone::is_vowel(d) && !phone::is_consonant(d));
    }
    assert_eq!(phone::split_diphthong("ɐ̃ʊ̃"), Some(("ɐ̃", "ʊ̃")));
    assert_eq!(phone::split_diphthong("aɪ"), Some(("a", "ɪ")));
    assert_eq!(phone::split_diphthong("a"), None);
    assert_eq!(phone::split_diphthong("tʃ"), None);
    assert!(phone::is_nasal("ɐ̃ʊ̃") && phone::is_nasal("j̃") && !phone::is_nasal("m"));
}

#[test]
fn ipa_normalisation() {
    use Alphabet::Ipa;
    let cases: &[(&str, &[&str])] = &[
        ("ˈa", &["a"]),
        ("aː", &["a"]),
        ("ɡ", &["g"]),
        ("ã", &["ɐ̃"]),
        ("a\u{303}", &["ɐ̃"]),
        ("ɐ̃", &["ɐ̃"]),
        ("e\u{303}", &["ẽ"]),
        ("ẽ", &["ẽ"]),
        ("ɛ̃", &["ẽ"]),
        ("ɐ̃ʊ̃", &["ɐ̃ʊ̃"]),
        ("ɐ̃w̃", &["ɐ̃ʊ̃"]),
        ("õj̃", &["õɪ̃"]),
        ("ẽj", &["ẽɪ̃"]),
        ("t͡ʃ", &["tʃ"]),
        ("tʃ", &["tʃ"]),
        ("ʧ", &["tʃ"]),
        ("d͜ʒ", &["dʒ"]),
        ("tʲ", &["t"]),
        ("tʰ", &["t"]),
        ("ɫ", &["l"]),
        ("n̩", &["n"]),
        ("i̯", &["i"]),
        ("aj", &["aɪ"]),
        ("aw", &["aʊ"]),
        ("ej", &["eɪ"]),
        ("ow", &["oʊ"]),
        ("ɔj", &["ɔɪ"]),
        ("eʊ", &["eʊ"]),
        ("aɪ", &["aɪ"]),
        ("ja", &["j", "a"]),
        ("aja", &["a", "j", "a"]),
        ("ə˞", &["ɚ"]),
        ("ʀ", &["ʁ"]),
        ("ʁ̥", &["ʁ"]),
        ("ɽ", &["ɾ"]),
        ("ɻ", &["ɹ"]),
        ("r", &["r"]),
        ("ts", &["t", "s"]),
        ("pa", &["p", "a"]),
        ("œ", &["ɔ"]),
        ("ɜː", &["ə"]),
        ("ɑ̃", &["ɐ̃"]),
        ("aa", &["a"]),
        ("", &["_"]),
        ("sil", &["_"]),
    ];
    assert_maps(Ipa, cases);
    let e = phone::map("a3", Ipa).expect_err("digit");
    assert_eq!(e.at, 1);
    assert!(phone::map("ˈ", Ipa).is_err());
}

#[test]
fn xsampa_brazilian_portuguese() {
    use Alphabet::XSampa;
    let cases: &[(&str, &[&str])] = &[
        ("6", &["ɐ"]),
        ("E", &["ɛ"]),
        ("O", &["ɔ"]),
        ("S", &["ʃ"]),
        ("Z", &["ʒ"]),
        ("J", &["ɲ"]),
        ("L", &["ʎ"]),
        ("4", &["ɾ"]),
        ("r", &["r"]),
        ("R", &["ʁ"]),
        ("x", &["x"]),
        ("X", &["χ"]),
        ("h", &["h"]),
        ("6~", &["ɐ̃"]),
        ("a~", &["ɐ̃"]),
        ("e~", &["ẽ"]),
        ("i~", &["ĩ"]),
        ("o~", &["õ"]),
        ("u~", &["ũ"]),
        ("6~w~", &["ɐ̃ʊ̃"]),
        ("o~j~", &["õɪ̃"]),
        ("w~", &["w̃"]),
        ("j~", &["j̃"]),
        ("tS", &["tʃ"]),
        ("dZ", &["dʒ"]),
        ("aw", &["aʊ"]),
        ("ej", &["eɪ"]),
        ("\"a:", &["a"]),
        ("r\\", &["ɹ"]),
        ("@`", &["ɚ"]),
        ("{", &["æ"]),
        ("t_h", &["t"]),
        ("e_~", &["ẽ"]),
        ("eI", &["eɪ"]),
    ];
    assert_maps(XSampa, cases);
    assert!(phone::map("ɐ", XSampa).is_err());
    assert!(phone::map("*", XSampa).is_err());
}

#[test]
fn espeak_ptbr_mnemonics() {
    use Alphabet::Espeak;
    let cases: &[(&str, &[&str])] = &[
        ("&", &["ɐ"]),
        ("&~", &["ɐ̃"]),
        ("&U~", &["ɐ̃ʊ̃"]),
        ("oI~", &["õɪ̃"]),
        ("o~", &["õ"]),
        ("u~", &["ũ"]),
        ("e~", &["ẽ"]),
        ("i~", &["ĩ"]),
        ("aI", &["aɪ"]),
        ("aU", &["aʊ"]),
        ("eI", &["eɪ"]),
        ("eU", &["eʊ"]),
        ("EI", &["ɛɪ"]),
        ("EU", &["ɛʊ"]),
        ("OI", &["ɔɪ"]),
        ("iU", &["iʊ"]),
        ("oI", &["oɪ"]),
        ("uI", &["uɪ"]),
        ("x", &["x"]),
        ("*", &["ɾ"]),
        ("**", &["ɾ"]),
        ("R", &["ɾ"]),
        ("r", &["r"]),
        ("tS", &["tʃ"]),
        ("dZ", &["dʒ"]),
        ("n^", &["ɲ"]),
        ("l^", &["ʎ"]),
        (";", &["j"]),
        ("_:", &["_"]),
        ("_", &["_"]),
        ("_!", &["_"]),
        ("N", &["ŋ"]),
        ("y", &["ɪ"]),
        ("E", &["ɛ"]),
        ("O", &["ɔ"]),
        ("U", &["ʊ"]),
        ("I", &["ɪ"]),
        ("@-", &["ə"]),
        ("s#", &["z"]),
        ("ts", &["t", "s"]),
        ("a:", &["a"]),
        ("'a", &["a"]),
        ("S", &["ʃ"]),
        ("Z", &["ʒ"]),
        ("g", &["g"]),
        ("h", &["h"]),
    ];
    assert_maps(Espeak, cases);
    assert!(phone::map("6", Espeak).is_err());
}

#[test]
fn every_espeak_pt_phoneme_maps() {
    // The pt, base2, base1 and consonants phoneme tables of espeak-ng 1.51 (as listed in
    // espeak-ng-data/phontab), minus the virtual and stress entries that never label a phone.
    let all = "_: _ _! _| _:: * r a e i ; o u t p k n R R2 R3 r\" l j w l/ l/2 l/3 l^ l. L/ L h m n. n^ N ** r. \
               b d d[ t[ dZ tS dZ; tS; J c g B f v v# D T z s Z S z. s. z; s; Z; S; J^ C Q x Q^ Q\" q l# X \
               @ @- m- n- N- l- r- r/ E O U y I e~ i~ o~ u~ &~ &U~ oI~ & &/ A i/ OI EU s# Y aU eU iU aI eI EI oI \
               uI w2 ts dz a/ ?";
    for l in all.split_whitespace() {
        let p = m(l, Alphabet::Espeak);
        assert!(p.iter().all(|x| phone::is_canonical(x)), "{l} -> {p:?}");
    }
}

#[test]
fn arpabet_with_stress_and_pauses() {
    use Alphabet::Arpabet;
    let cases: &[(&str, &[&str])] = &[
        ("AA1", &["ɑ"]),
        ("ae", &["æ"]),
        ("AH0", &["ə"]),
        ("AH1", &["ʌ"]),
        ("AO2", &["ɔ"]),
        ("AW", &["aʊ"]),
        ("AY1", &["aɪ"]),
        ("B", &["b"]),
        ("CH", &["tʃ"]),
        ("DH", &["ð"]),
        ("EH", &["ɛ"]),
        ("ER0", &["ɚ"]),
        ("ER1", &["ɝ"]),
        ("EY", &["eɪ"]),
        ("HH", &["h"]),
        ("IH", &["ɪ"]),
        ("IY", &["i"]),
        ("JH", &["dʒ"]),
        ("NG", &["ŋ"]),
        ("OW", &["oʊ"]),
        ("OY", &["ɔɪ"]),
        ("R", &["ɹ"]),
        ("SH", &["ʃ"]),
        ("TH", &["θ"]),
        ("UH", &["ʊ"]),
        ("UW", &["u"]),
        ("Y", &["j"]),
        ("ZH", &["ʒ"]),
        ("ax", &["ə"]),
        ("sil", &["_"]),
        ("sp", &["_"]),
        ("spn", &["_"]),
        ("pau", &["_"]),
        ("HH AH0", &["h", "ə"]),
    ];
    assert_maps(Arpabet, cases);
    let e = phone::map("HH XX", Arpabet).expect_err("XX");
    assert_eq!(e.at, 3);
}

#[test]
fn detection_is_deterministic_and_documented() {
    assert_eq!(phone::detect(["ˈa", "b"]), Alphabet::Ipa);
    assert_eq!(phone::detect(["a", "b", "d"]), Alphabet::Ipa);
    assert_eq!(phone::detect(["p", "a", "p", "aI", "&"]), Alphabet::Espeak);
    assert_eq!(phone::detect(["p", "6", "4", "a", "J"]), Alphabet::XSampa);
    assert_eq!(phone::detect(["HH", "AH0", "L", "OW1"]), Alphabet::Arpabet);
    assert_eq!(
        phone::detect(["sil", "hh", "iy", "t", "er"]),
        Alphabet::Arpabet
    );
    assert_eq!(phone::detect(Vec::<&str>::new()), Alphabet::Ipa);
    for a in Alphabet::ALL {
        assert_eq!(Alphabet::from_name(a.name()), Some(a));
    }
    assert_eq!(Alphabet::from_name("X-SAMPA"), Some(Alphabet::XSampa));
}

fn tr(segs: &[(f64, f64, &str)]) -> Transcript {
    Transcript {
        segments: segs
            .iter()
            .map(|&(start, end, label)| Segment {
                start,
                end,
                label: label.into(),
            })
            .collect(),
    }
}

#[test]
fn map_transcript_fills_gaps_merges_pauses_splits_clusters_and_drops_zero_durations() {
    let t = tr(&[
        (0.1, 0.2, "pa"),
        (0.2, 0.3, ""),
        (0.4, 0.5, "aɪ"),
        (0.5, 0.5, "x"),
        (0.5, 0.6, "tʃ"),
    ]);
    let s = phone::map_transcript(&t, Some(Alphabet::Ipa)).expect("map");
    let got: Vec<(&str, f64, f64, Option<usize>)> = s
        .phones
        .iter()
        .map(|p| (p.phone, p.start, p.end, p.segment))
        .collect();
    assert_eq!(
        got,
        [
            ("_", 0.0, 0.1, None),
            ("p", 0.1, 0.15000000000000002, Some(0)),
            ("a", 0.15000000000000002, 0.2, Some(0)),
            ("_", 0.2, 0.4, Some(1)),
            ("aɪ", 0.4, 0.5, Some(2)),
            ("tʃ", 0.5, 0.6, Some(4)),
        ]
    );
    assert_eq!(
        s.warnings,
        [MapWarning::ZeroDuration {
            index: 3,
            time: 0.5,
            label: "x".into()
        }]
    );
    // Contiguous, positive durations.
    for w in s.phones.windows(2) {
        assert_eq!(w[0].end, w[1].start);
    }
}

#[test]
fn strict_and_lenient_unknown_labels() {
    let t = tr(&[
        (0.0, 0.1, "a"),
        (0.1, 0.2, "Q9"),
        (0.2, 0.3, "b"),
        (0.3, 0.4, "§"),
    ]);
    let e = phone::map_transcript(&t, Some(Alphabet::Ipa)).expect_err("strict");
    match &e {
        MapError::UnknownLabels { unknown, .. } => {
            assert_eq!(unknown.iter().map(|u| u.index).collect::<Vec<_>>(), [1, 3]);
            assert_eq!((unknown[1].start, unknown[1].end), (0.3, 0.4));
        }
        other => panic!("{other}"),
    }
    assert!(
        e.to_string().contains("segment 2 (0.100-0.200 s): \"Q9\""),
        "{e}"
    );
    let s = transcript_support::map_lenient(&t, Some(Alphabet::Ipa)).expect("lenient");
    assert_eq!(
        s.phones.iter().map(|p| p.phone).collect::<Vec<_>>(),
        ["a", "_", "b", "_"]
    );
    assert_eq!(s.warnings.len(), 2);
    // Times a reader would reject are an error, not a panic.
    let bad = tr(&[(0.2, 0.3, "a"), (0.1, 0.2, "b")]);
    assert!(matches!(
        phone::map_transcript(&bad, None),
        Err(MapError::InvalidTimes { index: 1, .. })
    ));
    let nan = tr(&[(f64::NAN, 0.3, "a")]);
    assert!(matches!(
        phone::map_transcript(&nan, None),
        Err(MapError::InvalidTimes { index: 0, .. })
    ));
}

#[test]
fn random_labels_never_panic_and_map_to_canonical_phones() {
    // Deterministic random labels over a pool of characters from all four alphabets.
    let pool: Vec<char> =
        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789&*^~;:_-'\",.\\`{}@#/ \
                           ɐɑɒæɛɪʊəɚɝʌɔʃʒʎɲŋɾɹʁχθðʔãẽĩõũ\u{303}\u{361}ˈˌːʲʰ˞"
            .chars()
            .collect();
    let mut rng = visema_testkit::Rng(0x9E37_79B9_7F4A_7C15);
    let mut ok = 0;
    for _ in 0..20_000 {
        let len = rng.below(6);
        let label: String = (0..len).map(|_| pool[rng.below(pool.len())]).collect();
        for a in Alphabet::ALL {
            if let Ok(p) = phone::map(&label, a) {
                ok += 1;
                assert!(!p.is_empty());
                assert!(
                    p.iter().all(|x| phone::is_canonical(x)),
                    "{label:?} in {a}: {p:?}"
                );
            }
        }
    }
    assert!(ok > 1000, "the pool should give many valid labels ({ok})");
}
