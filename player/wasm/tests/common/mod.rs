//! What the tests of visema-wasm share: paths, the reference pack, the sample utterance, the
//! visible skip (a test that cannot run says so on stderr, and fails under `CI=true`), and
//! building the crate for wasm32.
#![allow(dead_code, reason = "each test binary uses part of it")]

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::OnceLock;

/// The repository root.
pub fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .expect("player/wasm is two levels down")
        .to_path_buf()
}

/// A test that cannot run here because `what` is missing (`why`, and `hint` how to get it):
/// reported through [`visema_testkit::skip`], on the real stderr and in the run's list of
/// skipped checks, and a failure under `CI=true`.
#[track_caller]
pub fn skip(check: &str, what: &str, why: &str, hint: &str) {
    visema_testkit::skip(check, &visema_testkit::Missing::new(what, why, hint));
}

/// The wasm32 target is installed (else the test is skipped, a failure under `CI=true`); a
/// build that then fails is a failure of the test.
pub fn wasm_modules(check: &str) -> Option<visema_play::serve::WasmModules> {
    if let Err(m) = visema_testkit::rustup_target("wasm32-unknown-unknown") {
        visema_testkit::skip(check, &m);
        return None;
    }
    Some(
        visema_play::serve::build_wasm(visema_play::serve::WasmProfile::Dev, &target_dir())
            .unwrap_or_else(|e| panic!("building the wasm modules: {e}")),
    )
}

/// The reference head baked with the default options, as pack bytes (once per test binary).
pub fn reference_pack() -> &'static [u8] {
    static P: OnceLock<Vec<u8>> = OnceLock::new();
    P.get_or_init(|| {
        let glb = root().join("assets/head/reference.glb");
        visema_bake::bake_file(&glb, &visema_bake::BakeOptions::default())
            .unwrap_or_else(|e| panic!("baking {}: {e}", glb.display()))
            .bytes
    })
}

/// `assets/utterances/<name>`.
pub fn utterance(name: &str) -> PathBuf {
    root().join("assets/utterances").join(name)
}

/// The cargo target directory this test was built in (`<target>/<profile>/deps/<test>`).
pub fn target_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    exe.ancestors()
        .nth(3)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| panic!("unexpected test path {}", exe.display()))
}

/// A fresh directory for one test's files, under the target directory.
pub fn scratch(name: &str) -> PathBuf {
    let dir = target_dir()
        .join("visema-wasm-tests")
        .join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
    dir
}

/// Whether a program runs (`prog --version` succeeds).
pub fn runs(prog: &str) -> bool {
    Command::new(prog)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// FNV-1a (32-bit) over bytes, continuing from `h` (start with `0x811c_9dc5`).
pub fn fnv1a(mut h: u32, bytes: &[u8]) -> u32 {
    for &b in bytes {
        h = (h ^ u32::from(b)).wrapping_mul(0x0100_0193);
    }
    h
}

/// The native player's frames of `phones` on the pack `bytes`, `count` of them at `fps` (the
/// rest pose outside the phones): `frame` gets each frame's positions then normals as f32
/// little-endian bytes, what the JavaScript and wasm tests hash. Returns whether any frame
/// moved a vertex from rest.
pub fn native_frames(
    bytes: &[u8],
    phones: &[(&str, f64, f64)],
    count: usize,
    fps: f64,
    mut frame: impl FnMut(&[u8]),
) -> bool {
    use visema_player::{Player, Pose};
    let decoded = visema_formats::pack::read(bytes).expect("pack");
    let player = Player::from_pack(&decoded).expect("player");
    let stream = player
        .batch(phones.iter().copied(), Default::default())
        .expect("phones");
    let (mut pos, mut nrm) = (
        player.rest_positions().to_vec(),
        player.rest_normals().to_vec(),
    );
    let mut moved = false;
    let mut buf = Vec::new();
    for k in 0..count {
        let pose = stream.pose_at(k as f64 / fps).unwrap_or(Pose::REST);
        player.deform(&pose, &mut pos, &mut nrm).expect("deform");
        moved |= pos != player.rest_positions();
        buf.clear();
        buf.extend(
            pos.iter()
                .chain(&nrm)
                .flatten()
                .flat_map(|c| c.to_le_bytes()),
        );
        frame(&buf);
    }
    moved
}

/// The pack with one byte of its rig section changed, and the reader's error for it.
pub fn corrupt_rig(good: &[u8]) -> (Vec<u8>, visema_formats::pack::PackError) {
    use visema_formats::pack::{self, Section};
    let rig = pack::list_sections(good)
        .expect("sections")
        .into_iter()
        .find(|s| s.section == Section::Rig)
        .expect("a rig section");
    let mut bad = good.to_vec();
    bad[rig.offset + 10] ^= 0x40;
    let e = pack::read(&bad).expect_err("a corrupted pack");
    (bad, e)
}
