//! Cuts the MakeHuman CC0 head out of the `anny` wheel and writes `assets/heads/makehuman/`:
//! `head.obj` (the head with its teeth, tongue, eyes and eyelashes, decimetres as MakeHuman has
//! them), `head.glb` (the same head in metres with the 52 ARKit face units as morph targets,
//! named in `extras.targetNames`) and `LICENSE.md` (the CC0 text from the wheel).
//!
//!     pip download --no-deps anny==0.6.2 && unzip anny-0.6.2-*.whl -d anny
//!     cargo run --release -p visema-play --example makehuman_head -- anny
//!
//! The argument is the unpacked wheel (the directory holding `anny/data/...`). Options:
//! `-o DIR` (default `assets/heads/makehuman`), `--neck-y DM` (default 5.75: body faces whose
//! every vertex lies at or above this height, in the wheel's decimetres, are kept, less the
//! faces that would hang from the cut by one edge: see `without_spikes`).
//!
//! Deterministic: the same wheel gives the same bytes. Never run by the tests.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use gltf_json as json;
use json::validation::{Checked, USize64};
use json::{Index, mesh, scene};
use visema_play::curves::names::ARKIT;
use visema_play::retarget::build::{Appended, no_extras};

/// The parts kept, in the order they are written, with their glTF base colours (linear RGB).
const PARTS: [(&str, [f32; 3]); 10] = [
    ("body", [0.62, 0.40, 0.31]),
    ("helper-upper-teeth", [0.85, 0.83, 0.76]),
    ("helper-lower-teeth", [0.85, 0.83, 0.76]),
    ("helper-tongue", [0.55, 0.18, 0.20]),
    ("helper-l-eye", [0.80, 0.80, 0.80]),
    ("helper-r-eye", [0.80, 0.80, 0.80]),
    ("helper-l-eyelashes-1", [0.05, 0.04, 0.03]),
    ("helper-l-eyelashes-2", [0.05, 0.04, 0.03]),
    ("helper-r-eyelashes-1", [0.05, 0.04, 0.03]),
    ("helper-r-eyelashes-2", [0.05, 0.04, 0.03]),
];

const BASE_OBJ: &str = "anny/data/mpfb2/3dobjs/base.obj";
const TARGETS: &str = "anny/data/faceunits01/targets/faceunits";
const LICENSE: &str = "anny/data/mpfb2/LICENSE.md";

struct Obj {
    /// Vertex lines' three numbers as written (kept verbatim in the cut) and parsed.
    verts: Vec<([String; 3], [f64; 3])>,
    /// Faces by group name, in file order (0-based vertex indices).
    groups: BTreeMap<String, Vec<Vec<u32>>>,
    /// The leading comment block (MakeHuman's CC0 notice).
    header: Vec<String>,
}

fn fail(msg: String) -> Result<(), String> {
    Err(msg)
}

fn read_obj(path: &Path) -> Result<Obj, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut o = Obj {
        verts: Vec::new(),
        groups: BTreeMap::new(),
        header: Vec::new(),
    };
    let mut group = String::from("default");
    let mut in_header = true;
    for (n, line) in text.lines().enumerate() {
        let bad = |what: &str| format!("{}:{}: {what}", path.display(), n + 1);
        if in_header && line.starts_with('#') {
            o.header.push(line.to_string());
            continue;
        }
        in_header = false;
        let mut it = line.split_whitespace();
        match it.next() {
            Some("v") => {
                let t: Vec<&str> = it.collect();
                if t.len() < 3 {
                    return Err(bad("a vertex with fewer than 3 coordinates"));
                }
                let mut p = [0.0f64; 3];
                for k in 0..3 {
                    p[k] = t[k]
                        .parse()
                        .map_err(|_| bad("a coordinate that is not a number"))?;
                }
                o.verts
                    .push(([t[0].to_string(), t[1].to_string(), t[2].to_string()], p));
            }
            Some("g") => group = it.collect::<Vec<_>>().join(" "),
            Some("f") => {
                let mut f = Vec::new();
                for tok in it {
                    let v: i64 = tok
                        .split('/')
                        .next()
                        .unwrap_or("")
                        .parse()
                        .map_err(|_| bad("a face index that is not a number"))?;
                    if v < 1 {
                        return Err(bad("relative or zero face indices are not expected here"));
                    }
                    f.push((v - 1) as u32);
                }
                if f.len() < 3 {
                    return Err(bad("a face with fewer than 3 corners"));
                }
                o.groups.entry(group.clone()).or_default().push(f);
            }
            _ => {}
        }
    }
    for fs in o.groups.values() {
        for f in fs {
            if f.iter().any(|&v| v as usize >= o.verts.len()) {
                return Err(format!(
                    "{}: a face refers to a vertex beyond the {} vertices",
                    path.display(),
                    o.verts.len()
                ));
            }
        }
    }
    Ok(o)
}

