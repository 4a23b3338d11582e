//! `visema-bench [--quick] [--json FILE] [--sizes N,N,...] [--no-wasm] [--no-web]`
//!
//! Builds the reference head at 10k, 100k and 1M triangles (`--quick`: 10k and 100k), bakes
//! each, times a player frame against the three baselines, measures pack sizes, quantization
//! error, heap use, the wasm runtime's size and the web page's costs (`web/measure.mjs` in
//! headless Chromium, on the 100k head), prints one table with the ratios and the goals, and
//! with `--json FILE` writes the results (schema of issue 6). Progress goes to stderr.

use std::path::PathBuf;
use std::process::ExitCode;

use visema_bench::alloc_count::CountingAlloc;
use visema_bench::report::{FrameNs, Results, SizeResult, Wasm};
use visema_bench::timing::{Budget, Clock, measure_interleaved};
use visema_bench::web::{self, Page};
use visema_bench::workload::{BenchError, QUICK_SIZES, SIZES, Workload, bake_glb};
use visema_bench::{memory, packsize, wasm};
use visema_formats::pack::{Section, list_sections};

#[global_allocator]
static ALLOC: CountingAlloc = CountingAlloc;

struct Args {
    quick: bool,
    json: Option<PathBuf>,
    sizes: Option<Vec<usize>>,
    wasm: bool,
    web: bool,
}

const USAGE: &str =
    "usage: visema-bench [--quick] [--json FILE] [--sizes N,N,...] [--no-wasm] [--no-web]";

fn parse_args() -> Result<Args, String> {
    let mut a = Args {
        quick: false,
        json: None,
        sizes: None,
        wasm: true,
        web: true,
    };
    let mut it = std::env::args().skip(1);
    while let Some(arg) = it.next() {
        match arg.as_str() {
            "--quick" => a.quick = true,
            "--no-wasm" => a.wasm = false,
            "--no-web" => a.web = false,
            "--json" => a.json = Some(PathBuf::from(it.next().ok_or("--json needs a file name")?)),
            "--sizes" => {
                let v = it.next().ok_or("--sizes needs a list like 10000,100000")?;
                let sizes = v
                    .split(',')
                    .map(|s| s.trim().parse::<usize>())
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|_| format!("--sizes {v:?}: use triangle counts like 10000,100000"))?;
                a.sizes = Some(sizes);
            }
            "-h" | "--help" => return Err(USAGE.to_string()),
            // `cargo bench` passes `--bench` to every target; ignore it.
            "--bench" => {}
            other => return Err(format!("unknown argument {other:?}\n{USAGE}")),
        }
    }
    Ok(a)
}

fn machine() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| {
            s.lines()
                .find(|l| l.starts_with("model name"))
                .and_then(|l| l.split(':').nth(1))
                .map(|m| m.trim().to_string())
        })
        .unwrap_or_else(|| std::env::consts::ARCH.to_string());
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    format!("{cpu}, {cores} cores, {}", std::env::consts::OS)
}

/// Median of several bakes for small sizes (the first bake is the workload's own).
fn bake_runs(w: &Workload, quick: bool) -> Result<(f64, Vec<(String, f64)>), BenchError> {
    let extra = if quick || w.triangles > 300_000 { 0 } else { 2 };
    let mut runs = vec![(w.bake.total_ms, w.bake.stages.clone())];
    for _ in 0..extra {
        let (_, t) = bake_glb(&w.glb)?;
        runs.push((t.total_ms, t.stages));
    }
    runs.sort_by(|a, b| a.0.total_cmp(&b.0));
    Ok(runs.swap_remove(runs.len() / 2))
}

