//! The player's deformation ([`visema_player::reference`], ARCHITECTURE.md) rewritten as what glTF can carry:
//! nine linear morph components for the lip offsets and one rigid jaw joint at the TMJ. (The
//! file stores each component as two targets, its positive and negative half: see
//! [`super::gltf`].)
//!
//! With a rig vertex's factors (upper `u`, lower `l`, corner blend `c`, side `s`) the lip offset
//! `d = u·lerp(upper, mirror(corner, s), c) + l·lerp(lower, mirror(corner, s), c)` is linear in
//! the nine numbers of the pose's `upper`, `lower` and `corner` vectors (head frame, mm):
//!
//! | target    | head frame offset per mm of the pose component |
//! |-----------|------------------------------------------------|
//! | upper_x/y/z | `u (1 - c)` along x / y / z                  |
//! | lower_x/y/z | `l (1 - c)` along x / y / z                  |
//! | corner_x    | `(u + l) c s` along x                        |
//! | corner_y/z  | `(u + l) c` along y / z                      |
//!
//! The jaw's motion `Jaw(p) = C + T + Rx(-jaw)(p - C)` (head frame) is, in the mesh frame, a
//! rotation by `-jaw` about the head's x axis expressed in mesh axes, through the TMJ, plus the
//! translation `T` in mesh units.

use glam::{Quat, Vec3};
use visema_formats::pack::{HeadFrame, HeadPack};
use visema_player::{Pose, reference};

/// Names of the nine morph components, in order (the file's `targetNames` add `+`/`-`).
pub const TARGET_NAMES: [&str; 9] = [
    "upper_x", "upper_y", "upper_z", "lower_x", "lower_y", "lower_z", "corner_x", "corner_y",
    "corner_z",
];

/// The nine morph weights of `pose` (mm): its `upper`, `lower` and `corner` in order (see
/// [`TARGET_NAMES`]).
pub fn weights(pose: &Pose) -> [f32; 9] {
    let (u, l, c) = (pose.upper, pose.lower, pose.corner);
    [u[0], u[1], u[2], l[0], l[1], l[2], c[0], c[1], c[2]]
}

/// The nine per-target head frame offsets (mm per mm of weight) of a vertex with the given
/// factors.
pub fn target_offsets(upper: f32, lower: f32, corner: f32, side: f32) -> [[f32; 3]; 9] {
    let a = upper * (1.0 - corner);
    let b = lower * (1.0 - corner);
    let k = (upper + lower) * corner;
    [
        [a, 0.0, 0.0],
        [0.0, a, 0.0],
        [0.0, 0.0, a],
        [b, 0.0, 0.0],
        [0.0, b, 0.0],
        [0.0, 0.0, b],
        [k * side, 0.0, 0.0],
        [0.0, k, 0.0],
        [0.0, 0.0, k],
    ]
}

/// The jaw as a rigid transform of the mesh frame: `p ↦ centre + translation + rotation (p - centre)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JawMotion {
    /// The TMJ in the mesh frame, mesh units.
    pub centre: Vec3,
    /// Rotation in mesh axes.
    pub rotation: Quat,
    /// Translation, mesh units.
    pub translation: Vec3,
}

impl JawMotion {
    /// The jaw motion of `pose` for a head with `frame` and TMJ `tmj_mm` (head frame).
    pub fn new(frame: &HeadFrame, tmj_mm: [f32; 3], pose: &Pose) -> JawMotion {
        let axis = Vec3::from_array(frame.rotation[0]).normalize_or(Vec3::X);
        JawMotion {
            centre: Vec3::from_array(frame.to_mesh(tmj_mm)),
            rotation: Quat::from_axis_angle(axis, -pose.jaw_deg.to_radians()),
            translation: Vec3::from_array(frame.vector_to_mesh([
                0.0,
                pose.jaw_ty_mm,
                pose.jaw_tz_mm,
            ])),
        }
    }

    /// Applies the motion to a mesh frame point.
    pub fn apply(&self, p: Vec3) -> Vec3 {
        self.centre + self.translation + self.rotation * (p - self.centre)
    }
}

/// The rest positions with every rig vertex deformed for `pose` by the player's reference
/// deformer ([`visema_player::reference`], the formula evaluated one vertex at a time); the
/// export is checked against it where the player's own loop is not used. Cost O(vertices),
/// allocates the output.
pub fn reference_deform(pack: &HeadPack, pose: &Pose) -> Vec<[f32; 3]> {
    let mut out = pack.mesh.positions.clone();
    let mut normals = pack.mesh.normals.clone();
    reference::deform(pack, pose, &mut out, &mut normals);
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testmesh;

    #[test]
    fn linear_targets_and_jaw_reproduce_the_formula() {
        let pack = testmesh::sphere_head(24);
        let pose = Pose {
            jaw_deg: 12.0,
            jaw_ty_mm: 1.5,
            jaw_tz_mm: -0.7,
            upper: [0.3, 2.0, 1.0],
            lower: [-0.2, 3.0, -1.5],
            corner: [-2.5, 1.0, 0.5],
            ..Pose::REST
        };
        let want = reference_deform(&pack, &pose);
        let jaw = JawMotion::new(&pack.frame, pack.rig.tmj, &pose);
        let w = weights(&pose);
        let mut worst = 0.0f32;
        for rv in &pack.rig.vertices {
            let i = rv.index as usize;
            let offs = target_offsets(rv.upper, rv.lower, rv.corner, rv.side);
            let mut d = Vec3::ZERO;
            for k in 0..9 {
                d += Vec3::from_array(pack.frame.vector_to_mesh(offs[k])) * w[k];
            }
            let p = Vec3::from_array(pack.mesh.positions[i]) + d;
            let got = (1.0 - rv.jaw) * p + rv.jaw * jaw.apply(p);
            worst = worst.max((got - Vec3::from_array(want[i])).length());
        }
        // Metres: well under a micrometre.
        assert!(worst < 1e-6, "{worst}");
        // And the jaw actually moved the chin down (head z) by millimetres.
        let chin = pack
            .rig
            .vertices
            .iter()
            .find(|v| v.jaw == 1.0 && v.index < 2000)
            .unwrap();
        let before = pack.frame.to_head(pack.mesh.positions[chin.index as usize]);
        let after = pack.frame.to_head(want[chin.index as usize]);
        assert!((after[1] - before[1]).abs() + (after[2] - before[2]).abs() > 1.0);
    }
}
