//! Compiles the shipped language tables (`assets/lang/*.toml`) into their binary form
//! (`visema_formats::lang`, SPEC.md) in `OUT_DIR`, where `src/lib.rs` embeds them.

use std::path::PathBuf;

/// The tables the player embeds, by language tag (file `assets/lang/<tag>.toml`).
const TABLES: &[&str] = &["pt-BR", "en-US"];

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").unwrap_or_default());
    let out = PathBuf::from(std::env::var_os("OUT_DIR").unwrap_or_default());
    for tag in TABLES {
        let path = manifest.join("../assets/lang").join(format!("{tag}.toml"));
        println!("cargo:rerun-if-changed={}", path.display());
        let src = match std::fs::read_to_string(&path) {
            Ok(s) => s,
            Err(e) => fail(&format!("cannot read {}: {e}", path.display())),
        };
        let table = match visema_formats::lang::LanguageTable::from_toml_named(
            &src,
            &path.display().to_string(),
        ) {
            Ok(t) => t,
            Err(e) => fail(&e.to_string()),
        };
        if table.name != *tag {
            fail(&format!(
                "{}: the table is named {:?}, expected {tag:?}",
                path.display(),
                table.name
            ));
        }
        let dest = out.join(format!("{tag}.vslt"));
        if let Err(e) = std::fs::write(&dest, table.to_bytes()) {
            fail(&format!("cannot write {}: {e}", dest.display()));
        }
    }
}

fn fail(msg: &str) -> ! {
    eprintln!("error: language table: {msg}");
    std::process::exit(1);
}
