//! Stage 5b, the per-frame loop of [`deform`](crate::deform): the rig laid out for speed.
//!
//! Same formula as the [`deform`](crate::deform) module (ARCHITECTURE.md), evaluated in the
//! mesh frame with everything that depends only on the pose computed once per frame:
//!
//! * **Coefficients folded at load time.** The lip displacement of a vertex is
//!   `d = a_up·U + a_lo·L + a_k·K_yz + a_ks·K_x` with `a_up = fu(1-c)`, `a_lo = fl(1-c)`,
//!   `a_k = (fu+fl)c`, `a_ks = a_k·s`, where `U`, `L`, `K_yz = (0, corner.y, corner.z)` and
//!   `K_x = (corner.x, 0, 0)` are the pose's vectors mapped to the mesh frame once per frame.
//!   This is `fu·lerp(U, K, c) + fl·lerp(L, K, c)` with `K = mirror(corner, s)`, regrouped.
//! * **Groups, no per-vertex branches.** At load the rig vertices are split by what moves
//!   them: *fixed* (all factors 0), *lip* (jaw weight 0), and four jaw groups, with or without
//!   lip factors and with a full (`w = 1`) or blended (`0 < w < 1`) jaw weight. Each group is
//!   a structure of arrays (one contiguous `f32` array per coordinate and coefficient) run by
//!   a loop specialised at compile time, so the compiler vectorises it; results go to stack
//!   buffers of [`CHUNK`] lanes, then to the caller's buffers at the vertices' indices. (The
//!   wasm32 build, optimised for size, keeps one shared copy of the loop that tests the group's
//!   mode per lane: same operations, same bits, a seventh of the code.)
//! * **Normals without square roots.** Normals are normalised once at load (`n̂ = n/|n|`;
//!   `normalize(n + w(Rn - n))` is the same for `n` and `n̂`). With `w = 1` the result is
//!   `R n̂`, already unit (R is a rotation): no normalisation. With `0 < w < 1`,
//!   `|n̂ + w(Rn̂ - n̂)|² = 1 + e` with `-(1 - cos θ)/2 ≤ e ≤ 0`; while `(1 - cos θ)/2 ≤ 0.05`
//!   (jaw angle θ up to about 25°) `1/sqrt(1 + e)` is its Taylor polynomial to `e⁵`, whose
//!   truncation error is below `0.23·|e|⁶·1.4 < 5e-9` (under f32 rounding): multiply-adds only.
//!   Larger angles take `1/sqrt` (correctly rounded in IEEE arithmetic, so still deterministic).
//! * **Unmoved groups are copied.** A group the pose does not move (the lips at rest for the
//!   lip group, the jaw and lips at rest for the jaw groups) gets the rest positions and normals
//!   bit for bit, so the rest pose writes the rest buffers exactly.
//!
//! Cost per frame: a handful of 3×3 products for the frame constants, then per rig vertex
//! about 30 flops (lip + jaw + normal) over 32 to 48 bytes of contiguous, read-only rig data
//! and one 24-byte scattered write of its position and normal; nothing allocated.
//! Load cost: O(rig vertices), 16 to 48 bytes per vertex (fixed: 4, lip: 32, jaw: 32 to 48).
//!
//! Results match the straightforward per-vertex evaluation to f32 rounding (the sums are
//! regrouped): positions within a few ulps of the head's coordinates, normals within ~1e-6.

use alloc::vec::Vec;
use glam::Vec3;

/// Lanes computed before each scatter to the caller's buffers (stack buffers, no allocation).
pub const CHUNK: usize = 64;

/// `(1 - cos θ)/2` bound under which the blended normals use the polynomial (see module docs).
const POLY_MAX_E: f32 = 0.05;

