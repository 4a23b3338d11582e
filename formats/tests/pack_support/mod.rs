//! Shared helpers of the `pack_*` integration tests: valid packs built in code, the real
//! MediaPipe face mesh as a pack, a deterministic PRNG and a "re-seal" that recomputes checksums
//! after a deliberate edit (so hostile content reaches the validators behind the checksums).
#![allow(dead_code)]

use visema_formats::pack::{
    HeadFrame, HeadPack, Mesh, Metadata, Rig, RigVertex, Role, SubMesh, crc32c,
};

/// The glTF-style frame: +Y up, facing +Z, metres (rows of the ARCHITECTURE.md example).
pub const GLTF_ROTATION: [[f32; 3]; 3] = [[-1.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]];

/// The tests' deterministic PRNG (SplitMix64), to pick mutations.
#[allow(unused_imports, reason = "not every test file uses it")]
pub use visema_testkit::Rng;

fn normalize(v: [f32; 3]) -> [f32; 3] {
    let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if l > 1e-12 {
        [v[0] / l, v[1] / l, v[2] / l]
    } else {
        [0.0, 0.0, 1.0]
    }
}

/// A small valid pack: a skin patch (part of a sphere of radius 0.1 m in a glTF-like mesh frame,
/// `cols × rows` vertices) and a lower-teeth box, a rig on the patch, UVs if `uvs`, an optional
/// language table. `seed` perturbs the geometry and factors so packs differ.
pub fn sample_pack(cols: usize, rows: usize, uvs: bool, seed: u64) -> HeadPack {
    let mut rng = Rng(seed);
    let mut positions = Vec::new();
    let mut normals = Vec::new();
    let mut tex = Vec::new();
    let r = 0.1f32;
    for j in 0..rows {
        for i in 0..cols {
            let u = i as f32 / (cols - 1) as f32;
            let v = j as f32 / (rows - 1) as f32;
            // Longitude -60..60 degrees around +Z, latitude -45..45 degrees.
            let lon = (u - 0.5) * 2.0 * std::f32::consts::FRAC_PI_3 + 0.002 * (rng.unit() - 0.5);
            let lat = (v - 0.5) * std::f32::consts::FRAC_PI_2 + 0.002 * (rng.unit() - 0.5);
            let n = [lon.sin() * lat.cos(), lat.sin(), lon.cos() * lat.cos()];
            positions.push([r * n[0], 1.6 + r * n[1], r * n[2]]);
            normals.push(normalize(n));
            tex.push([u, 1.0 - v]);
        }
    }
    let mut indices = Vec::new();
    for j in 0..rows - 1 {
        for i in 0..cols - 1 {
            let a = (j * cols + i) as u32;
            let b = a + 1;
            let c = a + cols as u32;
            let d = c + 1;
            indices.extend_from_slice(&[a, b, d, a, d, c]);
        }
    }
    let skin_vertices = positions.len() as u32;
    let skin_indices = indices.len() as u32;
    // Lower teeth: a small box behind the lips.
    let base = positions.len() as u32;
    for [x, y, z] in visema_testkit::box_corners([-0.02, 1.575, 0.07], [0.02, 1.585, 0.085]) {
        positions.push([x, y, z]);
        normals.push(normalize([x, y - 1.58, z - 0.0775]));
        tex.push([0.5, 0.5]);
    }
    for f in visema_testkit::BOX_QUADS {
        indices.extend_from_slice(&[base + f[0], base + f[1], base + f[2]]);
        indices.extend_from_slice(&[base + f[0], base + f[2], base + f[3]]);
    }
    let submeshes = vec![
        SubMesh {
            name: "face skin".into(),
            role: Role::Skin,
            first_vertex: 0,
            vertex_count: skin_vertices,
            first_index: 0,
            index_count: skin_indices,
        },
        SubMesh {
            name: "dents inférieures".into(),
            role: Role::LowerTeeth,
            first_vertex: base,
            vertex_count: 8,
            first_index: skin_indices,
            index_count: indices.len() as u32 - skin_indices,
        },
    ];
    let mouth = [0.0f32, 1.58, 0.1];
    let frame = HeadFrame {
        rotation: GLTF_ROTATION,
        origin: mouth,
        mm_per_unit: 1000.0,
    };
    // Rig: every patch vertex within 40 mm of the mouth centre, plus all teeth (rigid with jaw).
    let mut vertices = Vec::new();
    for (k, p) in positions.iter().enumerate() {
        let h = frame.to_head(*p);
        let dist = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        let teeth = k as u32 >= base;
        if !teeth && dist > 40.0 {
            continue;
        }
        let fall = (1.0 - dist / 40.0).clamp(0.0, 1.0);
        let upper_side = h[2] >= 0.0;
        let jitter = 0.01 * rng.unit();
        vertices.push(RigVertex {
            index: k as u32,
            upper: if teeth || !upper_side {
                0.0
            } else {
                (fall - jitter).max(0.0)
            },
            lower: if teeth || upper_side {
                0.0
            } else {
                (fall - jitter).max(0.0)
            },
            corner: (h[0].abs() / 30.0).clamp(0.0, 1.0),
            side: (h[0] / 25.0).clamp(-1.0, 1.0),
            jaw: if teeth {
                1.0
            } else if upper_side {
                0.0
            } else {
                (-h[2] / 10.0).clamp(0.0, 1.0)
            },
        });
    }
    let nearest = |target: [f32; 3]| -> u32 {
        let mut best = (f32::INFINITY, 0u32);
        for (k, p) in positions[..base as usize].iter().enumerate() {
            let h = frame.to_head(*p);
            let d = (h[0] - target[0]).powi(2)
                + (h[1] - target[1]).powi(2)
                + (h[2] - target[2]).powi(2);
            if d < best.0 {
                best = (d, k as u32);
            }
        }
        best.1
    };
    let rig = Rig {
        p1: [0.0, 2.0, 6.0],
        p2: [24.0, -5.0, 0.0],
        p3: [0.0, 1.5, -7.0],
        p4: [0.0, -8.0, -45.0],
        tmj: [0.0, -80.0, 20.0],
        lip_pair: [nearest([0.0, 0.0, 2.0]), nearest([0.0, 0.0, -2.0])],
        corners: [nearest([-24.0, 0.0, 0.0]), nearest([24.0, 0.0, 0.0])],
        mouth_width_mm: 48.0,
        vertices,
        // Across the patch's middle rows, left to right: the vertex above and the one below.
        mouth_line: (0..cols)
            .map(|i| {
                let mid = rows / 2;
                [(mid * cols + i) as u32, ((mid - 1) * cols + i) as u32]
            })
            .collect(),
    };
    let meta = Metadata {
        tool: "visema-bake 0.1.0 (test)".into(),
        source_sha256: core::array::from_fn(|i| (i as u8).wrapping_mul(37) ^ seed as u8),
        params: vec![
            ("jaw.band_mm".into(), "8".into()),
            ("lips.inner_mm".into(), "6.5".into()),
            ("lips.outer_mm".into(), "22".into()),
        ],
    };
    HeadPack {
        mesh: Mesh {
            positions,
            normals,
            uvs: uvs.then_some(tex),
            indices,
            submeshes,
        },
        frame,
        rig,
        language: seed
            .is_multiple_of(2)
            .then(|| (0..37u8).map(|b| b.wrapping_mul(11)).collect()),
        meta,
    }
}

