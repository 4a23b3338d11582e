//! Specific hostile and invalid files (checksums re-sealed so the content checks are reached),
//! and packs the writer must refuse. Each asserts the error's kind, section and byte offset.

mod pack_support;

use pack_support::{entry, put_u32, reseal, sample_pack};
use visema_formats::pack::{
    self, HeadPack, Invalid, PackError, PackErrorKind as K, PackView, PackWriteError, Section,
};

fn good() -> (HeadPack, Vec<u8>) {
    let p = sample_pack(20, 15, true, 2);
    let b = pack::write(&p).unwrap();
    (p, b)
}

fn read_sealed(mut b: Vec<u8>) -> PackError {
    reseal(&mut b);
    pack::read(&b).expect_err("hostile file accepted")
}

#[test]
fn not_a_pack() {
    assert_eq!(
        pack::read(&[]).unwrap_err().kind,
        K::Truncated {
            needed: 32,
            available: 0
        }
    );
    let e = pack::read(b"PK\x03\x04 not a head pack at all, a zip").unwrap_err();
    assert_eq!(
        (e.section, e.offset, e.kind),
        (Section::Header, 0, K::BadMagic)
    );
    let (_, b) = good();
    let e = pack::read(&b[..7]).unwrap_err();
    assert_eq!(
        e.kind,
        K::Truncated {
            needed: 32,
            available: 7
        }
    );
    // A text-mode transfer that turned CR LF into LF breaks the signature at byte 4.
    let mut t = b.clone();
    t.remove(4);
    assert_eq!(pack::read(&t).unwrap_err().offset, 4);
}

#[test]
fn versions() {
    let (p, b) = good();
    let mut v2 = b.clone();
    v2[8] = 2;
    let e = read_sealed(v2);
    assert_eq!(
        (e.offset, e.kind),
        (8, K::UnsupportedVersion { major: 2, minor: 0 })
    );
    // A newer minor version of major 1 reads: minors only add optional sections.
    let mut v17 = b.clone();
    v17[10] = 7;
    reseal(&mut v17);
    assert_eq!(pack::read(&v17).unwrap(), pack::quantized(&p).unwrap());
    assert_eq!(PackView::open(&v17).unwrap().version(), (1, 7));
}

#[test]
fn huge_counts_in_small_files_are_errors_not_allocations() {
    let (_, b) = good();
    // Section count: the table cannot fit.
    let mut t = b.clone();
    put_u32(&mut t, 24, u32::MAX);
    let e = read_sealed(t);
    assert_eq!((e.section, e.offset), (Section::Header, 24));
    assert!(
        matches!(
            e.kind,
            K::TableTooLarge {
                count: u32::MAX,
                ..
            }
        ),
        "{e}"
    );

    // Vertex count: the positions section is far too short.
    let (_, mesh, _) = entry(&b, b"MESH");
    let (_, vpos, vpos_len) = entry(&b, b"VPOS");
    let mut t = b.clone();
    put_u32(&mut t, mesh, u32::MAX);
    let e = read_sealed(t);
    assert_eq!((e.section, e.offset), (Section::Positions, vpos));
    assert_eq!(
        e.kind,
        K::Length {
            expected: u32::MAX as u64 * 6,
            actual: vpos_len as u64
        }
    );

    // Index count.
    let mut t = b.clone();
    put_u32(&mut t, mesh + 4, 0xFFFF_FFFF); // a multiple of 3
    let e = read_sealed(t);
    assert_eq!(e.section, Section::Indices);
    assert!(matches!(e.kind, K::Length { .. }));

    // Sub-mesh count, rig vertex count, metadata parameter count, a name length.
    for (kind, field, section) in [
        (b"SUBM", 0, Section::SubMeshes),
        (b"RIG_", 80, Section::Rig),
        (b"META", 36, Section::Metadata),
        (b"SUBM", 8 + 16, Section::SubMeshes),
    ] {
        let (_, off, _) = entry(&b, kind);
        let mut t = b.clone();
        put_u32(&mut t, off + field, u32::MAX);
        let e = read_sealed(t);
        assert_eq!(e.section, section, "{e}");
        assert!(matches!(e.kind, K::Length { .. }), "{e}");
    }
}

