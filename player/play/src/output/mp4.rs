//! MP4 (H.264 video, AAC audio) through an external `ffmpeg`: raw RGB frames are piped to its
//! standard input; the file is written to a temporary sibling and renamed when ffmpeg succeeds.

use std::io::{Read, Write};
use std::path::Path;
use std::process::{Child, ChildStdin, Command, Stdio};

use crate::atomic::TempPath;
use crate::render::Image;

/// Why the MP4 could not be made.
#[derive(Debug, thiserror::Error)]
pub enum Mp4Error {
    /// No `ffmpeg` on PATH.
    #[error(
        "ffmpeg was not found on PATH; install it (e.g. `apt-get install ffmpeg`) or write a .gif or a directory of PNG frames instead"
    )]
    NoFfmpeg,
    /// ffmpeg could not be started or fed.
    #[error("ffmpeg: {0}")]
    Io(#[from] std::io::Error),
    /// ffmpeg exited with an error.
    #[error("ffmpeg failed ({status}): {message}")]
    Failed {
        /// Exit status as text.
        status: String,
        /// The last line ffmpeg printed.
        message: String,
    },
    /// A frame of the wrong size.
    #[error("frame is {0}x{1}, the video is {2}x{3}")]
    Size(u32, u32, u32, u32),
}

/// Whether `ffmpeg` can be run.
pub fn ffmpeg_available() -> bool {
    Command::new("ffmpeg")
        .arg("-version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// An MP4 being encoded.
pub struct Mp4Writer {
    child: Child,
    stdin: Option<ChildStdin>,
    stderr: Option<std::thread::JoinHandle<String>>,
    tmp: TempPath,
    width: u32,
    height: u32,
}

impl Mp4Writer {
    /// Starts ffmpeg for `width × height` frames at `fps`, muxing `audio` (any file ffmpeg reads)
    /// when given. Odd sizes are padded by one pixel (yuv420p needs even sides).
    pub fn start(
        dest: &Path,
        width: u32,
        height: u32,
        fps: f64,
        audio: Option<&Path>,
    ) -> Result<Mp4Writer, Mp4Error> {
        let tmp = TempPath::new(dest);
        let mut cmd = Command::new("ffmpeg");
        cmd.args(["-hide_banner", "-nostdin", "-loglevel", "error", "-y"]);
        cmd.args(["-f", "rawvideo", "-pix_fmt", "rgb24", "-s"]);
        cmd.arg(format!("{width}x{height}"));
        cmd.arg("-r").arg(format!("{fps}"));
        cmd.args(["-i", "-"]);
        if let Some(a) = audio {
            cmd.arg("-i").arg(a);
            cmd.args([
                "-map", "0:v:0", "-map", "1:a:0", "-c:a", "aac", "-b:a", "160k",
            ]);
        }
        cmd.args(["-vf", "pad=ceil(iw/2)*2:ceil(ih/2)*2"]);
        cmd.args([
            "-c:v", "libx264", "-pix_fmt", "yuv420p", "-crf", "18", "-preset", "medium",
        ]);
        cmd.args([
            "-movflags",
            "+faststart",
            "-map_metadata",
            "-1",
            "-fflags",
            "+bitexact",
        ]);
        cmd.args([
            "-flags:v",
            "+bitexact",
            "-flags:a",
            "+bitexact",
            "-f",
            "mp4",
        ]);
        cmd.arg(tmp.path());
        cmd.stdin(Stdio::piped())
            .stdout(Stdio::null())
            .stderr(Stdio::piped());
        let mut child = match cmd.spawn() {
            Ok(c) => c,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Err(Mp4Error::NoFfmpeg),
            Err(e) => return Err(Mp4Error::Io(e)),
        };
        let stdin = child.stdin.take();
        // Drain stderr on a thread so ffmpeg never blocks on a full pipe.
        let stderr = child.stderr.take().map(|mut s| {
            std::thread::spawn(move || {
                let mut text = String::new();
                let _ = s.read_to_string(&mut text);
                text
            })
        });
        Ok(Mp4Writer {
            child,
            stdin,
            stderr,
            tmp,
            width,
            height,
        })
    }

    /// Sends the next frame.
    pub fn add(&mut self, img: &Image) -> Result<(), Mp4Error> {
        if img.width != self.width || img.height != self.height {
            return Err(Mp4Error::Size(
                img.width,
                img.height,
                self.width,
                self.height,
            ));
        }
        match self.stdin.as_mut() {
            Some(s) => match s.write_all(&img.rgb) {
                Ok(()) => Ok(()),
                // ffmpeg died: report its own message.
                Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Err(self.wait_failed()),
                Err(e) => Err(Mp4Error::Io(e)),
            },
            None => Err(Mp4Error::Io(std::io::Error::other("ffmpeg input closed"))),
        }
    }

    fn wait_failed(&mut self) -> Mp4Error {
        self.stdin = None;
        let status = self
            .child
            .wait()
            .map(|s| s.to_string())
            .unwrap_or_else(|e| e.to_string());
        Mp4Error::Failed {
            status,
            message: self.take_stderr(),
        }
    }

    fn take_stderr(&mut self) -> String {
        let text = self
            .stderr
            .take()
            .and_then(|h| h.join().ok())
            .unwrap_or_default();
        text.lines()
            .rev()
            .find(|l| !l.trim().is_empty())
            .unwrap_or("no message")
            .trim()
            .to_string()
    }

    /// Closes the input, waits for ffmpeg and moves the finished file into place.
    pub fn finish(mut self) -> Result<(), Mp4Error> {
        self.stdin = None;
        let status = self.child.wait()?;
        if !status.success() {
            return Err(Mp4Error::Failed {
                status: status.to_string(),
                message: self.take_stderr(),
            });
        }
        let _ = self.take_stderr();
        let tmp = std::mem::replace(&mut self.tmp, TempPath::new(Path::new(".visema-unused")));
        tmp.commit()?;
        Ok(())
    }
}

impl Drop for Mp4Writer {
    fn drop(&mut self) {
        // An abandoned encode: stop ffmpeg; TempPath removes its partial file.
        self.stdin = None;
        if let Ok(None) = self.child.try_wait() {
            let _ = self.child.kill();
        }
        let _ = self.child.wait();
    }
}
