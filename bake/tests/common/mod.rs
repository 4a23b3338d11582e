//! Test heads built in code: the MediaPipe face in other units and containers, and a
//! procedural ellipsoid head unlike it (slit or creased mouth, quads, separate parts).
#![allow(dead_code, clippy::type_complexity)]

pub mod real;

use glam::{Mat3, Vec3};
use visema_bake::{BakeOptions, BakeOutput, MeshFormat, SourceMesh, load_mesh_bytes};
use visema_formats::pack::HeadPack;

/// The MediaPipe canonical face (centimetres, +Y up, facing +Z), vendored in `testdata/`.
pub fn mediapipe_obj() -> std::path::PathBuf {
    visema_testkit::testdata("meshes/mediapipe-canonical-face/canonical_face_model.obj")
}

/// Positions (cm) and triangles of the MediaPipe face, as in the file (1-based indices removed).
pub fn mediapipe() -> (Vec<[f32; 3]>, Vec<[u32; 3]>) {
    let text = std::fs::read_to_string(mediapipe_obj()).expect("corpus mesh");
    let mut v = Vec::new();
    let mut f = Vec::new();
    for line in text.lines() {
        let p: Vec<&str> = line.split_whitespace().collect();
        match p.first() {
            Some(&"v") => v.push([
                p[1].parse().unwrap(),
                p[2].parse().unwrap(),
                p[3].parse().unwrap(),
            ]),
            Some(&"f") => {
                let ix: Vec<u32> = p[1..]
                    .iter()
                    .map(|t| t.split('/').next().unwrap().parse::<u32>().unwrap() - 1)
                    .collect();
                f.push([ix[0], ix[1], ix[2]]);
            }
            _ => {}
        }
    }
    (v, f)
}

/// OBJ text: one object per part, positions scaled by `scale`, faces as given (any arity).
pub fn obj_text(parts: &[(&str, Vec<[f32; 3]>, Vec<Vec<u32>>)], scale: f32) -> String {
    let mut s = String::new();
    let mut base = 1;
    for (name, v, f) in parts {
        s.push_str(&format!("o {name}\n"));
        for p in v {
            s.push_str(&format!(
                "v {} {} {}\n",
                p[0] * scale,
                p[1] * scale,
                p[2] * scale
            ));
        }
        for face in f {
            s.push('f');
            for i in face {
                s.push_str(&format!(" {}", i + base));
            }
            s.push('\n');
        }
        base += v.len() as u32;
    }
    s
}

/// A minimal .glb: one mesh per part (positions with min/max, 32-bit indices), each under a node
/// with `translation` and uniform `scale`, written by the one GLB writer. Positions that are not
/// finite (for the tests of bad input) are written as given: the writer refuses them, so they
/// go in as zeros and are patched into the binary chunk afterwards.
pub fn glb(
    parts: &[(&str, Vec<[f32; 3]>, Vec<[u32; 3]>)],
    translation: [f32; 3],
    scale: f32,
) -> Vec<u8> {
    use visema_io::glb::gltf_json::{self, mesh::Semantic};
    use visema_io::glb::{self, GlbBuilder, ViewKind};
    let mut b = GlbBuilder::new("visema-bake tests");
    let mut nodes = Vec::new();
    let mut patches = Vec::new();
    for (name, v, f) in parts {
        let finite: Vec<[f32; 3]> = v
            .iter()
            .map(|p| p.map(|c| if c.is_finite() { c } else { 0.0 }))
            .collect();
        let pos = b.attribute(&finite, true);
        if finite != *v {
            let view = b.root().accessors[pos.value()].buffer_view.unwrap();
            let offset = b.root().buffer_views[view.value()].byte_offset.unwrap().0;
            patches.push((offset as usize, glb::bytes_of(v)));
        }
        let indices: Vec<[u32; 1]> = f.iter().flatten().map(|&i| [i]).collect();
        let idx = b.data(&indices, ViewKind::Indices, false);
        let prim = glb::triangles(&[(Semantic::Positions, pos)], idx, None);
        let mesh = b.push(glb::mesh(name, vec![prim]));
        // Unnamed nodes: the part is named by its mesh.
        nodes.push(b.push(gltf_json::Node {
            mesh: Some(mesh),
            translation: Some(translation),
            scale: Some([scale; 3]),
            ..Default::default()
        }));
    }
    let scene = b.push(glb::scene(None, nodes));
    b.root_mut().scene = Some(scene);
    let mut out = b.finish().expect("finite test meshes");
    // The binary chunk's data starts after the header, the JSON chunk and the BIN chunk header.
    let json_len = u32::from_le_bytes([out[12], out[13], out[14], out[15]]) as usize;
    let bin = 20 + json_len + 8;
    for (offset, bytes) in patches {
        out[bin + offset..bin + offset + bytes.len()].copy_from_slice(&bytes);
    }
    out
}

