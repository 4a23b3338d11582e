//! Specific hostile and invalid v2 files (checksums re-sealed so the content checks are
//! reached), and packs the writer must refuse. Each asserts the error's kind, section and byte
//! offset. (The v1 reader's own cases are in `pack_v1_compat.rs`.)

mod pack_support;

use pack_support::{
    assert_rejected_at, check_versions, entry, put_f32, put_u32, put_u64, read_edited, read_sealed,
    reseal, sample_pack, sections_of, with_section,
};
use visema_formats::pack::range::{Coder, Encoder, UintModel};
use visema_formats::pack::{
    self, HeadPack, Invalid, PackError, PackErrorKind as K, PackView, PackWriteError, Section,
};

fn good() -> (HeadPack, Vec<u8>) {
    let p = sample_pack(20, 15, true, 2);
    let b = pack::write(&p).unwrap();
    (p, b)
}

fn bad_encoding(e: &PackError, what: &str) -> bool {
    matches!(&e.kind, K::BadEncoding { what: w, .. } if w.contains(what))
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
    // Major 3 is unknown; a newer minor version of major 2 reads.
    assert_eq!(check_versions(&b), pack::quantized(&p).unwrap());
    // A v2 file labelled v1 does not pass for one: v1's required sections and layouts differ.
    let mut v1 = b.clone();
    v1[8] = 1;
    assert!(matches!(
        read_sealed(v1).kind,
        K::Missing | K::Length { .. }
    ));
}

#[test]
fn huge_counts_in_small_files_are_errors_not_allocations() {
    let (_, b) = good();
    // Section count: the table cannot fit.
    let e = read_edited(&b, |t| put_u32(t, 24, u32::MAX));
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

    // Vertex and index counts: more than the streams can hold.
    let (_, mesh, _) = entry(&b, b"MESH");
    for (field, count) in [(0, u32::MAX), (4, 0xFFFF_FFFF), (0, 100_000_000)] {
        let e = read_edited(&b, |t| put_u32(t, mesh + field, count));
        assert_eq!((e.section, e.offset), (Section::Mesh, mesh + field), "{e}");
        assert!(bad_encoding(&e, "count larger than"), "{e}");
    }
    // Rig vertices: more than the mesh has.
    let (_, rig, _) = entry(&b, b"RIG_");
    let e = read_edited(&b, |t| put_u32(t, rig + 80, u32::MAX));
    assert_eq!((e.section, e.offset), (Section::Rig, rig + 80));
    assert!(matches!(e.kind, K::Invalid(Invalid::TooMany { .. })), "{e}");
    // Metadata parameters.
    let (_, meta, _) = entry(&b, b"META");
    let e = read_edited(&b, |t| put_u32(t, meta + 36, u32::MAX));
    assert_eq!(e.section, Section::Metadata);
    assert!(matches!(e.kind, K::Length { .. }), "{e}");
    // Sub-mesh count (a varint): far more records than the section holds.
    let t = with_section(&b, b"SUBM", |s| {
        s[0] = 0xFF;
        s.splice(1..1, [0xFF, 0xFF, 0x0F]);
    });
    let e = pack::read(&t).unwrap_err();
    assert_eq!(e.section, Section::SubMeshes);
    assert!(matches!(e.kind, K::Length { .. }), "{e}");
    // Normal corrections: a count no stream of this length holds.
    let (_, nrm, _) = entry(&b, b"VNRM");
    let e = read_edited(&b, |t| put_u32(t, nrm, u32::MAX));
    assert_eq!((e.section, e.offset), (Section::Normals, nrm));
    assert!(bad_encoding(&e, "count larger than"), "{e}");
}

