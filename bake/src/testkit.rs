//! Small hand-made stage inputs for the unit tests (head frame, mm): a head 230 mm tall, a
//! straight mouth line at z = 0 on the midline x = 0, and lips 8 mm above and below it.

use glam::{Mat3, Vec3};

use crate::frame::{FrameChoice, Unit};
use crate::landmarks::{Found, Landmark, Midline};
use crate::mouthline::{LinePoint, MouthLine};

/// Asserts that one of a stage's `warnings` says `needle`.
#[track_caller]
pub fn assert_warned(warnings: &[String], needle: &str) {
    assert!(
        warnings.iter().any(|w| w.contains(needle)),
        "no warning says {needle:?}: {warnings:?}"
    );
}

/// The region spheroids of a mouth 48 mm wide with lips 8 mm high, corners 10 mm back, the
/// subnasale 14 mm above, the sulcus 18 mm below, the nose tip 30 mm above and the chin 45 mm
/// below.
pub fn spheroids() -> crate::regions::Spheroids {
    crate::regions::Spheroids::size(&crate::regions::MouthMeasures {
        half_width: 24.0,
        h_up: 8.0,
        h_down: 8.0,
        corner_depth: 10.0,
        subnasale: Some(14.0),
        sulcus: Some(18.0),
        nose: Some(30.0),
        chin: 45.0,
    })
}

/// Working coordinates are the mesh's (identity rotation, millimetres, origin at zero).
pub fn frame() -> FrameChoice {
    FrameChoice {
        rotation: Mat3::IDENTITY,
        mm_per_unit: 1.0,
        unit: Unit::Mm,
        unit_inferred: false,
        provisional_origin: Vec3::ZERO,
        head_height_mm: 230.0,
        warnings: Vec::new(),
    }
}

/// A straight mouth line at y = z = 0 from `-half_width` to `half_width`, one point per mm.
pub fn line(half_width: f32) -> MouthLine {
    let n = (2.0 * half_width).round() as usize;
    let points = (0..=n)
        .map(|k| LinePoint {
            x: -half_width + k as f32 * (2.0 * half_width / n as f32),
            y: 0.0,
            z: 0.0,
            prominence: 2.0,
            gap: 0.5,
        })
        .collect();
    MouthLine::from_points(points, 0.0, half_width, Vec::new())
}

fn landmark(name: &'static str, p: [f32; 3]) -> Landmark {
    Landmark {
        name,
        point: Vec3::from(p),
        method: "test".to_string(),
        confidence: crate::landmarks::Confidence::High,
    }
}

/// P1 8 mm above the line, P3 8 mm below, the chin 45 mm below, the TMJ 70 mm behind.
pub fn found() -> Found {
    Found {
        midline: Midline {
            x_mid: 0.0,
            z_mouth: 0.0,
            level: 0.0,
            prominence: 2.0,
            nose_tip: Some(Vec3::new(0.0, 15.0, 30.0)),
            z_subnasale: Some(14.0),
            z_sulcus: Some(-18.0),
        },
        p1: landmark("p1", [0.0, 1.0, 8.0]),
        p3: landmark("p3", [0.0, 1.0, -8.0]),
        p4: landmark("p4", [0.0, 0.0, -45.0]),
        tmj: landmark("tmj", [0.0, -70.0, 10.0]),
        p2_file: None,
    }
}

/// `m.obj`: two parts, a quad `a` (vertices 0..4, triangles 0 and 1) and a triangle `b`
/// (vertices 4..7, triangle 2).
pub fn two_parts() -> crate::SourceMesh {
    let obj = b"o a\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n\
                o b\nv 0 0 1\nv 1 0 1\nv 0 1 1\nf 5 6 7\n";
    crate::load_mesh_bytes(obj, crate::MeshFormat::Obj, "m.obj", None).expect("two parts")
}

/// A mesh of `positions` and `indices` whose parts have the given (vertex, triangle) counts in
/// order, all skin, with +z normals.
pub fn mesh(
    positions: Vec<[f32; 3]>,
    indices: Vec<u32>,
    parts: &[(u32, u32)],
) -> crate::SourceMesh {
    use crate::roles::{NameSource, PartName};
    let (mut v, mut i) = (0, 0);
    let parts = parts
        .iter()
        .enumerate()
        .map(|(k, &(nv, nt))| {
            let name = format!("part{k}");
            let p = crate::load::Part {
                names: vec![PartName::new(NameSource::Object, &name)],
                name,
                role: visema_formats::pack::Role::Skin,
                teeth_side_unknown: false,
                first_vertex: v,
                vertex_count: nv,
                first_index: i,
                index_count: 3 * nt,
            };
            v += nv;
            i += 3 * nt;
            p
        })
        .collect();
    crate::SourceMesh {
        name: "test.obj".to_string(),
        format: crate::MeshFormat::Obj,
        normals: vec![[0.0, 0.0, 1.0]; positions.len()],
        positions,
        uvs: None,
        indices,
        parts,
        sha256: [0; 32],
        warnings: Vec::new(),
    }
}

/// The reference head (`assets/head/reference.glb`) run through the stages up to the cut, as
/// [`crate::bake_with_progress`] runs them: for the unit tests of stages that need a real face.
pub struct Staged {
    /// The loaded mesh.
    pub src: crate::SourceMesh,
    /// The skin.
    pub skin: crate::roles::Skin,
    /// The frame.
    pub fc: FrameChoice,
    /// Working coordinates.
    pub work: Vec<Vec3>,
    /// The skin surface.
    pub surface: crate::surface::Surface,
    /// The landmarks after the trace.
    pub found: Found,
    /// The final mouth line.
    pub line: MouthLine,
    /// The welded skin.
    pub topo: crate::topology::Topology,
    /// The cut.
    pub cut: crate::mouthline::MouthCut,
}

/// The reference head's stages (computed once per test binary).
pub fn reference() -> &'static Staged {
    static STAGED: std::sync::OnceLock<Staged> = std::sync::OnceLock::new();
    STAGED.get_or_init(|| {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../assets/head/reference.glb");
        let src = crate::load_mesh_file(std::path::Path::new(path)).expect("reference head");
        let file = src.name.as_str();
        let (_, skin) = crate::roles::assign(file, &src.parts, &[]).unwrap();
        let hints = crate::BakeOptions::default().frame_hints(src.format);
        let fc = crate::frame::choose(file, &src.positions, &skin.vertices, &hints).unwrap();
        let work = crate::frame::working(file, &fc, &src.positions).unwrap();
        let tris = &skin.triangles;
        let surface = crate::surface::Surface::of_skin(file, &work, &src.indices, tris).unwrap();
        let found = crate::landmarks::find(file, &surface, &fc, None).unwrap();
        let (found, line) = crate::mouth::trace(file, &surface, &fc, None, found).unwrap();
        let topo = crate::topology::Topology::build(&work, &src.indices, tris);
        let mut notes = Vec::new();
        let (line, _) =
            crate::mouth::hole_line(&fc, &found, &topo, &src.indices, tris, line, &mut notes);
        let cut = crate::mouth::cut(&line, &found, &topo, &src.indices, tris, &mut notes);
        Staged {
            skin,
            fc,
            work,
            surface,
            found,
            line,
            topo,
            cut,
            src,
        }
    })
}
