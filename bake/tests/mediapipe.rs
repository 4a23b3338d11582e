//! The real MediaPipe canonical face (centimetres, lips joined by filling triangles).

mod common;

use common::*;
use glam::Vec3;
use visema_bake::{BakeOptions, MeshFormat};

fn bake_mp() -> visema_bake::BakeOutput {
    visema_bake::bake_file(&mediapipe_obj(), &BakeOptions::default()).unwrap()
}

/// Index in the pack of the vertex at the original file's vertex `k` (tobj may reorder).
fn vertex_at(pack: &visema_formats::pack::HeadPack, p: [f32; 3]) -> usize {
    pack.mesh
        .positions
        .iter()
        .position(|q| Vec3::from(*q).distance(Vec3::from(p)) < 1e-5)
        .unwrap()
}

#[test]
fn landmarks_are_plausible_and_on_the_lips() {
    let out = bake_mp();
    let r = &out.report;
    let rig = &out.pack.rig;
    assert_eq!(r.unit, "cm");
    assert!(r.unit_inferred);
    // P1 above P3 above P4, P2 lateral on the right, TMJ behind and above.
    assert!(
        rig.p1[2] > 5.0 && rig.p3[2] < -5.0 && rig.p4[2] < rig.p3[2] - 30.0,
        "{rig:?}"
    );
    assert!(rig.p2[0] > 20.0 && rig.p2[2].abs() < 5.0);
    assert!(rig.tmj[1] < -60.0 && rig.tmj[2] > 10.0);
    let (v, _) = mediapipe();
    let mesh_of = |h: [f32; 3]| Vec3::from(out.pack.frame.to_mesh(h));
    // P1 is the upper lip's vermilion (file vertex 0), P3 the lower lip (near 16/17), P4 the
    // chin (152), P2 the right corner (61: mesh -x is the subject's right).
    assert!(mesh_of(rig.p1).distance(Vec3::from(v[0])) < 0.1);
    assert!(mesh_of(rig.p3).distance(Vec3::from(v[16])) < 0.2);
    assert!(mesh_of(rig.p4).distance(Vec3::from(v[152])) < 0.5);
    assert!(mesh_of(rig.p2).distance(Vec3::from(v[61])) < 1e-4);
    // Lip pair: the inner-lip midline vertices 13 and 14; corners 291 (left) and 61 (right).
    let at = |k: usize| vertex_at(&out.pack, v[k]) as u32;
    assert_eq!(rig.lip_pair, [at(13), at(14)]);
    assert_eq!(rig.corners, [at(291), at(61)]);
    assert!(
        (rig.mouth_width_mm - 49.1).abs() < 0.5,
        "{}",
        rig.mouth_width_mm
    );
    // Every landmark says how it was found.
    assert!(r.landmarks.p1.method.starts_with("detected"));
    assert!(r.landmarks.tmj.method.contains("proportions"));
}

