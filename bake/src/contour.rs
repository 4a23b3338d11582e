//! The mouth contour of a mouth that is a **hole** in the skin (scans, and face templates whose
//! lips end at an inner-lip boundary): the medial line between the lips, in the frontal plane,
//! from a constrained Delaunay triangulation (spade).
//!
//! ## Method
//! 1. The boundary edges (used by one skin triangle) of the welded skin near the mouth are
//!    linked into closed loops; only loops of manifold boundary vertices count.
//! 2. The mouth's loop is the one that spans the midline at the traced mouth height: its
//!    lateral extent contains the midline, it passes within a lip height of the traced line on
//!    the midline, it is wider than tall, and between 12 and 140 mm wide (a nostril, an eye or
//!    the mesh's outer border are not).
//! 3. Its lateral extremes (head frame x) are the **corners**; between them the loop splits into
//!    the upper chain (higher on average) and the lower chain.
//! 4. Both chains are projected to the frontal plane (x, z) as one polygon and triangulated
//!    with the polygon's edges as constraints. Every interior edge that joins the upper chain to
//!    the lower one, more vertical than slanted (a rung), crosses the gap between the lips; its
//!    midpoint lies on the **medial line**. Columns without a rung take the middle of the two
//!    chains' facing points there.
//!    The medial line's height is averaged per 0.5 mm of x and interpolated linearly, then runs
//!    into the corners.
//!
//! The medial line lies between the inner-lip borders however the lips curl inwards behind the
//! front, so the mesh edges of one lip do not cross it (the frontal crease of touching lips can
//! sit lower or higher than the hole behind it). When the frontal projection of the loop is not
//! a simple polygon (conflicting constraints), the chains are sampled per column instead (the
//! middle of the lowest upper-chain and highest lower-chain points near each x).
//!
//! Cost: O(t log t) over the skin triangles near the mouth (edge sort), O(l log l) for the CDT
//! of a loop of l vertices.

use glam::Vec3;
use spade::{ConstrainedDelaunayTriangulation, HasPosition, Point2, Triangulation};

use crate::topology::Topology;

/// A vertex of the projected loop: its frontal position and which chain it is on.
#[derive(Clone, Copy, Debug)]
struct Tagged {
    p: Point2<f64>,
    /// 0 upper chain, 1 lower chain, 2 corner.
    chain: u8,
}

impl HasPosition for Tagged {
    type Scalar = f64;
    fn position(&self) -> Point2<f64> {
        self.p
    }
}

/// The mouth hole's medial line and corners (working coordinates, mm).
#[derive(Clone, Debug, PartialEq)]
pub struct HoleContour {
    /// The medial line from the left (-x) corner to the right (+x) corner: `(x, z)` every
    /// [`crate::mouthline::TRACE_STEP_MM`] or so, corners included.
    pub medial: Vec<(f32, f32)>,
    /// Height of the hole (upper chain minus lower chain) at each medial point, mm (>= 0).
    pub gap: Vec<f32>,
    /// Left (-x) corner of the hole, a boundary vertex position.
    pub left: Vec3,
    /// Right (+x) corner of the hole.
    pub right: Vec3,
    /// Welded boundary vertices of the loop.
    pub loop_len: usize,
    /// Interior CDT edges across the gap that gave the medial line (0 when the chains were
    /// sampled per column instead).
    pub cdt_edges: usize,
}

/// Where to look: the traced line on the midline.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HoleSeed {
    /// Midline x, mm.
    pub x_mid: f32,
    /// Height of the traced line on the midline, mm.
    pub z_mid: f32,
    /// The larger lip height (P1 or P3 from the line), mm.
    pub lip: f32,
}

