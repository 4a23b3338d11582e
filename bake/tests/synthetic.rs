//! Heads unlike MediaPipe, made in the test: a closed ellipsoid head (mm) with a nose, lips and
//! a chin, whose mouth is a slit into the hollow head or a closed crease; quads; separate teeth,
//! tongue and eye parts.
#![allow(clippy::type_complexity)]

mod common;

use common::*;
use glam::Vec3;
use visema_bake::BakeOptions;
use visema_formats::pack::Role;

fn head_parts(mouth: Mouth, quads: bool) -> Vec<(&'static str, Vec<[f32; 3]>, Vec<Vec<u32>>)> {
    let (v, f) = ellipsoid_head(mouth, quads);
    let mut parts = vec![("Head", v, f)];
    // Teeth behind the lips, tongue below, eyes up in the head.
    let (tv, tf) = cuboid([0.0, -42.0, 78.0], [18.0, 2.5, 3.0]);
    parts.push(("Teeth_Upper", tv, tf));
    let (tv, tf) = cuboid([0.0, -48.0, 77.0], [17.0, 2.5, 3.0]);
    parts.push(("Teeth_Lower", tv, tf));
    let (tv, tf) = cuboid([0.0, -52.0, 60.0], [12.0, 3.0, 14.0]);
    parts.push(("Tongue", tv, tf));
    let (tv, tf) = cuboid([-30.0, 25.0, 70.0], [8.0, 8.0, 8.0]);
    parts.push(("Eye_L", tv, tf));
    parts
}

fn check_head(out: &visema_bake::BakeOutput, expect_kind: &str) {
    let rig = &out.pack.rig;
    let r = &out.report;
    assert_eq!(r.unit, "mm");
    assert_eq!(r.mouth.kind, expect_kind, "{:?}", r.mouth);
    // Mouth at y = -45 mm, 48 mm wide; the head frame origin is the mouth centre.
    let o = out.pack.frame.origin;
    assert!((o[1] + 45.0).abs() < 1.5, "origin {o:?}");
    assert!(o[0].abs() < 0.5);
    assert!(
        rig.mouth_width_mm > 38.0 && rig.mouth_width_mm < 56.0,
        "{}",
        rig.mouth_width_mm
    );
    assert!(rig.p1[2] > 2.0 && rig.p1[2] < 10.0, "{:?}", rig.p1);
    assert!(rig.p3[2] < -2.0 && rig.p3[2] > -10.0, "{:?}", rig.p3);
    assert!(rig.p4[2] < -25.0 && rig.p4[2] > -60.0, "{:?}", rig.p4);
    assert!(rig.p2[0] > 18.0 && rig.p2[2].abs() < 4.0, "{:?}", rig.p2);
    // Parts: roles from names; teeth rigid or static, eyes static.
    let f = factors(&out.pack);
    for sm in &out.pack.mesh.submeshes {
        let range = sm.first_vertex as usize..(sm.first_vertex + sm.vertex_count) as usize;
        let jaw: Vec<f32> = range.clone().map(|i| f[i].2).collect();
        let lips = range.clone().any(|i| f[i].0 > 0.0 || f[i].1 > 0.0);
        match sm.name.as_str() {
            "Teeth_Upper" => assert!(sm.role == Role::UpperTeeth && jaw.iter().all(|&j| j == 0.0)),
            "Teeth_Lower" => assert!(sm.role == Role::LowerTeeth && jaw.iter().all(|&j| j == 1.0)),
            "Tongue" => assert!(sm.role == Role::Tongue && jaw.iter().all(|&j| j == 1.0)),
            "Eye_L" => assert!(sm.role == Role::Eyes && jaw.iter().all(|&j| j == 0.0)),
            _ => assert_eq!(sm.role, Role::Skin),
        }
        if sm.role != Role::Skin {
            assert!(!lips, "{} has lip factors", sm.name);
        }
    }
    // Lip vertices on the midline: upper above the line, lower below, never both.
    let head = head_positions(&out.pack);
    let skin = &out.pack.mesh.submeshes[0];
    let mut up = 0;
    let mut dn = 0;
    for i in skin.first_vertex as usize..(skin.first_vertex + skin.vertex_count) as usize {
        let p = head[i];
        if p.x.abs() < 3.0 && p.y > -3.0 && p.z.abs() < 6.0 && p.z.abs() > 1.5 {
            let (u, l, j) = f[i];
            if p.z > 0.0 {
                assert!(
                    u > 0.5 && l == 0.0 && j < 0.05,
                    "upper lip {p:?}: {:?}",
                    f[i]
                );
                up += 1;
            } else {
                assert!(
                    l > 0.5 && u == 0.0 && j > 0.95,
                    "lower lip {p:?}: {:?}",
                    f[i]
                );
                dn += 1;
            }
        }
    }
    assert!(up > 3 && dn > 3, "{up} {dn}");
    // The top of the head and the back do not move.
    for (i, p) in head.iter().enumerate() {
        if p.z > 60.0 || p.y < -120.0 {
            assert_eq!(f[i], (0.0, 0.0, 0.0), "{p:?}");
        }
    }
    // A 15-degree opening: no flipped triangle, bounded stretch.
    let w: Vec<f32> = f.iter().map(|x| x.2).collect();
    let (stretch, flips) = jaw_opening_strain(out, &w, 15.0);
    assert_eq!(flips, 0);
    assert!(stretch < 2.2, "stretch {stretch}");
}

