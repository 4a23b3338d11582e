//! Per-vertex attributes of pack v2 (`VPOS`, `VTEX`; SPEC.md §B.6): values on a uniform grid,
//! coded in the order the triangles first use the vertices, each predicted from the vertices
//! already coded (the parallelogram across the edge the triangle came over, else a neighbour,
//! else the previous vertex) and the integer residuals range coded.

use alloc::vec;
use alloc::vec::Vec;

use super::connectivity::{EdgeFifo, StreamError};
use super::model::SubMesh;
use super::quant;
use super::range::{Coder, Decoder, UintModel};

/// The largest grid code (2^24 - 1): code differences then fit 25 bits, products of two 50, so
/// the normals' integer arithmetic (SPEC.md §B.7) is exact.
pub const MAX_CODE: u32 = (1 << 24) - 1;

/// A uniform grid over 2 or 3 axes: value `origin + code × step`, codes `0..=max`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Grid {
    /// Axes used: 3 for positions, 2 for texture coordinates (the third's fields are 0).
    pub axes: usize,
    /// The value of code 0 on each axis (the minimum of the values; mesh or UV units).
    pub origin: [f32; 3],
    /// The distance between grid values (same on every axis), > 0.
    pub step: f32,
    /// The largest code on each axis (some value has it; <= [`MAX_CODE`]).
    pub max: [u32; 3],
}

/// Why values cannot go on a grid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GridError {
    /// The values span more than [`MAX_CODE`] steps on `axis`.
    TooManySteps {
        /// The axis.
        axis: usize,
        /// Steps needed.
        steps: f64,
    },
    /// The step is finer than binary32 resolves at the values' magnitude (`magnitude`), so
    /// decoding and re-encoding would not give the same codes.
    StepTooFine {
        /// The largest magnitude of a grid value.
        magnitude: f32,
    },
    /// The step or the origin is not finite (or the step not positive).
    BadStep,
}

impl Grid {
    /// The grid of `values` with `step`: the origin is the per-axis minimum, the codes those of
    /// [`Grid::encode`]. `values` must be finite (`origin` is 0 for none).
    pub fn fit<const N: usize>(values: &[[f32; N]], step: f32) -> Result<Grid, GridError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(GridError::BadStep);
        }
        let mut g = Grid {
            axes: N,
            origin: [0.0; 3],
            step,
            max: [0; 3],
        };
        let mut hi = [0.0f32; 3];
        if let Some(first) = values.first() {
            g.origin[..N].copy_from_slice(first);
            hi[..N].copy_from_slice(first);
        }
        for v in values {
            for a in 0..N {
                g.origin[a] = g.origin[a].min(v[a]);
                hi[a] = hi[a].max(v[a]);
            }
        }
        for (a, &top) in hi.iter().enumerate().take(N) {
            let t = (top as f64 - g.origin[a] as f64) / step as f64;
            if t.is_nan() || t > MAX_CODE as f64 {
                return Err(GridError::TooManySteps { axis: a, steps: t });
            }
            g.max[a] = g.code_on(a, top);
        }
        g.check()?;
        Ok(g)
    }

    /// The grid rules a reader checks: step finite and > 0, origin finite, every
    /// `max <= MAX_CODE`, and the step at least twice the binary32 spacing at the largest
    /// magnitude of a grid value (SPEC.md §B.6), so that decode then encode is the identity
    /// on codes.
    pub fn check(&self) -> Result<(), GridError> {
        if !(self.step.is_finite() && self.step > 0.0) {
            return Err(GridError::BadStep);
        }
        let mut magnitude = 0.0f32;
        for a in 0..self.axes {
            if self.max[a] > MAX_CODE {
                return Err(GridError::TooManySteps {
                    axis: a,
                    steps: self.max[a] as f64,
                });
            }
            let top = self.decode_on(a, self.max[a]);
            if !(self.origin[a].is_finite() && top.is_finite()) {
                return Err(GridError::BadStep);
            }
            magnitude = magnitude.max(self.origin[a].abs()).max(top.abs());
        }
        if (self.step as f64) < 2.0 * quant::f32_spacing(magnitude) {
            return Err(GridError::StepTooFine { magnitude });
        }
        Ok(())
    }

    /// The code of `x` on axis `a`: `round((x - origin) / step)` in binary64, rounding half
    /// away from zero, clamped to `0..=MAX_CODE`.
    fn code_on(&self, a: usize, x: f32) -> u32 {
        let t = (x as f64 - self.origin[a] as f64) / self.step as f64;
        quant::round_half_away(t).clamp(0.0, MAX_CODE as f64) as u32
    }

    /// Axis `a`'s value of code `q`: `f32(origin + q × step)`, the product and the sum in
    /// binary64 (the product is exact: 24 × 24 bits).
    pub fn decode_on(&self, a: usize, q: u32) -> f32 {
        (self.origin[a] as f64 + q as f64 * self.step as f64) as f32
    }

    /// The codes of a value (`N` = the grid's axes), each clamped to `0..=max`.
    pub fn encode<const N: usize>(&self, v: &[f32; N]) -> [u32; 3] {
        let mut q = [0u32; 3];
        for a in 0..N {
            q[a] = self.code_on(a, v[a]).min(self.max[a]);
        }
        q
    }

    /// The value of codes (`N` = the grid's axes).
    pub fn decode<const N: usize>(&self, q: &[u32; 3]) -> [f32; N] {
        core::array::from_fn(|a| self.decode_on(a, q[a]))
    }

    /// Per axis, the largest distance between a value inside the grid's range and its decoded
    /// code: half a step plus half a binary32 spacing at the decoded value (rounded up).
    pub fn error_bound(&self) -> f32 {
        let mut m = 0.0f32;
        for a in 0..self.axes {
            m = m
                .max(self.origin[a].abs())
                .max(self.decode_on(a, self.max[a]).abs());
        }
        ((self.step as f64 / 2.0 + quant::f32_spacing(m) / 2.0) * (1.0 + 1e-6)) as f32
    }
}