#[test]
fn section_table_layout_errors() {
    let (_, b) = good();
    let (e_pos, vpos, vpos_len) = entry(&b, b"VPOS");
    let (e_nrm, _, _) = entry(&b, b"VNRM");
    // Overlap: the normals claim to start where the positions do.
    let e = read_edited(&b, |t| put_u64(t, e_nrm + 8, vpos as u64));
    assert_eq!((e.section, e.offset), (Section::Table, e_nrm + 8));
    assert!(matches!(e.kind, K::Overlap { .. }), "{e}");
    // Misaligned.
    let e = read_edited(&b, |t| put_u64(t, e_pos + 8, vpos as u64 + 4));
    assert_eq!(
        e.kind,
        K::Misaligned {
            offset: vpos as u64 + 4
        }
    );
    // Offset past the end: a gap after the previous section.
    assert!(matches!(
        read_edited(&b, |t| put_u64(t, e_pos + 8, b.len() as u64 + 1600)).kind,
        K::Gap { .. }
    ));
    // Length past the end, and a length that overflows offset + length.
    for len in [b.len() as u64, u64::MAX] {
        let e = read_edited(&b, |t| put_u64(t, e_pos + 16, len));
        assert_eq!((e.section, e.offset), (Section::Table, e_pos + 16));
        assert!(matches!(e.kind, K::OutOfBounds { .. }), "{e}");
    }
    // A shorter length leaves non-zero bytes outside any section.
    assert!(matches!(
        read_edited(&b, |t| put_u64(t, e_pos + 16, vpos_len as u64 - 16)).kind,
        K::Gap { .. }
    ));
    // Reserved bits.
    assert_eq!(
        read_edited(&b, |t| t[e_pos + 4] = 3).kind,
        K::Reserved { value: 3 }
    );
    assert_eq!(read_edited(&b, |t| t[e_pos + 31] = 1).offset, e_pos + 28);
    // File size mismatch and trailing bytes.
    assert!(matches!(
        read_edited(&b, |t| t.extend_from_slice(&[0; 16])).kind,
        K::FileSize { .. }
    ));
    let mut t = b.clone();
    t.extend_from_slice(&[0; 16]);
    let n = t.len() as u64;
    put_u64(&mut t, 16, n);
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
    let (_, sub, sub_len) = entry(&b, b"SUBM");
    let pad = sub + sub_len;
    assert!(pad % 16 != 0, "the sample has padding after the sub-meshes");
    let e = read_edited(&b, |t| t[pad] = 0x55);
    assert_eq!(
        (e.section, e.offset, e.kind),
        (Section::Padding, pad, K::NonZeroPadding { value: 0x55 })
    );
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
    let e = read_edited(&b, |t| t[e_lang..e_lang + 4].copy_from_slice(b"META"));
    assert_eq!((e.section, e.kind), (Section::Table, K::Duplicate));
    // Missing required sections (the normal corrections are optional).
    for (kind, section) in [(b"RIG_", Section::Rig), (b"INDX", Section::Indices)] {
        let (e_at, _, _) = entry(&b, kind);
        let e = read_edited(&b, |t| {
            t[e_at] = b'Z';
            t[e_at + 4] = 0;
        });
        assert_eq!((e.section, e.kind.clone()), (section, K::Missing));
    }
    let s: Vec<_> = sections_of(&b)
        .into_iter()
        .filter(|s| &s.0 != b"VNRM")
        .collect();
    let without = pack_support::assemble(2, &s);
    let q = pack::read(&without).unwrap();
    assert_ne!(q.mesh.normals, pack::read(&b).unwrap().mesh.normals);
}

#[test]
fn section_checksum_mismatch_names_the_section() {
    let (_, b) = good();
    let (_, rig, _) = entry(&b, b"RIG_");
    let mut t = b.clone();
    t[rig + 90] ^= 0x01;
    let e = pack::read(&t).unwrap_err();
    assert_eq!((e.section, e.offset), (Section::Rig, rig));
    assert!(matches!(e.kind, K::Checksum { .. }));
    assert!(
        e.to_string()
            .starts_with(&format!("rig section at byte {rig}: checksum mismatch"))
    );
    let list = pack::list_sections(&t).unwrap();
    let bad: Vec<_> = list
        .iter()
        .filter(|s| !s.checksum_ok())
        .map(|s| s.section)
        .collect();
    assert_eq!(bad, [Section::Rig]);
}

#[test]
fn streams_must_end_exactly_at_their_section_end() {
    let (_, b) = good();
    for (kind, section, header) in [
        (b"INDX", Section::Indices, 0),
        (b"VPOS", Section::Positions, 28),
        (b"VTEX", Section::Uvs, 20),
        (b"RIG_", Section::Rig, 84),
        (b"VNRM", Section::Normals, 4),
    ] {
        let (_, at, len) = entry(&b, kind);
        // One byte more: the decoder stops before it.
        let t = with_section(&b, kind, |s| s.push(0));
        let e = pack::read(&t).unwrap_err();
        assert_eq!(e.section, section, "{e}");
        assert!(
            bad_encoding(&e, "bytes after the end") || bad_encoding(&e, "outside"),
            "{kind:?}: {e}"
        );
        // Cut in half: the stream ends early (or decodes garbage the checks refuse).
        let t = with_section(&b, kind, |s| s.truncate(header + (len - header) / 2));
        let e = pack::read(&t).unwrap_err();
        assert_eq!(e.section, section, "{kind:?}: {e}");
        assert!(
            e.offset >= PackView::open(&t).unwrap().info(section).unwrap().offset,
            "{e}"
        );
        let _ = at;
    }
}

