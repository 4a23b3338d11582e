//! Test support for the visema workspace: where the tests' data is, and the one way a check
//! that cannot run says so. A dev-dependency of the crates' tests (and of the `visema-tests`
//! fixtures crate), never of a library or binary that ships.
//!
//! ## Test data
//! Every file a test reads is inside the repository, or the test makes it. Third-party data is
//! vendored under `testdata/`, which mirrors the layout of the project's shared corpus
//! (`testdata/meshes/mediapipe-canonical-face/`, `testdata/phones/espeak-ptbr/`, ...), each set
//! with its `SOURCE.txt` and licence beside it; `testdata/README.md` lists them. [`testdata`]
//! gives the path of one of these files, found from this crate's own place in the workspace, so
//! no environment variable is needed and a fresh clone works as it is. [`asset`] does the same
//! for the project's own `assets/`, and [`scratch`] gives a test a fresh directory for what it
//! writes.
//!
//! Real heads that may not be redistributed in the repository are fetched on demand by
//! `.ci/fetch-extra-meshes.sh` into `target/extra-meshes/`; [`fetched`] finds them there.
//!
//! ## Skips
//! A test that cannot run its check, because a tool it drives is not installed (ffmpeg,
//! Blender, Node, Chromium, Praat, a rustup target) or a fetched file is absent, calls [`skip`]
//! (usually through [`require!`]). The skip is written as one line on the process's real
//! standard error: the test harness captures `eprintln!` and `println!` of a passing test and
//! throws them away, so a skip printed that way is silent. The line is also appended to
//! `skipped-checks.txt` in the target directory of the test's profile (`target/debug/`), which
//! collects the skips of a whole `cargo test --workspace` run (delete it before a run to see
//! only that run's; `VISEMA_SKIPPED_CHECKS=FILE` names another file).
//!
//! With `CI=true` in the environment, a skip is a test failure instead: on CI `.ci/run`
//! installs everything the suite uses, so a check that did not run means the machine is not set
//! up as the suite needs.
//!
//! ## Outside programs
//! The programs the tests drive through the repository's own scripts have their runners here,
//! so that each is found, run and reported missing in one way: [`khronos_validator`] (Node and
//! the npm `gltf-validator`) and [`blender_report`]. Others are probed with [`tool`] and
//! [`rustup_target`]. A step a test needs to succeed is run with [`checked_output`].

use std::fmt;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

/// The workspace root: the folder holding `Cargo.toml`, `testdata/` and this crate.
pub fn root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    // This crate is `<root>/testkit`.
    here.parent().unwrap_or(here).to_path_buf()
}

/// The path of `testdata/<rel>` (e.g. `"meshes/mediapipe-canonical-face/canonical_face_model.obj"`
/// or the folder `"phones/espeak-ptbr"`).
///
/// # Panics
/// When it does not exist: the repository vendors it, so its absence is a broken checkout, not
/// a reason to skip.
pub fn testdata(rel: &str) -> PathBuf {
    let p = root().join("testdata").join(rel);
    assert!(
        p.exists(),
        "{} is missing: the repository vendors it (testdata/README.md lists the sets); is the \
         checkout complete?",
        p.display()
    );
    p
}

/// The files of the `testdata/<dir>` folder whose extension is `ext` (case-sensitive, no dot),
/// sorted by name.
///
/// # Panics
/// When the folder is missing or cannot be listed, or holds no such file.
pub fn testdata_files(dir: &str, ext: &str) -> Vec<PathBuf> {
    files_with_extension(&testdata(dir), ext)
}

/// The files of the `assets/<dir>` folder whose extension is `ext` (case-sensitive, no dot),
/// sorted by name.
///
/// # Panics
/// When the folder is missing or cannot be listed, or holds no such file.
pub fn asset_files(dir: &str, ext: &str) -> Vec<PathBuf> {
    files_with_extension(&asset(dir), ext)
}

fn files_with_extension(d: &Path, ext: &str) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(d)
        .unwrap_or_else(|e| panic!("{}: {e}", d.display()))
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == ext))
        .collect();
    v.sort();
    assert!(!v.is_empty(), "no .{ext} file in {}", d.display());
    v
}

