//! Criterion benchmark of one player frame (positions and normals) against the baselines, on
//! the reference head at 10k, 100k and 1M triangles (the same workloads and names as the
//! `visema-bench` binary's `frame_ns`; `VISEMA_BENCH_SIZES=10000,100000` to choose sizes).

use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use visema_bench::workload::{Workload, bench_sizes};

fn frame(c: &mut Criterion) {
    for n in bench_sizes() {
        let w = match Workload::build(n) {
            Ok(w) => w,
            Err(e) => {
                eprintln!("frame bench: {n} triangles: {e}");
                continue;
            }
        };
        let stream = match w.stream() {
            Ok(s) => s,
            Err(e) => {
                eprintln!("frame bench: {n} triangles: {e}");
                continue;
            }
        };
        let mut g = c.benchmark_group(format!("frame/{n}"));
        g.throughput(Throughput::Elements(w.vertices as u64));
        let track = w.shape_track(&stream);
        let mut st = w.frame_state();
        g.bench_function("visema", |b| b.iter(|| w.visema_frame(&stream, &mut st)));
        let mut st = w.frame_state();
        g.bench_function("sparse_blendshapes", |b| {
            b.iter(|| w.sparse_frame(&stream, &track, &mut st))
        });
        let mut st = w.frame_state();
        g.bench_function("skin_morph", |b| {
            b.iter(|| w.skin_morph_frame(&stream, &mut st))
        });
        let mut st = w.frame_state();
        g.bench_function("spheroids_culled", |b| {
            b.iter(|| w.spheroids_culled_frame(&stream, &mut st))
        });
        let mut st = w.frame_state();
        g.bench_function("rig_copy", |b| b.iter(|| w.rig_copy_frame(&mut st)));
        let mut st = w.frame_state();
        g.bench_function("copy", |b| b.iter(|| w.copy_frame(&mut st)));
        let mut st = w.frame_state();
        g.bench_function("dense_blendshapes", |b| b.iter(|| w.dense_frame(&mut st)));
        let mut st = w.frame_state();
        g.bench_function("spheroids_per_frame", |b| {
            b.iter(|| w.spheroids_frame(&stream, &mut st))
        });
        g.finish();
    }
}

criterion_group!(benches, frame);
criterion_main!(benches);
