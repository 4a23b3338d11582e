//! Determinism across processes and thread counts, through the command-line tools:
//! the bake with `RAYON_NUM_THREADS=1` and `=2` writes the same bytes (those of the golden
//! reference pack), two renders write the same PNG bytes, and the trace CSVs (both trajectory
//! models) have golden hashes with the properties they protect (the lips never
//! interpenetrate, every bilabial closes them, the vowels open them).
//!
//! The tools are the workspace's `visema-bake` and `visema-play` binaries of the same profile,
//! built on demand if `cargo test` did not build them.

use std::path::{Path, PathBuf};
use std::process::Command;

use visema_player::builtin_table;
use visema_tests::{
    asset, check_golden, golden, reference_bake, reference_glb, scratch, sha256_hex, workspace_bin,
};

/// The trace's `aperture_mm` is the signed vertical opening at the inner-lip vertex pair
/// (`visema_player::aperture`), which the player makes exactly zero where the lips touch; a
/// bilabial "closes" when some frame of it comes to 0.5 mm or less (at 100 fps the contact can
/// fall between frames; the open slit at rest is 0.8 mm, an open vowel 10 mm and more).
const CLOSED_MM: f64 = 0.5;

fn run(cmd: &mut Command) {
    visema_testkit::checked_output("a workspace binary", cmd);
}

fn bake_with_threads(threads: &str, out: &Path) {
    run(Command::new(workspace_bin("visema-bake", "visema-bake"))
        .arg(reference_glb())
        .arg("-q")
        .arg("-o")
        .arg(out)
        .env("RAYON_NUM_THREADS", threads));
}

/// The reference pack written by the `visema-bake` binary (one thread).
fn pack_file(dir: &Path) -> PathBuf {
    let p = dir.join("reference.vpk");
    if !p.is_file() {
        bake_with_threads("1", &p);
    }
    p
}

#[test]
fn bake_is_identical_with_one_and_two_threads() {
    let dir = scratch("threads");
    let (a, b) = (dir.join("one.vpk"), dir.join("two.vpk"));
    bake_with_threads("1", &a);
    bake_with_threads("2", &b);
    let (a, b) = (
        std::fs::read(a).expect("one.vpk"),
        std::fs::read(b).expect("two.vpk"),
    );
    assert!(a == b, "the bake's bytes depend on the thread count");
    // And the binary writes what the library returns (the golden reference pack).
    assert!(
        a == reference_bake().bytes,
        "visema-bake and visema_bake::bake_file differ"
    );
    check_golden("REFERENCE_PACK", &sha256_hex(&a), golden::REFERENCE_PACK);
}

fn render(pack: &Path, out: &Path) {
    run(Command::new(workspace_bin("visema-play", "visema-play"))
        .arg("render")
        .arg(pack)
        .arg(asset("utterances/ptbr-bolo.TextGrid"))
        .args(["--fps", "8", "--size", "96x96", "--supersample", "1", "-o"])
        .arg(out));
}

fn pngs(dir: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v: Vec<(String, Vec<u8>)> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "png"))
        .map(|p| {
            let name = p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            (name, std::fs::read(&p).expect("png"))
        })
        .collect();
    v.sort();
    v
}

#[test]
fn two_renders_give_the_same_png_bytes() {
    let dir = scratch("render");
    let pack = pack_file(&dir);
    let (a, b) = (dir.join("a"), dir.join("b"));
    render(&pack, &a);
    render(&pack, &b);
    let (a, b) = (pngs(&a), pngs(&b));
    // About 2 s at 8 fps; every file a PNG.
    assert!(a.len() >= 10, "{} frames", a.len());
    assert!(a.iter().all(|f| f.1.starts_with(b"\x89PNG\r\n\x1a\n")));
    assert_eq!(
        a.iter().map(|f| &f.0).collect::<Vec<_>>(),
        b.iter().map(|f| &f.0).collect::<Vec<_>>()
    );
    for (x, y) in a.iter().zip(&b) {
        assert!(x.1 == y.1, "{} differs between two renders", x.0);
    }
    // The face moves: the frames are not all the same picture.
    let distinct: std::collections::BTreeSet<&Vec<u8>> = a.iter().map(|f| &f.1).collect();
    assert!(
        distinct.len() > a.len() / 2,
        "only {} distinct frames",
        distinct.len()
    );
}

#[test]
fn trace_csv() {
    let dir = scratch("trace");
    let pack = pack_file(&dir);
    for (interp, name, hash) in [
        ("damped", "TRACE_BOLO", golden::TRACE_BOLO),
        ("hermite", "TRACE_BOLO_HERMITE", golden::TRACE_BOLO_HERMITE),
    ] {
        let csv = dir.join(format!("bolo-{interp}.csv"));
        run(Command::new(workspace_bin("visema-play", "visema-play"))
            .arg("trace")
            .arg(&pack)
            .arg(asset("utterances/ptbr-bolo.TextGrid"))
            .args(["--fps", "100", "--interp", interp, "-o"])
            .arg(&csv));
        let bytes = std::fs::read(&csv).expect("csv");
        check_trace(interp, &bytes);
        check_golden(name, &sha256_hex(&bytes), hash);
    }
}

/// The properties the trace hashes protect: times increase, the lips never pass through each
/// other (neither at the lip pair nor anywhere along the mouth line), every bilabial closes
/// them within its phone, and the vowels open them.
fn check_trace(interp: &str, bytes: &[u8]) {
    let text = String::from_utf8(bytes.to_vec()).expect("UTF-8");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("no {name} column"))
    };
    let (c_time, c_vis, c_ap, c_min) = (
        col("time_s"),
        col("viseme"),
        col("aperture_mm"),
        col("aperture_min_mm"),
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert!(rows.len() > 150, "{} rows at 100 fps", rows.len());
    let table = builtin_table("pt-BR").expect("table");
    let closure = |v: &str| table.visemes.iter().any(|x| x.name == v && x.closure);
    let mut last_t = -1.0;
    let (mut max_ap, mut closures, mut closed) = (0.0f64, 0, 0);
    let mut run_min = f64::INFINITY;
    let mut in_run = false;
    for r in &rows {
        let t: f64 = r[c_time].parse().expect("time");
        assert!(t > last_t, "times must increase");
        last_t = t;
        let ap: f64 = r[c_ap].parse().expect("aperture");
        let line_min: f64 = r[c_min].parse().expect("aperture_min");
        assert!(
            ap >= 0.0 && ap.is_finite(),
            "{interp}: aperture {ap} mm at {t} s"
        );
        assert!(
            line_min >= -0.05 && line_min <= ap + 1e-3,
            "{interp}: mouth line {line_min} mm, lip pair {ap} mm at {t} s"
        );
        max_ap = max_ap.max(ap);
        // Each run of rows on a bilabial closure closes the lips.
        if closure(r[c_vis]) {
            run_min = run_min.min(ap);
            in_run = true;
        } else if in_run {
            closures += 1;
            if run_min <= CLOSED_MM {
                closed += 1;
            }
            run_min = f64::INFINITY;
            in_run = false;
        }
    }
    // "Minha mãe faz um bolo gostoso": m, m, b (and the m of "um").
    assert!(closures >= 3, "{interp}: {closures} bilabial closures");
    assert_eq!(
        closed, closures,
        "{interp}: a bilabial closure did not close the lips"
    );
    assert!(
        max_ap > 3.0,
        "{interp}: the mouth never opened ({max_ap} mm)"
    );
}
