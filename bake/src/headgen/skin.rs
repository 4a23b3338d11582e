//! The skin: one closed surface from the back of the mouth cavity, through the slit between the
//! lips, over the lips and the face, to the back of the head.
//!
//! # Parametrisation
//!
//! The skin is a grid of rings around the mouth. Ring parameter `u` runs from 0 (a pole at the back
//! of the mouth cavity) to `KEYS.len() - 1` (a pole at the back of the head); `phi` runs around
//! each ring, counter-clockwise seen from the front, with `phi = 0` at the subject's left mouth
//! corner (+x), `pi/2` on the upper midline, `pi` at the right corner and `3 pi/2` on the lower
//! midline. Each ring is a curve in a plane tangent to the head at the mouth:
//!
//! * `X = a(u) cos(phi)`, `Y = yu(u) |sin phi|^p(u)` above the mouth line and `yl(u) |sin phi|^p(u)`
//!   below it (mm). Near the slit `p < 1` makes the ring a flat lens whose two halves stay apart
//!   (about `yu - yl` = 0.8 mm) along the whole mouth line and meet only at the corners.
//! * `(X, Y)` picks a direction from [`sdf::STAR_CENTRE`] (azimuthal equidistant map about the
//!   mouth axis, radius [`MAP_RADIUS`]), and the ray along it hits the base skin at `H(X, Y)`.
//! * The vertex is `H + delta(u, phi) * z` with `delta` a depth offset along +z (mm): positive on the
//!   lips (the vermilion bulge), large and negative inside the mouth, where the rings, pushed back
//!   behind the lips, become the walls of the cavity.
//!
//! The nine channels (`a`, `yu`, `yl`, the three depths, the two exponents and a ring density) are
//! given at the keys of [`KEYS`] and interpolated by monotone cubic (PCHIP) splines, so nothing
//! overshoots between keys (the two lips never cross) and the surface is C1.
//!
//! Rings are spaced by arc length weighted by `1/sqrt(ring length)` and by the density channel, so
//! the small, curved lips get many rings and the large back of the head few.

use glam::DVec3;
use rayon::prelude::*;

use super::mesh::{Builder, abs_pow, color_bytes, mix_color, smoothstep};
use super::sdf;

/// Radius (mm) of the sphere on which tangent-plane millimetres become angles about the mouth axis.
pub const MAP_RADIUS: f64 = 90.0;

/// Channel indices of a key.
const A: usize = 0;
const YU: usize = 1;
const YL: usize = 2;
const DU: usize = 3;
const DL: usize = 4;
const DC: usize = 5;
const P: usize = 6;
const Q: usize = 7;
const DENS: usize = 8;
const CHANNELS: usize = 9;

/// How much the mouth region's sides are lowered at the corners (mm, tangent plane).
const CORNER_DROP: f64 = 3.4;

const BACK: f64 = std::f64::consts::PI * MAP_RADIUS;

