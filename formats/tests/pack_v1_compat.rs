//! Head pack v1 files still load (issue 16: "v1 packs still load"): the committed v1 files of
//! `tests/data/` (written by the last v1 writer) decode to exactly what the v1 reader decoded
//! them to, every corruption of them is still rejected and located, and writing one gives a
//! v2 pack of the same head. The v1 content checks below are the v1 reader's tests, kept on
//! the committed v1 sample.

mod pack_support;

use pack_support::{
    assert_rejected_at, check_versions, content_digest, entry, put_f32, put_u32, read_edited,
    read_sealed, sample_pack,
};
use visema_formats::pack::{self, HeadPack, Invalid, PackErrorKind as K, PackView, Role, Section};

const V1_SAMPLE: &[u8] = include_bytes!("data/v1-sample.vpk");
const V1_MEDIAPIPE: &[u8] = include_bytes!("data/v1-mediapipe.vpk");

/// What the v1 reader decoded the committed files to (`content_digest`, computed with the v1
/// reader at commit c585144 before any v2 change).
const V1_SAMPLE_DIGEST: u64 = 0xee6d_c0d3_f287_e10d;
const V1_MEDIAPIPE_DIGEST: u64 = 0x4c48_7324_39b5_e362;

/// The v1 sample and the pack it was written from.
fn good() -> (HeadPack, Vec<u8>) {
    (sample_pack(9, 7, true, 2), V1_SAMPLE.to_vec())
}

#[test]
fn v1_files_decode_as_the_v1_reader_decoded_them() {
    for (name, bytes, digest) in [
        ("v1-sample", V1_SAMPLE, V1_SAMPLE_DIGEST),
        ("v1-mediapipe", V1_MEDIAPIPE, V1_MEDIAPIPE_DIGEST),
    ] {
        let view = PackView::open(bytes).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(view.version(), (1, 0), "{name}");
        let p = view.decode().unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(content_digest(&p), digest, "{name} decodes differently");
        assert!(p.rig.mouth_line.is_empty(), "v1 has no mouth line");
        assert!(
            p.mesh
                .submeshes
                .iter()
                .all(|s| s.role as u8 <= Role::Other as u8)
        );
        let s = pack::summary(bytes).unwrap();
        assert_eq!(s.version, (1, 0));
        assert_eq!(s.position_step, None);
        assert_eq!(s.stored_normals, p.mesh.positions.len());
    }
    // The sample is the pack it was written from, within v1's 16-bit quantization.
    let (src, b) = good();
    let p = pack::read(&b).unwrap();
    assert_eq!(
        p.mesh.indices, src.mesh.indices,
        "v1 kept the triangle order"
    );
    assert_eq!(p.rig.vertices.len(), src.rig.vertices.len());
    for (a, q) in src.mesh.positions.iter().zip(&p.mesh.positions) {
        for k in 0..3 {
            assert!((a[k] - q[k]).abs() < 3e-6, "{a:?} {q:?}");
        }
    }
}

#[test]
fn a_v1_pack_rewrites_as_v2_of_the_same_head() {
    for bytes in [V1_SAMPLE, V1_MEDIAPIPE] {
        let v1 = pack::read(bytes).unwrap();
        let v2 = pack::write(&v1).unwrap();
        assert_eq!(PackView::open(&v2).unwrap().version(), (2, 0));
        assert!(v2.len() < bytes.len(), "{} -> {}", bytes.len(), v2.len());
        let back = pack::read(&v2).unwrap();
        assert_eq!(
            pack_support::triangle_sets(&back),
            pack_support::triangle_sets(&v1)
        );
        let bound = pack::position_error_bound(&v1);
        for (a, q) in v1.mesh.positions.iter().zip(&back.mesh.positions) {
            for k in 0..3 {
                assert!((a[k] - q[k]).abs() <= bound[k]);
            }
        }
        assert_eq!(back.rig.lip_pair, v1.rig.lip_pair);
        assert_eq!(back.meta, v1.meta);
    }
}

