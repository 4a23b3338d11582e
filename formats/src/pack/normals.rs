//! Normals of pack v2 (SPEC.md §B.7): recomputed at load from the triangles and the position
//! codes, in integer arithmetic (exact, so the same bits on every platform, in any triangle
//! order), and corrected, in `VNRM`, only where the given normal is more than
//! [`NORMAL_TOLERANCE_DEG`] away from that (creases, hand-edited or baked normals, or the
//! quantization of very fine meshes).

use alloc::vec;
use alloc::vec::Vec;

use super::connectivity::StreamError;
use super::quant;
use super::range::{Coder, Decoder, UintModel};

/// A vertex keeps its recomputed normal when the given normal, as a correction would store it,
/// is within this angle of it (degrees); otherwise `VNRM` stores the correction.
pub const NORMAL_TOLERANCE_DEG: f64 = 1.0;

/// `cos(NORMAL_TOLERANCE_DEG)`: a normal `n` needs a correction when `dot(n, recomputed)`
/// (binary64, components multiplied and added left to right) is below this.
pub const COS_TOLERANCE: f64 = 0.999_847_695_156_391_2;

/// The recomputed normal of a vertex no triangle (or only degenerate ones) uses: +z.
pub const DEFAULT_NORMAL: [f32; 3] = [0.0, 0.0, 1.0];

/// Area-weighted vertex normals from position codes: for every triangle `(a, b, c)` the cross
/// product `(b - a) × (c - a)` of the code differences (exact in 64-bit integers: codes are
/// below 2^24) is added to its three vertices (wrapping, so the sums do not depend on the
/// order), then each sum is normalized in binary64 (`sqrt` correctly rounded) and rounded to
/// binary32. Every index must be `< codes.len() == out.len()`.
///
/// The grid's step is the same on every axis, so the direction is the mesh frame's.
/// Cost: O(triangles + vertices); 24 bytes per vertex of scratch.
pub fn recompute(codes: &[[u32; 3]], indices: &[u32], out: &mut [[f32; 3]]) {
    let mut sums = vec![[0i64; 3]; codes.len()];
    for t in indices.chunks_exact(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| codes[i as usize].map(|q| q as i64));
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        for &i in t {
            let s = &mut sums[i as usize];
            for k in 0..3 {
                s[k] = s[k].wrapping_add(n[k]);
            }
        }
    }
    for (o, s) in out.iter_mut().zip(&sums) {
        *o = unit(*s);
    }
}

/// The unit vector along an integer sum (binary64, correctly rounded square root), or
/// [`DEFAULT_NORMAL`] for a zero sum.
fn unit(s: [i64; 3]) -> [f32; 3] {
    let [x, y, z] = s.map(|c| c as f64);
    let l2 = x * x + y * y + z * z;
    if l2 == 0.0 {
        return DEFAULT_NORMAL;
    }
    let l = quant::sqrt_f64(l2);
    [(x / l) as f32, (y / l) as f32, (z / l) as f32]
}

/// `dot(a, b)` in binary64, left to right.
pub fn dot(a: [f32; 3], b: [f32; 3]) -> f64 {
    a[0] as f64 * b[0] as f64 + a[1] as f64 * b[1] as f64 + a[2] as f64 * b[2] as f64
}

/// Corrections are stored in steps of this many octahedral (snorm16) codes from the recomputed
/// normal's code: at most [`CORRECTION_ERROR_DEG`] off the given normal, for half the bits of
/// a full code.
pub const CORRECTION_STEP: i64 = 64;

/// The largest angle (degrees) between a given normal and its stored correction, measured by
/// the tests over the sphere (about 0.24) and rounded up.
pub const CORRECTION_ERROR_DEG: f64 = 0.25;

/// The octahedral code of a correction: `p + CORRECTION_STEP × k` per coordinate, `p` the
/// recomputed normal's code; `None` outside -32767..=32767.
pub fn corrected_code(p: [i16; 2], k: [i64; 2]) -> Option<[i16; 2]> {
    let axis = |p: i16, k: i64| {
        CORRECTION_STEP
            .checked_mul(k)
            .and_then(|d| d.checked_add(p as i64))
            .filter(|x| (-32767..=32767).contains(x))
            .map(|x| x as i16)
    };
    Some([axis(p[0], k[0])?, axis(p[1], k[1])?])
}

/// The step count nearest `(target - p) / CORRECTION_STEP` (halves away from zero) that keeps
/// the code in -32767..=32767.
fn steps_toward(p: i16, target: i16) -> i64 {
    let p = p as i64;
    let k = quant::round_half_away((target as i64 - p) as f64 / CORRECTION_STEP as f64) as i64;
    let lo = (-32767 - p + CORRECTION_STEP - 1).div_euclid(CORRECTION_STEP);
    let hi = (32767 - p).div_euclid(CORRECTION_STEP);
    k.clamp(lo, hi)
}

/// The corrections the writer stores: for each vertex whose given normal, as the correction
/// would decode, is more than the tolerance away from the recomputed one, its step counts.
/// Deciding on the decoded correction makes the rule a fixpoint: writing a decoded pack stores
/// the same corrections.
pub fn corrections(source: &[[f32; 3]], recomputed: &[[f32; 3]]) -> Vec<(u32, [i64; 2])> {
    let mut out = Vec::new();
    for (v, (s, r)) in source.iter().zip(recomputed).enumerate() {
        let p = quant::encode_octahedral(*r);
        let q = quant::encode_octahedral(*s);
        let k = [steps_toward(p[0], q[0]), steps_toward(p[1], q[1])];
        if let Some(c) = corrected_code(p, k)
            && dot(quant::decode_octahedral(c), *r) < COS_TOLERANCE
        {
            out.push((v as u32, k));
        }
    }
    out
}

