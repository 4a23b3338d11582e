//! `Player::deform` evaluates the contract's formula (ARCHITECTURE.md) for every kind of rig
//! vertex: lips only, jaw only (full and blended weights), lips and jaw, all factors zero;
//! for small and large jaw angles (the loop switches its normalisation at about 25°), jaw
//! translations without rotation, and the rest pose (bit for bit). The reference is a plain
//! f64 evaluation in the head frame, independent of the player's optimised loop.

mod common;

use common::Rng;
use visema_formats::pack::HeadPack;
use visema_player::{Player, Pose};

/// The synthetic head with every rig vertex's factors redrawn at random (the lip pair keeps
/// its own so the aperture stays controllable), extra vertices of every kind, and normals
/// up to 1 % off unit length (as quantised normals are).
fn mixed_head(rng: &mut Rng) -> HeadPack {
    let mut pack = common::head(1.0, 50.0);
    let pair = pack.rig.lip_pair;
    let weight = |rng: &mut Rng| match rng.below(4) {
        0 => 0.0,
        1 => 1.0,
        _ => rng.unit() as f32,
    };
    for v in pack.rig.vertices.iter_mut() {
        if pair.contains(&v.index) {
            continue;
        }
        v.upper = weight(rng);
        v.lower = weight(rng);
        v.corner = rng.unit() as f32;
        v.side = (rng.unit() * 2.0 - 1.0) as f32;
        v.jaw = weight(rng);
    }
    // Extra vertices around the mouth, of every kind, including all-zero factors.
    let frame = pack.frame;
    for k in 0..200 {
        let h = [
            (rng.unit() * 60.0 - 30.0) as f32,
            (rng.unit() * 20.0 - 10.0) as f32,
            (rng.unit() * 60.0 - 45.0) as f32,
        ];
        let index = pack.mesh.positions.len() as u32;
        pack.mesh.positions.push(frame.to_mesh(h));
        let nh = [rng.unit() as f32 - 0.5, 1.0, rng.unit() as f32 - 0.5];
        let len = (nh[0] * nh[0] + nh[1] * nh[1] + nh[2] * nh[2]).sqrt();
        let off = 1.0 + 0.01 * (rng.unit() as f32 * 2.0 - 1.0);
        let nm = frame.vector_to_mesh(nh.map(|c| c / len * off * frame.mm_per_unit));
        pack.mesh.normals.push(nm);
        let (upper, lower, jaw) = if k % 7 == 0 {
            (0.0, 0.0, 0.0)
        } else {
            (weight(rng), weight(rng), weight(rng))
        };
        pack.rig.vertices.push(visema_formats::pack::RigVertex {
            index,
            upper,
            lower,
            corner: rng.unit() as f32,
            side: (rng.unit() * 2.0 - 1.0) as f32,
            jaw,
        });
    }
    pack
}

type V = [f64; 3];