/// The path of `assets/<rel>`, the project's own data (the reference head, the language tables,
/// the sample utterances, the MakeHuman head).
///
/// # Panics
/// When it does not exist: it is part of the repository.
pub fn asset(rel: &str) -> PathBuf {
    let p = root().join("assets").join(rel);
    assert!(
        p.exists(),
        "{} is missing: it is part of the repository; is the checkout complete?",
        p.display()
    );
    p
}

/// A fresh, empty directory for one test's files, `name` unique within the test binary:
/// `<target>/<profile>/scratch/<name>-<pid>` (the system's temporary directory for an
/// executable outside cargo's layout). Whatever a previous run left there is removed first.
///
/// # Panics
/// When it cannot be made.
pub fn scratch(name: &str) -> PathBuf {
    let base = profile_dir()
        .map(|d| d.join("scratch"))
        .unwrap_or_else(|| std::env::temp_dir().join("visema-scratch"));
    let d = base.join(format!("{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap_or_else(|e| panic!("{}: {e}", d.display()));
    d
}

/// The names of the entries of `dir`, sorted: for "nothing was left behind" checks.
///
/// # Panics
/// When the directory cannot be read.
pub fn file_names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
        .map(|e| {
            let e = e.unwrap_or_else(|e| panic!("{}: {e}", dir.display()));
            e.file_name().to_string_lossy().into_owned()
        })
        .collect();
    v.sort();
    v
}

/// Runs `cmd` to its end and returns what it printed, for a step the test needs to succeed
/// (building, compiling, a script that runs the check).
///
/// # Panics
/// When it cannot start, or exits unsuccessfully: the message names `what` and the command
/// and shows its exit status, standard error and standard output.
#[track_caller]
pub fn checked_output(what: &str, cmd: &mut Command) -> std::process::Output {
    let out = cmd
        .output()
        .unwrap_or_else(|e| panic!("{what}: cannot run {cmd:?}: {e}"));
    assert!(
        out.status.success(),
        "{what} failed ({}): {cmd:?}\n{}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr),
        String::from_utf8_lossy(&out.stdout)
    );
    out
}

/// A small deterministic pseudo-random sequence (SplitMix64) for mutation loops and random
/// inputs: a seed gives the same numbers on every machine, so a failure can be replayed.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Rng(pub u64);

impl Rng {
    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// A number in `0..n` (0 when `n` is 0).
    pub fn below(&mut self, n: usize) -> usize {
        if n == 0 {
            0
        } else {
            (self.next_u64() % n as u64) as usize
        }
    }

    /// A number in `[0, 1)`, on a grid of 2⁻²⁴.
    pub fn unit(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// The 8 corners of the axis-aligned box from `lo` to `hi` (the caller's units and frame):
/// corner `k` takes `hi` on axis `a` when bit `a` of `k` is set (x 1, y 2, z 4), else `lo`.
/// [`BOX_QUADS`] are its faces. The test meshes' teeth and head boxes are built from it.
pub fn box_corners(lo: [f32; 3], hi: [f32; 3]) -> [[f32; 3]; 8] {
    core::array::from_fn(|k| core::array::from_fn(|a| if k >> a & 1 == 1 { hi[a] } else { lo[a] }))
}

/// The 6 faces of the box of [`box_corners`], quads of corner numbers wound counter-clockwise
/// seen from outside (so their normals point out of the box).
pub const BOX_QUADS: [[u32; 4]; 6] = [
    [0, 2, 3, 1],
    [4, 5, 7, 6],
    [0, 1, 5, 4],
    [2, 6, 7, 3],
    [0, 4, 6, 2],
    [1, 3, 7, 5],
];

/// Where `.ci/fetch-extra-meshes.sh` puts the real heads it fetches: `$VISEMA_EXTRA_MESHES`
/// when set (the script honours it too), else `<root>/target/extra-meshes`, the script's default.
pub fn fetched_dir() -> PathBuf {
    std::env::var_os("VISEMA_EXTRA_MESHES")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| root().join("target").join("extra-meshes"))
}

/// The path of a file fetched by `.ci/fetch-extra-meshes.sh` (`james.obj`, `template.glb`, ...),
/// or what is [`Missing`] when it has not been fetched.
pub fn fetched(file: &str) -> Result<PathBuf, Missing> {
    let p = fetched_dir().join(file);
    if p.is_file() {
        Ok(p)
    } else {
        Err(Missing::new(
            file,
            format!("not fetched ({} does not exist)", p.display()),
            "sh .ci/fetch-extra-meshes.sh (python3 with venv, and PyPI)",
        ))
    }
}

/// Something a check needs that is not here, with how to get it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Missing {
    /// What is missing: a program (`ffmpeg`), a rustup target, a fetched file.
    pub what: String,
    /// Why it counts as missing: `not found on PATH`, the error of a failed probe, ...
    pub why: String,
    /// How to get it: `apt-get install ffmpeg`, `rustup target add ...`.
    pub hint: String,
}

impl Missing {
    /// A missing thing, why, and how to get it.
    pub fn new(what: impl Into<String>, why: impl Into<String>, hint: impl Into<String>) -> Self {
        Missing {
            what: what.into(),
            why: why.into(),
            hint: hint.into(),
        }
    }
}

impl fmt::Display for Missing {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}: {}; to get it: {}", self.what, self.why, self.hint)
    }
}