/// Finds the mouth hole among the skin triangles `tris` (mesh triangle numbers) and its medial
/// line. `None` when the mouth is not a hole (closed, filled or slit into a cavity).
pub fn find(
    topo: &Topology,
    indices: &[u32],
    tris: &[u32],
    seed: &HoleSeed,
) -> Option<HoleContour> {
    // 1. Boundary edges near the mouth. Triangles are kept in a box around the seed; the box's
    // own cut makes boundary edges too, but those loops touch the box and are rejected.
    let (bx, bz) = (90.0f32, 45.0f32);
    let near = |p: Vec3| (p.x - seed.x_mid).abs() < bx && (p.z - seed.z_mid).abs() < bz;
    let mut edges: Vec<u64> = Vec::new();
    for &t in tris {
        let base = t as usize * 3;
        let Some(ix) = indices.get(base..base + 3) else {
            continue;
        };
        let w = [0, 1, 2].map(|k| topo.weld.get(ix[k] as usize).copied().unwrap_or(0));
        if w[0] == w[1] || w[1] == w[2] || w[0] == w[2] {
            continue;
        }
        let c = (topo.pos[w[0] as usize] + topo.pos[w[1] as usize] + topo.pos[w[2] as usize]) / 3.0;
        if !near(c) {
            continue;
        }
        for k in 0..3 {
            let (a, b) = (w[k], w[(k + 1) % 3]);
            edges.push(((a.min(b) as u64) << 32) | a.max(b) as u64);
        }
    }
    edges.sort_unstable();
    let mut boundary: Vec<(u32, u32)> = Vec::new();
    let mut k = 0;
    while k < edges.len() {
        let mut n = 1;
        while k + n < edges.len() && edges[k + n] == edges[k] {
            n += 1;
        }
        if n == 1 {
            boundary.push(((edges[k] >> 32) as u32, (edges[k] & 0xffff_ffff) as u32));
        }
        k += n;
    }
    if boundary.is_empty() {
        return None;
    }
    // Adjacency of the boundary vertices (sorted: deterministic walks).
    let mut ends: Vec<(u32, u32)> = boundary
        .iter()
        .flat_map(|&(a, b)| [(a, b), (b, a)])
        .collect();
    ends.sort_unstable();
    let nbrs = |v: u32| -> &[(u32, u32)] {
        let s = ends.partition_point(|e| e.0 < v);
        let e = ends.partition_point(|e| e.0 <= v);
        &ends[s..e]
    };
    // 2. Closed loops of manifold vertices.
    let mut seen: Vec<u32> = Vec::new();
    let mut best: Option<(f32, Vec<u32>)> = None;
    for &(start, _) in &ends {
        if seen.binary_search(&start).is_ok() || nbrs(start).len() != 2 {
            continue;
        }
        let mut lp = vec![start];
        let (mut prev, mut cur) = (start, nbrs(start)[0].1);
        let closed = loop {
            if cur == start {
                break true;
            }
            let nb = nbrs(cur);
            if nb.len() != 2 || lp.len() > 100_000 {
                break false;
            }
            lp.push(cur);
            let next = if nb[0].1 == prev { nb[1].1 } else { nb[0].1 };
            prev = cur;
            cur = next;
        };
        for &v in &lp {
            if let Err(i) = seen.binary_search(&v) {
                seen.insert(i, v);
            }
        }
        if !closed || lp.len() < 6 {
            continue;
        }
        let pts: Vec<Vec3> = lp.iter().map(|&v| topo.pos[v as usize]).collect();
        let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
        for p in &pts {
            lo = lo.min(*p);
            hi = hi.max(*p);
        }
        let touches_box = lo.x <= seed.x_mid - bx + 2.0
            || hi.x >= seed.x_mid + bx - 2.0
            || lo.z <= seed.z_mid - bz + 2.0
            || hi.z >= seed.z_mid + bz - 2.0;
        let (w, h) = (hi.x - lo.x, hi.z - lo.z);
        if touches_box
            || !(12.0..=140.0).contains(&w)
            || w < 1.2 * h
            || lo.x >= seed.x_mid - 3.0
            || hi.x <= seed.x_mid + 3.0
        {
            continue;
        }
        // Distance of the seed to the loop's points near the midline, vertically.
        let d = pts
            .iter()
            .filter(|p| (p.x - seed.x_mid).abs() < 0.15 * w)
            .map(|p| (p.z - seed.z_mid).abs())
            .fold(f32::INFINITY, f32::min);
        let inside = lo.z - seed.lip <= seed.z_mid && seed.z_mid <= hi.z + seed.lip;
        if !inside || d > 2.0 * seed.lip.max(3.0) {
            continue;
        }
        if best.as_ref().is_none_or(|(bd, _)| d < *bd) {
            best = Some((d, lp));
        }
    }
    let (_, lp) = best?;
    medial_of_loop(topo, &lp)
}