#[test]
fn position_grid_errors() {
    let (_, b) = good();
    let (_, vpos, _) = entry(&b, b"VPOS");
    // The step is the one the frame's scale calls for, and nothing else.
    let mut t = b.clone();
    let step = f32::from_le_bytes(t[vpos + 12..vpos + 16].try_into().unwrap());
    assert_eq!(step, pack::position_step(1000.0));
    put_f32(&mut t, vpos + 12, step * 2.0);
    let e = read_sealed(t);
    assert_eq!(e.offset, vpos + 12);
    assert!(bad_encoding(&e, "grid step"), "{e}");
    // A non-finite origin.
    assert!(bad_encoding(
        &read_edited(&b, |t| put_f32(t, vpos + 4, f32::NAN)),
        "not finite"
    ));
    // More steps than a pack holds.
    assert!(matches!(
        read_edited(&b, |t| put_u32(t, vpos + 16, 1 << 24)).kind,
        K::Invalid(Invalid::GridTooLarge { axis: 0, .. })
    ));
    // A grid 10 km from the origin: the 10 µm step is finer than f32 holds there.
    assert!(matches!(
        read_edited(&b, |t| put_f32(t, vpos, 10_000.0f32)).kind,
        K::Invalid(Invalid::GridTooFine { .. })
    ));
    // A loose grid: no vertex has the largest code on x any more. (One more step can be
    // legitimate: a prediction clamped at the old end now lands one further.)
    let mut t = b.clone();
    let max = u32::from_le_bytes(t[vpos + 16..vpos + 20].try_into().unwrap());
    put_u32(&mut t, vpos + 16, 2 * max + 100);
    let e = read_sealed(t);
    assert_eq!(e.section, Section::Positions);
    assert!(bad_encoding(&e, "not tight"), "{e}");
    // A smaller grid than the codes need.
    let e = read_edited(&b, |t| put_u32(t, vpos + 16, max / 2));
    assert!(
        bad_encoding(&e, "outside the grid") || bad_encoding(&e, "not tight"),
        "{e}"
    );
    // Texture coordinates: their step is 2^-14.
    let (_, uv, _) = entry(&b, b"VTEX");
    let e = read_edited(&b, |t| put_f32(t, uv + 8, 1.0f32 / 4096.0));
    assert_eq!(e.offset, uv + 8);
    assert!(bad_encoding(&e, "grid step"), "{e}");
}

/// A `VNRM` section written from SPEC.md §B.7 by hand: one coder, the gap and the two step
/// counts of each correction through their own adaptive integer codes.
fn corrections_section(fixes: &[(u32, [i64; 2])]) -> Vec<u8> {
    let mut e = Encoder::new();
    let (mut gap, mut u, mut v) = (
        UintModel::default(),
        UintModel::default(),
        UintModel::default(),
    );
    let mut next = 0u64;
    for &(vertex, k) in fixes {
        gap.code(&mut e, vertex as u64 - next);
        u.code_signed(&mut e, k[0]);
        v.code_signed(&mut e, k[1]);
        next = vertex as u64 + 1;
    }
    let mut s = (fixes.len() as u32).to_le_bytes().to_vec();
    s.extend(e.finish());
    s
}

#[test]
fn normal_corrections_are_checked() {
    let (_, b) = good();
    let plain = pack::read(&b).unwrap();
    // A correction by 20 steps on both coordinates of vertex 7: applied.
    let t = with_section(&b, b"VNRM", |s| *s = corrections_section(&[(7, [20, -20])]));
    let q = pack::read(&t).unwrap();
    assert_ne!(q.mesh.normals[7], plain.mesh.normals[7]);
    assert_eq!(q.mesh.positions, plain.mesh.positions);
    // A correction of zero steps is the recomputed normal: not canonical, refused.
    let t = with_section(&b, b"VNRM", |s| *s = corrections_section(&[(7, [0, 0])]));
    let e = pack::read(&t).unwrap_err();
    assert_eq!(e.section, Section::Normals);
    assert!(bad_encoding(&e, "within the tolerance"), "{e}");
    // Out of range: a vertex past the mesh, a code past 32767.
    let n = plain.mesh.positions.len() as u32;
    let t = with_section(&b, b"VNRM", |s| *s = corrections_section(&[(n, [20, 0])]));
    assert!(bad_encoding(&pack::read(&t).unwrap_err(), "out of range"));
    let t = with_section(&b, b"VNRM", |s| *s = corrections_section(&[(3, [2000, 0])]));
    assert!(bad_encoding(&pack::read(&t).unwrap_err(), "out of range"));
    // A count larger than the corrections: the stream ends early.
    let t = with_section(&b, b"VNRM", |s| {
        *s = corrections_section(&[(7, [20, -20])]);
        s[0] = 2;
    });
    assert_eq!(pack::read(&t).unwrap_err().section, Section::Normals);
}

