//! The workloads, shared by the criterion benches and the `visema-bench` binary: one reference
//! head at a given triangle count, baked, with the player and the three baselines ready to run
//! frames of the same utterance over the same mesh.

use std::error::Error;
use std::time::Instant;

use visema_bake::{BakeOptions, MeshFormat, SourceMesh, load_mesh_bytes};
use visema_formats::pack::{self, HeadPack};
use visema_headgen::{self as headgen, HeadParams};
use visema_io::glb::gltf_json::mesh::Semantic;
use visema_io::glb::{self, GlbBuilder};
use visema_player::{Interp, Player, Pose, Stream, StreamOptions, VisemeId, builtin_table};

use crate::baselines::{DenseBlendShapes, RigCopy, copy_frame};
use crate::skin_morph::SkinMorph;
use crate::sparse::{ShapeTrack, SparseBlendShapes, SparseState};
use crate::spheroids::{CulledSpheroids, DesktopSpheroids};

/// The triangle counts of the full run (the 10k, 100k and 1M).
pub const SIZES: [usize; 3] = [10_000, 100_000, 1_000_000];
/// The triangle counts of `--quick`.
pub const QUICK_SIZES: [usize; 2] = [10_000, 100_000];

/// The sizes the criterion benches run: `VISEMA_BENCH_SIZES` (triangle counts, comma
/// separated), else [`SIZES`].
pub fn bench_sizes() -> Vec<usize> {
    std::env::var("VISEMA_BENCH_SIZES")
        .ok()
        .and_then(|v| v.split(',').map(|s| s.trim().parse().ok()).collect())
        .unwrap_or_else(|| SIZES.to_vec())
}

/// Number of morph targets of the dense blend-shape baseline (one per viseme, as blend-shape
/// lip-sync rigs have).
pub const DENSE_TARGETS: usize = 15;

/// Frames per second at which the utterance is sampled.
pub const FPS: f64 = 60.0;

/// The utterance every workload plays (pt-BR canonical phones and durations in seconds):
/// "papai e mamãe só fichá-la", chosen for its bilabial closures, rounding and jaw opening.
pub const UTTERANCE: &[(&str, f64)] = &[
    ("_", 0.15),
    ("p", 0.08),
    ("a", 0.14),
    ("p", 0.08),
    ("a", 0.12),
    ("j", 0.06),
    ("i", 0.10),
    ("m", 0.08),
    ("a", 0.12),
    ("m", 0.08),
    ("ɐ̃", 0.12),
    ("j", 0.06),
    ("s", 0.10),
    ("ɔ", 0.14),
    ("f", 0.09),
    ("i", 0.10),
    ("ʃ", 0.10),
    ("a", 0.12),
    ("l", 0.07),
    ("a", 0.15),
    ("_", 0.20),
];

/// The utterance as `(phone, start_s, end_s)`.
pub fn utterance() -> Vec<(&'static str, f64, f64)> {
    let mut t = 0.0;
    UTTERANCE
        .iter()
        .map(|&(p, d)| {
            let s = t;
            t += d;
            (p, s, t)
        })
        .collect()
}

/// A boxed error with a message saying which step failed.
pub type BenchError = Box<dyn Error + Send + Sync>;

fn step<T, E: std::fmt::Display>(what: &str, r: Result<T, E>) -> Result<T, BenchError> {
    r.map_err(|e| format!("{what}: {e}").into())
}

/// Writes a .glb holding only positions, normals and indices (one mesh and node per part, named
/// as the generator names them), the "input .glb" the pack size is compared with.
pub fn minimal_glb(head: &headgen::Head) -> Result<Vec<u8>, BenchError> {
    let mut b = GlbBuilder::new("visema-bench");
    let nodes = head
        .parts
        .iter()
        .map(|part| {
            let m = &part.mesh;
            let attributes = [
                (Semantic::Positions, b.attribute(&m.positions, true)),
                (Semantic::Normals, b.attribute(&m.normals, false)),
            ];
            let idx = b.triangle_indices(&m.triangles, m.positions.len(), false);
            b.mesh_node(part.name, vec![glb::triangles(&attributes, idx, None)])
        })
        .collect();
    let scene = b.push(glb::scene(None, nodes));
    b.root_mut().scene = Some(scene);
    step("writing the input .glb", b.finish())
}

