//! Output writers: PNG frames ([`png`]), animated GIF with per-frame median-cut palettes
//! ([`gif`]), H.264 + AAC MP4 through an external ffmpeg ([`mp4`]), and the progress line shown
//! during long renders ([`progress`]).
//!
//! Frame times follow the audio clock: frame `k` shows time `k / fps` seconds, and
//! [`frame_count`] frames cover a clip of a given length.

pub mod gif;
pub mod mp4;
pub mod png;
pub mod progress;

/// Frames needed to cover `duration_s` seconds at `fps` frames per second: frame `k` shows
/// `[k / fps, (k + 1) / fps)`, so this is `ceil(duration_s · fps)` (at least 1). A duration that
/// is a whole number of frames up to 1e-6 frame is not rounded up.
pub fn frame_count(duration_s: f64, fps: f64) -> usize {
    if !(duration_s.is_finite() && fps.is_finite()) || duration_s <= 0.0 || fps <= 0.0 {
        return 1;
    }
    let f = duration_s * fps;
    let n = (f - 1e-6).ceil();
    (n.max(1.0).min(u32::MAX as f64)) as usize
}

/// Time shown by frame `k` at `fps`, seconds.
pub fn frame_time(k: usize, fps: f64) -> f64 {
    k as f64 / fps
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frames_cover_the_clip() {
        assert_eq!(frame_count(1.0, 25.0), 25);
        assert_eq!(frame_count(1.01, 25.0), 26);
        assert_eq!(frame_count(0.0, 25.0), 1);
        assert_eq!(frame_count(2.0 / 3.0, 30.0), 20);
        assert_eq!(frame_time(50, 25.0), 2.0);
    }
}
