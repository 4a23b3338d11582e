//! From a transcription to what every command shows: the player's stream with all phones
//! pushed, sampled on the frame clock (frame `k` at `k / fps` seconds).

use visema_formats::pack::HeadPack;
use visema_player::{Player, Pose, Stream, StreamOptions};

use crate::error::{Error, Result};
use crate::input::Phones;
use crate::output::frame_count;

/// Pushes every phone of `phones` into a new stream and finishes it. Stream warnings (phones the
/// table does not know) are printed on stderr unless `quiet`; with `options.strict` they are
/// errors. `options.interp` is the trajectory model.
pub fn stream(
    player: &Player,
    phones: &Phones,
    options: StreamOptions,
    quiet: bool,
) -> Result<Stream> {
    let it = phones.seq.phones.iter().map(|p| (p.phone, p.start, p.end));
    let s = player
        .batch(it, options)
        .map_err(|e| Error::at(&phones.path, e))?;
    if !quiet {
        for w in s.warnings() {
            eprintln!("visema-play: warning: {}: {w}", phones.path);
        }
    }
    Ok(s)
}

/// The pose at `t_s` of a finished stream (rest outside the utterance).
pub fn pose_at(stream: &Stream, t_s: f64) -> Pose {
    // A finished stream always answers; rest is the safe reading should it not.
    stream.pose_at(t_s).unwrap_or(Pose::REST)
}

/// The most frames one command makes (about 1.9 hours at 25 fps).
pub const MAX_FRAMES: usize = 200_000;

/// The frame clock: `count` frames at `fps`, frame `k` at `k / fps` s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Clock {
    /// Frames per second.
    pub fps: f64,
    /// Number of frames.
    pub count: usize,
}

impl Clock {
    /// Frames covering `duration_s`.
    pub fn covering(duration_s: f64, fps: f64) -> Clock {
        Clock {
            fps,
            count: frame_count(duration_s, fps),
        }
    }

    /// Frames covering `duration_s`, refused beyond [`MAX_FRAMES`] (a transcription or audio
    /// file claiming days of speech would otherwise exhaust memory).
    pub fn checked(duration_s: f64, fps: f64) -> Result<Clock> {
        let c = Clock::covering(duration_s, fps);
        if c.count > MAX_FRAMES {
            return Err(Error::usage(format!(
                "{duration_s:.1} s at {fps} fps is {} frames, more than the {MAX_FRAMES} this command makes; lower --fps or split the utterance",
                c.count
            )));
        }
        Ok(c)
    }

    /// Time of frame `k`, s.
    pub fn time(&self, k: usize) -> f64 {
        k as f64 / self.fps
    }
}

/// Checks a `--fps` value.
pub fn check_fps(fps: f64) -> Result<f64> {
    if fps.is_finite() && (1.0..=240.0).contains(&fps) {
        Ok(fps)
    } else {
        Err(Error::usage(format!(
            "--fps {fps} is out of range (1 to 240 frames per second)"
        )))
    }
}

/// Deformed vertex buffers, reused frame after frame.
#[derive(Clone, Debug)]
pub struct Buffers {
    /// Positions, mesh frame.
    pub positions: Vec<[f32; 3]>,
    /// Normals, mesh frame.
    pub normals: Vec<[f32; 3]>,
}

impl Buffers {
    /// Buffers holding the rest mesh.
    pub fn rest(pack: &HeadPack) -> Buffers {
        Buffers {
            positions: pack.mesh.positions.clone(),
            normals: pack.mesh.normals.clone(),
        }
    }

    /// Deforms for `pose` (every rig vertex rewritten from rest).
    pub fn deform(&mut self, player: &Player, pose: &Pose) -> Result<()> {
        player
            .deform(pose, &mut self.positions, &mut self.normals)
            .map_err(Error::bare)
    }
}
