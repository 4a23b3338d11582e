//! Units and frames of `HeadFrame` (the mesh-to-head transform every pack carries):
//! `head_mm = mm_per_unit * rotation * (mesh - origin)` and back.

use visema_formats::pack::HeadFrame;

/// A glTF head: metres, +Y up, facing +Z; the mouth at (0, 1.6, 0.1) m.
fn gltf() -> HeadFrame {
    HeadFrame {
        rotation: [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]],
        origin: [0.0, 1.6, 0.1],
        mm_per_unit: 1000.0,
    }
}

fn close(a: [f32; 3], b: [f32; 3], tol: f32) -> bool {
    (0..3).all(|k| (a[k] - b[k]).abs() <= tol)
}

#[test]
fn gltf_axes_and_units_map_to_the_head_frame() {
    let f = gltf();
    // The origin is the rest mouth centre.
    assert_eq!(f.to_head([0.0, 1.6, 0.1]), [0.0, 0.0, 0.0]);
    // 1 cm forward (+Z, the way the face looks) is +10 mm protrusion (head +y).
    assert!(close(f.to_head([0.0, 1.6, 0.11]), [0.0, 10.0, 0.0], 1e-3));
    // 5 mm up (+Y) is head +z.
    assert!(close(f.to_head([0.0, 1.605, 0.1]), [0.0, 0.0, 5.0], 1e-3));
    // The subject's right is mesh -X (it faces +Z), and head +x.
    assert!(close(f.to_head([-0.02, 1.6, 0.1]), [20.0, 0.0, 0.0], 1e-3));
    // A displacement of 3 mm forward is 0.003 m along mesh +Z.
    assert!(close(
        f.vector_to_mesh([0.0, 3.0, 0.0]),
        [0.0, 0.0, 0.003],
        1e-7
    ));
}

#[test]
fn to_mesh_inverts_to_head() {
    let frames = [
        gltf(),
        HeadFrame::default(),
        // Centimetres, rotated 30 degrees about the up axis, far from the origin.
        {
            let (s, c) = (0.5f32, 0.866_025_4f32);
            HeadFrame {
                rotation: [[c, 0.0, -s], [s, 0.0, c], [0.0, 1.0, 0.0]],
                origin: [12.0, 150.0, -4.0],
                mm_per_unit: 10.0,
            }
        },
    ];
    for f in frames {
        for i in 0..200 {
            let t = i as f32 * 0.37;
            let p = [
                f.origin[0] + 0.1 * t.sin(),
                f.origin[1] + 0.05 * (1.3 * t).cos(),
                f.origin[2] + 0.08 * (0.7 * t).sin(),
            ];
            let h = f.to_head(p);
            let back = f.to_mesh(h);
            let tol = 1e-5 * (1.0 + f.origin.iter().fold(0.0f32, |m, c| m.max(c.abs())));
            assert!(close(back, p, tol), "{p:?} -> {h:?} -> {back:?}");
            // Distances scale by mm_per_unit.
            let hn = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
            let d = [p[0] - f.origin[0], p[1] - f.origin[1], p[2] - f.origin[2]];
            let dn = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
            assert!(
                (hn - f.mm_per_unit * dn).abs() <= 1e-4 * (1.0 + hn),
                "{hn} vs {dn}"
            );
        }
    }
}
