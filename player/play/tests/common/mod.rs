//! Shared helpers of the integration tests: a scratch directory, a pack and a transcription
//! written to files, and running the binary.

#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

pub use visema_testkit::scratch;

/// The code-built sphere head as a pack file in `dir`.
pub fn sphere_pack(dir: &Path) -> PathBuf {
    let pack = visema_play::testmesh::sphere_head(32);
    let bytes = visema_formats::pack::write(&pack).unwrap();
    let p = dir.join("sphere.vpk");
    std::fs::write(&p, bytes).unwrap();
    p
}

/// A short Brazilian Portuguese utterance ("papa ʃu") as a TextGrid in `dir`.
pub fn textgrid(dir: &Path) -> PathBuf {
    let phones = [
        ("", 0.0, 0.1),
        ("p", 0.1, 0.18),
        ("a", 0.18, 0.33),
        ("p", 0.33, 0.41),
        ("a", 0.41, 0.56),
        ("ʃ", 0.56, 0.68),
        ("u", 0.68, 0.85),
        ("", 0.85, 1.0),
    ];
    let mut s = String::from(
        "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\n\nxmin = 0\nxmax = 1\ntiers? <exists>\nsize = 1\nitem []:\n    item [1]:\n        class = \"IntervalTier\"\n        name = \"phones\"\n        xmin = 0\n        xmax = 1\n",
    );
    s.push_str(&format!("        intervals: size = {}\n", phones.len()));
    for (i, (l, a, b)) in phones.iter().enumerate() {
        s.push_str(&format!("        intervals [{}]:\n            xmin = {a}\n            xmax = {b}\n            text = \"{l}\"\n", i + 1));
    }
    let p = dir.join("papa.TextGrid");
    std::fs::write(&p, s).unwrap();
    p
}

/// A fresh scratch directory `name` with the sphere pack and the short TextGrid in it:
/// `(dir, pack, textgrid)`.
pub fn sphere_and_textgrid(name: &str) -> (PathBuf, PathBuf, PathBuf) {
    let d = scratch(name);
    let (pack, tg) = (sphere_pack(&d), textgrid(&d));
    (d, pack, tg)
}

/// Runs the binary with `args` in `dir`.
pub fn run(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_visema-play"))
        .args(args)
        .current_dir(dir)
        .output()
        .unwrap()
}

/// Stdout as text.
pub fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

/// Stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// Runs the binary with `args` in `dir`; the test fails, with the command's stderr, unless it
/// succeeds.
#[track_caller]
pub fn run_ok(dir: &Path, args: &[&str]) -> Output {
    let o = run(dir, args);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    o
}

/// Runs the binary with `args` in `dir` expecting an error: the test fails unless it exits
/// unsuccessfully with exactly one line on stderr, which is returned.
#[track_caller]
pub fn run_err(dir: &Path, args: &[&str]) -> String {
    let o = run(dir, args);
    let e = stderr(&o);
    assert!(!o.status.success(), "{args:?} succeeded");
    assert_eq!(e.lines().count(), 1, "{args:?}: {e}");
    e
}

/// A path as a command-line argument.
pub fn s(p: &Path) -> &str {
    p.to_str().unwrap()
}

/// The vertex positions Blender evaluated, from a report of `blender_check.py`.
pub fn blender_points(report: &serde_json::Value) -> Vec<[f32; 3]> {
    report["evaluated"]
        .as_array()
        .unwrap()
        .iter()
        .map(|p| std::array::from_fn(|k| p[k].as_f64().unwrap() as f32))
        .collect()
}
