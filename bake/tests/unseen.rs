//! Real heads from outside the repository: the scanned head (`james.obj`, millimetres) and the
//! face template (`template.obj` in micrometres, `template.glb` in metres) of the PyPI package
//! menpo3d 0.8.6, which `.ci/fetch-extra-meshes.sh` fetches into `target/extra-meshes/`
//! (`visema_testkit::fetched`; `VISEMA_EXTRA_MESHES` names another folder); they are not
//! vendored in the repository.
//!
//! They are the bake's **tuning set**, not held-out data: the bake was changed until they
//! passed (e818ccf and 30ff8c2 on `james.obj`: lip landmarks without a profile ridge, the
//! narrowed jaw band; 4ebafca added the mouth holes and the micrometre unit the template needs). These tests
//! keep them passing; they do not show that the bake works on heads it has not seen.
//!
//! When a file has not been fetched, each test reports the skip on stderr
//! (`visema_testkit::skip`), which under `CI=true` is a failure.
//!
//! Their 68 iBUG landmarks (`*.ljson`, mesh coordinates; 1-based 49/55 the mouth corners, 52 the
//! top of the upper lip, 58 the bottom of the lower lip, 63/67 the inner lips, 9 the chin) are
//! the ground truth the detected P1..P4 are compared with.

mod common;

use common::*;
use glam::Vec3;
use std::path::Path;
use visema_bake::{BakeOptions, BakeOutput, LandmarksFile};
use visema_testkit::{fetched, require};

/// The 68 points of an `.ljson` file (mesh coordinates), 0-based.
fn ljson(path: &Path) -> Vec<Vec3> {
    let v: serde_json::Value = serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap();
    let pts = v["groups"]["LJSON"]["landmarks"]["points"]
        .as_array()
        .unwrap();
    assert_eq!(pts.len(), 68);
    pts.iter()
        .map(|p| {
            let c: Vec<f32> = p
                .as_array()
                .unwrap()
                .iter()
                .map(|x| x.as_f64().unwrap() as f32)
                .collect();
            Vec3::new(c[0], c[1], c[2])
        })
        .collect()
}

/// iBUG point `k` (1-based).
fn ibug(pts: &[Vec3], k: usize) -> Vec3 {
    pts[k - 1]
}

/// A landmark of the pack in the mesh frame, scaled to mm.
fn mesh_mm(out: &BakeOutput, head: [f32; 3]) -> Vec3 {
    Vec3::from(out.pack.frame.to_mesh(head)) * out.pack.frame.mm_per_unit
}

struct Errors {
    p1: f32,
    p2: f32,
    p3: f32,
    p4: f32,
    line: f32,
}

impl Errors {
    /// Prints the distances of `what` and asserts each below its bound (mm): `p` for P1..P4,
    /// `line` for the mouth centre (`None`: not checked).
    #[track_caller]
    fn assert_below(&self, what: &str, p: [f32; 4], line: Option<f32>) {
        println!(
            "{what} vs iBUG: p1 {:.2} p2 {:.2} p3 {:.2} p4 {:.2} mouth centre {:.2} mm",
            self.p1, self.p2, self.p3, self.p4, self.line
        );
        let got = [self.p1, self.p2, self.p3, self.p4];
        for (k, (got, max)) in got.into_iter().zip(p).enumerate() {
            assert!(got < max, "{what}: p{} {got} mm, not below {max}", k + 1);
        }
        if let Some(max) = line {
            assert!(
                self.line < max,
                "{what}: mouth centre {} mm, not below {max}",
                self.line
            );
        }
    }
}

/// Distances (mm) of P1..P4 to iBUG 52, 49, 58, 9, and of the mouth centre to the middle of
/// the inner lips (63, 67). `scale` converts the ljson's coordinates to the mesh's unit.
fn errors(out: &BakeOutput, pts: &[Vec3], scale: f32) -> Errors {
    let mm = out.pack.frame.mm_per_unit;
    let t = |k: usize| ibug(pts, k) * scale * mm;
    let r = &out.pack.rig;
    let centre = mesh_mm(out, [0.0, 0.0, 0.0]);
    Errors {
        p1: mesh_mm(out, r.p1).distance(t(52)),
        p2: mesh_mm(out, r.p2).distance(t(49)),
        p3: mesh_mm(out, r.p3).distance(t(58)),
        p4: mesh_mm(out, r.p4).distance(t(9)),
        line: centre.distance(0.5 * (t(63) + t(67))),
    }
}