#[test]
fn section_table_layout_errors() {
    let (_, b) = good();
    let (e_pos, vpos, vpos_len) = entry(&b, b"VPOS");
    let (e_nrm, _, _) = entry(&b, b"VNRM");
    // Overlap: the normals claim to start where the positions do.
    let mut t = b.clone();
    t[e_nrm + 8..e_nrm + 16].copy_from_slice(&(vpos as u64).to_le_bytes());
    let e = read_sealed(t);
    assert_eq!((e.section, e.offset), (Section::Table, e_nrm + 8));
    assert!(matches!(e.kind, K::Overlap { .. }), "{e}");
    // Misaligned.
    let mut t = b.clone();
    t[e_pos + 8..e_pos + 16].copy_from_slice(&(vpos as u64 + 4).to_le_bytes());
    let e = read_sealed(t);
    assert_eq!(
        e.kind,
        K::Misaligned {
            offset: vpos as u64 + 4
        }
    );
    // Offset past the end: a gap after the previous section.
    let mut t = b.clone();
    t[e_pos + 8..e_pos + 16].copy_from_slice(&(b.len() as u64 + 1600).to_le_bytes());
    assert!(matches!(read_sealed(t).kind, K::Gap { .. }));
    // Length past the end, and a length that overflows offset + length.
    for len in [b.len() as u64, u64::MAX] {
        let mut t = b.clone();
        t[e_pos + 16..e_pos + 24].copy_from_slice(&len.to_le_bytes());
        let e = read_sealed(t);
        assert_eq!((e.section, e.offset), (Section::Table, e_pos + 16));
        assert!(matches!(e.kind, K::OutOfBounds { .. }), "{e}");
    }
    // A shorter length leaves non-zero bytes outside any section.
    let mut t = b.clone();
    t[e_pos + 16..e_pos + 24].copy_from_slice(&(vpos_len as u64 - 16).to_le_bytes());
    assert!(matches!(read_sealed(t).kind, K::Gap { .. }));
    // Reserved bits.
    let mut t = b.clone();
    t[e_pos + 4] = 3;
    assert_eq!(read_sealed(t).kind, K::Reserved { value: 3 });
    let mut t = b.clone();
    t[e_pos + 31] = 1;
    assert_eq!(read_sealed(t).offset, e_pos + 28);
    // File size mismatch and trailing bytes.
    let mut t = b.clone();
    t.extend_from_slice(&[0; 16]);
    assert!(matches!(read_sealed(t).kind, K::FileSize { .. }));
    let mut t = b.clone();
    t.extend_from_slice(&[0; 16]);
    let n = t.len() as u64;
    t[16..24].copy_from_slice(&n.to_le_bytes());
    let e = read_sealed(t);
    assert_eq!(
        e.kind,
        K::TrailingBytes {
            file_size: n,
            expected: b.len() as u64
        }
    );
}

#[test]
fn padding_must_be_zero() {
    let (_, b) = good();
    let (_, mesh, len) = entry(&b, b"MESH");
    assert_eq!(len, 48);
    // MESH is 48 bytes; VPOS follows directly, so look for real padding after VPOS.
    let (_, vpos, vpos_len) = entry(&b, b"VPOS");
    let pad = vpos + vpos_len;
    assert!(pad % 16 != 0, "the sample has padding after the positions");
    let mut t = b.clone();
    t[pad] = 0x55;
    let e = read_sealed(t);
    assert_eq!(
        (e.section, e.offset, e.kind),
        (Section::Padding, pad, K::NonZeroPadding { value: 0x55 })
    );
    let _ = mesh;
}

