//! The MakeHuman CC0 head (`assets/heads/makehuman/`: the hm08 base mesh's head with its teeth,
//! tongue and eyes, in decimetres as an OBJ and in metres as a glb carrying the artist's 52
//! ARKit shapes): its landmarks against an anatomist's, the jaw against the artist's `jawOpen`,
//! and the [a] opening.

mod common;

use common::real::*;
use glam::Vec3;
use visema_bake::{BakeOptions, BakeOutput};
use visema_player::Pose;

fn asset(name: &str) -> std::path::PathBuf {
    visema_testkit::root()
        .join("assets/heads/makehuman")
        .join(name)
}

fn bake(name: &str) -> BakeOutput {
    visema_bake::bake_file(&asset(name), &BakeOptions::default()).expect("MakeHuman bakes")
}

/// `pose --jaw-deg A`, with A the angle of the artist's `jawOpen` (a rigid fit of the lower
/// teeth in the sagittal plane), matches that shape: the same direction (median cosine >= 0.9)
/// and length (median ratio 0.7-1.4) over the vertices the artist moves more than 1 mm, the
/// upper face still, the lower teeth within 2.5 mm of the artist's.
#[test]
fn the_jaw_opens_as_the_artists_jaw_open() {
    let out = bake("head.glb");
    let pack = decoded(&out);
    let f = &pack.frame;
    let target = morph_target(&asset("head.glb"), "jawOpen");
    // The file's parts in order, then the mouth cavity the bake cut out of the skin.
    let subs = &pack.mesh.submeshes[..target.len()];
    assert!(
        pack.mesh.submeshes[target.len()..]
            .iter()
            .all(|s| s.role == visema_formats::pack::Role::MouthCavity)
    );
    // Head frame, mm: rest and the artist's jawOpen, per mesh vertex.
    let n = pack.mesh.positions.len();
    let mut artist = vec![Vec3::ZERO; n];
    for (s, (name, d)) in subs.iter().zip(&target) {
        assert_eq!(&s.name, name);
        assert_eq!(s.vertex_count as usize, d.len());
        for (k, dv) in d.iter().enumerate() {
            let v = s.first_vertex as usize + k;
            let p = pack.mesh.positions[v];
            let q = [p[0] + dv[0], p[1] + dv[1], p[2] + dv[2]];
            artist[v] = Vec3::from(f.to_head(q)) - Vec3::from(f.to_head(p));
        }
    }
    let rest: Vec<Vec3> = pack
        .mesh
        .positions
        .iter()
        .map(|&p| Vec3::from(f.to_head(p)))
        .collect();
    let teeth = subs
        .iter()
        .find(|s| s.name == "helper-lower-teeth")
        .expect("lower teeth");
    let tv: Vec<usize> =
        (teeth.first_vertex as usize..(teeth.first_vertex + teeth.vertex_count) as usize).collect();
    // Rigid fit of the lower teeth in the sagittal (y, z) plane: the jaw's angle.
    let c0 = tv.iter().map(|&v| rest[v]).sum::<Vec3>() / tv.len() as f32;
    let c1 = tv.iter().map(|&v| rest[v] + artist[v]).sum::<Vec3>() / tv.len() as f32;
    let (mut dot, mut cross) = (0.0f32, 0.0f32);
    for &v in &tv {
        let a = rest[v] - c0;
        let b = rest[v] + artist[v] - c1;
        dot += a.y * b.y + a.z * b.z;
        cross += a.y * b.z - a.z * b.y;
    }
    // Opening turns the front of the jaw down: a negative angle about +x, jaw_deg > 0.
    let jaw_deg = -cross.atan2(dot).to_degrees();
    assert!(
        (10.0..40.0).contains(&jaw_deg),
        "the artist's jaw opens {jaw_deg} degrees"
    );
    let pose = Pose {
        jaw_deg,
        ..Pose::REST
    };
    let ours: Vec<Vec3> = posed(&pack, &pose)
        .iter()
        .zip(&rest)
        .map(|(&p, &r)| Vec3::from(f.to_head(p)) - r)
        .collect();
    let moved: Vec<usize> = (0..n).filter(|&v| artist[v].length() > 1.0).collect();
    let mut cos: Vec<f32> = moved
        .iter()
        .map(|&v| ours[v].dot(artist[v]) / (ours[v].length() * artist[v].length()).max(1e-9))
        .collect();
    let mut ratio: Vec<f32> = moved
        .iter()
        .map(|&v| ours[v].length() / artist[v].length())
        .collect();
    cos.sort_by(f32::total_cmp);
    ratio.sort_by(f32::total_cmp);
    let (cos_med, ratio_med) = (cos[cos.len() / 2], ratio[ratio.len() / 2]);
    let teeth_err = tv
        .iter()
        .map(|&v| ours[v].distance(artist[v]))
        .fold(0.0f32, f32::max);
    // The upper face: skin above the mouth corners' height that the artist leaves still.
    let p2z = pack.rig.p2[2] + 0.2 * pack.rig.mouth_width_mm;
    // (The file's vertices: the copies the bake adds after them have no artist's data.)
    let in_file: usize = target.iter().map(|(_, d)| d.len()).sum();
    let still: Vec<usize> = (0..in_file)
        .filter(|&v| rest[v].z > p2z && artist[v].length() < 0.1)
        .collect();
    let upper_max = still
        .iter()
        .map(|&v| ours[v].length())
        .fold(0.0f32, f32::max);
    eprintln!(
        "makehuman jawOpen: {jaw_deg:.1} deg; {} vertices moved; median cosine {cos_med:.3}, median length ratio {ratio_med:.2}; lower teeth within {teeth_err:.2} mm; upper face moves at most {upper_max:.2} mm",
        moved.len()
    );
    assert!(cos_med >= 0.9, "median cosine {cos_med}");
    assert!(
        (0.7..=1.4).contains(&ratio_med),
        "median length ratio {ratio_med}"
    );
    assert!(
        teeth_err <= 2.5,
        "lower teeth {teeth_err} mm from the artist's"
    );
    assert!(
        !still.is_empty() && upper_max < 0.5,
        "the upper face moves {upper_max} mm"
    );
}