/// The adaptive models of `VNRM`.
#[derive(Clone, Debug, Default)]
pub struct NormalModels {
    gap: UintModel,
    u: UintModel,
    v: UintModel,
}

/// Codes one correction: the gap to the previous corrected vertex (`previous` is one past it),
/// then the two step counts. Returns the vertex and its octahedral code.
pub fn code_correction<C: Coder>(
    c: &mut C,
    m: &mut NormalModels,
    previous: u64,
    recomputed: &[[f32; 3]],
    correction: (u32, [i64; 2]),
) -> Result<(u32, [i16; 2]), StreamError> {
    let gap = m.gap.code(c, (correction.0 as u64).wrapping_sub(previous));
    let vertex = previous
        .checked_add(gap)
        .filter(|&v| v < recomputed.len() as u64)
        .ok_or(StreamError {
            what: "normal correction of a vertex out of range",
            value: previous.wrapping_add(gap),
        })? as u32;
    let p = quant::encode_octahedral(recomputed[vertex as usize]);
    let ku = m.u.code_signed(c, correction.1[0]);
    let kv = m.v.code_signed(c, correction.1[1]);
    let q = corrected_code(p, [ku, kv]).ok_or(StreamError {
        what: "octahedral normal code out of range",
        value: ku.unsigned_abs().max(kv.unsigned_abs()),
    })?;
    Ok((vertex, q))
}

/// Decodes `count` corrections and applies them to `normals` (the recomputed normals). A
/// correction within the tolerance of the recomputed normal is an error: the writer never
/// stores one, and re-writing would drop it.
pub fn decode_corrections(
    d: &mut Decoder<'_>,
    count: u32,
    normals: &mut [[f32; 3]],
) -> Result<(), StreamError> {
    let mut m = NormalModels::default();
    let mut previous = 0u64;
    for _ in 0..count {
        let (v, q) = code_correction(d, &mut m, previous, normals, (0, [0; 2]))?;
        let n = quant::decode_octahedral(q);
        if dot(n, normals[v as usize]) >= COS_TOLERANCE {
            return Err(StreamError {
                what: "normal correction within the tolerance of the recomputed normal",
                value: v as u64,
            });
        }
        normals[v as usize] = n;
        previous = v as u64 + 1;
        StreamError::if_overrun(d, "normal stream ends early")?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_tolerance_constant_is_its_cosine() {
        let c = libm_cos(NORMAL_TOLERANCE_DEG.to_radians());
        assert!((c - COS_TOLERANCE).abs() < 1e-15, "{c}");
    }

    fn libm_cos(x: f64) -> f64 {
        // Taylor series, plenty for 1 degree.
        let mut term = 1.0;
        let mut sum = 1.0;
        for k in 1..12 {
            term *= -x * x / ((2 * k - 1) as f64 * (2 * k) as f64);
            sum += term;
        }
        sum
    }

    #[test]
    fn a_tetrahedron_gets_its_area_weighted_normals_in_any_triangle_order() {
        let codes = [[0, 0, 0], [1000, 0, 0], [0, 1000, 0], [0, 0, 1000]];
        let tris = [0u32, 2, 1, 0, 1, 3, 0, 3, 2, 1, 2, 3];
        let mut a = [[0.0f32; 3]; 4];
        recompute(&codes, &tris, &mut a);
        let third = (1.0f64 / 3.0).sqrt() as f32;
        assert_eq!(a[0], [-third, -third, -third]);
        // Reordered and rotated triangles: the same bits.
        let other = [1u32, 2, 3, 3, 0, 1, 2, 1, 0, 2, 0, 3];
        let mut b = [[0.0f32; 3]; 4];
        recompute(&codes, &other, &mut b);
        assert_eq!(a, b);
        // An unused vertex gets +z.
        let mut c = [[0.0f32; 3]; 5];
        recompute(
            &[codes[0], codes[1], codes[2], codes[3], [5, 5, 5]],
            &tris,
            &mut c,
        );
        assert_eq!(c[4], DEFAULT_NORMAL);
    }

    #[test]
    fn a_correction_is_within_its_documented_angle() {
        let mut worst = 0.0f64;
        for n in quant::sphere_directions(400, 800, 0.31) {
            let n = n.map(|c| c as f32);
            // A recomputed normal 3 degrees away in some direction.
            let r = [n[0] + 0.04, n[1] - 0.03, n[2] + 0.01];
            let l = (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]).sqrt();
            let r = r.map(|c| c / l);
            let c = corrections(&[n], &[r]);
            let Some(&(_, k)) = c.first() else { continue };
            let q = corrected_code(quant::encode_octahedral(r), k).unwrap();
            let d = dot(quant::decode_octahedral(q), n)
                .min(1.0)
                .acos()
                .to_degrees();
            worst = worst.max(d);
        }
        assert!(worst <= CORRECTION_ERROR_DEG, "{worst} degrees");
        assert!(
            worst > 0.5 * CORRECTION_ERROR_DEG,
            "bound too loose: {worst}"
        );
    }

    #[test]
    fn corrections_only_where_the_source_differs() {
        let rec = [[0.0f32, 0.0, 1.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        let a = 0.5f32.to_radians(); // within tolerance
        let b = 3.0f32.to_radians(); // beyond
        let src = [
            [a.sin(), 0.0, a.cos()],
            [b.cos(), b.sin(), 0.0],
            [0.0, 1.0, 0.0],
        ];
        let c = corrections(&src, &rec);
        assert_eq!(c.len(), 1);
        assert_eq!(c[0].0, 1);
    }
}
