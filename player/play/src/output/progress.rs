//! Progress of a long job on stderr: a redrawn bar when stderr is a terminal, a plain line every
//! 10 % otherwise (logs, CI), nothing when quiet.

use std::io::{IsTerminal, Write};

/// How progress is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mode {
    /// Nothing.
    Quiet,
    /// A bar redrawn in place (terminal).
    Bar,
    /// A line every 10 %.
    Lines,
}

impl Mode {
    /// `Quiet` when `quiet`, else `Bar` on a terminal and `Lines` otherwise.
    pub fn detect(quiet: bool) -> Mode {
        if quiet {
            Mode::Quiet
        } else if std::io::stderr().is_terminal() {
            Mode::Bar
        } else {
            Mode::Lines
        }
    }
}

/// Counts done units out of a total and shows it.
#[derive(Debug)]
pub struct Progress {
    mode: Mode,
    label: String,
    total: usize,
    shown: usize,
}

impl Progress {
    /// A progress display for `total` units named by `label` (e.g. "render").
    pub fn new(mode: Mode, label: &str, total: usize) -> Progress {
        Progress {
            mode,
            label: label.to_string(),
            total: total.max(1),
            shown: usize::MAX,
        }
    }

    /// The line shown after `done` units (without the leading carriage return).
    pub fn line(&self, done: usize) -> String {
        let done = done.min(self.total);
        let width = 30;
        let fill = done * width / self.total;
        format!(
            "{} [{}{}] {}/{} frames ({}%)",
            self.label,
            "#".repeat(fill),
            "-".repeat(width - fill),
            done,
            self.total,
            done * 100 / self.total
        )
    }

    /// Records that `done` units are complete.
    pub fn update(&mut self, done: usize) {
        let pct = done.min(self.total) * 100 / self.total;
        let mut err = std::io::stderr().lock();
        match self.mode {
            Mode::Quiet => {}
            Mode::Bar => {
                if pct != self.shown {
                    let _ = write!(err, "\r{}", self.line(done));
                    let _ = err.flush();
                    self.shown = pct;
                }
            }
            Mode::Lines => {
                let step = pct / 10;
                if step != self.shown && (step > 0 || done == 0) {
                    let _ = writeln!(err, "{}", self.line(done));
                    self.shown = step;
                }
            }
        }
    }

    /// Ends the display (a newline after the bar).
    pub fn finish(&mut self) {
        if self.mode == Mode::Bar {
            let _ = writeln!(std::io::stderr());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_shows_count_and_percent() {
        let p = Progress::new(Mode::Quiet, "render", 40);
        assert_eq!(
            p.line(10),
            "render [#######-----------------------] 10/40 frames (25%)"
        );
        assert!(p.line(99).contains("40/40 frames (100%)"));
    }
}