/// How the procedural head's mouth is made.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Mouth {
    /// The triangles of a 2 mm band between the lips are removed: a slit into the hollow head.
    Slit,
    /// A groove only: the lips meet in a closed seam of shared vertices.
    Crease,
}

/// A procedural head in millimetres, +Y up, facing +Z: an ellipsoid (75 x 105 x 90 mm semi-axes)
/// with a nose, two lips, a chin and a mouth 48 mm wide at y = -45 mm. Quads when `quads`.
/// Returns the skin (positions, faces) with faces as index lists.
pub fn ellipsoid_head(mouth: Mouth, quads: bool) -> (Vec<[f32; 3]>, Vec<Vec<u32>>) {
    ellipsoid_head_res(mouth, quads, 300, 440)
}

/// [`ellipsoid_head`] with `nu` columns and `nv` rows (2 nu nv triangles).
pub fn ellipsoid_head_res(
    mouth: Mouth,
    quads: bool,
    nu: usize,
    nv: usize,
) -> (Vec<[f32; 3]>, Vec<Vec<u32>>) {
    let (a, b, c) = (75.0f32, 105.0f32, 90.0f32);
    let ym = -45.0f32;
    let g = |x: f32, y: f32, x0: f32, y0: f32, sx: f32, sy: f32| {
        (-((x - x0) / sx).powi(2) - ((y - y0) / sy).powi(2)).exp()
    };
    let mut pos = Vec::with_capacity(nu * (nv + 1));
    for j in 0..=nv {
        let phi = -std::f32::consts::FRAC_PI_2 + std::f32::consts::PI * j as f32 / nv as f32;
        for i in 0..nu {
            let th = std::f32::consts::TAU * i as f32 / nu as f32;
            let dir = Vec3::new(phi.cos() * th.sin(), phi.sin(), phi.cos() * th.cos());
            let p = Vec3::new(a * dir.x, b * dir.y, c * dir.z);
            let (x, y) = (p.x, p.y);
            let front = if p.z > 0.0 { 1.0 } else { 0.0 };
            let mouth_w = (-(x / 24.0).powi(8)).exp();
            let mut d = 0.0;
            d += 24.0 * g(x, y, 0.0, -8.0, 8.0, 13.0);
            d += 5.0 * g(x, y, 0.0, ym + 5.0, 20.0, 3.5);
            d += 4.5 * g(x, y, 0.0, ym - 5.5, 18.0, 3.5);
            d += 8.0 * g(x, y, 0.0, ym - 38.0, 16.0, 9.0);
            d -= 4.0 * mouth_w * (-((y - ym) / 1.3).powi(2)).exp();
            let n = Vec3::new(dir.x / a, dir.y / b, dir.z / c).normalize();
            let q = p + n * d * front;
            pos.push([q.x, q.y, q.z]);
        }
    }
    if mouth == Mouth::Crease {
        // Put a vertex row exactly on the bottom of the groove: the lips share those vertices.
        for i in 0..nu {
            let col: Vec<usize> = (0..=nv).map(|j| j * nu + i).collect();
            let best = col
                .iter()
                .copied()
                .filter(|&k| pos[k][2] > 0.0 && pos[k][0].abs() < 30.0)
                .min_by(|&a, &b| (pos[a][1] - ym).abs().total_cmp(&(pos[b][1] - ym).abs()));
            if let Some(k) = best
                && (pos[k][1] - ym).abs() < 0.7
            {
                pos[k][1] = ym;
            }
        }
    }
    let id = |i: usize, j: usize| (j * nu + i % nu) as u32;
    let mut faces = Vec::new();
    for j in 0..nv {
        for i in 0..nu {
            let quad = [id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1)];
            if mouth == Mouth::Slit {
                let cy: f32 = quad.iter().map(|&k| pos[k as usize][1]).sum::<f32>() / 4.0;
                let cx: f32 = quad.iter().map(|&k| pos[k as usize][0]).sum::<f32>() / 4.0;
                let cz: f32 = quad.iter().map(|&k| pos[k as usize][2]).sum::<f32>() / 4.0;
                if cz > 0.0 && (cy - ym).abs() < 1.0 && cx.abs() < 22.0 {
                    continue;
                }
            }
            if quads {
                faces.push(quad.to_vec());
            } else {
                faces.push(vec![quad[0], quad[1], quad[2]]);
                faces.push(vec![quad[0], quad[2], quad[3]]);
            }
        }
    }
    (pos, faces)
}

/// `v` scaled by `k` (a change of unit: 0.01 takes the MediaPipe face's centimetres to metres).
pub fn scaled(v: &[[f32; 3]], k: f32) -> Vec<[f32; 3]> {
    v.iter().map(|p| [p[0] * k, p[1] * k, p[2] * k]).collect()
}