/// Splits the loop at its lateral extremes and computes the medial line (module docs, 3-4).
fn medial_of_loop(topo: &Topology, lp: &[u32]) -> Option<HoleContour> {
    let pts: Vec<Vec3> = lp.iter().map(|&v| topo.pos[v as usize]).collect();
    let n = pts.len();
    let arg = |f: &dyn Fn(f32, f32) -> bool| {
        (0..n).fold(0usize, |b, k| if f(pts[k].x, pts[b].x) { k } else { b })
    };
    let il = arg(&|a, b| a < b);
    let ir = arg(&|a, b| a > b);
    if il == ir {
        return None;
    }
    // The two chains from the left corner to the right one (corners excluded).
    let walk = |step: usize| -> Vec<usize> {
        let mut out = Vec::new();
        let mut k = (il + step) % n;
        while k != ir {
            out.push(k);
            k = (k + step) % n;
        }
        out
    };
    let a = walk(1);
    let b = walk(n - 1);
    if a.is_empty() || b.is_empty() {
        return None;
    }
    let mean_z = |c: &[usize]| c.iter().map(|&k| pts[k].z).sum::<f32>() / c.len() as f32;
    let (upper, lower) = if mean_z(&a) >= mean_z(&b) {
        (a, b)
    } else {
        (b, a)
    };
    let (left, right) = (pts[il], pts[ir]);
    // Polygon: left corner, upper chain left to right, right corner, lower chain right to left.
    let tag = |k: usize, chain: u8| Tagged {
        p: Point2::new(pts[k].x as f64, pts[k].z as f64),
        chain,
    };
    let polygon = |up: &[usize], dn: &[usize]| -> Vec<Tagged> {
        let mut poly: Vec<Tagged> = Vec::with_capacity(up.len() + dn.len() + 2);
        poly.push(tag(il, 2));
        poly.extend(up.iter().map(|&k| tag(k, 0)));
        poly.push(tag(ir, 2));
        poly.extend(dn.iter().map(|&k| tag(k, 1)));
        poly
    };
    let triangulate = |poly: &[Tagged]| {
        let m = poly.len();
        let cons: Vec<[usize; 2]> = (0..m).map(|k| [k, (k + 1) % m]).collect();
        let mut conflicts = 0usize;
        let cdt = ConstrainedDelaunayTriangulation::<Tagged>::try_bulk_load_cdt(
            poly.to_vec(),
            cons,
            |_| conflicts += 1,
        )
        .ok();
        (cdt, conflicts)
    };
    // Scans fold the lip borders near the corners; when the projection is not simple, the
    // chains are made x-monotone (points that step back in x dropped) and tried again.
    let mut poly = polygon(&upper, &lower);
    let (mut cdt, mut conflicts) = triangulate(&poly);
    if conflicts > 0 {
        let monotone = |c: &[usize], forward: bool| -> Vec<usize> {
            let mut out: Vec<usize> = Vec::new();
            let mut last = if forward { left.x } else { right.x };
            for &k in c {
                let x = pts[k].x;
                if (forward && x > last) || (!forward && x < last) {
                    out.push(k);
                    last = x;
                }
            }
            out
        };
        let (mu, ml) = (monotone(&upper, true), monotone(&lower, false));
        poly = polygon(&mu, &ml);
        (cdt, conflicts) = triangulate(&poly);
    }
    let m = poly.len();
    let step = 0.5f32;
    let nb = (((right.x - left.x) / step).ceil() as usize).max(1);
    let bin = |x: f32| (((x - left.x) / step) as usize).min(nb - 1);
    let mut acc = vec![(0.0f64, 0usize); nb];
    let mut cdt_edges = 0usize;
    let in_poly = |x: f64, z: f64| {
        // Even-odd rule on the polygon.
        let mut inside = false;
        for k in 0..m {
            let (p, q) = (poly[k].p, poly[(k + 1) % m].p);
            if (p.y > z) != (q.y > z) {
                let t = (z - p.y) / (q.y - p.y);
                if x < p.x + t * (q.x - p.x) {
                    inside = !inside;
                }
            }
        }
        inside
    };
    if let (Some(cdt), 0) = (&cdt, conflicts) {
        for e in cdt.undirected_edges() {
            if cdt.is_constraint_edge(e.fix()) {
                continue;
            }
            let [va, vb] = e.vertices();
            let (ca, cb) = (va.data().chain, vb.data().chain);
            if !((ca == 0 && cb == 1) || (ca == 1 && cb == 0)) {
                continue;
            }
            let (pa, pb) = (va.position(), vb.position());
            let (mx, mz) = (0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y));
            // Only rungs across the gap (more vertical than slanted): a diagonal's midpoint
            // mixes the two borders' heights at different x.
            if (pa.x - pb.x).abs() > 0.5 * (pa.y - pb.y).abs() || !in_poly(mx, mz) {
                continue;
            }
            cdt_edges += 1;
            let s = &mut acc[bin(mx as f32)];
            s.0 += mz;
            s.1 += 1;
        }
    }
    // Per-column chain envelopes: the gap's height, and the fallback medial line.
    let mut up_min = vec![f32::INFINITY; nb];
    let mut dn_max = vec![f32::NEG_INFINITY; nb];
    for &k in &upper {
        let i = bin(pts[k].x);
        up_min[i] = up_min[i].min(pts[k].z);
    }
    for &k in &lower {
        let i = bin(pts[k].x);
        dn_max[i] = dn_max[i].max(pts[k].z);
    }
    // Columns without a rung (none in the CDT there, or no CDT) take the chains' envelope.
    {
        for i in 0..nb {
            if acc[i].1 == 0 && up_min[i].is_finite() && dn_max[i].is_finite() {
                acc[i] = (0.5 * (up_min[i] + dn_max[i]) as f64, 1);
            }
        }
    }
    let mut knots: Vec<(f32, f32)> = vec![(left.x, left.z)];
    for (i, s) in acc.iter().enumerate() {
        if s.1 > 0 {
            let x = left.x + (i as f32 + 0.5) * step;
            knots.push((x, (s.0 / s.1 as f64) as f32));
        }
    }
    knots.push((right.x, right.z));
    if knots.len() < 4 {
        return None;
    }
    // Resample on a regular x grid (0.25 mm).
    let ds = crate::mouthline::TRACE_STEP_MM;
    let count = (((right.x - left.x) / ds).round() as usize).max(2);
    let chain_z = |chain: &[usize], x: f32, up: bool| -> Option<f32> {
        // The chain's height near x: its lowest (upper) or highest (lower) point within 1 mm.
        let it = chain
            .iter()
            .map(|&k| pts[k])
            .filter(|p| (p.x - x).abs() <= 1.0)
            .map(|p| p.z);
        if up {
            it.reduce(f32::min)
        } else {
            it.reduce(f32::max)
        }
    };
    let mut medial = Vec::with_capacity(count + 1);
    let mut gap = Vec::with_capacity(count + 1);
    let mut j = 0usize;
    for s in 0..=count {
        let x = left.x + (right.x - left.x) * s as f32 / count as f32;
        while j + 2 < knots.len() && knots[j + 1].0 < x {
            j += 1;
        }
        let (a, b) = (knots[j], knots[j + 1]);
        let t = if b.0 > a.0 {
            ((x - a.0) / (b.0 - a.0)).clamp(0.0, 1.0)
        } else {
            0.0
        };
        let z = a.1 + t * (b.1 - a.1);
        medial.push((x, z));
        let g = match (chain_z(&upper, x, true), chain_z(&lower, x, false)) {
            (Some(u), Some(d)) => (u - d).max(0.0),
            _ => 0.0,
        };
        gap.push(g);
    }
    Some(HoleContour {
        medial,
        gap,
        left,
        right,
        loop_len: n,
        cdt_edges,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A flat face (y = 0) with an elliptic mouth hole 50 x 8 mm, rings of vertices around it.
    fn holed_face() -> (Topology, Vec<u32>, Vec<u32>) {
        let (na, nr) = (64usize, 10usize);
        let mut pos = Vec::new();
        for r in 0..nr {
            let s = 1.0 + r as f32 * 0.4;
            for a in 0..na {
                let t = a as f32 / na as f32 * std::f32::consts::TAU;
                // Tilted a little so the line is not flat: z rises with x.
                let (x, z) = (25.0 * s * t.cos(), 4.0 * s * t.sin());
                pos.push(Vec3::new(x, 0.0, z + 0.05 * x));
            }
        }
        let mut idx = Vec::new();
        for r in 0..nr - 1 {
            for a in 0..na {
                let (i0, i1) = ((r * na + a) as u32, (r * na + (a + 1) % na) as u32);
                let (j0, j1) = (i0 + na as u32, i1 + na as u32);
                idx.extend([i0, j0, i1, i1, j0, j1]);
            }
        }
        let tris: Vec<u32> = (0..(idx.len() / 3) as u32).collect();
        (Topology::build(&pos, &idx, &tris), idx, tris)
    }

    #[test]
    fn medial_line_of_an_elliptic_hole_runs_corner_to_corner_through_its_middle() {
        let (topo, idx, tris) = holed_face();
        let seed = HoleSeed {
            x_mid: 0.0,
            z_mid: 0.0,
            lip: 5.0,
        };
        let c = find(&topo, &idx, &tris, &seed).expect("the hole is found");
        assert_eq!(c.loop_len, 64);
        // Co-circular rungs of a symmetric ellipse: the CDT may pick either diagonal.
        assert!(c.cdt_edges > 0, "{}", c.cdt_edges);
        assert!((c.left.x + 25.0).abs() < 1e-3 && (c.right.x - 25.0).abs() < 1e-3);
        // The middle of an ellipse tilted by z += 0.05 x is z = 0.05 x.
        // Within 0.3 mm in the middle; near the corners, where the triangulation fans out
        // from the corner and joins points of the two borders at different x, the binned
        // edge midpoints drift (up to a third of the hole's height there; a known limit).
        for &(x, z) in &c.medial {
            let gap = 8.0 * (1.0 - (x / 25.0).powi(2)).max(0.0).sqrt();
            let tol = if x.abs() < 20.0 {
                0.3
            } else {
                0.35 * gap + 0.1
            };
            assert!((z - 0.05 * x).abs() < tol, "x {x} z {z} tol {tol}");
        }
        let mid = c.medial.len() / 2;
        assert!((c.gap[mid] - 8.0).abs() < 0.5, "{}", c.gap[mid]);
    }

    #[test]
    fn no_hole_near_the_seed_gives_none() {
        let (topo, idx, tris) = holed_face();
        let seed = HoleSeed {
            x_mid: 0.0,
            z_mid: 30.0,
            lip: 3.0,
        };
        assert!(find(&topo, &idx, &tris, &seed).is_none());
    }
}
