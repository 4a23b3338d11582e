//! Mesh connectivity: vertices welded by position (files split vertices at UV and normal seams;
//! the skin is one surface across them) and a compressed adjacency of the welded vertices.
//!
//! Cost: O(n log n) sort for the weld, O(t log t) for the adjacency; deterministic.

use glam::Vec3;
use rayon::prelude::*;

/// Welded connectivity of a set of triangles.
pub struct Topology {
    /// Welded id of each mesh vertex (`u32::MAX` for vertices of no listed triangle... never:
    /// every vertex gets an id, shared with the vertices at the same position).
    pub weld: Vec<u32>,
    /// Number of welded ids.
    pub count: usize,
    /// Representative position of each welded id (working coordinates).
    pub pos: Vec<Vec3>,
    /// CSR offsets into `adj` per welded id (`count + 1` entries).
    pub offsets: Vec<u32>,
    /// Neighbour welded ids, sorted per vertex, no duplicates.
    pub adj: Vec<u32>,
}

impl Topology {
    /// Welds all `work` positions (bitwise-equal positions share an id) and links the triangles
    /// `tris` (mesh triangle numbers) of `indices`.
    pub fn build(work: &[Vec3], indices: &[u32], tris: &[u32]) -> Topology {
        let mut order: Vec<u32> = (0..work.len() as u32).collect();
        let key = |i: u32| {
            let p = work[i as usize];
            // +0.0 and -0.0 are the same point.
            let b = |c: f32| if c == 0.0 { 0u32 } else { c.to_bits() };
            (b(p.x), b(p.y), b(p.z), i)
        };
        order.par_sort_unstable_by_key(|&i| key(i));
        let mut weld = vec![0u32; work.len()];
        let mut pos = Vec::new();
        let mut last: Option<(u32, u32, u32)> = None;
        for &i in &order {
            let (x, y, z, _) = key(i);
            if last != Some((x, y, z)) {
                pos.push(work[i as usize]);
                last = Some((x, y, z));
            }
            weld[i as usize] = (pos.len() - 1) as u32;
        }
        let count = pos.len();
        let mut edges: Vec<(u32, u32)> = Vec::with_capacity(tris.len() * 6);
        for &t in tris {
            let base = t as usize * 3;
            let Some(ix) = indices.get(base..base + 3) else {
                continue;
            };
            let w: Vec<u32> = ix
                .iter()
                .map(|&i| weld.get(i as usize).copied().unwrap_or(0))
                .collect();
            for k in 0..3 {
                let (a, b) = (w[k], w[(k + 1) % 3]);
                if a != b {
                    edges.push((a, b));
                    edges.push((b, a));
                }
            }
        }
        edges.par_sort_unstable();
        edges.dedup();
        let mut offsets = vec![0u32; count + 1];
        for &(a, _) in &edges {
            offsets[a as usize + 1] += 1;
        }
        for k in 0..count {
            offsets[k + 1] += offsets[k];
        }
        let adj = edges.into_iter().map(|(_, b)| b).collect();
        Topology {
            weld,
            count,
            pos,
            offsets,
            adj,
        }
    }

    /// Neighbours of welded id `w`.
    pub fn neighbours(&self, w: u32) -> &[u32] {
        let s = self.offsets.get(w as usize).copied().unwrap_or(0) as usize;
        let e = self.offsets.get(w as usize + 1).copied().unwrap_or(0) as usize;
        self.adj.get(s..e).unwrap_or(&[])
    }
}
