//! `visema-play export`: the animated glTF, read back with an independent reader and evaluated
//! (morph then skin), reproduces `Player::deform` at every keyframe within 1e-4 of the head's
//! size, on a code-built head and on a real baked face from the corpus.

mod common;
#[path = "common/gltf_eval.rs"]
mod gltf_eval;

use std::path::Path;

use common::*;
use visema_formats::pack::{self, HeadPack};
use visema_play::input::{self, TranscriptOptions};
use visema_play::timeline::{self, Buffers};
use visema_player::Player;

/// Exports `pack` speaking `phones` through the binary and checks every keyframe.
fn check(dir: &Path, pack: &HeadPack, phones: &Path, fps: f64) {
    let pack_path = dir.join("head.vpk");
    std::fs::write(&pack_path, pack::write(pack).unwrap()).unwrap();
    // The decoded pack is what the binary and the player see.
    let pack = pack::read(&std::fs::read(&pack_path).unwrap()).unwrap();
    let out = dir.join("anim.glb");
    run_ok(
        dir,
        &[
            "export",
            pack_path.to_str().unwrap(),
            phones.to_str().unwrap(),
            "--fps",
            &fps.to_string(),
            "-o",
            out.to_str().unwrap(),
        ],
    );
    let bytes = std::fs::read(&out).unwrap();

    let player = Player::from_pack(&pack).unwrap();
    let ph = input::read_phones(phones, &TranscriptOptions::default(), true).unwrap();
    let stream = timeline::stream(&player, &ph, Default::default(), true).unwrap();
    let (lo, hi) =
        pack.mesh
            .positions
            .iter()
            .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
                (
                    std::array::from_fn(|k| lo[k].min(p[k])),
                    std::array::from_fn(|k| hi[k].max(p[k])),
                )
            });
    let size = (0..3).map(|k| (hi[k] - lo[k]).powi(2)).sum::<f32>().sqrt();
    let keys = visema_play::output::frame_count(ph.end(), fps);
    let mut buf = Buffers::rest(&pack);
    let mut worst = 0.0f32;
    let mut moved = 0.0f32;
    for k in 0..keys {
        let pose = timeline::pose_at(&stream, k as f64 / fps);
        buf.deform(&player, &pose).unwrap();
        let got = gltf_eval::evaluate(&bytes, k);
        worst = worst.max(gltf_eval::max_distance(&got, &buf.positions));
        moved = moved.max(gltf_eval::max_distance(
            &buf.positions,
            &pack.mesh.positions,
        ));
    }
    assert!(
        worst <= 1e-4 * size,
        "largest difference {worst} (head size {size})"
    );
    // The animation really moves the mouth (by more than 1 % of the head).
    assert!(moved > 0.01 * size, "{moved} {size}");
}

#[test]
fn export_reproduces_the_player_on_a_code_built_head() {
    let d = scratch("export-sphere");
    let tg = textgrid(&d);
    check(&d, &visema_play::testmesh::sphere_head(32), &tg, 30.0);
}

#[test]
fn export_reproduces_the_player_on_the_baked_mediapipe_face() {
    let mesh = visema_testkit::testdata("meshes/mediapipe-canonical-face/canonical_face_model.obj");
    let phones = visema_testkit::testdata("phones/espeak-ptbr/ptbr01.TextGrid");
    let baked = visema_bake::bake_file(&mesh, &visema_bake::BakeOptions::default()).unwrap();
    let d = scratch("export-mediapipe");
    check(&d, &baked.pack, &phones, 25.0);
}

#[test]
fn export_reproduces_the_player_on_the_reference_head() {
    // Six parts (skin, teeth, tongue, eyes): one primitive each in the file.
    let src = visema_bake::load_mesh_file(&visema_testkit::asset("head/reference.glb")).unwrap();
    let lm = std::fs::read(visema_testkit::asset("head/reference.landmarks.json")).unwrap();
    let opts = visema_bake::BakeOptions {
        landmarks: Some(
            visema_bake::LandmarksFile::parse(&lm, "reference.landmarks.json").unwrap(),
        ),
        ..Default::default()
    };
    let baked = visema_bake::bake(&src, &opts).unwrap();
    assert!(baked.pack.mesh.submeshes.len() >= 4);
    let d = scratch("export-reference");
    let tg = textgrid(&d);
    check(&d, &baked.pack, &tg, 25.0);
}
