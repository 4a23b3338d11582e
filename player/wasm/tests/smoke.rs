//! The wasm32 build of the runtime actually runs: builds `visema-wasm` for
//! `wasm32-unknown-unknown` (dev profile: debug assertions and overflow checks on, and quick
//! to build; the size figure comes from the `wasm` profile in `visema-bench`) and runs
//! `player/wasm/smoke.mjs` in Node on the reference pack (streaming, deformation, error codes,
//! memory reuse by the crate's allocator).
//!
//! The first build of the wasm32 dependencies takes a minute or two; later runs are
//! incremental. Needs the wasm32 target and Node: if the target is not installed it runs
//! `rustup target add wasm32-unknown-unknown`; if that fails (offline) or Node is missing, the
//! check is reported as skipped (`visema_testkit::skip`: on stderr, and a failure under
//! `CI=true`), so a machine without them is not reported as a broken runtime.

mod common;

use std::process::Command;

use visema_testkit::{checked_output, require, tool};

#[test]
fn wasm_module_plays_the_reference_head() {
    let check = "the wasm32 runtime playing the reference head in Node";
    require!(
        check,
        tool("node", &["--version"], "apt-get install nodejs")
    );
    let Some(modules) = common::wasm_modules(check) else {
        return;
    };
    let dir = common::scratch("smoke");
    let (wasm, pack) = (dir.join("visema_wasm.wasm"), dir.join("reference.vpk"));
    std::fs::write(&wasm, &modules.runtime).expect("module");
    std::fs::write(&pack, common::reference_pack()).expect("pack");
    let out = checked_output(
        "player/wasm/smoke.mjs",
        Command::new("node")
            .arg(common::root().join("player/wasm/smoke.mjs"))
            .arg(&wasm)
            .arg(&pack),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("wasm smoke test ok"), "{stdout}");
    let wasm_hash = stdout
        .split("frames fnv1a32 ")
        .nth(1)
        .and_then(|h| u32::from_str_radix(h.trim(), 16).ok())
        .expect("smoke.mjs prints the frames' hash");
    assert_eq!(
        wasm_hash,
        native_frames_hash(),
        "the wasm32 runtime's frames differ from the native player's (same pack, same phones)"
    );
}

/// FNV-1a (32-bit) of the native player's frames for the phones and times of
/// `player/wasm/smoke.mjs`: positions then normals, f32 little-endian, 40 frames at 25 fps.
fn native_frames_hash() -> u32 {
    let phones = [
        ("b", 0.0, 0.08),
        ("o", 0.08, 0.25),
        ("l", 0.25, 0.32),
        ("a", 0.32, 0.55),
    ];
    let mut fnv: u32 = 0x811c_9dc5;
    let moved = common::native_frames(common::reference_pack(), &phones, 40, 25.0, |frame| {
        fnv = common::fnv1a(fnv, frame);
    });
    assert!(moved, "the phones never moved the mouth");
    fnv
}
