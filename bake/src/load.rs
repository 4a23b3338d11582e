//! Stage 1, **load**: a glTF (`.glb`, `.gltf` with embedded, data-URI or external buffers) or OBJ
//! file into one triangle mesh made of parts, in the mesh frame and the mesh's own unit.
//!
//! * glTF: every primitive of every mesh reachable from the default scene (or the first scene, or
//!   the root nodes when there is no scene), with the node transforms applied (normals by the
//!   inverse transpose; mirrored transforms flip the winding back). Triangle strips and fans are
//!   expanded; points and lines are skipped. Accessors are bounds-checked before reading.
//! * OBJ (tobj): every object/group; quads and n-gons are triangulated as fans; normals and
//!   texture coordinates are kept when present. Lines with unparsable numbers are reported with
//!   their line number.
//!
//! Each part gets a [`Role`] guessed from its names (mesh, node, material, OBJ object or group):
//! `teeth`/`tooth`/`gum` (with `upper`/`top`/`lower`/`bottom`...), `tongue`, `eye`/`iris`/
//! `cornea`/`lash`, and `hair`/`brow`/`cloth`... as other; everything else is skin. Teeth whose
//! names do not say upper or lower are decided later from their position (above or below the
//! mouth line). The guess can be overridden (`BakeOptions::roles`).
//!
//! Cost: linear in the file size, single pass, no quadratic step.

use std::io::BufReader;
use std::path::Path;

use glam::{Mat3, Mat4, Vec3};
use visema_formats::pack::Role;

use crate::error::BakeError;

/// Largest vertex count the bake accepts (a head pack stores u32 indices; beyond this the input
/// is not a head).
pub const MAX_VERTICES: usize = 20_000_000;
/// Largest triangle count the bake accepts.
pub const MAX_TRIANGLES: usize = 40_000_000;

/// The container format of a mesh file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MeshFormat {
    /// Binary glTF (`.glb`).
    Glb,
    /// JSON glTF (`.gltf`), buffers embedded as data URIs or in external files.
    Gltf,
    /// Wavefront OBJ (`.obj`).
    Obj,
}

impl MeshFormat {
    /// The format named by a file extension (case-insensitive, without the dot).
    pub fn from_extension(ext: &str) -> Option<MeshFormat> {
        match ext.to_ascii_lowercase().as_str() {
            "glb" => Some(MeshFormat::Glb),
            "gltf" => Some(MeshFormat::Gltf),
            "obj" => Some(MeshFormat::Obj),
            _ => None,
        }
    }

    /// The format of `path` from its extension, or [`BakeError::UnsupportedExtension`].
    pub fn from_path(path: &Path) -> Result<MeshFormat, BakeError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        MeshFormat::from_extension(ext).ok_or_else(|| BakeError::UnsupportedExtension {
            file: path.display().to_string(),
            ext: ext.to_string(),
        })
    }

    /// True for glTF (whose unit is the metre by specification).
    pub fn is_gltf(self) -> bool {
        matches!(self, MeshFormat::Glb | MeshFormat::Gltf)
    }
}

/// A part of the loaded mesh: a contiguous range of vertices and of triangle indices.
#[derive(Clone, Debug, PartialEq)]
pub struct Part {
    /// Name from the file (glTF mesh or node name, OBJ object/group), or `part<N>`.
    pub name: String,
    /// Every name the file gives this part (mesh, node, material), lower-cased, for role guessing.
    pub keywords: String,
    /// Role (guessed from the names unless overridden).
    pub role: Role,
    /// True when the role came from the names but the names said "teeth" without saying upper or
    /// lower: the bake decides from the part's position.
    pub teeth_side_unknown: bool,
    /// First vertex of the part in [`SourceMesh::positions`].
    pub first_vertex: u32,
    /// Number of vertices of the part.
    pub vertex_count: u32,
    /// First index of the part in [`SourceMesh::indices`].
    pub first_index: u32,
    /// Number of indices (3 per triangle).
    pub index_count: u32,
}

