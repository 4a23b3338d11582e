//! The quantization formulas of head packs (SPEC.md §A.6; v2 keeps the octahedral and 16-bit
//! factor codes and adds grids, `attributes::Grid`), in one place so the writer, the readers
//! and the documented error bounds agree.
//!
//! Encoding is done in binary64 and rounds half away from zero; decoding is specified operation by
//! operation so that any IEEE 754 reader gets the same bits.

/// Largest value of an unsigned 16-bit quantized number (`unorm16`).
pub const UNORM16_MAX: u16 = u16::MAX;
/// Largest magnitude of a signed 16-bit quantized number (`snorm16`); -32768 is not allowed.
pub const SNORM16_MAX: i16 = i16::MAX;

/// Rounds half away from zero, exactly (no `x + 0.5` double rounding), for |x| < 2^52.
/// Values outside that range are returned truncated, which the callers clamp anyway.
pub(crate) fn round_half_away(x: f64) -> f64 {
    let a = if x < 0.0 { -x } else { x };
    if a >= 4_503_599_627_370_496.0 {
        return x;
    }
    let t = a as i64 as f64; // truncation, exact for a < 2^52
    let r = if a - t >= 0.5 { t + 1.0 } else { t };
    if x < 0.0 { -r } else { r }
}

/// Quantizes a coordinate `x` of an axis whose bounding range is `[min, max]` (mesh units) to u16:
/// `q = round((x - min) * 65535 / (max - min))`, clamped to 0..=65535, 0 when `max == min`.
pub fn encode_position(x: f32, min: f32, max: f32) -> u16 {
    let d = max as f64 - min as f64;
    if d <= 0.0 {
        return 0;
    }
    let t = round_half_away((x as f64 - min as f64) * 65535.0 / d);
    t.clamp(0.0, 65535.0) as u16
}

/// Decodes a quantized coordinate: `f32(min + (q * (max - min)) / 65535)` evaluated in binary64.
/// `q = 0` gives `min` and `q = 65535` gives `max` exactly.
pub fn decode_position(q: u16, min: f32, max: f32) -> f32 {
    let d = max as f64 - min as f64;
    (min as f64 + (q as f64 * d) / 65535.0) as f32
}

/// Quantizes a value in [0, 1] to u16: `q = round(v * 65535)`, clamped.
pub fn encode_unorm16(v: f32) -> u16 {
    round_half_away(v as f64 * 65535.0).clamp(0.0, 65535.0) as u16
}

/// Decodes a u16 to [0, 1]: `f32(q) / 65535` in binary32.
pub fn decode_unorm16(q: u16) -> f32 {
    q as f32 / 65535.0
}

/// Quantizes a value in [-1, 1] to i16: `q = round(v * 32767)`, clamped to -32767..=32767.
pub fn encode_snorm16(v: f32) -> i16 {
    round_half_away(v as f64 * 32767.0).clamp(-32767.0, 32767.0) as i16
}

/// Decodes an i16 in -32767..=32767 to [-1, 1]: `f32(q) / 32767` in binary32.
pub fn decode_snorm16(q: i16) -> f32 {
    q as f32 / 32767.0
}

/// Largest magnitude of an octahedral normal code (2 × snorm16; -32768 is not allowed).
pub const OCT_MAX: i16 = i16::MAX;

/// -1 if the sign bit of `v` is set (-0.0 included), else +1.
fn sign_nonneg(v: f64) -> f64 {
    if v.is_sign_negative() { -1.0 } else { 1.0 }
}

/// Encodes a (unit, non-zero) normal as two octahedral `snorm16` codes (SPEC.md "Normals"):
/// project onto the octahedron `|x| + |y| + |z| = 1`, fold the lower half (`z < 0`) over the
/// diagonals, quantize both coordinates with [`encode_snorm16`]'s rule. Computed in binary64.
pub fn encode_octahedral(n: [f32; 3]) -> [i16; 2] {
    let [x, y, z] = n.map(f64::from);
    let a = x.abs() + y.abs() + z.abs();
    if a == 0.0 || a.is_nan() {
        return [0, 0];
    }
    let (mut px, mut py) = (x / a, y / a);
    if z < 0.0 {
        let (ox, oy) = (px, py);
        px = (1.0 - oy.abs()) * sign_nonneg(ox);
        py = (1.0 - ox.abs()) * sign_nonneg(oy);
    }
    let q = |v: f64| round_half_away(v * 32767.0).clamp(-32767.0, 32767.0) as i16;
    [q(px), q(py)]
}

/// Decodes two octahedral codes (each in -32767..=32767) to a unit normal, exactly as SPEC.md
/// says, in binary64: `x = qx / 32767`, `y = qy / 32767`, `z = 1 - |x| - |y|`; if `z < 0`,
/// `(x, y) = ((1 - |y|) sgn x, (1 - |x|) sgn y)` (`sgn 0 = +1`); `L = sqrt(x*x + y*y + z*z)`
/// (correctly rounded); each component `f32(c / L)`. `sgn` is -1 when the sign bit is set
/// (-0.0 included), else +1, on both sides, so that decode then encode is the identity.
pub fn decode_octahedral(q: [i16; 2]) -> [f32; 3] {
    let mut x = q[0] as f64 / 32767.0;
    let mut y = q[1] as f64 / 32767.0;
    let z = 1.0 - x.abs() - y.abs();
    if z < 0.0 {
        let (ox, oy) = (x, y);
        x = (1.0 - oy.abs()) * sign_nonneg(ox);
        y = (1.0 - ox.abs()) * sign_nonneg(oy);
    }
    let l = sqrt_f64(x * x + y * y + z * z);
    [(x / l) as f32, (y / l) as f32, (z / l) as f32]
}