#[test]
fn unknown_duplicate_and_missing_sections() {
    let (p, b) = good();
    let (e_lang, _, _) = entry(&b, b"LANG");
    // Unknown, not critical: skipped (forward compatibility). The language table is gone.
    let mut t = b.clone();
    t[e_lang..e_lang + 4].copy_from_slice(b"ZZZZ");
    reseal(&mut t);
    let got = pack::read(&t).unwrap();
    let mut want = pack::quantized(&p).unwrap();
    want.language = None;
    assert_eq!(got, want);
    let view = PackView::open(&t).unwrap();
    assert!(
        view.sections()
            .iter()
            .any(|s| s.section == Section::Unknown(*b"ZZZZ"))
    );
    // Unknown and critical: rejected.
    t[e_lang + 4] = 1;
    let e = read_sealed(t);
    assert_eq!(
        (e.section, e.offset, e.kind.clone()),
        (Section::Unknown(*b"ZZZZ"), e_lang, K::UnknownCritical)
    );
    assert_eq!(
        e.to_string(),
        format!(
            "section 'ZZZZ' at byte {e_lang}: unknown critical section (written by a newer tool?)"
        )
    );
    // Duplicate.
    let mut t = b.clone();
    t[e_lang..e_lang + 4].copy_from_slice(b"META");
    let e = read_sealed(t);
    assert_eq!((e.section, e.kind), (Section::Table, K::Duplicate));
    // Missing required section.
    let (e_rig, _, _) = entry(&b, b"RIG_");
    let mut t = b.clone();
    t[e_rig..e_rig + 4].copy_from_slice(b"RIGX");
    t[e_rig + 4] = 0;
    let e = read_sealed(t);
    assert_eq!((e.section, e.kind.clone()), (Section::Rig, K::Missing));
    assert_eq!(e.to_string(), "rig section at byte 32: is missing");
}

#[test]
fn section_checksum_mismatch_names_the_section() {
    let (_, b) = good();
    let (_, rig, _) = entry(&b, b"RIG_");
    let mut t = b.clone();
    t[rig + 100] ^= 0x01;
    let e = pack::read(&t).unwrap_err();
    assert_eq!((e.section, e.offset), (Section::Rig, rig));
    assert!(matches!(e.kind, K::Checksum { .. }));
    assert!(
        e.to_string()
            .starts_with(&format!("rig section at byte {rig}: checksum mismatch"))
    );
    // list_sections still lists a damaged file, flagging the bad section.
    let list = pack::list_sections(&t).unwrap();
    let bad: Vec<_> = list
        .iter()
        .filter(|s| !s.checksum_ok())
        .map(|s| s.section)
        .collect();
    assert_eq!(bad, [Section::Rig]);
}

/// Offsets (absolute) of the rig records and their flags, parsed as SPEC.md §5.8 says.
fn rig_records(b: &[u8], rig: usize, n: usize) -> Vec<(usize, u8)> {
    let mut at = rig + 96;
    let mut out = Vec::new();
    for _ in 0..n {
        let start = at;
        let mut head = 0u64;
        let mut k = 0;
        loop {
            let byte = b[at];
            at += 1;
            head |= ((byte & 0x7F) as u64) << (7 * k);
            k += 1;
            if byte & 0x80 == 0 {
                break;
            }
        }
        let flags = (head & 31) as u8;
        at += 2 * flags.count_ones() as usize;
        out.push((start, flags));
    }
    assert_eq!(
        at,
        rig + entry(b, b"RIG_").2,
        "the records fill the section"
    );
    out
}

