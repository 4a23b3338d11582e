//! An independent evaluator of exported .glb files, shared by the unit and integration tests:
//! read back with the `gltf` crate, morph then skin every vertex at a keyframe as a glTF viewer
//! does.

use glam::{Mat4, Quat, Vec3};

/// Positions (mesh frame) of every vertex at keyframe `k`, per primitive in file order.
pub fn evaluate(bytes: &[u8], k: usize) -> Vec<[f32; 3]> {
    let (doc, buffers, _) = ::gltf::import_slice(bytes).unwrap();
    let anim = doc.animations().next().unwrap();
    let mut jaw_t = Vec3::ZERO;
    let mut jaw_r = Quat::IDENTITY;
    let mut weights = Vec::new();
    for ch in anim.channels() {
        let r = ch.reader(|b| Some(&buffers[b.index()]));
        match r.read_outputs().unwrap() {
            ::gltf::animation::util::ReadOutputs::Translations(mut t) => {
                jaw_t = Vec3::from_array(t.nth(k).unwrap())
            }
            ::gltf::animation::util::ReadOutputs::Rotations(q) => {
                jaw_r = Quat::from_array(q.into_f32().nth(k).unwrap())
            }
            ::gltf::animation::util::ReadOutputs::MorphTargetWeights(w) => {
                let all: Vec<f32> = w.into_f32().collect();
                let n = doc
                    .meshes()
                    .next()
                    .unwrap()
                    .primitives()
                    .next()
                    .unwrap()
                    .morph_targets()
                    .len();
                weights = all[k * n..k * n + n].to_vec();
            }
            _ => panic!("unexpected channel"),
        }
    }
    let skin = doc.skins().next().unwrap();
    let ibm: Vec<Mat4> = skin
        .reader(|b| Some(&buffers[b.index()]))
        .read_inverse_bind_matrices()
        .unwrap()
        .map(|m| Mat4::from_cols_array_2d(&m))
        .collect();
    let joint_global = [
        Mat4::IDENTITY,
        Mat4::from_rotation_translation(jaw_r, jaw_t),
    ];
    let joint_m = [joint_global[0] * ibm[0], joint_global[1] * ibm[1]];
    let mut out = Vec::new();
    for prim in doc.meshes().next().unwrap().primitives() {
        let r = prim.reader(|b| Some(&buffers[b.index()]));
        let mut pos: Vec<Vec3> = r.read_positions().unwrap().map(Vec3::from_array).collect();
        for (t, (p, _, _)) in r.read_morph_targets().enumerate() {
            for (v, d) in pos.iter_mut().zip(p.unwrap()) {
                *v += Vec3::from_array(d) * weights[t];
            }
        }
        let joints: Vec<[u16; 4]> = r.read_joints(0).unwrap().into_u16().collect();
        let w: Vec<[f32; 4]> = r.read_weights(0).unwrap().into_f32().collect();
        for i in 0..pos.len() {
            let mut m = Mat4::ZERO;
            for j in 0..4 {
                m += joint_m[joints[i][j] as usize] * w[i][j];
            }
            out.push(m.transform_point3(pos[i]).to_array());
        }
    }
    out
}

/// Largest distance between two position lists.
pub fn max_distance(a: &[[f32; 3]], b: &[[f32; 3]]) -> f32 {
    assert_eq!(a.len(), b.len());
    a.iter()
        .zip(b)
        .map(|(p, q)| (Vec3::from_array(*p) - Vec3::from_array(*q)).length())
        .fold(0.0, f32::max)
}