/// A loaded mesh: mesh frame, mesh units, node transforms applied.
#[derive(Clone, Debug, PartialEq)]
pub struct SourceMesh {
    /// File name used in error messages and reports.
    pub name: String,
    /// The format it was read from.
    pub format: MeshFormat,
    /// Vertex positions, mesh frame, mesh units.
    pub positions: Vec<[f32; 3]>,
    /// Unit vertex normals, mesh frame (from the file when valid, else area-weighted).
    pub normals: Vec<[f32; 3]>,
    /// Texture coordinates when any part has them (zeros for the parts that do not).
    pub uvs: Option<Vec<[f32; 2]>>,
    /// Triangle list, global vertex indices, 3 per triangle.
    pub indices: Vec<u32>,
    /// Parts covering all vertices and indices, in order.
    pub parts: Vec<Part>,
    /// SHA-256 of the file's bytes.
    pub sha256: [u8; 32],
    /// Non-fatal problems met while loading.
    pub warnings: Vec<String>,
}

impl SourceMesh {
    /// Number of triangles.
    pub fn triangle_count(&self) -> usize {
        self.indices.len() / 3
    }
}

/// Reads and loads `path` (format from the extension). glTF external buffers are resolved
/// relative to the file's directory.
pub fn load_mesh_file(path: &Path) -> Result<SourceMesh, BakeError> {
    let name = path.display().to_string();
    let format = MeshFormat::from_path(path)?;
    let bytes = std::fs::read(path).map_err(|source| BakeError::Read {
        file: name.clone(),
        source,
    })?;
    load_mesh_bytes(&bytes, format, &name, path.parent())
}

/// Loads a mesh from its bytes. `name` goes into errors; `base_dir` is where glTF external
/// buffers are looked up (`None`: only embedded and data-URI buffers work).
pub fn load_mesh_bytes(
    bytes: &[u8],
    format: MeshFormat,
    name: &str,
    base_dir: Option<&Path>,
) -> Result<SourceMesh, BakeError> {
    use sha2::Digest;
    let sha256: [u8; 32] = sha2::Sha256::digest(bytes).into();
    let mut b = Builder::default();
    match format {
        MeshFormat::Glb | MeshFormat::Gltf => load_gltf(bytes, name, base_dir, &mut b)?,
        MeshFormat::Obj => load_obj(bytes, name, &mut b)?,
    }
    b.finish(name, format, sha256)
}

/// Accumulates parts while loading.
#[derive(Default)]
struct Builder {
    positions: Vec<[f32; 3]>,
    normals: Vec<[f32; 3]>,
    has_normals: Vec<bool>,
    uvs: Vec<[f32; 2]>,
    any_uv: bool,
    indices: Vec<u32>,
    parts: Vec<Part>,
    warnings: Vec<String>,
}

struct PartData {
    name: String,
    keywords: String,
    positions: Vec<[f32; 3]>,
    normals: Option<Vec<[f32; 3]>>,
    uvs: Option<Vec<[f32; 2]>>,
    /// Local indices into `positions`.
    indices: Vec<u32>,
}

