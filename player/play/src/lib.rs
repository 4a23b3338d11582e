//! visema-play: the desktop command around the visema runtime.
//!
//! The library behind the `visema-play` binary, one module per job:
//! * [`render`]: the software renderer (camera, rasterizer, shading);
//! * [`output`]: PNG frames, animated GIF, MP4 through ffmpeg, the progress line;
//! * [`wav`]: the RIFF/WAVE header reader that gives an audio file's duration;
//! * [`export`]: the animated glTF export (skin + morph targets) and static .glb meshes;
//! * [`atomic`]: temp-file-and-rename writes, so a failed run leaves no partial output.
#![deny(unsafe_code)]

pub mod atomic;
pub mod export;
pub mod output;
pub mod render;
pub mod wav;

#[cfg(test)]
mod testmesh;