/// The correctly rounded square root IEEE 754 requires (`libm::sqrt`: the hardware
/// instruction where the target has one, an exact software root elsewhere), so every platform
/// gets the same bits.
pub fn sqrt_f64(s: f64) -> f64 {
    libm::sqrt(s)
}

/// The spacing of binary32 numbers at `v`: `2^(E - 150)` for a biased exponent field `E >= 1`,
/// `2^-149` for zero and subnormals (exact, as binary64). Infinite or NaN `v` gives infinity.
pub fn f32_spacing(v: f32) -> f64 {
    let e = (v.to_bits() >> 23) & 0xFF;
    match e {
        0 => f64::from_bits((1023u64 - 149) << 52),
        0xFF => f64::INFINITY,
        _ => f64::from_bits(((e as u64) + 1023 - 150) << 52),
    }
}

/// Whether an axis `[min, max]` (finite, `min <= max`) can be quantized so that decoding and
/// re-encoding is the identity: `max == min`, or the step `(max - min) / 65535` is at least twice
/// the binary32 spacing at `max(|min|, |max|)` (roughly: the extent is at least 1/64 of the
/// largest coordinate's magnitude).
pub fn axis_well_conditioned(min: f32, max: f32) -> bool {
    let d = max as f64 - min as f64;
    if d == 0.0 {
        return true;
    }
    let m = if min.abs() > max.abs() {
        min.abs()
    } else {
        max.abs()
    };
    d / 65535.0 >= 2.0 * f32_spacing(m)
}

/// Largest error of a decoded `unorm16` value: half a step plus binary32 rounding, 1/131070 + 2^-24.
pub const UNORM16_ERROR: f32 = 1.0 / 131_070.0 + 1.0 / 16_777_216.0;
/// Largest error of a decoded `snorm16` value (rig side): 1/65534 + 2^-24.
pub const SNORM16_ERROR: f32 = 1.0 / 65_534.0 + 1.0 / 16_777_216.0;

/// Per axis, the largest distance (mesh units) between a coordinate in `[min, max]` and its
/// decoded value: half a quantization step, `(max - min) / 131070`, plus half a binary32 spacing
/// at the largest magnitude of the range (the decoded value is rounded to f32).
pub fn position_axis_error(min: f32, max: f32) -> f32 {
    let d = max as f64 - min as f64;
    let m = (min as f64).abs().max((max as f64).abs());
    let bound = d / 131_070.0 + m / 16_777_216.0;
    // Round up so the f32 result is never below the true bound.
    (bound * (1.0 + 1e-6)) as f32
}

/// Largest angle (radians) between a unit normal and its decoded octahedral code, measured by
/// the tests over a dense sampling of the sphere (about 6.4e-5) and rounded up: 7e-5 rad, about
/// 0.004 degrees.
pub const OCT_ANGLE_ERROR: f32 = 7.0e-5;

