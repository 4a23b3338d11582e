//! The deterministic writer: validate, quantize, lay out (SPEC.md).

use alloc::vec::Vec;

use super::codec;
use super::crc::{Crc32c, crc32c};
use super::error::{PackWriteError, Section};
use super::layout::*;
use super::model::{HeadPack, Mesh};
use super::quant;
use super::validate::{self, Stage};

fn put_u16(out: &mut Vec<u8>, v: u16) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_i16(out: &mut Vec<u8>, v: i16) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_u32(out: &mut Vec<u8>, v: u32) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_u64(out: &mut Vec<u8>, v: u64) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_f32(out: &mut Vec<u8>, v: f32) {
    out.extend_from_slice(&v.to_le_bytes());
}
fn put_f32s(out: &mut Vec<u8>, vs: &[f32]) {
    for &v in vs {
        put_f32(out, v);
    }
}
/// A length already checked to fit 32 bits by the validator.
fn len32(n: usize) -> u32 {
    u32::try_from(n).unwrap_or(u32::MAX)
}

/// Encodes `pack` as head pack v1 bytes.
///
/// The pack is validated first (every rule of SPEC.md "Validation": finite values, factor ranges,
/// unit normals, sub-mesh coverage, index ranges, strictly increasing rig indices, sorted
/// metadata, ...); nothing is encoded if a rule fails. Positions, normals and rig factors are
/// quantized (see [`super::position_error_bound`] and SPEC.md "Quantization"), everything else is
/// stored exactly. The output depends only on `pack`: the same pack gives the same bytes.
///
/// Cost: O(vertices + indices + rig vertices) time; about twice the file size in memory.
pub fn write(pack: &HeadPack) -> Result<Vec<u8>, PackWriteError> {
    validate::check(pack, Stage::Write)?;
    let mut sections: Vec<(Section, Vec<u8>)> = Vec::with_capacity(10);
    let mesh = &pack.mesh;
    let (lo, hi) = validate::bounds(&mesh.positions);
    sections.push((Section::Mesh, mesh_header(mesh, lo, hi)));
    sections.push((Section::Positions, positions(mesh, lo, hi)));
    sections.push((Section::Normals, normals(mesh)));
    if let Some(uvs) = &mesh.uvs {
        let mut b = Vec::with_capacity(uvs.len() * UV_STRIDE);
        for t in uvs {
            put_f32s(&mut b, t);
        }
        sections.push((Section::Uvs, b));
    }
    sections.push((Section::Indices, indices(mesh)));
    sections.push((Section::SubMeshes, submeshes(mesh)));
    sections.push((Section::Frame, frame(pack)));
    sections.push((Section::Rig, rig(pack)));
    if let Some(lang) = &pack.language {
        sections.push((Section::Language, lang.clone()));
    }
    sections.push((Section::Metadata, meta(pack)));
    Ok(assemble(&sections))
}

fn mesh_header(mesh: &Mesh, lo: [f32; 3], hi: [f32; 3]) -> Vec<u8> {
    let mut b = Vec::with_capacity(MESH_LEN);
    let n = len32(mesh.positions.len());
    put_u32(&mut b, n);
    put_u32(&mut b, len32(mesh.indices.len()));
    b.push(INDEX_CODING_NIBBLE);
    b.extend_from_slice(&[0; 3]);
    put_f32s(&mut b, &lo);
    put_f32s(&mut b, &hi);
    b.extend_from_slice(&[0; 12]);
    b
}

fn positions(mesh: &Mesh, lo: [f32; 3], hi: [f32; 3]) -> Vec<u8> {
    let mut b = Vec::with_capacity(mesh.positions.len() * POSITION_STRIDE);
    for p in &mesh.positions {
        for a in 0..3 {
            put_u16(&mut b, quant::encode_position(p[a], lo[a], hi[a]));
        }
    }
    b
}

fn normals(mesh: &Mesh) -> Vec<u8> {
    let mut b = Vec::with_capacity(mesh.normals.len() * NORMAL_STRIDE);
    for v in &mesh.normals {
        for c in quant::encode_octahedral(*v) {
            put_i16(&mut b, c);
        }
    }
    b
}

fn indices(mesh: &Mesh) -> Vec<u8> {
    let mut b = Vec::with_capacity(mesh.indices.len() / 2 + 16);
    for s in &mesh.submeshes {
        // The validator checked the ranges: first_index + index_count <= indices.len().
        let start = s.first_index as usize;
        let end = start + s.index_count as usize;
        codec::encode_indices(&mut b, s.first_vertex, &mesh.indices[start..end]);
    }
    b
}

fn submeshes(mesh: &Mesh) -> Vec<u8> {
    let names: usize = mesh.submeshes.iter().map(|s| s.name.len()).sum();
    let mut b =
        Vec::with_capacity(SUBMESH_HEADER_LEN + SUBMESH_RECORD_LEN * mesh.submeshes.len() + names);
    put_u32(&mut b, len32(mesh.submeshes.len()));
    put_u32(&mut b, 0);
    for s in &mesh.submeshes {
        put_u32(&mut b, s.first_vertex);
        put_u32(&mut b, s.vertex_count);
        put_u32(&mut b, s.first_index);
        put_u32(&mut b, s.index_count);
        put_u32(&mut b, len32(s.name.len()));
        b.push(s.role as u8);
        b.extend_from_slice(&[0; 3]);
    }
    for s in &mesh.submeshes {
        b.extend_from_slice(s.name.as_bytes());
    }
    b
}

