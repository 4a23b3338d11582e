//! Stage 5b, the per-frame loop of [`deform`](crate::deform): the rig laid out for speed.
//!
//! Same formula as the [`deform`](crate::deform) module (ARCHITECTURE.md), with everything that
//! depends only on the pose computed once per frame:
//!
//! * **The head's axes, mesh units.** The loop works in the *kernel frame* ([`Axes`]): the
//!   head's axes (x right, y forward, z up), in mesh units about the mesh origin. There the
//!   jaw's rotation is about x and its translation has no x part, so `B = R - I` has four
//!   non-zero entries (`cos θ - 1` twice, `±sin θ`) and the jaw leaves x alone: about half the
//!   arithmetic of a general 3×3 in the mesh frame. The bake's frames are signed permutations
//!   of the mesh axes, which map exactly both ways (results are written back with the sign
//!   and axis of each coordinate); another rotation is applied with rounding at load and on
//!   the way out.
//! * **Coefficients folded at load time.** The lip displacement of a vertex is
//!   `d = a_up·U + a_lo·L + a_k·(0, K.y, K.z) + a_ks·(K.x, 0, 0)` with `a_up = fu(1-c)`,
//!   `a_lo = fl(1-c)`, `a_k = (fu+fl)c`, `a_ks = a_k·s`, where `U`, `L` and `K` (the corner)
//!   are the pose's vectors in mesh units. This is `fu·lerp(U, K', c) + fl·lerp(L, K', c)`
//!   with `K' = mirror(K, s)`, regrouped.
//! * **Groups, no per-vertex branches.** At load the rig vertices are split by what moves
//!   them: *fixed* (all factors 0), *lip* (jaw weight 0), and four jaw groups, with or without
//!   lip factors and with a full (`w = 1`) or blended (`0 < w < 1`) jaw weight. Each group is
//!   a structure of arrays (one contiguous `f32` array per coordinate and coefficient) run by
//!   a loop specialised at compile time, so the compiler vectorises it; results go to stack
//!   buffers of [`CHUNK`] lanes, then to the caller's buffers. (The wasm32 build, optimised
//!   for size, keeps one shared copy of the loop that tests the group's mode per lane: same
//!   operations, same bits, a seventh of the code.)
//! * **Runs written as slices.** Meshes number their vertices in rows or strips, so a group's
//!   vertices come in runs of consecutive indices (on the reference head, 8 to 200 long). At
//!   load each group is cut into chunks: a run of at least [`MIN_RUN`] vertices gets chunks of
//!   its own, written to the caller's buffers as one contiguous slice (vector stores); the
//!   short runs are packed into chunks written vertex by vertex. Every chunk is computed in
//!   whole vectors ([`PAD`] lanes; the arrays carry zero padding), so no loop has a scalar tail.
//! * **Wide vectors where the CPU has them.** With `std` on x86-64, AVX-512F or AVX2 (detected
//!   once, at the first load; the environment variable `VISEMA_MAX_ISA=avx2` or `=baseline`
//!   caps it) runs the same loop compiled for 16 or 8 lanes. Only additions, multiplications,
//!   divisions and square roots are used, each correctly rounded, and Rust never fuses a
//!   multiply and an add on its own, so every path gives the same bits (a unit test compares
//!   them on every path the machine has).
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
//! Cost per frame: a few products for the frame constants, then per rig vertex about 60
//! operations at most (lip + jaw + normal + renormalisation) over 32 to 48 bytes of
//! contiguous, read-only rig data and one 24-byte write of its position and normal, mostly in
//! contiguous runs; nothing allocated.
//! Load cost: O(rig vertices), 16 to 48 bytes per vertex (fixed: 16, lip: 32, jaw: 32 to 48).
//!
//! Results match the straightforward per-vertex evaluation to f32 rounding (the sums are
//! regrouped): positions within a few ulps of the head's coordinates, normals within ~1e-6
//! (the unit test checks both against the formula in f64, for a permuted and a tilted frame).

use alloc::vec::Vec;
use glam::Vec3;

/// Lanes computed before each write to the caller's buffers (stack buffers, no allocation).
pub const CHUNK: usize = 64;

/// Lanes computed at a time by the widest vector path (AVX-512: 16 `f32`); chunks are
/// computed in multiples of it, the group's arrays padded to allow it.
const PAD: usize = 16;