#[test]
fn rig_content_errors() {
    let (p, b) = good();
    let n = p.mesh.positions.len();
    let (_, rig, _) = entry(&b, b"RIG_");
    let recs = rig_records(&b, rig, p.rig.vertices.len());
    let rec = |k: usize| recs[k].0;
    // Out of range: the first record's head becomes a gap of 70000 (3-byte varint) with the jaw
    // flag; the reader stops there.
    let head = (70_000u64 << 5) | 8;
    let mut t = b.clone();
    t[rec(0)..rec(0) + 5].copy_from_slice(&[
        (head as u8 & 0x7F) | 0x80,
        ((head >> 7) as u8 & 0x7F) | 0x80,
        ((head >> 14) as u8 & 0x7F) | 0x80,
        (head >> 21) as u8,
        1,
    ]);
    let e = read_sealed(t);
    assert_eq!((e.section, e.offset), (Section::Rig, rec(0)));
    assert_eq!(
        e.to_string(),
        format!(
            "rig section at byte {}: rig vertex 0: vertex index 70000 out of range (mesh has {n} vertices)",
            rec(0)
        )
    );
    // An over-long varint (a trailing zero group).
    let mut t = b.clone();
    t[rec(0)] |= 0x80;
    t[rec(0) + 1] = 0;
    let e = read_sealed(t);
    assert_eq!(e.offset, rec(0));
    assert!(matches!(e.kind, K::BadEncoding { .. }), "{e}");
    // Both lips: add the lower flag to a record with the upper one.
    let k = recs
        .iter()
        .position(|r| r.1 & 1 != 0 && b[r.0] & 0x80 == 0)
        .unwrap();
    let mut t = b.clone();
    t[rec(k)] |= 2;
    let e = read_sealed(t);
    assert_eq!(
        (e.offset, e.kind),
        (
            rec(k),
            K::Invalid(Invalid::RigBothLips {
                entry: k,
                index: p.rig.vertices[k].index
            })
        )
    );
    // A flagged field stored as zero is not canonical; side = -32768 is outside snorm16.
    let k = recs
        .iter()
        .position(|r| r.1 == 8 + 4 + 16 && b[r.0] & 0x80 == 0)
        .unwrap();
    let mut t = b.clone();
    t[rec(k) + 1..rec(k) + 3].fill(0);
    let e = read_sealed(t);
    assert_eq!(e.offset, rec(k) + 1);
    assert!(matches!(e.kind, K::BadEncoding { .. }), "{e}");
    let mut t = b.clone();
    t[rec(k) + 5..rec(k) + 7].copy_from_slice(&i16::MIN.to_le_bytes());
    let e = read_sealed(t);
    assert_eq!(e.offset, rec(k) + 5);
    assert!(matches!(e.kind, K::QuantOutOfRange { .. }));
    // Reserved flag bits do not exist: a record count larger than the records is a length error.
    let mut t = b.clone();
    put_u32(&mut t, rig + 80, p.rig.vertices.len() as u32 + 1);
    assert!(matches!(
        read_sealed(t).kind,
        K::Truncated { .. } | K::Length { .. }
    ));
    // Landmarks.
    let mut t = b.clone();
    put_u32(&mut t, rig + 72, n as u32);
    let e = read_sealed(t);
    assert_eq!(
        (e.offset, e.kind),
        (
            rig + 72,
            K::Invalid(Invalid::LandmarkOutOfRange {
                what: "right corner",
                index: n as u32,
                vertices: n
            })
        )
    );
    // Mouth width and points.
    let mut t = b.clone();
    t[rig + 76..rig + 80].copy_from_slice(&(-1.0f32).to_le_bytes());
    assert_eq!(read_sealed(t).offset, rig + 76);
    let mut t = b.clone();
    t[rig + 40..rig + 44].copy_from_slice(&f32::NAN.to_le_bytes());
    let e = read_sealed(t);
    assert_eq!(
        (e.offset, e.kind),
        (rig + 36, K::Invalid(Invalid::RigNotFinite { what: "P4" }))
    );
}