/// Whether a skip is a failure here: the environment variable `CI` is `true` (or `1`/`yes`,
/// in any case), as CI services and `.ci/run` set it.
pub fn in_ci() -> bool {
    std::env::var("CI").is_ok_and(|v| {
        let v = v.trim();
        v.eq_ignore_ascii_case("true") || v == "1" || v.eq_ignore_ascii_case("yes")
    })
}

/// Whether `program` runs: `program probe...` starts and exits with success. `hint` says how
/// to install it (`apt-get install ffmpeg`).
pub fn tool(program: &str, probe: &[&str], hint: &str) -> Result<(), Missing> {
    let shown = || {
        let mut s = String::from(program);
        for a in probe {
            s.push(' ');
            s.push_str(a);
        }
        s
    };
    match Command::new(program)
        .args(probe)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
    {
        Ok(s) if s.success() => Ok(()),
        Ok(s) => Err(Missing::new(
            program,
            format!("`{}` failed ({s})", shown()),
            hint,
        )),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => {
            Err(Missing::new(program, "not found on PATH", hint))
        }
        Err(e) => Err(Missing::new(
            program,
            format!("`{}` cannot run: {e}", shown()),
            hint,
        )),
    }
}

/// Whether the rustup target `triple` is installed; when it is not, `rustup target add` is
/// tried once (it downloads, so it fails offline). A toolchain without rustup is taken as
/// having no extra targets.
pub fn rustup_target(triple: &str) -> Result<(), Missing> {
    let hint = format!("rustup target add {triple}");
    let listed = Command::new("rustup")
        .args(["target", "list", "--installed"])
        .stdin(Stdio::null())
        .output();
    match listed {
        Ok(o)
            if String::from_utf8_lossy(&o.stdout)
                .lines()
                .any(|l| l.trim() == triple) =>
        {
            return Ok(());
        }
        Ok(_) => {}
        Err(e) => {
            return Err(Missing::new(
                format!("the {triple} target"),
                format!("rustup cannot run ({e})"),
                hint,
            ));
        }
    }
    match Command::new("rustup")
        .args(["target", "add", triple])
        .stdin(Stdio::null())
        .output()
    {
        Ok(o) if o.status.success() => Ok(()),
        Ok(o) => {
            let err = String::from_utf8_lossy(&o.stderr);
            let last = err
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("");
            Err(Missing::new(
                format!("the {triple} target"),
                format!("not installed, and `{hint}` failed: {}", last.trim()),
                hint,
            ))
        }
        Err(e) => Err(Missing::new(
            format!("the {triple} target"),
            format!("rustup cannot run ({e})"),
            hint,
        )),
    }
}

/// What the Khronos glTF validator reported on one file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Validation {
    /// Errors found.
    pub errors: u64,
    /// Warnings found.
    pub warnings: u64,
    /// What the validator printed: its messages, one a line, then the counts (for the messages
    /// of failed assertions).
    pub output: String,
}