#[test]
fn slit_mouth_in_a_hollow_head_with_parts() {
    let text = obj_text(&head_parts(Mouth::Slit, false), 1.0);
    let out = bake_obj(&text, &BakeOptions::default());
    check_head(&out, "gap");
    assert_eq!(out.report.mouth.joining_triangles, 0);
}

#[test]
fn closed_crease_mouth_in_quads() {
    let text = obj_text(&head_parts(Mouth::Crease, true), 1.0);
    let out = bake_obj(&text, &BakeOptions::default());
    check_head(&out, "seam");
    let m = &out.report.mouth;
    assert!(m.seam_vertices > 20, "{m:?}");
    assert!(
        out.report
            .warnings
            .iter()
            .any(|w| w.contains("closed seam"))
    );
    // The seam is opened: its vertices were split, the lip pair is a vertex and its copy (same
    // place at rest, one on each lip), and no triangle in the middle of the mouth has a corner
    // on each lip any more.
    assert!(m.split_vertices >= m.seam_vertices, "{m:?}");
    assert_eq!(out.report.counts.vertices, out.pack.mesh.positions.len());
    let [u, l] = out.pack.rig.lip_pair;
    let pos = &out.pack.mesh.positions;
    assert_eq!(pos[u as usize], pos[l as usize]);
    let f = factors(&out.pack);
    assert!(
        f[u as usize].0 > 0.9 && f[u as usize].2 < 0.05,
        "{:?}",
        f[u as usize]
    );
    assert!(
        f[l as usize].1 > 0.9 && f[l as usize].2 > 0.95,
        "{:?}",
        f[l as usize]
    );
    let head = head_positions(&out.pack);
    let half = out.pack.rig.mouth_width_mm / 2.0;
    let mut ties = 0;
    for t in out.pack.mesh.indices.chunks_exact(3) {
        let c = t
            .iter()
            .map(|&i| head[i as usize])
            .fold(Vec3::ZERO, |a, b| a + b)
            / 3.0;
        let up = t.iter().any(|&i| f[i as usize].0 > 0.5);
        let dn = t.iter().any(|&i| f[i as usize].1 > 0.5);
        if up && dn && c.x.abs() < 0.6 * half {
            ties += 1;
        }
    }
    assert_eq!(ties, 0);
    // The opened pack still reads back.
    visema_formats::pack::read(&out.bytes).unwrap();
}

#[test]
fn slit_head_in_metres_as_glb() {
    let parts: Vec<(&str, Vec<[f32; 3]>, Vec<[u32; 3]>)> = head_parts(Mouth::Slit, false)
        .into_iter()
        .map(|(n, v, f)| {
            let v = scaled(&v, 1e-3);
            let f = f.iter().map(|t| [t[0], t[1], t[2]]).collect();
            (n, v, f)
        })
        .collect();
    let bytes = glb(&parts, [0.0, 0.0, 0.0], 1.0);
    let src = load(&bytes, visema_bake::MeshFormat::Glb, "head.glb");
    let out = visema_bake::bake(&src, &BakeOptions::default()).unwrap();
    assert_eq!(out.report.unit, "m");
    let mm = bake_obj(
        &obj_text(&head_parts(Mouth::Slit, false), 1.0),
        &BakeOptions::default(),
    );
    for (a, b) in [
        (out.pack.rig.p1, mm.pack.rig.p1),
        (out.pack.rig.p4, mm.pack.rig.p4),
    ] {
        assert!(Vec3::from(a).distance(Vec3::from(b)) < 0.3, "{a:?} {b:?}");
    }
}