/// [a] opens as an [a]: not a slit that closes long before the corners.
#[test]
fn the_viseme_a_opens_across_the_mouth() {
    assert_a_opens("makehuman", &bake("head.obj"));
}

/// The automatic landmarks lie within a few millimetres of where an anatomist puts them.
///
/// The anatomist's points (mesh frame, decimetres) were read off orthographic renders of
/// `head.obj` with a 10 mm grid (Blender, front and right views of the lips, the chin and the
/// ear): P1 and P3 the most anterior points of the upper and lower vermilion on the midline
/// (labrale superius and inferius of soft-tissue cephalometry), P2 the right commissure where
/// the lip lines meet, P4 the soft-tissue gnathion (the chin's contour halfway between the
/// pogonion, 636 mm up, and the menton), the TMJ the condyle 12 mm in front of the tragus (the
/// tragus at 58 mm forward, 705 mm up). The TMJ is found about 7 mm behind and below it: the
/// bake's tragus is the front of the concha, which on this ear stands out of the head more
/// than the tragus does.
#[test]
fn the_landmarks_are_where_an_anatomist_puts_them() {
    let anatomist = Anatomy {
        p1: [0.0, 6.678, 1.603],
        p2: [-0.259, 6.610, 1.400],
        p3: [0.0, 6.546, 1.559],
        p4: [0.0, 6.256, 1.468],
        tmj: Some([0.0, 7.05, 0.70]),
    };
    for name in ["head.obj", "head.glb"] {
        let out = bake(name);
        let scale = if name.ends_with("glb") { 0.1 } else { 1.0 };
        let a = Anatomy {
            p1: anatomist.p1.map(|c| c * scale),
            p2: anatomist.p2.map(|c| c * scale),
            p3: anatomist.p3.map(|c| c * scale),
            p4: anatomist.p4.map(|c| c * scale),
            tmj: anatomist.tmj.map(|t| t.map(|c| c * scale)),
        };
        assert_landmarks(name, &out, &a, [3.0, 3.5, 3.0, 7.0], 8.0);
        // Every landmark says how sure the bake is: the ears were found on both sides.
        let l = &out.report.landmarks;
        for lm in [&l.p1, &l.p2, &l.p3, &l.p4, &l.tmj] {
            assert_eq!(lm.confidence, "high", "{}", lm.method);
        }
        assert!(l.tmj.method.contains("both ears"), "{}", l.tmj.method);
    }
}

/// The teeth, tongue and eyes keep their roles; the lower teeth and the tongue ride the jaw.
#[test]
fn the_mouth_parts_ride_their_jaws() {
    let out = bake("head.obj");
    let f = common::factors(&out.pack);
    for sm in &out.pack.mesh.submeshes {
        let r = sm.first_vertex as usize..(sm.first_vertex + sm.vertex_count) as usize;
        let jaw = match sm.name.as_str() {
            "helper-lower-teeth" | "helper-tongue" => 1.0,
            "helper-upper-teeth" => 0.0,
            _ => continue,
        };
        assert!(r.clone().all(|i| f[i].2 == jaw), "{}", sm.name);
    }
}