impl Builder {
    fn add(&mut self, file: &str, part: PartData) -> Result<(), BakeError> {
        let n = part.positions.len();
        if part.indices.is_empty() || n == 0 {
            return Ok(());
        }
        if self.positions.len() + n > MAX_VERTICES {
            return Err(BakeError::TooLarge {
                file: file.to_string(),
                reason: format!("more than {MAX_VERTICES} vertices"),
            });
        }
        if (self.indices.len() + part.indices.len()) / 3 > MAX_TRIANGLES {
            return Err(BakeError::TooLarge {
                file: file.to_string(),
                reason: format!("more than {MAX_TRIANGLES} triangles"),
            });
        }
        if let Some(i) = part.indices.iter().find(|&&i| i as usize >= n) {
            return Err(BakeError::Degenerate {
                file: file.to_string(),
                reason: format!(
                    "part {:?} has a triangle index {i} beyond its {n} vertices",
                    part.name
                ),
            });
        }
        for (k, p) in part.positions.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                return Err(BakeError::NonFinite {
                    file: file.to_string(),
                    part: part.name.clone(),
                    vertex: k,
                });
            }
        }
        let first_vertex = self.positions.len() as u32;
        let first_index = self.indices.len() as u32;
        self.positions.extend_from_slice(&part.positions);
        match part.normals.filter(|v| v.len() == n) {
            Some(ns) => {
                for v in ns {
                    let l = Vec3::from(v).length();
                    let ok = l.is_finite() && l > 1e-6;
                    self.has_normals.push(ok);
                    self.normals.push(if ok {
                        (Vec3::from(v) / l).to_array()
                    } else {
                        [0.0; 3]
                    });
                }
            }
            None => {
                self.has_normals.extend(std::iter::repeat_n(false, n));
                self.normals.extend(std::iter::repeat_n([0.0; 3], n));
            }
        }
        match part.uvs.filter(|v| v.len() == n) {
            Some(uv) => {
                self.any_uv = true;
                self.uvs.extend(uv.into_iter().map(|t| {
                    if t.iter().all(|c| c.is_finite()) {
                        t
                    } else {
                        [0.0; 2]
                    }
                }));
            }
            None => self.uvs.extend(std::iter::repeat_n([0.0; 2], n)),
        }
        self.indices
            .extend(part.indices.iter().map(|&i| i + first_vertex));
        let (role, teeth_side_unknown) = guess_role(&part.keywords);
        self.parts.push(Part {
            name: part.name,
            keywords: part.keywords,
            role,
            teeth_side_unknown,
            first_vertex,
            vertex_count: n as u32,
            first_index,
            index_count: part.indices.len() as u32,
        });
        Ok(())
    }

    fn finish(
        mut self,
        file: &str,
        format: MeshFormat,
        sha256: [u8; 32],
    ) -> Result<SourceMesh, BakeError> {
        if self.indices.is_empty() {
            return Err(BakeError::NoTriangles {
                file: file.to_string(),
            });
        }
        // Area-weighted normals where the file gave none (sequential sums: deterministic).
        if self.has_normals.iter().any(|h| !h) {
            let computed = vertex_normals(&self.positions, &self.indices);
            for (i, h) in self.has_normals.iter().enumerate() {
                if !h {
                    self.normals[i] = computed[i];
                }
            }
        }
        Ok(SourceMesh {
            name: file.to_string(),
            format,
            positions: self.positions,
            normals: self.normals,
            uvs: if self.any_uv { Some(self.uvs) } else { None },
            indices: self.indices,
            parts: self.parts,
            sha256,
            warnings: self.warnings,
        })
    }
}