fn run(args: &Args) -> Result<Results, BenchError> {
    let sizes = args.sizes.clone().unwrap_or_else(|| {
        if args.quick {
            QUICK_SIZES.to_vec()
        } else {
            SIZES.to_vec()
        }
    });
    let budget = if args.quick {
        Budget::QUICK
    } else {
        Budget::FULL
    };
    let mut results = Vec::new();
    let mut mem = None;
    let mut notes = Vec::new();
    let mut smoke_pack: Option<Vec<u8>> = None;
    let mut page_pack: Option<Vec<u8>> = None;
    let gltfpack = packsize::Gltfpack::find();
    if let Err(why) = &gltfpack {
        eprintln!("visema-bench: pack sizes without gltfpack: {why}");
    }
    for &n in &sizes {
        eprintln!("visema-bench: {n} triangles: generating and baking the reference head");
        let w = Workload::build(n)?;
        let (bake_total_ms, bake_stages) = bake_runs(&w, args.quick)?;
        eprintln!(
            "visema-bench: {} triangles, {} vertices, {} rig vertices; bake {:.0} ms; timing frames",
            w.triangles, w.vertices, w.affected_vertices, bake_total_ms
        );
        let stream = w.stream()?;
        if smoke_pack.is_none() {
            smoke_pack = Some(w.pack_bytes.clone());
        }
        // The workloads, sampled round-robin (see `measure_interleaved`), each with its own
        // buffers.
        let track = w.shape_track(&stream);
        let mut st: Vec<_> = (0..8).map(|_| w.frame_state()).collect();
        let [s0, s1, s2, s3, s4, s5, s6, s7] = st.as_mut_slice() else {
            return Err("frame states".into());
        };
        let t = measure_interleaved(
            budget,
            &mut [
                &mut || w.visema_frame(&stream, s0),
                &mut || w.sparse_frame(&stream, &track, s1),
                &mut || w.skin_morph_frame(&stream, s2),
                &mut || w.spheroids_culled_frame(&stream, s3),
                &mut || w.rig_copy_frame(s4),
                &mut || w.copy_frame(s5),
                &mut || w.dense_frame(s6),
                &mut || w.spheroids_frame(&stream, s7),
            ],
        );
        let [visema, sparse, skin, culled, rig_copy, copy, dense, sph] =
            [0, 1, 2, 3, 4, 5, 6, 7].map(|k| t[k].median_ns);
        let rig_bytes = list_sections(&w.pack_bytes)
            .map_err(|e| format!("pack sections: {e}"))?
            .iter()
            .filter(|s| s.section == Section::Rig)
            .map(|s| s.length)
            .sum();
        // Memory at the size the frame goals are stated at (or the largest below it).
        if mem.is_none() || w.triangles <= 150_000 {
            mem = Some((w.triangles, memory::measure(&w.pack_bytes)?));
            page_pack = Some(w.pack_bytes.clone());
        }
        results.push(SizeResult {
            triangles: w.triangles,
            vertices: w.vertices,
            affected_vertices: w.affected_vertices,
            frame_ns: FrameNs {
                visema,
                sparse_blendshapes: sparse,
                skin_morph: skin,
                spheroids_culled: culled,
                rig_copy,
                copy,
                dense_blendshapes: dense,
                spheroids_per_frame: sph,
            },
            bake_total_ms,
            bake_stages,
            pack_bytes: w.pack_bytes.len(),
            rig_bytes,
            glb_bytes: w.glb.len(),
            max_position_error_mm: w.max_position_error_mm,
            pack: packsize::PackMeasure::of(&w.glb, &w.pack_bytes, gltfpack.as_ref().ok())?,
        });
    }
    eprintln!("visema-bench: the MediaPipe face beside gltfpack");
    let mediapipe = Some(packsize::mediapipe(gltfpack.as_ref().ok())?);
    let (memory_triangles, m) = mem.ok_or("no sizes to run")?;
    let smoke_pack = smoke_pack.ok_or("no sizes to run")?;
    let wasm = if args.wasm {
        eprintln!("visema-bench: building visema-wasm for {}", wasm::TARGET);
        match wasm::measure() {
            wasm::WasmSize::Built { bytes, path } => {
                // The module must also work: the Node smoke test on the smallest pack.
                let pack = wasm::target_dir().join("visema-bench-smoke.vpk");
                let smoke = match std::fs::write(&pack, &smoke_pack) {
                    Ok(()) => wasm::smoke(&path, &pack),
                    Err(e) => wasm::Smoke::Failed(format!("cannot write {}: {e}", pack.display())),
                };
                match smoke {
                    wasm::Smoke::Passed(line) => {
                        eprintln!("visema-bench: {line}");
                        notes.push(line);
                        Wasm::Built(bytes)
                    }
                    wasm::Smoke::Skipped(why) => {
                        let line = format!("wasm smoke test skipped: {why}");
                        eprintln!("visema-bench: {line}");
                        notes.push(line);
                        Wasm::Built(bytes)
                    }
                    wasm::Smoke::Failed(why) => {
                        eprintln!("visema-bench: wasm smoke test failed: {why}");
                        Wasm::Failed(format!("the smoke test failed: {why}"))
                    }
                }
            }
            wasm::WasmSize::Skipped(why) => {
                eprintln!("visema-bench: wasm size skipped: {why}");
                Wasm::Skipped(why)
            }
            wasm::WasmSize::Failed(why) => {
                eprintln!("visema-bench: wasm build failed: {why}");
                Wasm::Failed(why)
            }
        }
    } else {
        Wasm::Skipped("--no-wasm".to_string())
    };
    let page = match (&page_pack, args.web) {
        (Some(pack), true) => {
            eprintln!("visema-bench: the web page in headless Chromium (web/measure.mjs)");
            let p = web::measure(pack);
            match &p {
                Page::Measured(_) => {}
                Page::Skipped(why) => eprintln!("visema-bench: web page skipped: {why}"),
                Page::Failed(why) => eprintln!("visema-bench: web page failed: {why}"),
            }
            p
        }
        _ => Page::Skipped("--no-web".to_string()),
    };
    let command = std::iter::once("visema-bench".to_string())
        .chain(std::env::args().skip(1).filter(|a| a != "--bench"))
        .collect::<Vec<_>>()
        .join(" ");
    Ok(Results {
        sizes: results,
        memory_triangles,
        allocations_per_frame: m.allocations_per_frame,
        steady_heap_bytes: m.steady_heap_bytes,
        peak_heap_bytes: m.peak_heap_bytes,
        load_peak_heap_bytes: m.load_peak_heap_bytes,
        read_then_new_peak_heap_bytes: m.read_then_new_peak_heap_bytes,
        memory_pack_bytes: m.pack_bytes,
        wasm,
        page,
        clock: Clock::best().describe().to_string(),
        machine: machine(),
        command,
        notes,
        gltfpack: gltfpack.map(|g| g.version),
        mediapipe,
    })
}

