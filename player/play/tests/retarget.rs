//! `visema-play retarget`: the vendored MakeHuman head (its 52 ARKit shapes, CC0) speaking a
//! Brazilian Portuguese utterance, checked on the morphed mesh as a viewer shows it (bilabials
//! closed, [a] open, [u] rounded), with and without `--fit`; the avatar unchanged but for the
//! added animation; name variants, skinned and multi-primitive avatars, Oculus visemes; bad
//! inputs; and the outside consumers (the Khronos validator, Blender).

mod avatar_support;
mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use avatar_support::*;
use common::{blender_points, run, s, scratch, stderr};
use serde_json::{Value, json};
use visema_io::glb::{frame_glb, split_glb};
use visema_play::curves::names::ARKIT;
use visema_play::retarget::Mapping;
use visema_play::retarget::avatar::Avatar;
use visema_play::retarget::fit::{self, Baked, FitOptions};
use visema_testkit::{blender_report, khronos_validator, require};

/// Runs `retarget AVATAR PHONES --audio WAV -o OUT [extra]` in `dir`.
fn retarget(dir: &Path, avatar: &Path, extra: &[&str]) -> (Output, PathBuf) {
    let out = dir.join("talking.glb");
    let (tg, wav) = (utterance("TextGrid"), utterance("wav"));
    let mut args = vec![
        "retarget",
        s(avatar),
        s(&tg),
        "--audio",
        s(&wav),
        "-o",
        s(&out),
    ];
    args.extend_from_slice(extra);
    (run(dir, &args), out)
}

fn baked_makehuman() -> Baked {
    let a = Avatar::read(&makehuman()).unwrap();
    fit::bake(&a, &FitOptions::default()).unwrap()
}

/// The morphed avatar at `t` from the output's keys of node `body` (whose targets are named as
/// ARKit's, in its order).
fn morphed(baked: &Baked, mapping: &Mapping, bytes: &[u8], t: f64) -> Vec<[f32; 3]> {
    let anim = animation(bytes);
    let (times, keys) = &anim["body"];
    fit::morph(baked, mapping, &at(times, keys, t))
}

struct Fidelity {
    rest: Mouth,
    closures: Vec<(f64, Mouth)>,
    a: Vec<Mouth>,
    spread: Vec<Mouth>,
    u: Vec<Mouth>,
}

fn fidelity(bytes: &[u8]) -> Fidelity {
    let baked = baked_makehuman();
    let a = Avatar::read(&makehuman()).unwrap();
    // Every ARKit target of the head, animated or not, evaluated with the keyed weights.
    let mut mapping = Mapping::find(&a, None).unwrap();
    mapping.animated = (0..ARKIT.len()).collect();
    let at_t = |t: f64| mouth(&baked.pack, &morphed(&baked, &mapping, bytes, t));
    let mut f = Fidelity {
        rest: mouth(&baked.pack, &baked.pack.mesh.positions),
        closures: Vec::new(),
        a: Vec::new(),
        spread: Vec::new(),
        u: Vec::new(),
    };
    for u in units(&baked.pack) {
        if u.closure {
            // The damped trajectories close the lips somewhere inside the phone (not at one
            // fixed instant): the closure is the tightest moment of the phone, sampled at 200 Hz.
            let n = ((u.end - u.start) * 200.0).ceil().max(1.0) as usize;
            let (t, m) = (0..=n)
                .map(|k| u.start + (u.end - u.start) * k as f64 / n as f64)
                .map(|t| (t, at_t(t)))
                .min_by(|a, b| a.1.aperture.total_cmp(&b.1.aperture))
                .unwrap();
            f.closures.push((t, m));
        }
        match u.viseme.as_str() {
            "a" => f.a.push(at_t(u.target)),
            "i1" | "i2" | "e" => f.spread.push(at_t(u.target)),
            "u" => f.u.push(at_t(u.target)),
            _ => {}
        }
    }
    f
}

fn mean(v: &[Mouth], g: impl Fn(&Mouth) -> f32) -> f32 {
    v.iter().map(g).sum::<f32>() / v.len() as f32
}

