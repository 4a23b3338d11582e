//! `visema-play pose PACK [--viseme V | --jaw-deg A ... ] -o OUT.obj|OUT.glb`: the mesh deformed
//! by one hand-set (or one viseme's) pose, in the mesh's own frame and units.

use std::path::Path;

use visema_player::{Player, Pose};

use super::{emit, extension};
use crate::error::{Error, Result};
use crate::export::gltf::static_glb;
use crate::input;
use crate::obj;
use crate::timeline::Buffers;

/// The hand-set pose parameters (`None` = not given = 0); also the `pose` command's options.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct PoseArgs {
    /// A viseme of the language table (e.g. a, u, p1; rest).
    #[arg(long)]
    pub viseme: Option<String>,
    /// Jaw opening, degrees (positive opens).
    #[arg(long, allow_negative_numbers = true)]
    pub jaw_deg: Option<f32>,
    /// Jaw translation forward (head y), mm.
    #[arg(long, allow_negative_numbers = true)]
    pub jaw_ty: Option<f32>,
    /// Jaw translation up (head z), mm.
    #[arg(long, allow_negative_numbers = true)]
    pub jaw_tz: Option<f32>,
    /// Upper-lip offset X,Y,Z (mm, head frame).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3)]
    pub upper: Option<[f32; 3]>,
    /// Lower-lip offset X,Y,Z (mm, head frame, before the jaw).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3)]
    pub lower: Option<[f32; 3]>,
    /// Right-corner offset X,Y,Z (mm, head frame; mirrored on the left).
    #[arg(long, allow_hyphen_values = true, value_parser = parse_vec3)]
    pub corner: Option<[f32; 3]>,
    /// Language table for --viseme.
    #[arg(long)]
    pub lang: Option<String>,
}

/// Parses `X,Y,Z` (mm).
pub fn parse_vec3(s: &str) -> std::result::Result<[f32; 3], String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!(
            "'{s}' is not X,Y,Z (three comma-separated numbers)"
        ));
    }
    let mut v = [0.0f32; 3];
    for (k, p) in parts.iter().enumerate() {
        v[k] = p
            .parse::<f32>()
            .map_err(|_| format!("'{p}' in '{s}' is not a number"))?;
        if !v[k].is_finite() {
            return Err(format!("'{p}' in '{s}' is not finite"));
        }
    }
    Ok(v)
}

/// Runs the command: writes the deformed mesh to `out` (.obj or .glb).
pub fn run(pack_path: &Path, args: &PoseArgs, out: &Path) -> Result<()> {
    let ext = extension(out);
    if ext != "obj" && ext != "glb" {
        return Err(Error::usage(format!(
            "{}: the output must end in .obj or .glb",
            out.display()
        )));
    }
    let pack = input::read_pack(pack_path)?;
    let table = input::choose_language(
        args.lang.as_deref(),
        Some(&pack),
        visema_formats::phone::Alphabet::Ipa,
    )?;
    let player = Player::new(&pack, table).map_err(|e| Error::at(pack_path.display(), e))?;
    let hand = args.jaw_deg.is_some()
        || args.jaw_ty.is_some()
        || args.jaw_tz.is_some()
        || args.upper.is_some()
        || args.lower.is_some()
        || args.corner.is_some();
    let pose = match &args.viseme {
        Some(_) if hand => {
            return Err(Error::usage(
                "--viseme cannot be combined with --jaw-*/--upper/--lower/--corner",
            ));
        }
        Some(v) => player
            .pose_for_viseme(v)
            .map_err(|e| Error::at(pack_path.display(), e))?,
        None => {
            let f = |v: Option<f32>| -> Result<f32> {
                match v {
                    Some(x) if !x.is_finite() => {
                        Err(Error::usage("pose values must be finite numbers"))
                    }
                    Some(x) => Ok(x),
                    None => Ok(0.0),
                }
            };
            Pose {
                jaw_deg: f(args.jaw_deg)?,
                jaw_ty_mm: f(args.jaw_ty)?,
                jaw_tz_mm: f(args.jaw_tz)?,
                upper: args.upper.unwrap_or([0.0; 3]),
                lower: args.lower.unwrap_or([0.0; 3]),
                corner: args.corner.unwrap_or([0.0; 3]),
                ..Pose::REST
            }
        }
    };
    let mut buf = Buffers::rest(&pack);
    buf.deform(&player, &pose)?;
    let bytes = if ext == "obj" {
        obj::write(&pack, &buf.positions, &buf.normals).into_bytes()
    } else {
        static_glb(&pack, &buf.positions, &buf.normals).map_err(|e| Error::at(out.display(), e))?
    };
    emit(Some(out), &bytes)
}

#[cfg(test)]
mod tests {
    #[test]
    fn vectors_parse_or_say_why() {
        assert_eq!(super::parse_vec3("1, -2.5,3").unwrap(), [1.0, -2.5, 3.0]);
        assert!(super::parse_vec3("1,2").unwrap_err().contains("X,Y,Z"));
        assert!(super::parse_vec3("1,x,2").unwrap_err().contains("'x'"));
        assert!(super::parse_vec3("1,inf,2").is_err());
    }
}
