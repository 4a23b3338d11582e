//! Runtime size: builds `visema-wasm` for `wasm32-unknown-unknown` with the workspace's `wasm`
//! profile (opt-level s, LTO, one codegen unit, panic = abort, stripped) and measures the
//! `.wasm` file.
//!
//! When the target is not installed (and `rustup target add` fails, e.g. offline CI) the size
//! is reported as skipped with the reason. A build that fails with the target present, or a
//! module that fails its smoke test, is a failure of the benchmark.

use std::path::{Path, PathBuf};
use std::process::Command;

/// The target triple measured.
pub const TARGET: &str = "wasm32-unknown-unknown";

/// The workspace root (the bench crate's parent directory).
pub fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// The target directory the wasm build uses: `$CARGO_TARGET_DIR` or `<root>/target`.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// The outcome of [`measure`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum WasmSize {
    /// The built module's size, bytes, and its path.
    Built {
        /// Size of the `.wasm` file, bytes.
        bytes: u64,
        /// Where it is.
        path: PathBuf,
    },
    /// Not measured, and why (one line): the target cannot be installed.
    Skipped(String),
    /// The build failed, and why (one line).
    Failed(String),
}

/// The outcome of [`smoke`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Smoke {
    /// The module works: the script's last line.
    Passed(String),
    /// Not run (no Node), and why.
    Skipped(String),
    /// The module failed, and why.
    Failed(String),
}

fn target_installed() -> Option<bool> {
    let out = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .output()
        .ok()?;
    out.status.success().then(|| {
        String::from_utf8_lossy(&out.stdout)
            .lines()
            .any(|l| l.trim() == TARGET)
    })
}

/// Runs `cargo ARGS` in the workspace with [`target_dir`]; on failure, why in one line (the
/// last line cargo wrote on stderr).
pub(crate) fn cargo_build(args: &[&str]) -> Result<(), String> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let out = Command::new(cargo)
        .current_dir(workspace_root())
        .args(args)
        .env("CARGO_TARGET_DIR", target_dir())
        .output();
    match out {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => Err(last_line(&o.stderr)),
        Err(e) => Err(format!("cannot run cargo: {e}")),
    }
}

/// The last non-empty line of a process's output.
pub(crate) fn last_line(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes)
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or("")
        .trim()
        .to_string()
}

/// Makes sure the target is there (trying `rustup target add` once), builds the crate and
/// measures it. Cost: a release build of the runtime (tens of seconds the first time).
pub fn measure() -> WasmSize {
    match target_installed() {
        Some(true) => {}
        Some(false) => {
            let add = Command::new("rustup")
                .args(["target", "add", TARGET])
                .output();
            match add {
                Ok(o) if o.status.success() => {}
                Ok(o) => {
                    return WasmSize::Skipped(format!(
                        "`rustup target add {TARGET}` failed: {}",
                        last_line(&o.stderr)
                    ));
                }
                Err(e) => return WasmSize::Skipped(format!("cannot run rustup: {e}")),
            }
        }
        // No rustup: the toolchain may still have the target; the build will tell.
        None => {}
    }
    let build = cargo_build(&[
        "build",
        "--quiet",
        "-p",
        "visema-wasm",
        "--lib",
        "--profile",
        "wasm",
        "--target",
        TARGET,
    ]);
    if let Err(why) = build {
        return WasmSize::Failed(format!("building visema-wasm for {TARGET} failed: {why}"));
    }
    let path = target_dir()
        .join(TARGET)
        .join("wasm")
        .join("visema_wasm.wasm");
    match std::fs::metadata(&path) {
        Ok(m) => WasmSize::Built {
            bytes: m.len(),
            path,
        },
        Err(e) => WasmSize::Failed(format!(
            "the build wrote no module: {}: {e}",
            path.display()
        )),
    }
}

/// Runs `player/wasm/smoke.mjs` (Node) on a built module and a pack file.
pub fn smoke(wasm: &Path, pack: &Path) -> Smoke {
    let script = workspace_root().join("player/wasm/smoke.mjs");
    let out = Command::new("node")
        .arg(&script)
        .arg(wasm)
        .arg(pack)
        .output();
    match out {
        Err(e) => Smoke::Skipped(format!("cannot run node ({e})")),
        Ok(o) if o.status.success() => Smoke::Passed(last_line(&o.stdout)),
        Ok(o) => Smoke::Failed(last_line(&o.stderr)),
    }
}