/// The three fidelity checks of the issue, on the morphed mesh.
fn check_fidelity(label: &str, f: &Fidelity) {
    eprintln!(
        "{label}: rest aperture {:.2} mm, width {:.1} mm",
        f.rest.aperture, f.rest.width
    );
    for (t, m) in &f.closures {
        eprintln!(
            "{label}: bilabial at {t:.3} s: aperture {:.2} mm",
            m.aperture
        );
        assert!(
            m.aperture <= 0.5,
            "{label}: the lips are {:.2} mm apart at the bilabial closure at {t:.3} s",
            m.aperture
        );
    }
    let ap_a = mean(&f.a, |m| m.aperture);
    let ap_i = mean(&f.spread, |m| m.aperture);
    eprintln!("{label}: [a] aperture {ap_a:.2} mm, [i e] {ap_i:.2} mm");
    assert!(f.closures.len() >= 3 && !f.a.is_empty() && !f.spread.is_empty() && !f.u.is_empty());
    assert!(
        ap_a >= 1.3 * ap_i && ap_a >= f.rest.aperture + 3.0,
        "{label}: [a] opens {ap_a:.2} mm, [i e] {ap_i:.2} mm, rest {:.2} mm",
        f.rest.aperture
    );
    let w_u = mean(&f.u, |m| m.width);
    let fw_u = mean(&f.u, |m| m.forward) - f.rest.forward;
    eprintln!(
        "{label}: [u] width {w_u:.1} mm (rest {:.1}), lips {fw_u:.2} mm forward",
        f.rest.width
    );
    assert!(
        w_u <= f.rest.width - 2.0 && fw_u >= 1.0,
        "{label}: [u] is not rounded: width {w_u:.1} mm (rest {:.1}), lips {fw_u:.2} mm forward",
        f.rest.width
    );
}