#[test]
fn joining_triangles_are_found_reported_and_dropped() {
    let out = bake_mp();
    let m = &out.report.mouth;
    assert_eq!(m.kind, "filled");
    let (v, f) = mediapipe();
    // The 18 triangles of the inner-lip ring join the lips; they are all found.
    let up: [usize; 11] = [78, 191, 80, 81, 82, 13, 312, 311, 310, 415, 308];
    let lo: [usize; 11] = [78, 95, 88, 178, 87, 14, 317, 402, 318, 324, 308];
    let ring: Vec<usize> = (0..f.len())
        .filter(|&t| {
            f[t].iter()
                .all(|&i| up.contains(&(i as usize)) || lo.contains(&(i as usize)))
        })
        .collect();
    assert_eq!(ring.len(), 18);
    assert_eq!(m.gap_fill_triangles, 18);
    assert_eq!(m.dropped_triangles, 0);
    assert_eq!(out.report.counts.triangles_written, 898);
    // Kept by default, they no longer tie the lips: their upper vertices follow the upper lip
    // only and the lower ones the lower lip and the jaw.
    let fac = factors(&out.pack);
    let at = |k: usize| fac[vertex_at(&out.pack, v[k])];
    assert!(at(13).0 > 0.9 && at(13).1 == 0.0 && at(14).1 > 0.9 && at(14).0 == 0.0);
    // With drop_joining they are gone from the pack.
    let opts = BakeOptions {
        drop_joining: true,
        ..BakeOptions::default()
    };
    let out = visema_bake::bake_file(&mediapipe_obj(), &opts).unwrap();
    let m = &out.report.mouth;
    assert_eq!(m.dropped_triangles, 18);
    assert!(m.joining_triangles >= 18 && m.joining_triangles <= 40);
    // They are gone from the pack: no remaining triangle has a vertex on each inner contour
    // and none on the outer lips.
    let key = |p: [f32; 3]| {
        v.iter()
            .position(|q| Vec3::from(*q).distance(Vec3::from(p)) < 1e-6)
    };
    let pos = &out.pack.mesh.positions;
    for t in out.pack.mesh.indices.chunks_exact(3) {
        let orig: Vec<Option<usize>> = t.iter().map(|&i| key(pos[i as usize])).collect();
        let all_ring = orig
            .iter()
            .all(|o| o.is_some_and(|k| up.contains(&k) || lo.contains(&k)));
        assert!(!all_ring, "ring triangle {orig:?} still in the pack");
    }
    assert_eq!(out.report.counts.triangles_written, 898 - 18);
    // The line runs corner to corner: about the mouth's width, somewhat longer (it curves).
    assert!(
        m.line_length_mm > 45.0 && m.line_length_mm < 70.0,
        "{}",
        m.line_length_mm
    );
}

#[test]
fn lips_get_their_own_region_and_the_jaw_follows_the_lower_lip() {
    let out = bake_mp();
    let (v, _) = mediapipe();
    let f = factors(&out.pack);
    let at = |k: usize| f[vertex_at(&out.pack, v[k])];
    // Upper lip (outer and inner midline, and a lateral point): upper factor, no lower, no jaw.
    for k in [0, 13, 37, 267, 82, 312] {
        let (u, l, j) = at(k);
        assert!(
            u > 0.9 && l == 0.0 && j < 0.1,
            "upper lip vertex {k}: {:?}",
            at(k)
        );
    }
    // Lower lip: lower factor; jaw weight 1 on the midline, a little less towards the corners
    // (which the jaw drags only half way).
    for k in [14, 17, 16, 84, 314, 87, 317] {
        let (u, l, j) = at(k);
        let jaw_min = if [14, 17, 16].contains(&k) {
            0.99
        } else {
            0.85
        };
        assert!(
            l > 0.8 && u == 0.0 && j > jaw_min,
            "lower lip vertex {k}: {:?}",
            at(k)
        );
    }
    // Corners: half way between the lips' jaw weights.
    for k in [61, 291] {
        let (_, _, j) = at(k);
        assert!((j - 0.5).abs() < 0.1, "corner {k}: {:?}", at(k));
    }
    // Chin moves with the jaw only, and so does the face between the lower lip and the chin.
    let (u, l, j) = at(152);
    assert!(u == 0.0 && l == 0.0 && j > 0.99, "{:?}", at(152));
    for k in [18, 200, 199, 175] {
        assert!(at(k).2 > 0.97, "lower face vertex {k}: {:?}", at(k));
    }
    // Nose, eyes, forehead: nothing.
    for k in [1, 4, 5, 2, 33, 263, 133, 362, 10, 151] {
        assert_eq!(at(k), (0.0, 0.0, 0.0), "vertex {k}");
    }
    // Disjoint regions (the writer refuses both; check the counts add up).
    assert!(
        out.pack
            .rig
            .vertices
            .iter()
            .all(|v| v.upper == 0.0 || v.lower == 0.0)
    );
    assert!(out.report.counts.upper_vertices > 20 && out.report.counts.lower_vertices > 20);
}

