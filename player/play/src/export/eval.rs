//! The export checked against the deformation formula with an independent reader (the `gltf`
//! crate) and evaluator (`tests/common/gltf_eval.rs`).

#[path = "../../tests/common/gltf_eval.rs"]
mod gltf_eval;

use gltf_eval::{evaluate, max_distance};

use super::gltf::animated_glb;
use super::rig::reference_deform;
use crate::testmesh;
use visema_player::Pose;

#[test]
fn exported_file_reproduces_the_deformation_at_every_keyframe() {
    let pack = testmesh::sphere_head(20);
    let keys: Vec<(f32, Pose)> = (0..6)
        .map(|k| {
            let s = k as f32;
            (
                k as f32 / 25.0,
                Pose {
                    jaw_deg: 3.0 * s,
                    jaw_ty_mm: 0.2 * s,
                    jaw_tz_mm: -0.3 * s,
                    upper: [0.1 * s, 0.5 * s, -0.2 * s],
                    lower: [0.0, -0.4 * s, 0.6 * s],
                    corner: [-0.8 * s, 0.3, 0.1 * s],
                    ..Pose::REST
                },
            )
        })
        .collect();
    let bytes = animated_glb(&pack, &keys).unwrap();
    assert_eq!(animated_glb(&pack, &keys).unwrap(), bytes, "deterministic");
    // Kept for the external validators to look at.
    let _ = std::fs::write(std::env::temp_dir().join("visema-play-sphere.glb"), &bytes);
    let size = 2.0 * testmesh::RADIUS;
    for (k, (_, pose)) in keys.iter().enumerate() {
        let got = evaluate(&bytes, k);
        let want = reference_deform(&pack, pose);
        let err = max_distance(&got, &want);
        assert!(err < 1e-4 * size, "keyframe {k}: {err}");
    }
    // The last keyframe is visibly open: the check is not comparing rest with rest.
    let moved = max_distance(&evaluate(&bytes, 5), &pack.mesh.positions);
    assert!(moved > 0.005, "{moved}");
}