/// Unit directions on a latitude-longitude grid of the sphere: `nu + 1` rings from pole to
/// pole, `nv` directions on each, the longitudes offset by `phase` of a step. What the tests of
/// the normal codes' angular bounds sweep.
#[cfg(test)]
pub(crate) fn sphere_directions(
    nu: usize,
    nv: usize,
    phase: f64,
) -> impl Iterator<Item = [f64; 3]> {
    (0..=nu).flat_map(move |i| {
        let th = core::f64::consts::PI * i as f64 / nu as f64;
        (0..nv).map(move |j| {
            let ph = 2.0 * core::f64::consts::PI * (j as f64 + phase) / nv as f64;
            [th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos()]
        })
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sqrt_is_correctly_rounded() {
        let mut x = 0.3f64;
        for _ in 0..100_000 {
            assert_eq!(sqrt_f64(x), x.sqrt(), "{x}");
            x = f64::from_bits(x.to_bits() + 0x9E37_79B9_7F4A);
            if x > 5.0 {
                x -= 4.7;
            }
        }
        // Exact squares and their neighbours (where a wrong sticky bit or remainder shows).
        for k in 1..5000u32 {
            let v = k as f64 * k as f64 * 0.0625;
            for w in [v.next_down(), v, v.next_up()] {
                assert_eq!(sqrt_f64(w), w.sqrt(), "{w}");
            }
        }
        for v in [
            1.0,
            4.0,
            0.25,
            2.0,
            1e-300,
            1e300,
            f64::MIN_POSITIVE,
            f64::MAX,
        ] {
            assert_eq!(sqrt_f64(v), v.sqrt());
        }
        assert!(sqrt_f64(-1.0).is_nan());
        assert_eq!(sqrt_f64(0.0), 0.0);
    }

    #[test]
    fn octahedral_codes_survive_decode_then_encode() {
        let mut qx = -32767i32;
        while qx <= 32767 {
            let mut qy = -32767i32;
            while qy <= 32767 {
                let q = [qx as i16, qy as i16];
                let n = decode_octahedral(q);
                let l2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
                assert!((l2 - 1.0).abs() < 1e-6, "{q:?} {n:?}");
                assert_eq!(encode_octahedral(n), q, "{n:?}");
                qy += if qy.abs() > 32700 { 1 } else { 89 };
            }
            qx += if qx.abs() > 32700 { 1 } else { 97 };
        }
        for q in [
            [0, 0],
            [32767, 0],
            [0, -32767],
            [-32767, 0],
            [16000, -16767],
        ] {
            assert_eq!(encode_octahedral(decode_octahedral(q)), q);
        }
    }

    #[test]
    fn octahedral_angular_error_is_bounded() {
        let mut worst = 0.0f64;
        for n in sphere_directions(700, 1400, 0.37) {
            let nf = n.map(|c| c as f32);
            let d = decode_octahedral(encode_octahedral(nf));
            let dot: f64 = (0..3).map(|k| n[k] * d[k] as f64).sum();
            let cross2 = (n[1] * d[2] as f64 - n[2] * d[1] as f64).powi(2)
                + (n[2] * d[0] as f64 - n[0] * d[2] as f64).powi(2)
                + (n[0] * d[1] as f64 - n[1] * d[0] as f64).powi(2);
            worst = worst.max(sqrt_f64(cross2.max(1e-300)).atan2(dot));
        }
        assert!(worst < OCT_ANGLE_ERROR as f64, "worst {worst} rad");
        assert!(
            worst > 0.3 * OCT_ANGLE_ERROR as f64,
            "bound too loose: {worst}"
        );
    }

    #[test]
    fn rounding_is_half_away_from_zero_and_exact() {
        assert_eq!(round_half_away(0.5), 1.0);
        assert_eq!(round_half_away(-0.5), -1.0);
        assert_eq!(round_half_away(0.499_999_999_999_999_94), 0.0);
        assert_eq!(round_half_away(2.5), 3.0);
        assert_eq!(round_half_away(-2.4), -2.0);
    }

    #[test]
    fn position_extremes_are_exact() {
        let (lo, hi) = (-0.123_456_7f32, 0.987_654_3f32);
        assert_eq!(encode_position(lo, lo, hi), 0);
        assert_eq!(encode_position(hi, lo, hi), 65535);
        assert_eq!(decode_position(0, lo, hi), lo);
        assert_eq!(decode_position(65535, lo, hi), hi);
        assert_eq!(encode_position(5.0, 5.0, 5.0), 0);
        assert_eq!(decode_position(0, 5.0, 5.0), 5.0);
    }

    #[test]
    fn decode_then_encode_is_identity() {
        for q in 0..=u16::MAX {
            assert_eq!(encode_unorm16(decode_unorm16(q)), q);
            assert_eq!(
                encode_position(decode_position(q, -1.5, 2.25), -1.5, 2.25),
                q
            );
        }
        for q in -32767..=32767i16 {
            assert_eq!(encode_snorm16(decode_snorm16(q)), q);
        }
    }

    #[test]
    fn spacing_and_conditioning() {
        assert_eq!(f32_spacing(1.0), 1.0 / 8_388_608.0);
        assert_eq!(f32_spacing(1.5), 1.0 / 8_388_608.0);
        assert_eq!(f32_spacing(-2.0), 2.0 / 8_388_608.0);
        assert_eq!(f32_spacing(0.0), f64::from_bits((1023u64 - 149) << 52));
        assert!(axis_well_conditioned(1.5, 1.7));
        assert!(axis_well_conditioned(3.0, 3.0));
        // A 1 cm extent 10 m from the origin: 16-bit steps finer than f32 can hold.
        assert!(!axis_well_conditioned(10.0, 10.01));
        // Where it holds, decode then encode is the identity for every code.
        let (lo, hi) = (100.0f32, 101.6f32);
        assert!(axis_well_conditioned(lo, hi));
        for q in 0..=u16::MAX {
            assert_eq!(encode_position(decode_position(q, lo, hi), lo, hi), q);
        }
    }

    #[test]
    fn error_bounds_hold() {
        let (lo, hi) = (-3.0f32, 7.0f32);
        let e = position_axis_error(lo, hi);
        for i in 0..=10_000 {
            let x = lo + (hi - lo) * (i as f32 / 10_000.0);
            let y = decode_position(encode_position(x, lo, hi), lo, hi);
            assert!((x - y).abs() <= e, "{x} -> {y}");
            let v = i as f32 / 10_000.0;
            assert!((decode_unorm16(encode_unorm16(v)) - v).abs() <= UNORM16_ERROR);
            let s = 2.0 * v - 1.0;
            assert!((decode_snorm16(encode_snorm16(s)) - s).abs() <= SNORM16_ERROR);
        }
    }
}
