//! The web player's goals (issue 13), measured in the same run as the rest: `web/measure.mjs`
//! opens the page in headless Chromium (WebGL through SwiftShader) on the embedded demo head
//! and on the bench's 100k-triangle head, and reports the load time, each deformation path's
//! per-frame cost on the CPU side, the bytes each uploads per frame, and the sizes of the wasm
//! modules and the JavaScript module.
//!
//! Needs Node, `web/node_modules` (`npm ci` in `web/`) and Chromium (`VISEMA_CHROMIUM`, else
//! `/usr/bin/chromium`); without one of them the page is reported as not measured, with the
//! reason. Builds `visema-play` (release) for its `serve` command, which builds the two wasm
//! modules on first use. A script that fails with everything present is a failure of the run.

use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

use crate::wasm::{cargo_build, last_line, target_dir, workspace_root};

/// The outcome of [`measure`].
#[derive(Clone, Debug, PartialEq)]
pub enum Page {
    /// The script's JSON (`web/measurements.json`'s schema).
    Measured(Value),
    /// Not measured, and why (one line): Node, the npm packages or Chromium are missing.
    Skipped(String),
    /// The build or the script failed, and why (one line).
    Failed(String),
}

/// Why the page cannot be measured here, if it cannot.
fn missing(web: &Path) -> Option<String> {
    let node = Command::new("node").arg("--version").output();
    if !node.is_ok_and(|o| o.status.success()) {
        return Some("no `node` on PATH".into());
    }
    if !web.join("node_modules/puppeteer-core").is_dir() {
        return Some("web/node_modules is missing (run `npm ci` in web/)".into());
    }
    let chromium = std::env::var_os("VISEMA_CHROMIUM")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/usr/bin/chromium"));
    if !chromium.is_file() {
        return Some(format!(
            "no Chromium at {} (set VISEMA_CHROMIUM)",
            chromium.display()
        ));
    }
    None
}

/// Measures the page on the demo head and on `pack_100k` (the bench's 100k-triangle pack).
/// Cost: a release build of `visema-play` if it is stale, then about a minute of browser.
pub fn measure(pack_100k: &[u8]) -> Page {
    let root = workspace_root();
    let web = root.join("web");
    if let Some(why) = missing(&web) {
        return Page::Skipped(why);
    }
    let build = cargo_build(&[
        "build",
        "--release",
        "-p",
        "visema-play",
        "--bin",
        "visema-play",
    ]);
    if let Err(why) = build {
        return Page::Failed(format!("cargo build -p visema-play: {why}"));
    }
    let play = target_dir().join("release/visema-play");
    let pack = target_dir().join("visema-bench-page-100k.vpk");
    let json = target_dir().join("visema-bench-page.json");
    if let Err(e) = std::fs::write(&pack, pack_100k) {
        return Page::Failed(format!("cannot write {}: {e}", pack.display()));
    }
    let _ = std::fs::remove_file(&json);
    let run = Command::new("node")
        .arg(web.join("measure.mjs"))
        .arg("--play")
        .arg(&play)
        .arg("--pack100k")
        .arg(&pack)
        .arg("-o")
        .arg(&json)
        .current_dir(&root)
        .output();
    match run {
        Ok(o) if o.status.success() => {}
        Ok(o) => return Page::Failed(format!("web/measure.mjs: {}", last_line(&o.stderr))),
        Err(e) => return Page::Failed(format!("cannot run node: {e}")),
    }
    let text = match std::fs::read(&json) {
        Ok(t) => t,
        Err(e) => return Page::Failed(format!("{}: {e}", json.display())),
    };
    match serde_json::from_slice(&text) {
        Ok(v) => Page::Measured(v),
        Err(e) => Page::Failed(format!("{}: not JSON: {e}", json.display())),
    }
}

/// The page's numbers in one paragraph of the table (missing fields are shown as `?`).
pub fn line(v: &Value) -> String {
    let num = |path: &[&str]| {
        path.iter()
            .try_fold(v, |v, k| v.get(k))
            .and_then(Value::as_f64)
    };
    let f = |x: Option<f64>, digits: usize| {
        x.map_or_else(|| "?".to_string(), |x| format!("{x:.digits$}"))
    };
    let kb = |x: Option<f64>| f(x.map(|b| b / 1024.0), 1);
    format!(
        "Web page (web/measure.mjs, headless Chromium, WebGL on SwiftShader; CPU side): \
         at {} triangles the CPU path costs {} ms per frame and uploads {} KB, the GPU path {} µs \
         and {} bytes; with the render call {} and {} ms. Loading the demo pack ({} KB) takes {} ms \
         in Visema.load and {} ms to build the scene. visema.mjs {} KB ({} KB gzip), runtime \
         {} KB ({} KB gzip), readers {} KB",
        f(num(&["head_100k", "triangles"]), 0),
        f(num(&["head_100k", "cpu_path", "update_ms_per_frame"]), 3),
        kb(num(&["head_100k", "cpu_path", "bytes_uploaded_per_frame"])),
        f(num(&["head_100k", "gpu_path", "update_us_per_frame"]), 1),
        f(
            num(&["head_100k", "gpu_path", "bytes_uploaded_per_frame"]),
            0
        ),
        f(
            num(&[
                "head_100k",
                "cpu_path",
                "with_render_swiftshader_ms_per_frame"
            ]),
            2
        ),
        f(
            num(&[
                "head_100k",
                "gpu_path",
                "with_render_swiftshader_ms_per_frame"
            ]),
            2
        ),
        kb(num(&["reference", "pack_bytes"])),
        f(num(&["reference", "load_ms", "visema_load"]), 1),
        f(num(&["reference", "load_ms", "scene"]), 1),
        kb(num(&["sizes", "visema_mjs", "bytes"])),
        kb(num(&["sizes", "visema_mjs", "gzip_bytes"])),
        kb(num(&["sizes", "runtime_wasm", "bytes"])),
        kb(num(&["sizes", "runtime_wasm", "gzip_bytes"])),
        kb(num(&["sizes", "readers_wasm", "bytes"])),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_line_reads_the_scripts_schema() {
        let v: Value = serde_json::from_str(
            r#"{"sizes": {"visema_mjs": {"bytes": 2048, "gzip_bytes": 1024}},
                "reference": {"pack_bytes": 40960, "load_ms": {"visema_load": 18.9, "scene": 5}},
                "head_100k": {"triangles": 100016,
                  "cpu_path": {"update_ms_per_frame": 0.91, "bytes_uploaded_per_frame": 661504},
                  "gpu_path": {"update_us_per_frame": 3.8, "bytes_uploaded_per_frame": 52}}}"#,
        )
        .unwrap();
        let l = line(&v);
        assert!(
            l.contains(
                "at 100016 triangles the CPU path costs 0.910 ms per frame and uploads 646.0 KB"
            ),
            "{l}"
        );
        assert!(l.contains("the GPU path 3.8 µs and 52 bytes"), "{l}");
        assert!(l.contains("demo pack (40.0 KB) takes 18.9 ms"), "{l}");
        assert!(l.contains("visema.mjs 2.0 KB (1.0 KB gzip)"), "{l}");
        // Fields the script did not write are shown as unknown, not as zero.
        assert!(l.contains("runtime ? KB"), "{l}");
    }
}
