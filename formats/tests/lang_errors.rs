//! Language tables: TOML errors name the line and column; validation rejects broken tables;
//! the binary form rejects every corruption without panicking (mutation loop).

use visema_formats::lang::{LangError, LanguageTable, Slot, VisemeId};

const MINI_BASE: &str = r#"
name = "xx"
reference_mouth_width_mm = 50.0
diphthong_split = 0.6
min_pause_s = 0.1
rest_ease_s = 0.12
max_cluster = 3

[context]
pairs = [["i", "ɪ"]]
neutral = "i"

[[class]]
name = "p"
kind = "consonant"
phones = ["p", "b"]
default = "p1"
rules = [{ viseme = "p2", when = ["* p i|ɪ", "i p _"] }]

[[class]]
name = "i"
kind = "vowel"
phones = ["i"]
default = "v"

[[class]]
name = "ɪ"
kind = "vowel"
acts_as = "i"
phones = ["ɪ"]
default = "v"

[[viseme]]
name = "p1"
closure = true
at = [0.1, 0.7]
p1 = [0, 0, -1]
p2 = [0, 0, 0]
p3 = [0, 0, 1]
p4 = [0, 0, -2]

[[viseme]]
name = "p2"
at = [0.5]
p1 = [0, 3, -1]
p2 = [-3, 2, 0]
p3 = [0, 3, 1]
p4 = [0, 0, -2]

[[viseme]]
name = "v"
at = [0.5]
p1 = [0, 0, 1]
p2 = [2, -1, 0]
p3 = [0, 0, -3]
p4 = [0, -1, -4]
"#;

/// The small table above plus two filler classes holding the rest of the phone inventory
/// (validation requires every inventory phone to be in a class).
fn mini() -> String {
    use visema_formats::phone::{INVENTORY, is_consonant};
    let used = ["_", "p", "b", "i", "ɪ"];
    let rest: Vec<&str> = INVENTORY
        .iter()
        .copied()
        .filter(|p| !used.contains(p))
        .collect();
    let list = |f: &dyn Fn(&str) -> bool| {
        rest.iter()
            .filter(|p| f(p))
            .map(|p| format!("\"{p}\""))
            .collect::<Vec<_>>()
            .join(", ")
    };
    format!(
        "{MINI_BASE}\n[[class]]\nname = \"C\"\nkind = \"consonant\"\nphones = [{}]\ndefault = \"v\"\n\n[[class]]\nname = \"V\"\nkind = \"vowel\"\nphones = [{}]\ndefault = \"v\"\n",
        list(&|p| is_consonant(p)),
        list(&|p| !is_consonant(p)),
    )
}

fn parse(src: &str) -> Result<LanguageTable, LangError> {
    LanguageTable::from_toml_named(src, "mini.toml")
}

/// Line (1-based) of the first occurrence of `needle` in `src`.
fn line_of(src: &str, needle: &str) -> usize {
    src[..src.find(needle).expect("needle")]
        .matches('\n')
        .count()
        + 1
}

#[test]
fn mini_table_parses_and_decides() {
    let t = parse(&mini()).unwrap();
    let (p, i, ii) = (
        t.class_index("p").unwrap(),
        t.class_index("i").unwrap(),
        t.class_index("ɪ").unwrap(),
    );
    let v = |x: Option<VisemeId>| t.viseme(x.unwrap()).unwrap().name.as_str();
    assert_eq!(v(t.decide(p, None, Some(i))), "p2");
    assert_eq!(v(t.decide(p, Some(i), None)), "p2");
    assert_eq!(
        v(t.decide(p, None, None)),
        "p2",
        "normalised to (_, neutral i)"
    );
    assert_eq!(t.class(ii).unwrap().acts_as, i.0);
    assert_eq!(t.class(p).unwrap().rules[0].when[0].prev, Slot::Any);
    assert_eq!(t.missing_phones(&["_", "p", "b", "i", "m", "q"]), ["q"]);
}

#[test]
fn tables_must_cover_the_inventory() {
    let src = mini().replacen("phones = [\"p\", \"b\"]", "phones = [\"p\"]", 1);
    match parse(&src).unwrap_err() {
        LangError::Invalid { message, line, .. } => {
            assert!(message.to_string().contains("in no class: b"), "{message}");
            assert_eq!(line, line_of(&src, "name = \"p\""));
        }
        e => panic!("{e:?}"),
    }
    // Diphthong halves must be vowels: move ʊ (offglide of aʊ, ...) into a consonant class.
    let src = mini()
        .replacen(
            "phones = [\"p\", \"b\"]",
            "phones = [\"p\", \"b\", \"ʊ\"]",
            1,
        )
        .replacen("\"ʊ\", ", "", 1);
    let e = parse(&src).unwrap_err();
    assert!(
        e.to_string().contains("diphthong") && e.to_string().contains("ʊ"),
        "{e}"
    );
}

