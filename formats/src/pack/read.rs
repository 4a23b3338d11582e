//! The validating reader: header and section table ([`PackView`]), then each section.
//!
//! Every count is checked against the length of the section that holds it before anything is
//! allocated, so no allocation exceeds a small multiple of the input's length (decoded arrays are
//! at most 3 × their stored size). Every read goes through bounds-checked helpers.

use alloc::string::String;
use alloc::vec::Vec;

use super::codec::{self, IndexState};
use super::crc::{Crc32c, crc32c};
use super::error::{Invalid, PackError, PackErrorKind as K, Section};
use super::layout::*;
use super::model::{HeadFrame, HeadPack, Mesh, Metadata, Rig, RigVertex, Role, SubMesh};
use super::quant;
use super::validate::{self, Stage};

/// One entry of the section table, as found in the file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SectionInfo {
    /// The section (`Section::Unknown` for kinds v1 does not define).
    pub section: Section,
    /// The 4-byte kind code.
    pub kind: [u8; 4],
    /// Whether the critical flag is set.
    pub critical: bool,
    /// Byte offset of the section's first byte in the file (a multiple of 16).
    pub offset: usize,
    /// Length of the section in bytes (padding excluded).
    pub length: usize,
    /// Byte offset of this section's table entry in the file.
    pub entry_offset: usize,
    /// The CRC-32C stored in the table.
    pub stored_checksum: u32,
    /// The CRC-32C of the section's bytes as found.
    pub computed_checksum: u32,
}

impl SectionInfo {
    /// Whether the stored checksum matches the section's bytes.
    pub fn checksum_ok(&self) -> bool {
        self.stored_checksum == self.computed_checksum
    }
}

fn err(section: Section, offset: usize, kind: K) -> PackError {
    PackError::new(section, offset, kind)
}

fn array<const N: usize>(b: &[u8], at: usize) -> Option<[u8; N]> {
    b.get(at..at.checked_add(N)?)?.try_into().ok()
}

/// Bounds-checked little-endian reads inside one section; errors carry absolute offsets.
#[derive(Clone, Copy)]
struct Sec<'a> {
    section: Section,
    base: usize,
    b: &'a [u8],
}

impl<'a> Sec<'a> {
    fn err(&self, at: usize, kind: K) -> PackError {
        err(self.section, self.base.saturating_add(at), kind)
    }
    fn bytes<const N: usize>(&self, at: usize) -> Result<[u8; N], PackError> {
        array::<N>(self.b, at).ok_or_else(|| {
            self.err(
                at,
                K::Truncated {
                    needed: at as u64 + N as u64,
                    available: self.b.len() as u64,
                },
            )
        })
    }
    fn slice(&self, at: usize, n: usize) -> Result<&'a [u8], PackError> {
        at.checked_add(n)
            .and_then(|end| self.b.get(at..end))
            .ok_or_else(|| {
                self.err(
                    at,
                    K::Truncated {
                        needed: at as u64 + n as u64,
                        available: self.b.len() as u64,
                    },
                )
            })
    }
    fn u16(&self, at: usize) -> Result<u16, PackError> {
        self.bytes(at).map(u16::from_le_bytes)
    }
    fn u32(&self, at: usize) -> Result<u32, PackError> {
        self.bytes(at).map(u32::from_le_bytes)
    }
    fn f32(&self, at: usize) -> Result<f32, PackError> {
        self.bytes(at).map(f32::from_le_bytes)
    }
    fn f32x3(&self, at: usize) -> Result<[f32; 3], PackError> {
        Ok([self.f32(at)?, self.f32(at + 4)?, self.f32(at + 8)?])
    }
    /// Error unless `n` bytes at `at` are all zero.
    fn zero(&self, at: usize, n: usize) -> Result<(), PackError> {
        let s = self.slice(at, n)?;
        match s.iter().position(|&x| x != 0) {
            Some(i) => Err(self.err(at + i, K::Reserved { value: s[i] as u64 })),
            None => Ok(()),
        }
    }
    /// Error unless the section is exactly `expected` bytes long.
    fn exact_len(&self, expected: u64) -> Result<(), PackError> {
        if self.b.len() as u64 != expected {
            return Err(self.err(
                0,
                K::Length {
                    expected,
                    actual: self.b.len() as u64,
                },
            ));
        }
        Ok(())
    }
}