/// Runs the Khronos glTF validator (npm `gltf-validator`, through the repository's
/// `assets/tools/validate-gltf.mjs`) on a `.glb` or `.gltf` file; [`Missing`] when Node is not
/// installed or cannot load the validator.
///
/// # Panics
/// When the validator ran but printed no counts (the script always prints them).
pub fn khronos_validator(file: &Path) -> Result<Validation, Missing> {
    let hint = "apt-get install nodejs npm; npm install -g gltf-validator";
    tool("node", &["--version"], hint)?;
    let script = root().join("assets/tools/validate-gltf.mjs");
    let o = Command::new("node")
        .arg(&script)
        .arg(file)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| Missing::new("node", format!("cannot run: {e}"), hint))?;
    let output = format!(
        "{}{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    // The script's exit status 3: Node runs, but the validator package does not load.
    if o.status.code() == Some(3) {
        return Err(Missing::new(
            "the npm package gltf-validator",
            format!("node cannot load it: {}", output.trim()),
            "npm install -g gltf-validator",
        ));
    }
    // The last line is `FILE: N errors, N warnings, N infos, N hints (...)`.
    let count = |what: &str| -> Option<u64> {
        let counts = output.lines().rev().find(|l| l.contains(" errors, "))?;
        let (_, counts) = counts.rsplit_once(": ")?;
        let before = counts.split(&format!(" {what}")).next()?;
        before.rsplit(' ').next()?.parse().ok()
    };
    match (count("errors"), count("warnings")) {
        (Some(errors), Some(warnings)) => Ok(Validation {
            errors,
            warnings,
            output,
        }),
        _ => panic!(
            "the glTF validator printed no counts for {} ({}):\n{output}",
            file.display(),
            o.status
        ),
    }
}

/// Runs the Python `script` in Blender (in the background, with factory settings) with `args`
/// after `--`, and returns the JSON text the script prints on its line starting
/// `VISEMA_BLENDER_REPORT ` (how the scripts in `player/play/tools/` report what Blender
/// read); [`Missing`] when Blender is not installed.
///
/// # Panics
/// When Blender runs but no report line comes (the script failed: its output is in the message).
pub fn blender_report<I, S>(script: &Path, args: I) -> Result<String, Missing>
where
    I: IntoIterator<Item = S>,
    S: AsRef<std::ffi::OsStr>,
{
    let hint = "apt-get install blender python3-numpy";
    tool("blender", &["--version"], hint)?;
    let o = Command::new("blender")
        .args(["-b", "--factory-startup", "--python"])
        .arg(script)
        .arg("--")
        .args(args)
        .stdin(Stdio::null())
        .output()
        .map_err(|e| Missing::new("blender", format!("cannot run: {e}"), hint))?;
    let text = String::from_utf8_lossy(&o.stdout);
    match text
        .lines()
        .find_map(|l| l.strip_prefix("VISEMA_BLENDER_REPORT "))
    {
        Some(json) => Ok(json.to_string()),
        None => panic!(
            "no report from Blender running {} ({}):\n{text}\n{}",
            script.display(),
            o.status,
            String::from_utf8_lossy(&o.stderr)
        ),
    }
}

/// Reports that `check` (what the test would have verified, in a few words) did not run
/// because `missing` is not here. Writes one `skipped: ...` line on the real standard error and
/// to the run's `skipped-checks.txt` (see the crate docs).
///
/// # Panics
/// Under `CI=true` (see [`in_ci`]), with the same line: there a skip is a failure.
#[track_caller]
pub fn skip(check: &str, missing: &Missing) {
    let line = format!(
        "skipped: {}: not checked: {check}. Missing {missing}",
        test_name()
    );
    report(&line);
    if in_ci() {
        panic!(
            "{line}\nCI=true: a check that cannot run is a failure (.ci/run installs what the suite uses)"
        );
    }
}

/// Returns from the calling test through [`skip`] when a requirement is [`Missing`]; otherwise
/// evaluates to the requirement's value.
///
/// ```no_run
/// # fn check() {
/// use visema_testkit::{require, tool};
/// require!("the mp4 has video and audio", tool("ffmpeg", &["-version"], "apt-get install ffmpeg"));
/// // ... run ffmpeg ...
/// # }
/// ```
#[macro_export]
macro_rules! require {
    ($check:expr, $requirement:expr $(,)?) => {
        match $requirement {
            ::core::result::Result::Ok(value) => value,
            ::core::result::Result::Err(missing) => {
                $crate::skip($check, &missing);
                return;
            }
        }
    };
}

