//! Head pack round trips: write → read gives the same data within the documented quantization
//! bounds, write → read → write gives the same bytes, and the writer is deterministic. On
//! synthetic packs (16- and 32-bit indices) and on the corpus's real MediaPipe face mesh.

mod pack_support;

use pack_support::{mediapipe_pack, sample_pack};
use visema_formats::pack::{
    self, FACTOR_ERROR, HeadPack, NORMAL_ANGLE_ERROR, NORMAL_ERROR, PackView, Role, SIDE_ERROR,
    Section, SubMesh,
};

/// Asserts that `got` is `want` up to the quantization bounds of SPEC.md, and exactly equal
/// where the format stores values exactly.
fn assert_within_bounds(want: &HeadPack, got: &HeadPack) {
    let bound = pack::position_error_bound(&want.mesh);
    assert_eq!(want.mesh.positions.len(), got.mesh.positions.len());
    for (i, (a, b)) in want
        .mesh
        .positions
        .iter()
        .zip(&got.mesh.positions)
        .enumerate()
    {
        for k in 0..3 {
            assert!(
                (a[k] - b[k]).abs() <= bound[k],
                "vertex {i} axis {k}: {} vs {} (bound {})",
                a[k],
                b[k],
                bound[k]
            );
        }
    }
    for (a, b) in want.mesh.normals.iter().zip(&got.mesh.normals) {
        for k in 0..3 {
            assert!((a[k] - b[k]).abs() <= NORMAL_ERROR, "{a:?} vs {b:?}");
        }
        // Angle between the source (unit) normal and the stored one.
        let dot: f32 = (0..3).map(|k| a[k] * b[k]).sum();
        let cross = [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ];
        let angle = (cross[0] * cross[0] + cross[1] * cross[1] + cross[2] * cross[2])
            .sqrt()
            .atan2(dot);
        assert!(
            angle <= NORMAL_ANGLE_ERROR + 1e-6,
            "{a:?} vs {b:?}: {angle} rad"
        );
    }
    assert_eq!(want.mesh.uvs, got.mesh.uvs, "uvs are stored exactly");
    assert_eq!(want.mesh.indices, got.mesh.indices);
    assert_eq!(want.mesh.submeshes, got.mesh.submeshes);
    assert_eq!(want.frame, got.frame, "the frame is stored exactly");
    let (wr, gr) = (&want.rig, &got.rig);
    assert_eq!(
        (
            wr.p1,
            wr.p2,
            wr.p3,
            wr.p4,
            wr.tmj,
            wr.lip_pair,
            wr.corners,
            wr.mouth_width_mm
        ),
        (
            gr.p1,
            gr.p2,
            gr.p3,
            gr.p4,
            gr.tmj,
            gr.lip_pair,
            gr.corners,
            gr.mouth_width_mm
        )
    );
    assert_eq!(wr.vertices.len(), gr.vertices.len());
    for (a, b) in wr.vertices.iter().zip(&gr.vertices) {
        assert_eq!(a.index, b.index);
        for (x, y) in [
            (a.upper, b.upper),
            (a.lower, b.lower),
            (a.corner, b.corner),
            (a.jaw, b.jaw),
        ] {
            assert!((x - y).abs() <= FACTOR_ERROR, "{a:?} vs {b:?}");
        }
        assert!((a.side - b.side).abs() <= SIDE_ERROR);
        // Zero stays exactly zero (the "upper > 0 and lower > 0 never both" rule depends on it),
        // and so does one (a rigid jaw stays rigid).
        assert_eq!(a.upper == 0.0, b.upper == 0.0);
        assert_eq!(a.lower == 0.0, b.lower == 0.0);
        assert_eq!(a.jaw == 1.0, b.jaw == 1.0);
    }
    assert_eq!(want.language, got.language);
    assert_eq!(want.meta, got.meta);
}

fn round_trip(p: &HeadPack) -> Vec<u8> {
    let bytes = pack::write(p).expect("valid pack writes");
    let back = pack::read(&bytes).expect("written pack reads");
    assert_within_bounds(p, &back);
    let again = pack::write(&back).expect("decoded pack writes");
    assert!(
        again == bytes,
        "write(read(write(p))) differs from write(p)"
    );
    assert_eq!(pack::read(&again).unwrap(), back, "decoding is a fixpoint");
    assert_eq!(pack::quantized(p).unwrap(), back);
    bytes
}

#[test]
fn synthetic_packs_round_trip() {
    for (cols, rows, uvs, seed) in [(20, 15, true, 1), (17, 13, false, 2), (30, 24, true, 3)] {
        let p = sample_pack(cols, rows, uvs, seed);
        assert!(p.mesh.positions.len() > 200);
        assert!(p.rig.vertices.len() > 20);
        let bytes = round_trip(&p);
        assert_eq!(bytes.len() % 16, 0);
    }
}

#[test]
fn real_mediapipe_face_round_trips() {
    let p = mediapipe_pack();
    assert!(
        p.mesh.positions.len() >= 468,
        "unwelded vertex count {}",
        p.mesh.positions.len()
    );
    assert_eq!(p.mesh.indices.len(), 898 * 3);
    let bytes = round_trip(&p);
    // Centimetre mesh about 15 cm across: the bound is well under a micrometre per axis.
    let bound = pack::position_error_bound(&p.mesh);
    for b in bound {
        assert!(b > 0.0 && b < 2e-4, "bound {b} cm");
    }
    let s = pack::summary(&bytes).unwrap();
    assert_eq!(s.vertex_count, p.mesh.positions.len());
    assert_eq!(s.triangle_count, 898);
    assert_eq!(s.index_width, 2);
    // The inner-lip pair sits either side of the head frame's origin (the rest mouth centre).
    let [up, lo] = s.rig.lip_pair;
    assert!(up.head_mm[2] > 0.0 && lo.head_mm[2] < 0.0, "{up:?} {lo:?}");
    assert!(s.rig.corners[0].head_mm[0] < 0.0 && s.rig.corners[1].head_mm[0] > 0.0);
}