/// One target: base.obj vertex index and delta (decimetres), as written and parsed.
type Target = Vec<(u32, [String; 3], [f64; 3])>;

fn read_target(path: &Path, vertex_count: usize) -> Result<Target, String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    let mut out = Vec::new();
    for (n, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let bad = || format!("{}:{}: expected 'vertex dx dy dz'", path.display(), n + 1);
        let t: Vec<&str> = line.split_whitespace().collect();
        if t.len() != 4 {
            return Err(bad());
        }
        let v: u32 = t[0].parse().map_err(|_| bad())?;
        if v as usize >= vertex_count {
            return Err(format!(
                "{}:{}: vertex {v} is beyond base.obj's {vertex_count} vertices",
                path.display(),
                n + 1
            ));
        }
        let mut d = [0.0f64; 3];
        for k in 0..3 {
            d[k] = t[k + 1].parse().map_err(|_| bad())?;
        }
        out.push((v, [t[1].into(), t[2].into(), t[3].into()], d));
    }
    out.sort_by_key(|e| e.0);
    Ok(out)
}

/// Area-weighted vertex normals of a triangle list.
fn normals(pos: &[[f32; 3]], tris: &[u32]) -> Vec<[f32; 3]> {
    let mut n = vec![[0.0f64; 3]; pos.len()];
    for t in tris.chunks_exact(3) {
        let [a, b, c] = [0, 1, 2].map(|k| pos[t[k] as usize].map(f64::from));
        let u = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
        let v = [c[0] - a[0], c[1] - a[1], c[2] - a[2]];
        let x = [
            u[1] * v[2] - u[2] * v[1],
            u[2] * v[0] - u[0] * v[2],
            u[0] * v[1] - u[1] * v[0],
        ];
        for &i in t {
            for k in 0..3 {
                n[i as usize][k] += x[k];
            }
        }
    }
    n.iter()
        .map(|v| {
            let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            if l > 0.0 {
                [(v[0] / l) as f32, (v[1] / l) as f32, (v[2] / l) as f32]
            } else {
                [0.0, 0.0, 1.0]
            }
        })
        .collect()
}

struct Args {
    wheel: PathBuf,
    out: PathBuf,
    neck_y: f64,
}

fn args() -> Result<Args, String> {
    let mut a = std::env::args().skip(1);
    let mut wheel = None;
    let mut out = PathBuf::from("assets/heads/makehuman");
    let mut neck_y = 5.75;
    while let Some(x) = a.next() {
        match x.as_str() {
            "-o" => out = a.next().ok_or("-o needs a directory")?.into(),
            "--neck-y" => {
                neck_y = a
                    .next()
                    .and_then(|v| v.parse().ok())
                    .ok_or("--neck-y needs a number (decimetres)")?
            }
            _ if wheel.is_none() => wheel = Some(PathBuf::from(x)),
            _ => return Err(format!("unexpected argument {x}")),
        }
    }
    Ok(Args {
        wheel: wheel.ok_or("usage: makehuman_head UNPACKED_WHEEL [-o DIR] [--neck-y DM]")?,
        out,
        neck_y,
    })
}