/// The ring keys: `[a, yu, yl, delta_upper, delta_lower, delta_corner, p, q, density]`, mm.
///
/// `delta_upper`/`delta_lower` are the depth offsets on the midline, `delta_corner` at the mouth
/// corners; between them the offset follows `|sin phi|^q`.
pub const KEYS: [[f64; CHANNELS]; 22] = [
    // 0: pole at the back of the mouth cavity (the throat end, closed).
    [0.0, 0.0, 0.0, -66.0, -66.0, -66.0, 1.0, 1.0, 0.5],
    [16.0, 8.0, -8.0, -62.0, -62.0, -62.0, 1.0, 1.0, 0.5],
    [34.0, 14.0, -14.5, -50.0, -50.0, -50.0, 1.0, 1.0, 0.5],
    [40.0, 17.0, -18.0, -32.0, -32.0, -32.0, 1.0, 1.0, 0.5],
    // 4: the cavity's widest ring, then the vestibule in front of the teeth.
    [39.0, 17.0, -18.0, -17.0, -17.0, -17.0, 1.0, 1.0, 0.6],
    [34.0, 14.0, -15.0, -9.0, -9.0, -10.0, 1.0, 1.0, 0.8],
    // 6: inner (mucosal) surfaces of the lips, rolling into the slit.
    [31.5, 7.0, -8.0, -7.8, -7.8, -8.5, 0.8, 1.0, 1.0],
    [30.0, 2.0, -2.0, -6.8, -6.8, -7.5, 0.5, 1.0, 1.2],
    // 8-9: the slit: the lips' contact surfaces, 0.8 mm apart, from 5.5 mm deep to the front.
    [29.2, 0.4, -0.4, -5.5, -5.5, -6.0, 0.3, 0.6, 2.0],
    [29.2, 0.4, -0.4, 0.0, 0.0, -2.5, 0.3, 0.6, 2.0],
    // 10-12: the vermilion, curling out and up to its most prominent line and to its border.
    [29.6, 1.6, -1.6, 3.4, 2.4, -1.2, 0.4, 0.5, 1.8],
    [30.3, 4.5, -5.0, 5.0, 3.6, -0.5, 0.55, 0.5, 1.8],
    [31.3, 8.5, -10.0, 3.8, 1.0, 0.0, 0.7, 0.6, 1.6],
    // 13-14: skin of the upper lip (philtrum) and the labiomental fold, fading into the face.
    [34.5, 13.0, -15.0, 2.8, -1.8, 0.0, 0.85, 0.8, 1.3],
    [41.0, 20.0, -22.0, 1.2, -0.5, 0.0, 1.0, 1.0, 1.1],
    // 15-: the face and the rest of the head: rings become circles around the mouth axis.
    [51.0, 30.0, -34.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    [66.0, 50.0, -52.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    [90.0, 80.0, -82.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    [125.0, 118.0, -120.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    [170.0, 168.0, -170.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    [220.0, 220.0, -220.0, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
    // 21: pole at the back of the head.
    [BACK, BACK, -BACK, 0.0, 0.0, 0.0, 1.0, 1.0, 1.0],
];

/// Key of the slit's front edge (the stomion on the midline, the commissures at the corners).
pub const KEY_SLIT_FRONT: f64 = 9.0;
/// Key of the vermilion's most prominent line (labrale superius / inferius on the midline).
pub const KEY_VERMILION: f64 = 11.0;
/// Key of the slit's inner edge (where the contact surfaces end inside the mouth).
pub const KEY_SLIT_BACK: f64 = 8.0;

/// The ring parameter at the last key.
pub const U_MAX: f64 = (KEYS.len() - 1) as f64;

/// Monotone cubic Hermite interpolation (Fritsch-Carlson) of channel `ch` at `u` (knots at the
/// integers 0..KEYS.len()).
fn pchip(ch: usize, u: f64) -> f64 {
    let n = KEYS.len();
    let u = u.clamp(0.0, U_MAX);
    let i = (u.floor() as usize).min(n - 2);
    let t = u - i as f64;
    let y = |k: usize| KEYS[k][ch];
    let delta = |k: usize| y(k + 1) - y(k);
    let slope = |k: usize| -> f64 {
        if k == 0 {
            delta(0)
        } else if k == n - 1 {
            delta(n - 2)
        } else {
            let (d0, d1) = (delta(k - 1), delta(k));
            if d0 * d1 <= 0.0 {
                0.0
            } else {
                2.0 / (1.0 / d0 + 1.0 / d1)
            }
        }
    };
    let (y0, y1, m0, m1) = (y(i), y(i + 1), slope(i), slope(i + 1));
    let t2 = t * t;
    let t3 = t2 * t;
    let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
    let h10 = t3 - 2.0 * t2 + t;
    let h01 = -2.0 * t3 + 3.0 * t2;
    let h11 = t3 - t2;
    h00 * y0 + h10 * m0 + h01 * y1 + h11 * m1
}

/// The interpolated channels of the ring at `u`.
#[derive(Debug, Clone, Copy)]
pub struct Ring {
    a: f64,
    yu: f64,
    yl: f64,
    du: f64,
    dl: f64,
    dc: f64,
    p: f64,
    q: f64,
    u: f64,
}

impl Ring {
    /// The ring at parameter `u` (0 ..= [`U_MAX`]).
    pub fn at(u: f64) -> Ring {
        Ring {
            a: pchip(A, u),
            yu: pchip(YU, u),
            yl: pchip(YL, u),
            du: pchip(DU, u),
            dl: pchip(DL, u),
            dc: pchip(DC, u),
            p: pchip(P, u).max(0.05),
            q: pchip(Q, u).max(0.05),
            u,
        }
    }

    /// The skin point of this ring at angle `phi` (radians), design frame, mm.
    pub fn point(&self, phi: f64) -> DVec3 {
        let (s, c) = (libm::sin(phi), libm::cos(phi));
        let upper = s >= 0.0;
        let x = self.a * c;
        // The rays diverge from the star centre, which would lift the corners above the midline:
        // lower the mouth region's sides to keep the mouth line level.
        let side = ((x / 29.2) * (x / 29.2)).min(1.2);
        let level = -CORNER_DROP * side * (1.0 - smoothstep(13.0, 16.0, self.u));
        let y = if upper { self.yu } else { self.yl } * abs_pow(s, self.p) + level;
        let side = if upper { self.du } else { self.dl };
        let delta = self.dc + (side - self.dc) * abs_pow(s, self.q);
        base_point(x, y) + DVec3::Z * delta
    }

    /// The skin colour of this ring (the same all around it).
    pub fn color(&self) -> [u8; 4] {
        const SKIN: [f64; 3] = [0.68, 0.42, 0.31];
        const LIP: [f64; 3] = [0.50, 0.17, 0.16];
        const MUCOSA: [f64; 3] = [0.36, 0.08, 0.09];
        const DEEP: [f64; 3] = [0.10, 0.02, 0.03];
        let u = self.u;
        let c = if u < KEY_SLIT_BACK {
            mix_color(DEEP, MUCOSA, smoothstep(3.0, 6.5, u))
        } else {
            mix_color(MUCOSA, LIP, smoothstep(KEY_SLIT_BACK, KEY_SLIT_FRONT, u))
        };
        let c = mix_color(c, SKIN, smoothstep(11.9, 12.4, u));
        color_bytes(c)
    }
}

/// Frame of the tangent plane at the mouth: `(ex, ey, axis)`, right-handed, `ey` pointing up.
fn mouth_frame() -> (DVec3, DVec3, DVec3) {
    let axis = (DVec3::ZERO - sdf::STAR_CENTRE).normalize();
    let ex = DVec3::X;
    let ey = axis.cross(ex).normalize();
    (ex, ey, axis)
}

/// The base skin point whose direction from the star centre is the azimuthal-equidistant image of
/// the tangent-plane point `(x, y)` (mm).
pub fn base_point(x: f64, y: f64) -> DVec3 {
    let (ex, ey, axis) = mouth_frame();
    let rho = (x * x + y * y).sqrt();
    let dir = if rho < 1e-12 {
        axis
    } else {
        let alpha = rho / MAP_RADIUS;
        axis * libm::cos(alpha) + (ex * (x / rho) + ey * (y / rho)) * libm::sin(alpha)
    };
    let dir = dir.normalize();
    sdf::STAR_CENTRE + dir * sdf::ray_hit(dir)
}

/// The ring parameters of the `rings` rings between the two poles, spaced as described in the
/// module docs. Deterministic; cost: about 3000 x 8 ray casts.
pub fn ring_parameters(rings: usize) -> Vec<f64> {
    const SAMPLES: usize = 3000;
    const PHIS: usize = 8;
    let us: Vec<f64> = (0..=SAMPLES)
        .map(|i| U_MAX * i as f64 / SAMPLES as f64)
        .collect();
    let pts: Vec<[DVec3; PHIS]> = us
        .par_iter()
        .map(|&u| {
            let r = Ring::at(u);
            std::array::from_fn(|j| r.point(std::f64::consts::TAU * j as f64 / PHIS as f64))
        })
        .collect();
    let mut cum = vec![0.0; SAMPLES + 1];
    for i in 0..SAMPLES {
        let step = (0..PHIS)
            .map(|j| (pts[i + 1][j] - pts[i][j]).length())
            .fold(0.0, f64::max);
        let ring_len = |k: usize| -> f64 {
            (0..PHIS)
                .map(|j| (pts[k][(j + 1) % PHIS] - pts[k][j]).length())
                .sum()
        };
        let len = 0.5 * (ring_len(i) + ring_len(i + 1));
        let dens = pchip(DENS, 0.5 * (us[i] + us[i + 1]));
        cum[i + 1] = cum[i] + step * dens / (len + 40.0).sqrt();
    }
    let total = cum[SAMPLES];
    let mut out = Vec::with_capacity(rings);
    let mut i = 0;
    for k in 1..=rings {
        let target = total * k as f64 / (rings + 1) as f64;
        while i + 1 < SAMPLES && cum[i + 1] < target {
            i += 1;
        }
        let span = cum[i + 1] - cum[i];
        let t = if span > 0.0 {
            (target - cum[i]) / span
        } else {
            0.0
        };
        out.push(us[i] + (us[i + 1] - us[i]) * t);
    }
    out
}

/// The skin as a grid of `rings` rings of `columns` vertices (a multiple of 4, so that vertices
/// lie exactly on the midlines and at the corners) plus the two poles. Triangles:
/// `2 * rings * columns`. Returns the mesh and the ring parameters used.
pub(crate) fn build(rings: usize, columns: usize) -> (Builder, Vec<f64>) {
    let us = ring_parameters(rings);
    let phis: Vec<f64> = (0..columns)
        .map(|j| std::f64::consts::TAU * j as f64 / columns as f64)
        .collect();
    let grid: Vec<(Vec<DVec3>, [u8; 4])> = us
        .par_iter()
        .map(|&u| {
            let r = Ring::at(u);
            (phis.iter().map(|&phi| r.point(phi)).collect(), r.color())
        })
        .collect();
    let mut b = Builder::default();
    let first = Ring::at(0.0);
    b.positions.push(first.point(0.0));
    b.colors.push(first.color());
    for (ring, color) in &grid {
        b.positions.extend_from_slice(ring);
        b.colors.extend(std::iter::repeat_n(*color, ring.len()));
    }
    let last = Ring::at(U_MAX);
    b.positions.push(last.point(0.0));
    b.colors.push(last.color());
    let cols = columns as u32;
    let v = |k: usize, j: u32| 1 + k as u32 * cols + j % cols;
    let end = 1 + rings as u32 * cols;
    for j in 0..cols {
        b.triangles.push([0, v(0, j), v(0, j + 1)]);
    }
    for k in 0..rings - 1 {
        for j in 0..cols {
            b.quad(v(k, j), v(k + 1, j), v(k + 1, j + 1), v(k, j + 1));
        }
    }
    for j in 0..cols {
        b.triangles
            .push([v(rings - 1, j), end, v(rings - 1, j + 1)]);
    }
    (b, us)
}