/// The MediaPipe canonical face (the corpus's real mesh, centimetres, +Y up, facing +Z) as a
/// pack: vertices unwelded per (position, uv) pair, area-weighted normals, a rig around the mouth
/// (MediaPipe landmarks 13/14 inner lips, 61/291 corners).
pub fn mediapipe_pack() -> HeadPack {
    let path = visema_testkit::testdata("meshes/mediapipe-canonical-face/canonical_face_model.obj");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let (mut v, mut vt, mut f) = (Vec::new(), Vec::new(), Vec::new());
    for line in text.lines() {
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => v.push(core::array::from_fn::<f32, 3, _>(|_| {
                it.next().unwrap().parse().unwrap()
            })),
            Some("vt") => vt.push(core::array::from_fn::<f32, 2, _>(|_| {
                it.next().unwrap().parse().unwrap()
            })),
            Some("f") => {
                let c: Vec<(usize, usize)> = it
                    .map(|t| {
                        let mut p = t.split('/');
                        let a: usize = p.next().unwrap().parse().unwrap();
                        let b: usize = p.next().unwrap().parse().unwrap();
                        (a - 1, b - 1)
                    })
                    .collect();
                for k in 1..c.len() - 1 {
                    f.push([c[0], c[k], c[k + 1]]);
                }
            }
            _ => {}
        }
    }
    let mut map = std::collections::BTreeMap::new();
    let mut first_of = vec![u32::MAX; v.len()];
    let (mut positions, mut uvs, mut indices) = (Vec::new(), Vec::new(), Vec::new());
    for tri in &f {
        for &(pi, ti) in tri {
            let id = *map.entry((pi, ti)).or_insert_with(|| {
                positions.push(v[pi]);
                uvs.push(vt[ti]);
                (positions.len() - 1) as u32
            });
            if first_of[pi] == u32::MAX {
                first_of[pi] = id;
            }
            indices.push(id);
        }
    }
    let mut acc = vec![[0.0f32; 3]; positions.len()];
    for t in indices.chunks(3) {
        let [a, b, c] = [t[0], t[1], t[2]].map(|i| positions[i as usize]);
        let e1 = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let e2 = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let n = [
            e1[1] * e2[2] - e1[2] * e2[1],
            e1[2] * e2[0] - e1[0] * e2[2],
            e1[0] * e2[1] - e1[1] * e2[0],
        ];
        for &i in t {
            for a in 0..3 {
                acc[i as usize][a] += n[a];
            }
        }
    }
    let normals: Vec<[f32; 3]> = acc.into_iter().map(normalize).collect();
    let mid = |a: usize, b: usize| core::array::from_fn::<f32, 3, _>(|k| 0.5 * (v[a][k] + v[b][k]));
    let frame = HeadFrame {
        rotation: GLTF_ROTATION,
        origin: mid(13, 14),
        mm_per_unit: 10.0,
    };
    let head = |i: usize| frame.to_head(v[i]);
    let (c1, c2) = (first_of[61], first_of[291]);
    let corners = if head(61)[0] < head(291)[0] {
        [c1, c2]
    } else {
        [c2, c1]
    };
    let mut vertices = Vec::new();
    for (k, p) in positions.iter().enumerate() {
        let h = frame.to_head(*p);
        let d = (h[0] * h[0] + h[1] * h[1] + h[2] * h[2]).sqrt();
        if d > 35.0 {
            continue;
        }
        let fall = 1.0 - d / 35.0;
        let up = h[2] > 0.0;
        vertices.push(RigVertex {
            index: k as u32,
            upper: if up { fall } else { 0.0 },
            lower: if up { 0.0 } else { fall },
            corner: (h[0].abs() / 25.0).min(1.0),
            side: (h[0] / 25.0).clamp(-1.0, 1.0),
            jaw: if up { 0.0 } else { (-h[2] / 8.0).min(1.0) },
        });
    }
    let n = positions.len() as u32;
    HeadPack {
        mesh: Mesh {
            positions,
            normals,
            uvs: Some(uvs),
            indices,
            submeshes: vec![SubMesh {
                name: "canonical_face_model".into(),
                role: Role::Skin,
                first_vertex: 0,
                vertex_count: n,
                first_index: 0,
                index_count: (f.len() * 3) as u32,
            }],
        },
        frame,
        rig: Rig {
            p1: head(0),
            p2: if head(61)[0] > head(291)[0] {
                head(61)
            } else {
                head(291)
            },
            p3: head(17),
            p4: head(152),
            tmj: [0.0, -75.0, 25.0],
            lip_pair: [first_of[13], first_of[14]],
            corners,
            mouth_width_mm: (head(291)[0] - head(61)[0]).abs(),
            vertices,
            mouth_line: Vec::new(),
        },
        language: None,
        meta: Metadata {
            tool: "pack tests".into(),
            source_sha256: [0xAB; 32],
            params: vec![],
        },
    }
}