/// Properties every bake of a real head must have: lips apart in the rig, the lower lip with
/// the jaw, the upper lip and nose static, and a 15-degree opening without flipped triangles.
/// Returns the number of flipped triangles at 15 degrees (asserted 0 when `no_flips`).
fn check_rig(out: &BakeOutput, pts: &[Vec3], scale: f32, name: &str, no_flips: bool) -> usize {
    let f = factors(&out.pack);
    assert!(
        f.iter().all(|v| v.0 == 0.0 || v.1 == 0.0),
        "{name}: a vertex in both regions"
    );
    let head = head_positions(&out.pack);
    let to_head = |k: usize| {
        let m = ibug(pts, k) * scale;
        Vec3::from(out.pack.frame.to_head(m.to_array()))
    };
    let near = |p: Vec3, r: f32| -> Vec<usize> {
        (0..head.len())
            .filter(|&i| head[i].distance(p) < r)
            .collect()
    };
    // Lower lip: the vertices around the middle of the outer lower-lip contour (58; towards
    // the corners the jaw weight falls by design to 0.5 where the lips join); upper lip: around
    // the top of the upper lip (52). (iBUG point, lip, its factor and the other lip's, whether
    // the jaw weight is right for it)
    type Lip = (
        usize,
        &'static str,
        fn(&(f32, f32, f32)) -> (f32, f32),
        fn(f32) -> bool,
    );
    let lips: [Lip; 2] = [
        (58, "lower", |v| (v.1, v.0), |jaw| jaw > 0.9),
        (52, "upper", |v| (v.0, v.1), |jaw| jaw < 0.1),
    ];
    for (k, lip, own_and_other, jaw_ok) in lips {
        let at_lip = near(to_head(k), 3.0);
        assert!(!at_lip.is_empty(), "{name}: no vertex at the {lip} lip");
        for &i in &at_lip {
            let (own, other) = own_and_other(&f[i]);
            assert!(
                own > 0.0 && other == 0.0,
                "{name}: {lip} lip vertex {i} {:?}",
                f[i]
            );
            assert!(
                jaw_ok(f[i].2),
                "{name}: {lip} lip vertex {i} jaw {}",
                f[i].2
            );
        }
    }
    // The nose: the most forward vertices within 20 mm of the midline, above the mouth.
    let tip = (0..head.len())
        .filter(|&i| head[i].x.abs() < 20.0 && head[i].z > 15.0)
        .max_by(|&a, &b| head[a].y.total_cmp(&head[b].y))
        .unwrap();
    for i in near(head[tip], 5.0) {
        assert_eq!(f[i].2, 0.0, "{name}: nose vertex {i} moves with the jaw");
        assert_eq!(
            f[i].0 + f[i].1,
            0.0,
            "{name}: nose vertex {i} in a lip region"
        );
    }
    let w: Vec<f32> = f.iter().map(|x| x.2).collect();
    let (stretch, flips) = jaw_opening_strain(out, &w, 15.0);
    if no_flips {
        assert_eq!(flips, 0, "{name}: flipped triangles at 15 degrees");
        assert!(stretch < 3.0, "{name}: stretch {stretch}");
    }
    flips
}

#[test]
fn scanned_head_james_detects_the_ibug_mouth() {
    let check = "the landmarks detected on the james scan";
    let obj = require!(check, fetched("james.obj"));
    let lj = require!(check, fetched("james.ljson"));
    let out = visema_bake::bake_file(&obj, &BakeOptions::default()).unwrap();
    assert_eq!(out.report.unit, "mm");
    assert!(out.report.unit_inferred);
    let pts = ljson(&lj);
    // iBUG 9 is the lowest point of the jaw contour; P4 the chin's lowest-forward point.
    errors(&out, &pts, 1.0).assert_below("james detected", [3.0, 3.0, 3.0, 12.0], Some(2.5));
    // The corner-to-corner width matches the iBUG corners (49, 55).
    let w_ibug = ibug(&pts, 49).distance(ibug(&pts, 55));
    assert!(
        (out.report.mouth.width_mm - w_ibug).abs() < 5.0,
        "width {} vs {w_ibug}",
        out.report.mouth.width_mm
    );
    check_rig(&out, &pts, 1.0, "james", true);
    // Same bytes again.
    let again = visema_bake::bake_file(&obj, &BakeOptions::default()).unwrap();
    assert!(again.bytes == out.bytes);
}

