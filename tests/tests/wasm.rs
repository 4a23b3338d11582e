//! The wasm32 build of the runtime actually runs: builds `visema-wasm` for
//! `wasm32-unknown-unknown` (profile `wasm`) and runs `player/wasm/smoke.mjs` in Node on the
//! reference pack (streaming, deformation, error codes, memory reuse by the allocator).
//!
//! Ignored by default because the build takes about a minute; run it with
//! `cargo test -p visema-tests --test wasm -- --ignored`. Needs the wasm32 target
//! (`rustup target add wasm32-unknown-unknown`) and Node; if either is missing it fails and
//! says which.

use std::process::Command;

use visema_tests::{reference_bake, root, scratch, target_dir};

#[test]
#[ignore = "builds the wasm module (about a minute); run with --ignored"]
fn wasm_module_plays_the_reference_head() {
    let dir = scratch("wasm");
    let target = target_dir();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(root())
        .args([
            "build",
            "--quiet",
            "-p",
            "visema-wasm",
            "--lib",
            "--profile",
            "wasm",
        ])
        .args(["--target", "wasm32-unknown-unknown"])
        .env("CARGO_TARGET_DIR", &target)
        .output()
        .expect("cargo");
    assert!(
        out.status.success(),
        "building visema-wasm for wasm32-unknown-unknown failed (is the target installed? \
         `rustup target add wasm32-unknown-unknown`): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let wasm = target.join("wasm32-unknown-unknown/wasm/visema_wasm.wasm");
    let pack = dir.join("reference.vpk");
    std::fs::write(&pack, &reference_bake().bytes).expect("pack");
    let out = Command::new("node")
        .arg(root().join("player/wasm/smoke.mjs"))
        .arg(&wasm)
        .arg(&pack)
        .output()
        .expect("this test needs Node (`node`) on the PATH");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("wasm smoke test ok"));
}