/// One rig vertex as the deform stage validated it (mesh frame).
#[derive(Clone, Copy, Debug)]
pub(crate) struct RigIn {
    /// Mesh vertex index.
    pub index: u32,
    /// Rest position, mesh frame and units.
    pub rest: [f32; 3],
    /// Rest normal, mesh frame (near unit length).
    pub normal: [f32; 3],
    /// Upper-lip factor, [0, 1].
    pub upper: f32,
    /// Lower-lip factor, [0, 1].
    pub lower: f32,
    /// Corner blend, [0, 1].
    pub corner: f32,
    /// Side, [-1, 1].
    pub side: f32,
    /// Jaw weight, [0, 1].
    pub jaw: f32,
}

/// One group of rig vertices, structure of arrays. Arrays a group does not use are empty.
#[derive(Clone, Debug, Default, PartialEq)]
struct Group {
    /// Mesh vertex indices, strictly increasing.
    index: Vec<u32>,
    /// Rest positions, mesh frame and units, by coordinate.
    rest: [Vec<f32>; 3],
    /// Lip coefficients `a_up, a_lo, a_k, a_ks` (lip groups).
    a: [Vec<f32>; 4],
    /// Jaw weights (blended jaw groups).
    w: Vec<f32>,
    /// Unit rest normals, mesh frame, by coordinate (jaw groups).
    normal: [Vec<f32>; 3],
}

impl Group {
    fn push(&mut self, v: &RigIn, lip: bool, jaw: bool, blend: bool) {
        self.index.push(v.index);
        for (k, r) in self.rest.iter_mut().enumerate() {
            r.push(v.rest[k]);
        }
        if lip {
            let s = v.upper + v.lower;
            let a = [
                v.upper * (1.0 - v.corner),
                v.lower * (1.0 - v.corner),
                s * v.corner,
                s * v.corner * v.side,
            ];
            for (k, c) in self.a.iter_mut().enumerate() {
                c.push(a[k]);
            }
        }
        if blend {
            self.w.push(v.jaw);
        }
        if jaw {
            let n = v.normal.map(f64::from);
            let len = libm::sqrt(n[0] * n[0] + n[1] * n[1] + n[2] * n[2]);
            for (k, c) in self.normal.iter_mut().enumerate() {
                // The deform stage checked the normal is finite; a zero one stays zero.
                c.push(if len > 1.0e-12 {
                    (n[k] / len) as f32
                } else {
                    v.normal[k]
                });
            }
        }
    }

    fn len(&self) -> usize {
        self.index.len()
    }
}

/// What one frame needs, mapped to the mesh frame (mesh units).
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameConsts {
    /// Upper-lip displacement `U`.
    pub up: Vec3,
    /// Lower-lip displacement `L`.
    pub lo: Vec3,
    /// Corner displacement without its x part, `K_yz`.
    pub kyz: Vec3,
    /// The x part of the corner displacement, `K_x` (mirrored by the side).
    pub kx: Vec3,
    /// Jaw translation `T`.
    pub t: Vec3,
    /// `B = R - I` for the jaw rotation R, column-major.
    pub b: [f32; 9],
    /// TMJ centre.
    pub c: Vec3,
    /// `1 - cos θ` of the jaw rotation.
    pub one_minus_cos: f32,
    /// Any lip displacement is non-zero.
    pub lips_move: bool,
    /// The jaw rotates or translates.
    pub jaw_moves: bool,
}

/// The rig split into groups (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Kernel {
    /// All factors 0: always the rest position and normal.
    fixed: Vec<u32>,
    /// Jaw weight 0: lip displacement only, rest normals.
    lip: Group,
    /// No lip factors, `0 < w < 1`.
    jaw_blend: Group,
    /// No lip factors, `w = 1`.
    jaw_full: Group,
    /// Lip factors, `0 < w < 1`.
    lip_jaw_blend: Group,
    /// Lip factors, `w = 1`.
    lip_jaw_full: Group,
}