#[test]
fn toml_syntax_error_has_line_and_column() {
    let src = mini().replace("max_cluster = 3", "max_cluster = = 3");
    match parse(&src).unwrap_err() {
        LangError::Toml {
            name, line, column, ..
        } => {
            assert_eq!(name, "mini.toml");
            assert_eq!(line, line_of(&src, "max_cluster"));
            assert!(column > 1);
        }
        e => panic!("{e:?}"),
    }
}

#[test]
fn shape_errors_name_the_place() {
    for (from, to, needle, what) in [
        (
            "max_cluster = 3",
            "max_cluster = 300",
            "max_cluster",
            "u8 out of range",
        ),
        (
            "kind = \"vowel\"\nphones = [\"i\"]",
            "kind = \"vowl\"\nphones = [\"i\"]",
            "\"vowl\"",
            "kind",
        ),
        ("default = \"p1\"", "default = \"p9\"", "\"p9\"", "viseme"),
        ("\"* p i|ɪ\"", "\"* p i|q\"", "\"* p i|q\"", "class"),
        ("\"i p _\"", "\"i _\"", "\"i _\"", "three fields"),
        ("\"i p _\"", "\"i b _\"", "\"i b _\"", "middle field"),
        (
            "at = [0.5]\np1 = [0, 3, -1]",
            "at = [0.5]\nwat = 1\np1 = [0, 3, -1]",
            "wat",
            "unknown field",
        ),
        ("acts_as = \"i\"", "acts_as = \"zz\"", "\"zz\"", "acts_as"),
    ] {
        let src = mini().replacen(from, to, 1);
        assert_ne!(src, mini(), "{from}");
        match parse(&src).unwrap_err() {
            LangError::Toml { line, message, .. } => {
                assert_eq!(line, line_of(&src, needle), "{what}: {message}");
            }
            e => panic!("{what}: {e:?}"),
        }
    }
}

#[test]
fn validation_errors_name_the_item_and_line() {
    for (from, to, needle, what) in [
        (
            "at = [0.1, 0.7]",
            "at = [0.7, 0.1]",
            "name = \"p1\"",
            "increase",
        ),
        (
            "at = [0.1, 0.7]",
            "at = [0.1, 1.0]",
            "name = \"p1\"",
            "[0, 1)",
        ),
        (
            "p4 = [0, 0, -2]",
            "p4 = [0, 0, -200]",
            "name = \"p1\"",
            "40 mm",
        ),
        (
            "p4 = [0, 0, -2]",
            "p4 = [0, 0, nan]",
            "name = \"p1\"",
            "40 mm",
        ),
        (
            "phones = [\"ɪ\"]",
            "phones = [\"i\"]",
            "name = \"ɪ\"",
            "class",
        ),
        (
            "name = \"p2\"",
            "name = \"p1\"",
            "name = \"p1\"\nat = [0.5]",
            "twice",
        ),
        (
            "name = \"p2\"",
            "name = \"rest\"",
            "name = \"rest\"",
            "reserved",
        ),
        (
            "closure = true",
            "closure = true\naperture_mm = 1.0",
            "name = \"p1\"",
            "closure already",
        ),
        (
            "at = [0.1, 0.7]",
            "at = [0.1, 0.7]\naperture_mm = -1",
            "name = \"p1\"",
            "aperture_mm",
        ),
        (
            "reference_mouth_width_mm = 50.0",
            "reference_mouth_width_mm = 5.0",
            "reference_mouth_width_mm",
            "[20",
        ),
        (
            "diphthong_split = 0.6",
            "diphthong_split = 0.95",
            "diphthong_split",
            "[0.2",
        ),
    ] {
        let mut src = mini().replacen(from, to, 1);
        // Keep the rule's viseme reference resolvable when the viseme is renamed.
        match what {
            "twice" => src = src.replacen("viseme = \"p2\"", "viseme = \"p1\"", 1),
            "reserved" => src = src.replacen("viseme = \"p2\"", "viseme = \"rest\"", 1),
            _ => {}
        }
        assert_ne!(src, mini(), "{from}");
        match parse(&src).unwrap_err() {
            LangError::Invalid { line, message, .. } => {
                assert!(
                    message.to_string().contains(what),
                    "{what} not in {message}"
                );
                assert_eq!(line, line_of(&src, needle), "{message}");
            }
            e => panic!("{what}: {e:?}"),
        }
    }
}

