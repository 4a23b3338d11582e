//! The results of a run, the table the binary prints and the JSON it writes (the schema of
//! issue 6, field for field).

use std::fmt::Write as _;

use serde_json::{Map, Value, json};

/// Median frame times of one size, ns per frame (positions and normals), under the JSON's
/// `frame_ns` keys.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrameNs {
    /// The player: pose at t + deform of the rig vertices.
    pub visema: f64,
    /// One shape per viseme, sparse, only the shapes with a non-zero weight (two at a time).
    pub sparse_blendshapes: f64,
    /// The exported glTF (sparse morph targets + one jaw joint) on the CPU, fused.
    pub skin_morph: f64,
    /// The spheroids every frame, with a bounding-box cull, vectorised.
    pub spheroids_culled: f64,
    /// Copying exactly the rig's vertices (the least the player must write).
    pub rig_copy: f64,
    /// Copying the whole vertex buffers.
    pub copy: f64,
    /// Upper bound: 15 dense morph targets, all weights non-zero.
    pub dense_blendshapes: f64,
    /// Upper bound: the spheroids evaluated for every vertex, one at a time.
    pub spheroids_per_frame: f64,
}

impl FrameNs {
    /// `(JSON key, value)` in table order.
    pub fn entries(&self) -> [(&'static str, f64); 8] {
        [
            ("visema", self.visema),
            ("sparse_blendshapes", self.sparse_blendshapes),
            ("skin_morph", self.skin_morph),
            ("spheroids_culled", self.spheroids_culled),
            ("rig_copy", self.rig_copy),
            ("copy", self.copy),
            ("dense_blendshapes", self.dense_blendshapes),
            ("spheroids_per_frame", self.spheroids_per_frame),
        ]
    }
}

/// The runtime's size for wasm32: built (bytes), skipped (the target cannot be installed, or
/// `--no-wasm`) or failed (the build or its smoke test failed: the run fails).
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Wasm {
    /// Built and working: the module's size, bytes.
    Built(u64),
    /// Not measured, and why.
    Skipped(String),
    /// The build or the smoke test failed, and why.
    Failed(String),
}

/// One of a run's frame times.
type Pick = fn(&FrameNs) -> f64;

/// Everything measured at one size.
#[derive(Clone, Debug, PartialEq)]
pub struct SizeResult {
    /// Triangles of the pack's mesh.
    pub triangles: usize,
    /// Vertices.
    pub vertices: usize,
    /// Rig vertices.
    pub affected_vertices: usize,
    /// Frame times.
    pub frame_ns: FrameNs,
    /// Bake total, ms (load included).
    pub bake_total_ms: f64,
    /// Bake stages in pipeline order, ms.
    pub bake_stages: Vec<(String, f64)>,
    /// Pack size, bytes.
    pub pack_bytes: usize,
    /// Size of the rig section, bytes.
    pub rig_bytes: usize,
    /// Input .glb size (positions, normals, indices), bytes.
    pub glb_bytes: usize,
    /// Largest quantization error of a position, mm.
    pub max_position_error_mm: f64,
    /// The pack beside gltfpack, and its decode time.
    pub pack: crate::packsize::PackMeasure,
}

/// The whole run.
#[derive(Clone, Debug, PartialEq)]
pub struct Results {
    /// Per size, ascending.
    pub sizes: Vec<SizeResult>,
    /// Triangle count at which memory was measured.
    pub memory_triangles: usize,
    /// Allocations per frame (must be 0).
    pub allocations_per_frame: usize,
    /// Steady heap, bytes.
    pub steady_heap_bytes: usize,
    /// Peak heap, bytes.
    pub peak_heap_bytes: usize,
    /// Peak heap inside `Player::from_bytes`, bytes.
    pub load_peak_heap_bytes: usize,
    /// Peak heap of `pack::read` + `Player::new` (the alternative), bytes.
    pub read_then_new_peak_heap_bytes: usize,
    /// The pack size at `memory_triangles`, bytes.
    pub memory_pack_bytes: usize,
    /// The wasm runtime's size, or why it was not measured.
    pub wasm: Wasm,
    /// The web page's costs (`web/measure.mjs`), or why they were not measured.
    pub page: crate::web::Page,
    /// What the frame times measure (the thread's CPU time or the wall clock).
    pub clock: String,
    /// What the machine is (one line), for the table's header.
    pub machine: String,
    /// The command line that made the run.
    pub command: String,
    /// Extra lines printed under the table (not in the JSON).
    pub notes: Vec<String>,
    /// `gltfpack -v`, or why gltfpack was not run.
    pub gltfpack: Result<String, String>,
    /// The MediaPipe face through the bake and gltfpack (`None` when not run).
    pub mediapipe: Option<crate::packsize::MeshResult>,
}

/// The goals of issues 6 and 10.
pub mod goals {
    /// At 100k triangles, visema at most this many times the sparse blend shapes' frame.
    pub const VS_SPARSE: f64 = 1.0;
    /// ... at most this many times the CPU evaluation of the exported glTF rig.
    pub const VS_SKIN_MORPH: f64 = 1.0;
    /// ... at most this many times the copy of the rig's vertices.
    pub const VS_RIG_COPY: f64 = 1.5;
    /// At 100k triangles, visema at least this many times faster than dense blend shapes.
    pub const VS_DENSE: f64 = 10.0;
    /// ... than the spheroids evaluated every frame.
    pub const VS_SPHEROIDS: f64 = 5.0;
    /// ... and at most this many times the copy.
    pub const VS_COPY: f64 = 2.0;
    /// The triangle count the frame goals are stated at.
    pub const FRAME_AT: usize = 100_000;
    /// 1M-triangle bake under this, ms.
    pub const BAKE_1M_MS: f64 = 5000.0;
    /// Pack at most this fraction of the .glb.
    pub const PACK_RATIO: f64 = 0.5;
    /// Wasm under this, bytes (150 KB).
    pub const WASM_BYTES: u64 = 150 * 1024;
}

/// One goal and whether this run met it.
#[derive(Clone, Debug, PartialEq)]
pub struct Goal {
    /// What the goal is.
    pub text: String,
    /// The measured value, in words.
    pub measured: String,
    /// `Some(true)` met, `Some(false)` missed, `None` not measured in this run.
    pub met: Option<bool>,
}

fn nearest(sizes: &[SizeResult], triangles: usize) -> Option<&SizeResult> {
    // The generator lands within a few percent of the requested count.
    sizes
        .iter()
        .find(|s| (s.triangles as f64 / triangles as f64 - 1.0).abs() < 0.2)
}

impl Results {
    /// The goals with this run's values.
    pub fn goals(&self) -> Vec<Goal> {
        let mut g = Vec::new();
        let at = nearest(&self.sizes, goals::FRAME_AT);
        // visema's frame over the baseline's (`over`), or the baseline's over visema's.
        let ratio = |f: fn(&FrameNs) -> f64, over: bool| {
            at.map(|s| {
                let (v, b) = (s.frame_ns.visema, f(&s.frame_ns));
                if over { v / b } else { b / v }
            })
        };
        let mut at_most = |text: String, f: fn(&FrameNs) -> f64, limit: f64, what: &str| {
            let r = ratio(f, true);
            g.push(Goal {
                text,
                measured: r.map_or("not run".into(), |r| format!("visema = {r:.2}× {what}")),
                met: r.map(|r| r <= limit),
            });
        };
        at_most(
            "100k: visema no slower than sparse blend shapes".into(),
            |f| f.sparse_blendshapes,
            goals::VS_SPARSE,
            "sparse_blendshapes",
        );
        at_most(
            "100k: visema no slower than the exported glTF rig on the CPU".into(),
            |f| f.skin_morph,
            goals::VS_SKIN_MORPH,
            "skin_morph",
        );
        at_most(
            format!(
                "100k: visema within {}× of copying the rig's vertices",
                goals::VS_RIG_COPY
            ),
            |f| f.rig_copy,
            goals::VS_RIG_COPY,
            "rig_copy",
        );
        at_most(
            format!("100k: visema within {}× of the buffer copy", goals::VS_COPY),
            |f| f.copy,
            goals::VS_COPY,
            "copy",
        );
        // The upper bounds: visema at least `limit` times faster than the baseline.
        for (what, f, limit) in [
            (
                "dense blend shapes",
                (|f| f.dense_blendshapes) as fn(&FrameNs) -> f64,
                goals::VS_DENSE,
            ),
            (
                "spheroids per frame",
                |f| f.spheroids_per_frame,
                goals::VS_SPHEROIDS,
            ),
        ] {
            let r = ratio(f, false);
            g.push(Goal {
                text: format!("100k: visema ≥ {limit}× faster than {what} (upper bound)"),
                measured: r.map_or("not run".into(), |r| format!("{r:.1}×")),
                met: r.map(|r| r >= limit),
            });
        }
        let b = nearest(&self.sizes, 1_000_000).map(|s| s.bake_total_ms);
        g.push(Goal {
            text: "1M-triangle bake under 5 s (2 cores)".into(),
            measured: b.map_or("not run (full run only)".into(), |b| {
                format!("{:.2} s", b / 1e3)
            }),
            met: b.map(|b| b < goals::BAKE_1M_MS),
        });
        let worst = self
            .sizes
            .iter()
            .map(|s| s.pack_bytes as f64 / s.glb_bytes as f64)
            .fold(None, |m: Option<f64>, r| Some(m.map_or(r, |m| m.max(r))));
        g.push(Goal {
            text: "pack at most half the .glb (every size)".into(),
            measured: worst.map_or("not run".into(), |r| format!("largest ratio {r:.3}")),
            met: worst.map(|r| r <= goals::PACK_RATIO),
        });
        let no_larger = self
            .sizes
            .iter()
            .map(|s| crate::packsize::met(s.pack_bytes, &s.pack))
            .chain(
                self.mediapipe
                    .iter()
                    .map(|m| crate::packsize::met(m.pack_bytes, &m.pack)),
            )
            .collect::<Option<Vec<bool>>>();
        g.push(Goal {
            text:
                "pack (mesh + rig) no larger than gltfpack -cc of the mesh (every size, MediaPipe)"
                    .into(),
            measured: match &self.gltfpack {
                Ok(v) => crate::packsize::worst(&self.sizes, self.mediapipe.as_ref(), v),
                Err(why) => format!("skipped: {why}"),
            },
            met: no_larger.map(|v| v.iter().all(|&m| m)),
        });
        g.push(Goal {
            text: "0 heap allocations per frame".into(),
            measured: format!("{}", self.allocations_per_frame),
            met: Some(self.allocations_per_frame == 0),
        });
        g.push(Goal {
            text: "wasm runtime under 150 KB".into(),
            measured: match &self.wasm {
                Wasm::Built(b) => format!("{:.1} KB", *b as f64 / 1024.0),
                Wasm::Skipped(why) => format!("skipped: {why}"),
                Wasm::Failed(why) => format!("**failed**: {why}"),
            },
            met: match &self.wasm {
                Wasm::Built(b) => Some(*b < goals::WASM_BYTES),
                Wasm::Skipped(_) => None,
                Wasm::Failed(_) => Some(false),
            },
        });
        g
    }