/// An unsigned LEB128 varint at `at` of `s`: its value and length. At most 10 bytes, the
/// shortest form only (no trailing zero group), the value within 64 bits.
fn varint(s: &Sec<'_>, at: usize) -> Result<(u64, usize), PackError> {
    let mut v = 0u64;
    for k in 0..10usize {
        let b = s.bytes::<1>(at + k)?[0];
        if k == 9 && b > 1 {
            return Err(s.err(
                at,
                K::BadEncoding {
                    what: "varint exceeds 64 bits",
                    value: b as u64,
                },
            ));
        }
        v |= ((b & 0x7F) as u64) << (7 * k);
        if b & 0x80 == 0 {
            if k > 0 && b == 0 {
                return Err(s.err(
                    at,
                    K::BadEncoding {
                        what: "over-long varint",
                        value: v,
                    },
                ));
            }
            return Ok((v, k + 1));
        }
    }
    Err(s.err(
        at,
        K::BadEncoding {
            what: "varint longer than 10 bytes",
            value: v,
        },
    ))
}

/// Header, section table and layout checks (SPEC.md "Reading", steps 1-9); checksums are
/// computed but not enforced, which [`list_sections`] relies on.
fn parse_table(bytes: &[u8]) -> Result<((u16, u16), Vec<SectionInfo>), PackError> {
    let len = bytes.len() as u64;
    let h = Sec {
        section: Section::Header,
        base: 0,
        b: bytes,
    };
    if let Some(i) = (0..bytes.len().min(MAGIC.len())).find(|&i| bytes[i] != MAGIC[i]) {
        return Err(h.err(i, K::BadMagic));
    }
    if bytes.len() < HEADER_LEN {
        return Err(h.err(
            bytes.len(),
            K::Truncated {
                needed: HEADER_LEN as u64,
                available: len,
            },
        ));
    }
    let major = h.u16(8)?;
    let minor = h.u16(10)?;
    if major != VERSION_MAJOR {
        return Err(h.err(8, K::UnsupportedVersion { major, minor }));
    }
    let flags = h.u32(12)?;
    if flags != 0 {
        return Err(h.err(
            12,
            K::Reserved {
                value: flags as u64,
            },
        ));
    }
    let file_size = u64::from_le_bytes(h.bytes(16)?);
    if file_size != len {
        return Err(h.err(
            16,
            K::FileSize {
                header: file_size,
                actual: len,
            },
        ));
    }
    let count = h.u32(24)?;
    let table_end = HEADER_LEN as u64 + ENTRY_LEN as u64 * count as u64;
    if table_end > len {
        return Err(h.err(
            24,
            K::TableTooLarge {
                count,
                file_size: len,
            },
        ));
    }
    let table_end = table_end as usize; // <= len, fits usize
    let stored = h.u32(28)?;
    let mut c = Crc32c::new();
    c.update(&bytes[..28]);
    c.update(&bytes[HEADER_LEN..table_end]);
    let computed = c.finish();
    if stored != computed {
        return Err(err(Section::Table, 28, K::Checksum { stored, computed }));
    }

    let t = Sec {
        section: Section::Table,
        base: 0,
        b: bytes,
    };
    // count * ENTRY_LEN <= len, so this allocation is bounded by the input.
    let mut infos: Vec<SectionInfo> = Vec::with_capacity(count as usize);
    let mut prev_end = table_end as u64;
    for i in 0..count as usize {
        let e = HEADER_LEN + ENTRY_LEN * i;
        let kind: [u8; 4] = t.bytes(e)?;
        let eflags = t.u32(e + 4)?;
        if eflags & !FLAG_CRITICAL != 0 {
            return Err(t.err(
                e + 4,
                K::Reserved {
                    value: eflags as u64,
                },
            ));
        }
        let offset = u64::from_le_bytes(t.bytes(e + 8)?);
        let length = u64::from_le_bytes(t.bytes(e + 16)?);
        let stored_checksum = t.u32(e + 24)?;
        let reserved = t.u32(e + 28)?;
        if reserved != 0 {
            return Err(t.err(
                e + 28,
                K::Reserved {
                    value: reserved as u64,
                },
            ));
        }
        if offset % ALIGN as u64 != 0 {
            return Err(t.err(e + 8, K::Misaligned { offset }));
        }
        if offset < prev_end {
            return Err(t.err(
                e + 8,
                K::Overlap {
                    offset,
                    previous_end: prev_end,
                },
            ));
        }
        let expected = align_up(prev_end).unwrap_or(u64::MAX);
        if offset > expected {
            return Err(t.err(e + 8, K::Gap { offset, expected }));
        }
        let end = offset.saturating_add(length);
        if end > len {
            return Err(t.err(
                e + 16,
                K::OutOfBounds {
                    end,
                    file_size: len,
                },
            ));
        }
        // offset <= end <= len: both fit usize.
        let (offset, end_us) = (offset as usize, end as usize);
        infos.push(SectionInfo {
            section: Section::from_kind(kind),
            kind,
            critical: eflags & FLAG_CRITICAL != 0,
            offset,
            length: end_us - offset,
            entry_offset: e,
            stored_checksum,
            computed_checksum: crc32c(&bytes[offset..end_us]),
        });
        prev_end = end;
    }
    let expected = align_up(prev_end).unwrap_or(u64::MAX);
    if len != expected {
        return Err(err(
            Section::Padding,
            prev_end as usize,
            K::TrailingBytes {
                file_size: len,
                expected,
            },
        ));
    }
    // Padding: everything between the table and the first section, between sections, and after
    // the last one must be zero.
    let mut cursor = table_end;
    for s in infos
        .iter()
        .map(|s| (s.offset, s.offset + s.length))
        .chain(core::iter::once((bytes.len(), bytes.len())))
    {
        if let Some(i) = bytes[cursor..s.0].iter().position(|&b| b != 0) {
            return Err(err(
                Section::Padding,
                cursor + i,
                K::NonZeroPadding {
                    value: bytes[cursor + i],
                },
            ));
        }
        cursor = s.1;
    }
    // Duplicates, in O(n log n) so that a hostile table of many entries stays cheap.
    let mut kinds: Vec<([u8; 4], usize)> = infos.iter().map(|s| (s.kind, s.entry_offset)).collect();
    kinds.sort_unstable();
    if let Some(w) = kinds.windows(2).find(|w| w[0].0 == w[1].0) {
        let later = w[0].1.max(w[1].1);
        return Err(err(Section::Table, later, K::Duplicate));
    }
    Ok(((major, minor), infos))
}