/// Every single-byte change and every truncation of a valid binary is rejected with a typed
/// error (the CRC catches them; the structural checks catch what the CRC alone would miss,
/// tested separately below by re-signing mutated bodies). No panic, no huge allocation.
#[test]
fn binary_mutation_loop() {
    let path = visema_testkit::asset("lang/pt-BR.toml");
    let t = LanguageTable::from_toml(&std::fs::read_to_string(path).unwrap()).unwrap();
    let good = t.to_bytes();
    let mut cases = 0;
    for cut in 0..good.len() {
        assert!(
            LanguageTable::from_bytes(&good[..cut]).is_err(),
            "truncated at {cut}"
        );
        cases += 1;
    }
    let mut x = 0x1234_5678u32;
    for i in 0..good.len() {
        for _ in 0..2 {
            x ^= x << 13;
            x ^= x >> 17;
            x ^= x << 5;
            let mut b = good.clone();
            b[i] ^= (x as u8) | 1;
            assert!(LanguageTable::from_bytes(&b).is_err(), "flip at {i}");
            cases += 1;
        }
    }
    // Mutations re-signed with a correct CRC: the structure and validation must catch them or
    // give a table that still validates (never a panic).
    let body_end = good.len() - 4;
    let mut rejected = 0;
    for i in 12..body_end {
        for v in [0x00u8, 0xFF, 0x7F, 0x80, 0x01] {
            let mut b = good.clone();
            if b[i] == v {
                continue;
            }
            b[i] = v;
            let crc = visema_formats::lang::crc32(&b[..body_end]);
            b[body_end..].copy_from_slice(&crc.to_le_bytes());
            match LanguageTable::from_bytes(&b) {
                Ok(t2) => t2.validate().unwrap(),
                Err(_) => rejected += 1,
            }
            cases += 1;
        }
    }
    assert!(rejected > 1000, "{rejected}");
    assert!(cases > 20_000, "{cases} cases");
    // Hostile counts do not allocate beyond the input.
    let mut b = good.clone();
    b[12] = 0xFF;
    b[13] = 0xFF;
    let crc = visema_formats::lang::crc32(&b[..body_end]);
    b[body_end..].copy_from_slice(&crc.to_le_bytes());
    assert!(matches!(
        LanguageTable::from_bytes(&b),
        Err(LangError::Binary { .. })
    ));
}

#[test]
fn binary_errors_name_the_offset() {
    let t = parse(&mini()).unwrap();
    let good = t.to_bytes();
    assert_eq!(LanguageTable::from_bytes(&good).unwrap(), t);
    let mut b = good.clone();
    b[0] = b'X';
    assert_eq!(
        LanguageTable::from_bytes(&b),
        Err(LangError::Binary {
            offset: 0,
            what: "bad magic (not a visema language table)"
        })
    );
    let mut b = good.clone();
    b[4] = 9;
    assert!(matches!(
        LanguageTable::from_bytes(&b),
        Err(LangError::Binary { offset: 4, .. })
    ));
    assert!(matches!(
        LanguageTable::from_bytes(&[]),
        Err(LangError::Binary { .. })
    ));
}

#[test]
fn crc32_is_the_zlib_crc() {
    assert_eq!(visema_formats::lang::crc32(b"123456789"), 0xCBF4_3926);
}

/// The context's pairs and its neutral class must name vowel classes (tables built in code
/// reach this check, which the TOML reader's names cannot get wrong).
#[test]
fn context_classes_must_be_vowel_classes() {
    let t = parse(&mini()).unwrap();
    let (p, i) = (t.class_index("p").unwrap().0, t.class_index("i").unwrap().0);
    let mut pair = t.clone();
    pair.pairs = vec![(i, p)];
    let mut neutral = t.clone();
    neutral.neutral = Some(p);
    let mut missing = t.clone();
    missing.neutral = Some(999);
    for (table, want) in [
        (pair, format!("pair class index {p} is not a vowel class")),
        (
            neutral,
            format!("neutral class index {p} is not a vowel class"),
        ),
        (
            missing,
            "neutral class index 999 is not a vowel class".into(),
        ),
    ] {
        let e = table.validate().unwrap_err().to_string();
        assert!(e.contains(&want), "{want}: {e}");
    }
}

#[test]
fn a_table_needs_classes_and_visemes() {
    let t = parse(&mini()).unwrap();
    let mut no_classes = t.clone();
    no_classes.classes.clear();
    let mut no_visemes = t.clone();
    no_visemes.visemes.clear();
    for (table, want) in [
        (no_classes, "0 classes (1..=1024 allowed)"),
        (no_visemes, "0 visemes (1..=1024 allowed)"),
    ] {
        let e = table.validate().unwrap_err().to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
}

/// Every class and viseme index a class holds must point into the table (tables built in code
/// reach these checks; the TOML reader resolves names).
#[test]
fn class_indices_must_be_in_range() {
    let t = parse(&mini()).unwrap();
    let p = t.class_index("p").unwrap().0 as usize;
    let mut default = t.clone();
    default.classes[p].default = 999;
    let mut rule = t.clone();
    rule.classes[p].rules[0].viseme = 999;
    let mut pattern = t.clone();
    pattern.classes[p].rules[0].when[0].next = Slot::Classes(vec![0, 999]);
    for (table, want) in [
        (
            default,
            "class \"p\": default viseme index 999 out of range",
        ),
        (rule, "class \"p\": rule viseme index 999 out of range"),
        (pattern, "class \"p\": pattern class index 999 out of range"),
    ] {
        let e = table.validate().unwrap_err().to_string();
        assert!(e.contains(want), "{want}: {e}");
    }
}