/// Which already-coded vertices predict a vertex (SPEC.md §B.6).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Predictor {
    /// The vertex is the third corner of a triangle that came across the edge `a → b` of an
    /// earlier triangle whose third corner is `opposite`: predict `a + b - opposite`.
    Parallelogram {
        /// First corner of the shared edge.
        a: u32,
        /// Second corner of the shared edge.
        b: u32,
        /// The earlier triangle's third corner.
        opposite: u32,
    },
    /// Another corner of the vertex's triangle, already coded.
    Neighbour(u32),
    /// The previously coded vertex (none for the first): a new strip, or a vertex no triangle
    /// uses.
    Previous(Option<u32>),
}

impl Predictor {
    /// The model set of the prediction kind.
    fn kind(self) -> usize {
        match self {
            Predictor::Parallelogram { .. } => 0,
            Predictor::Neighbour(_) => 1,
            Predictor::Previous(_) => 2,
        }
    }

    /// The prediction from per-vertex `values` (clamped per axis to `0..=max`); zeros before
    /// the first vertex.
    pub fn predict(self, values: &[[u32; 3]], max: [u32; 3]) -> [u32; 3] {
        match self {
            Predictor::Parallelogram { a, b, opposite } => {
                let (pa, pb, po) = (
                    values[a as usize],
                    values[b as usize],
                    values[opposite as usize],
                );
                core::array::from_fn(|k| {
                    (pa[k] as i64 + pb[k] as i64 - po[k] as i64).clamp(0, max[k] as i64) as u32
                })
            }
            Predictor::Neighbour(y) | Predictor::Previous(Some(y)) => values[y as usize],
            Predictor::Previous(None) => [0; 3],
        }
    }
}

/// A set of vertices already coded, one bit each.
struct Coded(Vec<u64>);

impl Coded {
    fn new(n: usize) -> Self {
        Coded(vec![0; n.div_ceil(64)])
    }
    fn get(&self, v: u32) -> bool {
        (self.0[v as usize / 64] >> (v % 64)) & 1 != 0
    }
    fn set(&mut self, v: u32) {
        self.0[v as usize / 64] |= 1 << (v % 64);
    }
}

