//! Baseline `skin_morph`: what our own glTF export makes (`visema-play export`), evaluated on
//! the CPU as a careful glTF player would: sparse morph targets for the lips, then linear blend
//! skinning with the static root and the jaw joint, fused.
//!
//! * **The file's rig.** The morph targets are the export's: the nine linear components of the
//!   lip offset ([`visema_play::export::rig::target_offsets`]), each as a positive and a
//!   negative target (18; at most 9 have a non-zero weight in a frame), in the mesh frame. The
//!   skin is the export's two joints, the root (identity) and the jaw
//!   ([`JawMotion`]: a rigid motion about the TMJ), with `WEIGHTS_0 = (1 - w, w)`.
//! * **Weights from the same utterance.** The export's keyframes are the player's poses; a
//!   frame at `t` uses the pose at `t` (what the animation gives at its keyframes).
//! * **Sparse, fused, vectorised.** The vertices the file moves (a non-zero jaw weight or a
//!   target offset) are laid out as the player lays out its rig ([`visema_player::layout`]);
//!   each target keeps only the chunks where it moves a vertex. Per chunk: `p = rest +
//!   Σ w_j Δ_j` over the frame's non-zero targets, then `p' = p + w ((R - I) p + t)` and
//!   `n' = normalize(n + w (R - I) n)` with the jaw joint's matrix `[R | t]` (mesh frame, a
//!   general 3×3: a glTF player does not know that the jaw turns about one head axis), written
//!   once into the caller's buffers; the loops run the player's instruction set.

use glam::Mat3;
use visema_formats::pack::HeadPack;
use visema_play::export::rig::{JawMotion, target_offsets, weights};
use visema_player::Pose;
use visema_player::layout::{self, Layout, PAD, VECTORS, Vector};

/// Morph targets in the file: each of the nine components, positive then negative.
pub const TARGETS: usize = 18;

/// One morph target: for each chunk of the domain, where its deltas (three fields) start.
struct Target {
    chunks: Vec<Option<u32>>,
    deltas: Vec<Vector>,
}

/// The CPU evaluation of the exported rig (see the module docs).
pub struct SkinMorph {
    /// The vertices the file moves; fields: rest position (3), rest normal (3), jaw weight.
    domain: Layout,
    targets: Vec<Target>,
    frame: visema_formats::pack::HeadFrame,
    tmj_mm: [f32; 3],
}

/// What one frame needs: the 18 morph weights and the jaw joint's matrix `[R | t]`, `R - I`
/// stored (mesh frame, mesh units).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SkinFrame {
    /// The morph weights (mm of each component, the positive or the negative half).
    pub weights: [f32; TARGETS],
    /// `R - I`, row-major.
    pub r_minus_i: [[f32; 3]; 3],
    /// `t`.
    pub t: [f32; 3],
}

impl SkinMorph {
    /// The exported rig of `pack`. Cost: O(rig vertices).
    pub fn new(pack: &HeadPack) -> SkinMorph {
        let n = pack.mesh.positions.len().min(pack.mesh.normals.len());
        let frame = pack.frame;
        let rig: Vec<_> = pack
            .rig
            .vertices
            .iter()
            .filter(|v| (v.index as usize) < n)
            .map(|v| {
                let offs = target_offsets(v.upper, v.lower, v.corner, v.side)
                    .map(|o| frame.vector_to_mesh(o));
                (v.index, v.jaw.clamp(0.0, 1.0), offs)
            })
            .filter(|(_, w, offs)| *w > 0.0 || offs.iter().flatten().any(|&c| c != 0.0))
            .collect();
        let index: Vec<u32> = rig.iter().map(|r| r.0).collect();
        let mut fields: Vec<Vec<f32>> = (0..7).map(|_| Vec::with_capacity(rig.len())).collect();
        for (i, w, _) in &rig {
            let (p, q) = (
                pack.mesh.positions[*i as usize],
                pack.mesh.normals[*i as usize],
            );
            for k in 0..3 {
                fields[k].push(p[k]);
                fields[3 + k].push(q[k]);
            }
            fields[6].push(*w);
        }
        let domain = Layout::new(index, &fields);
        // Lane of each rig entry, chunk by chunk (the layout keeps the order of `index`).
        let targets = (0..TARGETS)
            .map(|j| {
                let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
                let mut t = Target {
                    chunks: Vec::with_capacity(domain.chunks.len()),
                    deltas: Vec::new(),
                };
                for c in &domain.chunks {
                    let lanes = &rig[c.first as usize..(c.first + c.lanes) as usize];
                    if lanes.iter().all(|(_, _, o)| o[j / 2] == [0.0; 3]) {
                        t.chunks.push(None);
                        continue;
                    }
                    t.chunks.push(Some(t.deltas.len() as u32));
                    for k in 0..3 {
                        for v in lanes.chunks(PAD) {
                            let mut d = [0.0; PAD];
                            for (d, (_, _, o)) in d.iter_mut().zip(v) {
                                *d = sign * o[j / 2][k];
                            }
                            t.deltas.push(d);
                        }
                    }
                }
                t
            })
            .collect();
        SkinMorph {
            domain,
            targets,
            frame,
            tmj_mm: pack.rig.tmj,
        }
    }