#[test]
fn writer_is_deterministic() {
    let a = pack::write(&sample_pack(20, 15, true, 7)).unwrap();
    let b = pack::write(&sample_pack(20, 15, true, 7)).unwrap();
    assert_eq!(a, b);
    // A different input gives different bytes (the test above is not vacuous).
    let c = pack::write(&sample_pack(20, 15, true, 8)).unwrap();
    assert_ne!(a, c);
}

#[test]
fn index_width_follows_vertex_count() {
    for (n, width) in [(65_536u32, 2usize), (65_537, 4)] {
        let mut p = sample_pack(20, 15, false, 5);
        // Append a static "other" sub-mesh to reach exactly n vertices, with triangles that
        // use its last vertex.
        let first = p.mesh.positions.len() as u32;
        let extra = n - first;
        for k in 0..extra {
            let t = k as f32 / extra as f32;
            p.mesh.positions.push([0.2 + t * 0.01, 1.7, -0.05]);
            p.mesh.normals.push([0.0, 0.0, -1.0]);
        }
        let first_index = p.mesh.indices.len() as u32;
        p.mesh
            .indices
            .extend_from_slice(&[first, n - 2, n - 1, first, first + 1, n - 1]);
        p.mesh.submeshes.push(SubMesh {
            name: "hair".into(),
            role: Role::Other,
            first_vertex: first,
            vertex_count: extra,
            first_index,
            index_count: 6,
        });
        let bytes = round_trip(&p);
        // The summary reports the GPU index width the vertex count calls for; the stored code
        // takes under a byte per index of the grid whatever the width (raw u16 would take 2).
        let view = PackView::open(&bytes).unwrap();
        let stored = view.info(Section::Indices).unwrap().length;
        assert!(stored < p.mesh.indices.len(), "{stored} bytes");
        assert_eq!(pack::summary(&bytes).unwrap().index_width as usize, width);
    }
}

#[test]
fn sections_are_aligned_checksummed_and_in_place() {
    let p = sample_pack(20, 15, true, 2);
    let bytes = pack::write(&p).unwrap();
    let view = PackView::open(&bytes).unwrap();
    assert_eq!(view.version(), (1, 0));
    let kinds: Vec<Section> = view.sections().iter().map(|s| s.section).collect();
    assert_eq!(
        kinds,
        Section::KNOWN.to_vec(),
        "all ten kinds, in the writer's order"
    );
    for s in view.sections() {
        assert_eq!(s.offset % 16, 0, "{:?}", s.section);
        assert!(s.checksum_ok());
        assert_eq!(s.critical, s.section.critical());
    }
    // Zero-copy: the positions section is the u16 array in place.
    let pos = view.section(Section::Positions).unwrap();
    assert_eq!(pos.len(), p.mesh.positions.len() * 6);
    assert_eq!(&bytes[..8], b"\x89VSM\r\n\x1a\n");
    let q0 = u16::from_le_bytes([pos[0], pos[1]]);
    let (lo, hi) = (
        p.mesh
            .positions
            .iter()
            .map(|v| v[0])
            .fold(f32::INFINITY, f32::min),
        p.mesh
            .positions
            .iter()
            .map(|v| v[0])
            .fold(f32::NEG_INFINITY, f32::max),
    );
    assert_eq!(
        q0,
        pack::quant::encode_position(p.mesh.positions[0][0], lo, hi)
    );
    assert_eq!(pack::list_sections(&bytes).unwrap(), view.sections());
}

#[test]
fn absent_optional_sections_round_trip() {
    let mut p = sample_pack(12, 10, false, 3); // odd seed: no language table
    assert!(p.language.is_none() && p.mesh.uvs.is_none());
    round_trip(&p);
    p.language = Some(Vec::new());
    let bytes = round_trip(&p);
    assert_eq!(
        PackView::open(&bytes)
            .unwrap()
            .info(Section::Language)
            .unwrap()
            .length,
        0
    );
}

#[test]
fn summary_reports_the_pack() {
    let p = sample_pack(20, 15, true, 4);
    let bytes = pack::write(&p).unwrap();
    let s = pack::summary(&bytes).unwrap();
    assert_eq!(s.file_size, bytes.len());
    assert_eq!(s.submeshes.len(), 2);
    assert_eq!(s.submeshes[1].role, Role::LowerTeeth);
    assert_eq!(s.submeshes[1].triangle_count, 12);
    assert_eq!(s.rig.vertex_count, p.rig.vertices.len());
    let rigid = p.rig.vertices.iter().filter(|v| v.jaw == 1.0).count();
    assert!(
        rigid >= 8,
        "the 8 teeth vertices at least move rigidly with the jaw"
    );
    assert_eq!(s.rig.jaw_rigid_count, rigid);
    assert!(s.rig.upper_count > 0 && s.rig.lower_count > 0);
    assert_eq!(s.language_bytes, Some(37));
    assert_eq!(s.meta, p.meta);
    // Head-frame bounds: the patch is in front of the mouth plane and spans above and below it.
    assert!(s.head_bounds_mm.0[2] < -50.0 && s.head_bounds_mm.1[2] > 50.0);
    let text = s.to_string();
    for needle in [
        "head pack v1.0",
        "RIG_",
        "lower-teeth",
        "jaw.band_mm = 8",
        "mouth width 48.000",
    ] {
        assert!(text.contains(needle), "{needle:?} missing from:\n{text}");
    }
}