/// A closed box (8 vertices, 12 triangles) centred at `c` with half sizes `h`.
pub fn cuboid(c: [f32; 3], h: [f32; 3]) -> (Vec<[f32; 3]>, Vec<Vec<u32>>) {
    let lo = [c[0] - h[0], c[1] - h[1], c[2] - h[2]];
    let hi = [c[0] + h[0], c[1] + h[1], c[2] + h[2]];
    let v = visema_testkit::box_corners(lo, hi).to_vec();
    (
        v,
        visema_testkit::BOX_QUADS
            .iter()
            .map(|q| q.to_vec())
            .collect(),
    )
}

pub fn load(bytes: &[u8], format: MeshFormat, name: &str) -> SourceMesh {
    load_mesh_bytes(bytes, format, name, None).expect("load")
}

pub fn bake_obj(text: &str, opts: &BakeOptions) -> BakeOutput {
    let src = load(text.as_bytes(), MeshFormat::Obj, "test.obj");
    visema_bake::bake(&src, opts).expect("bake")
}

/// Head-frame positions (mm) of all vertices of a pack.
pub fn head_positions(pack: &HeadPack) -> Vec<Vec3> {
    pack.mesh
        .positions
        .iter()
        .map(|p| Vec3::from(pack.frame.to_head(*p)))
        .collect()
}

/// Per-vertex (upper, lower, jaw) of a pack.
pub fn factors(pack: &HeadPack) -> Vec<(f32, f32, f32)> {
    let mut f = vec![(0.0, 0.0, 0.0); pack.mesh.positions.len()];
    for v in &pack.rig.vertices {
        f[v.index as usize] = (v.upper, v.lower, v.jaw);
    }
    f
}

/// Applies a pure jaw opening of `deg` degrees (player formula, no lip motion) in the head
/// frame, with per-vertex jaw weights `w`.
pub fn open_jaw(pack: &HeadPack, head: &[Vec3], w: &[f32], deg: f32) -> Vec<Vec3> {
    let c = Vec3::from(pack.rig.tmj);
    let r = Mat3::from_rotation_x(-deg.to_radians());
    head.iter()
        .zip(w)
        .map(|(&x, &wv)| (1.0 - wv) * x + wv * (c + r * (x - c)))
        .collect()
}

/// (max edge stretch ratio, number of flipped triangles) of a deformation over the pack's
/// triangles, except the triangles numbered in `skip` (those across the mouth line, which open).
pub fn stretch_and_flips(
    pack: &HeadPack,
    before: &[Vec3],
    after: &[Vec3],
    skip: &[u32],
) -> (f32, usize) {
    let mut max_ratio = 1.0f32;
    let mut flips = 0;
    for (n, t) in pack.mesh.indices.chunks_exact(3).enumerate() {
        if skip.contains(&(n as u32)) {
            continue;
        }
        let ix = [t[0] as usize, t[1] as usize, t[2] as usize];
        for k in 0..3 {
            let (a, b) = (ix[k], ix[(k + 1) % 3]);
            let l0 = before[a].distance(before[b]);
            if l0 > 1e-6 {
                max_ratio = max_ratio.max(after[a].distance(after[b]) / l0);
            }
        }
        let n0 = (before[ix[1]] - before[ix[0]]).cross(before[ix[2]] - before[ix[0]]);
        let n1 = (after[ix[1]] - after[ix[0]]).cross(after[ix[2]] - after[ix[0]]);
        // Degenerate slivers (a UV sphere's poles) have no orientation to flip.
        let e2 = (0..3)
            .map(|k| before[ix[k]].distance_squared(before[ix[(k + 1) % 3]]))
            .fold(0.0f32, f32::max);
        if n0.length() > 1e-4 * e2 && n0.dot(n1) < 0.0 {
            flips += 1;
        }
    }
    (max_ratio, flips)
}

/// (max edge stretch ratio, number of flipped triangles) of the skin of `out` when its jaw
/// opens `deg` degrees with the per-vertex jaw weights `w`, outside the triangles across the
/// mouth line (which open).
pub fn jaw_opening_strain(out: &BakeOutput, w: &[f32], deg: f32) -> (f32, usize) {
    let head = head_positions(&out.pack);
    let opened = open_jaw(&out.pack, &head, w, deg);
    stretch_and_flips(
        &out.pack,
        &head,
        &opened,
        &out.report.mouth.joining_triangle_ids,
    )
}

/// A small deterministic generator (no dependency, same sequence everywhere).
pub struct Lcg(pub u64);

impl Lcg {
    /// The next 31 random bits.
    pub fn next(&mut self) -> u64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        self.0 >> 33
    }

    /// A number below `n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() as usize) % n.max(1)
    }
}
