//! The `visema-bake` binary: success path, determinism across thread counts, and every bad
//! input of issue 3 (non-zero exit, one stderr line naming the file, no output left behind).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use common::*;
use visema_testkit::scratch;

const BIN: &str = env!("CARGO_BIN_EXE_visema-bake");

fn files_in(d: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(d)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

/// The bake of `mesh` writing all three outputs into `d`: `<stem>.vpk`, the preview
/// `<stem>.png` and the report `<stem>.json`.
fn bake_all(mesh: &Path, d: &Path, stem: &str) -> Command {
    let mut c = Command::new(BIN);
    c.arg(mesh)
        .arg("-o")
        .arg(d.join(format!("{stem}.vpk")))
        .arg("--preview")
        .arg(d.join(format!("{stem}.png")))
        .arg("--report")
        .arg(d.join(format!("{stem}.json")));
    c
}

/// Runs the bake expecting failure; returns the single stderr line.
fn fails(d: &Path, mesh: &Path, extra: &[&str], names: &str) -> String {
    let before = files_in(d);
    let out = bake_all(mesh, d, "out")
        .arg("-q")
        .args(extra)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "{mesh:?} should fail");
    assert_eq!(out.status.code(), Some(1), "{err}");
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 1, "one line expected, got {err:?}");
    assert!(
        lines[0].contains(names),
        "{:?} does not name {names:?}",
        lines[0]
    );
    // Nothing written, no temporary left.
    assert_eq!(files_in(d), before, "outputs left behind");
    lines[0].to_string()
}

/// Runs a quiet bake of `mesh` with `extra` arguments into `out`, expecting success.
fn bakes(mesh: &Path, extra: &[&str], out: &Path) {
    let st = Command::new(BIN)
        .arg(mesh)
        .arg("-q")
        .args(extra)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{mesh:?} {extra:?}: {}",
        String::from_utf8_lossy(&st.stderr)
    );
}

fn write(d: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let p = d.join(name);
    std::fs::write(&p, bytes).unwrap();
    p
}