#[test]
fn mesh_content_errors() {
    let (p, b) = good();
    let (_, mesh, _) = entry(&b, b"MESH");
    let (_, vpos, _) = entry(&b, b"VPOS");
    let (_, nrm, _) = entry(&b, b"VNRM");
    let (_, uv, _) = entry(&b, b"VTEX");
    let (_, idx, _) = entry(&b, b"INDX");
    let (_, sub, _) = entry(&b, b"SUBM");
    let (_, fram, _) = entry(&b, b"FRAM");
    // NaN bounds; min > max.
    let mut t = b.clone();
    t[mesh + 16..mesh + 20].copy_from_slice(&f32::NAN.to_le_bytes());
    let e = read_sealed(t);
    assert_eq!(e.offset, mesh + 16);
    assert!(matches!(
        e.kind,
        K::Invalid(Invalid::BadBounds { axis: 1, .. })
    ));
    let mut t = b.clone();
    t[mesh + 12..mesh + 16].copy_from_slice(&10.0f32.to_le_bytes());
    assert!(matches!(
        read_sealed(t).kind,
        K::Invalid(Invalid::BadBounds { axis: 0, .. })
    ));
    // A box whose steps are finer than f32 can hold (10 km away, a few mm wide).
    let mut t = b.clone();
    t[mesh + 12..mesh + 16].copy_from_slice(&10_000.0f32.to_le_bytes());
    t[mesh + 24..mesh + 28].copy_from_slice(&10_000.01f32.to_le_bytes());
    assert!(matches!(
        read_sealed(t).kind,
        K::Invalid(Invalid::IllConditionedAxis { axis: 0, .. })
    ));
    // A loose box: no vertex reaches the maximum of x any more.
    let mut t = b.clone();
    for v in 0..p.mesh.positions.len() {
        let at = vpos + 6 * v;
        let q = u16::from_le_bytes([t[at], t[at + 1]]);
        if q == u16::MAX {
            t[at..at + 2].copy_from_slice(&(q - 1).to_le_bytes());
        }
    }
    let e = read_sealed(t);
    assert_eq!(
        (e.offset, e.kind),
        (
            mesh + 24,
            K::LooseBounds {
                axis: 0,
                at_max: true
            }
        )
    );
    // An index coding v1 does not define.
    let mut t = b.clone();
    t[mesh + 8] = 4;
    let e = read_sealed(t);
    assert_eq!(e.offset, mesh + 8);
    assert!(matches!(e.kind, K::BadEncoding { value: 4, .. }), "{e}");
    // Octahedral normal code -32768 (every other code pair decodes to a unit normal).
    let mut t = b.clone();
    t[nrm + 4 * 5 + 2..nrm + 4 * 5 + 4].copy_from_slice(&i16::MIN.to_le_bytes());
    let e = read_sealed(t);
    assert_eq!(e.offset, nrm + 4 * 5 + 2);
    assert!(matches!(e.kind, K::QuantOutOfRange { .. }), "{e}");
    // Non-finite UV.
    let mut t = b.clone();
    t[uv + 8 * 3 + 4..uv + 8 * 3 + 8].copy_from_slice(&f32::INFINITY.to_le_bytes());
    assert_eq!(
        read_sealed(t).kind,
        K::Invalid(Invalid::UvNotFinite { vertex: 3 })
    );
    // An index of the skin pointing into the teeth sub-mesh.
    let teeth = p.mesh.submeshes[1].first_vertex;
    // The first byte codes indices 0 and 1: make index 0 an escape to `teeth` (anchor 0,
    // zigzag(teeth) = 2 × teeth as a 2-byte varint) and index 1 "new".
    assert!((64..8192).contains(&teeth));
    let z = 2 * teeth;
    let mut t = b.clone();
    t[idx..idx + 3].copy_from_slice(&[0x0F, (z as u8 & 0x7F) | 0x80, (z >> 7) as u8]);
    let e = read_sealed(t);
    assert_eq!(e.offset, idx);
    assert!(
        matches!(
            e.kind,
            K::Invalid(Invalid::IndexOutOfSubMesh {
                position: 0,
                submesh: 0,
                ..
            })
        ),
        "{e}"
    );
    // A FIFO slot that nothing has filled yet (the first code of the sub-mesh).
    let mut t = b.clone();
    t[idx] = 0x03;
    let e = read_sealed(t);
    assert_eq!(e.offset, idx);
    assert!(matches!(e.kind, K::BadEncoding { value: 3, .. }), "{e}");
    // Sub-mesh coverage: the second sub-mesh starts one vertex late.
    let rec1 = sub + 8 + 24;
    let mut t = b.clone();
    put_u32(&mut t, rec1, teeth + 1);
    let e = read_sealed(t);
    assert_eq!(e.offset, rec1);
    assert!(matches!(
        e.kind,
        K::Invalid(Invalid::SubMeshNotContiguous { submesh: 1, .. })
    ));
    // Role and UTF-8.
    let mut t = b.clone();
    t[rec1 + 20] = 6;
    assert_eq!(read_sealed(t).kind, K::BadRole { value: 6 });
    let name_at = sub + 8 + 24 * 2;
    let mut t = b.clone();
    t[name_at + 1] = 0xFF;
    let e = read_sealed(t);
    assert_eq!(
        (e.offset, e.kind),
        (
            name_at + 1,
            K::BadUtf8 {
                what: "sub-mesh name"
            }
        )
    );
    // Frame: a reflection is not a rotation; zero scale.
    let mut t = b.clone();
    t[fram..fram + 4].copy_from_slice(&1.0f32.to_le_bytes());
    assert!(matches!(
        read_sealed(t).kind,
        K::Invalid(Invalid::NotARotation { .. })
    ));
    let mut t = b.clone();
    t[fram + 48..fram + 52].copy_from_slice(&0.0f32.to_le_bytes());
    let e = read_sealed(t);
    assert_eq!(
        (e.offset, e.kind),
        (fram + 48, K::Invalid(Invalid::BadScale { value: 0.0 }))
    );
}

