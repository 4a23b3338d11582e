//! Head pack v1: the binary file the bake writes and the player reads. The byte layout is in
//! `formats/SPEC.md`; this module is its reference implementation.
//!
//! * [`write()`]: validates a [`HeadPack`] and encodes it (deterministic; quantizes positions,
//!   normals and rig factors).
//! * [`read()`]: decodes and validates every byte of a file; never panics, never reads out of
//!   bounds, allocates at most about 3 × the input length; errors name the section and offset.
//! * [`PackView`]: the structurally checked file with each section's bytes in place (sections are
//!   16-byte aligned for zero-copy use); [`list_sections`] for damaged files.
//! * [`summary`]: what `visema-play inspect` shows.
//!
//! Units and frames are those of [`HeadPack`]: the mesh in the mesh frame and its own unit, the
//! rig in the head frame in millimetres.

mod codec;
mod crc;
mod error;
mod layout;
mod model;
pub mod quant;
mod read;
mod summary;
mod validate;
mod write;

pub use crc::{Crc32c, crc32c};
pub use error::{Invalid, PackError, PackErrorKind, PackWriteError, Section};
pub use layout::{ALIGN, MAGIC, VERSION_MAJOR, VERSION_MINOR};
pub use model::*;
pub use read::{PackView, SectionInfo, list_sections, read};
pub use summary::{Landmark, PackSummary, RigSummary, SubMeshSummary, summary};
pub use write::write;

use alloc::vec::Vec;

/// Per axis (x, y, z of the mesh frame, mesh units), the largest distance between a position of
/// `mesh` and the position the pack stores for it: half a quantization step over the bounding
/// box, `(max - min) / 131070`, plus half a binary32 spacing at the box's largest magnitude
/// (SPEC.md "Quantization"). `[0; 3]` for an empty mesh; meaningless if a position is not finite.
///
/// Cost: O(vertices).
pub fn position_error_bound(mesh: &Mesh) -> [f32; 3] {
    let (lo, hi) = validate::bounds(&mesh.positions);
    [
        quant::position_axis_error(lo[0], hi[0]),
        quant::position_axis_error(lo[1], hi[1]),
        quant::position_axis_error(lo[2], hi[2]),
    ]
}

/// Largest angle (radians) between a unit normal and the normal the pack stores for it
/// (octahedral 2 × snorm16, SPEC.md "Normals"): 7e-5 rad, about 0.004 degrees.
pub const NORMAL_ANGLE_ERROR: f32 = quant::OCT_ANGLE_ERROR;
/// Largest error of a decoded normal component for a unit input normal (bounded by the angle).
pub const NORMAL_ERROR: f32 = quant::OCT_ANGLE_ERROR;
/// Largest error of a decoded rig factor in [0, 1] (upper, lower, corner, jaw; unorm16).
pub const FACTOR_ERROR: f32 = quant::UNORM16_ERROR;
/// Largest error of a decoded rig side in [-1, 1] (snorm16).
pub const SIDE_ERROR: f32 = quant::SNORM16_ERROR;

/// The pack as a reader will see it: `read(&write(pack)?)`, i.e. with positions, normals and
/// rig factors quantized. Use it to work with exactly the values the player will get without
/// keeping the bytes. Cost: that of [`write()`] plus [`read()`].
pub fn quantized(pack: &HeadPack) -> Result<HeadPack, PackWriteError> {
    let bytes: Vec<u8> = write(pack)?;
    // A pack the writer produced always reads back; should that ever fail it is a bug here, and
    // the reader's description of it is the most useful thing to report.
    read(&bytes).map_err(PackWriteError::Internal)
}
