//! The glTF reader (`.glb`, `.gltf` with embedded, data-URI or external buffers).
//!
//! Every primitive of every mesh reachable from the default scene (or the first scene, or the
//! root nodes when there is no scene) becomes a part, with the node transforms applied (normals
//! by the inverse transpose; mirrored transforms flip the winding back). Triangle strips and
//! fans are expanded; points and lines are skipped with a warning. Accessors are bounds-checked
//! before reading, and the node hierarchy's depth is bounded, so no file makes the reader panic.
//! A part's names for the role guess are its node's, its mesh's and its material's.

use std::path::Path;

use glam::{Mat3, Mat4, Vec3};

use super::{Builder, PartData};
use crate::error::BakeError;
use crate::roles::{NameSource, PartName};

fn gltf_err(file: &str, reason: impl Into<String>) -> BakeError {
    BakeError::CorruptGltf {
        file: file.to_string(),
        reason: reason.into(),
    }
}

/// Reads every triangle primitive reachable from the scene into `b` (see the module docs).
pub(super) fn read(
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
                let names = [
                    (NameSource::Node, node.name()),
                    (NameSource::Mesh, mesh.name()),
                    (NameSource::Material, prim.material().name()),
                ]
                .into_iter()
                .filter_map(|(source, n)| n.map(|n| PartName::new(source, n)))
                .collect();
                if let Some(part) = read_primitive(file, &prim, &buffers, m, name, names, b)? {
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
    names: Vec<PartName>,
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
        names,
        positions,
        normals,
        uvs,
        indices,
    }))
}

#[cfg(test)]
mod tests {
    use crate::load::{MeshFormat, load_mesh_bytes};
    use crate::roles::NameSource;
    use visema_formats::pack::Role;

    fn base64(bytes: &[u8]) -> String {
        const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut s = String::new();
        for c in bytes.chunks(3) {
            let n = (c[0] as u32) << 16
                | (*c.get(1).unwrap_or(&0) as u32) << 8
                | *c.get(2).unwrap_or(&0) as u32;
            for k in 0..4 {
                if k <= c.len() {
                    s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
                } else {
                    s.push('=');
                }
            }
        }
        s
    }

    /// A `.gltf` with one buffer of four positions (a unit square in z = 0) drawn as a
    /// triangle strip under a node mirrored in x, and as points under a second node.
    fn strip_gltf() -> Vec<u8> {
        let pos: [f32; 12] = [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 1.0, 1.0, 0.0];
        let bytes: Vec<u8> = pos.iter().flat_map(|v| v.to_le_bytes()).collect();
        format!(
            r#"{{"asset": {{"version": "2.0"}}, "scene": 0, "scenes": [{{"nodes": [0, 1]}}],
            "nodes": [{{"mesh": 0, "name": "Upper_node", "scale": [-1, 1, 1]}}, {{"mesh": 1}}],
            "meshes": [{{"name": "teeth", "primitives": [{{"attributes": {{"POSITION": 0}}, "mode": 5}}]}},
                       {{"primitives": [{{"attributes": {{"POSITION": 0}}, "mode": 0}}]}}],
            "buffers": [{{"byteLength": 48, "uri": "data:application/octet-stream;base64,{}"}}],
            "bufferViews": [{{"buffer": 0, "byteLength": 48}}],
            "accessors": [{{"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
                            "min": [0, 0, 0], "max": [1, 1, 0]}}]}}"#,
            base64(&bytes)
        )
        .into_bytes()
    }

    #[test]
    fn strips_are_expanded_and_mirrored_nodes_keep_their_winding() {
        let m = load_mesh_bytes(&strip_gltf(), MeshFormat::Gltf, "s.gltf", None).unwrap();
        assert_eq!(m.parts.len(), 1, "the points primitive is no part");
        assert_eq!(m.triangle_count(), 2);
        assert_eq!(m.positions[1], [-1.0, 0.0, 0.0]);
        // Mirrored, with the winding flipped back: the computed normals still face +z.
        assert!(
            m.normals.iter().all(|n| *n == [0.0, 0.0, 1.0]),
            "{:?}",
            m.normals
        );
        crate::testkit::assert_warned(&m.warnings, "Points primitive skipped");
        let p = &m.parts[0];
        assert_eq!(p.name, "teeth");
        let sources: Vec<NameSource> = p.names.iter().map(|n| n.source).collect();
        assert_eq!(sources, [NameSource::Node, NameSource::Mesh]);
        // "teeth" from the mesh, "upper" from the node.
        assert_eq!((p.role, p.teeth_side_unknown), (Role::UpperTeeth, false));
    }

    #[test]
    fn an_accessor_past_its_buffer_is_refused() {
        let text = String::from_utf8(strip_gltf())
            .unwrap()
            .replace("\"count\": 4", "\"count\": 5");
        let e = load_mesh_bytes(text.as_bytes(), MeshFormat::Gltf, "s.gltf", None).unwrap_err();
        let e = e.to_string();
        assert!(
            e.starts_with("s.gltf: corrupt glTF") && e.contains("past the end"),
            "{e}"
        );
    }
}