#[test]
fn metadata_errors() {
    let (_, b) = good();
    let (_, meta, len) = entry(&b, b"META");
    let tool_len = u32::from_le_bytes(b[meta + 32..meta + 36].try_into().unwrap()) as usize;
    // Params: "jaw.band_mm", "lips.inner_mm", ... make the second key sort before the first.
    let second = meta + 40 + tool_len + 8 + 11 + 1;
    assert_eq!(&b[second + 8..second + 8 + 4], b"lips");
    let mut t = b.clone();
    t[second + 8] = b'a';
    let e = read_sealed(t);
    assert_eq!(e.offset, second);
    assert!(matches!(
        e.kind,
        K::Invalid(Invalid::ParamsNotSorted { entry: 1, .. })
    ));
    // Invalid UTF-8 in the tool name.
    let mut t = b.clone();
    t[meta + 40] = 0xC0;
    assert_eq!(read_sealed(t).kind, K::BadUtf8 { what: "tool name" });
    // Fewer parameters than stored: trailing bytes inside the section.
    let mut t = b.clone();
    put_u32(&mut t, meta + 36, 2);
    let e = read_sealed(t);
    assert_eq!(e.section, Section::Metadata);
    assert!(matches!(e.kind, K::Length { actual, .. } if actual == len as u64));
}

fn refused(p: &HeadPack) -> Invalid {
    match pack::write(p) {
        Err(PackWriteError::Invalid(i)) => i,
        other => panic!("writer accepted an invalid pack: {other:?}"),
    }
}