/// Consecutive vertex indices from which a run is written as one contiguous slice.
const MIN_RUN: usize = 8;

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
    /// The lanes in the order the loop takes them, as `(first lane, lane count)` chunks of at
    /// most [`CHUNK`] lanes (see [`Group::plan`]).
    chunks: Vec<(u32, u32)>,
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

    /// Cuts the lanes into chunks: a run of at least [`MIN_RUN`] consecutive vertex indices
    /// is a chunk of its own (split every [`CHUNK`] lanes), whose results are written to the
    /// caller's buffers as one contiguous slice; shorter runs are packed together into chunks
    /// whose results are scattered vertex by vertex.
    fn plan(&mut self) {
        let mut chunks = Vec::new();
        let n = self.index.len();
        let mut pending: Option<usize> = None;
        let mut start = 0;
        while start < n {
            let mut end = start + 1;
            while end < n && self.index[end] == self.index[end - 1] + 1 {
                end += 1;
            }
            if end - start >= MIN_RUN {
                if let Some(p) = pending.take() {
                    push_chunks(&mut chunks, p, start);
                }
                push_chunks(&mut chunks, start, end);
            } else if pending.is_none() {
                pending = Some(start);
            }
            start = end;
        }
        if let Some(p) = pending {
            push_chunks(&mut chunks, p, n);
        }
        self.chunks = chunks;
        // Zero lanes after the last one, so that every chunk can be computed in whole vectors.
        let arrays = self
            .rest
            .iter_mut()
            .chain(&mut self.a)
            .chain(&mut self.normal);
        for v in arrays.chain(core::iter::once(&mut self.w)) {
            if !v.is_empty() {
                v.resize(n + PAD, 0.0);
            }
        }
    }
}

/// Appends lanes `start..end` as chunks of at most [`CHUNK`] lanes.
fn push_chunks(chunks: &mut Vec<(u32, u32)>, start: usize, end: usize) {
    let mut s = start;
    while s < end {
        let e = (s + CHUNK).min(end);
        chunks.push((s as u32, (e - s) as u32));
        s = e;
    }
}

/// What one frame needs, in the kernel frame (the head's axes, mesh units; see [`Axes`]).
/// The jaw rotates about the head's x axis and translates in its y-z plane, so the jaw terms
/// have no x part.
#[derive(Clone, Copy, Debug)]
pub(crate) struct FrameConsts {
    /// Upper-lip displacement `U`.
    pub up: Vec3,
    /// Lower-lip displacement `L`.
    pub lo: Vec3,
    /// The corner displacement `K`: x (mirrored by the side), y, z.
    pub k: Vec3,
    /// Jaw translation `T` (y, z).
    pub t: [f32; 2],
    /// TMJ centre (y, z).
    pub c: [f32; 2],
    /// `cos θ - 1` of the jaw rotation (exact in f32 for `cos θ >= 0.5`).
    pub cos_m1: f32,
    /// `sin θ` of the jaw rotation.
    pub sin: f32,
    /// Any lip displacement is non-zero.
    pub lips_move: bool,
    /// The jaw rotates or translates.
    pub jaw_moves: bool,
}

/// The kernel's frame. The loop works on the head's axes (x right, y forward, z up) in mesh
/// units about the mesh origin, where the jaw's `R - I` has four non-zero entries instead of
/// nine and the corner's mirrored part lies on one axis. The bake's frames are signed
/// permutations of the mesh axes (the `--up`/`--forward` options), which map exactly both
/// ways; any other rotation is applied with rounding on the way in and on the way out.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Axes {
    /// Kernel axis `k` is `sign[k] ×` mesh axis `axis[k]`; mesh axis `axis[k]` is
    /// `sign[k] ×` kernel axis `k`.
    Permuted {
        /// The mesh axis of each kernel axis.
        axis: [usize; 3],
        /// ±1.
        sign: [f32; 3],
    },
    /// `kernel = R mesh`, `mesh = Rᵀ kernel` (R row-major, mesh to head, a proper rotation).
    Rotated([[f32; 3]; 3]),
}

impl Axes {
    /// The axes of a mesh-to-head rotation (row-major).
    pub fn new(r: [[f32; 3]; 3]) -> Axes {
        let mut axis = [0usize; 3];
        let mut sign = [0.0f32; 3];
        let mut used = [false; 3];
        for (k, row) in r.iter().enumerate() {
            let mut nonzero = (0..3).filter(|&j| row[j] != 0.0);
            match (nonzero.next(), nonzero.next()) {
                (Some(j), None) if row[j].abs() == 1.0 && !used[j] => {
                    axis[k] = j;
                    sign[k] = row[j];
                    used[j] = true;
                }
                _ => return Axes::Rotated(r),
            }
        }
        Axes::Permuted { axis, sign }
    }

