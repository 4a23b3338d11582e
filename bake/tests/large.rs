//! A 1.2-million-triangle head (run with `--ignored`; the benchmarks measure its time).

mod common;

use common::*;
use visema_bake::BakeOptions;

#[test]
#[ignore = "large: about 1.2 M triangles"]
fn million_triangle_head_bakes() {
    let (v, f) = ellipsoid_head_res(Mouth::Slit, false, 1200, 500);
    let tris: Vec<[u32; 3]> = f.iter().map(|t| [t[0], t[1], t[2]]).collect();
    assert!(tris.len() > 1_150_000);
    let metres = scaled(&v, 1e-3);
    let bytes = glb(&[("Head", metres, tris)], [0.0, 0.0, 0.0], 1.0);
    if let Ok(path) = std::env::var("VISEMA_BAKE_LARGE_GLB") {
        std::fs::write(path, &bytes).unwrap();
    }
    let src = load(&bytes, visema_bake::MeshFormat::Glb, "large.glb");
    let out = visema_bake::bake(&src, &BakeOptions::default()).unwrap();
    assert_eq!(out.report.mouth.kind, "gap");
    let w = out.pack.rig.mouth_width_mm;
    assert!(w > 38.0 && w < 56.0, "{w}");
    assert!(out.report.counts.upper_vertices > 1000 && out.report.counts.lower_vertices > 1000);
    for s in &out.report.stages {
        eprintln!("{:>10} {:9.1} ms", s.stage, s.ms);
    }
}
