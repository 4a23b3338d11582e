//! `visema-bake MESH -o PACK [--landmarks L.json] [--preview P.png] [--report R.json]`
//!
//! Bakes a head mesh (.glb, .gltf, .obj) into a visema head pack. On failure prints one line
//! naming the file and the cause, exits with status 1 and changes nothing: the outputs are
//! written all or nothing (`visema_io::atomic::write_all`: every temporary file first, then the
//! renames, and the files already replaced are put back when a rename fails).

use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use clap::Parser;
use visema_bake::{Axis, BakeError, BakeOptions, LandmarksFile, Unit, preview};
use visema_formats::pack::Role;

/// Bake a head mesh (glTF or OBJ) into a visema head pack.
#[derive(Parser, Debug)]
#[command(name = "visema-bake", version, about)]
struct Cli {
    /// Head mesh: .glb, .gltf (external buffers next to it) or .obj.
    mesh: PathBuf,
    /// Output head pack.
    #[arg(short = 'o', long = "output", value_name = "PACK")]
    output: PathBuf,
    /// Landmarks JSON in mesh coordinates: {"p1":[x,y,z],"p2":..,"p3":..,"p4":..,"tmj":..,
    /// "unit":"cm"}; any subset, the rest is detected.
    #[arg(long, value_name = "LANDMARKS.json")]
    landmarks: Option<PathBuf>,
    /// Write a check image (front and side views of the regions, jaw weight and landmarks).
    #[arg(long, value_name = "PREVIEW.png")]
    preview: Option<PathBuf>,
    /// Write a JSON report (counts, landmarks, mouth line, timings, warnings).
    #[arg(long, value_name = "REPORT.json")]
    report: Option<PathBuf>,
    /// Mesh unit: m, dm, cm, mm or um (default: metres for glTF, inferred from the size for OBJ).
    #[arg(long, value_name = "UNIT")]
    unit: Option<String>,
    /// Mesh up axis: +x, -x, +y, -y, +z, -z (default +y).
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    up: Option<String>,
    /// Mesh forward axis, where the face looks (default +z).
    #[arg(long, value_name = "AXIS", allow_hyphen_values = true)]
    forward: Option<String>,
    /// Override a part's role: NAME=ROLE with ROLE one of skin, upper-teeth, lower-teeth,
    /// tongue, eyes, other, mouth-cavity, upper-gums, lower-gums (repeatable; the lower
    /// teeth, lower gums and tongue ride the jaw).
    #[arg(long = "role", value_name = "NAME=ROLE")]
    roles: Vec<String>,
    /// Drop the triangles that fill a gap between the lips (they stretch across the opening
    /// mouth; dropping them leaves a hole at rest).
    #[arg(long)]
    drop_joining: bool,
    /// No progress lines on stderr.
    #[arg(short, long)]
    quiet: bool,
}

fn parse_role(s: &str) -> Option<Role> {
    Role::ALL
        .into_iter()
        .find(|r| r.name() == s.trim().to_ascii_lowercase())
}

fn option_err(file: &Path, reason: String) -> BakeError {
    BakeError::Option {
        file: file.display().to_string(),
        reason,
    }
}

fn options(cli: &Cli) -> Result<BakeOptions, BakeError> {
    let mut opts = BakeOptions {
        drop_joining: cli.drop_joining,
        ..BakeOptions::default()
    };
    if let Some(u) = &cli.unit {
        opts.unit = Some(Unit::parse(u).ok_or_else(|| {
            option_err(&cli.mesh, format!("--unit {u:?}: use m, dm, cm, mm or um"))
        })?);
    }
    for (flag, val, slot) in [
        ("--up", &cli.up, &mut opts.up),
        ("--forward", &cli.forward, &mut opts.forward),
    ] {
        if let Some(v) = val {
            *slot = Some(Axis::parse(v).ok_or_else(|| {
                option_err(
                    &cli.mesh,
                    format!("{flag} {v:?}: use +x, -x, +y, -y, +z or -z"),
                )
            })?);
        }
    }
    for r in &cli.roles {
        let Some((name, role)) = r.rsplit_once('=') else {
            return Err(option_err(
                &cli.mesh,
                format!("--role {r:?}: expected NAME=ROLE"),
            ));
        };
        let role = parse_role(role).ok_or_else(|| {
            option_err(
                &cli.mesh,
                format!(
                    "--role {r:?}: unknown role {role:?} ({})",
                    Role::ALL.map(Role::name).join(", ")
                ),
            )
        })?;
        opts.roles.push((name.to_string(), role));
    }
    if let Some(path) = &cli.landmarks {
        let name = path.display().to_string();
        let bytes = std::fs::read(path).map_err(|source| BakeError::Read {
            file: name.clone(),
            source,
        })?;
        opts.landmarks = Some(LandmarksFile::parse(&bytes, &name)?);
        opts.landmarks_name = Some(name);
    }
    Ok(opts)
}

/// Writes the outputs all or nothing.
fn write_all(outputs: &[(&Path, &[u8])]) -> Result<(), BakeError> {
    visema_io::atomic::write_all(outputs).map_err(|e| BakeError::Write {
        file: e.path.display().to_string(),
        source: e.source,
    })
}

fn run(cli: &Cli) -> Result<(), BakeError> {
    let opts = options(cli)?;
    let quiet = cli.quiet;
    let start = Instant::now();
    let mut progress = |msg: &str| {
        if !quiet {
            eprintln!(
                "visema-bake: [{:6.2} s] {msg}",
                start.elapsed().as_secs_f64()
            );
        }
    };
    let mut out = visema_bake::bake_file_with_progress(&cli.mesh, &opts, &mut progress)?;
    let png = match &cli.preview {
        Some(path) => {
            progress("rendering the preview");
            let t = Instant::now();
            let png = preview::render(&out.pack, &out.report.mouth.line_head_mm).map_err(|e| {
                BakeError::Write {
                    file: path.display().to_string(),
                    source: std::io::Error::other(e),
                }
            })?;
            out.report
                .stages
                .push(visema_bake::report::StageTime::since("preview", t));
            Some(png)
        }
        None => None,
    };
    let report = out.report.to_json();
    let mut outputs: Vec<(&Path, &[u8])> = vec![(cli.output.as_path(), out.bytes.as_slice())];
    if let (Some(p), Some(png)) = (&cli.preview, &png) {
        outputs.push((p.as_path(), png.as_slice()));
    }
    if let Some(p) = &cli.report {
        outputs.push((p.as_path(), report.as_slice()));
    }
    write_all(&outputs)?;
    if !quiet {
        let r = &out.report;
        for w in &r.warnings {
            eprintln!("visema-bake: warning: {w}");
        }
        eprintln!(
            "visema-bake: {} -> {}: {} vertices, {} upper, {} lower, {} jaw, {} joining triangles, mouth {:.1} mm, {:.0} ms",
            cli.mesh.display(),
            cli.output.display(),
            r.counts.vertices,
            r.counts.upper_vertices,
            r.counts.lower_vertices,
            r.counts.jaw_vertices,
            r.mouth.joining_triangles,
            r.mouth.width_mm,
            r.total_ms()
        );
    }
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(&cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            // One line: the error already names the file.
            let msg = e.to_string().replace('\n', " ");
            eprintln!("visema-bake: {msg}");
            ExitCode::FAILURE
        }
    }
}
