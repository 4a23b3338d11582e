//! A proposed layout for the player's per-frame loop, measured next to the real player so the
//! runtime's engineers can see what it would gain (it is not a baseline and not in the JSON).
//!
//! Same formula as `visema_player::deform` (ARCHITECTURE.md), evaluated with everything per
//! frame in the mesh frame, and three changes:
//!
//! 1. **Precomputed coefficients**: `d = a_up·up + a_lo·lo + a_k·K_yz + a_ks·K_x` with
//!    `a_up = fu(1-c)`, `a_lo = fl(1-c)`, `a_k = (fu+fl)c`, `a_ks = a_k·s` (the corner blend
//!    and the side folded in at load time), so the lip part is 4 multiply-adds of vectors.
//! 2. **Two groups, no per-vertex branches**: vertices with jaw weight 0 only get the lip
//!    displacement and keep their rest normals (which are already in the caller's buffers, as
//!    for any vertex outside the rig); the jaw group always takes the jaw and the normal path.
//! 3. **One reciprocal square root, no branch** for the normal: `n' = (n + w B n) / |…|`; the
//!    length is never near 0 (a blend of a unit vector and its rotation by less than 90°).
//!    `1 / sqrt` is exact IEEE arithmetic, so the result stays deterministic everywhere.
//! 4. For jaw angles under about 20°, `1/sqrt` of the squared length (always within 0.05 of
//!    1) by its Taylor polynomial, exact to f32 rounding: no `sqrt`, no division.
//! 5. **Structure of arrays** for the jaw group (nearly every rig vertex on the reference
//!    head), computed 64 lanes at a time into stack buffers (vectorised: `sqrtps`, `divps`)
//!    and then scattered to the mesh indices.

use glam::{Mat3, Vec3};
use visema_formats::pack::HeadPack;
use visema_player::Pose;
use visema_player::pose::JawTransform;

/// One vertex of the lip-only group: index, rest position (mesh frame), coefficients.
#[derive(Clone, Copy, Debug)]
struct Lip {
    index: u32,
    rest: [f32; 3],
    a: [f32; 4],
}

/// The jaw group, structure of arrays (one entry per vertex in each), so that the arithmetic
/// runs over contiguous lanes and the compiler vectorises it; results are scattered to the
/// mesh indices afterwards.
#[derive(Clone, Debug, Default)]
struct JawSoa {
    index: Vec<u32>,
    rest: [Vec<f32>; 3],
    a: [Vec<f32>; 4],
    w: Vec<f32>,
    normal: [Vec<f32>; 3],
}

/// Lanes computed before each scatter (stack buffers, no allocation).
const CHUNK: usize = 64;

/// The proposed rig (see the module docs).
pub struct ProposedRig {
    lip: Vec<Lip>,
    jaw: JawSoa,
    to_mesh: Mat3,
    inv_scale: f32,
    center_head: Vec3,
    center_mesh: Vec3,
}

impl ProposedRig {
    /// Builds the groups from a decoded pack (indices are trusted to be in range: the pack
    /// reader and the player validate them; out-of-range ones are skipped here).
    pub fn new(pack: &HeadPack) -> ProposedRig {
        let f = &pack.frame;
        let to_head = Mat3::from_cols_array_2d(&f.rotation).transpose();
        let n = pack.mesh.positions.len();
        let mut lip = Vec::new();
        let mut jaw = JawSoa::default();
        for v in pack.rig.vertices.iter().filter(|v| (v.index as usize) < n) {
            let i = v.index as usize;
            let s = v.upper + v.lower;
            let a = [
                v.upper * (1.0 - v.corner),
                v.lower * (1.0 - v.corner),
                s * v.corner,
                s * v.corner * v.side,
            ];
            let rest = pack.mesh.positions[i];
            if v.jaw == 0.0 {
                lip.push(Lip {
                    index: v.index,
                    rest,
                    a,
                });
            } else {
                let nrm = pack.mesh.normals[i];
                jaw.index.push(v.index);
                for k in 0..3 {
                    jaw.rest[k].push(rest[k]);
                    jaw.normal[k].push(nrm[k]);
                }
                for (k, c) in a.iter().enumerate() {
                    jaw.a[k].push(*c);
                }
                jaw.w.push(v.jaw);
            }
        }
        let center_head = Vec3::from(pack.rig.tmj);
        ProposedRig {
            lip,
            jaw,
            to_mesh: to_head.transpose(),
            inv_scale: 1.0 / f.mm_per_unit,
            center_head,
            center_mesh: Vec3::from(f.to_mesh(pack.rig.tmj)),
        }
    }

    /// Vertices in the lip-only and in the jaw group.
    pub fn groups(&self) -> (usize, usize) {
        (self.lip.len(), self.jaw.index.len())
    }

