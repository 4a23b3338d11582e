//! The project's reference head (`assets/head/reference.glb`, written by visema-headgen with the
//! landmarks it was built with): detection must agree with the generator's landmarks.

mod common;

use common::*;
use glam::Vec3;
use std::path::PathBuf;
use visema_bake::{BakeOptions, LandmarksFile};
use visema_formats::pack::Role;

fn glb() -> PathBuf {
    visema_testkit::asset("head/reference.glb")
}

fn landmarks() -> PathBuf {
    visema_testkit::asset("head/reference.landmarks.json")
}

fn truth() -> LandmarksFile {
    let path = landmarks();
    LandmarksFile::parse(&std::fs::read(&path).unwrap(), &path.display().to_string()).unwrap()
}

#[test]
fn detected_landmarks_match_the_generator() {
    let out = visema_bake::bake_file(&glb(), &BakeOptions::default()).unwrap();
    let t = truth();
    let mesh = |h: [f32; 3]| Vec3::from(out.pack.frame.to_mesh(h)) * 1000.0;
    let given = |p: Option<[f64; 3]>| {
        let p = p.unwrap();
        Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * 1000.0
    };
    // mm in the mesh frame.
    let d1 = mesh(out.pack.rig.p1).distance(given(t.p1));
    let d2 = mesh(out.pack.rig.p2).distance(given(t.p2));
    let d3 = mesh(out.pack.rig.p3).distance(given(t.p3));
    let d4 = mesh(out.pack.rig.p4).distance(given(t.p4));
    // The generator's TMJ is the condyles' hinge axis: the report's TMJ (the rig turns the jaw
    // about a centre below it, `visema_bake::tmj`).
    let dt = mesh(out.report.landmarks.tmj.head_mm).distance(given(t.tmj));
    assert!(d1 < 2.0 && d2 < 2.0 && d3 < 2.0, "p1 {d1} p2 {d2} p3 {d3}");
    // The chin and the TMJ are conventions (the generator's chin point, its joint): same region.
    // The generator's joint is at its ear's front edge, a third of the way up the ear; the
    // bake's condyle 12 mm in front of where its blended ear stops standing out, halfway up.
    assert!(d4 < 15.0 && dt < 25.0, "p4 {d4} tmj {dt}");
    assert_eq!(out.report.mouth.kind, "gap");
    // Parts by name, teeth and tongue with the jaw, eyes static.
    let f = factors(&out.pack);
    for sm in &out.pack.mesh.submeshes {
        let r = sm.first_vertex as usize..(sm.first_vertex + sm.vertex_count) as usize;
        let want = match sm.role {
            Role::LowerTeeth | Role::Tongue => Some(1.0),
            Role::UpperTeeth | Role::Eyes => Some(0.0),
            _ => None,
        };
        if let Some(w) = want {
            assert!(r.clone().all(|i| f[i].2 == w), "{}", sm.name);
        }
    }
    // A 15-degree opening neither flips nor tears the skin.
    let w: Vec<f32> = f.iter().map(|x| x.2).collect();
    let (stretch, flips) = jaw_opening_strain(&out, &w, 15.0);
    assert_eq!(flips, 0);
    assert!(stretch < 2.5, "{stretch}");
}

#[test]
fn bakes_with_the_generator_landmarks() {
    let opts = BakeOptions {
        landmarks: Some(truth()),
        landmarks_name: Some(landmarks().display().to_string()),
        ..BakeOptions::default()
    };
    let out = visema_bake::bake_file(&glb(), &opts).unwrap();
    for l in [
        &out.report.landmarks.p1,
        &out.report.landmarks.p3,
        &out.report.landmarks.p4,
    ] {
        assert!(l.method.starts_with("file"), "{}", l.method);
    }
    let t = truth().tmj.unwrap();
    let got = out.report.landmarks.tmj.mesh;
    for k in 0..3 {
        assert!((got[k] as f64 - t[k]).abs() < 1e-5);
    }
    assert!(out.report.counts.upper_vertices > 100 && out.report.counts.lower_vertices > 100);
}

/// [a] opens as an [a] on the reference head: at a quarter of the mouth width the opening is
/// at least half as tall as on the midline.
#[test]
fn the_viseme_a_opens_across_the_mouth() {
    let out = visema_bake::bake_file(
        &visema_testkit::root().join("assets/head/reference.glb"),
        &visema_bake::BakeOptions::default(),
    )
    .unwrap();
    common::real::assert_a_opens("reference head", &out);
}
