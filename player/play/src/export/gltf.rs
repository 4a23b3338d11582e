//! glTF 2.0 binary (.glb) export of the head, through the one writer of `visema_io::glb`: a
//! static mesh (for `pose`) or the animated head (for `export`): a two-joint skin (a static root
//! and the jaw at the TMJ, `WEIGHTS_0 = (1 - w, w)`), sparse morph targets for the lip offsets
//! (see [`super::rig`]: each of the nine linear components as a positive and a negative target,
//! so that every weight lies in [0, 1]), and an animation with the jaw's rotation and
//! translation and the morph weights, LINEAR between keyframes.
//!
//! Everything is in the mesh frame and the mesh's unit (as the source mesh was), one primitive
//! per sub-mesh with a material by role. The same input gives the same bytes.

use glam::{Mat4, Quat, Vec3};
use visema_formats::pack::{HeadPack, Role};
use visema_io::glb::gltf_json::animation::{Interpolation, Property};
use visema_io::glb::gltf_json::mesh::Semantic;
use visema_io::glb::gltf_json::{Index, Material};
use visema_io::glb::{self, AccessorOptions, AnimationBuilder, GlbBuilder, GlbError, ViewKind};
use visema_player::Pose;

use super::rig::{self, JawMotion, TARGET_NAMES, target_offsets};