    /// Whether the run itself failed (a failed wasm build or smoke test, or a failed page
    /// measurement): the binary exits non-zero after writing its results.
    pub fn failed(&self) -> bool {
        matches!(self.wasm, Wasm::Failed(_)) || matches!(self.page, crate::web::Page::Failed(_))
    }

    /// The JSON of issue 6: `{"sizes": [...], "allocations_per_frame", "steady_heap_bytes",
    /// "peak_heap_bytes", "wasm_bytes", "wasm"}`, with the load's peaks (issue 13:
    /// `load_peak_heap_bytes` of `Player::from_bytes`, `read_then_new_peak_heap_bytes` of the
    /// alternative) beside the pack they loaded (`memory_pack_bytes`); `wasm_bytes` is `null` unless the module was
    /// built, and `wasm` says `"built"`, `"skipped: ..."` or `"failed: ..."`; `frame_ns` has
    /// the keys of [`FrameNs::entries`], `clock` what they measure. Times are rounded to
    /// 0.1 ns / 0.001 ms, the error to 1e-6 mm.
    pub fn to_json(&self) -> Value {
        let round = |x: f64, k: f64| (x * k).round() / k;
        let sizes: Vec<Value> = self
            .sizes
            .iter()
            .map(|s| {
                let mut stages = Map::new();
                for (name, ms) in &s.bake_stages {
                    stages.insert(name.clone(), json!(round(*ms, 1e3)));
                }
                let mut entry = json!({
                    "triangles": s.triangles,
                    "vertices": s.vertices,
                    "affected_vertices": s.affected_vertices,
                    "frame_ns": s
                        .frame_ns
                        .entries()
                        .iter()
                        .map(|&(k, v)| (k.to_string(), json!(round(v, 10.0))))
                        .collect::<Map<String, Value>>(),
                    "bake_ms": {"total": round(s.bake_total_ms, 1e3), "stages": stages},
                    "pack_bytes": s.pack_bytes,
                    "glb_bytes": s.glb_bytes,
                    "max_position_error_mm": round(s.max_position_error_mm, 1e6),
                });
                merge(&mut entry, crate::packsize::json(&s.pack));
                entry
            })
            .collect();
        json!({
            "sizes": sizes,
            "allocations_per_frame": self.allocations_per_frame,
            "steady_heap_bytes": self.steady_heap_bytes,
            "peak_heap_bytes": self.peak_heap_bytes,
            "load_peak_heap_bytes": self.load_peak_heap_bytes,
            "read_then_new_peak_heap_bytes": self.read_then_new_peak_heap_bytes,
            "memory_pack_bytes": self.memory_pack_bytes,
            "wasm_bytes": match &self.wasm {
                Wasm::Built(b) => Some(*b),
                _ => None,
            },
            "wasm": match &self.wasm {
                Wasm::Built(_) => "built".to_string(),
                Wasm::Skipped(why) => format!("skipped: {why}"),
                Wasm::Failed(why) => format!("failed: {why}"),
            },
            "clock": self.clock,
            "web": match &self.page {
                crate::web::Page::Measured(v) => v.clone(),
                crate::web::Page::Skipped(why) => json!(format!("skipped: {why}")),
                crate::web::Page::Failed(why) => json!(format!("failed: {why}")),
            },
            "gltfpack_version": self.gltfpack.as_ref().ok(),
            "mediapipe": self.mediapipe.as_ref().map(|m| {
                let mut e = json!({
                    "triangles": m.triangles, "vertices": m.vertices,
                    "affected_vertices": m.affected_vertices, "glb_bytes": m.glb_bytes,
                    "pack_bytes": m.pack_bytes,
                    "max_position_error_mm": round(m.max_position_error_mm, 1e6),
                });
                merge(&mut e, crate::packsize::json(&m.pack));
                e
            }),
        })
    }