#[test]
fn every_single_bit_flip_of_a_v1_pack_is_rejected() {
    let b = V1_SAMPLE;
    let mut n = 0;
    for at in 0..b.len() {
        for bit in 0..8 {
            let mut bad = b.to_vec();
            bad[at] ^= 1 << bit;
            let e = pack::read(&bad).expect_err("corrupt v1 file accepted");
            assert!(e.offset <= b.len());
            n += 1;
        }
    }
    assert!(n > 19_000, "{n}");
}

#[test]
fn v1_versions() {
    let (p, b) = good();
    // Major 3 is unknown; a newer minor version of major 1 reads.
    assert_eq!(content_digest(&check_versions(&b)), V1_SAMPLE_DIGEST);
    let _ = p;
}

#[test]
fn v1_huge_counts_in_small_files_are_errors_not_allocations() {
    let (_, b) = good();
    // (The section count is the container's, the same as v2's: pack_hostile.rs.)
    // Vertex count: the positions section is far too short.
    let (_, mesh, _) = entry(&b, b"MESH");
    let (_, vpos, vpos_len) = entry(&b, b"VPOS");
    let e = read_edited(&b, |t| put_u32(t, mesh, u32::MAX));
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
        let e = read_edited(&b, |t| put_u32(t, off + field, u32::MAX));
        assert_eq!(e.section, section, "{e}");
        assert!(matches!(e.kind, K::Length { .. }), "{e}");
    }
}

#[test]
fn v1_padding_must_be_zero() {
    let (_, b) = good();
    let (_, mesh, len) = entry(&b, b"MESH");
    assert_eq!(len, 48);
    // MESH is 48 bytes; VPOS follows directly, so look for real padding after VPOS.
    let (_, vpos, vpos_len) = entry(&b, b"VPOS");
    let pad = vpos + vpos_len;
    assert!(pad % 16 != 0, "the sample has padding after the positions");
    let e = read_edited(&b, |t| t[pad] = 0x55);
    assert_eq!(
        (e.section, e.offset, e.kind),
        (Section::Padding, pad, K::NonZeroPadding { value: 0x55 })
    );
    let _ = mesh;
}

/// Offsets (absolute) of the rig records and their flags, parsed as SPEC.md §A.5.8 says.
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
fn v1_rig_content_errors() {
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
    let e = read_edited(&b, |t| {
        t[rec(0)] |= 0x80;
        t[rec(0) + 1] = 0;
    });
    assert_eq!(e.offset, rec(0));
    assert!(matches!(e.kind, K::BadEncoding { .. }), "{e}");
    // Both lips: add the lower flag to a record with the upper one.
    let k = recs
        .iter()
        .position(|r| r.1 & 1 != 0 && b[r.0] & 0x80 == 0)
        .unwrap();
    assert_rejected_at(
        &b,
        |t| t[rec(k)] |= 2,
        rec(k),
        K::Invalid(Invalid::RigBothLips {
            entry: k,
            index: p.rig.vertices[k].index,
        }),
    );
    // A flagged field stored as zero is not canonical; side = -32768 is outside snorm16.
    let k = recs
        .iter()
        .position(|r| r.1 == 8 + 4 + 16 && b[r.0] & 0x80 == 0)
        .unwrap();
    let e = read_edited(&b, |t| t[rec(k) + 1..rec(k) + 3].fill(0));
    assert_eq!(e.offset, rec(k) + 1);
    assert!(matches!(e.kind, K::BadEncoding { .. }), "{e}");
    let e = read_edited(&b, |t| {
        t[rec(k) + 5..rec(k) + 7].copy_from_slice(&i16::MIN.to_le_bytes())
    });
    assert_eq!(e.offset, rec(k) + 5);
    assert!(matches!(e.kind, K::QuantOutOfRange { .. }));
    // Reserved flag bits do not exist: a record count larger than the records is a length error.
    assert!(matches!(
        read_edited(&b, |t| put_u32(
            t,
            rig + 80,
            p.rig.vertices.len() as u32 + 1
        ))
        .kind,
        K::Truncated { .. } | K::Length { .. }
    ));
    // The rig's header fields (the same layout in v1 and v2).
    pack_support::assert_rig_header_errors(&b, n);
}

