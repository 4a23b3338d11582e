//! The JavaScript module (`web/visema.mjs`) in Node, no browser: builds the two wasm modules
//! (dev profile: quick, debug assertions on), writes what the Node test compares with (the
//! native player's frames of the sample, hashed; the reader's error for a corrupted pack; the
//! readers' phones), and runs `node --test web/test/visema.test.mjs`.
//!
//! Needs Node and the wasm32 target: without them the test says it is skipped on stderr (and
//! fails under `CI=true`).

mod common;

use std::process::Command;

use sha2::{Digest, Sha256};
use visema_formats::pack;
use visema_formats::phone::{self, MapOptions};
use visema_formats::transcript::{self, ReadOptions};

/// SHA-256 of the native player's frames of `phones` at `fps`: positions then normals.
fn native_frames(bytes: &[u8], phones: &[(&str, f64, f64)], count: usize, fps: f64) -> String {
    let mut h = Sha256::new();
    common::native_frames(bytes, phones, count, fps, |frame| h.update(frame));
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

#[test]
fn the_js_module_plays_like_the_native_player() {
    let check = "the JavaScript module plays like the native player";
    visema_testkit::require!(
        check,
        visema_testkit::tool("node", &["--version"], "apt-get install nodejs")
    );
    let dir = common::scratch("js");
    let Some(wasm) = common::wasm_modules(check) else {
        return;
    };
    let bytes = common::reference_pack();
    let write = |name: &str, b: &[u8]| {
        let p = dir.join(name);
        std::fs::write(&p, b).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        p
    };
    let runtime = write("visema.wasm", &wasm.runtime);
    let readers = write("visema-readers.wasm", &wasm.readers);
    let pack_path = write("reference.vpk", bytes);

    // A pack with a byte of its rig changed, and what the reader says of it.
    let (bad, e) = common::corrupt_rig(bytes);
    let bad_path = write("bad.vpk", &bad);

    // The sample, read and mapped as the desktop command does.
    let sample = common::utterance("ptbr-visemes.TextGrid");
    let t =
        transcript::read_file(&sample, &ReadOptions::new("ptbr-visemes.TextGrid")).expect("sample");
    let seq = phone::map_transcript_with(
        &t,
        &MapOptions {
            alphabet: None,
            lenient: true,
        },
    )
    .expect("phones");
    let phones: Vec<(&str, f64, f64)> = seq
        .phones
        .iter()
        .map(|p| (p.phone, p.start, p.end))
        .collect();
    let fps = 25.0;
    let count = (seq.phones.last().expect("phones").end * fps).ceil() as usize + 5;
    let sha = native_frames(bytes, &phones, count, fps);
    let decoded = pack::read(bytes).expect("pack");

    let config = serde_json::json!({
        "runtime": runtime,
        "readers": readers,
        "pack": pack_path,
        "sample": sample,
        "version": env!("CARGO_PKG_VERSION"),
        "bad": {
            "path": bad_path,
            "section": e.section.name(),
            "sectionKind": String::from_utf8_lossy(&e.section.kind().unwrap_or([0; 4])).trim_end_matches('\0'),
            "offset": e.offset,
        },
        "frames": { "count": count, "fps": fps, "sha256": sha },
        "phones": seq.phones.iter().map(|p| serde_json::json!([p.phone, p.start, p.end, p.segment.map_or(-1, |s| s as i64)])).collect::<Vec<_>>(),
        "submeshRoles": decoded.mesh.submeshes.iter().map(|s| s.role.name()).collect::<Vec<_>>(),
        "rigVertices": decoded.rig.vertices.iter().filter(|v| v.upper != 0.0 || v.lower != 0.0 || v.jaw != 0.0).count(),
    });
    let config_path = write("config.json", config.to_string().as_bytes());
    let out = visema_testkit::checked_output(
        "node --test web/test/visema.test.mjs",
        Command::new("node")
            .arg("--test")
            .arg("--test-reporter=spec")
            .arg(common::root().join("web/test/visema.test.mjs"))
            .env("VISEMA_TEST_CONFIG", &config_path),
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        stdout.contains(&format!("frames sha256 {sha}")),
        "the JS module's frames are not the native player's:\n{stdout}"
    );
    assert!(stdout.contains("fail 0"), "{stdout}");
}
