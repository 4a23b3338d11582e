//! The semantic rules of SPEC.md ("Validation"), shared by the writer (on its input) and the
//! reader (on the decoded pack), so that whatever the writer accepts a reader accepts too.

use super::error::Invalid;
use super::model::{HeadFrame, HeadPack, Mesh, Metadata, Rig};

/// Who is checking: the reader allows the normal-length tolerance to absorb quantization error.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Stage {
    Write,
    Read,
}

/// Largest |length² - 1| of a normal the writer accepts (length within about 1 ± 0.01).
const NORMAL_LEN2_TOL_WRITE: f32 = 0.02;
/// The reader's tolerance: the writer's plus the largest change quantization can make (< 6e-5).
const NORMAL_LEN2_TOL_READ: f32 = 0.0201;
/// Components of a normal may exceed 1 in magnitude by this much (rounding of normalisation).
const NORMAL_COMPONENT_SLACK: f32 = 1e-5;
/// Tolerance of the rotation's orthonormality, per element of `R Rᵀ - I`, and of `det R - 1`.
pub(crate) const ROTATION_TOL: f32 = 1e-3;

fn limit(what: &'static str, count: usize) -> Result<(), Invalid> {
    if count as u64 > u32::MAX as u64 {
        return Err(Invalid::TooMany {
            what,
            count,
            limit: u32::MAX as u64,
        });
    }
    Ok(())
}

/// All rules, in the order the reader meets the sections.
pub(crate) fn check(pack: &HeadPack, stage: Stage) -> Result<(), Invalid> {
    check_mesh(&pack.mesh, stage)?;
    check_frame(&pack.frame)?;
    check_rig(&pack.rig, pack.mesh.positions.len())?;
    check_meta(&pack.meta)?;
    Ok(())
}

/// The rules a v2 read still applies once its stages have decoded `pack`, in [`check`]'s order:
/// the normals (the `VNRM` corrections can make any octahedral normal), the frame, the rig
/// (landmarks, points, vertex order and factors) and the limits. The other rules of
/// [`check_mesh`] and [`check_meta`] hold by construction of the v2 decoders (`PackView::meta`
/// refuses unsorted keys at their offset; its lengths are u32), so the read does not pay for them
/// (in code, which the wasm runtime's size budget counts, nor in time): positions and texture
/// coordinates are codes on a checked grid (finite), every array has one entry per vertex,
/// `PackLayout::submeshes` builds contiguous sub-meshes of whole triangles covering the mesh,
/// and the index stream refuses an index outside its sub-mesh. Debug builds (the tests) run
/// [`check`] too and insist on the same answer.
pub(crate) fn check_decoded_v2(pack: &HeadPack) -> Result<(), Invalid> {
    let r = check_decoded_v2_rules(pack);
    #[cfg(debug_assertions)]
    {
        // Compared as text: a NaN field (a rotation's deviation) is not equal to itself.
        let full = check(pack, Stage::Read);
        debug_assert_eq!(
            alloc::format!("{r:?}"),
            alloc::format!("{full:?}"),
            "a v2 decoder let through what only the full rules refuse"
        );
    }
    r
}

fn check_decoded_v2_rules(pack: &HeadPack) -> Result<(), Invalid> {
    let mesh = &pack.mesh;
    limit("sub-mesh", mesh.submeshes.len())?;
    check_normals(&mesh.normals, Stage::Read)?;
    for s in &mesh.submeshes {
        limit("sub-mesh name byte", s.name.len())?;
    }
    check_frame(&pack.frame)?;
    check_rig(&pack.rig, mesh.positions.len())
}

/// The bounding box of the positions (`[0; 3]` twice for an empty mesh).
pub(crate) fn bounds(positions: &[[f32; 3]]) -> ([f32; 3], [f32; 3]) {
    let mut it = positions.iter();
    let Some(first) = it.next() else {
        return ([0.0; 3], [0.0; 3]);
    };
    let (mut lo, mut hi) = (*first, *first);
    for p in it {
        for a in 0..3 {
            lo[a] = lo[a].min(p[a]);
            hi[a] = hi[a].max(p[a]);
        }
    }
    (lo, hi)
}