/// The section table of a file, checking the header, the table's checksum, the layout and the
/// padding, but **not** the sections' checksums or content: for diagnostics (`visema-play
/// inspect` of a damaged file), compare `stored_checksum` with `computed_checksum`.
///
/// Cost: O(file length) (every section's CRC is computed).
pub fn list_sections(bytes: &[u8]) -> Result<Vec<SectionInfo>, PackError> {
    parse_table(bytes).map(|(_, s)| s)
}

/// A structurally valid head pack borrowed from its bytes: header, table, layout, padding and
/// every section checksum checked, required sections present, no unknown critical section.
///
/// Section contents are not decoded: [`PackView::section`] gives each section's bytes in place
/// (16-byte aligned relative to the file start) for zero-copy use; [`PackView::decode`] (or
/// [`read()`]) decodes and validates them.
#[derive(Clone, Debug)]
pub struct PackView<'a> {
    bytes: &'a [u8],
    version: (u16, u16),
    sections: Vec<SectionInfo>,
}

impl<'a> PackView<'a> {
    /// Checks the structure of `bytes` (SPEC.md "Reading", steps 1-11). Cost: O(file length).
    pub fn open(bytes: &'a [u8]) -> Result<Self, PackError> {
        let (version, sections) = parse_table(bytes)?;
        for s in &sections {
            if !s.checksum_ok() {
                return Err(err(
                    s.section,
                    s.offset,
                    K::Checksum {
                        stored: s.stored_checksum,
                        computed: s.computed_checksum,
                    },
                ));
            }
            if matches!(s.section, Section::Unknown(_)) && s.critical {
                return Err(err(s.section, s.entry_offset, K::UnknownCritical));
            }
        }
        for r in Section::REQUIRED {
            if !sections.iter().any(|s| s.section == r) {
                return Err(err(r, HEADER_LEN, K::Missing));
            }
        }
        Ok(PackView {
            bytes,
            version,
            sections,
        })
    }

    /// `(major, minor)` version from the header.
    pub fn version(&self) -> (u16, u16) {
        self.version
    }