/// Bake timings of one run, ms.
#[derive(Clone, Debug, PartialEq)]
pub struct BakeTimes {
    /// Total over the stages (load included).
    pub total_ms: f64,
    /// Per stage, in pipeline order (`load` first, then the bake report's stages).
    pub stages: Vec<(String, f64)>,
}

/// Loads and bakes `glb` once, timing the load and taking the other stages from the bake's
/// report. Returns the bake output too.
pub fn bake_glb(glb: &[u8]) -> Result<(visema_bake::BakeOutput, BakeTimes), BenchError> {
    let t = Instant::now();
    let src: SourceMesh = step(
        "loading the reference head",
        load_mesh_bytes(glb, MeshFormat::Glb, "reference.glb", None),
    )?;
    let load_ms = t.elapsed().as_secs_f64() * 1e3;
    let out = step(
        "baking the reference head",
        visema_bake::bake(&src, &BakeOptions::default()),
    )?;
    let mut stages = vec![("load".to_string(), load_ms)];
    stages.extend(out.report.stages.iter().map(|s| (s.stage.clone(), s.ms)));
    let total_ms = stages.iter().map(|s| s.1).sum();
    Ok((out, BakeTimes { total_ms, stages }))
}

/// One size: the head, its bake, the decoded pack, the player and the baselines.
pub struct Workload {
    /// Triangle count of the generated head.
    pub triangles: usize,
    /// Vertex count.
    pub vertices: usize,
    /// Vertices the rig moves (`rig.vertices.len()`).
    pub affected_vertices: usize,
    /// The input .glb (positions, normals, indices).
    pub glb: Vec<u8>,
    /// The pack's bytes.
    pub pack_bytes: Vec<u8>,
    /// The pack as the player sees it (decoded, quantized).
    pub pack: HeadPack,
    /// The first bake's timings.
    pub bake: BakeTimes,
    /// Largest distance between a source position and its decoded pack position, mm.
    pub max_position_error_mm: f64,
    /// The bound [`pack::position_error_bound`] gives, as a length in mm.
    pub position_error_bound_mm: f64,
    /// The player.
    pub player: Player,
    /// Baseline (a).
    pub dense: DenseBlendShapes,
    /// The spheroids every frame, every vertex, one at a time.
    pub desktop: DesktopSpheroids,
    /// The spheroids every frame, culled and vectorised.
    pub culled: CulledSpheroids,
    /// The rig's runs, copied.
    pub rig_copy: RigCopy,
    /// Sparse blend shapes, one per viseme.
    pub sparse: SparseBlendShapes,
    /// The exported glTF rig on the CPU.
    pub skin: SkinMorph,
    /// Sample times of the utterance, s (60 fps, from 0 to the end of the utterance).
    pub times: Vec<f64>,
}

/// Output buffers and the frame counter of one benchmark loop.
pub struct FrameState {
    /// Positions, mesh frame.
    pub positions: Vec<[f32; 3]>,
    /// Normals, mesh frame.
    pub normals: Vec<[f32; 3]>,
    /// Index of the next frame in [`Workload::times`].
    pub next: usize,
    weights: [f32; DENSE_TARGETS],
    /// The sparse blend shapes' memory of the last frame.
    pub sparse: SparseState,
    shape_weights: [(usize, f32); 2],
}

impl FrameState {
    /// A copy of `other`'s buffers, with its own frame counter and baseline state.
    pub fn clone_buffers(other: &FrameState, w: &Workload) -> FrameState {
        FrameState {
            positions: other.positions.clone(),
            normals: other.normals.clone(),
            ..w.frame_state()
        }
    }
}