    /// A mesh-frame point or vector in the kernel frame.
    pub fn kernel_of(self, m: [f32; 3]) -> [f32; 3] {
        match self {
            Axes::Permuted { axis, sign } => [0, 1, 2].map(|k| sign[k] * m[axis[k]]),
            Axes::Rotated(r) => [0, 1, 2].map(|k| r[k][0] * m[0] + r[k][1] * m[1] + r[k][2] * m[2]),
        }
    }
}

/// The compiled copies of the per-frame loop.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    not(all(feature = "std", target_arch = "x86_64")),
    allow(dead_code, reason = "the wide copies exist on x86-64 with std only")
)]
enum Vectors {
    /// The target's baseline (x86-64: SSE2).
    Baseline,
    /// x86-64 AVX2, 8 lanes.
    Avx2,
    /// x86-64 AVX-512F, 16 lanes.
    Avx512,
}

/// The copy of the loop to run: the widest the CPU has, capped by the environment variable
/// `VISEMA_MAX_ISA` (`avx512f`, `avx2` or `baseline`; other values are ignored), read once.
#[cfg(all(feature = "std", target_arch = "x86_64"))]
fn chosen() -> Vectors {
    static CHOSEN: std::sync::OnceLock<Vectors> = std::sync::OnceLock::new();
    *CHOSEN.get_or_init(|| {
        let cap = match std::env::var("VISEMA_MAX_ISA").as_deref() {
            Ok("baseline") => Vectors::Baseline,
            Ok("avx2") => Vectors::Avx2,
            _ => Vectors::Avx512,
        };
        let best = if std::is_x86_feature_detected!("avx512f") {
            Vectors::Avx512
        } else if std::is_x86_feature_detected!("avx2") {
            Vectors::Avx2
        } else {
            Vectors::Baseline
        };
        let rank = |v: Vectors| v as u8;
        if rank(cap) < rank(best) { cap } else { best }
    })
}

#[cfg(not(all(feature = "std", target_arch = "x86_64")))]
fn chosen() -> Vectors {
    Vectors::Baseline
}

/// Which compiled copy of the per-frame loop [`Kernel::deform`] runs (see [`chosen`]).
pub fn vectors() -> &'static str {
    match chosen() {
        Vectors::Avx512 => "x86-64 AVX-512F (16 lanes)",
        Vectors::Avx2 => "x86-64 AVX2 (8 lanes)",
        Vectors::Baseline => {
            "the target's baseline vectors (x86-64: SSE2, 4 lanes; aarch64: NEON, 4 lanes)"
        }
    }
}

/// A frame's buffers: the mesh's rest positions and normals, then the caller's output ones.
type Io<'a> = (
    &'a [[f32; 3]],
    &'a [[f32; 3]],
    &'a mut [[f32; 3]],
    &'a mut [[f32; 3]],
);

/// Defines a method running [`Kernel::deform_body`] compiled with extra CPU features.
macro_rules! wide_path {
    ($name:ident, $features:literal, $doc:literal) => {
        #[doc = $doc]
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        #[target_feature(enable = $features)]
        fn $name(&self, f: &FrameConsts, io: Io<'_>) {
            self.deform_body(f, io);
        }
    };
}