impl Kernel {
    /// Splits validated rig vertices (indices in range and increasing, factors in range,
    /// finite values) into the groups.
    pub fn new(verts: &[RigIn]) -> Kernel {
        let mut k = Kernel {
            fixed: Vec::new(),
            lip: Group::default(),
            jaw_blend: Group::default(),
            jaw_full: Group::default(),
            lip_jaw_blend: Group::default(),
            lip_jaw_full: Group::default(),
        };
        for v in verts {
            let lip = v.upper != 0.0 || v.lower != 0.0;
            let full = v.jaw == 1.0;
            match (lip, v.jaw != 0.0) {
                (false, false) => k.fixed.push(v.index),
                (true, false) => k.lip.push(v, true, false, false),
                (false, true) if full => k.jaw_full.push(v, false, true, false),
                (false, true) => k.jaw_blend.push(v, false, true, true),
                (true, true) if full => k.lip_jaw_full.push(v, true, true, false),
                (true, true) => k.lip_jaw_blend.push(v, true, true, true),
            }
        }
        k
    }

    /// Writes every rig vertex for the frame (see the module docs). `rest_positions` and
    /// `rest_normals` are the mesh's rest buffers; vertices outside the buffers are skipped.
    pub fn deform(
        &self,
        f: &FrameConsts,
        rest_positions: &[[f32; 3]],
        rest_normals: &[[f32; 3]],
        positions: &mut [[f32; 3]],
        normals: &mut [[f32; 3]],
    ) {
        let copy = |index: &[u32], positions: &mut [[f32; 3]], normals: &mut [[f32; 3]]| {
            for &i in index {
                let i = i as usize;
                if let (Some(p), Some(r)) = (positions.get_mut(i), rest_positions.get(i)) {
                    *p = *r;
                }
                if let (Some(n), Some(r)) = (normals.get_mut(i), rest_normals.get(i)) {
                    *n = *r;
                }
            }
        };
        copy(&self.fixed, positions, normals);

        // Jaw weight 0: the lips only; rest normals.
        if f.lips_move {
            run::<true, false, false, false>(&self.lip, f, positions, normals);
            copy_normals(&self.lip.index, rest_normals, normals);
        } else {
            copy(&self.lip.index, positions, normals);
        }

        if f.jaw_moves {
            let poly = f.one_minus_cos * 0.5 <= POLY_MAX_E;
            run::<false, true, true, false>(&self.jaw_full, f, positions, normals);
            run::<true, true, true, false>(&self.lip_jaw_full, f, positions, normals);
            if poly {
                run::<false, true, false, true>(&self.jaw_blend, f, positions, normals);
                run::<true, true, false, true>(&self.lip_jaw_blend, f, positions, normals);
            } else {
                run::<false, true, false, false>(&self.jaw_blend, f, positions, normals);
                run::<true, true, false, false>(&self.lip_jaw_blend, f, positions, normals);
            }
        } else {
            // The jaw at rest: jaw-only vertices are unmoved, lip ones get the lips only.
            copy(&self.jaw_full.index, positions, normals);
            copy(&self.jaw_blend.index, positions, normals);
            for g in [&self.lip_jaw_full, &self.lip_jaw_blend] {
                if f.lips_move {
                    run::<true, false, false, false>(g, f, positions, normals);
                    copy_normals(&g.index, rest_normals, normals);
                } else {
                    copy(&g.index, positions, normals);
                }
            }
        }
    }
}

fn copy_normals(index: &[u32], rest_normals: &[[f32; 3]], normals: &mut [[f32; 3]]) {
    for &i in index {
        let i = i as usize;
        if let (Some(n), Some(r)) = (normals.get_mut(i), rest_normals.get(i)) {
            *n = *r;
        }
    }
}

/// `1/sqrt(1 + e)` to `e⁵` (Taylor; see the module docs for the error bound).
#[inline(always)]
fn inv_sqrt_1p(e: f32) -> f32 {
    1.0 + e * (-0.5 + e * (0.375 + e * (-0.3125 + e * (0.273_437_5 + e * -0.246_093_75))))
}