#[test]
fn v1_mesh_content_errors() {
    let (p, b) = good();
    let (_, mesh, _) = entry(&b, b"MESH");
    let (_, vpos, _) = entry(&b, b"VPOS");
    let (_, nrm, _) = entry(&b, b"VNRM");
    let (_, uv, _) = entry(&b, b"VTEX");
    let (_, idx, _) = entry(&b, b"INDX");
    let (_, sub, _) = entry(&b, b"SUBM");
    let (_, fram, _) = entry(&b, b"FRAM");
    // NaN bounds; min > max.
    let e = read_edited(&b, |t| put_f32(t, mesh + 16, f32::NAN));
    assert_eq!(e.offset, mesh + 16);
    assert!(matches!(
        e.kind,
        K::Invalid(Invalid::BadBounds { axis: 1, .. })
    ));
    assert!(matches!(
        read_edited(&b, |t| put_f32(t, mesh + 12, 10.0f32)).kind,
        K::Invalid(Invalid::BadBounds { axis: 0, .. })
    ));
    // A box whose steps are finer than f32 can hold (10 km away, a few mm wide).
    assert!(matches!(
        read_edited(&b, |t| {
            put_f32(t, mesh + 12, 10_000.0f32);
            put_f32(t, mesh + 24, 10_000.01f32);
        })
        .kind,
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
    let e = read_edited(&b, |t| t[mesh + 8] = 4);
    assert_eq!(e.offset, mesh + 8);
    assert!(matches!(e.kind, K::BadEncoding { value: 4, .. }), "{e}");
    // Octahedral normal code -32768 (every other code pair decodes to a unit normal).
    let e = read_edited(&b, |t| {
        t[nrm + 4 * 5 + 2..nrm + 4 * 5 + 4].copy_from_slice(&i16::MIN.to_le_bytes())
    });
    assert_eq!(e.offset, nrm + 4 * 5 + 2);
    assert!(matches!(e.kind, K::QuantOutOfRange { .. }), "{e}");
    // Non-finite UV.
    assert_eq!(
        read_edited(&b, |t| put_f32(t, uv + 8 * 3 + 4, f32::INFINITY)).kind,
        K::Invalid(Invalid::UvNotFinite { vertex: 3 })
    );
    // An index of the skin pointing into the teeth sub-mesh.
    let teeth = p.mesh.submeshes[1].first_vertex;
    // The first byte codes indices 0 and 1: make index 0 an escape to `teeth` (anchor 0,
    // zigzag(teeth) = 2 × teeth, a 1-byte varint here) and index 1 "new"; the sub-mesh's
    // codes then run one byte longer, which the check stops before.
    assert!((1..64).contains(&teeth));
    let z = 2 * teeth;
    let e = read_edited(&b, |t| t[idx..idx + 2].copy_from_slice(&[0x0F, z as u8]));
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
    let e = read_edited(&b, |t| t[idx] = 0x03);
    assert_eq!(e.offset, idx);
    assert!(matches!(e.kind, K::BadEncoding { value: 3, .. }), "{e}");
    // Sub-mesh coverage: the second sub-mesh starts one vertex late.
    let rec1 = sub + 8 + 24;
    let e = read_edited(&b, |t| put_u32(t, rec1, teeth + 1));
    assert_eq!(e.offset, rec1);
    assert!(matches!(
        e.kind,
        K::Invalid(Invalid::SubMeshNotContiguous { submesh: 1, .. })
    ));
    // Role and UTF-8: v1 has roles 0..=5 only (6..=8 came with v2).
    for role in [6u8, 9] {
        assert_eq!(
            read_edited(&b, |t| t[rec1 + 20] = role).kind,
            K::BadRole { value: role }
        );
    }
    let name_at = sub + 8 + 24 * 2;
    pack_support::assert_name_utf8_checked(&b, name_at + 1);
    // Frame: a reflection is not a rotation; zero scale.
    assert!(matches!(
        read_edited(&b, |t| put_f32(t, fram, 1.0f32)).kind,
        K::Invalid(Invalid::NotARotation { .. })
    ));
    assert_rejected_at(
        &b,
        |t| put_f32(t, fram + 48, 0.0f32),
        fram + 48,
        K::Invalid(Invalid::BadScale { value: 0.0 }),
    );
}

#[test]
fn v1_metadata_errors() {
    let (_, b) = good();
    // The same META layout in v1 and v2.
    pack_support::assert_metadata_errors(&b);
}