/// The same head as many exporters write it: one object, its parts told apart only by
/// `usemtl` materials, all the teeth in one material. The parts come from the materials, the
/// one teeth part is split into its upper and lower arches by their connected components and
/// their place against the mouth line, and the bake finds the same mouth.
#[test]
fn one_object_with_materials_bakes_as_the_grouped_head() {
    let text = std::fs::read_to_string(asset("head.obj")).expect("head.obj");
    let material = |group: &str| match group {
        "body" => "Skin_Face",
        "helper-upper-teeth" | "helper-lower-teeth" => "Teeth",
        "helper-tongue" => "Mouth_Tongue",
        g if g.contains("eyelashes") => "Eyelashes",
        _ => "Eye_Wet",
    };
    let mut one = String::from("mtllib head.mtl\no Head\n");
    for line in text.lines() {
        if let Some(g) = line.strip_prefix("g ") {
            one.push_str(&format!("usemtl {}\n", material(g)));
        } else if !line.starts_with("o ") {
            one.push_str(line);
            one.push('\n');
        }
    }
    let src = visema_bake::load_mesh_bytes(
        one.as_bytes(),
        visema_bake::MeshFormat::Obj,
        "one-object.obj",
        None,
    )
    .expect("loads");
    let out = visema_bake::bake(&src, &BakeOptions::default()).expect("bakes");
    let parts: Vec<(&str, &str, &str)> = out
        .report
        .parts
        .iter()
        .map(|p| (p.name.as_str(), p.role.as_str(), p.role_source.as_str()))
        .collect();
    assert_eq!(parts[0], ("Head/Skin_Face", "skin", "default"));
    assert_eq!(parts[1].0, "Head/Teeth");
    assert_eq!(parts[1].2, "components");
    assert_eq!(out.report.parts[1].split_vertices, Some([68, 68]));
    assert_eq!(parts[2], ("Head/Mouth_Tongue", "tongue", "name"));
    // Then the eyes, and last the mouth cavity the bake cut out of the face's skin.
    let (cavity, eyes) = parts[3..].split_last().expect("parts");
    assert!(eyes.iter().all(|p| p.1 == "eyes"), "{parts:?}");
    assert_eq!(cavity.1, "mouth-cavity", "{parts:?}");
    // The upper arch stays, the lower arch rides the jaw: vertices in the order of head.obj.
    let f = common::factors(&out.pack);
    let teeth = &out.pack.mesh.submeshes[1];
    let t0 = teeth.first_vertex as usize;
    assert!((t0..t0 + 68).all(|i| f[i].2 == 0.0), "upper teeth move");
    assert!(
        (t0 + 68..t0 + 136).all(|i| f[i].2 == 1.0),
        "lower teeth stay"
    );
    // The same mouth as the grouped head.
    let grouped = bake("head.obj");
    assert_eq!(out.pack.rig.p1, grouped.pack.rig.p1);
    assert_eq!(out.pack.rig.p2, grouped.pack.rig.p2);
    assert_eq!(out.pack.rig.tmj, grouped.pack.rig.tmj);
}

/// The neck is cut cleanly: no face of the skin hangs from the rest of the cut by a single
/// edge (a face with two or more edges on the open boundary is a tooth of a jagged cut line,
/// which renders as a spike under the jaw; `makehuman_head` drops them).
#[test]
fn the_neck_cut_has_no_spikes() {
    let text = std::fs::read_to_string(asset("head.obj")).expect("head.obj");
    let mut group = "";
    let mut faces: Vec<Vec<u32>> = Vec::new();
    for line in text.lines() {
        if let Some(g) = line.strip_prefix("g ") {
            group = g.trim();
        } else if let Some(f) = line.strip_prefix("f ")
            && group == "body"
        {
            let ix = f.split_whitespace().map(|c| {
                c.split('/')
                    .next()
                    .and_then(|v| v.parse().ok())
                    .expect("face index")
            });
            faces.push(ix.collect());
        }
    }
    assert!(faces.len() > 4000, "the skin has {} faces", faces.len());
    let edges = |f: &[u32]| {
        (0..f.len())
            .map(|i| {
                (
                    f[i].min(f[(i + 1) % f.len()]),
                    f[i].max(f[(i + 1) % f.len()]),
                )
            })
            .collect::<Vec<_>>()
    };
    let mut uses = std::collections::HashMap::<(u32, u32), u32>::new();
    for f in &faces {
        for e in edges(f) {
            *uses.entry(e).or_default() += 1;
        }
    }
    let boundary = uses.values().filter(|&&n| n == 1).count();
    assert!(
        boundary > 20,
        "the neck cut has only {boundary} boundary edges"
    );
    let spikes: Vec<&Vec<u32>> = faces
        .iter()
        .filter(|f| edges(f).iter().filter(|e| uses[e] == 1).count() >= 2)
        .collect();
    assert!(
        spikes.is_empty(),
        "faces hanging from the neck cut: {spikes:?}"
    );
}
