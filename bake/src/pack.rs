//! Stage 8, **pack**: the [`HeadPack`] value (mesh in the mesh frame and unit, head frame, rig in
//! head-frame mm, metadata) and its bytes, written by `visema_formats::pack::write`.
//!
//! Deterministic: every per-vertex value is computed independently of the thread count, lists
//! are in vertex or triangle order, parameters are sorted, and there is no timestamp.

use visema_formats::pack::{self, HeadFrame, HeadPack, Mesh, Metadata, Rig, RigVertex, SubMesh};

use crate::error::BakeError;
use crate::load::{Part, SourceMesh};

/// Factors below this are written as 0 (they would not move a vertex by a visible amount and
/// only make the rig longer).
pub const FACTOR_EPSILON: f32 = 1e-4;

/// Per-vertex rig values, one entry per mesh vertex.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct VertexRig {
    /// Upper-region factor, [0, 1].
    pub upper: Vec<f32>,
    /// Lower-region factor, [0, 1].
    pub lower: Vec<f32>,
    /// Corner blend, [0, 1].
    pub corner: Vec<f32>,
    /// Side, [-1, 1].
    pub side: Vec<f32>,
    /// Jaw weight, [0, 1].
    pub jaw: Vec<f32>,
}

/// The mesh of the pack: the source without the dropped triangles, parts with their final roles.
pub fn mesh(src: &SourceMesh, parts: &[Part], dropped: &[u32]) -> Mesh {
    let mut drop = vec![false; src.triangle_count()];
    for &t in dropped {
        if let Some(d) = drop.get_mut(t as usize) {
            *d = true;
        }
    }
    let mut indices = Vec::with_capacity(src.indices.len());
    let mut submeshes = Vec::with_capacity(parts.len());
    for p in parts {
        let first_index = indices.len() as u32;
        let t0 = p.first_index as usize / 3;
        let t1 = t0 + p.index_count as usize / 3;
        for t in t0..t1 {
            if !drop.get(t).copied().unwrap_or(false)
                && let Some(ix) = src.indices.get(3 * t..3 * t + 3)
            {
                indices.extend_from_slice(ix);
            }
        }
        submeshes.push(SubMesh {
            name: p.name.clone(),
            role: p.role,
            first_vertex: p.first_vertex,
            vertex_count: p.vertex_count,
            first_index,
            index_count: indices.len() as u32 - first_index,
        });
    }
    Mesh {
        positions: src.positions.clone(),
        normals: src.normals.clone(),
        uvs: src.uvs.clone(),
        indices,
        submeshes,
    }
}

/// The sparse rig vertex list: every vertex with a factor or jaw weight above
/// [`FACTOR_EPSILON`], in increasing index order.
pub fn rig_vertices(v: &VertexRig) -> Vec<RigVertex> {
    let clean = |f: f32| if f >= FACTOR_EPSILON { f.min(1.0) } else { 0.0 };
    let mut out = Vec::new();
    for i in 0..v.jaw.len() {
        let (u, l, j) = (clean(v.upper[i]), clean(v.lower[i]), clean(v.jaw[i]));
        if u == 0.0 && l == 0.0 && j == 0.0 {
            continue;
        }
        out.push(RigVertex {
            index: i as u32,
            upper: u,
            lower: if u > 0.0 { 0.0 } else { l },
            corner: v.corner[i].clamp(0.0, 1.0),
            side: v.side[i].clamp(-1.0, 1.0),
            jaw: j,
        });
    }
    out
}

/// Assembles the pack value.
pub fn assemble(
    mesh: Mesh,
    frame: HeadFrame,
    mut rig: Rig,
    verts: &VertexRig,
    src: &SourceMesh,
    mut params: Vec<(String, String)>,
) -> HeadPack {
    rig.vertices = rig_vertices(verts);
    params.sort();
    params.dedup_by(|a, b| a.0 == b.0);
    HeadPack {
        mesh,
        frame,
        rig,
        language: None,
        meta: Metadata {
            tool: format!("visema-bake {}", env!("CARGO_PKG_VERSION")),
            source_sha256: src.sha256,
            params,
        },
    }
}

/// The pack's bytes (`visema_formats::pack::write`).
pub fn encode(file: &str, pack: &HeadPack) -> Result<Vec<u8>, BakeError> {
    pack::write(pack).map_err(|e| BakeError::Pack {
        file: file.to_string(),
        reason: e.to_string(),
    })
}

/// A vertex to split in two: the copy takes over the vertex's corners in `triangles`.
#[derive(Clone, Debug, PartialEq)]
pub struct Split {
    /// Mesh vertex to copy.
    pub vertex: u32,
    /// Mesh triangle numbers whose corners at `vertex` move to the copy.
    pub triangles: Vec<u32>,
}

/// The source mesh with vertices split (a closed seam opened along the mouth line): each copy
/// is appended at the end of its part's vertex range, later parts shift. Returns the new mesh,
/// its parts, the new index of every old vertex, and the new index of each copy (in `splits`
/// order). Triangles keep their numbers. Cost: O(vertices + indices).
pub fn split_vertices(
    src: &SourceMesh,
    parts: &[Part],
    splits: &[Split],
) -> (SourceMesh, Vec<Part>, Vec<u32>, Vec<u32>) {
    let part_of = |v: u32| {
        parts
            .partition_point(|p| p.first_vertex <= v)
            .saturating_sub(1)
    };
    let mut per_part: Vec<Vec<usize>> = vec![Vec::new(); parts.len()];
    for (k, s) in splits.iter().enumerate() {
        per_part[part_of(s.vertex)].push(k);
    }
    let n = src.positions.len();
    let mut old_to_new = vec![0u32; n];
    let mut copy_index = vec![0u32; splits.len()];
    let mut positions = Vec::with_capacity(n + splits.len());
    let mut normals = Vec::with_capacity(n + splits.len());
    let mut uvs = src
        .uvs
        .as_ref()
        .map(|_| Vec::with_capacity(n + splits.len()));
    let mut new_parts = Vec::with_capacity(parts.len());
    for (k, p) in parts.iter().enumerate() {
        let first = positions.len() as u32;
        for v in p.first_vertex..p.first_vertex + p.vertex_count {
            old_to_new[v as usize] = positions.len() as u32;
            positions.push(src.positions[v as usize]);
            normals.push(src.normals[v as usize]);
            if let (Some(u), Some(su)) = (uvs.as_mut(), src.uvs.as_ref()) {
                u.push(su[v as usize]);
            }
        }
        for &s in &per_part[k] {
            let v = splits[s].vertex as usize;
            copy_index[s] = positions.len() as u32;
            positions.push(src.positions[v]);
            normals.push(src.normals[v]);
            if let (Some(u), Some(su)) = (uvs.as_mut(), src.uvs.as_ref()) {
                u.push(su[v]);
            }
        }
        let mut np = p.clone();
        np.first_vertex = first;
        np.vertex_count = positions.len() as u32 - first;
        new_parts.push(np);
    }
    let mut indices: Vec<u32> = src
        .indices
        .iter()
        .map(|&i| old_to_new[i as usize])
        .collect();
    for (s, split) in splits.iter().enumerate() {
        let from = old_to_new[split.vertex as usize];
        for &t in &split.triangles {
            for i in indices.iter_mut().skip(3 * t as usize).take(3) {
                if *i == from {
                    *i = copy_index[s];
                }
            }
        }
    }
    let out = SourceMesh {
        positions,
        normals,
        uvs,
        indices,
        parts: new_parts.clone(),
        ..src.clone()
    };
    (out, new_parts, old_to_new, copy_index)
}