fn main() -> ExitCode {
    // `visema-bench align ...`: the aligner's benchmark (bench/src/align.rs).
    let argv: Vec<String> = std::env::args().skip(1).collect();
    if argv.first().is_some_and(|a| a == "align") {
        return visema_bench::align::main(&argv[1..]);
    }
    let args = match parse_args() {
        Ok(a) => a,
        Err(e) => {
            eprintln!("{e}");
            return ExitCode::from(2);
        }
    };
    let results = match run(&args) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("visema-bench: {e}");
            return ExitCode::FAILURE;
        }
    };
    println!(
        "Machine: {}. Command: `{}`. Deform loop and baselines: {}. Frames timed by {}.\n",
        results.machine,
        results.command,
        visema_player::instruction_set(),
        results.clock
    );
    print!("{}", results.table());
    if let Some(path) = &args.json {
        let mut text = match serde_json::to_vec_pretty(&results.to_json()) {
            Ok(t) => t,
            Err(e) => {
                eprintln!("visema-bench: JSON: {e}");
                return ExitCode::FAILURE;
            }
        };
        text.push(b'\n');
        if let Err(e) = visema_io::atomic::write_file(path, &text) {
            eprintln!("visema-bench: cannot write {}: {e}", path.display());
            return ExitCode::FAILURE;
        }
        eprintln!("visema-bench: wrote {}", path.display());
    }
    if results.failed() {
        eprintln!("visema-bench: failed (see the wasm or web page line above)");
        return ExitCode::FAILURE;
    }
    ExitCode::SUCCESS
}