#[test]
fn writer_refuses_invalid_packs() {
    let (p, _) = good();
    let edit = |f: &dyn Fn(&mut HeadPack)| {
        let mut q = p.clone();
        f(&mut q);
        refused(&q)
    };
    assert_eq!(
        edit(&|q| q.mesh.positions[3][1] = f32::NAN),
        Invalid::PositionNotFinite { vertex: 3 }
    );
    assert!(matches!(
        edit(&|q| q.mesh.normals[4] = [0.5, 0.5, 0.0]),
        Invalid::NormalNotUnit { vertex: 4, .. }
    ));
    assert_eq!(
        edit(&|q| q.mesh.normals[4] = [1.5, 0.0, 0.0]),
        Invalid::NormalOutOfRange { vertex: 4 }
    );
    assert!(matches!(
        edit(&|q| {
            q.mesh.normals.pop();
        }),
        Invalid::VertexArrayLength {
            what: "normals",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| {
            q.mesh.uvs.as_mut().unwrap().pop();
        }),
        Invalid::VertexArrayLength { what: "uvs", .. }
    ));
    assert_eq!(
        edit(&|q| q.mesh.uvs.as_mut().unwrap()[2][0] = f32::NAN),
        Invalid::UvNotFinite { vertex: 2 }
    );
    assert!(matches!(
        edit(&|q| {
            q.mesh.indices.pop();
        }),
        Invalid::IndexCountNotTriangles { .. }
    ));
    assert!(matches!(
        edit(&|q| q.mesh.indices[0] = 100_000),
        Invalid::IndexOutOfSubMesh { position: 0, .. }
    ));
    let extra_vertex = |q: &mut HeadPack| {
        q.mesh.positions.push([0.0, 1.6, 0.05]);
        q.mesh.normals.push([0.0, 0.0, 1.0]);
        q.mesh.uvs.as_mut().unwrap().push([0.0, 0.0]);
    };
    assert!(matches!(
        edit(&extra_vertex),
        Invalid::SubMeshCoverage {
            what: "vertices",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| {
            q.mesh.submeshes.pop();
        }),
        Invalid::SubMeshCoverage { .. }
    ));
    assert!(matches!(
        edit(&|q| q.mesh.submeshes[1].first_index += 3),
        Invalid::SubMeshNotContiguous {
            submesh: 1,
            what: "index",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| {
            for v in &mut q.mesh.positions {
                v[0] = v[0] * 1e-3 + 1000.0;
            }
        }),
        Invalid::IllConditionedAxis { axis: 0, .. }
    ));
    assert!(matches!(
        edit(&|q| q.frame.rotation[0][0] = 1.0),
        Invalid::NotARotation { .. }
    ));
    assert!(matches!(
        edit(&|q| q.frame.rotation = [[2.0, 0.0, 0.0], [0.0, 2.0, 0.0], [0.0, 0.0, 2.0]]),
        Invalid::NotARotation { .. }
    ));
    assert_eq!(
        edit(&|q| q.frame.mm_per_unit = 0.0),
        Invalid::BadScale { value: 0.0 }
    );
    assert_eq!(
        edit(&|q| q.frame.origin[2] = f32::INFINITY),
        Invalid::FrameNotFinite { what: "origin" }
    );
    assert_eq!(
        edit(&|q| q.rig.mouth_width_mm = 0.0),
        Invalid::BadMouthWidth { value: 0.0 }
    );
    assert_eq!(
        edit(&|q| q.rig.tmj[1] = f32::NAN),
        Invalid::RigNotFinite { what: "TMJ centre" }
    );
    assert!(matches!(
        edit(&|q| q.rig.lip_pair[1] = 1 << 20),
        Invalid::LandmarkOutOfRange {
            what: "lower inner-lip",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.rig.vertices[0].upper = 1.5),
        Invalid::RigFactorOutOfRange {
            entry: 0,
            factor: "upper",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.rig.vertices[1].side = -1.01),
        Invalid::RigFactorOutOfRange {
            entry: 1,
            factor: "side",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.rig.vertices[2].jaw = f32::NAN),
        Invalid::RigFactorOutOfRange {
            entry: 2,
            factor: "jaw",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.rig.vertices[3].corner = -0.0001),
        Invalid::RigFactorOutOfRange {
            entry: 3,
            factor: "corner",
            ..
        }
    ));
    let k = p.rig.vertices.iter().position(|v| v.upper > 0.0).unwrap();
    assert!(matches!(
        edit(&|q| q.rig.vertices[k].lower = 0.25),
        Invalid::RigBothLips { .. }
    ));
    assert!(matches!(
        edit(&|q| q.rig.vertices.swap(3, 4)),
        Invalid::RigNotIncreasing { entry: 4, .. }
    ));
    assert!(matches!(
        edit(&|q| {
            let v = q.rig.vertices[5];
            q.rig.vertices.insert(5, v);
        }),
        Invalid::RigNotIncreasing { entry: 6, .. }
    ));
    assert!(matches!(
        edit(&|q| q.rig.vertices.last_mut().unwrap().index = 1 << 20),
        Invalid::RigVertexOutOfRange { .. }
    ));
    assert!(matches!(
        edit(&|q| q.meta.params.swap(0, 1)),
        Invalid::ParamsNotSorted { entry: 1, .. }
    ));
    assert!(matches!(
        edit(&|q| q.meta.params[1].0 = q.meta.params[0].0.clone()),
        Invalid::ParamsNotSorted { entry: 1, .. }
    ));
    // Error messages say what to fix.
    let e = pack::write(&{
        let mut q = p.clone();
        q.rig.vertices[0].upper = 1.5;
        q
    })
    .unwrap_err();
    assert_eq!(
        e.to_string(),
        "cannot write head pack: rig vertex 0: upper factor 1.5 is outside [0, 1]"
    );
}

#[test]
fn default_pack_is_refused_not_written() {
    // The empty default has no vertex for the rig's landmarks.
    assert!(matches!(
        refused(&HeadPack::default()),
        Invalid::BadMouthWidth { .. } | Invalid::LandmarkOutOfRange { .. }
    ));
}