#[test]
fn bakes_mediapipe_with_preview_and_report() {
    let d = scratch("bake-cli-ok");
    let out = bake_all(&mediapipe_obj(), &d, "face").output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.contains("finding the landmarks"),
        "progress lines expected: {err}"
    );
    assert_eq!(files_in(&d), ["face.json", "face.png", "face.vpk"]);
    let pack = visema_formats::pack::read(&std::fs::read(d.join("face.vpk")).unwrap()).unwrap();
    assert!(!pack.rig.vertices.is_empty());
    let png = std::fs::read(d.join("face.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(d.join("face.json")).unwrap()).unwrap();
    for k in ["p1", "p2", "p3", "p4", "tmj"] {
        assert_eq!(
            report["landmarks"][k]["mesh"].as_array().unwrap().len(),
            3,
            "{k}"
        );
        assert!(report["landmarks"][k]["method"].is_string());
    }
    assert!(report["mouth"]["joining_triangles"].as_u64().unwrap() >= 18);
    assert!(report["mouth"]["line_length_mm"].as_f64().unwrap() > 40.0);
    let stages: Vec<&str> = report["stages"]
        .as_array()
        .unwrap()
        .iter()
        .map(|s| s["stage"].as_str().unwrap())
        .collect();
    for s in [
        "load",
        "landmarks",
        "mouthline",
        "regions",
        "jaw",
        "pack",
        "preview",
    ] {
        assert!(stages.contains(&s), "{s} missing from {stages:?}");
    }
    assert!(report["counts"]["upper_vertices"].as_u64().unwrap() > 0);
    // Quiet: nothing on stderr.
    let out = Command::new(BIN)
        .arg(mediapipe_obj())
        .args(["-q", "-o"])
        .arg(d.join("face2.vpk"))
        .output()
        .unwrap();
    assert!(out.status.success() && out.stderr.is_empty());
}

#[test]
fn same_bytes_with_one_and_two_threads() {
    let d = scratch("bake-cli-threads");
    let mut packs = Vec::new();
    for (k, threads) in ["1", "2", "1"].iter().enumerate() {
        let p = d.join(format!("p{k}.vpk"));
        let img = d.join(format!("p{k}.png"));
        let st = Command::new(BIN)
            .env("RAYON_NUM_THREADS", threads)
            .arg(mediapipe_obj())
            .args(["-q", "-o"])
            .arg(&p)
            .arg("--preview")
            .arg(&img)
            .status()
            .unwrap();
        assert!(st.success());
        packs.push((std::fs::read(&p).unwrap(), std::fs::read(&img).unwrap()));
    }
    assert_eq!(packs[0], packs[1]);
    assert_eq!(packs[0], packs[2]);
}

#[test]
fn unit_and_axis_overrides() {
    let d = scratch("bake-cli-axes");
    // The face turned to look along +x with +z up: wrong without the overrides, right with.
    let (v, f) = mediapipe();
    let turned: Vec<[f32; 3]> = v.iter().map(|p| [p[2], -p[0], p[1]]).collect();
    let faces: Vec<Vec<u32>> = f.iter().map(|t| t.to_vec()).collect();
    let obj = write(
        &d,
        "turned.obj",
        obj_text(&[("face", turned, faces)], 1.0).as_bytes(),
    );
    fails(&d, &obj, &[], "turned.obj");
    bakes(
        &obj,
        &["--up", "+z", "--forward", "+x", "--unit", "cm"],
        &d.join("t.vpk"),
    );
    fails(
        &d,
        &obj,
        &["--up", "+z", "--forward", "+z"],
        "perpendicular",
    );
    fails(&d, &obj, &["--unit", "furlong"], "furlong");
    fails(
        &d,
        &mediapipe_obj(),
        &["--role", "nothing=tongue"],
        "nothing",
    );
    fails(
        &d,
        &mediapipe_obj(),
        &["--role", "face=teeth"],
        "unknown role",
    );
}

#[test]
fn bad_inputs_fail_cleanly() {
    let d = scratch("bake-cli-bad");
    // Missing.
    fails(&d, &d.join("missing.obj"), &[], "missing.obj");
    // No mouth: a smooth ellipsoid.
    let (v, f) = cuboid([0.0, 0.0, 0.0], [70.0, 100.0, 90.0]);
    let cube = obj_text(&[("head", v, f)], 1.0);
    let (mut v, f) = ellipsoid_head(Mouth::Crease, false);
    // Flatten the features away: a plain egg.
    for (k, q) in v.iter_mut().enumerate() {
        let n = ellipsoid_head_dir(k);
        *q = [75.0 * n[0], 105.0 * n[1], 90.0 * n[2]];
    }
    let egg = obj_text(&[("head", v, f)], 1.0);
    // Absurd count: an accessor claiming a billion vertices in a 36-byte buffer.
    let gltf = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],"nodes":[{"mesh":0}],
        "meshes":[{"primitives":[{"attributes":{"POSITION":0}}]}],
        "accessors":[{"bufferView":0,"componentType":5126,"count":1000000000,"type":"VEC3","min":[0,0,0],"max":[1,1,1]}],
        "bufferViews":[{"buffer":0,"byteLength":36}],
        "buffers":[{"byteLength":36,"uri":"data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA"}]}"#;
    // External buffer that is missing.
    let ext = gltf.replace(
        "data:application/octet-stream;base64,AAAAAAAAAAAAAAAAAACAPwAAAAAAAAAAAAAAAAAAgD8AAAAA",
        "missing.bin",
    );
    // (file, its bytes, words of which the line must hold one besides the file's name)
    let cases: [(&str, &[u8], &[&str]); 15] = [
        // Unsupported.
        ("head.stl", b"solid x\nendsolid x\n", &[]),
        // Corrupt glTF, binary and JSON.
        ("junk.glb", b"glTF\x02\x00\x00\x00garbage", &[]),
        (
            "junk.gltf",
            b"{\"asset\": {\"version\": \"2.0\"}, \"meshes\": [",
            &[],
        ),
        // Corrupt OBJ (names the line).
        (
            "bad.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 x 0\nf 1 2 3\n",
            &["line 3"],
        ),
        ("badface.obj", b"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n", &[]),
        // No triangles.
        (
            "points.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\n",
            &["no triangles"],
        ),
        // NaN and infinite coordinates.
        (
            "nan.obj",
            b"v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n",
            &["NaN"],
        ),
        ("inf.obj", b"v 0 0 0\nv 1 inf 0\nv 0 1 0\nf 1 2 3\n", &[]),
        // Degenerate heads: flat, and a point.
        (
            "flat.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 1 1 0\nf 1 2 3\nf 2 4 3\n",
            &["degenerate"],
        ),
        ("point.obj", b"v 1 1 1\nv 1 1 1\nv 1 1 1\nf 1 2 3\n", &[]),
        (
            "huge.obj",
            b"v 0 0 0\nv 3e38 0 0\nv 0 3e38 0\nv 0 0 3e38\nf 1 2 3\nf 1 3 4\nf 1 2 4\n",
            &[],
        ),
        ("box.obj", cube.as_bytes(), &[]),
        ("egg.obj", egg.as_bytes(), &["mouth", "landmark"]),
        ("huge.gltf", gltf.as_bytes(), &[]),
        ("ext.gltf", ext.as_bytes(), &[]),
    ];
    for (name, bytes, says) in cases {
        let p = write(&d, name, bytes);
        let line = fails(&d, &p, &[], name);
        assert!(
            says.is_empty() || says.iter().any(|w| line.contains(w)),
            "{name}: {line:?} says none of {says:?}"
        );
    }
}