/// Which arithmetic a group needs. `lip`: add the lip displacement; `jaw`: apply the jaw and
/// write normals (else only positions are written); `full`: `w = 1`; `poly`: the blended
/// normal's `1/sqrt` by the polynomial.
#[derive(Clone, Copy)]
struct Mode {
    lip: bool,
    jaw: bool,
    full: bool,
    poly: bool,
}

/// One group, [`CHUNK`] lanes at a time, in the mode `LIP, JAW, FULL, POLY` (see [`Mode`]).
///
/// Native builds get one copy of the loop per mode, the mode known at compile time, so each
/// copy is branch-free and vectorised. The wasm build (the size-optimised runtime) shares
/// one copy with the mode tested per lane: the same operations in the same order, so the same
/// bits, in about a seventh of the code.
#[cfg(not(target_arch = "wasm32"))]
fn run<const LIP: bool, const JAW: bool, const FULL: bool, const POLY: bool>(
    g: &Group,
    f: &FrameConsts,
    positions: &mut [[f32; 3]],
    normals: &mut [[f32; 3]],
) {
    let mode = Mode {
        lip: LIP,
        jaw: JAW,
        full: FULL,
        poly: POLY,
    };
    run_mode(g, f, positions, normals, mode);
}

/// See the native [`run`]: here the mode is a runtime value and the loop is shared.
#[cfg(target_arch = "wasm32")]
#[inline(always)]
fn run<const LIP: bool, const JAW: bool, const FULL: bool, const POLY: bool>(
    g: &Group,
    f: &FrameConsts,
    positions: &mut [[f32; 3]],
    normals: &mut [[f32; 3]],
) {
    let mode = Mode {
        lip: LIP,
        jaw: JAW,
        full: FULL,
        poly: POLY,
    };
    run_shared(g, f, positions, normals, mode);
}

/// The one out-of-line copy of the loop in the wasm build.
#[cfg(target_arch = "wasm32")]
#[inline(never)]
fn run_shared(
    g: &Group,
    f: &FrameConsts,
    positions: &mut [[f32; 3]],
    normals: &mut [[f32; 3]],
    mode: Mode,
) {
    run_mode(g, f, positions, normals, mode);
}

/// The body of [`run`].
#[inline(always)]
fn run_mode(
    g: &Group,
    f: &FrameConsts,
    positions: &mut [[f32; 3]],
    normals: &mut [[f32; 3]],
    mode: Mode,
) {
    let mut out = [[0.0f32; CHUNK]; 6];
    let mut start = 0;
    while start < g.len() {
        let end = (start + CHUNK).min(g.len());
        lanes(g, f, start, end, &mut out, mode);
        let index = g.index.get(start..end).unwrap_or(&[]);
        for (l, &i) in index.iter().enumerate() {
            let i = i as usize;
            if let Some(p) = positions.get_mut(i) {
                *p = [out[0][l], out[1][l], out[2][l]];
            }
            if mode.jaw
                && let Some(n) = normals.get_mut(i)
            {
                *n = [out[3][l], out[4][l], out[5][l]];
            }
        }
        start = end;
    }
}

