//! How a pack's rig vertices fall into runs of consecutive mesh indices, by the deform loop's
//! groups (the player writes runs of 8 or more as contiguous slices, shorter ones vertex by
//! vertex): `rig_runs PACK...`.

use std::process::ExitCode;

use visema_formats::pack::{self, RigVertex};

/// The deform loop's groups (`player/src/kernel.rs`).
const GROUPS: [&str; 6] = [
    "fixed",
    "lip",
    "jaw w=1",
    "jaw 0<w<1",
    "lip + jaw w=1",
    "lip + jaw 0<w<1",
];

fn group(v: &RigVertex) -> usize {
    let lip = usize::from(v.upper != 0.0 || v.lower != 0.0);
    if v.jaw == 0.0 {
        lip
    } else if v.jaw == 1.0 {
        2 + 2 * lip
    } else {
        3 + 2 * lip
    }
}

fn main() -> ExitCode {
    let mut status = ExitCode::SUCCESS;
    for path in std::env::args().skip(1) {
        let p = match std::fs::read(&path)
            .map_err(|e| e.to_string())
            .and_then(|b| pack::read(&b).map_err(|e| e.to_string()))
        {
            Ok(p) => p,
            Err(e) => {
                eprintln!("rig_runs: {path}: {e}");
                status = ExitCode::FAILURE;
                continue;
            }
        };
        println!(
            "{path}: {} vertices, {} rig vertices",
            p.mesh.positions.len(),
            p.rig.vertices.len()
        );
        let mut index: [Vec<u32>; 6] = Default::default();
        for v in &p.rig.vertices {
            index[group(v)].push(v.index);
        }
        for (name, ix) in GROUPS.iter().zip(&index) {
            if ix.is_empty() {
                continue;
            }
            let mut runs = Vec::new();
            let mut start = 0;
            for i in 1..=ix.len() {
                if i == ix.len() || ix[i] != ix[i - 1] + 1 {
                    runs.push(i - start);
                    start = i;
                }
            }
            let in_long: usize = runs.iter().filter(|&&r| r >= 8).sum();
            println!(
                "  {name:>15}: {:>7} vertices, {:>6} runs, mean run {:>6.1}, {:>3.0} % in runs of 8 or more",
                ix.len(),
                runs.len(),
                ix.len() as f64 / runs.len() as f64,
                100.0 * in_long as f64 / ix.len() as f64
            );
        }
    }
    status
}