fn u32_at(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}
fn u64_at(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

/// Recomputes every checksum the (possibly edited) section table points at, then the table's
/// own checksum. Entries pointing outside the file are left alone.
pub fn reseal(b: &mut [u8]) {
    let Some(count) = u32_at(b, 24) else { return };
    let table_end = 32usize.saturating_add(32usize.saturating_mul(count as usize));
    if table_end > b.len() {
        return;
    }
    for i in 0..count as usize {
        let e = 32 + 32 * i;
        let (Some(off), Some(len)) = (u64_at(b, e + 8), u64_at(b, e + 16)) else {
            continue;
        };
        let Some(end) = off.checked_add(len) else {
            continue;
        };
        if end <= b.len() as u64 {
            let crc = crc32c(&b[off as usize..end as usize]);
            b[e + 24..e + 28].copy_from_slice(&crc.to_le_bytes());
        }
    }
    let mut data = b[..28].to_vec();
    data.extend_from_slice(&b[32..table_end]);
    let crc = crc32c(&data);
    b[28..32].copy_from_slice(&crc.to_le_bytes());
}

/// The table entry `(entry offset, section offset, section length)` of kind `kind`.
pub fn entry(b: &[u8], kind: &[u8; 4]) -> (usize, usize, usize) {
    let count = u32_at(b, 24).unwrap() as usize;
    for i in 0..count {
        let e = 32 + 32 * i;
        if &b[e..e + 4] == kind {
            return (
                e,
                u64_at(b, e + 8).unwrap() as usize,
                u64_at(b, e + 16).unwrap() as usize,
            );
        }
    }
    panic!("no section {kind:?}");
}

/// Reads a hostile file after re-sealing its checksums (so the content checks behind them are
/// reached) and returns the error it must give.
#[track_caller]
pub fn read_sealed(mut b: Vec<u8>) -> visema_formats::pack::PackError {
    reseal(&mut b);
    match visema_formats::pack::read(&b) {
        Ok(_) => panic!("hostile file accepted"),
        Err(e) => e,
    }
}

/// A copy of `b` changed by `edit`, re-sealed and read: the error it must give.
#[track_caller]
pub fn read_edited(b: &[u8], edit: impl FnOnce(&mut Vec<u8>)) -> visema_formats::pack::PackError {
    let mut t = b.to_vec();
    edit(&mut t);
    read_sealed(t)
}

/// The version checks of a pack of either major: relabelled as major 3 (re-sealed) it is
/// refused at byte 8; relabelled as minor 7 of its own major it must open as that version and
/// read (minors only add optional sections). What the minor-7 file reads to.
#[track_caller]
pub fn check_versions(b: &[u8]) -> HeadPack {
    assert_rejected_at(
        b,
        |t| t[8] = 3,
        8,
        visema_formats::pack::PackErrorKind::UnsupportedVersion { major: 3, minor: 0 },
    );
    let mut t = b.to_vec();
    t[10] = 7;
    reseal(&mut t);
    let major = u16::from_le_bytes([b[8], b[9]]);
    let view = visema_formats::pack::PackView::open(&t).unwrap();
    assert_eq!(view.version(), (major, 7));
    visema_formats::pack::read(&t).unwrap()
}

/// Asserts that a copy of `b` changed by `edit` (re-sealed) is refused with `kind`, located at
/// byte `offset`.
#[track_caller]
pub fn assert_rejected_at(
    b: &[u8],
    edit: impl FnOnce(&mut Vec<u8>),
    offset: usize,
    kind: visema_formats::pack::PackErrorKind,
) {
    let e = read_edited(b, edit);
    assert_eq!((e.offset, &e.kind), (offset, &kind), "{e}");
}

/// Asserts that a sub-mesh name whose byte `at` (absolute) is made 0xFF, never valid UTF-8, is
/// refused at that byte (v1 and v2 alike).
#[track_caller]
pub fn assert_name_utf8_checked(b: &[u8], at: usize) {
    let kind = visema_formats::pack::PackErrorKind::BadUtf8 {
        what: "sub-mesh name",
    };
    assert_rejected_at(b, |t| t[at] = 0xFF, at, kind);
}

/// Overwrites 4 bytes at `at` with `v` (little-endian).
pub fn put_u32(b: &mut [u8], at: usize, v: u32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

/// Overwrites 8 bytes at `at` with `v` (little-endian).
pub fn put_u64(b: &mut [u8], at: usize, v: u64) {
    b[at..at + 8].copy_from_slice(&v.to_le_bytes());
}

/// Overwrites 4 bytes at `at` with the bits of `v` (little-endian).
pub fn put_f32(b: &mut [u8], at: usize, v: f32) {
    b[at..at + 4].copy_from_slice(&v.to_le_bytes());
}

/// FNV-1a (64 bits) of the decoded content of a pack, field by field (f32 by their bits), so a
/// test can pin what a committed file decodes to without keeping a copy of every value.
pub fn content_digest(p: &HeadPack) -> u64 {
    struct Fnv(u64);
    impl Fnv {
        fn bytes(&mut self, b: &[u8]) {
            for &x in b {
                self.0 = (self.0 ^ x as u64).wrapping_mul(0x0000_0100_0000_01B3);
            }
        }
        fn u32(&mut self, v: u32) {
            self.bytes(&v.to_le_bytes());
        }
        fn f32s(&mut self, v: &[f32]) {
            for c in v {
                self.u32(c.to_bits());
            }
        }
    }
    let mut h = Fnv(0xCBF2_9CE4_8422_2325);
    let m = &p.mesh;
    h.u32(m.positions.len() as u32);
    for v in &m.positions {
        h.f32s(v);
    }
    for v in &m.normals {
        h.f32s(v);
    }
    match &m.uvs {
        Some(uvs) => {
            h.u32(1);
            for t in uvs {
                h.f32s(t);
            }
        }
        None => h.u32(0),
    }
    h.u32(m.indices.len() as u32);
    for &i in &m.indices {
        h.u32(i);
    }
    for s in &m.submeshes {
        h.u32(s.name.len() as u32);
        h.bytes(s.name.as_bytes());
        h.u32(s.role as u32);
        for v in [s.first_vertex, s.vertex_count, s.first_index, s.index_count] {
            h.u32(v);
        }
    }
    let f = &p.frame;
    for row in &f.rotation {
        h.f32s(row);
    }
    h.f32s(&f.origin);
    h.f32s(&[f.mm_per_unit]);
    let r = &p.rig;
    for pt in [r.p1, r.p2, r.p3, r.p4, r.tmj] {
        h.f32s(&pt);
    }
    for v in r.lip_pair.iter().chain(&r.corners) {
        h.u32(*v);
    }
    h.f32s(&[r.mouth_width_mm]);
    h.u32(r.vertices.len() as u32);
    for v in &r.vertices {
        h.u32(v.index);
        h.f32s(&[v.upper, v.lower, v.corner, v.side, v.jaw]);
    }
    match &p.language {
        Some(l) => {
            h.u32(l.len() as u32);
            h.bytes(l);
        }
        None => h.u32(u32::MAX),
    }
    h.bytes(p.meta.tool.as_bytes());
    h.bytes(&p.meta.source_sha256);
    for (k, v) in &p.meta.params {
        h.u32(k.len() as u32);
        h.bytes(k.as_bytes());
        h.u32(v.len() as u32);
        h.bytes(v.as_bytes());
    }
    h.0
}

/// The triangles of each sub-mesh, canonical ([`visema_formats::pack::Mesh::triangle_sets`]).
pub fn triangle_sets(p: &HeadPack) -> Vec<Vec<[u32; 3]>> {
    p.mesh.triangle_sets()
}

/// Whether two packs are equal except for the order and rotation of the triangles within
/// their sub-meshes.
pub fn equal_but_triangle_order(a: &HeadPack, b: &HeadPack) -> bool {
    let mut a2 = a.clone();
    let mut b2 = b.clone();
    a2.mesh.indices.clear();
    b2.mesh.indices.clear();
    a2 == b2 && triangle_sets(a) == triangle_sets(b)
}

/// The sections of a (structurally valid) pack: `(kind, flags, body)` in file order.
pub fn sections_of(b: &[u8]) -> Vec<([u8; 4], u32, Vec<u8>)> {
    let count = u32_at(b, 24).unwrap() as usize;
    (0..count)
        .map(|i| {
            let e = 32 + 32 * i;
            let off = u64_at(b, e + 8).unwrap() as usize;
            let len = u64_at(b, e + 16).unwrap() as usize;
            (
                b[e..e + 4].try_into().unwrap(),
                u32_at(b, e + 4).unwrap(),
                b[off..off + len].to_vec(),
            )
        })
        .collect()
}

/// Lays sections out as the writer does (header of version `major`.0, table, each section
/// at the next multiple of 16, zero padding, checksums): to build files with one section
/// replaced, removed or added.
pub fn assemble(major: u16, sections: &[([u8; 4], u32, Vec<u8>)]) -> Vec<u8> {
    let table_end = 32 + 32 * sections.len();
    let mut offsets = Vec::new();
    let mut end = table_end;
    for (_, _, body) in sections {
        let off = end.div_ceil(16) * 16;
        offsets.push(off);
        end = off + body.len();
    }
    let file_len = end.div_ceil(16) * 16;
    let mut out = vec![0u8; file_len];
    out[..8].copy_from_slice(b"\x89VSM\r\n\x1a\n");
    out[8..10].copy_from_slice(&major.to_le_bytes());
    out[16..24].copy_from_slice(&(file_len as u64).to_le_bytes());
    put_u32(&mut out, 24, sections.len() as u32);
    for (i, ((kind, flags, body), off)) in sections.iter().zip(&offsets).enumerate() {
        let e = 32 + 32 * i;
        out[e..e + 4].copy_from_slice(kind);
        put_u32(&mut out, e + 4, *flags);
        out[e + 8..e + 16].copy_from_slice(&(*off as u64).to_le_bytes());
        out[e + 16..e + 24].copy_from_slice(&(body.len() as u64).to_le_bytes());
        out[*off..*off + body.len()].copy_from_slice(body);
    }
    reseal(&mut out);
    out
}

/// `b` with the body of section `kind` replaced by what `edit` makes of it.
pub fn with_section(b: &[u8], kind: &[u8; 4], edit: impl FnOnce(&mut Vec<u8>)) -> Vec<u8> {
    let major = u16::from_le_bytes([b[8], b[9]]);
    let mut s = sections_of(b);
    let body = &mut s.iter_mut().find(|x| &x.0 == kind).expect("section").2;
    edit(body);
    assemble(major, &s)
}

/// The metadata checks of a pack written from [`sample_pack`] (the same `META` layout in v1 and
/// v2): unsorted keys, invalid UTF-8 and a wrong parameter count are located errors.
pub fn assert_metadata_errors(b: &[u8]) {
    use visema_formats::pack::{Invalid, PackErrorKind as K, Section};
    let (_, meta, len) = entry(b, b"META");
    let tool_len = u32_at(b, meta + 32).unwrap() as usize;
    // Params: "jaw.band_mm", "lips.inner_mm", ... make the second key sort before the first.
    let second = meta + 40 + tool_len + 8 + 11 + 1;
    assert_eq!(&b[second + 8..second + 8 + 4], b"lips");
    let e = read_edited(b, |t| t[second + 8] = b'a');
    assert_eq!(e.offset, second);
    assert!(matches!(
        e.kind,
        K::Invalid(Invalid::ParamsNotSorted { entry: 1, .. })
    ));
    // Invalid UTF-8 in the tool name.
    assert_eq!(
        read_edited(b, |t| t[meta + 40] = 0xC0).kind,
        K::BadUtf8 { what: "tool name" }
    );
    // Fewer parameters than stored: trailing bytes inside the section.
    let e = read_edited(b, |t| put_u32(t, meta + 36, 2));
    assert_eq!(e.section, Section::Metadata);
    assert!(matches!(e.kind, K::Length { actual, .. } if actual == len as u64));
}

/// The rig header checks of a pack of `n` vertices (the same `RIG_` header fields in v1 and
/// v2): a landmark out of range, a negative mouth width and a NaN point are located errors.
pub fn assert_rig_header_errors(b: &[u8], n: usize) {
    use visema_formats::pack::{Invalid, PackErrorKind as K};
    let (_, rig, _) = entry(b, b"RIG_");
    assert_rejected_at(
        b,
        |t| put_u32(t, rig + 72, n as u32),
        rig + 72,
        K::Invalid(Invalid::LandmarkOutOfRange {
            what: "right corner",
            index: n as u32,
            vertices: n,
        }),
    );
    assert_eq!(
        read_edited(b, |t| put_f32(t, rig + 76, -1.0f32)).offset,
        rig + 76
    );
    assert_rejected_at(
        b,
        |t| put_f32(t, rig + 40, f32::NAN),
        rig + 36,
        K::Invalid(Invalid::RigNotFinite { what: "P4" }),
    );
}
