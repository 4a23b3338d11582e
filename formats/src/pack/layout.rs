//! Byte layout constants of head pack v1 (SPEC.md gives the same numbers in prose).

/// The 8-byte file signature: `89 56 53 4D 0D 0A 1A 0A` (`\x89VSM\r\n\x1a\n`). The high byte
/// and the CR LF / ^Z / LF sequence catch 7-bit and text-mode transfers, as in PNG.
pub const MAGIC: [u8; 8] = *b"\x89VSM\r\n\x1a\n";
/// Major version written and accepted. A different major version is rejected.
pub const VERSION_MAJOR: u16 = 1;
/// Minor version written. Readers of major 1 accept any minor (minors only add optional
/// sections, see SPEC.md "Versioning").
pub const VERSION_MINOR: u16 = 0;
/// Alignment (bytes) of every section's offset and of the file length.
pub const ALIGN: usize = 16;

/// Size of the fixed header.
pub const HEADER_LEN: usize = 32;
/// Size of one section table entry.
pub const ENTRY_LEN: usize = 32;
/// Section flag bit 0: a reader that does not know the section's kind must reject the file.
pub const FLAG_CRITICAL: u32 = 1;

/// Length of the `MESH` section.
pub const MESH_LEN: usize = 48;
/// Bytes per vertex in `VPOS` (3 × u16).
pub const POSITION_STRIDE: usize = 6;
/// Bytes per vertex in `VNRM` (2 × i16, octahedral).
pub const NORMAL_STRIDE: usize = 4;
/// Bytes per vertex in `VTEX` (2 × f32).
pub const UV_STRIDE: usize = 8;
/// Fixed part of `SUBM` (count + reserved).
pub const SUBMESH_HEADER_LEN: usize = 8;
/// One `SUBM` record.
pub const SUBMESH_RECORD_LEN: usize = 24;
/// Length of the `FRAM` section (13 × f32).
pub const FRAME_LEN: usize = 52;
/// Fixed part of `RIG_`.
pub const RIG_HEADER_LEN: usize = 96;
/// Fixed part of `META`.
pub const META_HEADER_LEN: usize = 40;

/// The only index coding of v1 (`MESH` byte 8): the nibble code of SPEC.md §5.5.
pub const INDEX_CODING_NIBBLE: u8 = 1;

/// Vertex counts up to this fit 16-bit GPU indices (what [`super::PackSummary::index_width`]
/// reports); above it, 32-bit.
pub const MAX_U16_INDEXED_VERTICES: u32 = 65_536;

/// `n` rounded up to a multiple of [`ALIGN`], `None` on overflow.
pub fn align_up(n: u64) -> Option<u64> {
    let a = ALIGN as u64;
    n.checked_add(a - 1).map(|v| v / a * a)
}