/// Unit direction of vertex `k` of [`ellipsoid_head`] (same grid).
fn ellipsoid_head_dir(k: usize) -> [f32; 3] {
    let (nu, nv) = (300usize, 440usize);
    let (j, i) = (k / nu, k % nu);
    let phi = -std::f32::consts::FRAC_PI_2 + std::f32::consts::PI * j as f32 / nv as f32;
    let th = std::f32::consts::TAU * i as f32 / nu as f32;
    [phi.cos() * th.sin(), phi.sin(), phi.cos() * th.cos()]
}

#[test]
fn bad_landmarks_fail_cleanly() {
    let d = scratch("bake-cli-lm");
    let mesh = &mediapipe_obj();
    let (v, _) = mediapipe();
    let pt = |k: usize| format!("[{},{},{}]", v[k][0], v[k][1], v[k][2]);
    // Off the mesh.
    let p = write(&d, "off.json", br#"{"p1":[0, -3.4, 25.0]}"#);
    let line = fails(&d, mesh, &["--landmarks", p.to_str().unwrap()], "off.json");
    assert!(
        line.contains("p1") && line.contains("off the mesh"),
        "{line}"
    );
    // Impossible order: the chin (P4) above the lips.
    let json = format!(r#"{{"p1":{},"p3":{},"p4":{}}}"#, pt(0), pt(17), pt(10));
    let p = write(&d, "order.json", json.as_bytes());
    let line = fails(
        &d,
        mesh,
        &["--landmarks", p.to_str().unwrap()],
        "order.json",
    );
    assert!(line.contains("p4"), "{line}");
    // Upper and lower lip swapped; malformed JSON, unknown key, bad unit.
    let swap = format!(r#"{{"p1":{},"p3":{}}}"#, pt(17), pt(0));
    for (name, json) in [
        ("swap.json", swap.as_str()),
        ("bad.json", r#"{"p1": [1, 2]"#),
        ("key.json", r#"{"p9": [1, 2, 3]}"#),
        ("unit.json", r#"{"unit": "parsec"}"#),
    ] {
        let p = write(&d, name, json.as_bytes());
        fails(&d, mesh, &["--landmarks", p.to_str().unwrap()], name);
    }
    // A missing file.
    fails(
        &d,
        mesh,
        &["--landmarks", d.join("none.json").to_str().unwrap()],
        "none.json",
    );
    // A good file works, in another unit.
    let json = format!(
        r#"{{"unit":"mm","p1":[{},{},{}]}}"#,
        v[0][0] * 10.0,
        v[0][1] * 10.0,
        v[0][2] * 10.0
    );
    let p = write(&d, "good.json", json.as_bytes());
    bakes(
        &mediapipe_obj(),
        &["--landmarks", p.to_str().unwrap()],
        &d.join("g.vpk"),
    );
}

#[test]
fn external_buffers_nan_in_glb_and_unwritable_outputs() {
    let d = scratch("bake-cli-ext");
    // A .gltf whose buffer is a separate .bin next to it: the MediaPipe face in metres.
    let (v, f) = mediapipe();
    let metres = scaled(&v, 0.01);
    let glb_bytes = glb(&[("Face", metres.clone(), f.clone())], [0.0; 3], 1.0);
    // Split the .glb into its JSON and BIN chunks.
    let jlen = u32::from_le_bytes(glb_bytes[12..16].try_into().unwrap()) as usize;
    let json = std::str::from_utf8(&glb_bytes[20..20 + jlen])
        .unwrap()
        .trim_end()
        .to_string();
    let bin = &glb_bytes[20 + jlen + 8..];
    let json = json.replace(
        r#""buffers":[{"byteLength":"#,
        r#""buffers":[{"uri":"face.bin","byteLength":"#,
    );
    std::fs::write(d.join("face.bin"), bin).unwrap();
    let gltf = write(&d, "face.gltf", json.as_bytes());
    bakes(&gltf, &[], &d.join("face.vpk"));
    // Without the .bin it names the .gltf.
    std::fs::remove_file(d.join("face.bin")).unwrap();
    std::fs::remove_file(d.join("face.vpk")).unwrap();
    let line = fails(&d, &gltf, &[], "face.gltf");
    assert!(line.contains("buffer"), "{line}");
    // A NaN inside a binary glTF.
    let mut bad = metres.clone();
    bad[100][1] = f32::NAN;
    let p = write(
        &d,
        "nan.glb",
        &glb(&[("Face", bad, f.clone())], [0.0; 3], 1.0),
    );
    let line = fails(&d, &p, &[], "nan.glb");
    assert!(line.contains("NaN"), "{line}");
    // Outputs into a directory that does not exist: the pack is not written either.
    let out = Command::new(BIN)
        .arg(mediapipe_obj())
        .args(["-q", "-o"])
        .arg(d.join("face.vpk"))
        .arg("--report")
        .arg(d.join("no/such/dir/r.json"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("r.json"), "{err}");
    assert!(!d.join("face.vpk").exists());
    assert!(
        files_in(&d).iter().all(|f| !f.contains(".tmp-")),
        "{:?}",
        files_in(&d)
    );
}
