//! Criterion benchmark of the bake (load + all stages) of the reference head at 10k, 100k and
//! 1M triangles (`VISEMA_BENCH_SIZES` to choose). Per-stage times come from the bake's report;
//! the `visema-bench` binary prints them.

use criterion::{Criterion, criterion_group, criterion_main};
use visema_bench::workload::{bake_glb, bench_sizes, minimal_glb};
use visema_headgen::{self as headgen, HeadParams};

fn bake(c: &mut Criterion) {
    let mut g = c.benchmark_group("bake");
    g.sample_size(10);
    for n in bench_sizes() {
        let head = match headgen::generate(&HeadParams { triangles: n }) {
            Ok(h) => h,
            Err(e) => {
                eprintln!("bake bench: {n} triangles: {e}");
                continue;
            }
        };
        let glb = match minimal_glb(&head) {
            Ok(g) => g,
            Err(e) => {
                eprintln!("bake bench: {n} triangles: {e}");
                continue;
            }
        };
        drop(head);
        if let Err(e) = bake_glb(&glb) {
            eprintln!("bake bench: {n} triangles: {e}");
            continue;
        }
        g.bench_function(format!("{n}"), |b| {
            b.iter(|| bake_glb(&glb).map(|(o, _)| o.bytes.len()))
        });
    }
    g.finish();
}

criterion_group!(benches, bake);
criterion_main!(benches);
