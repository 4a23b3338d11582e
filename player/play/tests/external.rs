//! Checks by outside tools, run when they are installed (CI installs them) and otherwise
//! reported as skipped on stderr by `visema_testkit::skip` (a failure under `CI=true`):
//! * the Khronos glTF validator (npm `gltf-validator`, through `assets/tools/validate-gltf.mjs`):
//!   the exported animation has no errors and no warnings;
//! * Blender (Debian `blender`, with `python3-numpy`): the file imports with its armature, shape
//!   keys and actions, and Blender's own evaluation of the animated mesh matches the player.

mod common;

use std::path::PathBuf;

use common::*;
use visema_formats::pack;
use visema_play::input::{self, TranscriptOptions};
use visema_play::timeline::{self, Buffers};
use visema_player::Player;
use visema_testkit::{blender_report, khronos_validator, require};

/// The Blender scripts of this crate (`player/play/tools/`).
fn tools_dir() -> PathBuf {
    visema_testkit::root().join("player/play/tools")
}

/// Exports the code-built head speaking the test utterance; returns (dir, pack, glb, phones).
fn exported(name: &str) -> (PathBuf, PathBuf, PathBuf, PathBuf) {
    let d = scratch(name);
    let p = sphere_pack(&d);
    let tg = textgrid(&d);
    let glb = d.join("anim.glb");
    run_ok(
        &d,
        &[
            "export",
            p.to_str().unwrap(),
            tg.to_str().unwrap(),
            "--fps",
            "30",
            "-o",
            glb.to_str().unwrap(),
        ],
    );
    (d, p, glb, tg)
}

#[test]
fn khronos_validator_finds_no_errors() {
    let (_d, _p, glb, _) = exported("validator");
    let v = require!(
        "the Khronos glTF validator on the exported animation",
        khronos_validator(&glb)
    );
    assert_eq!((v.errors, v.warnings), (0, 0), "{}", v.output);
}

#[test]
fn blender_imports_the_animation_and_agrees_with_the_player() {
    let (_d, pack_path, glb, tg) = exported("blender");
    // A time with the jaw open (inside the first /a/), on a keyframe (30 fps).
    let t = 8.0 / 30.0;
    let report = require!(
        "Blender's import of the exported animation",
        blender_report(
            &tools_dir().join("blender_check.py"),
            [glb.as_os_str(), format!("{t}").as_ref()]
        )
    );
    let r: serde_json::Value = serde_json::from_str(&report).unwrap();
    assert_eq!(r["armatures"], 1);
    assert_eq!(r["bones"], serde_json::json!(["head_root", "jaw"]));
    let keys = r["shape_keys"].as_array().unwrap();
    assert_eq!(keys.len(), 19, "Basis + 18 targets");
    assert!(
        keys.iter()
            .all(|k| k["min"].as_f64() == Some(0.0) && k["max"].as_f64() == Some(1.0))
    );
    let actions = r["actions"].as_array().unwrap();
    assert_eq!(
        actions.len(),
        2,
        "armature and shape-key actions: {actions:?}"
    );
    // The utterance lasts 1 s: keyframes 0 .. 29/30 s.
    let fps = r["fps"].as_f64().unwrap();
    for a in actions {
        let end = a["frame_range"][1].as_f64().unwrap();
        assert!((end - 29.0 / 30.0 * fps).abs() < 0.01, "{a:?}");
    }
    // Blender's evaluation of the animated mesh against the player, as point sets (the
    // importer may reorder vertices): every point within 1e-4 of the head's size of the other set.
    let got = blender_points(&r);
    let pack = pack::read(&std::fs::read(&pack_path).unwrap()).unwrap();
    let player = Player::from_pack(&pack).unwrap();
    let ph = input::read_phones(&tg, &TranscriptOptions::default(), true).unwrap();
    let stream = timeline::stream(&player, &ph, Default::default(), true).unwrap();
    let mut buf = Buffers::rest(&pack);
    buf.deform(&player, &timeline::pose_at(&stream, t)).unwrap();
    let d2 = |a: &[f32; 3], b: &[f32; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>();
    let far = |from: &[[f32; 3]], to: &[[f32; 3]]| {
        from.iter()
            .map(|a| to.iter().map(|b| d2(a, b)).fold(f32::MAX, f32::min))
            .fold(0.0, f32::max)
            .sqrt()
    };
    let size = 2.0 * visema_play::testmesh::RADIUS;
    let err = far(&got, &buf.positions).max(far(&buf.positions, &got));
    assert!(
        err < 1e-4 * size,
        "Blender differs from the player by {err} m"
    );
    // And the mouth is open there: the rest mesh is farther away than the tolerance.
    assert!(far(&pack.mesh.positions, &got) > 100.0 * 1e-4 * size);
}