/// The rig split into groups (see the module docs).
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct Kernel {
    /// The kernel frame.
    axes: Axes,
    /// All factors 0: always the rest position and normal.
    fixed: Group,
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
    /// finite values) into the groups, positions and normals mapped to the kernel frame of
    /// `axes`.
    pub fn new(verts: &[RigIn], axes: Axes) -> Kernel {
        // Choose the loop's copy now: reading `VISEMA_MAX_ISA` allocates, which belongs to
        // loading, never to a frame (frames allocate nothing, the first one included).
        let _ = chosen();
        let mut k = Kernel {
            axes,
            fixed: Group::default(),
            lip: Group::default(),
            jaw_blend: Group::default(),
            jaw_full: Group::default(),
            lip_jaw_blend: Group::default(),
            lip_jaw_full: Group::default(),
        };
        for v in verts {
            let v = &RigIn {
                rest: axes.kernel_of(v.rest),
                normal: axes.kernel_of(v.normal),
                ..*v
            };
            let lip = v.upper != 0.0 || v.lower != 0.0;
            let full = v.jaw == 1.0;
            match (lip, v.jaw != 0.0) {
                (false, false) => k.fixed.push(v, false, false, false),
                (true, false) => k.lip.push(v, true, false, false),
                (false, true) if full => k.jaw_full.push(v, false, true, false),
                (false, true) => k.jaw_blend.push(v, false, true, true),
                (true, true) if full => k.lip_jaw_full.push(v, true, true, false),
                (true, true) => k.lip_jaw_blend.push(v, true, true, true),
            }
        }
        for g in [
            &mut k.fixed,
            &mut k.lip,
            &mut k.jaw_blend,
            &mut k.jaw_full,
            &mut k.lip_jaw_blend,
            &mut k.lip_jaw_full,
        ] {
            g.plan();
        }
        k
    }

    /// The kernel frame.
    pub fn axes(&self) -> Axes {
        self.axes
    }

    /// Writes every rig vertex for the frame (see the module docs). `rest_positions` and
    /// `rest_normals` are the mesh's rest buffers; vertices outside the buffers are skipped.
    ///
    /// On x86-64 with `std`, a CPU with AVX-512F or AVX2 runs the same loop compiled for 16 or
    /// 8 lanes (chosen once, at the first load; `VISEMA_MAX_ISA` caps it): the same IEEE
    /// operations in the same order, so the same bits (no fused multiply-add is formed).
    pub fn deform(
        &self,
        f: &FrameConsts,
        rest_positions: &[[f32; 3]],
        rest_normals: &[[f32; 3]],
        positions: &mut [[f32; 3]],
        normals: &mut [[f32; 3]],
    ) {
        let io = (rest_positions, rest_normals, positions, normals);
        #[cfg(all(feature = "std", target_arch = "x86_64"))]
        #[allow(unsafe_code)]
        // SAFETY: `chosen` picks a wide copy only if the CPU has its features; a wide copy
        // needs nothing else (it is the safe `deform_body` compiled with them).
        match chosen() {
            Vectors::Avx512 => return unsafe { self.deform_avx512(f, io) },
            Vectors::Avx2 => return unsafe { self.deform_avx2(f, io) },
            Vectors::Baseline => {}
        }
        self.deform_body(f, io);
    }

    wide_path!(
        deform_avx2,
        "avx,avx2",
        "[`Kernel::deform_body`] compiled for AVX2."
    );
    wide_path!(
        deform_avx512,
        "avx,avx2,avx512f",
        "[`Kernel::deform_body`] compiled for AVX-512F."
    );

    /// The frame: every group in the mode the pose needs.
    #[inline(always)]
    fn deform_body(&self, f: &FrameConsts, io: Io<'_>) {
        let (rest_positions, rest_normals, positions, normals) = io;
        let copy = |g: &Group, positions: &mut [[f32; 3]], normals: &mut [[f32; 3]]| {
            copy_rest(g, rest_positions, positions);
            copy_rest(g, rest_normals, normals);
        };
        copy(&self.fixed, positions, normals);

        // Jaw weight 0: the lips only; rest normals.
        if f.lips_move {
            run::<true, false, false, false>(&self.lip, f, &self.axes, positions, normals);
            copy_rest(&self.lip, rest_normals, normals);
        } else {
            copy(&self.lip, positions, normals);
        }

        if f.jaw_moves {
            let poly = -f.cos_m1 * 0.5 <= POLY_MAX_E;
            run::<false, true, true, false>(&self.jaw_full, f, &self.axes, positions, normals);
            run::<true, true, true, false>(&self.lip_jaw_full, f, &self.axes, positions, normals);
            if poly {
                run::<false, true, false, true>(&self.jaw_blend, f, &self.axes, positions, normals);
                run::<true, true, false, true>(
                    &self.lip_jaw_blend,
                    f,
                    &self.axes,
                    positions,
                    normals,
                );
            } else {
                run::<false, true, false, false>(
                    &self.jaw_blend,
                    f,
                    &self.axes,
                    positions,
                    normals,
                );
                run::<true, true, false, false>(
                    &self.lip_jaw_blend,
                    f,
                    &self.axes,
                    positions,
                    normals,
                );
            }
        } else {
            // The jaw at rest: jaw-only vertices are unmoved, lip ones get the lips only.
            copy(&self.jaw_full, positions, normals);
            copy(&self.jaw_blend, positions, normals);
            for g in [&self.lip_jaw_full, &self.lip_jaw_blend] {
                if f.lips_move {
                    run::<true, false, false, false>(g, f, &self.axes, positions, normals);
                    copy_rest(g, rest_normals, normals);
                } else {
                    copy(g, positions, normals);
                }
            }
        }
    }
}

