//! The demo (the README's main command): bake the embedded reference head, play the embedded
//! sample utterance, and write the video, trace, plot, bake preview and pack under `out/`.

use std::path::Path;

use crate::error::{Error, Result};

/// Runs the demo into `out`.
pub fn run(out: &Path, fps: f64, size: (u32, u32), quiet: bool) -> Result<()> {
    let _ = (out, fps, size, quiet);
    Err(Error::usage(
        "the demo's embedded assets are not in this build yet",
    ))
}