    /// Vertices the file moves.
    pub fn domain_vertices(&self) -> usize {
        self.domain.index.len()
    }

    /// The frame's weights and joint matrix for `pose`, as the file's animation has them at a
    /// keyframe of that pose.
    pub fn frame_of(&self, pose: &Pose) -> SkinFrame {
        let w = weights(pose);
        let weights = core::array::from_fn(|j| {
            let s = if j % 2 == 0 { 1.0 } else { -1.0 };
            (s * w[j / 2]).max(0.0)
        });
        let jaw = JawMotion::new(&self.frame, self.tmj_mm, pose);
        let r = Mat3::from_quat(jaw.rotation);
        let t = jaw.centre + jaw.translation - r * jaw.centre;
        let rm = r - Mat3::IDENTITY;
        SkinFrame {
            weights,
            r_minus_i: [0, 1, 2].map(|k| rm.row(k).to_array()),
            t: t.to_array(),
        }
    }

    isa_copies!(
        SkinMorph,
        /// Evaluates one frame into the caller's buffers (mesh frame, one entry per vertex):
        /// every vertex of the domain is written, no other. No allocation.
        pub fn frame(
            &self,
            f: &SkinFrame,
            positions: &mut [[f32; 3]],
            normals: &mut [[f32; 3]],
        ) => frame_body
    );

    #[inline(always)]
    fn frame_body(&self, f: &SkinFrame, positions: &mut [[f32; 3]], normals: &mut [[f32; 3]]) {
        let mut out = [[[0.0f32; PAD]; VECTORS]; 6];
        let a = f.r_minus_i;
        let [tx, ty, tz] = f.t;
        for (k, c) in self.domain.chunks.iter().enumerate() {
            let vectors = c.vectors();
            let block = self.domain.block(c, 7).unwrap_or(&[]);
            let [rpx, rpy, rpz, rnx, rny, rnz, ws] =
                [0, 1, 2, 3, 4, 5, 6].map(|f| layout::field(block, f, vectors));
            let [px, py, pz, nx, ny, nz] = &mut out;
            // Morph: p = rest + Σ w_j Δ_j over the non-zero weights.
            for (acc, rest) in [&mut *px, &mut *py, &mut *pz]
                .into_iter()
                .zip([rpx, rpy, rpz])
            {
                acc[..vectors].copy_from_slice(rest);
            }
            for (t, &w) in self.targets.iter().zip(&f.weights) {
                if w == 0.0 {
                    continue;
                }
                let Some(Some(at)) = t.chunks.get(k) else {
                    continue;
                };
                let at = *at as usize;
                let Some(d) = t.deltas.get(at..at + 3 * vectors) else {
                    continue;
                };
                for (axis, acc) in [&mut *px, &mut *py, &mut *pz].into_iter().enumerate() {
                    for (o, dv) in acc[..vectors].iter_mut().zip(&d[axis * vectors..]) {
                        for l in 0..PAD {
                            o[l] += w * dv[l];
                        }
                    }
                }
            }
            // Skin: p + w ((R - I) p + t), n + w (R - I) n, renormalised.
            for b in 0..vectors.min(VECTORS) {
                let (x, y, z) = (&mut px[b], &mut py[b], &mut pz[b]);
                let (ox, oy, oz) = (&mut nx[b], &mut ny[b], &mut nz[b]);
                let (qx, qy, qz, wv) = (&rnx[b], &rny[b], &rnz[b], &ws[b]);
                for l in 0..PAD {
                    let (p0, p1, p2, w) = (x[l], y[l], z[l], wv[l]);
                    let d0 = a[0][0] * p0 + a[0][1] * p1 + a[0][2] * p2 + tx;
                    let d1 = a[1][0] * p0 + a[1][1] * p1 + a[1][2] * p2 + ty;
                    let d2 = a[2][0] * p0 + a[2][1] * p1 + a[2][2] * p2 + tz;
                    x[l] = p0 + w * d0;
                    y[l] = p1 + w * d1;
                    z[l] = p2 + w * d2;
                    let (n0, n1, n2) = (qx[l], qy[l], qz[l]);
                    let m0 = n0 + w * (a[0][0] * n0 + a[0][1] * n1 + a[0][2] * n2);
                    let m1 = n1 + w * (a[1][0] * n0 + a[1][1] * n1 + a[1][2] * n2);
                    let m2 = n2 + w * (a[2][0] * n0 + a[2][1] * n1 + a[2][2] * n2);
                    let len2 = m0 * m0 + m1 * m1 + m2 * m2;
                    (ox[l], oy[l], oz[l]) = if len2 > 1.0e-24 {
                        let inv = 1.0 / len2.sqrt();
                        (m0 * inv, m1 * inv, m2 * inv)
                    } else {
                        (n0, n1, n2)
                    };
                }
            }
            let index = self.domain.indices(c);
            layout::write_chunk(positions, normals, index, c.contiguous, &out);
        }
    }
}