fn frame(pack: &HeadPack) -> Vec<u8> {
    let f = &pack.frame;
    let mut b = Vec::with_capacity(FRAME_LEN);
    for row in &f.rotation {
        put_f32s(&mut b, row);
    }
    put_f32s(&mut b, &f.origin);
    put_f32(&mut b, f.mm_per_unit);
    b
}

fn rig(pack: &HeadPack) -> Vec<u8> {
    let r = &pack.rig;
    let mut b = Vec::with_capacity(RIG_HEADER_LEN + 10 * r.vertices.len());
    for p in validate::rig_points(r) {
        put_f32s(&mut b, &p);
    }
    put_u32(&mut b, r.lip_pair[0]);
    put_u32(&mut b, r.lip_pair[1]);
    put_u32(&mut b, r.corners[0]);
    put_u32(&mut b, r.corners[1]);
    put_f32(&mut b, r.mouth_width_mm);
    put_u32(&mut b, len32(r.vertices.len()));
    b.extend_from_slice(&[0; 12]);
    let mut next = 0u64; // the previous record's index + 1
    for v in &r.vertices {
        let codes = [
            (codec::RIG_UPPER, quant::encode_unorm16(v.upper)),
            (codec::RIG_LOWER, quant::encode_unorm16(v.lower)),
            (codec::RIG_CORNER, quant::encode_unorm16(v.corner)),
            (codec::RIG_JAW, quant::encode_unorm16(v.jaw)),
            // i16 stored by its two's complement bits (same little-endian bytes).
            (codec::RIG_SIDE, quant::encode_snorm16(v.side) as u16),
        ];
        let flags = codes
            .iter()
            .filter(|(_, q)| *q != 0)
            .fold(0u8, |f, (bit, _)| f | bit);
        // Strictly increasing indices (validated): the gap is >= 0.
        let gap = v.index as u64 - next;
        codec::put_varint(&mut b, (gap << codec::RIG_FLAG_BITS) | flags as u64);
        for (_, q) in codes.iter().filter(|(_, q)| *q != 0) {
            put_u16(&mut b, *q);
        }
        next = v.index as u64 + 1;
    }
    b
}

fn meta(pack: &HeadPack) -> Vec<u8> {
    let m = &pack.meta;
    let mut b = Vec::with_capacity(META_HEADER_LEN + m.tool.len());
    b.extend_from_slice(&m.source_sha256);
    put_u32(&mut b, len32(m.tool.len()));
    put_u32(&mut b, len32(m.params.len()));
    b.extend_from_slice(m.tool.as_bytes());
    for (k, v) in &m.params {
        put_u32(&mut b, len32(k.len()));
        put_u32(&mut b, len32(v.len()));
        b.extend_from_slice(k.as_bytes());
        b.extend_from_slice(v.as_bytes());
    }
    b
}

/// Header, table, then each section at the next 16-byte boundary, zero padding, checksums.
fn assemble(sections: &[(Section, Vec<u8>)]) -> Vec<u8> {
    let table_end = HEADER_LEN + ENTRY_LEN * sections.len();
    let mut offsets = Vec::with_capacity(sections.len());
    let mut end = table_end;
    for (_, body) in sections {
        let off = end.div_ceil(ALIGN) * ALIGN;
        offsets.push(off);
        end = off + body.len();
    }
    let file_len = end.div_ceil(ALIGN) * ALIGN;

    let mut out = Vec::with_capacity(file_len);
    out.extend_from_slice(&MAGIC);
    put_u16(&mut out, VERSION_MAJOR);
    put_u16(&mut out, VERSION_MINOR);
    put_u32(&mut out, 0);
    put_u64(&mut out, file_len as u64);
    put_u32(&mut out, sections.len() as u32);
    put_u32(&mut out, 0); // table checksum, filled below
    for ((section, body), &off) in sections.iter().zip(&offsets) {
        out.extend_from_slice(&section.kind().unwrap_or([0; 4]));
        put_u32(&mut out, if section.critical() { FLAG_CRITICAL } else { 0 });
        put_u64(&mut out, off as u64);
        put_u64(&mut out, body.len() as u64);
        put_u32(&mut out, crc32c(body));
        put_u32(&mut out, 0);
    }
    let mut c = Crc32c::new();
    c.update(&out[..28]);
    c.update(&out[HEADER_LEN..table_end]);
    let table_crc = c.finish().to_le_bytes();
    out[28..32].copy_from_slice(&table_crc);
    for ((_, body), &off) in sections.iter().zip(&offsets) {
        out.resize(off, 0);
        out.extend_from_slice(body);
    }
    out.resize(file_len, 0);
    out
}