impl Workload {
    /// Generates the head at `triangles`, writes its .glb, bakes it, and builds the player and
    /// the baselines. Cost: dominated by the bake (seconds at a million triangles).
    pub fn build(triangles: usize) -> Result<Workload, BenchError> {
        let head = step(
            "generating the reference head",
            headgen::generate(&HeadParams { triangles }),
        )?;
        let glb = minimal_glb(&head)?;
        drop(head);
        let (out, bake) = bake_glb(&glb)?;
        let pack = step("decoding the pack", pack::read(&out.bytes))?;
        let max_position_error_mm = crate::packsize::max_error_mm(&out.pack, &pack);
        let bound = pack::position_error_bound(&out.pack);
        let position_error_bound_mm = bound
            .iter()
            .map(|c| f64::from(*c).powi(2))
            .sum::<f64>()
            .sqrt()
            * f64::from(pack.frame.mm_per_unit);
        let table = step("loading the pt-BR table", builtin_table("pt-BR"))?;
        let player = step("building the player", Player::new(&pack, table))?;
        let dense = dense_from_player(&player)?;
        let sparse = SparseBlendShapes::from_player(&player)?;
        let desktop = DesktopSpheroids::new(&pack, &out.report.regions);
        let end = utterance().last().map_or(0.0, |u| u.2);
        let times = (0..=(end * FPS).ceil() as usize)
            .map(|k| k as f64 / FPS)
            .collect();
        Ok(Workload {
            triangles: pack.mesh.indices.len() / 3,
            vertices: pack.mesh.positions.len(),
            affected_vertices: pack.rig.vertices.len(),
            glb,
            pack_bytes: out.bytes,
            bake,
            max_position_error_mm,
            position_error_bound_mm,
            player,
            dense,
            culled: desktop.culled(),
            desktop,
            rig_copy: RigCopy::new(pack.rig.vertices.iter().map(|v| v.index)),
            sparse,
            skin: SkinMorph::new(&pack),
            times,
            pack,
        })
    }

    /// A finished stream of [`UTTERANCE`], with eq. 9 (`Interp::Hermite`): every target is
    /// reached exactly, so the sparse blend shapes, which cross-fade the visemes' poses, can
    /// reproduce its frames (bench/tests/workloads.rs). The deform's cost per frame is the
    /// same with either trajectory model: only the pose differs.
    pub fn stream(&self) -> Result<Stream, BenchError> {
        let options = StreamOptions {
            interp: Interp::Hermite,
            ..StreamOptions::default()
        };
        step(
            "pushing the utterance",
            self.player.batch(utterance(), options),
        )
    }

    /// Fresh output buffers, initialised from the rest mesh (as an app does once).
    pub fn frame_state(&self) -> FrameState {
        FrameState {
            positions: self.player.rest_positions().to_vec(),
            normals: self.player.rest_normals().to_vec(),
            next: 0,
            weights: [0.0; DENSE_TARGETS],
            sparse: self.sparse.state(),
            shape_weights: [(0, 0.0); 2],
        }
    }

    fn next_time(&self, st: &mut FrameState) -> f64 {
        let t = self.times[st.next % self.times.len()];
        st.next = (st.next + 1) % self.times.len();
        t
    }

    /// One visema frame: the pose at the next frame time, then the deformation into the
    /// buffers. Cost: O(log targets + rig vertices).
    pub fn visema_frame(&self, stream: &Stream, st: &mut FrameState) {
        let t = self.next_time(st);
        let pose = stream.pose_at(t).unwrap_or(Pose::REST);
        // The buffers come from `frame_state`, so the size check cannot fail.
        let _ = self
            .player
            .deform(&pose, &mut st.positions, &mut st.normals);
    }

    /// One frame of baseline (a): 15 dense morph targets blended with weights that change every
    /// frame (all non-zero, as when a viseme track cross-fades; the cost does not depend on
    /// their values). Cost: O(15 × vertices).
    pub fn dense_frame(&self, st: &mut FrameState) {
        let t = self.next_time(st) as f32;
        for (k, w) in st.weights.iter_mut().enumerate() {
            *w = (0.5 + 0.5 * (7.0 * t + k as f32).sin()) / DENSE_TARGETS as f32;
        }
        self.dense
            .frame(&st.weights, &mut st.positions, &mut st.normals);
    }

    /// One frame of baseline (b): the pose, then the spheroids evaluated for every vertex.
    /// Cost: O(vertices) with the region functions per vertex.
    pub fn spheroids_frame(&self, stream: &Stream, st: &mut FrameState) {
        let t = self.next_time(st);
        let pose = stream.pose_at(t).unwrap_or(Pose::REST);
        self.desktop
            .frame(&pose, &mut st.positions, &mut st.normals);
    }