#[test]
fn rig_header_and_mouth_line_errors() {
    let (p, b) = good();
    let n = p.mesh.positions.len();
    let (_, rig, _) = entry(&b, b"RIG_");
    // One record more or fewer than the stream holds.
    for delta in [1i64, -1] {
        let mut t = b.clone();
        let count = u32::from_le_bytes(t[rig + 80..rig + 84].try_into().unwrap());
        put_u32(&mut t, rig + 80, (count as i64 + delta) as u32);
        let e = read_sealed(t);
        assert_eq!(e.section, Section::Rig);
        assert!(bad_encoding(&e, "rig vertices than the header says"), "{e}");
    }
    // The rig's header fields (the same layout in v1 and v2).
    pack_support::assert_rig_header_errors(&b, n);
    // The mouth line: a vertex past the mesh, no pair at all.
    let (_, ml, ml_len) = entry(&b, b"MLIN");
    assert_eq!(b[ml], 20, "20 pairs");
    let t = with_section(&b, b"MLIN", |s| {
        // The first pair's upper vertex as zigzag(n) (a 2-byte varint).
        let z = 2 * n as u64;
        s.splice(1..2, [(z as u8 & 0x7F) | 0x80, (z >> 7) as u8]);
    });
    let e = pack::read(&t).unwrap_err();
    assert!(
        matches!(
            e.kind,
            K::Invalid(Invalid::MouthLineOutOfRange { pair: 0, .. })
        ),
        "{e}"
    );
    let t = with_section(&b, b"MLIN", |s| *s = vec![0]);
    assert!(bad_encoding(&pack::read(&t).unwrap_err(), "pair count"));
    let t = with_section(&b, b"MLIN", |s| s.push(0));
    assert!(matches!(pack::read(&t).unwrap_err().kind, K::Length { .. }));
    let _ = ml_len;
}

#[test]
fn mesh_and_submesh_errors() {
    let (p, b) = good();
    let (_, mesh, _) = entry(&b, b"MESH");
    let (_, sub, _) = entry(&b, b"SUBM");
    let (_, fram, _) = entry(&b, b"FRAM");
    // An index coding v2 does not define, reserved bytes, an index count not of triangles.
    let e = read_edited(&b, |t| t[mesh + 8] = 1);
    assert_eq!(e.offset, mesh + 8);
    assert!(matches!(e.kind, K::BadEncoding { value: 1, .. }), "{e}");
    assert_eq!(
        read_edited(&b, |t| t[mesh + 15] = 1).kind,
        K::Reserved { value: 1 }
    );
    assert!(matches!(
        read_edited(&b, |t| put_u32(
            t,
            mesh + 4,
            p.mesh.indices.len() as u32 - 1
        ))
        .kind,
        K::Invalid(Invalid::IndexCountNotTriangles { .. })
    ));
    // Sub-meshes: coverage (a vertex more in the first), the role byte, UTF-8.
    // Record 0: vertex count 300 (2-byte varint), index count 1596 (2 bytes), role, name length.
    assert_eq!(&b[sub..sub + 7], &[2, 0xAC, 0x02, 0xBC, 0x0C, 0, 9]);
    let e = read_edited(&b, |t| t[sub + 1] = 0xAD);
    assert_eq!(e.section, Section::SubMeshes);
    assert!(
        matches!(e.kind, K::Invalid(Invalid::SubMeshCoverage { .. })),
        "{e}"
    );
    for role in [9u8, 0xFF] {
        assert_rejected_at(
            &b,
            |t| t[sub + 5] = role,
            sub + 5,
            K::BadRole { value: role },
        );
    }
    pack_support::assert_name_utf8_checked(&b, sub + 8);
    // Frame: a reflection is not a rotation; zero scale (the grid step follows the scale, so
    // the positions' check would fail too: the frame is read first).
    assert!(matches!(
        read_edited(&b, |t| put_f32(t, fram, 1.0f32)).kind,
        K::Invalid(Invalid::NotARotation { .. }) | K::BadEncoding { .. }
    ));
    let e = read_edited(&b, |t| put_f32(t, fram + 48, 0.0f32));
    assert!(
        e.section == Section::Positions || e.offset == fram + 48,
        "{e}"
    );
}

