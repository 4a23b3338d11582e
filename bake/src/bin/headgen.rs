//! `visema-headgen`: writes the procedural reference head.
//!
//! ```text
//! visema-headgen [--triangles N] -o OUT.glb [--landmarks OUT.json] [--obj OUT.obj]
//! ```
//!
//! Every output is written to a temporary file beside it and renamed into place, so a failed run
//! never leaves a partial file.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use visema_bake::headgen::{self, HeadParams};

const USAGE: &str =
    "usage: visema-headgen [--triangles N] -o OUT.glb [--landmarks OUT.json] [--obj OUT.obj]

Writes the procedural reference head (glTF 2.0 binary: metres, +Y up, facing +Z, origin at the
mouth) with parts skin, upper_teeth, lower_teeth, tongue, eye_left, eye_right.

  --triangles N      target triangle count (default 30000; 5000 to 8000000)
  -o, --output FILE  the .glb to write
  --landmarks FILE   also write the landmarks (P1-P4, TMJ; metres) as JSON
  --obj FILE         also write the head as Wavefront OBJ
  -h, --help         show this help";

struct Args {
    params: HeadParams,
    glb: Option<PathBuf>,
    landmarks: Option<PathBuf>,
    obj: Option<PathBuf>,
}

fn parse(args: &[String]) -> Result<Option<Args>, String> {
    let mut out = Args {
        params: HeadParams::default(),
        glb: None,
        landmarks: None,
        obj: None,
    };
    let mut it = args.iter();
    while let Some(a) = it.next() {
        let mut value = |name: &str| {
            it.next()
                .cloned()
                .ok_or_else(|| format!("{name} needs a value"))
        };
        match a.as_str() {
            "-h" | "--help" => return Ok(None),
            "--triangles" => {
                let v = value("--triangles")?;
                out.params.triangles = v
                    .parse()
                    .map_err(|_| format!("--triangles {v:?} is not a whole number"))?;
            }
            "-o" | "--output" => out.glb = Some(value(a)?.into()),
            "--landmarks" => out.landmarks = Some(value(a)?.into()),
            "--obj" => out.obj = Some(value(a)?.into()),
            other => return Err(format!("unknown argument {other:?}")),
        }
    }
    if out.glb.is_none() && out.obj.is_none() {
        return Err("no output: give -o OUT.glb (and/or --obj OUT.obj)".into());
    }
    Ok(Some(out))
}

/// Writes `bytes` to `path` through a temporary file in the same directory and a rename.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), String> {
    let name = path
        .file_name()
        .ok_or_else(|| format!("{}: not a file path", path.display()))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".tmp{}", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let result = std::fs::write(&tmp, bytes).and_then(|()| std::fs::rename(&tmp, path));
    if let Err(e) = result {
        let _ = std::fs::remove_file(&tmp);
        return Err(format!("cannot write {}: {e}", path.display()));
    }
    Ok(())
}

fn run(args: Args) -> Result<(), String> {
    let head = headgen::generate(&args.params).map_err(|e| e.to_string())?;
    if let Some(p) = &args.glb {
        write_atomic(p, &headgen::write_glb(&head))?;
    }
    if let Some(p) = &args.landmarks {
        write_atomic(p, head.landmarks.to_json().as_bytes())?;
    }
    if let Some(p) = &args.obj {
        write_atomic(p, headgen::write_obj(&head).as_bytes())?;
    }
    eprintln!(
        "visema-headgen: {} triangles, {} vertices",
        head.triangle_count(),
        head.vertex_count()
    );
    Ok(())
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    match parse(&args) {
        Ok(None) => {
            println!("{USAGE}");
            ExitCode::SUCCESS
        }
        Ok(Some(a)) => match run(a) {
            Ok(()) => ExitCode::SUCCESS,
            Err(e) => {
                eprintln!("visema-headgen: {e}");
                ExitCode::FAILURE
            }
        },
        Err(e) => {
            eprintln!("visema-headgen: {e}\n\n{USAGE}");
            ExitCode::from(2)
        }
    }
}