#[test]
fn scanned_head_james_bakes_with_its_ibug_landmarks() {
    let check = "the james scan baked with its iBUG landmarks";
    let obj = require!(check, fetched("james.obj"));
    let lj = require!(check, fetched("james.ljson"));
    let pts = ljson(&lj);
    let p = |k: usize| {
        let v = ibug(&pts, k);
        format!("[{}, {}, {}]", v.x, v.y, v.z)
    };
    // The LANDMARKS.json a user would write from the iBUG points (mm, mesh coordinates).
    let json = format!(
        r#"{{"p1": {}, "p2": {}, "p3": {}, "p4": {}, "unit": "mm"}}"#,
        p(52),
        p(49),
        p(58),
        p(9)
    );
    let lf = LandmarksFile::parse(json.as_bytes(), "james.landmarks.json").unwrap();
    let opts = BakeOptions {
        landmarks: Some(lf),
        landmarks_name: Some("james.landmarks.json".into()),
        ..BakeOptions::default()
    };
    let out = visema_bake::bake_file(&obj, &opts).unwrap();
    let l = &out.report.landmarks;
    for (name, lm) in [("p1", &l.p1), ("p2", &l.p2), ("p3", &l.p3), ("p4", &l.p4)] {
        assert!(lm.method.starts_with("file"), "{name}: {}", lm.method);
    }
    // Snapped to the surface: within the snap tolerance of the given points (p2 is snapped to
    // the nearest skin vertex).
    errors(&out, &pts, 1.0).assert_below("james file landmarks", [3.0, 3.0, 3.0, 5.0], None);
    // With the iBUG points the corners sit a little higher than the detected ones; the jaw
    // band above the corners is narrowed on the midline (`jaw::BAND_UP_MID`) so that it does
    // not reach the philtrum of this coarse scan, where a wider band folded 2-3 triangles.
    check_rig(&out, &pts, 1.0, "james (file landmarks)", true);
}

#[test]
fn face_template_in_micrometres_and_as_glb_in_metres() {
    let check = "the face template in micrometres (OBJ) and metres (glb)";
    let obj = require!(check, fetched("template.obj"));
    let glb = require!(check, fetched("template.glb"));
    let lj = require!(check, fetched("template.ljson"));
    let pts = ljson(&lj);
    let a = visema_bake::bake_file(&obj, &BakeOptions::default()).unwrap();
    assert_eq!(a.report.unit, "um");
    assert!((150.0..300.0).contains(&a.report.head_height_mm));
    // The template's mouth is a hole behind the touching lips: the mouth line is its medial
    // line (CDT), not the frontal crease.
    assert_eq!(a.report.mouth.contour, "hole medial line (CDT)");
    errors(&a, &pts, 1.0).assert_below("template detected", [3.0, 3.0, 3.5, 12.0], Some(2.0));
    check_rig(&a, &pts, 1.0, "template.obj", true);
    // The same head in a glb, metres: the same landmarks in the head frame.
    let b = visema_bake::bake_file(&glb, &BakeOptions::default()).unwrap();
    assert_eq!(b.report.unit, "m");
    for (x, y) in [
        (a.pack.rig.p1, b.pack.rig.p1),
        (a.pack.rig.p2, b.pack.rig.p2),
        (a.pack.rig.p3, b.pack.rig.p3),
        (a.pack.rig.p4, b.pack.rig.p4),
    ] {
        assert!(Vec3::from(x).distance(Vec3::from(y)) < 0.05, "{x:?} {y:?}");
    }
    check_rig(&b, &pts, 1e-6, "template.glb", true);
}