#[test]
fn role_override_and_unnamed_teeth_by_position() {
    let mut parts = head_parts(Mouth::Slit, false);
    parts[1].0 = "teeth_a";
    parts[2].0 = "teeth_b";
    let text = obj_text(&parts, 1.0);
    let src = load(text.as_bytes(), visema_bake::MeshFormat::Obj, "t.obj");
    let out = visema_bake::bake(&src, &BakeOptions::default()).unwrap();
    let roles: Vec<(String, String, String)> = out
        .report
        .parts
        .iter()
        .map(|p| (p.name.clone(), p.role.clone(), p.role_source.clone()))
        .collect();
    assert!(
        roles.contains(&("teeth_a".into(), "upper-teeth".into(), "position".into())),
        "{roles:?}"
    );
    assert!(
        roles.contains(&("teeth_b".into(), "lower-teeth".into(), "position".into())),
        "{roles:?}"
    );
    let opts = BakeOptions {
        roles: vec![
            ("Eye_L".to_string(), Role::Other),
            ("teeth_a".to_string(), Role::LowerTeeth),
        ],
        ..BakeOptions::default()
    };
    let out = visema_bake::bake(&src, &opts).unwrap();
    let sm = &out.pack.mesh.submeshes;
    assert_eq!(sm[1].role, Role::LowerTeeth);
    assert_eq!(sm[4].role, Role::Other);
    let bad = BakeOptions {
        roles: vec![("nope".to_string(), Role::Other)],
        ..BakeOptions::default()
    };
    let e = visema_bake::bake(&src, &bad).unwrap_err().to_string();
    assert!(e.contains("nope") && e.contains("t.obj"), "{e}");
}

#[test]
fn landmarks_file_overrides_detection() {
    let text = obj_text(&head_parts(Mouth::Slit, false), 1.0);
    let auto = bake_obj(&text, &BakeOptions::default());
    // Give the detected points back, in centimetres, plus a different TMJ.
    let to_mesh = |h: [f32; 3]| auto.pack.frame.to_mesh(h);
    let cm = |p: [f32; 3]| [p[0] / 10.0, p[1] / 10.0, p[2] / 10.0];
    let tmj_mm = [0.0, -40.0, 5.0];
    let json = format!(
        r#"{{"unit":"cm","p1":{:?},"p2":{:?},"p3":{:?},"p4":{:?},"tmj":{:?}}}"#,
        cm(to_mesh(auto.pack.rig.p1)),
        cm(to_mesh(auto.pack.rig.p2)),
        cm(to_mesh(auto.pack.rig.p3)),
        cm(to_mesh(auto.pack.rig.p4)),
        cm(tmj_mm)
    );
    let lf = visema_bake::LandmarksFile::parse(json.as_bytes(), "l.json").unwrap();
    let opts = BakeOptions {
        landmarks: Some(lf),
        landmarks_name: Some("l.json".into()),
        ..BakeOptions::default()
    };
    let out = bake_obj(&text, &opts);
    assert!(out.report.landmarks.p1.method.starts_with("file"));
    assert_eq!(out.report.landmarks.tmj.method, "file");
    // The file's TMJ is the condyle; the rig turns the jaw about a centre below it, at its
    // depth (`visema_bake::tmj`).
    let got = Vec3::from(out.report.landmarks.tmj.mesh);
    assert!(got.distance(Vec3::from(tmj_mm)) < 0.01, "{got:?}");
    let (condyle, centre) = (out.report.landmarks.tmj.head_mm, out.pack.rig.tmj);
    assert!(
        (condyle[1] - centre[1]).abs() < 0.01,
        "{condyle:?} {centre:?}"
    );
    assert!(centre[2] < condyle[2], "{condyle:?} {centre:?}");
    for (a, b) in [
        (out.pack.rig.p1, auto.pack.rig.p1),
        (out.pack.rig.p3, auto.pack.rig.p3),
    ] {
        assert!(Vec3::from(a).distance(Vec3::from(b)) < 0.5, "{a:?} {b:?}");
    }
}