/// Visits every vertex `0..n` once, in the order of SPEC.md §B.6, with its [`Predictor`]:
/// triangle by triangle through each sub-mesh's index range of `indices` (in order;
/// the edge FIFO replayed from empty for each), each corner not visited yet, then the vertices
/// no triangle uses, in increasing order. Every index must be `< n`. Stops at the first error
/// `visit` returns.
pub fn walk<E>(
    submeshes: &[SubMesh],
    indices: &[u32],
    n: usize,
    mut visit: impl FnMut(u32, Predictor) -> Result<(), E>,
) -> Result<(), E> {
    let mut coded = Coded::new(n);
    let mut previous = None;
    for s in submeshes {
        let mut fifo = EdgeFifo::default();
        let first = s.first_index as usize;
        let Some(tris) = indices.get(first..first + s.index_count as usize) else {
            continue;
        };
        for t in tris.chunks_exact(3) {
            let t = [t[0], t[1], t[2]];
            let opposite = fifo.replay(t);
            for k in 0..3 {
                let x = t[k];
                if coded.get(x) {
                    continue;
                }
                let p = match opposite {
                    // The shared edge's corners and the opposite corner belong to an earlier
                    // triangle, so they are coded.
                    Some(o) if k == 2 && coded.get(t[0]) && coded.get(t[1]) && coded.get(o) => {
                        Predictor::Parallelogram {
                            a: t[0],
                            b: t[1],
                            opposite: o,
                        }
                    }
                    _ => match t.iter().find(|&&y| y != x && coded.get(y)) {
                        Some(&y) => Predictor::Neighbour(y),
                        None => Predictor::Previous(previous),
                    },
                };
                visit(x, p)?;
                coded.set(x);
                previous = Some(x);
            }
        }
    }
    for v in 0..n as u32 {
        if !coded.get(v) {
            visit(v, Predictor::Previous(previous))?;
            previous = Some(v);
        }
    }
    Ok(())
}

/// The adaptive models of one attribute stream: per prediction kind and axis.
#[derive(Clone, Debug, Default)]
pub struct AttributeModels {
    residual: [[UintModel; 3]; 3],
}

/// Codes every vertex's codes (`codes[v]`, the first `grid.axes` of each, read by the encoder,
/// written by the decoder) in the order of [`walk`], each as residuals from its prediction.
pub fn code_vertices<C: Coder>(
    c: &mut C,
    m: &mut AttributeModels,
    submeshes: &[SubMesh],
    indices: &[u32],
    grid: &Grid,
    codes: &mut [[u32; 3]],
) -> Result<(), StreamError> {
    let n = codes.len();
    walk(submeshes, indices, n, |x, p| {
        let pred = p.predict(codes, grid.max);
        codes[x as usize] = code_one(c, m, p.kind(), pred, grid, codes[x as usize])?;
        Ok(())
    })
}

fn code_one<C: Coder>(
    c: &mut C,
    m: &mut AttributeModels,
    kind: usize,
    pred: [u32; 3],
    grid: &Grid,
    value: [u32; 3],
) -> Result<[u32; 3], StreamError> {
    let max = grid.max;
    let mut out = [0u32; 3];
    for a in 0..grid.axes {
        let r = m.residual[kind][a].code_signed(c, value[a] as i64 - pred[a] as i64);
        let q = (pred[a] as i64)
            .checked_add(r)
            .filter(|&q| q >= 0 && q <= max[a] as i64);
        out[a] = match q {
            Some(q) => q as u32,
            None => {
                return Err(StreamError {
                    what: "attribute code outside the grid",
                    value: (pred[a] as i64).wrapping_add(r) as u64,
                });
            }
        };
    }
    Ok(out)
}