#[test]
fn rig_is_left_right_symmetric() {
    let out = bake_mp();
    let pos = &out.pack.mesh.positions;
    let mut by_index = vec![None; pos.len()];
    for v in &out.pack.rig.vertices {
        by_index[v.index as usize] = Some(*v);
    }
    let mut checked = 0;
    for (i, p) in pos.iter().enumerate() {
        let m = [-p[0], p[1], p[2]];
        let Some(j) = pos
            .iter()
            .position(|q| Vec3::from(*q).distance(Vec3::from(m)) < 1e-5)
        else {
            continue;
        };
        match (by_index[i], by_index[j]) {
            (None, None) => {}
            (Some(a), Some(b)) => {
                assert!((a.upper - b.upper).abs() < 1e-3, "{a:?} {b:?}");
                assert!((a.lower - b.lower).abs() < 1e-3, "{a:?} {b:?}");
                assert!((a.jaw - b.jaw).abs() < 1e-3, "{a:?} {b:?}");
                assert!((a.corner - b.corner).abs() < 1e-3);
                assert!((a.side + b.side).abs() < 1e-3);
                checked += 1;
            }
            (a, b) => panic!("vertex {i} {a:?} vs mirror {j} {b:?}"),
        }
    }
    assert!(checked > 100);
}

#[test]
fn a_15_degree_opening_neither_tears_nor_creases() {
    let out = bake_mp();
    let w: Vec<f32> = factors(&out.pack).iter().map(|f| f.2).collect();
    let (stretch, flips) = jaw_opening_strain(&out, &w, 15.0);
    assert_eq!(flips, 0);
    assert!(stretch < 2.0, "max edge stretch {stretch}");
    // The same opening with a hard 0/1 border (round the weights) stretches much more: the
    // band is what keeps the skin whole.
    let hard: Vec<f32> = w.iter().map(|x| x.round()).collect();
    let (hard_stretch, _) = jaw_opening_strain(&out, &hard, 15.0);
    assert!(
        hard_stretch > stretch * 1.3,
        "hard {hard_stretch} vs smooth {stretch}"
    );
}

#[test]
fn region_factor_is_c1_across_both_spheroid_surfaces() {
    let s = bake_mp().spheroids;
    // Rays from the mouth centre: up, down, lateral, oblique, forward-down, and a vertical line
    // beside the mouth crossing the plane where the upper and lower halves meet.
    let rays: [(Vec3, Vec3); 6] = [
        (Vec3::ZERO, Vec3::Z),
        (Vec3::ZERO, Vec3::NEG_Z),
        (Vec3::ZERO, Vec3::X),
        (Vec3::ZERO, Vec3::new(0.7, 0.2, 0.5).normalize()),
        (Vec3::ZERO, Vec3::new(-0.3, 0.6, -0.6).normalize()),
        (Vec3::new(30.0, -5.0, -30.0), Vec3::Z),
    ];
    let h = 0.005;
    for (o, d) in rays {
        let f: Vec<f32> = (0..20000)
            .map(|k| s.factor(o + d * (k as f32 * h)))
            .collect();
        assert!(f.contains(&1.0) || o != Vec3::ZERO);
        assert!(f.contains(&0.0), "ray {d:?} never leaves the region");
        assert!(f.iter().any(|&x| x > 0.0 && x < 1.0));
        let der: Vec<f32> = f.windows(2).map(|w| (w[1] - w[0]) / h).collect();
        let max_der = der.iter().fold(0.0f32, |a, b| a.max(b.abs()));
        let max_jump = der
            .windows(2)
            .fold(0.0f32, |a, w| a.max((w[1] - w[0]).abs()));
        // A kink would jump by about the slope itself; a C1 field by O(h).
        assert!(
            max_jump < 0.02 * max_der.max(1e-3),
            "ray {d:?}: jump {max_jump} slope {max_der}"
        );
        // Monotone fall-off along rays from the centre.
        if o == Vec3::ZERO {
            assert!(der.iter().all(|&x| x <= 1e-3));
        }
    }
}