#[test]
fn makehuman_speaks_with_its_own_arkit_shapes() {
    let d = scratch("retarget-mh");
    let (o, out) = retarget(&d, &makehuman(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(
        err.contains("body: 52 of 52 targets are ARKit shapes, 19 animated"),
        "{err}"
    );
    let bytes = std::fs::read(&out).unwrap();
    check_fidelity("mapping", &fidelity(&bytes));
}

#[test]
fn fit_reproduces_our_deformation_in_the_avatars_shapes() {
    let d = scratch("retarget-fit");
    let report = d.join("report.json");
    let (o, out) = retarget(&d, &makehuman(), &["--fit", "--report", s(&report)]);
    assert!(o.status.success(), "{}", stderr(&o));
    let bytes = std::fs::read(&out).unwrap();
    check_fidelity("fit", &fidelity(&bytes));
    let r: Value = serde_json::from_slice(&std::fs::read(&report).unwrap()).unwrap();
    let fitr = &r["fit"];
    let median = fitr["median_rms_mm"].as_f64().unwrap();
    let max = fitr["max_rms_mm"].as_f64().unwrap();
    eprintln!(
        "fit residual over {} vertices: median {median:.3} mm, max {max:.3} mm per frame",
        fitr["vertices"]
    );
    // What our model moves the MakeHuman face by at [a] is about 10 mm at the chin: the
    // artist's shapes reproduce it to within a tenth of that.
    assert!(median < 1.0 && max < 2.0, "median {median} max {max}");
    let rms: Vec<f64> = fitr["rms_mm"]
        .as_array()
        .unwrap()
        .iter()
        .map(|x| x.as_f64().unwrap())
        .collect();
    assert_eq!(rms.len(), animation(&bytes)["body"].0.len());
    // The summary line says the same.
    assert!(stderr(&o).contains("residual median"), "{}", stderr(&o));
    // The fitted weights are in [0, 1].
    for (_, (_, keys)) in animation(&bytes) {
        assert!(keys.iter().flatten().all(|w| (0.0..=1.0).contains(w)));
    }
}

/// The avatar's JSON with everything the retarget appends taken out again, and the BIN
/// chunk cut back to the avatar's length: must be the avatar's own.
#[test]
fn nothing_changes_but_the_added_animation() {
    let d = scratch("retarget-same");
    let (o, out) = retarget(&d, &makehuman(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let before = std::fs::read(makehuman()).unwrap();
    let after = std::fs::read(&out).unwrap();
    let (j0, b0) = split_glb(&before).unwrap();
    let (j1, b1) = split_glb(&after).unwrap();
    let v0: Value = serde_json::from_str(j0).unwrap();
    let mut v1: Value = serde_json::from_str(j1).unwrap();
    let n = |v: &Value, k: &str| v[k].as_array().map_or(0, Vec::len);
    for key in ["accessors", "bufferViews", "animations"] {
        let keep = n(&v0, key);
        assert!(n(&v1, key) > keep || key != "animations");
        v1[key].as_array_mut().unwrap().truncate(keep);
    }
    if n(&v0, "animations") == 0 {
        v1.as_object_mut().unwrap().remove("animations");
    }
    let len0 = v0["buffers"][0]["byteLength"].as_u64().unwrap() as usize;
    v1["buffers"][0]["byteLength"] = json!(len0);
    assert_eq!(v0, v1, "the JSON differs beyond what was appended");
    let (b0, b1) = (b0.unwrap(), b1.unwrap());
    assert_eq!(&b0[..len0], &b1[..len0], "the avatar's binary data changed");
    // The new data lies after the avatar's.
    let (times, keys) = &animation(&after)["body"];
    assert_eq!(keys[0].len(), 52);
    // Keys cover the audio (4.77 s): its 143 frames at 30 fps, and the visemes' instants.
    let last = *times.last().unwrap() as f64;
    assert!((143.0 / 30.0 - 1e-4..=4.77).contains(&last), "{last}");
    assert!(times.len() > 143);
}

/// Edits the vendored head's JSON and returns the new GLB in `dir`.
fn variant(dir: &Path, name: &str, edit: impl FnOnce(&mut Value, &mut Vec<u8>)) -> PathBuf {
    let bytes = std::fs::read(makehuman()).unwrap();
    let (j, b) = split_glb(&bytes).unwrap();
    let mut v: Value = serde_json::from_str(j).unwrap();
    let mut bin = b.unwrap().to_vec();
    edit(&mut v, &mut bin);
    v["buffers"][0]["byteLength"] = json!(bin.len());
    let p = dir.join(name);
    std::fs::write(
        &p,
        frame_glb(serde_json::to_string(&v).unwrap().as_bytes(), &bin).unwrap(),
    )
    .unwrap();
    p
}

fn rename_targets(v: &mut Value, f: impl Fn(&str) -> String) {
    for m in v["meshes"].as_array_mut().unwrap() {
        if let Some(names) = m["extras"]["targetNames"].as_array_mut() {
            for n in names {
                *n = json!(f(n.as_str().unwrap()));
            }
        }
    }
}

fn body_keys(bytes: &[u8]) -> Vec<Vec<f32>> {
    animation(bytes)["body"].1.clone()
}

/// Retargets `avatar`, which must succeed saying `expect`; the body's keyed weights.
fn body_keys_of(dir: &Path, avatar: &Path, extra: &[&str], expect: &str) -> Vec<Vec<f32>> {
    let (o, out) = retarget(dir, avatar, extra);
    assert!(o.status.success(), "{}: {}", avatar.display(), stderr(&o));
    assert!(
        stderr(&o).contains(expect),
        "{}: {}",
        avatar.display(),
        stderr(&o)
    );
    body_keys(&std::fs::read(&out).unwrap())
}

#[test]
fn name_variants_drive_the_same_shapes() {
    let d = scratch("retarget-names");
    let (o, out) = retarget(&d, &makehuman(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    let reference = body_keys(&std::fs::read(&out).unwrap());
    // Character-Creator-like names (Jaw_Open, Mouth_Smile_L), an index prefix, lower case.
    type Rename = fn(&str) -> String;
    let styles: [(&str, Rename); 3] = [
        ("cc.glb", |n| {
            let mut s = String::new();
            for (i, c) in n.chars().enumerate() {
                if c.is_uppercase() && i > 0 {
                    s.push('_');
                }
                s.push(if i == 0 { c.to_ascii_uppercase() } else { c });
            }
            s.replace("_Left", "_L").replace("_Right", "_R")
        }),
        ("prefixed.glb", |n| format!("AK_{:02}_{n}", n.len())),
        ("lower.glb", |n| n.to_lowercase()),
    ];
    for (file, f) in styles {
        let dir = d.join(file.trim_end_matches(".glb"));
        std::fs::create_dir_all(&dir).unwrap();
        let p = variant(&dir, file, |v, _| rename_targets(v, f));
        let expect = "body: 52 of 52 targets are ARKit shapes, 19 animated";
        assert_eq!(body_keys_of(&dir, &p, &[], expect), reference, "{file}");
    }
}

#[test]
fn missing_shapes_are_reported_and_outputs_are_deterministic() {
    let d = scratch("retarget-missing");
    let p = variant(&d, "nopress.glb", |v, _| {
        rename_targets(v, |n| {
            if n.starts_with("mouthPress") {
                n.replace("Press", "Prs")
            } else {
                n.into()
            }
        })
    });
    let (o, out) = retarget(&d, &p, &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o)
            .contains("lacks 2 of the shapes the mapping drives: mouthPressLeft, mouthPressRight"),
        "{}",
        stderr(&o)
    );
    // The same input gives the same bytes, fitted or not.
    for extra in [&[][..], &["--fit"][..]] {
        let (o1, out1) = retarget(&d, &makehuman(), extra);
        assert!(o1.status.success());
        let first = std::fs::read(&out1).unwrap();
        let (o2, out2) = retarget(&d, &makehuman(), extra);
        assert!(o2.status.success());
        assert_eq!(first, std::fs::read(&out2).unwrap(), "{extra:?}");
    }
    let _ = out;
}

#[test]
fn a_symmetric_shape_split_in_halves_drives_both() {
    let d = scratch("retarget-halves");
    // jawOpen's target, duplicated as jawOpen_L and jawOpen_R (each the whole delta: the
    // test checks the weights, not the halves' geometry).
    let p = variant(&d, "halves.glb", |v, _| {
        rename_targets(v, |n| {
            if n == "jawOpen" {
                "jawOpen_L".into()
            } else if n == "jawForward" {
                "jawOpen_R".into()
            } else {
                n.into()
            }
        })
    });
    let keys = body_keys_of(&d, &p, &[], "jawOpen_L -> jawOpen (L half)");
    let (l, r) = (17, 14); // the positions of jawOpen and jawForward in ARKit's order
    assert_eq!(ARKIT[l], "jawOpen");
    assert!(keys.iter().all(|k| k[l] == k[r]));
    assert!(keys.iter().any(|k| k[l] > 0.3));
}

#[test]
fn oculus_visemes_are_driven_when_the_avatar_has_them() {
    let d = scratch("retarget-oculus");
    // Fifteen of the targets renamed as Ready Player Me names its visemes.
    let rpm = visema_play::curves::names::OCULUS_RPM;
    let p = variant(&d, "rpm.glb", |v, _| {
        rename_targets(v, |n| {
            let i = ARKIT.iter().position(|a| *a == n).unwrap();
            if i < 15 {
                rpm[i].to_string()
            } else {
                format!("extra{i}")
            }
        })
    });
    let keys = body_keys_of(
        &d,
        &p,
        &[],
        "15 of 52 targets are Oculus shapes, 15 animated",
    );
    // viseme_PP (target 1) reaches 1 at the bilabials; sil (target 0) is 1 at the start.
    assert!(keys.iter().any(|k| k[1] == 1.0));
    assert_eq!(keys[0][0], 1.0);
    // The other targets keep their default weight (0).
    assert!(keys.iter().all(|k| k[15..].iter().all(|&w| w == 0.0)));
    // --fit solves for the visemes too (here the shapes are ARKit ones under viseme names).
    let keys = body_keys_of(&d, &p, &["--fit"], "with 14 shapes");
    assert!(keys.iter().flatten().all(|w| (0.0..=1.0).contains(w)));
    assert!(
        keys.iter().all(|k| k[0] == 0.0),
        "sil is the rest shape: not fitted"
    );
}

/// The head under a scaled and rotated armature node, the body skinned to a joint whose
/// inverse bind matrix undoes it, and the tongue moved into the body's mesh as a second
/// primitive: the avatar stands where it stood, so the fit must give the same weights.
#[test]
fn skinned_and_multi_primitive_avatars_fit_the_same() {
    let d = scratch("retarget-skinned");
    let p = variant(&d, "skinned.glb", |v, bin| {
        // Body (mesh 0) gets the tongue's primitive (mesh 3); the tongue node leaves the scene.
        let tongue = v["meshes"][3]["primitives"][0].clone();
        v["meshes"][0]["primitives"]
            .as_array_mut()
            .unwrap()
            .push(tongue);
        let nodes: Vec<Value> = (0..10u64).filter(|&i| i != 3).map(|i| json!(i)).collect();
        // Armature: rotated 90° about y... and back by the joint's bind matrix.
        let q = [
            0.0f32,
            std::f32::consts::FRAC_1_SQRT_2,
            0.0,
            std::f32::consts::FRAC_1_SQRT_2,
        ];
        let arm = json!({"name": "Armature", "rotation": q, "scale": [0.5, 0.5, 0.5],
                         "translation": [0.1, -0.2, 0.3], "children": [11]});
        let joint = json!({"name": "Head", "translation": [0.0, 1.5, 0.0]});
        let world = glam::Mat4::from_scale_rotation_translation(
            glam::Vec3::splat(0.5),
            glam::Quat::from_array(q),
            glam::Vec3::new(0.1, -0.2, 0.3),
        ) * glam::Mat4::from_translation(glam::Vec3::new(0.0, 1.5, 0.0));
        let ibm = world.inverse().to_cols_array();
        while bin.len() & 3 != 0 {
            bin.push(0);
        }
        let ibm_at = bin.len();
        bin.extend(ibm.iter().flat_map(|f| f.to_le_bytes()));
        // JOINTS_0 = 0, WEIGHTS_0 = (1, 0, 0, 0) for the body's and the tongue's vertices.
        let count = |mesh: usize| {
            let a = &v["meshes"][mesh]["primitives"][0]["attributes"]["POSITION"];
            v["accessors"][a.as_u64().unwrap() as usize]["count"]
                .as_u64()
                .unwrap() as usize
        };
        let (body, tongue_n) = (count(0), count(3));
        let mut attach = |count: usize| -> (usize, usize) {
            let j_at = bin.len();
            bin.extend(std::iter::repeat_n(0u8, 4 * count));
            let w_at = bin.len();
            for _ in 0..count {
                bin.extend(1.0f32.to_le_bytes());
                bin.extend([0u8; 12]);
            }
            (j_at, w_at)
        };
        let (bj, bw) = attach(body);
        let (tj, tw) = attach(tongue_n);
        let views = v["bufferViews"].as_array_mut().unwrap();
        let nv = views.len();
        views.push(json!({"buffer": 0, "byteOffset": ibm_at, "byteLength": 64}));
        views.push(json!({"buffer": 0, "byteOffset": bj, "byteLength": 4 * body}));
        views.push(json!({"buffer": 0, "byteOffset": bw, "byteLength": 16 * body}));
        views.push(json!({"buffer": 0, "byteOffset": tj, "byteLength": 4 * tongue_n}));
        views.push(json!({"buffer": 0, "byteOffset": tw, "byteLength": 16 * tongue_n}));
        let acc = v["accessors"].as_array_mut().unwrap();
        let na = acc.len();
        acc.push(json!({"bufferView": nv, "componentType": 5126, "count": 1, "type": "MAT4"}));
        acc.push(
            json!({"bufferView": nv + 1, "componentType": 5121, "count": body, "type": "VEC4"}),
        );
        acc.push(
            json!({"bufferView": nv + 2, "componentType": 5126, "count": body, "type": "VEC4"}),
        );
        acc.push(
            json!({"bufferView": nv + 3, "componentType": 5121, "count": tongue_n, "type": "VEC4"}),
        );
        acc.push(
            json!({"bufferView": nv + 4, "componentType": 5126, "count": tongue_n, "type": "VEC4"}),
        );
        v["meshes"][0]["primitives"][0]["attributes"]["JOINTS_0"] = json!(na + 1);
        v["meshes"][0]["primitives"][0]["attributes"]["WEIGHTS_0"] = json!(na + 2);
        v["meshes"][0]["primitives"][1]["attributes"]["JOINTS_0"] = json!(na + 3);
        v["meshes"][0]["primitives"][1]["attributes"]["WEIGHTS_0"] = json!(na + 4);
        v["skins"] = json!([{"joints": [11], "inverseBindMatrices": na, "skeleton": 10}]);
        v["nodes"][0]["skin"] = json!(0);
        // A skinned mesh's own node transform is ignored by glTF: make it absurd.
        v["nodes"][0]["translation"] = json!([5.0, 5.0, 5.0]);
        let ns = v["nodes"].as_array_mut().unwrap();
        ns.push(arm);
        ns.push(joint);
        let mut scene = nodes;
        scene.push(json!(10));
        v["scenes"][0]["nodes"] = json!(scene);
    });
    let worst = fit_difference(&d, &p);
    assert!(worst < 2e-3, "the skinned avatar's fit differs by {worst}");
}

/// The body stored as gltfpack stores meshes (`KHR_mesh_quantization`): every morph target of
/// the body a dense, 8-byte-strided accessor of normalized 16-bit integers, the positions
/// divided by the scale the node then applies. The avatar is the same, so the fit must be.
#[test]
fn quantized_avatars_read_the_same() {
    let d = scratch("retarget-quantized");
    let src = std::fs::read(makehuman()).unwrap();
    let (doc, buffers, _) = gltf::import_slice(&src).unwrap();
    let body = doc.meshes().next().unwrap().primitives().next().unwrap();
    let reader = body.reader(|b| Some(&buffers[b.index()]));
    let positions: Vec<[f32; 3]> = reader.read_positions().unwrap().collect();
    let targets: Vec<Vec<[f32; 3]>> = reader
        .read_morph_targets()
        .map(|(p, _, _)| p.map_or(vec![[0.0; 3]; positions.len()], |p| p.collect()))
        .collect();
    let scale = targets
        .iter()
        .flatten()
        .flatten()
        .fold(0.0f32, |m, x| m.max(x.abs()))
        * 1.01;
    let p = variant(&d, "quantized.glb", |v, bin| {
        let mut view = |bin: &mut Vec<u8>, bytes: Vec<u8>, stride: Option<usize>| -> usize {
            while bin.len() & 3 != 0 {
                bin.push(0);
            }
            let at = bin.len();
            bin.extend(bytes.iter());
            let views = v["bufferViews"].as_array_mut().unwrap();
            let mut x = json!({"buffer": 0, "byteOffset": at, "byteLength": bytes.len()});
            if let Some(st) = stride {
                x["byteStride"] = json!(st);
                x["target"] = json!(34962);
            }
            views.push(x);
            views.len() - 1
        };
        let pos: Vec<u8> = positions
            .iter()
            .flatten()
            .flat_map(|c| (c / scale).to_le_bytes())
            .collect();
        let pv = view(bin, pos, None);
        let (lo, hi) = positions
            .iter()
            .fold(([f32::MAX; 3], [f32::MIN; 3]), |(lo, hi), p| {
                (
                    std::array::from_fn(|k| lo[k].min(p[k] / scale)),
                    std::array::from_fn(|k| hi[k].max(p[k] / scale)),
                )
            });
        let mut accessors = vec![json!({"bufferView": pv, "componentType": 5126,
            "count": positions.len(), "type": "VEC3", "min": lo, "max": hi})];
        for t in &targets {
            let c: Vec<[i16; 3]> = t
                .iter()
                .map(|d| d.map(|x| ((x / scale) * 32767.0).round() as i16))
                .collect();
            let lo: [i16; 3] = std::array::from_fn(|k| c.iter().map(|c| c[k]).min().unwrap());
            let hi: [i16; 3] = std::array::from_fn(|k| c.iter().map(|c| c[k]).max().unwrap());
            let q: Vec<u8> = c
                .iter()
                .flat_map(|c| [c[0], c[1], c[2], 0].into_iter().flat_map(i16::to_le_bytes))
                .collect();
            let tv = view(bin, q, Some(8));
            accessors.push(
                json!({"bufferView": tv, "componentType": 5122, "normalized": true,
                "count": positions.len(), "type": "VEC3", "min": lo, "max": hi}),
            );
        }
        let acc = v["accessors"].as_array_mut().unwrap();
        let first = acc.len();
        acc.extend(accessors);
        let prim = &mut v["meshes"][0]["primitives"][0];
        prim["attributes"]["POSITION"] = json!(first);
        prim.as_object_mut().unwrap()["attributes"]
            .as_object_mut()
            .unwrap()
            .remove("NORMAL");
        for (k, t) in prim["targets"]
            .as_array_mut()
            .unwrap()
            .iter_mut()
            .enumerate()
        {
            t["POSITION"] = json!(first + 1 + k);
        }
        v["nodes"][0]["scale"] = json!([scale, scale, scale]);
        v["extensionsUsed"] = json!(["KHR_mesh_quantization"]);
        v["extensionsRequired"] = json!(["KHR_mesh_quantization"]);
    });
    let worst = fit_difference(&d, &p);
    // 16-bit deltas are within 1/65534 of the largest delta: the weights move a little.
    assert!(
        worst < 0.02,
        "the quantized avatar's fit differs by {worst}"
    );
}

/// Fits the vendored head and `variant` (in subdirectories of `dir`), validates both outputs,
/// and returns the largest difference between their keyed body weights.
fn fit_difference(dir: &Path, variant: &Path) -> f32 {
    let mut keys = Vec::new();
    for (name, avatar) in [("plain", makehuman()), ("variant", variant.to_path_buf())] {
        let sub = dir.join(name);
        std::fs::create_dir_all(&sub).unwrap();
        let (o, out) = retarget(&sub, &avatar, &["--fit"]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        validate(&out);
        keys.push(body_keys(&std::fs::read(&out).unwrap()));
    }
    keys[0]
        .iter()
        .flatten()
        .zip(keys[1].iter().flatten())
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f32::max)
}

const VALIDATOR_CHECK: &str = "the Khronos glTF validator on a retargeted avatar";

/// Runs the Khronos validator on a file: no errors (a visible skip without the validator).
fn validate(path: &Path) {
    match khronos_validator(path) {
        Ok(v) => assert_eq!(v.errors, 0, "{}: {}", path.display(), v.output),
        Err(missing) => visema_testkit::skip(VALIDATOR_CHECK, &missing),
    }
}

#[test]
fn the_khronos_validator_accepts_the_outputs() {
    let d = scratch("retarget-validator");
    for extra in [&[][..], &["--fit"]] {
        let (o, out) = retarget(&d, &makehuman(), extra);
        assert!(o.status.success(), "{extra:?}: {}", stderr(&o));
        let v = require!(VALIDATOR_CHECK, khronos_validator(&out));
        assert_eq!(v.errors, 0, "{extra:?}: {}", v.output);
    }
}

#[test]
fn blender_imports_the_shape_keys_and_their_action() {
    let d = scratch("retarget-blender");
    let (o, out) = retarget(&d, &makehuman(), &[]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Inside the first /a/ of "maçã" (2.04 s): the jaw is open.
    let t = 2.04;
    let script = visema_testkit::root().join("player/play/tools/blender_shapes.py");
    let report = require!(
        "Blender's import of the retargeted avatar",
        blender_report(
            &script,
            [out.as_os_str(), format!("{t}").as_ref(), "body".as_ref()]
        )
    );
    let r: Value = serde_json::from_str(&report).unwrap();
    let body = &r["objects"]["body"];
    let keys: Vec<&str> = body["shape_keys"]
        .as_array()
        .unwrap()
        .iter()
        .map(|k| k.as_str().unwrap())
        .collect();
    assert_eq!(keys.len(), 53, "Basis + the 52 ARKit shapes");
    assert_eq!(&keys[1..], &ARKIT[..]);
    let action = &body["action"];
    assert_eq!(action["fcurves"], 52);
    let fps = r["fps"].as_f64().unwrap();
    let end = action["frame_range"][1].as_f64().unwrap();
    let bytes = std::fs::read(&out).unwrap();
    let last = *animation(&bytes)["body"].0.last().unwrap() as f64;
    assert!(
        (end - last * fps).abs() < 0.01,
        "{action} (last key {last} s)"
    );
    // Blender's evaluation of the body against ours (same vertex order: no seams to split).
    let got = blender_points(&r);
    let a = Avatar::read(&makehuman()).unwrap();
    let prims = a.primitives(true).unwrap();
    let (times, kk) = &animation(&bytes)["body"];
    let w = at(times, kk, t);
    let body = &prims[0];
    assert_eq!(got.len(), body.positions.len());
    let mut worst = 0.0f32;
    let mut moved = 0.0f32;
    for (v, g) in got.iter().enumerate() {
        let mut p = body.positions[v];
        for (ti, d) in body.deltas.iter().enumerate() {
            for k in 0..3 {
                p[k] += w[ti] * d[v][k];
            }
        }
        let e = (0..3).map(|k| (p[k] - g[k]).powi(2)).sum::<f32>().sqrt();
        let m = (0..3)
            .map(|k| (p[k] - body.positions[v][k]).powi(2))
            .sum::<f32>()
            .sqrt();
        worst = worst.max(e);
        moved = moved.max(m);
    }
    assert!(
        worst < 1e-5,
        "Blender's body differs from the morph by {worst} m"
    );
    assert!(
        moved > 3e-3,
        "the jaw should be open at {t} s (moved {moved} m)"
    );
}

// ---- bad input: one line naming the file and the cause, non-zero exit, no output ----

fn refused(dir: &Path, avatar: &Path, phones: &Path, audio: &Path, expect: &str) {
    let out = dir.join("out.glb");
    let o = run(
        dir,
        &[
            "retarget",
            s(avatar),
            s(phones),
            "--audio",
            s(audio),
            "-o",
            s(&out),
        ],
    );
    let err = stderr(&o);
    assert!(!o.status.success(), "{}: accepted", avatar.display());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(expect), "{err}");
    assert!(!out.exists(), "an output was written");
    let left: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().contains(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
}

#[test]
fn bad_avatars_and_mismatched_audio_are_refused() {
    let d = scratch("retarget-bad");
    let (tg, wav) = (utterance("TextGrid"), utterance("wav"));
    // No face shapes at all.
    let none = variant(&d, "noshapes.glb", |v, _| {
        for m in v["meshes"].as_array_mut().unwrap() {
            m.as_object_mut().unwrap().remove("extras");
            m.as_object_mut().unwrap().remove("weights");
            for p in m["primitives"].as_array_mut().unwrap() {
                p.as_object_mut().unwrap().remove("targets");
            }
        }
    });
    refused(&d, &none, &tg, &wav, "has no morph targets");
    // Shapes with names we cannot map.
    let keys = variant(&d, "keys.glb", |v, _| {
        let mut k = 0;
        for m in v["meshes"].as_array_mut().unwrap() {
            if let Some(names) = m["extras"]["targetNames"].as_array_mut() {
                for n in names {
                    k += 1;
                    *n = json!(format!("Key {k}"));
                }
            }
        }
    });
    refused(&d, &keys, &tg, &wav, "is an ARKit or Oculus face shape");
    // Shapes without names.
    let unnamed = variant(&d, "unnamed.glb", |v, _| {
        for m in v["meshes"].as_array_mut().unwrap() {
            m.as_object_mut().unwrap().remove("extras");
        }
    });
    refused(&d, &unnamed, &tg, &wav, "have no names");
    // Not a GLB: a PNG, a JSON glTF under a .glb name, and a cut-off file.
    let png = d.join("picture.glb");
    std::fs::copy(visema_testkit::asset("head/reference.png"), &png).unwrap();
    refused(&d, &png, &tg, &wav, "not a binary glTF file");
    let text = d.join("text.glb");
    std::fs::write(&text, br#"{"asset":{"version":"2.0"}}"#).unwrap();
    refused(&d, &text, &tg, &wav, "convert it to .glb first");
    let junk = d.join("junk.glb");
    std::fs::write(&junk, b"glTF\x02\x00\x00\x00garbage").unwrap();
    refused(&d, &junk, &tg, &wav, "truncated");
    let cut = d.join("cut.glb");
    let head = std::fs::read(makehuman()).unwrap();
    std::fs::write(&cut, &head[..head.len() / 2]).unwrap();
    refused(&d, &cut, &tg, &wav, "truncated");
    // A transcript longer than the audio.
    refused(
        &d,
        &makehuman(),
        &tg,
        &short_utterance("wav"),
        "after the end of the audio",
    );
}

#[test]
fn hostile_glb_bytes_never_panic() {
    // Every prefix and a sweep of byte flips of the JSON chunk: errors, never panics.
    let head = std::fs::read(makehuman()).unwrap();
    let (j, _) = split_glb(&head).unwrap();
    let json_len = j.len();
    let mut seed = 0x2545_f491_u32;
    for k in 0..200 {
        let mut b = head.clone();
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        let at = 20 + (seed as usize % json_len);
        b[at] = b[at].wrapping_add(1 + (k % 7) as u8);
        if let Ok(a) = Avatar::from_glb(&b, "flipped.glb", None) {
            let _ = Mapping::find(&a, None);
            let _ = a.primitives(true);
        }
    }
    for cut in (0..head.len()).step_by(head.len() / 97 + 1) {
        let _ = Avatar::from_glb(&head[..cut], "cut.glb", None);
    }
}