/// Decodes one attribute stream into `codes` and checks the grid's tightness: on every axis
/// some vertex has code 0 and some has `max` (the writer's grid starts at the minimum and ends
/// at the maximum), so re-writing the decoded values gives the same grid.
pub fn decode_vertices(
    d: &mut Decoder<'_>,
    submeshes: &[SubMesh],
    indices: &[u32],
    grid: &Grid,
    codes: &mut [[u32; 3]],
) -> Result<(), StreamError> {
    let mut m = AttributeModels::default();
    code_vertices(d, &mut m, submeshes, indices, grid, codes)?;
    let max = grid.max;
    StreamError::if_overrun(d, "attribute stream ends early")?;
    if !codes.is_empty() {
        for a in 0..grid.axes {
            let (mut lo, mut hi) = (u32::MAX, 0u32);
            for q in codes.iter() {
                lo = lo.min(q[a]);
                hi = hi.max(q[a]);
            }
            if lo != 0 || hi != max[a] {
                return Err(StreamError {
                    what: "grid not tight: no vertex at the grid's origin or end on an axis",
                    value: a as u64,
                });
            }
        }
    }
    Ok(())
}

/// One sub-mesh holding all of `indices` and `vertices` (for tests).
#[cfg(test)]
pub(crate) fn whole(indices: &[u32], vertices: usize) -> SubMesh {
    SubMesh {
        name: alloc::string::String::new(),
        role: super::model::Role::Skin,
        first_vertex: 0,
        vertex_count: vertices as u32,
        first_index: 0,
        index_count: indices.len() as u32,
    }
}

#[cfg(test)]
mod tests {
    use super::super::range::Encoder;
    use super::*;

    #[test]
    fn a_curved_grid_codes_in_a_few_bits_per_coordinate() {
        // A 60 × 40 patch of a sphere of radius 100 mm, 2 mm apart, on a 0.01 mm grid.
        let (w, h) = (60u32, 40u32);
        let mut pos = Vec::new();
        for j in 0..h {
            for i in 0..w {
                let (u, v) = (i as f64 * 0.02 - 0.6, j as f64 * 0.02 - 0.4);
                pos.push([
                    (100.0 * u.sin() * v.cos()) as f32,
                    (100.0 * v.sin()) as f32,
                    (100.0 * u.cos() * v.cos()) as f32,
                ]);
            }
        }
        // In the order the triangle code's walk gives them (as the writer does).
        let idx = super::super::connectivity::walked_grid(w, h);
        let grid = Grid::fit(&pos, 0.01).unwrap();
        let mut codes: Vec<[u32; 3]> = pos.iter().map(|p| grid.encode(p)).collect();
        let ranges = [whole(&idx, codes.len())];
        let mut e = Encoder::new();
        let mut m = AttributeModels::default();
        code_vertices(&mut e, &mut m, &ranges, &idx, &grid, &mut codes).unwrap();
        let bytes = e.finish();
        let mut back = vec![[0u32; 3]; codes.len()];
        let mut d = Decoder::new(&bytes);
        decode_vertices(&mut d, &ranges, &idx, &grid, &mut back).unwrap();
        assert!(d.exhausted_exactly());
        assert_eq!(back, codes);
        let bits = 8.0 * bytes.len() as f64 / (3 * codes.len()) as f64;
        eprintln!("{bits:.2} bits per coordinate");
        // Delta coding would need about 10 bits per coordinate here (2 mm / 0.01 mm).
        assert!(bits < 6.0, "{bits} bits per coordinate");
        for (p, q) in pos.iter().zip(&back) {
            let r: [f32; 3] = grid.decode(q);
            for a in 0..3 {
                assert!((p[a] - r[a]).abs() <= grid.error_bound(), "{p:?} {r:?}");
            }
        }
    }

    #[test]
    fn grid_decode_then_encode_is_identity() {
        let g = Grid::fit(&[[-0.123f32, 1.5, 0.2], [0.2, 1.75, 0.31]], 1e-5).unwrap();
        assert_eq!(g.max, [32300, 25000, 11000]);
        for q in (0..=32300u32).step_by(7) {
            let v = [q, q.min(25000), q.min(11000)];
            assert_eq!(g.encode(&g.decode::<3>(&v)), v);
        }
        // Far from the origin a 10 µm step is finer than f32: refused.
        assert!(matches!(
            Grid::fit(&[[1000.0f32], [1000.1]], 1e-5),
            Err(GridError::StepTooFine { .. })
        ));
        assert!(matches!(
            Grid::fit(&[[0.0f32], [200.0]], 1e-5),
            Err(GridError::TooManySteps { .. })
        ));
    }
}