#[test]
fn same_face_in_m_dm_cm_mm_gives_the_same_rig() {
    let (v, f) = mediapipe();
    let faces: Vec<Vec<u32>> = f.iter().map(|t| t.to_vec()).collect();
    let reference = bake_mp();
    for (scale, unit) in [(0.01, "m"), (0.1, "dm"), (1.0, "cm"), (10.0, "mm")] {
        let text = obj_text(&[("face", v.clone(), faces.clone())], scale);
        let out = bake_obj(&text, &BakeOptions::default());
        assert_eq!(out.report.unit, unit);
        let (a, b) = (&out.pack.rig, &reference.pack.rig);
        for (pa, pb) in [
            (a.p1, b.p1),
            (a.p2, b.p2),
            (a.p3, b.p3),
            (a.p4, b.p4),
            (a.tmj, b.tmj),
        ] {
            assert!(
                Vec3::from(pa).distance(Vec3::from(pb)) < 0.3,
                "{unit}: {pa:?} vs {pb:?}"
            );
        }
        assert!((a.mouth_width_mm - b.mouth_width_mm).abs() < 0.05);
        let (ca, cb) = (&out.report.counts, &reference.report.counts);
        assert!(ca.upper_vertices.abs_diff(cb.upper_vertices) <= 2, "{unit}");
        assert!(ca.lower_vertices.abs_diff(cb.lower_vertices) <= 2, "{unit}");
        assert_eq!(out.report.mouth.gap_fill_triangles, 18);
    }
}

#[test]
fn glb_with_a_node_transform_bakes_like_the_obj() {
    let (v, f) = mediapipe();
    // Stored in half-metres under a node that scales by 2 and moves the face 1.6 m up.
    let half_m = scaled(&v, 0.02);
    let bytes = glb(&[("Face", half_m, f)], [0.0, 1.6, 0.1], 0.5);
    let src = load(&bytes, MeshFormat::Glb, "face.glb");
    assert_eq!(src.parts[0].name, "Face");
    let out = visema_bake::bake(&src, &BakeOptions::default()).unwrap();
    assert_eq!(out.report.unit, "m");
    let reference = bake_mp();
    let (a, b) = (&out.pack.rig, &reference.pack.rig);
    for (pa, pb) in [(a.p1, b.p1), (a.p2, b.p2), (a.p3, b.p3), (a.p4, b.p4)] {
        assert!(
            Vec3::from(pa).distance(Vec3::from(pb)) < 0.3,
            "{pa:?} vs {pb:?}"
        );
    }
    // The frame's origin (mouth centre) is in the transformed mesh frame: about 1.6 m up.
    assert!(
        (out.pack.frame.origin[1] - (1.6 - 0.0425)).abs() < 0.005,
        "{:?}",
        out.pack.frame.origin
    );
    assert_eq!(out.report.mouth.gap_fill_triangles, 18);
}

#[test]
fn bake_is_deterministic_and_reads_back() {
    let a = bake_mp();
    let b = bake_mp();
    assert_eq!(a.bytes, b.bytes);
    let pack = visema_formats::pack::read(&a.bytes).unwrap();
    assert_eq!(pack.rig.vertices.len(), a.pack.rig.vertices.len());
    assert_eq!(pack.rig.lip_pair, a.pack.rig.lip_pair);
    // Independent of the thread count.
    let one = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let two = rayon::ThreadPoolBuilder::new()
        .num_threads(2)
        .build()
        .unwrap();
    let b1 = one.install(bake_mp);
    let b2 = two.install(bake_mp);
    assert_eq!(b1.bytes, b2.bytes);
    assert_eq!(b1.bytes, a.bytes);
}

/// [a] opens as an [a] on the MediaPipe face: at a quarter of the mouth width the opening is
/// at least half as tall as on the midline.
#[test]
fn the_viseme_a_opens_across_the_mouth() {
    let out = visema_bake::bake_file(&mediapipe_obj(), &BakeOptions::default()).unwrap();
    common::real::assert_a_opens("mediapipe", &out);
}