#[test]
fn metadata_errors() {
    let (_, b) = good();
    // The same META layout in v1 and v2.
    pack_support::assert_metadata_errors(&b);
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
    // The refusals known to the last field, one row each (the row number names a failure).
    type Edit<'a> = &'a dyn Fn(&mut HeadPack);
    let exact: [(Edit, Invalid); 7] = [
        (
            &|q| q.mesh.positions[3][1] = f32::NAN,
            Invalid::PositionNotFinite { vertex: 3 },
        ),
        (
            &|q| q.mesh.normals[4] = [1.5, 0.0, 0.0],
            Invalid::NormalOutOfRange { vertex: 4 },
        ),
        (
            &|q| q.mesh.uvs.as_mut().unwrap()[2][0] = f32::NAN,
            Invalid::UvNotFinite { vertex: 2 },
        ),
        (
            &|q| q.frame.mm_per_unit = 0.0,
            Invalid::BadScale { value: 0.0 },
        ),
        (
            &|q| q.frame.origin[2] = f32::INFINITY,
            Invalid::FrameNotFinite { what: "origin" },
        ),
        (
            &|q| q.rig.mouth_width_mm = 0.0,
            Invalid::BadMouthWidth { value: 0.0 },
        ),
        (
            &|q| q.rig.tmj[1] = f32::NAN,
            Invalid::RigNotFinite { what: "TMJ centre" },
        ),
    ];
    for (row, (f, want)) in exact.into_iter().enumerate() {
        assert_eq!(edit(f), want, "row {row}");
    }
    assert!(matches!(
        edit(&|q| q.mesh.normals[4] = [0.5, 0.5, 0.0]),
        Invalid::NormalNotUnit { vertex: 4, .. }
    ));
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
    // A head 1 km from its origin (mm grid finer than f32 there) or 200 m across.
    assert!(matches!(
        edit(&|q| {
            for v in &mut q.mesh.positions {
                v[0] += 1000.0;
            }
        }),
        Invalid::GridTooFine {
            what: "positions",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.mesh.positions[0][2] = 200.0),
        Invalid::GridTooLarge {
            what: "positions",
            axis: 2,
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.mesh.uvs.as_mut().unwrap()[0][1] = 5000.0),
        Invalid::GridTooLarge {
            what: "texture coordinates",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.frame.rotation[0][0] = 1.0),
        Invalid::NotARotation { .. }
    ));
    assert!(matches!(
        edit(&|q| q.rig.lip_pair[1] = 1 << 20),
        Invalid::LandmarkOutOfRange {
            what: "lower inner-lip",
            ..
        }
    ));
    assert!(matches!(
        edit(&|q| q.rig.mouth_line[3][1] = 1 << 20),
        Invalid::MouthLineOutOfRange { pair: 3, .. }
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
        edit(&|q| q.rig.vertices.last_mut().unwrap().index = 1 << 20),
        Invalid::RigVertexOutOfRange { .. }
    ));
    assert!(matches!(
        edit(&|q| q.meta.params.swap(0, 1)),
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
    let e = pack::write(&{
        let mut q = p.clone();
        q.mesh.positions[0][2] = 200.0;
        q
    })
    .unwrap_err();
    assert!(e.to_string().contains("is the unit right?"), "{e}");
}

#[test]
fn default_pack_is_refused_not_written() {
    // The empty default has no vertex for the rig's landmarks.
    assert!(matches!(
        refused(&HeadPack::default()),
        Invalid::BadMouthWidth { .. } | Invalid::LandmarkOutOfRange { .. }
    ));
}

#[test]
fn the_coder_is_usable_from_the_spec_alone() {
    // The public range coder is what the hand-made VNRM above uses; a decision it codes comes
    // back (a reader written from SPEC.md §B.3 needs nothing else).
    let mut e = Encoder::new();
    let mut p = 1024u16;
    e.bit(&mut p, 1);
    assert_eq!(e.finish().len(), 4);
}