    /// Writes the frame for `pose` (mesh frame). Buffers must be initialised from the rest
    /// mesh, as the player requires; vertices beyond the buffers are skipped.
    pub fn deform(&self, pose: &Pose, positions: &mut [[f32; 3]], normals: &mut [[f32; 3]]) {
        let m = |v: Vec3| self.to_mesh * v * self.inv_scale;
        let up = m(Vec3::from(pose.upper));
        let lo = m(Vec3::from(pose.lower));
        let kx = m(Vec3::new(pose.corner[0], 0.0, 0.0));
        let kyz = m(Vec3::new(0.0, pose.corner[1], pose.corner[2]));
        let jaw = JawTransform::new(pose, self.center_head);
        let rj = Mat3::from_cols(
            Vec3::X,
            Vec3::new(0.0, jaw.cos, jaw.sin),
            Vec3::new(0.0, -jaw.sin, jaw.cos),
        );
        let b = self.to_mesh * (rj - Mat3::IDENTITY) * self.to_mesh.transpose();
        let t = m(jaw.t);
        // |n + w B n|² - 1 is at most the pack's normal tolerance (0.02, SPEC §8) plus
        // w(1-w)·2(1 - cos θ) ≤ (1 - cos θ)/2. When that is under 0.05 (jaw under about 20°),
        // 1/sqrt(1 + e) is its Taylor polynomial to e⁴, whose error (63/256 |e|⁵ < 8e-8) is
        // below f32 rounding: plain multiply-adds, no sqrt or division, same bits everywhere.
        let polynomial = 0.02 + 0.5 * (1.0 - jaw.cos) <= 0.05;
        let disp = |a: &[f32; 4]| a[0] * up + a[1] * lo + a[2] * kyz + a[3] * kx;
        for v in &self.lip {
            if let Some(p) = positions.get_mut(v.index as usize) {
                *p = (Vec3::from(v.rest) + disp(&v.a)).to_array();
            }
        }
        let j = &self.jaw;
        let (c, bm) = (self.center_mesh, b.to_cols_array());
        let n = j.index.len();
        let mut start = 0;
        while start < n {
            let end = (start + CHUNK).min(n);
            let len = end - start;
            let mut out = [[0.0f32; CHUNK]; 6];
            {
                let len = len.min(CHUNK);
                // Every slice re-cut to `len`, so the lane loop has no bounds checks and is
                // vectorised by the compiler.
                fn cut(v: &[f32], start: usize, len: usize) -> &[f32] {
                    &v[start..start + len]
                }
                let (r0, r1, r2) = (
                    cut(&j.rest[0], start, len),
                    cut(&j.rest[1], start, len),
                    cut(&j.rest[2], start, len),
                );
                let (n0s, n1s, n2s) = (
                    cut(&j.normal[0], start, len),
                    cut(&j.normal[1], start, len),
                    cut(&j.normal[2], start, len),
                );
                let (a0s, a1s, a2s, a3s) = (
                    cut(&j.a[0], start, len),
                    cut(&j.a[1], start, len),
                    cut(&j.a[2], start, len),
                    cut(&j.a[3], start, len),
                );
                let ws = cut(&j.w, start, len);
                let [o0, o1, o2, o3, o4, o5] = &mut out;
                let (o0, o1, o2) = (&mut o0[..len], &mut o1[..len], &mut o2[..len]);
                let (o3, o4, o5) = (&mut o3[..len], &mut o4[..len], &mut o5[..len]);
                for l in 0..len {
                    let (a0, a1, a2, a3) = (a0s[l], a1s[l], a2s[l], a3s[l]);
                    let dx = a0 * up.x + a1 * lo.x + a2 * kyz.x + a3 * kx.x;
                    let dy = a0 * up.y + a1 * lo.y + a2 * kyz.y + a3 * kx.y;
                    let dz = a0 * up.z + a1 * lo.z + a2 * kyz.z + a3 * kx.z;
                    let (qx, qy, qz) = (r0[l] + dx, r1[l] + dy, r2[l] + dz);
                    let (ux, uy, uz) = (qx - c.x, qy - c.y, qz - c.z);
                    let wl = ws[l];
                    o0[l] = qx + wl * (t.x + bm[0] * ux + bm[3] * uy + bm[6] * uz);
                    o1[l] = qy + wl * (t.y + bm[1] * ux + bm[4] * uy + bm[7] * uz);
                    o2[l] = qz + wl * (t.z + bm[2] * ux + bm[5] * uy + bm[8] * uz);
                    let (n0, n1, n2) = (n0s[l], n1s[l], n2s[l]);
                    let mx = n0 + wl * (bm[0] * n0 + bm[3] * n1 + bm[6] * n2);
                    let my = n1 + wl * (bm[1] * n0 + bm[4] * n1 + bm[7] * n2);
                    let mz = n2 + wl * (bm[2] * n0 + bm[5] * n1 + bm[8] * n2);
                    let len2 = mx * mx + my * my + mz * mz;
                    let inv = if polynomial {
                        let e = len2 - 1.0;
                        1.0 + e * (-0.5 + e * (0.375 + e * (-0.3125 + e * 0.2734375)))
                    } else {
                        1.0 / len2.sqrt()
                    };
                    o3[l] = mx * inv;
                    o4[l] = my * inv;
                    o5[l] = mz * inv;
                }
            }
            for (l, &i) in j.index[start..end].iter().enumerate() {
                let i = i as usize;
                if let Some(p) = positions.get_mut(i) {
                    *p = [out[0][l], out[1][l], out[2][l]];
                }
                if let Some(o) = normals.get_mut(i) {
                    *o = [out[3][l], out[4][l], out[5][l]];
                }
            }
            start = end;
        }
    }
}
