//! The shipped language tables (`assets/lang/*.toml`) parse, validate, cover the phone
//! inventory and round-trip through the binary form.

use visema_formats::lang::LanguageTable;

fn load(name: &str) -> LanguageTable {
    let path = format!("{}/../assets/lang/{name}.toml", env!("CARGO_MANIFEST_DIR"));
    let src = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    LanguageTable::from_toml_named(&src, &path).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn shipped_tables_parse_and_round_trip() {
    for name in ["pt-BR", "en-US"] {
        let t = load(name);
        assert_eq!(t.name, name);
        let bytes = t.to_bytes();
        let back = LanguageTable::from_bytes(&bytes).unwrap();
        assert_eq!(back, t, "{name} binary round trip");
        assert_eq!(back.to_bytes(), bytes, "{name} encoding is deterministic");
    }
}
