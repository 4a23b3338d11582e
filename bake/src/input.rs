//! Bake stage **input check**: a [`SourceMesh`] is checked at the door, so that no later stage
//! indexes out of range whatever a caller put in its public fields.
//!
//! The loader always builds meshes that pass; the check is for meshes built in code. It asks
//! what the head pack will ask of the mesh (formats/SPEC.md), and what the stages rely on:
//!
//! * at least one triangle, no more than [`MAX_VERTICES`] vertices and [`MAX_TRIANGLES`]
//!   triangles, and a whole number of triangles;
//! * one normal per vertex, and one texture coordinate per vertex when there are any;
//! * parts that cover the vertices and the indices in order, without gaps or overlaps, each with
//!   a whole number of triangles whose indices lie in the part's own vertex range;
//! * finite positions and texture coordinates;
//! * unit normals as the pack stores them (formats/SPEC.md, content rules): each component
//!   within `1 + 1e-5` of zero and `|x² + y² + z² - 1| <= 0.02`.
//!
//! Cost: one pass over the arrays.

use crate::error::BakeError;
use crate::load::{MAX_TRIANGLES, MAX_VERTICES, SourceMesh};

/// Largest `|length² - 1|` of a normal (the pack writer's rule).
pub const NORMAL_LEN2_TOLERANCE: f32 = 0.02;
/// How far past 1 a normal's component may be (the pack writer's rule).
pub const NORMAL_COMPONENT_SLACK: f32 = 1e-5;

/// True for a normal the pack can store (finite, unit within the tolerances above).
fn is_unit(n: [f32; 3]) -> bool {
    let len2 = n[0] * n[0] + n[1] * n[1] + n[2] * n[2];
    n.iter().all(|c| c.abs() <= 1.0 + NORMAL_COMPONENT_SLACK)
        && (len2 - 1.0).abs() <= NORMAL_LEN2_TOLERANCE
}