    /// The table (Markdown, so it can go into the README as is), with ratios and goals.
    pub fn table(&self) -> String {
        let mut t = String::new();
        let heads: Vec<String> = self.sizes.iter().map(|s| short(s.triangles)).collect();
        let _ = writeln!(t, "| | {} |", heads.join(" | "));
        let _ = writeln!(t, "|---|{}", "---:|".repeat(self.sizes.len()));
        let mut row = |name: &str, f: &dyn Fn(&SizeResult) -> String| {
            let cells: Vec<String> = self.sizes.iter().map(f).collect();
            let _ = writeln!(t, "| {name} | {} |", cells.join(" | "));
        };
        row("triangles", &|s| s.triangles.to_string());
        row("vertices", &|s| s.vertices.to_string());
        row("affected (rig) vertices", &|s| {
            format!(
                "{} ({:.1} %)",
                s.affected_vertices,
                pct(s.affected_vertices, s.vertices)
            )
        });
        row("**frame, visema** (pose + deform)", &|s| {
            us(s.frame_ns.visema)
        });
        let vs = |name: &'static str, f: fn(&FrameNs) -> f64| {
            move |s: &SizeResult| {
                format!(
                    "{} (visema = **{:.2}×** {name})",
                    us(f(&s.frame_ns)),
                    s.frame_ns.visema / f(&s.frame_ns)
                )
            }
        };
        let baselines: [(&str, &'static str, Pick); 5] = [
            (
                "frame, sparse blend shapes (one per viseme, 2 at a time)",
                "sparse",
                |f| f.sparse_blendshapes,
            ),
            (
                "frame, exported glTF rig on the CPU (skin + morph)",
                "skin_morph",
                |f| f.skin_morph,
            ),
            ("frame, spheroids culled and vectorised", "culled", |f| {
                f.spheroids_culled
            }),
            ("frame, copy of the rig's vertices", "rig_copy", |f| {
                f.rig_copy
            }),
            ("frame, copy of the whole buffers", "copy", |f| f.copy),
        ];
        for (label, name, f) in baselines {
            row(label, &vs(name, f));
        }
        row("frame, upper bound: 15 dense blend shapes", &|s| {
            format!(
                "{} = **{:.1}×** visema",
                us(s.frame_ns.dense_blendshapes),
                s.frame_ns.dense_blendshapes / s.frame_ns.visema
            )
        });
        row("frame, upper bound: spheroids, every vertex", &|s| {
            format!(
                "{} = **{:.1}×** visema",
                us(s.frame_ns.spheroids_per_frame),
                s.frame_ns.spheroids_per_frame / s.frame_ns.visema
            )
        });
        row("**bake total**", &|s| format!("{:.0} ms", s.bake_total_ms));
        let mut names: Vec<String> = Vec::new();
        for s in &self.sizes {
            for (n, _) in &s.bake_stages {
                if !names.contains(n) {
                    names.push(n.clone());
                }
            }
        }
        for n in &names {
            row(&format!("bake: {n}"), &|s| {
                s.bake_stages
                    .iter()
                    .find(|x| &x.0 == n)
                    .map_or("-".into(), |x| format!("{:.0} ms", x.1))
            });
        }
        row("input .glb (pos, nrm, idx)", &|s| kb(s.glb_bytes));
        row("**pack**", &|s| {
            format!(
                "{} = **{:.2}×** the .glb",
                kb(s.pack_bytes),
                s.pack_bytes as f64 / s.glb_bytes as f64
            )
        });
        let packs: Vec<_> = self.sizes.iter().map(|s| (s.pack_bytes, &s.pack)).collect();
        for (name, cells) in crate::packsize::rows(&packs) {
            let _ = writeln!(t, "| {name} | {} |", cells.join(" | "));
        }
        let mut row = |name: &str, f: &dyn Fn(&SizeResult) -> String| {
            let cells: Vec<String> = self.sizes.iter().map(f).collect();
            let _ = writeln!(t, "| {name} | {} |", cells.join(" | "));
        };
        row("rig bytes per affected vertex", &|s| {
            format!(
                "{:.1}",
                s.rig_bytes as f64 / s.affected_vertices.max(1) as f64
            )
        });
        row("max position error", &|s| {
            format!("{:.4} mm", s.max_position_error_mm)
        });
        let _ = writeln!(t);
        let _ = writeln!(
            t,
            "Memory at {} triangles (pack {}): steady heap {} ({:.2}× the pack), peak heap {} ({:.2}× the pack), {} heap allocations per frame.",
            short(self.memory_triangles),
            kb(self.memory_pack_bytes),
            kb(self.steady_heap_bytes),
            self.steady_heap_bytes as f64 / self.memory_pack_bytes.max(1) as f64,
            kb(self.peak_heap_bytes),
            self.peak_heap_bytes as f64 / self.memory_pack_bytes.max(1) as f64,
            self.allocations_per_frame
        );
        let _ = writeln!(
            t,
            "Loading that pack: `Player::from_bytes` peaks at {} ({:.2}× the pack), `pack::read` + `Player::new` at {} ({:.2}× the pack).",
            kb(self.load_peak_heap_bytes),
            self.load_peak_heap_bytes as f64 / self.memory_pack_bytes.max(1) as f64,
            kb(self.read_then_new_peak_heap_bytes),
            self.read_then_new_peak_heap_bytes as f64 / self.memory_pack_bytes.max(1) as f64,
        );
        let _ = writeln!(
            t,
            "Runtime size (visema-wasm, wasm32-unknown-unknown, profile `wasm`): {}.",
            match &self.wasm {
                Wasm::Built(b) => format!("{} bytes ({:.1} KB)", b, *b as f64 / 1024.0),
                Wasm::Skipped(why) => format!("skipped ({why})"),
                Wasm::Failed(why) => format!("**failed** ({why})"),
            }
        );
        let _ = writeln!(
            t,
            "\n{}.",
            match &self.page {
                crate::web::Page::Measured(v) => crate::web::line(v),
                crate::web::Page::Skipped(why) => format!("Web page: not measured ({why})"),
                crate::web::Page::Failed(why) => format!("Web page: **failed** ({why})"),
            }
        );
        if let Some(m) = &self.mediapipe {
            let _ = writeln!(t, "\n{}.", crate::packsize::mediapipe_line(m));
        }
        for n in &self.notes {
            let _ = writeln!(t, "\n{n}.");
        }
        let _ = writeln!(t);
        let _ = writeln!(t, "| goal | measured | met |");
        let _ = writeln!(t, "|---|---|---|");
        for g in self.goals() {
            let met = match g.met {
                Some(true) => "yes",
                Some(false) => "**no**",
                None => "not measured",
            };
            let _ = writeln!(t, "| {} | {} | {met} |", g.text, g.measured);
        }
        t
    }
}

/// Adds the fields of `extra` (an object) to `entry` (an object).
fn merge(entry: &mut Value, extra: Value) {
    if let (Some(e), Value::Object(x)) = (entry.as_object_mut(), extra) {
        e.extend(x);
    }
}

fn short(n: usize) -> String {
    if n >= 950_000 {
        format!("{:.1}M", n as f64 / 1e6)
    } else if n >= 1000 {
        format!("{:.0}k", n as f64 / 1e3)
    } else {
        n.to_string()
    }
}

fn pct(a: usize, b: usize) -> f64 {
    100.0 * a as f64 / b.max(1) as f64
}

/// A duration in ns as `12.3 µs` or `4.56 ms`.
pub fn us(ns: f64) -> String {
    if ns >= 1e6 {
        format!("{:.2} ms", ns / 1e6)
    } else {
        format!("{:.1} µs", ns / 1e3)
    }
}

fn kb(b: usize) -> String {
    if b >= 1 << 20 {
        format!("{:.2} MB", b as f64 / (1024.0 * 1024.0))
    } else {
        format!("{:.1} KB", b as f64 / 1024.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> Results {
        Results {
            sizes: vec![SizeResult {
                triangles: 99_800,
                vertices: 50_000,
                affected_vertices: 5_000,
                frame_ns: FrameNs {
                    visema: 100.0,
                    sparse_blendshapes: 120.0,
                    skin_morph: 90.0,
                    spheroids_culled: 300.0,
                    rig_copy: 60.0,
                    copy: 80.0,
                    dense_blendshapes: 2000.0,
                    spheroids_per_frame: 400.0,
                },
                bake_total_ms: 300.0,
                bake_stages: vec![("load".into(), 100.0), ("bvh".into(), 200.0)],
                pack_bytes: 400,
                rig_bytes: 70_000,
                glb_bytes: 1000,
                max_position_error_mm: 0.001,
                pack: crate::packsize::PackMeasure {
                    gltfpack_cc_bytes: Some(500),
                    ..Default::default()
                },
            }],
            memory_triangles: 99_800,
            allocations_per_frame: 0,
            steady_heap_bytes: 10,
            peak_heap_bytes: 20,
            load_peak_heap_bytes: 18,
            read_then_new_peak_heap_bytes: 30,
            memory_pack_bytes: 400,
            wasm: Wasm::Skipped("no target".into()),
            page: crate::web::Page::Skipped("no node".into()),
            clock: "thread CPU time".into(),
            machine: "test".into(),
            command: "test".into(),
            notes: Vec::new(),
            gltfpack: Ok("gltfpack 1.3".into()),
            mediapipe: None,
        }
    }

    #[test]
    fn json_has_the_issue_schema() {
        let v = sample().to_json();
        let top: Vec<&str> = v.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(
            top,
            [
                "allocations_per_frame",
                "clock",
                "gltfpack_version",
                "load_peak_heap_bytes",
                "mediapipe",
                "memory_pack_bytes",
                "peak_heap_bytes",
                "read_then_new_peak_heap_bytes",
                "sizes",
                "steady_heap_bytes",
                "wasm",
                "wasm_bytes",
                "web"
            ]
        );
        let s = &v["sizes"][0];
        let keys: Vec<&str> = s.as_object().unwrap().keys().map(|k| k.as_str()).collect();
        assert_eq!(
            keys,
            [
                "affected_vertices",
                "bake_ms",
                "frame_ns",
                "glb_bytes",
                "gltfpack_cc_bytes",
                "max_position_error_mm",
                "pack_bytes",
                "pack_decode_ns",
                "pack_sections",
                "stored_normals",
                "triangles",
                "vertices"
            ]
        );
        let f: Vec<&str> = s["frame_ns"]
            .as_object()
            .unwrap()
            .keys()
            .map(|k| k.as_str())
            .collect();
        assert_eq!(
            f,
            [
                "copy",
                "dense_blendshapes",
                "rig_copy",
                "skin_morph",
                "sparse_blendshapes",
                "spheroids_culled",
                "spheroids_per_frame",
                "visema"
            ]
        );
        assert_eq!(s["frame_ns"]["rig_copy"], 60.0);
        assert_eq!(s["bake_ms"]["stages"]["bvh"], 200.0);
        assert_eq!(s["bake_ms"]["total"], 300.0);
        assert!(v["wasm_bytes"].is_null());
        assert_eq!(v["wasm"], "skipped: no target");
    }

    #[test]
    fn a_failed_wasm_build_fails_the_run() {
        let mut r = sample();
        assert!(!r.failed());
        r.wasm = Wasm::Failed("error[E0425]".into());
        assert!(r.failed());
        assert_eq!(r.to_json()["wasm"], "failed: error[E0425]");
        assert!(r.to_json()["wasm_bytes"].is_null());
        let wasm = r.goals().pop().unwrap();
        assert_eq!(wasm.met, Some(false));
        assert!(r.table().contains("**failed**"));
    }

    #[test]
    fn the_web_page_is_reported_and_a_failed_one_fails_the_run() {
        let mut r = sample();
        assert_eq!(r.to_json()["web"], "skipped: no node");
        assert!(r.table().contains("Web page: not measured (no node)"));
        r.page = crate::web::Page::Measured(json!({"head_100k": {"triangles": 100016}}));
        assert!(!r.failed());
        assert_eq!(r.to_json()["web"]["head_100k"]["triangles"], 100016);
        assert!(r.table().contains("at 100016 triangles"));
        r.page = crate::web::Page::Failed("web/measure.mjs: timeout".into());
        assert!(r.failed());
        assert_eq!(r.to_json()["web"], "failed: web/measure.mjs: timeout");
        assert!(
            r.table()
                .contains("Web page: **failed** (web/measure.mjs: timeout)")
        );
    }

    #[test]
    fn goals_read_the_100k_row() {
        let g = sample().goals();
        let met: Vec<Option<bool>> = g.iter().map(|g| g.met).collect();
        assert_eq!(
            met,
            [
                Some(true),  // 100 / 120 of the sparse blend shapes
                Some(false), // 100 / 90 of skin_morph
                Some(false), // 100 / 60 = 1.67x the rig copy
                Some(true),  // 1.25x the copy
                Some(true),  // 20x dense
                Some(false), // 4x spheroids
                None,        // no 1M row
                Some(true),  // 0.4 of the glb
                Some(true),  // 400 bytes against gltfpack's 500
                Some(true),  // 0 allocations
                None,        // wasm skipped
            ]
        );
    }
}