fn add(a: V, b: V) -> V {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
fn sub(a: V, b: V) -> V {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
fn scale(s: f64, a: V) -> V {
    a.map(|c| s * c)
}
fn lerp(a: V, b: V, t: f64) -> V {
    add(a, scale(t, sub(b, a)))
}
/// Rotation about +x by `a` radians (y toward z).
fn rot(a: f64, v: V) -> V {
    let (s, c) = a.sin_cos();
    [v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]]
}
fn f64s(v: [f32; 3]) -> V {
    v.map(f64::from)
}

/// The contract's formula for every rig vertex, in f64: (positions, normals) in the mesh
/// frame. Vertices outside the rig keep their rest values.
fn reference(pack: &HeadPack, pose: &Pose) -> (Vec<V>, Vec<V>) {
    let f = &pack.frame;
    let r = f.rotation.map(|row| row.map(f64::from)); // mesh → head, row-major
    let to_head_v = |v: V| [0, 1, 2].map(|i| (0..3).map(|j| r[i][j] * v[j]).sum::<f64>());
    let to_mesh_v = |v: V| [0, 1, 2].map(|j| (0..3).map(|i| r[i][j] * v[i]).sum::<f64>());
    let mm = f64::from(f.mm_per_unit);
    let origin = f64s(f.origin);
    let mut pos: Vec<V> = pack.mesh.positions.iter().map(|&p| f64s(p)).collect();
    let mut nrm: Vec<V> = pack.mesh.normals.iter().map(|&n| f64s(n)).collect();
    let a = -f64::from(pose.jaw_deg).to_radians();
    let c = f64s(pack.rig.tmj);
    let t = [0.0, f64::from(pose.jaw_ty_mm), f64::from(pose.jaw_tz_mm)];
    let (up, lo, corner) = (f64s(pose.upper), f64s(pose.lower), f64s(pose.corner));
    for v in &pack.rig.vertices {
        let i = v.index as usize;
        let x = scale(mm, to_head_v(sub(pos[i], origin)));
        let k = [f64::from(v.side) * corner[0], corner[1], corner[2]];
        let cb = f64::from(v.corner);
        let d = add(
            scale(f64::from(v.upper), lerp(up, k, cb)),
            scale(f64::from(v.lower), lerp(lo, k, cb)),
        );
        let p = add(x, d);
        let jaw = add(add(c, t), rot(a, sub(p, c)));
        let w = f64::from(v.jaw);
        let out = add(scale(1.0 - w, p), scale(w, jaw));
        pos[i] = add(origin, scale(1.0 / mm, to_mesh_v(out)));
        if w != 0.0 && a != 0.0 {
            let n = to_head_v(nrm[i]);
            let m = add(n, scale(w, sub(rot(a, n), n)));
            let len = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
            nrm[i] = to_mesh_v(scale(1.0 / len, m));
        } else if w != 0.0 {
            // No rotation: normalize(n).
            let n = nrm[i];
            let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
            if !(pose.jaw_ty_mm == 0.0 && pose.jaw_tz_mm == 0.0) {
                nrm[i] = scale(1.0 / len, n);
            }
        }
    }
    (pos, nrm)
}

/// Largest position error in units of the f32 spacing at that coordinate, and largest normal
/// component error.
fn errors(pack: &HeadPack, player: &Player, pose: &Pose) -> (f64, f64) {
    let (rp, rn) = reference(pack, pose);
    let (mut pos, mut nrm) = (
        player.rest_positions().to_vec(),
        player.rest_normals().to_vec(),
    );
    player.deform(pose, &mut pos, &mut nrm).unwrap();
    let mut ulps = 0.0f64;
    let mut nerr = 0.0f64;
    for i in 0..pos.len() {
        for k in 0..3 {
            let got = f64::from(pos[i][k]);
            let spacing = f64::from(f32::EPSILON) * rp[i][k].abs().max(0.1);
            ulps = ulps.max((got - rp[i][k]).abs() / spacing);
            nerr = nerr.max((f64::from(nrm[i][k]) - rn[i][k]).abs());
        }
    }
    (ulps, nerr)
}

fn random_pose(rng: &mut Rng, max_jaw_deg: f64) -> Pose {
    let mut r = |s: f64| ((rng.unit() * 2.0 - 1.0) * s) as f32;
    let mut p = Pose::REST;
    p.jaw_deg = r(max_jaw_deg).abs();
    p.jaw_ty_mm = r(2.0);
    p.jaw_tz_mm = r(2.0);
    p.upper = [r(3.0), r(3.0), r(4.0)];
    p.lower = [r(3.0), r(3.0), r(4.0)];
    p.corner = [r(4.0), r(3.0), r(3.0)];
    p
}

#[test]
fn every_kind_of_rig_vertex_follows_the_formula() {
    let mut rng = Rng(0x5eed_1234);
    for _head in 0..4 {
        let pack = mixed_head(&mut rng);
        let player = Player::new(&pack, common::pt()).unwrap();
        let mut poses: Vec<Pose> = Vec::new();
        for _ in 0..20 {
            poses.push(random_pose(&mut rng, 20.0)); // polynomial normalisation
            poses.push(random_pose(&mut rng, 80.0)); // square-root normalisation
        }
        let mut lips_only = random_pose(&mut rng, 0.0);
        (lips_only.jaw_deg, lips_only.jaw_ty_mm, lips_only.jaw_tz_mm) = (0.0, 0.0, 0.0);
        poses.push(lips_only);
        let mut translate = Pose::REST;
        (translate.jaw_ty_mm, translate.jaw_tz_mm) = (1.5, -2.0);
        poses.push(translate);
        let mut jaw_only = Pose::REST;
        jaw_only.jaw_deg = 12.0;
        poses.push(jaw_only);
        for name in ["a", "i", "u", "p", "f"] {
            if let Ok(p) = player.pose_for_viseme(name) {
                poses.push(p);
            }
        }
        for pose in &poses {
            let (ulps, nerr) = errors(&pack, &player, pose);
            // f32 rounding of a few operations on coordinates of this size.
            assert!(ulps <= 8.0, "position off by {ulps} f32 ulps for {pose:?}");
            assert!(nerr <= 2.0e-6, "normal off by {nerr} for {pose:?}");
        }
    }
}

#[test]
fn rest_pose_writes_the_rest_buffers_bit_for_bit_for_every_kind() {
    let mut rng = Rng(77);
    let pack = mixed_head(&mut rng);
    let player = Player::new(&pack, common::pt()).unwrap();
    let (mut pos, mut nrm) = (
        vec![[9.0f32; 3]; pack.mesh.positions.len()],
        vec![[9.0f32; 3]; pack.mesh.positions.len()],
    );
    player.deform(&Pose::REST, &mut pos, &mut nrm).unwrap();
    for v in &pack.rig.vertices {
        let i = v.index as usize;
        assert_eq!(
            pos[i].map(f32::to_bits),
            pack.mesh.positions[i].map(f32::to_bits)
        );
        assert_eq!(
            nrm[i].map(f32::to_bits),
            pack.mesh.normals[i].map(f32::to_bits)
        );
    }
}

#[test]
fn a_frame_after_any_other_frame_is_the_same_bits() {
    let mut rng = Rng(99);
    let pack = mixed_head(&mut rng);
    let player = Player::new(&pack, common::pt()).unwrap();
    let a = random_pose(&mut rng, 20.0);
    let b = random_pose(&mut rng, 80.0);
    let fresh = |pose: &Pose| {
        let (mut p, mut n) = (
            player.rest_positions().to_vec(),
            player.rest_normals().to_vec(),
        );
        player.deform(pose, &mut p, &mut n).unwrap();
        (p, n)
    };
    let (pa, na) = fresh(&a);
    let (mut p, mut n) = fresh(&b);
    player.deform(&a, &mut p, &mut n).unwrap();
    assert_eq!(p, pa);
    assert_eq!(n, na);
}