/// Area-weighted unit vertex normals (a vertex of no triangle or of zero-area triangles gets
/// `+z`). Cost: one pass over the triangles.
pub fn vertex_normals(positions: &[[f32; 3]], indices: &[u32]) -> Vec<[f32; 3]> {
    let mut acc = vec![Vec3::ZERO; positions.len()];
    for t in indices.chunks_exact(3) {
        let (Some(a), Some(b), Some(c)) = (
            positions.get(t[0] as usize),
            positions.get(t[1] as usize),
            positions.get(t[2] as usize),
        ) else {
            continue;
        };
        let (a, b, c) = (Vec3::from(*a), Vec3::from(*b), Vec3::from(*c));
        let n = (b - a).cross(c - a);
        for &i in t {
            acc[i as usize] += n;
        }
    }
    acc.into_iter()
        .map(|n| {
            let l = n.length();
            if l > 0.0 && l.is_finite() {
                (n / l).to_array()
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}

/// Role from the lower-cased names of a part, and whether teeth still need their side decided.
pub fn guess_role(keywords: &str) -> (Role, bool) {
    let k = keywords.to_ascii_lowercase();
    let has = |w: &str| k.contains(w);
    if has("teeth") || has("tooth") || has("gum") || has("dent") {
        let upper = has("upper") || has("top") || has("maxil") || has("_up") || has("up_");
        let lower = has("lower") || has("bottom") || has("mandib") || has("_low") || has("low_");
        return match (upper, lower) {
            (true, false) => (Role::UpperTeeth, false),
            (false, true) => (Role::LowerTeeth, false),
            _ => (Role::UpperTeeth, true),
        };
    }
    if has("tongue") {
        return (Role::Tongue, false);
    }
    if has("brow") || has("hair") || has("cloth") || has("shirt") || has("hat") || has("glass") {
        return (Role::Other, false);
    }
    if has("eye") || has("iris") || has("pupil") || has("cornea") || has("sclera") || has("lash") {
        return (Role::Eyes, false);
    }
    (Role::Skin, false)
}

// ---------------------------------------------------------------------------------------------
// glTF

fn gltf_err(file: &str, reason: impl Into<String>) -> BakeError {
    BakeError::CorruptGltf {
        file: file.to_string(),
        reason: reason.into(),
    }
}

fn load_gltf(
    bytes: &[u8],
    file: &str,
    base_dir: Option<&Path>,
    b: &mut Builder,
) -> Result<(), BakeError> {
    // Parse without validation first: gltf-json's validation indexes the accessors of each
    // primitive's POSITION without a bounds check, so a bad index must be caught before it.
    let raw = gltf::Gltf::from_slice_without_validation(bytes)
        .map_err(|e| gltf_err(file, e.to_string()))?;
    let gltf::Gltf { document, blob } = raw;
    let root = document.into_json();
    for (mi, mesh) in root.meshes.iter().enumerate() {
        for prim in &mesh.primitives {
            let refs = prim
                .attributes
                .values()
                .map(|a| a.value())
                .chain(prim.indices.map(|a| a.value()));
            for a in refs {
                if a >= root.accessors.len() {
                    return Err(gltf_err(
                        file,
                        format!("mesh {mi} refers to accessor {a}, which does not exist"),
                    ));
                }
            }
        }
    }
    let document = gltf::Document::from_json(root).map_err(|e| gltf_err(file, e.to_string()))?;
    let buffers = gltf::import_buffers(&document, base_dir, blob)
        .map_err(|e| gltf_err(file, format!("buffers: {e}")))?;
    let roots: Vec<gltf::Node> = match document
        .default_scene()
        .or_else(|| document.scenes().next())
    {
        Some(scene) => scene.nodes().collect(),
        None => {
            let mut is_child = vec![false; document.nodes().len()];
            for n in document.nodes() {
                for c in n.children() {
                    if let Some(f) = is_child.get_mut(c.index()) {
                        *f = true;
                    }
                }
            }
            document
                .nodes()
                .filter(|n| !is_child.get(n.index()).copied().unwrap_or(true))
                .collect()
        }
    };
    let mut stack: Vec<(gltf::Node, Mat4, usize)> = roots
        .into_iter()
        .rev()
        .map(|n| (n, Mat4::IDENTITY, 0))
        .collect();
    let mut visits = 0usize;
    while let Some((node, parent, depth)) = stack.pop() {
        visits += 1;
        if depth > 256 || visits > 1_000_000 {
            return Err(gltf_err(file, "node hierarchy too deep or cyclic"));
        }
        let m = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        if !m.is_finite() {
            return Err(gltf_err(
                file,
                format!("node {} has a non-finite transform", node.index()),
            ));
        }
        if let Some(mesh) = node.mesh() {
            let prim_count = mesh.primitives().len();
            for prim in mesh.primitives() {
                let mut name = mesh
                    .name()
                    .or(node.name())
                    .map(str::to_string)
                    .unwrap_or_else(|| format!("mesh{}", mesh.index()));
                if prim_count > 1 {
                    name = format!("{name}#{}", prim.index());
                }
                let keywords = format!(
                    "{} {} {}",
                    node.name().unwrap_or(""),
                    mesh.name().unwrap_or(""),
                    prim.material().name().unwrap_or("")
                );
                if let Some(part) = read_primitive(file, &prim, &buffers, m, name, keywords, b)? {
                    b.add(file, part)?;
                }
            }
        }
        let children: Vec<gltf::Node> = node.children().collect();
        for c in children.into_iter().rev() {
            stack.push((c, m, depth + 1));
        }
    }
    Ok(())
}

/// Checks that an accessor's bytes lie inside its buffer, so the reader cannot run off the end.
fn check_accessor(
    file: &str,
    acc: &gltf::Accessor,
    buffers: &[gltf::buffer::Data],
    what: &str,
) -> Result<(), BakeError> {
    use gltf::accessor::{DataType, Dimensions};
    let dims_ok = match what {
        "POSITION" | "NORMAL" => {
            acc.dimensions() == Dimensions::Vec3 && acc.data_type() == DataType::F32
        }
        "TEXCOORD_0" => {
            acc.dimensions() == Dimensions::Vec2
                && matches!(
                    acc.data_type(),
                    DataType::F32 | DataType::U8 | DataType::U16
                )
        }
        _ => {
            acc.dimensions() == Dimensions::Scalar
                && matches!(
                    acc.data_type(),
                    DataType::U8 | DataType::U16 | DataType::U32
                )
        }
    };
    if !dims_ok {
        return Err(gltf_err(
            file,
            format!(
                "accessor {} ({what}) has the wrong type {:?} {:?}",
                acc.index(),
                acc.dimensions(),
                acc.data_type()
            ),
        ));
    }
    if acc.sparse().is_some() {
        return Err(gltf_err(
            file,
            format!(
                "accessor {} ({what}) is sparse, which the bake does not read",
                acc.index()
            ),
        ));
    }
    let Some(view) = acc.view() else {
        return Err(gltf_err(
            file,
            format!("accessor {} ({what}) has no buffer view", acc.index()),
        ));
    };
    let buf_len = buffers.get(view.buffer().index()).map_or(0, |d| d.0.len());
    let elem = acc.size();
    let stride = view.stride().unwrap_or(elem).max(elem);
    let count = acc.count();
    let view_end = view.offset().checked_add(view.length());
    let need = if count == 0 {
        Some(0)
    } else {
        stride
            .checked_mul(count - 1)
            .and_then(|v| v.checked_add(elem))
            .and_then(|v| v.checked_add(acc.offset()))
    };
    match (view_end, need) {
        (Some(end), Some(need)) if end <= buf_len && need <= view.length() => Ok(()),
        _ => Err(gltf_err(
            file,
            format!(
                "accessor {} ({what}) reads past the end of buffer {}",
                acc.index(),
                view.buffer().index()
            ),
        )),
    }
}

fn read_primitive(
    file: &str,
    prim: &gltf::Primitive,
    buffers: &[gltf::buffer::Data],
    m: Mat4,
    name: String,
    keywords: String,
    b: &mut Builder,
) -> Result<Option<PartData>, BakeError> {
    use gltf::mesh::Mode;
    let mode = prim.mode();
    if !matches!(
        mode,
        Mode::Triangles | Mode::TriangleStrip | Mode::TriangleFan
    ) {
        b.warnings.push(format!(
            "part {name:?}: {mode:?} primitive skipped (not triangles)"
        ));
        return Ok(None);
    }
    let Some(pos_acc) = prim.get(&gltf::Semantic::Positions) else {
        return Err(gltf_err(file, format!("part {name:?} has no POSITION")));
    };
    check_accessor(file, &pos_acc, buffers, "POSITION")?;
    if let Some(a) = prim.get(&gltf::Semantic::Normals) {
        check_accessor(file, &a, buffers, "NORMAL")?;
    }
    if let Some(a) = prim.get(&gltf::Semantic::TexCoords(0)) {
        check_accessor(file, &a, buffers, "TEXCOORD_0")?;
    }
    if let Some(a) = prim.indices() {
        check_accessor(file, &a, buffers, "indices")?;
    }
    let reader = prim.reader(|buf| buffers.get(buf.index()).map(|d| d.0.as_slice()));
    let Some(pos) = reader.read_positions() else {
        return Err(gltf_err(
            file,
            format!("part {name:?}: unreadable POSITION"),
        ));
    };
    let positions: Vec<[f32; 3]> = pos
        .map(|p| m.transform_point3(Vec3::from(p)).to_array())
        .collect();
    let normal_m = Mat3::from_mat4(m).inverse().transpose();
    let normals = reader.read_normals().map(|it| {
        it.map(|n| {
            normal_m
                .mul_vec3(Vec3::from(n))
                .normalize_or_zero()
                .to_array()
        })
        .collect::<Vec<_>>()
    });
    let uvs = reader
        .read_tex_coords(0)
        .map(|t| t.into_f32().collect::<Vec<_>>());
    let n = positions.len() as u32;
    let raw: Vec<u32> = match reader.read_indices() {
        Some(ix) => ix.into_u32().collect(),
        None => (0..n).collect(),
    };
    if let Some(i) = raw.iter().find(|&&i| i >= n) {
        return Err(gltf_err(
            file,
            format!("part {name:?}: index {i} beyond its {n} vertices"),
        ));
    }
    let mut indices: Vec<u32> = match mode {
        Mode::Triangles => raw.chunks_exact(3).flatten().copied().collect(),
        Mode::TriangleStrip => {
            let mut v = Vec::with_capacity(raw.len().saturating_sub(2) * 3);
            for k in 2..raw.len() {
                if k % 2 == 0 {
                    v.extend_from_slice(&[raw[k - 2], raw[k - 1], raw[k]]);
                } else {
                    v.extend_from_slice(&[raw[k - 1], raw[k - 2], raw[k]]);
                }
            }
            v
        }
        _ => {
            let mut v = Vec::with_capacity(raw.len().saturating_sub(2) * 3);
            for k in 2..raw.len() {
                v.extend_from_slice(&[raw[0], raw[k - 1], raw[k]]);
            }
            v
        }
    };
    if m.determinant() < 0.0 {
        for t in indices.chunks_exact_mut(3) {
            t.swap(1, 2);
        }
    }
    Ok(Some(PartData {
        name,
        keywords,
        positions,
        normals,
        uvs,
        indices,
    }))
}

// ---------------------------------------------------------------------------------------------
// OBJ

fn obj_err(file: &str, reason: impl Into<String>) -> BakeError {
    BakeError::CorruptObj {
        file: file.to_string(),
        reason: reason.into(),
    }
}

/// A quick pass over the OBJ text that names the first broken line, which tobj cannot do.
fn prescan_obj(bytes: &[u8], file: &str) -> Result<(), BakeError> {
    let text = std::str::from_utf8(bytes).map_err(|e| {
        let line = bytes[..e.valid_up_to()]
            .iter()
            .filter(|&&c| c == b'\n')
            .count()
            + 1;
        obj_err(file, format!("line {line}: not UTF-8 text"))
    })?;
    let (mut nv, mut nvt, mut nvn) = (0i64, 0i64, 0i64);
    for (k, line) in text.lines().enumerate() {
        let lineno = k + 1;
        let mut it = line.split_whitespace();
        let Some(tag) = it.next() else { continue };
        let want = match tag {
            "v" => 3,
            "vn" => 3,
            "vt" => 1,
            "f" => {
                let mut corners = 0;
                for c in it {
                    corners += 1;
                    for (slot, field) in c.split('/').enumerate() {
                        if field.is_empty() {
                            continue;
                        }
                        let count = [nv, nvt, nvn].get(slot).copied().unwrap_or(0);
                        let i: i64 = field.parse().map_err(|_| {
                            obj_err(file, format!("line {lineno}: bad face index {field:?}"))
                        })?;
                        let ok = (i > 0 && i <= count) || (i < 0 && -i <= count);
                        if !ok {
                            return Err(obj_err(
                                file,
                                format!("line {lineno}: face index {i} refers to no element"),
                            ));
                        }
                    }
                }
                if corners < 3 {
                    return Err(obj_err(
                        file,
                        format!("line {lineno}: face with fewer than 3 corners"),
                    ));
                }
                continue;
            }
            _ => continue,
        };
        let mut got = 0;
        for field in it.by_ref().take(3) {
            let v: f32 = field
                .parse()
                .map_err(|_| obj_err(file, format!("line {lineno}: bad number {field:?}")))?;
            if !v.is_finite() {
                return Err(BakeError::NonFinite {
                    file: file.to_string(),
                    part: format!("line {lineno}"),
                    vertex: match tag {
                        "v" => nv as usize,
                        _ => 0,
                    },
                });
            }
            got += 1;
        }
        if got < want {
            return Err(obj_err(
                file,
                format!("line {lineno}: {tag} needs {want} numbers, found {got}"),
            ));
        }
        match tag {
            "v" => nv += 1,
            "vt" => nvt += 1,
            _ => nvn += 1,
        }
    }
    Ok(())
}

fn load_obj(bytes: &[u8], file: &str, b: &mut Builder) -> Result<(), BakeError> {
    prescan_obj(bytes, file)?;
    let opts = tobj::LoadOptions {
        single_index: true,
        triangulate: true,
        ignore_points: true,
        ignore_lines: true,
    };
    let mut reader = BufReader::new(bytes);
    let (models, materials) = tobj::load_obj_buf(&mut reader, &opts, |_| {
        // Materials are not needed (names come from objects and groups); do not touch the disk.
        Err(tobj::LoadError::OpenFileFailed)
    })
    .map_err(|e| obj_err(file, e.to_string()))?;
    let materials = materials.unwrap_or_default();
    for (k, model) in models.into_iter().enumerate() {
        let mesh = model.mesh;
        let name = if model.name.is_empty() || model.name == "unnamed_object" {
            format!("part{k}")
        } else {
            model.name.clone()
        };
        let material = mesh
            .material_id
            .and_then(|m| materials.get(m))
            .map(|m| m.name.clone())
            .unwrap_or_default();
        let positions: Vec<[f32; 3]> = mesh
            .positions
            .chunks_exact(3)
            .map(|c| [c[0], c[1], c[2]])
            .collect();
        let normals = (!mesh.normals.is_empty()).then(|| {
            mesh.normals
                .chunks_exact(3)
                .map(|c| [c[0], c[1], c[2]])
                .collect()
        });
        let uvs = (!mesh.texcoords.is_empty()).then(|| {
            mesh.texcoords
                .chunks_exact(2)
                .map(|c| [c[0], c[1]])
                .collect()
        });
        let keywords = format!("{} {}", model.name, material);
        b.add(
            file,
            PartData {
                name,
                keywords,
                positions,
                normals,
                uvs,
                indices: mesh.indices,
            },
        )?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_from_names() {
        assert_eq!(guess_role("Teeth_Upper"), (Role::UpperTeeth, false));
        assert_eq!(guess_role("lowerTeeth"), (Role::LowerTeeth, false));
        assert_eq!(guess_role("teeth"), (Role::UpperTeeth, true));
        assert_eq!(guess_role("Tongue_geo"), (Role::Tongue, false));
        assert_eq!(guess_role("EyeLeft"), (Role::Eyes, false));
        assert_eq!(guess_role("eyebrows"), (Role::Other, false));
        assert_eq!(guess_role("Head"), (Role::Skin, false));
    }

    #[test]
    fn obj_quads_are_triangulated() {
        let obj = b"o quad\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n";
        let m = load_mesh_bytes(obj, MeshFormat::Obj, "q.obj", None).unwrap();
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.parts[0].name, "quad");
    }

    #[test]
    fn obj_bad_line_is_named() {
        let obj = b"v 0 0 0\nv 1 zz 0\n";
        let e = load_mesh_bytes(obj, MeshFormat::Obj, "q.obj", None).unwrap_err();
        assert!(e.to_string().contains("line 2"), "{e}");
    }
}