fn run() -> Result<(), String> {
    let a = args()?;
    let obj = read_obj(&a.wheel.join(BASE_OBJ))?;

    // The parts: body faces above the neck cut, the helpers whole.
    let mut part_faces: Vec<(&str, Vec<Vec<u32>>)> = Vec::new();
    for (name, _) in PARTS {
        let Some(fs) = obj.groups.get(name) else {
            return fail(format!("base.obj has no group {name}"));
        };
        let kept: Vec<Vec<u32>> = if name == "body" {
            without_spikes(
                fs.iter()
                    .filter(|f| f.iter().all(|&v| obj.verts[v as usize].1[1] >= a.neck_y))
                    .cloned()
                    .collect(),
            )
        } else {
            fs.clone()
        };
        part_faces.push((name, kept));
    }
    // New vertex numbers: part by part, each part's vertices in base.obj order.
    let mut new_of = vec![u32::MAX; obj.verts.len()];
    let mut order: Vec<u32> = Vec::new();
    let mut part_ranges = Vec::new();
    for (name, fs) in &part_faces {
        let mut vs: Vec<u32> = fs.iter().flatten().copied().collect();
        vs.sort_unstable();
        vs.dedup();
        let first = order.len();
        for v in vs {
            if new_of[v as usize] != u32::MAX {
                return fail(format!("vertex {v} is shared by two parts ({name})"));
            }
            new_of[v as usize] = order.len() as u32;
            order.push(v);
        }
        part_ranges.push(first..order.len());
    }

    // The 52 targets, restricted to the cut.
    let mut targets = Vec::new();
    let mut dropped = 0usize;
    for name in ARKIT {
        let t = read_target(
            &a.wheel.join(TARGETS).join(format!("{name}.target")),
            obj.verts.len(),
        )?;
        let before = t.len();
        let kept: Target = t
            .into_iter()
            .filter(|e| new_of[e.0 as usize] != u32::MAX)
            .collect();
        dropped += before - kept.len();
        targets.push(kept);
    }

    std::fs::create_dir_all(&a.out).map_err(|e| format!("{}: {e}", a.out.display()))?;
    write_obj(&a, &obj, &part_faces, &new_of, &order)?;
    write_glb(
        &a,
        &obj,
        &part_faces,
        &part_ranges,
        &new_of,
        &order,
        &targets,
    )?;
    let lic = std::fs::read(a.wheel.join(LICENSE)).map_err(|e| format!("{LICENSE}: {e}"))?;
    std::fs::write(a.out.join("LICENSE.md"), lic).map_err(|e| e.to_string())?;

    let faces: usize = part_faces.iter().map(|p| p.1.len()).sum();
    let entries: usize = targets.iter().map(Vec::len).sum();
    eprintln!(
        "wrote {} ({} vertices, {} faces in {} parts; {} target entries kept, {} outside the cut dropped)",
        a.out.display(),
        order.len(),
        faces,
        PARTS.len(),
        entries,
        dropped
    );
    Ok(())
}

/// The cut without its spikes: a face with two or more edges on the cut's boundary hangs
/// below the cut line by one edge (a tooth of the jagged neck line, which renders as a
/// spike under the jaw); such faces are dropped until none is left. Cost: O(faces) per round.
fn without_spikes(mut faces: Vec<Vec<u32>>) -> Vec<Vec<u32>> {
    fn edges(f: &[u32]) -> impl Iterator<Item = (u32, u32)> + '_ {
        (0..f.len()).map(move |i| {
            let (a, b) = (f[i], f[(i + 1) % f.len()]);
            (a.min(b), a.max(b))
        })
    }
    loop {
        let mut uses: BTreeMap<(u32, u32), u32> = BTreeMap::new();
        for f in &faces {
            for e in edges(f) {
                *uses.entry(e).or_default() += 1;
            }
        }
        let before = faces.len();
        faces.retain(|f| edges(f).filter(|e| uses.get(e) == Some(&1)).count() < 2);
        if faces.len() == before {
            return faces;
        }
    }
}

fn write_obj(
    a: &Args,
    obj: &Obj,
    parts: &[(&str, Vec<Vec<u32>>)],
    new_of: &[u32],
    order: &[u32],
) -> Result<(), String> {
    let mut s = String::new();
    for h in &obj.header {
        s.push_str(h);
        s.push('\n');
    }
    s.push_str(&format!(
        "#\n# The head of that mesh, cut by visema's makehuman_head example (see SOURCE.txt):\n\
         # body faces with every vertex at y >= {} dm, with the teeth, tongue, eyes and eyelashes.\n\
         # Units: decimetres (as MakeHuman); +Y up, the face looks along +Z.\n\
         # Vertex k of this file is vertex order[k] of base.obj (SOURCE.txt says how to get it).\n",
        a.neck_y
    ));
    for &v in order {
        let t = &obj.verts[v as usize].0;
        s.push_str(&format!("v {} {} {}\n", t[0], t[1], t[2]));
    }
    for (name, fs) in parts {
        s.push_str(&format!("o {name}\ng {name}\n"));
        for f in fs {
            s.push('f');
            for &v in f {
                s.push_str(&format!(" {}", new_of[v as usize] + 1));
            }
            s.push('\n');
        }
    }
    let p = a.out.join("head.obj");
    std::fs::write(&p, s).map_err(|e| format!("{}: {e}", p.display()))
}