/// `package --test binary test_name`, as far as the process knows it: the package from
/// `CARGO_PKG_NAME` (cargo sets it when it runs a test), the test binary from the executable's
/// name without cargo's hash, the test from the harness's thread name.
fn test_name() -> String {
    let exe = std::env::current_exe().ok();
    let binary = exe
        .as_deref()
        .and_then(Path::file_stem)
        .and_then(|s| s.to_str())
        .map(|s| {
            s.rsplit_once('-')
                .map_or(s, |(name, _hash)| name)
                .to_string()
        });
    let package = std::env::var("CARGO_PKG_NAME").ok();
    let thread = std::thread::current();
    let test = thread.name().unwrap_or("?");
    match (package, binary) {
        (Some(p), Some(b)) => format!("{p} --test {b} {test}"),
        (None, Some(b)) => format!("{b} {test}"),
        _ => test.to_string(),
    }
}

/// The file skips are appended to: `$VISEMA_SKIPPED_CHECKS`, else `skipped-checks.txt` in the
/// test binary's profile directory (`<target>/<profile>/deps/<binary>` gives
/// `<target>/<profile>/`); `None` for an executable outside cargo's layout.
pub fn skipped_checks_file() -> Option<PathBuf> {
    if let Some(p) = std::env::var_os("VISEMA_SKIPPED_CHECKS").filter(|v| !v.is_empty()) {
        return Some(PathBuf::from(p));
    }
    Some(profile_dir()?.join("skipped-checks.txt"))
}

/// The profile directory of the running test binary (`<target>/<profile>/deps/<binary>` gives
/// `<target>/<profile>/`), or `None` outside cargo's layout.
fn profile_dir() -> Option<PathBuf> {
    let exe = std::env::current_exe().ok()?;
    let deps = exe.parent()?;
    let profile_dir = (deps.file_name()? == "deps").then(|| deps.parent())??;
    Some(profile_dir.to_path_buf())
}

/// Writes `line` to file descriptor 2 directly (`std::io::stderr`, which the harness does not
/// capture, unlike `eprintln!`) and appends it to [`skipped_checks_file`].
fn report(line: &str) {
    let mut err = std::io::stderr().lock();
    let _ = writeln!(err, "{line}");
    let _ = err.flush();
    let Some(path) = skipped_checks_file() else {
        return;
    };
    if let Ok(mut f) = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(path)
    {
        // One write per line, so lines of tests running in parallel do not interleave.
        let _ = f.write_all(format!("{line}\n").as_bytes());
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every face of the box is a planar quad on one side of the box, wound so that its normal
    /// points away from the centre.
    #[test]
    fn box_faces_cover_the_six_sides_wound_outward() {
        let (lo, hi) = ([-1.0, 2.0, 0.5], [3.0, 2.5, 4.0]);
        let v = box_corners(lo, hi);
        let centre: [f32; 3] = core::array::from_fn(|a| 0.5 * (lo[a] + hi[a]));
        let mut sides = Vec::new();
        for q in BOX_QUADS {
            let [a, b, c, d] = q.map(|i| v[i as usize]);
            let e1: [f32; 3] = core::array::from_fn(|k| b[k] - a[k]);
            let e2: [f32; 3] = core::array::from_fn(|k| c[k] - a[k]);
            let n = [
                e1[1] * e2[2] - e1[2] * e2[1],
                e1[2] * e2[0] - e1[0] * e2[2],
                e1[0] * e2[1] - e1[1] * e2[0],
            ];
            // The side's axis: the one all four corners share.
            let axis = (0..3)
                .find(|&k| [b, c, d].iter().all(|p| p[k] == a[k]))
                .expect("a side of the box");
            let out = a[axis] - centre[axis];
            assert!(n[axis] * out > 0.0, "quad {q:?} faces inward");
            sides.push((axis, out > 0.0));
        }
        sides.sort();
        sides.dedup();
        assert_eq!(sides.len(), 6, "each side once");
    }
}