/// The arithmetic of lanes `start..end` (at most [`CHUNK`]) of a group into `out`
/// (positions x, y, z, then normals x, y, z). Every slice is cut to the same length first so
/// that the loop has no bounds checks and vectorises.
#[inline(always)]
fn lanes<'a>(
    g: &'a Group,
    f: &FrameConsts,
    start: usize,
    end: usize,
    out: &mut [[f32; CHUNK]; 6],
    mode: Mode,
) {
    let Mode {
        lip,
        jaw,
        full,
        poly,
    } = mode;
    let len = (end - start).min(CHUNK);
    let end = start + len;
    let cut = |v: &'a [f32], used: bool| -> &'a [f32] { if used { &v[start..end] } else { &[] } };
    let (rx, ry, rz) = (
        cut(&g.rest[0], true),
        cut(&g.rest[1], true),
        cut(&g.rest[2], true),
    );
    let (a0, a1, a2, a3) = (
        cut(&g.a[0], lip),
        cut(&g.a[1], lip),
        cut(&g.a[2], lip),
        cut(&g.a[3], lip),
    );
    let ws = cut(&g.w, jaw && !full);
    let (nx, ny, nz) = (
        cut(&g.normal[0], jaw),
        cut(&g.normal[1], jaw),
        cut(&g.normal[2], jaw),
    );
    let [o0, o1, o2, o3, o4, o5] = out;
    let (o0, o1, o2) = (&mut o0[..len], &mut o1[..len], &mut o2[..len]);
    let (o3, o4, o5) = (&mut o3[..len], &mut o4[..len], &mut o5[..len]);
    let (up, lo, kyz, kx, t, c, b) = (f.up, f.lo, f.kyz, f.kx, f.t, f.c, f.b);
    for l in 0..len {
        let (x, y, z) = (rx[l], ry[l], rz[l]);
        let (mut dx, mut dy, mut dz) = (0.0f32, 0.0f32, 0.0f32);
        if lip {
            let (p, q, r, s) = (a0[l], a1[l], a2[l], a3[l]);
            dx = p * up.x + q * lo.x + r * kyz.x + s * kx.x;
            dy = p * up.y + q * lo.y + r * kyz.y + s * kx.y;
            dz = p * up.z + q * lo.z + r * kyz.z + s * kx.z;
        }
        if !jaw {
            o0[l] = x + dx;
            o1[l] = y + dy;
            o2[l] = z + dz;
            continue;
        }
        // Jaw: d += w (T + B (x + d - C)); x' = x + d.
        let (ux, uy, uz) = if lip {
            (x + dx - c.x, y + dy - c.y, z + dz - c.z)
        } else {
            (x - c.x, y - c.y, z - c.z)
        };
        let jx = t.x + b[0] * ux + b[3] * uy + b[6] * uz;
        let jy = t.y + b[1] * ux + b[4] * uy + b[7] * uz;
        let jz = t.z + b[2] * ux + b[5] * uy + b[8] * uz;
        let w = if full { 1.0 } else { ws[l] };
        if lip {
            o0[l] = x + (dx + w * jx);
            o1[l] = y + (dy + w * jy);
            o2[l] = z + (dz + w * jz);
        } else if full {
            o0[l] = x + jx;
            o1[l] = y + jy;
            o2[l] = z + jz;
        } else {
            o0[l] = x + w * jx;
            o1[l] = y + w * jy;
            o2[l] = z + w * jz;
        }
        // Normal: n̂ + w B n̂, renormalised for a blended weight.
        let (n0, n1, n2) = (nx[l], ny[l], nz[l]);
        let bx = b[0] * n0 + b[3] * n1 + b[6] * n2;
        let by = b[1] * n0 + b[4] * n1 + b[7] * n2;
        let bz = b[2] * n0 + b[5] * n1 + b[8] * n2;
        if full {
            o3[l] = n0 + bx;
            o4[l] = n1 + by;
            o5[l] = n2 + bz;
        } else {
            let (mx, my, mz) = (n0 + w * bx, n1 + w * by, n2 + w * bz);
            let len2 = mx * mx + my * my + mz * mz;
            if poly {
                let inv = inv_sqrt_1p(len2 - 1.0);
                o3[l] = mx * inv;
                o4[l] = my * inv;
                o5[l] = mz * inv;
            } else if len2 > 1.0e-24 {
                let inv = 1.0 / libm::sqrtf(len2);
                o3[l] = mx * inv;
                o4[l] = my * inv;
                o5[l] = mz * inv;
            } else {
                // n and R n opposite (a half turn): no direction to blend, keep the rest one.
                (o3[l], o4[l], o5[l]) = (n0, n1, n2);
            }
        }
    }
}