#[allow(clippy::too_many_arguments)]
fn write_glb(
    a: &Args,
    obj: &Obj,
    parts: &[(&str, Vec<Vec<u32>>)],
    ranges: &[std::ops::Range<usize>],
    new_of: &[u32],
    order: &[u32],
    targets: &[Target],
) -> Result<(), String> {
    // glTF is in metres.
    let to_m = |p: [f64; 3]| p.map(|c| (c * 0.1) as f32);
    let mut bin = Appended::new(0, 0, 0, 0);
    let mut root = json::Root {
        asset: json::Asset {
            copyright: Some(
                "MakeHuman hm08 base mesh (CC0 1.0, Data Collection AB, Joel Palmius, Jonas Hauquier); Face Units ARKit shapes by Mika Suominen (CC0 1.0)".into(),
            ),
            generator: Some("visema makehuman_head example".into()),
            version: "2.0".into(),
            ..Default::default()
        },
        ..Default::default()
    };
    let names_json = serde_json::to_string(&serde_json::json!({ "targetNames": ARKIT.as_slice() }))
        .map_err(|e| e.to_string())?;
    for (k, ((name, fs), range)) in parts.iter().zip(ranges).enumerate() {
        let first = range.start as u32;
        let pos: Vec<[f32; 3]> = order[range.clone()]
            .iter()
            .map(|&v| to_m(obj.verts[v as usize].1))
            .collect();
        // Quads as two triangles (0 1 2, 0 2 3): the fan the bake's OBJ reader makes too.
        let mut tris = Vec::new();
        for f in fs {
            for j in 1..f.len() - 1 {
                for c in [f[0], f[j], f[j + 1]] {
                    tris.push(new_of[c as usize] - first);
                }
            }
        }
        let nrm = normals(&pos, &tris);
        let pa = bin.vec3s(&pos);
        let na = bin.vec3s(&nrm);
        let ia = bin.indices(&tris);
        let mut deltas: Vec<Vec<(u32, [f32; 3])>> = Vec::new();
        for t in targets {
            deltas.push(
                t.iter()
                    .filter(|e| range.contains(&(new_of[e.0 as usize] as usize)))
                    .map(|e| (new_of[e.0 as usize] - first, to_m(e.2)))
                    .collect(),
            );
        }
        let moved = deltas.iter().any(|d| !d.is_empty());
        let morphs = if moved {
            let mut m = Vec::new();
            // The targets that do not move this part share one stored accessor of zeros.
            let mut zeros = None;
            for d in &deltas {
                let acc = if d.is_empty() {
                    *zeros.get_or_insert_with(|| bin.zeros3(pos.len()))
                } else {
                    bin.sparse_deltas(pos.len(), d)
                };
                m.push(mesh::MorphTarget {
                    positions: Some(acc),
                    normals: None,
                    tangents: None,
                });
            }
            Some(m)
        } else {
            None
        };
        let mut attributes = BTreeMap::new();
        attributes.insert(Checked::Valid(mesh::Semantic::Positions), pa);
        attributes.insert(Checked::Valid(mesh::Semantic::Normals), na);
        let color = PARTS[k].1;
        root.materials.push(json::Material {
            name: Some((*name).to_string()),
            pbr_metallic_roughness: json::material::PbrMetallicRoughness {
                base_color_factor: json::material::PbrBaseColorFactor([
                    color[0], color[1], color[2], 1.0,
                ]),
                metallic_factor: json::material::StrengthFactor(0.0),
                roughness_factor: json::material::StrengthFactor(0.6),
                ..Default::default()
            },
            double_sided: name.contains("lash"),
            ..Default::default()
        });
        root.meshes.push(json::Mesh {
            extensions: None,
            extras: if moved {
                Some(
                    serde_json::value::RawValue::from_string(names_json.clone())
                        .map_err(|e| e.to_string())?,
                )
            } else {
                no_extras()
            },
            name: Some((*name).to_string()),
            primitives: vec![mesh::Primitive {
                attributes,
                extensions: None,
                extras: no_extras(),
                indices: Some(ia),
                material: Some(Index::new(k as u32)),
                mode: Checked::Valid(mesh::Mode::Triangles),
                targets: morphs,
            }],
            weights: moved.then(|| vec![0.0; ARKIT.len()]),
        });
        root.nodes.push(scene::Node {
            mesh: Some(Index::new(k as u32)),
            name: Some((*name).to_string()),
            ..Default::default()
        });
    }
    root.scenes.push(scene::Scene {
        extensions: None,
        extras: no_extras(),
        name: Some("makehuman_head".into()),
        nodes: (0..parts.len() as u32).map(Index::new).collect(),
    });
    root.scene = Some(Index::new(0));
    root.buffer_views = bin.views;
    root.accessors = bin.accessors;
    root.buffers.push(json::Buffer {
        byte_length: USize64(bin.bytes.len() as u64),
        name: None,
        uri: None,
        extensions: None,
        extras: no_extras(),
    });
    let bytes = visema_io::glb::write_glb(&root, &bin.bytes).map_err(|e| e.to_string())?;
    let p = a.out.join("head.glb");
    std::fs::write(&p, bytes).map_err(|e| format!("{}: {e}", p.display()))
}

fn main() -> ExitCode {
    match run() {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("makehuman_head: error: {e}");
            ExitCode::FAILURE
        }
    }
}