/// `dst[i] = rest[i]` for every vertex `i` of the group: runs as slice copies, the rest one by
/// one; vertices outside either buffer are skipped.
fn copy_rest(g: &Group, rest: &[[f32; 3]], dst: &mut [[f32; 3]]) {
    for &(start, len) in &g.chunks {
        let index = g
            .index
            .get(start as usize..(start + len) as usize)
            .unwrap_or(&[]);
        if let (Some(&first), Some(&last)) = (index.first(), index.last()) {
            let range = first as usize..last as usize + 1;
            if range.len() == index.len()
                && let (Some(d), Some(r)) = (dst.get_mut(range.clone()), rest.get(range))
            {
                d.copy_from_slice(r);
                continue;
            }
        }
        for &i in index {
            if let (Some(d), Some(r)) = (dst.get_mut(i as usize), rest.get(i as usize)) {
                *d = *r;
            }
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
#[inline(always)]
fn run<const LIP: bool, const JAW: bool, const FULL: bool, const POLY: bool>(
    g: &Group,
    f: &FrameConsts,
    axes: &Axes,
    positions: &mut [[f32; 3]],
    normals: &mut [[f32; 3]],
) {
    let mode = Mode {
        lip: LIP,
        jaw: JAW,
        full: FULL,
        poly: POLY,
    };
    #[cfg(not(target_arch = "wasm32"))]
    run_mode(g, f, axes, positions, normals, mode);
    #[cfg(target_arch = "wasm32")]
    run_shared(g, f, axes, positions, normals, mode);
}

/// The one out-of-line copy of the loop in the wasm build.
#[cfg(target_arch = "wasm32")]
#[inline(never)]
fn run_shared(
    g: &Group,
    f: &FrameConsts,
    axes: &Axes,
    positions: &mut [[f32; 3]],
    normals: &mut [[f32; 3]],
    mode: Mode,
) {
    run_mode(g, f, axes, positions, normals, mode);
}

/// The body of [`run`].
#[inline(always)]
fn run_mode(
    g: &Group,
    f: &FrameConsts,
    axes: &Axes,
    positions: &mut [[f32; 3]],
    normals: &mut [[f32; 3]],
    mode: Mode,
) {
    let mut out = [[0.0f32; CHUNK]; 6];
    for &(start, len) in &g.chunks {
        let (start, end) = (start as usize, (start + len) as usize);
        lanes(g, f, start, end, &mut out, mode);
        let index = g.index.get(start..end).unwrap_or(&[]);
        let [o0, o1, o2, o3, o4, o5] = &out;
        write(positions, index, [o0, o1, o2], axes);
        if mode.jaw {
            write(normals, index, [o3, o4, o5], axes);
        }
    }
}

/// Writes lane `l` of `src` (kernel-frame x, y, z arrays) to `dst[index[l]]` in the mesh
/// frame: as one contiguous slice when the indices are consecutive (the chunks of long runs),
/// else vertex by vertex.
#[inline(always)]
fn write(dst: &mut [[f32; 3]], index: &[u32], src: [&[f32; CHUNK]; 3], axes: &Axes) {
    let len = index.len().min(CHUNK);
    let run = match (index.first(), index.last()) {
        (Some(&first), Some(&last)) if (last - first) as usize == len - 1 => {
            dst.get_mut(first as usize..first as usize + len)
        }
        _ => None,
    };
    match *axes {
        Axes::Permuted { axis, sign } => {
            // Mesh axis `axis[k]` is `sign[k] ×` kernel axis `k`: pick the arrays by mesh axis.
            let mut by_mesh = [(src[0], 1.0f32); 3];
            for k in 0..3 {
                by_mesh[axis[k] % 3] = (src[k], sign[k]);
            }
            let [(x, sx), (y, sy), (z, sz)] = by_mesh;
            let (x, y, z) = (&x[..len], &y[..len], &z[..len]);
            let vertex = |l: usize| [x[l] * sx, y[l] * sy, z[l] * sz];
            if let Some(run) = run {
                for (((d, &a), &b), &c) in run.iter_mut().zip(x).zip(y).zip(z) {
                    *d = [a * sx, b * sy, c * sz];
                }
            } else {
                scatter(dst, index, vertex);
            }
        }
        Axes::Rotated(r) => {
            let (x, y, z) = (&src[0][..len], &src[1][..len], &src[2][..len]);
            let back =
                |a: f32, b: f32, c: f32| [0, 1, 2].map(|j| r[0][j] * a + r[1][j] * b + r[2][j] * c);
            if let Some(run) = run {
                for (((d, &a), &b), &c) in run.iter_mut().zip(x).zip(y).zip(z) {
                    *d = back(a, b, c);
                }
            } else {
                scatter(dst, index, |l| back(x[l], y[l], z[l]));
            }
        }
    }
}

/// `dst[index[l]] = vertex(l)` for every lane, skipping indices outside `dst`.
#[inline(always)]
fn scatter(dst: &mut [[f32; 3]], index: &[u32], vertex: impl Fn(usize) -> [f32; 3]) {
    for (l, &i) in index.iter().enumerate().take(CHUNK) {
        if let Some(d) = dst.get_mut(i as usize) {
            *d = vertex(l);
        }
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
    // Whole vectors: the lanes past `end` (the next chunk's, or the group's zero padding)
    // are computed too and never written, so the loop needs no scalar remainder.
    let len = (end - start).next_multiple_of(PAD).min(CHUNK);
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
    let (up, lo, k) = (f.up, f.lo, f.k);
    let ([ty, tz], [cy, cz], cm1, sn) = (f.t, f.c, f.cos_m1, f.sin);
    for l in 0..len {
        let (x, y, z) = (rx[l], ry[l], rz[l]);
        let (mut dx, mut dy, mut dz) = (0.0f32, 0.0f32, 0.0f32);
        if lip {
            // d = a_up U + a_lo L + a_k (0, K.y, K.z) + a_ks (K.x, 0, 0).
            let (p, q, r, s) = (a0[l], a1[l], a2[l], a3[l]);
            dx = p * up.x + q * lo.x + s * k.x;
            dy = p * up.y + q * lo.y + r * k.y;
            dz = p * up.z + q * lo.z + r * k.z;
        }
        if !jaw {
            o0[l] = x + dx;
            o1[l] = y + dy;
            o2[l] = z + dz;
            continue;
        }
        // Jaw: d += w (T + B (x + d - C)) with B = R - I, R about x: no x part.
        let (uy, uz) = if lip {
            ((y + dy) - cy, (z + dz) - cz)
        } else {
            (y - cy, z - cz)
        };
        let jy = ty + (cm1 * uy - sn * uz);
        let jz = tz + (sn * uy + cm1 * uz);
        let w = if full { 1.0 } else { ws[l] };
        o0[l] = x + dx;
        if lip {
            o1[l] = y + (dy + w * jy);
            o2[l] = z + (dz + w * jz);
        } else if full {
            o1[l] = y + jy;
            o2[l] = z + jz;
        } else {
            o1[l] = y + w * jy;
            o2[l] = z + w * jz;
        }
        // Normal: n̂ + w B n̂, renormalised for a blended weight.
        let (n0, n1, n2) = (nx[l], ny[l], nz[l]);
        let by = cm1 * n1 - sn * n2;
        let bz = sn * n1 + cm1 * n2;
        if full {
            o3[l] = n0;
            o4[l] = n1 + by;
            o5[l] = n2 + bz;
        } else {
            let (mx, my, mz) = (n0, n1 + w * by, n2 + w * bz);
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

#[cfg(test)]
mod tests {
    use super::*;

    /// xorshift64*: a fixed, dependency-free sequence.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f32 {
            self.0 ^= self.0 >> 12;
            self.0 ^= self.0 << 25;
            self.0 ^= self.0 >> 27;
            (self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 40) as f32 / (1u64 << 24) as f32
        }
    }

    const VERTICES: usize = 6000;

    /// Rig vertices of every group, in runs of 1 to 150 consecutive indices with gaps.
    fn rig(rng: &mut Rng) -> Vec<RigIn> {
        let mut out = Vec::new();
        let mut i = 0usize;
        while i < VERTICES {
            i += (rng.next() * 40.0) as usize;
            let run = 1 + (rng.next() * rng.next() * 150.0) as usize;
            // Most runs stay in one group (long contiguous chunks), the others mix groups.
            let run_class = (rng.next() < 0.7).then(|| (rng.next() * 6.0) as u32);
            for _ in 0..run {
                if i >= VERTICES {
                    break;
                }
                let class = run_class.unwrap_or_else(|| (rng.next() * 6.0) as u32);
                let lip = class & 1 == 1;
                let up = rng.next() < 0.5;
                let factor = if lip { 0.05 + 0.95 * rng.next() } else { 0.0 };
                let jaw = match class / 2 {
                    0 => 0.0,
                    1 => 1.0,
                    _ => 0.01 + 0.98 * rng.next(),
                };
                let n = [rng.next() - 0.5, rng.next() - 0.5, rng.next() - 0.3];
                out.push(RigIn {
                    index: i as u32,
                    rest: [rng.next() * 0.2 - 0.1, rng.next() * 0.3, rng.next() * 0.2],
                    normal: n,
                    upper: if up { factor } else { 0.0 },
                    lower: if up { 0.0 } else { factor },
                    corner: rng.next(),
                    side: 2.0 * rng.next() - 1.0,
                    jaw,
                });
                i += 1;
            }
        }
        out
    }

    fn frame(angle_deg: f32, lips: bool) -> FrameConsts {
        let r = angle_deg.to_radians();
        let (s, c) = (libm::sinf(r), libm::cosf(r));
        let l = if lips { 1.0 } else { 0.0 };
        let moves = if angle_deg != 0.0 { 1.0 } else { 0.0 };
        FrameConsts {
            up: Vec3::new(0.001, 0.002, 0.004) * l,
            lo: Vec3::new(-0.001, 0.003, -0.006) * l,
            k: Vec3::new(0.003, 0.002, -0.001) * l,
            t: [0.001 * moves, -0.002 * moves],
            c: [-0.05, 0.09],
            cos_m1: c - 1.0,
            sin: s,
            lips_move: lips,
            jaw_moves: angle_deg != 0.0,
        }
    }

    /// The reference head's frame (glTF: +y up, +z forward; head x = -mesh x), a signed
    /// permutation.
    const GLTF: [[f32; 3]; 3] = [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]];

    /// A proper rotation that is not a permutation: GLTF after 20° about (1, 2, 3)/|…|.
    fn tilted() -> [[f32; 3]; 3] {
        let q = glam::Mat3::from_axis_angle(Vec3::new(1.0, 2.0, 3.0).normalize(), 0.35);
        let g = glam::Mat3::from_cols_array_2d(&GLTF).transpose();
        let r = q * g;
        [0, 1, 2].map(|k| r.row(k).to_array())
    }

    type Buffers = (Vec<[f32; 3]>, Vec<[f32; 3]>);

    type Path = fn(&Kernel, &FrameConsts, Io<'_>);

    fn run_with(
        path: impl Fn(&Kernel, &FrameConsts, Io<'_>),
        k: &Kernel,
        f: &FrameConsts,
        rest: &Buffers,
    ) -> Buffers {
        let mut out = (vec![[f32::NAN; 3]; VERTICES], vec![[f32::NAN; 3]; VERTICES]);
        path(k, f, (&rest.0, &rest.1, &mut out.0, &mut out.1));
        out
    }

    /// The formula of the module docs, one vertex at a time, in f64, in the head's axes
    /// (`R` mesh to head), mapped back to the mesh frame.
    fn reference(v: &RigIn, f: &FrameConsts, r: [[f32; 3]; 3]) -> ([f64; 3], [f64; 3]) {
        let r = r.map(|row| row.map(f64::from));
        let to_head = |m: [f32; 3]| [0, 1, 2].map(|k| (0..3).map(|j| r[k][j] * m[j] as f64).sum());
        let to_mesh =
            |h: [f64; 3]| -> [f64; 3] { [0, 1, 2].map(|j| (0..3).map(|k| r[k][j] * h[k]).sum()) };
        let g = |a: Vec3| [a.x as f64, a.y as f64, a.z as f64];
        let (up, lo, kc) = (g(f.up), g(f.lo), g(f.k));
        let (cm1, sn) = (f.cos_m1 as f64, f.sin as f64);
        let (t, c) = (
            [0.0, f.t[0] as f64, f.t[1] as f64],
            [0.0, f.c[0] as f64, f.c[1] as f64],
        );
        let (fu, fl, cb, sd, w) = (
            v.upper as f64,
            v.lower as f64,
            v.corner as f64,
            v.side as f64,
            v.jaw as f64,
        );
        // B = R - I for the rotation about x.
        let bm = |x: [f64; 3]| [0.0, cm1 * x[1] - sn * x[2], sn * x[1] + cm1 * x[2]];
        let kk = [sd * kc[0], kc[1], kc[2]];
        let q: [f64; 3] = to_head(v.rest);
        let p: [f64; 3] = [0, 1, 2].map(|k| {
            q[k] + fu * (up[k] + cb * (kk[k] - up[k])) + fl * (lo[k] + cb * (kk[k] - lo[k]))
        });
        let jb = bm([p[0] - c[0], p[1] - c[1], p[2] - c[2]]);
        let pos = [0, 1, 2].map(|k| p[k] + w * (t[k] + jb[k]));
        let n: [f64; 3] = to_head(v.normal);
        let len = (n[0] * n[0] + n[1] * n[1] + n[2] * n[2]).sqrt();
        let n = n.map(|x| x / len);
        let bn = bm(n);
        let m = [0, 1, 2].map(|k| n[k] + w * bn[k]);
        let ml = (m[0] * m[0] + m[1] * m[1] + m[2] * m[2]).sqrt();
        (to_mesh(pos), to_mesh(m.map(|x| x / ml)))
    }

    /// Every compiled path gives the same bits, writes every rig vertex and nothing else, and
    /// matches the formula (f64) to f32 rounding, for poses on the polynomial and the
    /// `1/sqrt` sides of the normal renormalisation, with the lips or the jaw at rest, for a
    /// frame that permutes the mesh axes and for one that does not.
    #[test]
    fn every_path_same_bits_and_the_formula() {
        assert!(matches!(Axes::new(GLTF), Axes::Permuted { .. }));
        assert!(matches!(Axes::new(tilted()), Axes::Rotated(_)));
        for rotation in [GLTF, tilted()] {
            check_paths(rotation);
        }
    }

    fn check_paths(rotation: [[f32; 3]; 3]) {
        let mut rng = Rng(0x5eed_1234_abcd_0001);
        let verts = rig(&mut rng);
        let k = Kernel::new(&verts, Axes::new(rotation));
        let contiguous = [
            &k.lip,
            &k.jaw_blend,
            &k.jaw_full,
            &k.lip_jaw_blend,
            &k.lip_jaw_full,
        ]
        .iter()
        .flat_map(|g| {
            g.chunks
                .iter()
                .map(move |&(s, l)| (g, s as usize, l as usize))
        })
        .filter(|&(g, s, l)| g.index[s + l - 1] - g.index[s] == l as u32 - 1)
        .count();
        assert!(
            contiguous > 10,
            "the test rig must exercise the contiguous writes"
        );
        let rest: Buffers = (
            (0..VERTICES).map(|i| [i as f32, 0.5, -0.25]).collect(),
            (0..VERTICES).map(|_| [0.0, 0.0, 1.0]).collect(),
        );
        let rest = {
            let mut r = rest;
            for v in &verts {
                r.0[v.index as usize] = v.rest;
                r.1[v.index as usize] = v.normal;
            }
            r
        };
        let in_rig: Vec<bool> = {
            let mut m = vec![false; VERTICES];
            for v in &verts {
                m[v.index as usize] = true;
            }
            m
        };
        for (angle, lips) in [
            (0.0, false),
            (0.0, true),
            (12.0, false),
            (12.0, true),
            (40.0, true),
        ] {
            let f = frame(angle, lips);
            let base = run_with(|k, f, io| k.deform_body(f, io), &k, &f, &rest);
            let bits = |b: &Buffers| -> Vec<u32> {
                b.0.iter()
                    .chain(&b.1)
                    .flatten()
                    .map(|x| x.to_bits())
                    .collect()
            };
            let public = run_with(|k, f, (a, b, c, d)| k.deform(f, a, b, c, d), &k, &f, &rest);
            assert_eq!(bits(&base), bits(&public), "angle {angle}, lips {lips}");
            #[cfg(all(feature = "std", target_arch = "x86_64"))]
            #[allow(unsafe_code)]
            {
                // SAFETY: each path runs only if the CPU has its features.
                let wide: [(&str, bool, Path); 2] = [
                    (
                        "avx2",
                        std::is_x86_feature_detected!("avx2"),
                        |k, f, io| unsafe { k.deform_avx2(f, io) },
                    ),
                    (
                        "avx512f",
                        std::is_x86_feature_detected!("avx512f"),
                        |k, f, io| unsafe { k.deform_avx512(f, io) },
                    ),
                ];
                for (name, _, path) in wide.into_iter().filter(|w| w.1) {
                    let out = run_with(path, &k, &f, &rest);
                    assert_eq!(
                        bits(&base),
                        bits(&out),
                        "{name}, angle {angle}, lips {lips}"
                    );
                }
            }
            for (i, rigged) in in_rig.iter().enumerate() {
                assert_eq!(
                    base.0[i][0].is_nan(),
                    !rigged,
                    "vertex {i} position written: {rigged}"
                );
            }
            for v in &verts {
                let (p, n) = reference(v, &f, rotation);
                let i = v.index as usize;
                for c in 0..3 {
                    assert!(
                        (base.0[i][c] as f64 - p[c]).abs() < 1e-6,
                        "vertex {i} position {c}"
                    );
                    let got = base.1[i][c] as f64;
                    let want = if v.jaw != 0.0 && f.jaw_moves {
                        n[c]
                    } else {
                        v.normal[c] as f64
                    };
                    assert!(
                        (got - want).abs() < 2e-6,
                        "vertex {i} normal {c}: {got} vs {want}"
                    );
                }
            }
        }
    }
}