/// Checks `src` (rules in the module docs); the error names `src.name` and the first problem.
pub fn check(src: &SourceMesh) -> Result<(), BakeError> {
    let file = src.name.as_str();
    let invalid = |reason: String| BakeError::InvalidMesh {
        file: file.to_string(),
        reason,
    };
    let (n, n_idx) = (src.positions.len(), src.indices.len());
    if n_idx == 0 {
        return Err(BakeError::NoTriangles {
            file: file.to_string(),
        });
    }
    if n > MAX_VERTICES || n_idx / 3 > MAX_TRIANGLES {
        return Err(BakeError::TooLarge {
            file: file.to_string(),
            reason: format!(
                "{n} vertices and {} triangles (at most {MAX_VERTICES} and {MAX_TRIANGLES})",
                n_idx / 3
            ),
        });
    }
    if !n_idx.is_multiple_of(3) {
        return Err(invalid(format!(
            "{n_idx} indices are not a whole number of triangles"
        )));
    }
    if src.normals.len() != n {
        return Err(invalid(format!(
            "{} normals for {n} vertices",
            src.normals.len()
        )));
    }
    if let Some(uvs) = &src.uvs
        && uvs.len() != n
    {
        return Err(invalid(format!(
            "{} texture coordinates for {n} vertices",
            uvs.len()
        )));
    }
    if src.parts.is_empty() {
        return Err(invalid("no parts".to_string()));
    }
    let (mut next_vertex, mut next_index) = (0u64, 0u64);
    for p in &src.parts {
        let name = &p.name;
        if p.first_vertex as u64 != next_vertex || p.first_index as u64 != next_index {
            return Err(invalid(format!(
                "part {name:?} starts at vertex {} and index {}, not at {next_vertex} and {next_index} where the part before it ends",
                p.first_vertex, p.first_index
            )));
        }
        if !p.index_count.is_multiple_of(3) {
            return Err(invalid(format!(
                "part {name:?} has {} indices, not a whole number of triangles",
                p.index_count
            )));
        }
        next_vertex += p.vertex_count as u64;
        next_index += p.index_count as u64;
        if next_vertex > n as u64 || next_index > n_idx as u64 {
            return Err(invalid(format!(
                "part {name:?} ends at vertex {next_vertex} and index {next_index}, past the mesh's {n} vertices and {n_idx} indices"
            )));
        }
        let (v0, v1) = (p.first_vertex, p.first_vertex + p.vertex_count);
        let ix = &src.indices[p.first_index as usize..next_index as usize];
        if let Some(k) = ix.iter().position(|&i| i < v0 || i >= v1) {
            return Err(invalid(format!(
                "part {name:?}: triangle {} uses vertex {}, outside the part's vertices {v0}..{v1}",
                (p.first_index as usize + k) / 3,
                ix[k]
            )));
        }
        let positions = &src.positions[v0 as usize..v1 as usize];
        if let Some(k) = positions
            .iter()
            .position(|q| !q.iter().all(|c| c.is_finite()))
        {
            return Err(BakeError::NonFinite {
                file: file.to_string(),
                part: name.clone(),
                vertex: k,
            });
        }
    }
    if next_vertex != n as u64 || next_index != n_idx as u64 {
        return Err(invalid(format!(
            "the parts cover {next_vertex} of {n} vertices and {next_index} of {n_idx} indices"
        )));
    }
    if let Some(v) = src.normals.iter().position(|&n| !is_unit(n)) {
        let n = src.normals[v];
        return Err(invalid(format!(
            "the normal of vertex {v} ({}, {}, {}) is not of unit length",
            n[0], n[1], n[2]
        )));
    }
    if let Some(v) = src
        .uvs
        .iter()
        .flatten()
        .position(|q| !q.iter().all(|c| c.is_finite()))
    {
        return Err(invalid(format!(
            "the texture coordinate of vertex {v} is NaN or infinite"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit::two_parts;

    /// Why `check` refuses the two-part sample mesh changed by `edit`.
    fn reason(edit: impl FnOnce(&mut SourceMesh)) -> String {
        let mut m = two_parts();
        edit(&mut m);
        let e = check(&m).unwrap_err().to_string();
        assert!(e.starts_with("m.obj: "), "{e}");
        e
    }

    #[test]
    fn a_loaded_mesh_passes() {
        let m = two_parts();
        assert_eq!(m.parts.len(), 2);
        check(&m).unwrap();
    }

    /// One edit of the sample mesh per row, and what `check`'s refusal must say.
    type Refusals<'a> = [(&'a dyn Fn(&mut SourceMesh), &'a str)];

    #[track_caller]
    fn assert_refused(cases: &Refusals<'_>) {
        for (row, (edit, says)) in cases.iter().enumerate() {
            let e = reason(edit);
            assert!(e.contains(says), "row {row}: {e:?} does not say {says:?}");
        }
    }

    #[test]
    fn part_ranges_must_follow_each_other_and_cover_the_mesh() {
        assert_refused(&[
            (&|m| m.parts[1].first_vertex = 3, "not at 4 and 6"),
            (
                &|m| m.parts[1].vertex_count = 4,
                "past the mesh's 7 vertices",
            ),
            (&|m| _ = m.parts.pop(), "cover 4 of 7 vertices"),
            (&|m| m.parts[0].index_count = 4, "not a whole number"),
            (&|m| m.parts.clear(), "no parts"),
        ]);
    }

    #[test]
    fn indices_must_stay_in_their_part() {
        assert_refused(&[
            // Triangle 2 (part b) uses vertex 2 of part a.
            (&|m| m.indices[7] = 2, "\"b\": triangle 2 uses vertex 2"),
            (&|m| m.indices[8] = 99, "vertex 99"),
            (&|m| _ = m.indices.pop(), "8 indices"),
            (&|m| m.indices.clear(), "no triangles"),
        ]);
    }

    #[test]
    fn arrays_must_match_and_be_finite() {
        assert_refused(&[
            (&|m| _ = m.normals.pop(), "6 normals for 7 vertices"),
            (
                &|m| m.uvs = Some(vec![[0.0; 2]; 3]),
                "3 texture coordinates",
            ),
            (&|m| m.positions[5][1] = f32::NAN, "vertex 1 of part \"b\""),
            (
                &|m| m.uvs = Some(vec![[0.0, f32::NAN]; 7]),
                "texture coordinate of vertex 0",
            ),
        ]);
        for bad in [
            [f32::INFINITY, 0.0, 0.0],
            [0.0; 3],
            [0.0, 0.5, 0.0],
            [1.005, 0.0, 0.0],
        ] {
            let e = reason(|m| m.normals[2] = bad);
            assert!(
                e.contains("normal of vertex 2") && e.contains("unit"),
                "{e}"
            );
        }
        // Within the tolerance (length² 1.0096): kept.
        let mut m = two_parts();
        m.normals[2] = [0.0, 0.6, 0.806];
        check(&m).unwrap();
    }
}
