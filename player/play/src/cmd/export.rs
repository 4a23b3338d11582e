//! `visema-play export PACK PHONES -o OUT.glb`: the animated glTF (skin + morph targets), one
//! LINEAR keyframe per frame of the clock.

use std::path::Path;

use super::{Loaded, emit};
use crate::error::{Error, Result};
use crate::export::gltf::animated_glb;
use crate::timeline::{self, Clock};

/// The keyframes `(time s, pose)` of a finished stream on `clock`.
pub fn keys(stream: &visema_player::Stream, clock: Clock) -> Vec<(f32, visema_player::Pose)> {
    (0..clock.count)
        .map(|k| {
            let t = clock.time(k);
            (t as f32, timeline::pose_at(stream, t))
        })
        .collect()
}

/// Runs the command.
pub fn run(l: &Loaded, stream: &visema_player::Stream, clock: Clock, out: &Path) -> Result<()> {
    if super::extension(out) != "glb" {
        return Err(Error::usage(format!(
            "{}: the output must end in .glb",
            out.display()
        )));
    }
    let bytes =
        animated_glb(&l.pack, &keys(stream, clock)).map_err(|e| Error::at(out.display(), e))?;
    emit(Some(out), &bytes)
}