pub(crate) fn check_mesh(mesh: &Mesh, stage: Stage) -> Result<(), Invalid> {
    let n = mesh.positions.len();
    limit("vertex", n)?;
    limit("index", mesh.indices.len())?;
    limit("sub-mesh", mesh.submeshes.len())?;
    for (vertex, p) in mesh.positions.iter().enumerate() {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(Invalid::PositionNotFinite { vertex });
        }
    }
    if mesh.normals.len() != n {
        return Err(Invalid::VertexArrayLength {
            what: "normals",
            found: mesh.normals.len(),
            vertices: n,
        });
    }
    check_normals(&mesh.normals, stage)?;
    if let Some(uvs) = &mesh.uvs {
        if uvs.len() != n {
            return Err(Invalid::VertexArrayLength {
                what: "uvs",
                found: uvs.len(),
                vertices: n,
            });
        }
        for (vertex, t) in uvs.iter().enumerate() {
            if !t.iter().all(|c| c.is_finite()) {
                return Err(Invalid::UvNotFinite { vertex });
            }
        }
    }
    if !mesh.indices.len().is_multiple_of(3) {
        return Err(Invalid::IndexCountNotTriangles {
            count: mesh.indices.len(),
        });
    }
    let (mut next_vertex, mut next_index) = (0u64, 0u64);
    for (k, s) in mesh.submeshes.iter().enumerate() {
        limit("sub-mesh name byte", s.name.len())?;
        for (what, found, expected) in [
            ("vertex", s.first_vertex, next_vertex),
            ("index", s.first_index, next_index),
        ] {
            if found as u64 != expected {
                return Err(Invalid::SubMeshNotContiguous {
                    submesh: k,
                    what,
                    found: found as u64,
                    expected,
                });
            }
        }
        if !s.index_count.is_multiple_of(3) {
            return Err(Invalid::SubMeshNotTriangles {
                submesh: k,
                count: s.index_count,
            });
        }
        next_vertex += s.vertex_count as u64;
        next_index += s.index_count as u64;
        if next_vertex > n as u64 {
            return Err(Invalid::SubMeshCoverage {
                what: "vertices",
                covered: next_vertex,
                total: n as u64,
            });
        }
        if next_index > mesh.indices.len() as u64 {
            return Err(Invalid::SubMeshCoverage {
                what: "indices",
                covered: next_index,
                total: mesh.indices.len() as u64,
            });
        }
        // In range now: next_index <= indices.len() and first_index == the previous end.
        let range = s.first_index as usize..next_index as usize;
        let end = next_vertex;
        for (position, &value) in mesh.indices[range.clone()].iter().enumerate() {
            if value < s.first_vertex || value as u64 >= end {
                return Err(Invalid::IndexOutOfSubMesh {
                    position: range.start + position,
                    value,
                    submesh: k,
                    first: s.first_vertex,
                    end,
                });
            }
        }
    }
    if next_vertex != n as u64 {
        return Err(Invalid::SubMeshCoverage {
            what: "vertices",
            covered: next_vertex,
            total: n as u64,
        });
    }
    if next_index != mesh.indices.len() as u64 {
        return Err(Invalid::SubMeshCoverage {
            what: "indices",
            covered: next_index,
            total: mesh.indices.len() as u64,
        });
    }
    Ok(())
}

/// Every normal unit length (within the stage's tolerance), no component beyond ±1.
fn check_normals(normals: &[[f32; 3]], stage: Stage) -> Result<(), Invalid> {
    let tol = match stage {
        Stage::Write => NORMAL_LEN2_TOL_WRITE,
        Stage::Read => NORMAL_LEN2_TOL_READ,
    };
    for (vertex, v) in normals.iter().enumerate() {
        if !v.iter().all(|c| c.abs() <= 1.0 + NORMAL_COMPONENT_SLACK) {
            return Err(Invalid::NormalOutOfRange { vertex });
        }
        let len2 = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
        if (len2 - 1.0).abs() > tol {
            // Report the length itself; sqrt is not in core, so one Newton step from 1 is
            // precise enough for a message (the value is only shown, never compared).
            let length = 0.5 * (1.0 + len2);
            return Err(Invalid::NormalNotUnit { vertex, length });
        }
    }
    Ok(())
}

/// The v1 bounding box rules (its `MESH` box): finite, `min <= max`, each axis well
/// conditioned for 16-bit codes. (v2 has grids instead, checked where they are built.)
#[cfg(feature = "pack-v1")]
pub(crate) fn check_box(lo: [f32; 3], hi: [f32; 3]) -> Result<(), Invalid> {
    for axis in 0..3 {
        let (min, max) = (lo[axis], hi[axis]);
        if !(min.is_finite() && max.is_finite() && min <= max) {
            return Err(Invalid::BadBounds { axis, min, max });
        }
        if !super::quant::axis_well_conditioned(min, max) {
            return Err(Invalid::IllConditionedAxis { axis, min, max });
        }
    }
    Ok(())
}

/// Checks a length that must be finite and positive (the frame's scale, the mouth width):
/// `not_finite` when it is NaN or infinite, `not_positive(value)` when it is 0 or less.
fn positive(
    value: f32,
    not_finite: Invalid,
    not_positive: fn(f32) -> Invalid,
) -> Result<(), Invalid> {
    if !value.is_finite() {
        return Err(not_finite);
    }
    if value <= 0.0 {
        return Err(not_positive(value));
    }
    Ok(())
}