    /// The viseme track of `stream` for the sparse blend shapes.
    pub fn shape_track(&self, stream: &Stream) -> ShapeTrack {
        ShapeTrack::new(&self.player, stream)
    }

    /// One frame of sparse blend shapes: the weights of the (at most two) shapes the
    /// utterance cross-fades at the next frame time, then only those shapes, only where they
    /// move the mesh. Cost: O(log targets + vertices the two shapes move).
    pub fn sparse_frame(&self, stream: &Stream, track: &ShapeTrack, st: &mut FrameState) {
        let t = self.next_time(st);
        track.weights(stream, t, &mut st.shape_weights);
        self.sparse.frame(
            &st.shape_weights,
            &mut st.sparse,
            &mut st.positions,
            &mut st.normals,
        );
    }

    /// One frame of the exported glTF rig evaluated on the CPU: the pose at the next frame
    /// time as the file's morph weights and jaw joint, then morph + skin of the vertices the
    /// file moves. Cost: O(log targets + rig vertices).
    pub fn skin_morph_frame(&self, stream: &Stream, st: &mut FrameState) {
        let t = self.next_time(st);
        let pose = stream.pose_at(t).unwrap_or(Pose::REST);
        let f = self.skin.frame_of(&pose);
        self.skin.frame(&f, &mut st.positions, &mut st.normals);
    }

    /// Copy the rest positions and normals of the rig's vertices, run by run: the least a
    /// player must write. Cost: 24 bytes per rig vertex.
    pub fn rig_copy_frame(&self, st: &mut FrameState) {
        self.rig_copy.frame(
            self.player.rest_positions(),
            self.player.rest_normals(),
            &mut st.positions,
            &mut st.normals,
        );
    }

    /// One frame of the spheroids with a bounding-box cull, vectorised: the pose, then the
    /// region functions and the formula over the chunks of vertices that meet the regions.
    pub fn spheroids_culled_frame(&self, stream: &Stream, st: &mut FrameState) {
        let t = self.next_time(st);
        let pose = stream.pose_at(t).unwrap_or(Pose::REST);
        self.culled.frame(&pose, &mut st.positions, &mut st.normals);
    }

    /// One frame of baseline (c): copy the rest buffers. Cost: 24 bytes per vertex.
    pub fn copy_frame(&self, st: &mut FrameState) {
        copy_frame(
            self.player.rest_positions(),
            self.player.rest_normals(),
            &mut st.positions,
            &mut st.normals,
        );
    }
}

/// The dense baseline with real viseme shapes: 15 visemes spread over the player's table, each
/// posed statically and deformed by the player; the morph target is the difference from rest,
/// stored densely (every vertex, zeros included) as a dense blend-shape rig does.
pub fn dense_from_player(player: &Player) -> Result<DenseBlendShapes, BenchError> {
    let n = player.table().visemes.len();
    if n == 0 {
        return Err("the pt-BR table has no visemes".into());
    }
    let rest_p = player.rest_positions();
    let rest_n = player.rest_normals();
    let mut targets = Vec::with_capacity(DENSE_TARGETS);
    for k in 0..DENSE_TARGETS {
        let index = (k * n / DENSE_TARGETS) as u16;
        let disp = player
            .viseme_targets(VisemeId(index))
            .ok_or("viseme index out of the table")?;
        let pose = player.pose_from_displacements(disp);
        let mut p = rest_p.to_vec();
        let mut q = rest_n.to_vec();
        step("deforming a viseme", player.deform(&pose, &mut p, &mut q))?;
        let sub = |a: &[[f32; 3]], b: &[[f32; 3]]| -> Vec<[f32; 3]> {
            a.iter()
                .zip(b)
                .map(|(x, y)| [x[0] - y[0], x[1] - y[1], x[2] - y[2]])
                .collect()
        };
        targets.push((sub(&p, rest_p), sub(&q, rest_n)));
    }
    Ok(DenseBlendShapes::from_targets(rest_p, rest_n, targets))
}