/// Why a glTF could not be made.
#[derive(Debug, thiserror::Error)]
pub enum ExportError {
    /// A mesh with no vertices or triangles.
    #[error("the pack's mesh is empty")]
    EmptyMesh,
    /// A value that glTF cannot store (NaN or infinite).
    #[error("{0} is not finite")]
    NotFinite(&'static str),
    /// Keyframe times not strictly increasing or not finite.
    #[error("keyframe times must be finite and strictly increasing (keyframe {0})")]
    Times(usize),
    /// Normals and positions of different lengths.
    #[error("{0} positions but {1} normals")]
    Lengths(usize, usize),
    /// The writer refused the data (e.g. the file would exceed glTF's 4 GiB).
    #[error(transparent)]
    Glb(#[from] GlbError),
}

fn material(role: Role, cavity: bool) -> Material {
    let (name, c, rough) = match role {
        _ if cavity => ("mouth_cavity", [0.10, 0.012, 0.016], 0.9),
        Role::MouthCavity => ("mouth_cavity", [0.10, 0.012, 0.016], 0.9),
        Role::UpperGums | Role::LowerGums => ("gums", [0.55, 0.14, 0.16], 0.3),
        Role::Skin => ("skin", [0.73, 0.40, 0.29], 0.6),
        Role::UpperTeeth | Role::LowerTeeth => ("teeth", [0.80, 0.76, 0.62], 0.35),
        Role::Tongue => ("tongue", [0.46, 0.09, 0.10], 0.3),
        Role::Eyes => ("eyes", [0.84, 0.81, 0.76], 0.15),
        Role::Other => ("other", [0.3, 0.3, 0.33], 0.8),
    };
    let mut m = glb::material(name, c, 0.0, rough);
    m.double_sided = cavity;
    m
}

fn is_cavity(name: &str) -> bool {
    let n = name.to_ascii_lowercase();
    ["cavity", "mouth", "throat", "oral", "inner"]
        .iter()
        .any(|k| n.contains(k))
}

/// Sub-mesh ranges `(name, role, first_vertex, vertex_count, first_index, index_count)`, clamped
/// to the mesh (a pack from the reader is valid; this keeps the writer from indexing out of
/// bounds whatever it is given). A pack without sub-meshes is one skin part.
fn parts(pack: &HeadPack) -> Vec<(String, Role, usize, usize, usize, usize)> {
    let nv = pack.mesh.positions.len();
    let ni = pack.mesh.indices.len();
    if pack.mesh.submeshes.is_empty() {
        return vec![("head".into(), Role::Skin, 0, nv, 0, ni - ni % 3)];
    }
    pack.mesh
        .submeshes
        .iter()
        .filter_map(|s| {
            let fv = (s.first_vertex as usize).min(nv);
            let cv = (s.vertex_count as usize).min(nv - fv);
            let fi = (s.first_index as usize).min(ni);
            let ci = (s.index_count as usize).min(ni - fi);
            let ci = ci - ci % 3;
            (cv > 0 && ci > 0).then(|| (s.name.clone(), s.role, fv, cv, fi, ci))
        })
        .collect()
}

/// The 18 morph target names in file order: each component's positive then negative half
/// (`upper_x+`, `upper_x-`, ...).
pub fn file_target_names() -> Vec<String> {
    TARGET_NAMES
        .iter()
        .flat_map(|n| [format!("{n}+"), format!("{n}-")])
        .collect()
}

/// Options of the animated export.
#[derive(Clone, Copy, Debug)]
struct Anim<'a> {
    keys: &'a [(f32, Pose)],
}

/// The head at rest with the given vertex positions and normals (mesh frame, mesh units), as a
/// static .glb. Used by `visema-play pose`.
pub fn static_glb(
    pack: &HeadPack,
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
) -> Result<Vec<u8>, ExportError> {
    build(pack, positions, normals, None)
}

/// The animated head as a .glb: `keys` are `(time s, pose)` keyframes, strictly increasing in
/// time. Cost: O(vertices + rig vertices × 9 + keyframes).
pub fn animated_glb(pack: &HeadPack, keys: &[(f32, Pose)]) -> Result<Vec<u8>, ExportError> {
    for (i, (t, p)) in keys.iter().enumerate() {
        if !t.is_finite() || (i > 0 && *t <= keys[i - 1].0) {
            return Err(ExportError::Times(i));
        }
        let w = rig::weights(p);
        if !(w.iter().all(|v| v.is_finite())
            && p.jaw_deg.is_finite()
            && p.jaw_ty_mm.is_finite()
            && p.jaw_tz_mm.is_finite())
        {
            return Err(ExportError::NotFinite("a pose value"));
        }
    }
    build(
        pack,
        &pack.mesh.positions,
        &pack.mesh.normals,
        Some(Anim { keys }),
    )
}

fn build(
    pack: &HeadPack,
    positions: &[[f32; 3]],
    normals: &[[f32; 3]],
    anim: Option<Anim>,
) -> Result<Vec<u8>, ExportError> {
    let nv = positions.len();
    if nv != normals.len() {
        return Err(ExportError::Lengths(nv, normals.len()));
    }
    if nv == 0 || pack.mesh.indices.len() < 3 || nv != pack.mesh.positions.len() {
        return Err(ExportError::EmptyMesh);
    }
    if positions
        .iter()
        .chain(normals)
        .flatten()
        .any(|v| !v.is_finite())
    {
        return Err(ExportError::NotFinite("a vertex position or normal"));
    }
    let mut b = GlbBuilder::new(concat!("visema-play ", env!("CARGO_PKG_VERSION")));
    // One view per attribute for the whole mesh, shared by the parts' accessors (each at its
    // part's byte offset), so the views need a stride.
    let strided = |bytes: usize| ViewKind::Vertices {
        stride: Some(bytes),
    };
    let pos_view = b.view(positions, strided(12));
    // Normals must be unit length for the validator; the pack's are quantized (|n| ≈ 1).
    let unit: Vec<[f32; 3]> = normals
        .iter()
        .map(|n| Vec3::from_array(*n).normalize_or(Vec3::Z).to_array())
        .collect();
    let nrm_view = b.view(&unit, strided(12));
    let uvs = match &pack.mesh.uvs {
        Some(uv) if uv.len() == nv && uv.iter().flatten().all(|v| v.is_finite()) => {
            Some((b.view(uv, strided(8)), uv))
        }
        _ => None,
    };

    // Skin data and morph offsets (only for the animated file).
    let mut jaw_w = vec![0.0f32; nv];
    let mut offsets: Vec<Vec<(u32, [f32; 3])>> = vec![Vec::new(); 9];
    // File target j moves component j / 2 in its positive (j even) or negative (j odd)
    // direction; `target_scale[j]` is the signed offset (mm of the component) it holds.
    let mut target_scale = [1.0f32; 18];
    let mut skin_data = None;
    if let Some(a) = &anim {
        for rv in &pack.rig.vertices {
            let i = rv.index as usize;
            if i >= nv {
                continue;
            }
            jaw_w[i] = rv.jaw.clamp(0.0, 1.0);
            let offs = target_offsets(rv.upper, rv.lower, rv.corner, rv.side);
            for (k, o) in offs.iter().enumerate() {
                if o.iter().any(|v| *v != 0.0) {
                    offsets[k].push((rv.index, *o));
                }
            }
        }
        // Each component gets two targets, its positive and its negative half, each holding
        // the offset at the animation's largest value of that sign: every weight is then in
        // [0, 1], the range glTF viewers, Blender's shape-key sliders (which clamp) and game
        // engines all accept, and the sum stays exactly linear between keyframes.
        for (j, scale) in target_scale.iter_mut().enumerate() {
            let sign = if j % 2 == 0 { 1.0 } else { -1.0 };
            let m = a
                .keys
                .iter()
                .map(|(_, p)| (sign * rig::weights(p)[j / 2]).max(0.0))
                .fold(0.0f32, f32::max);
            *scale = sign * if m > 1e-6 { m } else { 1.0 };
        }
        let mut joints = Vec::with_capacity(nv);
        let mut weights = Vec::with_capacity(nv);
        for &w in &jaw_w {
            // Unused influences are (joint 0, weight 0); a single influence goes first.
            let (j, wt) = if w <= 0.0 {
                ([0u8, 0, 0, 0], [1.0, 0.0, 0.0, 0.0])
            } else if w >= 1.0 {
                ([1u8, 0, 0, 0], [1.0, 0.0, 0.0, 0.0])
            } else {
                ([0u8, 1, 0, 0], [1.0 - w, w, 0.0, 0.0])
            };
            joints.push(j);
            weights.push(wt);
        }
        let jv = b.view(&joints, strided(4));
        let wv = b.view(&weights, strided(16));
        skin_data = Some((jv, joints, wv, weights));
    }

    let mut primitives = Vec::new();
    let mut material_keys: Vec<((Role, bool), Index<Material>)> = Vec::new();
    let parts = parts(pack);
    let max_part = parts.iter().map(|p| p.3).max().unwrap_or(0);
    // All-zero targets point at one zero-filled view (an accessor without a bufferView would
    // mean zeros too, but several readers reject it).
    let zeros = vec![[0.0f32; 3]; max_part];
    let mut zero_view = None;
    for (name, role, fv, cv, fi, ci) in parts {
        let range = fv..fv + cv;
        // The part's slice of a whole-mesh view: `stride` bytes per vertex.
        let at = |stride: usize, bounds: bool| AccessorOptions {
            byte_offset: fv * stride,
            bounds,
            normalized: false,
        };
        let mut attributes = vec![
            (
                Semantic::Positions,
                b.accessor(pos_view, &positions[range.clone()], at(12, true)),
            ),
            (
                Semantic::Normals,
                b.accessor(nrm_view, &unit[range.clone()], at(12, false)),
            ),
        ];
        if let Some((v, uv)) = uvs {
            let acc = b.accessor(v, &uv[range.clone()], at(8, false));
            attributes.push((Semantic::TexCoords(0), acc));
        }
        if let Some((jv, joints, wv, weights)) = &skin_data {
            let acc = b.accessor(*jv, &joints[range.clone()], at(4, false));
            attributes.push((Semantic::Joints(0), acc));
            let acc = b.accessor(*wv, &weights[range.clone()], at(16, false));
            attributes.push((Semantic::Weights(0), acc));
        }
        // Indices rebased to the part's first vertex; a part whose triangles reach outside its
        // vertex range keeps only the triangles inside it.
        let local: Vec<u32> = pack.mesh.indices[fi..fi + ci]
            .chunks_exact(3)
            .filter(|t| t.iter().all(|&i| range.contains(&(i as usize))))
            .flat_map(|t| t.iter().map(|&i| i - fv as u32).collect::<Vec<_>>())
            .collect();
        if local.is_empty() {
            continue;
        }
        let idx = b.indices(&local, cv, false);
        let key = (role, is_cavity(&name));
        let mat = match material_keys.iter().find(|k| k.0 == key) {
            Some(k) => k.1,
            None => {
                let m = b.push(material(key.0, key.1));
                material_keys.push((key, m));
                m
            }
        };
        let mut prim = glb::triangles(&attributes, idx, Some(mat));
        if anim.is_some() {
            let mut targets = Vec::new();
            for (j, &scale) in target_scale.iter().enumerate() {
                let entries: Vec<(u32, [f32; 3])> = offsets[j / 2]
                    .iter()
                    .filter(|(i, _)| range.contains(&(*i as usize)))
                    .map(|(i, o)| {
                        let v =
                            pack.frame
                                .vector_to_mesh([o[0] * scale, o[1] * scale, o[2] * scale]);
                        (*i - fv as u32, v)
                    })
                    .collect();
                let acc = if entries.is_empty() {
                    let zv = *zero_view.get_or_insert_with(|| b.view(&zeros, strided(12)));
                    b.accessor(
                        zv,
                        &zeros[..cv],
                        AccessorOptions {
                            bounds: true,
                            ..Default::default()
                        },
                    )
                } else {
                    b.sparse_vec3(cv, &entries)
                };
                targets.push(glb::position_target(acc));
            }
            prim.targets = Some(targets);
        }
        primitives.push(prim);
    }
    if primitives.is_empty() {
        return Err(ExportError::EmptyMesh);
    }

    let mut mesh = glb::mesh("head", primitives);
    let scene_nodes = match anim {
        None => {
            let mut head = glb::node("head");
            head.mesh = Some(Index::new(0));
            vec![b.push(head)]
        }
        Some(a) => {
            mesh.weights = Some(vec![0.0; 18]);
            mesh.extras = glb::target_names(&file_target_names())?;
            let rest = JawMotion::new(&pack.frame, pack.rig.tmj, &Pose::REST);
            let c = rest.centre;
            if !c.is_finite() {
                return Err(ExportError::NotFinite("the TMJ centre"));
            }
            let mut root = glb::node("head_root");
            root.children = Some(vec![Index::new(1)]);
            let root = b.push(root);
            let mut jaw = glb::node("jaw");
            jaw.translation = Some(c.to_array());
            let jaw = b.push(jaw);
            let ibm = [
                Mat4::IDENTITY.to_cols_array(),
                Mat4::from_translation(-c).to_cols_array(),
            ];
            let skin = b.skin("jaw_rig", &[root, jaw], Some(root), &ibm);
            let mut head = glb::node("head");
            head.mesh = Some(Index::new(0));
            head.skin = Some(skin);
            let head = b.push(head);
            // Keyframes.
            let times: Vec<f32> = a.keys.iter().map(|k| k.0).collect();
            let mut trans = Vec::with_capacity(times.len());
            let mut rots = Vec::with_capacity(times.len());
            let mut weights = Vec::with_capacity(times.len() * 18);
            let mut prev = Quat::IDENTITY;
            for (_, p) in a.keys {
                let m = JawMotion::new(&pack.frame, pack.rig.tmj, p);
                trans.push((m.centre + m.translation).to_array());
                let mut q = m.rotation.normalize();
                // Keep consecutive keys on the same hemisphere so slerp takes the short way.
                if q.dot(prev) < 0.0 {
                    q = -q;
                }
                prev = q;
                rots.push(q.to_array());
                let w = rig::weights(p);
                for (j, s) in target_scale.iter().enumerate() {
                    // Only the half whose sign matches the value carries it.
                    weights.push((w[j / 2] / s).max(0.0));
                }
            }
            if !times.is_empty() {
                let t = b.data(&times, ViewKind::Other, true);
                let tr = b.data(&trans, ViewKind::Other, false);
                let ro = b.data(&rots, ViewKind::Other, false);
                let we = b.data(&weights, ViewKind::Other, false);
                let mut anim = AnimationBuilder::new("speech");
                anim.channel(t, tr, Interpolation::Linear, jaw, Property::Translation)
                    .channel(t, ro, Interpolation::Linear, jaw, Property::Rotation)
                    .channel(
                        t,
                        we,
                        Interpolation::Linear,
                        head,
                        Property::MorphTargetWeights,
                    );
                b.push(anim.build());
            }
            vec![root, head]
        }
    };
    b.push(mesh);
    let scene = b.push(glb::scene(Some("visema"), scene_nodes));
    b.root_mut().scene = Some(scene);
    Ok(b.finish()?)
}