pub(crate) fn check_frame(frame: &HeadFrame) -> Result<(), Invalid> {
    let r = &frame.rotation;
    if !r.iter().flatten().all(|c| c.is_finite()) {
        return Err(Invalid::FrameNotFinite { what: "rotation" });
    }
    if !frame.origin.iter().all(|c| c.is_finite()) {
        return Err(Invalid::FrameNotFinite { what: "origin" });
    }
    positive(
        frame.mm_per_unit,
        Invalid::FrameNotFinite {
            what: "mm_per_unit",
        },
        |value| Invalid::BadScale { value },
    )?;
    let mut deviation = 0.0f32;
    for i in 0..3 {
        for j in 0..3 {
            let dot = r[i][0] * r[j][0] + r[i][1] * r[j][1] + r[i][2] * r[j][2];
            let want = if i == j { 1.0 } else { 0.0 };
            deviation = deviation.max((dot - want).abs());
        }
    }
    let det = r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1])
        - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
        + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]);
    deviation = deviation.max((det - 1.0).abs());
    // A NaN deviation (overflowing products) is rejected too.
    if deviation.is_nan() || deviation > ROTATION_TOL {
        return Err(Invalid::NotARotation { deviation });
    }
    Ok(())
}

/// Names of the rig's points, in storage order.
pub(crate) const RIG_POINTS: [&str; 5] = ["P1", "P2", "P3", "P4", "TMJ centre"];

pub(crate) fn rig_points(rig: &Rig) -> [[f32; 3]; 5] {
    [rig.p1, rig.p2, rig.p3, rig.p4, rig.tmj]
}

pub(crate) fn check_rig(rig: &Rig, vertices: usize) -> Result<(), Invalid> {
    limit("rig vertex", rig.vertices.len())?;
    for (name, p) in RIG_POINTS.iter().zip(rig_points(rig)) {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(Invalid::RigNotFinite { what: name });
        }
    }
    positive(
        rig.mouth_width_mm,
        Invalid::RigNotFinite {
            what: "mouth width",
        },
        |value| Invalid::BadMouthWidth { value },
    )?;
    let landmarks = [
        ("upper inner-lip", rig.lip_pair[0]),
        ("lower inner-lip", rig.lip_pair[1]),
        ("left corner", rig.corners[0]),
        ("right corner", rig.corners[1]),
    ];
    for (what, index) in landmarks {
        if index as u64 >= vertices as u64 {
            return Err(Invalid::LandmarkOutOfRange {
                what,
                index,
                vertices,
            });
        }
    }
    for (pair, p) in rig.mouth_line.iter().enumerate() {
        for &index in p {
            if index as u64 >= vertices as u64 {
                return Err(Invalid::MouthLineOutOfRange {
                    pair,
                    index,
                    vertices,
                });
            }
        }
    }
    limit("mouth line pair", rig.mouth_line.len())?;
    let mut previous: Option<u32> = None;
    for (entry, v) in rig.vertices.iter().enumerate() {
        if v.index as u64 >= vertices as u64 {
            return Err(Invalid::RigVertexOutOfRange {
                entry,
                index: v.index,
                vertices,
            });
        }
        if let Some(p) = previous
            && v.index <= p
        {
            return Err(Invalid::RigNotIncreasing {
                entry,
                index: v.index,
                previous: p,
            });
        }
        previous = Some(v.index);
        let factors = [
            ("upper", v.upper, 0.0),
            ("lower", v.lower, 0.0),
            ("corner", v.corner, 0.0),
            ("side", v.side, -1.0),
            ("jaw", v.jaw, 0.0),
        ];
        for (factor, value, min) in factors {
            if !(value >= min && value <= 1.0) {
                return Err(Invalid::RigFactorOutOfRange {
                    entry,
                    factor,
                    value,
                    min,
                });
            }
        }
        if v.upper > 0.0 && v.lower > 0.0 {
            return Err(Invalid::RigBothLips {
                entry,
                index: v.index,
            });
        }
    }
    Ok(())
}

pub(crate) fn check_meta(meta: &Metadata) -> Result<(), Invalid> {
    limit("tool name byte", meta.tool.len())?;
    limit("metadata parameter", meta.params.len())?;
    for (entry, (k, v)) in meta.params.iter().enumerate() {
        limit("parameter key byte", k.len())?;
        limit("parameter value byte", v.len())?;
        if entry > 0 && meta.params[entry - 1].0.as_str() >= k.as_str() {
            return Err(Invalid::ParamsNotSorted {
                entry,
                key: k.clone(),
            });
        }
    }
    Ok(())
}