    /// The whole file.
    pub fn bytes(&self) -> &'a [u8] {
        self.bytes
    }

    /// The section table in file order (unknown sections included).
    pub fn sections(&self) -> &[SectionInfo] {
        &self.sections
    }

    /// The table entry of a section, if present.
    pub fn info(&self, section: Section) -> Option<&SectionInfo> {
        self.sections.iter().find(|s| s.section == section)
    }

    /// The bytes of a section, in place, if present.
    pub fn section(&self, section: Section) -> Option<&'a [u8]> {
        let s = self.info(section)?;
        self.bytes.get(s.offset..s.offset + s.length)
    }

    fn sec(&self, section: Section) -> Option<Sec<'a>> {
        let s = self.info(section)?;
        Some(Sec {
            section,
            base: s.offset,
            b: self.bytes.get(s.offset..s.offset + s.length)?,
        })
    }

    fn required(&self, section: Section) -> Result<Sec<'a>, PackError> {
        self.sec(section)
            .ok_or_else(|| err(section, HEADER_LEN, K::Missing))
    }

    /// The vertex count from `MESH` (0 if it cannot be read; `decode` reads `MESH` first).
    fn vertex_count(&self) -> u64 {
        self.sec(Section::Mesh)
            .and_then(|m| m.u32(0).ok())
            .map_or(0, u64::from)
    }

    fn base(&self, section: Section) -> usize {
        self.info(section).map(|s| s.offset).unwrap_or(0)
    }

    /// Decodes and validates every known section (SPEC.md "Reading", steps 12-13). Unknown
    /// non-critical sections are skipped.
    ///
    /// Cost: O(file length); allocates the decoded pack (at most about 3 × the file length).
    pub fn decode(&self) -> Result<HeadPack, PackError> {
        let mh = self.required(Section::Mesh)?;
        mh.exact_len(MESH_LEN as u64)?;
        let vertices = mh.u32(0)?;
        let index_count = mh.u32(4)?;
        let coding = mh.bytes::<1>(8)?[0];
        mh.zero(9, 3)?;
        let lo = mh.f32x3(12)?;
        let hi = mh.f32x3(24)?;
        mh.zero(36, 12)?;
        if coding != INDEX_CODING_NIBBLE {
            return Err(mh.err(
                8,
                K::BadEncoding {
                    what: "unknown index coding",
                    value: coding as u64,
                },
            ));
        }
        if !index_count.is_multiple_of(3) {
            return Err(mh.err(
                4,
                K::Invalid(Invalid::IndexCountNotTriangles {
                    count: index_count as usize,
                }),
            ));
        }
        if let Err(e) = validate::check_box(lo, hi) {
            let axis = match e {
                Invalid::BadBounds { axis, .. } | Invalid::IllConditionedAxis { axis, .. } => axis,
                _ => 0,
            };
            return Err(mh.err(12 + 4 * axis, K::Invalid(e)));
        }
        let n = vertices as usize;

        let ps = self.required(Section::Positions)?;
        ps.exact_len(vertices as u64 * POSITION_STRIDE as u64)?;
        let mut positions = Vec::with_capacity(n);
        // Tightness: on each axis with extent, some vertex has code 0 and some 65535; on an axis
        // without extent every code is 0. Then re-writing the decoded pack gives the same box.
        let (mut seen_min, mut seen_max) = ([false; 3], [false; 3]);
        for (v, c) in ps.b.chunks_exact(POSITION_STRIDE).enumerate() {
            let mut p = [0.0f32; 3];
            for a in 0..3 {
                let q = u16::from_le_bytes([c[2 * a], c[2 * a + 1]]);
                if lo[a] == hi[a] && q != 0 {
                    return Err(ps.err(
                        v * POSITION_STRIDE + 2 * a,
                        K::QuantOutOfRange {
                            what: "position on an axis without extent",
                            value: q as i64,
                        },
                    ));
                }
                seen_min[a] |= q == 0;
                seen_max[a] |= q == u16::MAX;
                p[a] = quant::decode_position(q, lo[a], hi[a]);
            }
            positions.push(p);
        }
        for a in 0..3 {
            if n > 0 && lo[a] < hi[a] && !(seen_min[a] && seen_max[a]) {
                return Err(mh.err(
                    12 + 4 * a + if seen_min[a] { 12 } else { 0 },
                    K::LooseBounds {
                        axis: a,
                        at_max: seen_min[a],
                    },
                ));
            }
        }

        let ns = self.required(Section::Normals)?;
        ns.exact_len(vertices as u64 * NORMAL_STRIDE as u64)?;
        let mut normals = Vec::with_capacity(n);
        for (v, c) in ns.b.chunks_exact(NORMAL_STRIDE).enumerate() {
            let mut q = [0i16; 2];
            for (i, o) in q.iter_mut().enumerate() {
                *o = i16::from_le_bytes([c[2 * i], c[2 * i + 1]]);
                if *o == i16::MIN {
                    return Err(ns.err(
                        v * NORMAL_STRIDE + 2 * i,
                        K::QuantOutOfRange {
                            what: "octahedral normal code",
                            value: *o as i64,
                        },
                    ));
                }
            }
            normals.push(quant::decode_octahedral(q));
        }

        let uvs = match self.sec(Section::Uvs) {
            None => None,
            Some(us) => {
                us.exact_len(vertices as u64 * UV_STRIDE as u64)?;
                let mut uvs = Vec::with_capacity(n);
                for c in us.b.chunks_exact(UV_STRIDE) {
                    uvs.push([
                        f32::from_le_bytes([c[0], c[1], c[2], c[3]]),
                        f32::from_le_bytes([c[4], c[5], c[6], c[7]]),
                    ]);
                }
                Some(uvs)
            }
        };

        let submeshes = self.submeshes()?;
        let indices = self.indices(&submeshes, vertices, index_count)?;
        let frame = self.frame()?;
        let rig = self.rig()?;
        let language = self.sec(Section::Language).map(|s| s.b.to_vec());
        let meta = self.meta()?;

        let pack = HeadPack {
            mesh: Mesh {
                positions,
                normals,
                uvs,
                indices,
                submeshes,
            },
            frame,
            rig,
            language,
            meta,
        };
        if let Err(e) = validate::check(&pack, Stage::Read) {
            let (section, offset) = self.locate(&e);
            return Err(err(section, offset, K::Invalid(e)));
        }
        Ok(pack)
    }

    /// Decodes the `INDX` nibble code (SPEC.md §5.5), sub-mesh by sub-mesh, checking every index
    /// against its sub-mesh's vertex range as it is decoded.
    fn indices(
        &self,
        submeshes: &[SubMesh],
        vertices: u32,
        index_count: u32,
    ) -> Result<Vec<u32>, PackError> {
        let s = self.required(Section::Indices)?;
        // Every index takes at least half a byte: bound the allocation by the section length.
        if index_count as u64 > 2 * s.b.len() as u64 {
            return Err(s.err(
                0,
                K::Length {
                    expected: (index_count as u64).div_ceil(2),
                    actual: s.b.len() as u64,
                },
            ));
        }
        // The sub-mesh ranges first (the rules of SPEC.md §8 that do not need the indices), so
        // that the decoder below knows each range is inside the mesh.
        let (mut nv, mut ni) = (0u64, 0u64);
        for (k, sm) in submeshes.iter().enumerate() {
            let broken = if sm.first_vertex as u64 != nv {
                Some(Invalid::SubMeshNotContiguous {
                    submesh: k,
                    what: "vertex",
                    found: sm.first_vertex as u64,
                    expected: nv,
                })
            } else if sm.first_index as u64 != ni {
                Some(Invalid::SubMeshNotContiguous {
                    submesh: k,
                    what: "index",
                    found: sm.first_index as u64,
                    expected: ni,
                })
            } else if !sm.index_count.is_multiple_of(3) {
                Some(Invalid::SubMeshNotTriangles {
                    submesh: k,
                    count: sm.index_count,
                })
            } else {
                None
            };
            if let Some(e) = broken {
                let (section, offset) = self.locate(&e);
                return Err(err(section, offset, K::Invalid(e)));
            }
            nv += sm.vertex_count as u64;
            ni += sm.index_count as u64;
        }
        for (what, covered, total) in [
            ("vertices", nv, vertices as u64),
            ("indices", ni, index_count as u64),
        ] {
            if covered != total {
                let e = Invalid::SubMeshCoverage {
                    what,
                    covered,
                    total,
                };
                let (section, offset) = self.locate(&e);
                return Err(err(section, offset, K::Invalid(e)));
            }
        }
        let mut out: Vec<u32> = Vec::with_capacity(index_count as usize);
        let mut at = 0usize;
        for (k, sm) in submeshes.iter().enumerate() {
            let first = sm.first_vertex as u64;
            let end = first + sm.vertex_count as u64;
            let n = sm.index_count as u64;
            if out.len() as u64 + n > index_count as u64 {
                return Err(err(
                    Section::SubMeshes,
                    self.base(Section::SubMeshes)
                        + SUBMESH_HEADER_LEN
                        + SUBMESH_RECORD_LEN * k
                        + 12,
                    K::Invalid(Invalid::SubMeshCoverage {
                        what: "indices",
                        covered: out.len() as u64 + n,
                        total: index_count as u64,
                    }),
                ));
            }
            if end > vertices as u64 {
                return Err(err(
                    Section::SubMeshes,
                    self.base(Section::SubMeshes) + SUBMESH_HEADER_LEN + SUBMESH_RECORD_LEN * k + 4,
                    K::Invalid(Invalid::SubMeshCoverage {
                        what: "vertices",
                        covered: end,
                        total: vertices as u64,
                    }),
                ));
            }
            let mut st = IndexState::new(first);
            let mut left = n;
            while left > 0 {
                let byte_at = at;
                let byte = s.bytes::<1>(at)?[0];
                at += 1;
                let in_pair = left.min(2);
                if in_pair == 1 && byte >> 4 != 0 {
                    return Err(s.err(
                        byte_at,
                        K::BadEncoding {
                            what: "unused high nibble of a sub-mesh's last index byte",
                            value: (byte >> 4) as u64,
                        },
                    ));
                }
                for j in 0..in_pair {
                    let code = (byte >> (4 * j)) & 0x0F;
                    let position = out.len();
                    let value: Option<u64> = match code {
                        codec::CODE_NEW => Some(st.high),
                        1..=12 => {
                            let slot = code as usize - 1;
                            if slot >= st.filled {
                                return Err(s.err(
                                    byte_at,
                                    K::BadEncoding {
                                        what: "index code refers to an empty FIFO slot",
                                        value: code as u64,
                                    },
                                ));
                            }
                            Some(st.fifo[slot])
                        }
                        codec::CODE_NEXT => st.anchor.checked_add(1),
                        codec::CODE_PREV => st.anchor.checked_sub(1),
                        _ => {
                            let (v, len) = varint(&s, at)?;
                            at += len;
                            (st.anchor as i64)
                                .checked_add(codec::unzigzag(v))
                                .and_then(|i| u64::try_from(i).ok())
                        }
                    };
                    let i = match value {
                        Some(i) if i >= first && i < end => i,
                        other => {
                            return Err(s.err(
                                byte_at,
                                K::Invalid(Invalid::IndexOutOfSubMesh {
                                    position,
                                    value: other
                                        .map_or(u32::MAX, |v| u32::try_from(v).unwrap_or(u32::MAX)),
                                    submesh: k,
                                    first: sm.first_vertex,
                                    end,
                                }),
                            ));
                        }
                    };
                    st.update(code, i);
                    // i < end <= vertices, a u32.
                    out.push(i as u32);
                }
                left -= in_pair;
            }
        }
        s.exact_len(at as u64)?;
        if out.len() != index_count as usize {
            return Err(err(
                Section::SubMeshes,
                self.base(Section::SubMeshes),
                K::Invalid(Invalid::SubMeshCoverage {
                    what: "indices",
                    covered: out.len() as u64,
                    total: index_count as u64,
                }),
            ));
        }
        Ok(out)
    }

    fn submeshes(&self) -> Result<Vec<SubMesh>, PackError> {
        let s = self.required(Section::SubMeshes)?;
        let count = s.u32(0)?;
        s.zero(4, 4)?;
        let records_end = SUBMESH_HEADER_LEN as u64 + SUBMESH_RECORD_LEN as u64 * count as u64;
        if records_end > s.b.len() as u64 {
            return Err(s.err(
                0,
                K::Length {
                    expected: records_end,
                    actual: s.b.len() as u64,
                },
            ));
        }
        // Checked above: count records fit the section, which fits the file.
        let mut out = Vec::with_capacity(count as usize);
        let mut name_at = records_end as usize;
        for k in 0..count as usize {
            let r = SUBMESH_HEADER_LEN + SUBMESH_RECORD_LEN * k;
            let name_len = s.u32(r + 16)? as usize;
            let role_byte = s.bytes::<1>(r + 20)?[0];
            let role = Role::from_u8(role_byte)
                .ok_or_else(|| s.err(r + 20, K::BadRole { value: role_byte }))?;
            s.zero(r + 21, 3)?;
            let name_bytes = s.slice(name_at, name_len).map_err(|_| {
                s.err(
                    r + 16,
                    K::Length {
                        expected: name_at as u64 + name_len as u64,
                        actual: s.b.len() as u64,
                    },
                )
            })?;
            let name = core::str::from_utf8(name_bytes)
                .map_err(|e| {
                    s.err(
                        name_at + e.valid_up_to(),
                        K::BadUtf8 {
                            what: "sub-mesh name",
                        },
                    )
                })?
                .into();
            name_at += name_len;
            out.push(SubMesh {
                name,
                role,
                first_vertex: s.u32(r)?,
                vertex_count: s.u32(r + 4)?,
                first_index: s.u32(r + 8)?,
                index_count: s.u32(r + 12)?,
            });
        }
        s.exact_len(name_at as u64)?;
        Ok(out)
    }

    fn frame(&self) -> Result<HeadFrame, PackError> {
        let s = self.required(Section::Frame)?;
        s.exact_len(FRAME_LEN as u64)?;
        Ok(HeadFrame {
            rotation: [s.f32x3(0)?, s.f32x3(12)?, s.f32x3(24)?],
            origin: s.f32x3(36)?,
            mm_per_unit: s.f32(48)?,
        })
    }

    fn rig(&self) -> Result<Rig, PackError> {
        let s = self.required(Section::Rig)?;
        if s.b.len() < RIG_HEADER_LEN {
            return Err(s.err(
                0,
                K::Length {
                    expected: RIG_HEADER_LEN as u64,
                    actual: s.b.len() as u64,
                },
            ));
        }
        let count = s.u32(80)?;
        s.zero(84, 12)?;
        let vertex_total = self.vertex_count();
        // Every record takes at least one byte: bound the allocation by the section length.
        let room = (s.b.len() - RIG_HEADER_LEN) as u64;
        if count as u64 > room {
            return Err(s.err(
                80,
                K::Length {
                    expected: RIG_HEADER_LEN as u64 + count as u64,
                    actual: s.b.len() as u64,
                },
            ));
        }
        let mut vertices = Vec::with_capacity(count as usize);
        let mut at = RIG_HEADER_LEN;
        let mut next = 0u64;
        for entry in 0..count as usize {
            let start = at;
            let (head, len) = varint(&s, at)?;
            at += len;
            let flags = (head & ((1 << codec::RIG_FLAG_BITS) - 1)) as u8;
            let index = next.checked_add(head >> codec::RIG_FLAG_BITS);
            let index = match index {
                Some(i) if i < vertex_total => i as u32,
                _ => {
                    return Err(s.err(
                        start,
                        K::Invalid(Invalid::RigVertexOutOfRange {
                            entry,
                            index: index.map_or(u32::MAX, |i| u32::try_from(i).unwrap_or(u32::MAX)),
                            vertices: vertex_total as usize,
                        }),
                    ));
                }
            };
            if flags & codec::RIG_UPPER != 0 && flags & codec::RIG_LOWER != 0 {
                return Err(s.err(start, K::Invalid(Invalid::RigBothLips { entry, index })));
            }
            let mut codes = [0u16; 5];
            for (f, code) in codes.iter_mut().enumerate() {
                if flags & (1 << f) == 0 {
                    continue;
                }
                let q = s.u16(at)?;
                if q == 0 {
                    return Err(s.err(
                        at,
                        K::BadEncoding {
                            what: "rig field flagged present but zero",
                            value: 0,
                        },
                    ));
                }
                if f == 4 && q as i16 == i16::MIN {
                    return Err(s.err(
                        at,
                        K::QuantOutOfRange {
                            what: "rig side",
                            value: i16::MIN as i64,
                        },
                    ));
                }
                *code = q;
                at += 2;
            }
            vertices.push(RigVertex {
                index,
                upper: quant::decode_unorm16(codes[0]),
                lower: quant::decode_unorm16(codes[1]),
                corner: quant::decode_unorm16(codes[2]),
                jaw: quant::decode_unorm16(codes[3]),
                side: quant::decode_snorm16(codes[4] as i16),
            });
            next = index as u64 + 1;
        }
        s.exact_len(at as u64)?;
        Ok(Rig {
            p1: s.f32x3(0)?,
            p2: s.f32x3(12)?,
            p3: s.f32x3(24)?,
            p4: s.f32x3(36)?,
            tmj: s.f32x3(48)?,
            lip_pair: [s.u32(60)?, s.u32(64)?],
            corners: [s.u32(68)?, s.u32(72)?],
            mouth_width_mm: s.f32(76)?,
            vertices,
        })
    }

    fn meta(&self) -> Result<Metadata, PackError> {
        let s = self.required(Section::Metadata)?;
        let source_sha256: [u8; 32] = s.bytes(0)?;
        let tool_len = s.u32(32)? as usize;
        let count = s.u32(36)?;
        let text = |at: usize, n: usize, what: &'static str| -> Result<String, PackError> {
            let b = s.slice(at, n)?;
            core::str::from_utf8(b)
                .map(String::from)
                .map_err(|e| s.err(at + e.valid_up_to(), K::BadUtf8 { what }))
        };
        let tool = text(META_HEADER_LEN, tool_len, "tool name")?;
        let mut at = META_HEADER_LEN + tool_len;
        // Each parameter takes at least 8 bytes: check before allocating.
        let rest = (s.b.len() - at) as u64;
        if count as u64 * 8 > rest {
            return Err(s.err(
                36,
                K::Length {
                    expected: at as u64 + count as u64 * 8,
                    actual: s.b.len() as u64,
                },
            ));
        }
        let mut params: Vec<(String, String)> = Vec::with_capacity(count as usize);
        for entry in 0..count as usize {
            let start = at;
            let kl = s.u32(at)? as usize;
            let vl = s.u32(at + 4)? as usize;
            let k = text(at + 8, kl, "parameter key")?;
            let v = text(at + 8 + kl, vl, "parameter value")?;
            at = at + 8 + kl + vl;
            if params
                .last()
                .is_some_and(|(prev, _)| prev.as_str() >= k.as_str())
            {
                return Err(s.err(
                    start,
                    K::Invalid(Invalid::ParamsNotSorted { entry, key: k }),
                ));
            }
            params.push((k, v));
        }
        s.exact_len(at as u64)?;
        Ok(Metadata {
            tool,
            source_sha256,
            params,
        })
    }

    /// Where in the file a semantic rule broke.
    fn locate(&self, e: &Invalid) -> (Section, usize) {
        use Invalid as I;
        let at = |s: Section, rel: usize| (s, self.base(s).saturating_add(rel));
        let sub = |k: usize, field: usize| {
            at(
                Section::SubMeshes,
                SUBMESH_HEADER_LEN + SUBMESH_RECORD_LEN * k + field,
            )
        };
        // Rig records and indices are variable-length; their decoders check ranges and report
        // exact offsets, so what is left to locate here points at the start of the records.
        let rigv = |_k: usize, _field: usize| at(Section::Rig, RIG_HEADER_LEN);
        match e {
            I::PositionNotFinite { vertex } => at(Section::Positions, vertex * POSITION_STRIDE),
            I::BadBounds { axis, .. } | I::IllConditionedAxis { axis, .. } => {
                at(Section::Mesh, 12 + 4 * axis)
            }
            I::NormalOutOfRange { vertex } | I::NormalNotUnit { vertex, .. } => {
                at(Section::Normals, vertex * NORMAL_STRIDE)
            }
            I::UvNotFinite { vertex } => at(Section::Uvs, vertex * UV_STRIDE),
            I::IndexCountNotTriangles { .. } => at(Section::Mesh, 4),
            I::SubMeshNotContiguous { submesh, what, .. } => {
                sub(*submesh, if *what == "vertex" { 0 } else { 8 })
            }
            I::SubMeshCoverage { .. } => at(Section::SubMeshes, 0),
            I::SubMeshNotTriangles { submesh, .. } => sub(*submesh, 12),
            I::IndexOutOfSubMesh { .. } => at(Section::Indices, 0),
            I::FrameNotFinite { what } => at(
                Section::Frame,
                match *what {
                    "rotation" => 0,
                    "origin" => 36,
                    _ => 48,
                },
            ),
            I::NotARotation { .. } => at(Section::Frame, 0),
            I::BadScale { .. } => at(Section::Frame, 48),
            I::RigNotFinite { what } => at(
                Section::Rig,
                validate::RIG_POINTS
                    .iter()
                    .position(|p| p == what)
                    .map_or(76, |i| 12 * i),
            ),
            I::BadMouthWidth { .. } => at(Section::Rig, 76),
            I::LandmarkOutOfRange { what, .. } => at(
                Section::Rig,
                match *what {
                    "upper inner-lip" => 60,
                    "lower inner-lip" => 64,
                    "left corner" => 68,
                    _ => 72,
                },
            ),
            I::RigVertexOutOfRange { entry, .. } | I::RigNotIncreasing { entry, .. } => {
                rigv(*entry, 0)
            }
            I::RigFactorOutOfRange { entry, factor, .. } => rigv(
                *entry,
                match *factor {
                    "upper" => 4,
                    "lower" => 6,
                    "corner" => 8,
                    "jaw" => 10,
                    _ => 12,
                },
            ),
            I::RigBothLips { entry, .. } => rigv(*entry, 4),
            I::ParamsNotSorted { .. } => at(Section::Metadata, META_HEADER_LEN),
            // Not produced by decoded data (counts come from 32-bit fields, lengths match).
            I::TooMany { .. } | I::VertexArrayLength { .. } => at(Section::Mesh, 0),
        }
    }
}

/// Reads and validates a head pack (every rule of SPEC.md "Reading" and "Validation").
///
/// Never panics and never reads out of bounds, whatever `bytes` holds; any problem is a
/// [`PackError`] naming the section and absolute byte offset. Unknown sections are skipped unless
/// marked critical. Quantized values come back decoded (see SPEC.md "Quantization").
///
/// Cost: O(file length); allocates the decoded pack (at most about 3 × `bytes.len()`).
pub fn read(bytes: &[u8]) -> Result<HeadPack, PackError> {
    PackView::open(bytes)?.decode()
}
