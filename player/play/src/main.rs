//! `visema-play`: the desktop command around the visema runtime. Run with no arguments for the
//! demo on the embedded MakeHuman head and sample utterance (results under `out/`).

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use clap::{Args, Parser, Subcommand, ValueEnum};
use visema_bake::{Axis, LandmarksFile};
use visema_play::cmd::{self, PhoneArgs};
use visema_play::curves::Rig;
use visema_play::curves::rhubarb::Extended;
use visema_play::error::{Cause, Error, Result};
use visema_play::input::TranscriptOptions;
use visema_play::render::Framing;
use visema_play::retarget::Drive;
use visema_play::retarget::fit::FitOptions;
use visema_play::speech::source::{PhoneInput, PhoneSource, Text};
use visema_play::speech::{self, AlignSpec, VoiceSpec};
use visema_play::timeline::{self, Clock};
use visema_player::{Interp, Stream, StreamOptions};

#[derive(Parser, Debug)]
#[command(
    name = "visema-play",
    version,
    about = "Speech-synchronized facial animation: visemes, traces, poses, renders, glTF export, plots",
    long_about = "Speech-synchronized facial animation (De Martino & Leite). With no command, runs the demo on the embedded MakeHuman head and sample utterance and writes the results under out/."
)]
struct Cli {
    /// Print nothing but errors (no progress, no warnings, no summary).
    #[arg(short, long, global = true)]
    quiet: bool,
    #[command(subcommand)]
    command: Option<Command>,
}

/// How the transcription is read.
#[derive(Args, Debug, Clone)]
struct PhoneOpts {
    /// TextGrid tier to read (default: a tier named phones/phone/..., or the only interval tier).
    #[arg(long)]
    tier: Option<String>,
    /// HTK master label file (.mlf): the entry to read, by file name or stem (default: the only
    /// entry).
    #[arg(long)]
    item: Option<String>,
    /// Alphabet of the labels: ipa, xsampa, espeak, arpabet (default: detected).
    #[arg(long)]
    alphabet: Option<String>,
    /// Language table: pt-BR, en-US or a TABLE.toml (default: the pack's, else by alphabet).
    #[arg(long)]
    lang: Option<String>,
    /// Unknown labels and phones are errors (default: shown as pauses, with a warning).
    #[arg(long)]
    strict: bool,
}

impl PhoneOpts {
    fn to_args(&self, source: PhoneSource) -> PhoneArgs {
        PhoneArgs {
            source,
            read: TranscriptOptions {
                tier: self.tier.clone(),
                item: self.item.clone(),
                alphabet: self.alphabet.clone(),
                strict: self.strict,
            },
            lang: self.lang.clone(),
        }
    }
}

/// The speech a command plays: where the phones come from, how they are read and how the
/// fiducials move (what trace, render, export, plot, curves and retarget share).
#[derive(Args, Debug, Clone)]
struct SpeechOpts {
    #[command(flatten)]
    phones: PhoneInput,
    #[command(flatten)]
    opts: PhoneOpts,
    #[command(flatten)]
    motion: MotionOpts,
}

impl SpeechOpts {
    /// Where the phones come from and how they are read.
    fn args(&self) -> Result<PhoneArgs> {
        Ok(self.opts.to_args(self.phones.source()?))
    }

    /// The trajectory model.
    fn interp(&self) -> Interp {
        self.motion.interp.into()
    }

    /// `--audio`, the recording.
    fn audio(&self) -> Option<PathBuf> {
        self.phones.audio.clone()
    }
}

/// A head pack and the speech it plays: what trace, render, export and plot share.
#[derive(Args, Debug, Clone)]
struct Played {
    /// Head pack (.vpk) made by visema-bake.
    pack: PathBuf,
    #[command(flatten)]
    speech: SpeechOpts,
}

impl Played {
    /// Checks `fps`, loads the pack and the phones and streams the phones through the player,
    /// then runs `then` on them and the checked `fps`.
    fn play<T>(
        &self,
        fps: f64,
        quiet: bool,
        then: impl FnOnce(&cmd::Loaded, &Stream, f64) -> Result<T>,
    ) -> Result<T> {
        let fps = timeline::check_fps(fps)?;
        let speech = &self.speech;
        let l = cmd::load(&self.pack, &speech.args()?, quiet)?;
        let options = StreamOptions {
            strict: speech.opts.strict,
            interp: speech.interp(),
        };
        let stream = timeline::stream(&l.player, &l.phones, options, quiet)?;
        then(&l, &stream, fps)
    }
}

/// How the fiducials move between the targets.
#[derive(Args, Debug, Clone)]
struct MotionOpts {
    /// Trajectory model: damped (critically damped approach: short phones undershoot, lips move
    /// at real speeds, bilabials aim beyond contact) or hermite (the paper's eq. 9: every target
    /// reached exactly, with zero velocity).
    #[arg(long, value_enum, default_value = "damped")]
    interp: InterpArg,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum InterpArg {
    /// Critically damped third-order approach to the targets (the default).
    Damped,
    /// Cubic Hermite with zero tangents through every target (paper eq. 9).
    Hermite,
}

impl From<InterpArg> for Interp {
    fn from(a: InterpArg) -> Interp {
        match a {
            InterpArg::Damped => Interp::Damped,
            InterpArg::Hermite => Interp::Hermite,
        }
    }
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum FramingArg {
    /// Mouth, chin and nose base.
    Lower,
    /// The whole head.
    Full,
}

/// The rigs `curves` writes for.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum RigArg {
    /// The 52 ARKit blend shapes (CSV or JSON).
    Arkit,
    /// The 15 Oculus visemes (CSV or JSON).
    Oculus,
    /// Rhubarb Lip Sync cues A-H, X (TSV, JSON or XML).
    Rhubarb,
    /// A TalkingHead animation template of ARKit weights (JSON).
    Talkinghead,
}

/// The avatar rigs `retarget` drives.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum DriveArg {
    /// The ARKit blend shapes.
    Arkit,
    /// The Oculus visemes.
    Oculus,
}

/// Names of the Oculus visemes in the curves.
#[derive(Clone, Copy, Debug, ValueEnum)]
enum OculusNamesArg {
    /// sil PP FF TH DD kk CH SS nn RR aa E ih oh ou (OVRLipSync).
    Ovr,
    /// viseme_sil ... viseme_U (Ready Player Me).
    Rpm,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Bake the embedded MakeHuman head, play the sample utterance, write video, trace, plot,
    /// preview and pack under out/ (the default command).
    Demo {
        /// Output directory.
        #[arg(long, default_value = "out")]
        out: PathBuf,
        /// Frames per second of the video.
        #[arg(long, default_value_t = 25.0)]
        fps: f64,
        /// Video size, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "480x480", value_parser = cmd::render::parse_size)]
        size: (u32, u32),
    },
    /// List the context-dependent visemes of a transcription (TSV on stdout).
    Visemes {
        /// Timed phonetic transcription (TextGrid, HTK .lab, .pho, TSV/CSV, JSON).
        phones: PathBuf,
        #[command(flatten)]
        opts: PhoneOpts,
        /// Write to this file instead of stdout.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// One CSV row per frame: pose, fiducials, and the mouth measured on the deformed mesh.
    Trace {
        #[command(flatten)]
        played: Played,
        /// Frames per second.
        #[arg(long, default_value_t = 25.0)]
        fps: f64,
        /// Write to this file instead of stdout.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// The mesh deformed by one pose, in its own frame and units (.obj or .glb).
    Pose {
        /// Head pack.
        pack: PathBuf,
        #[command(flatten)]
        pose: cmd::pose::PoseArgs,
        /// Output .obj or .glb.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Render the speaking head (software renderer) to .mp4 (ffmpeg), .gif or a PNG directory.
    Render {
        #[command(flatten)]
        played: Played,
        /// Frames per second.
        #[arg(long, default_value_t = 25.0)]
        fps: f64,
        /// Image size, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "480x480", value_parser = cmd::render::parse_size)]
        size: (u32, u32),
        /// What the camera frames.
        #[arg(long, value_enum, default_value = "lower")]
        framing: FramingArg,
        /// Supersampling per axis (1 = none, 2 = 2x2).
        #[arg(long, default_value_t = 2)]
        supersample: u32,
        /// Output: OUT.mp4, OUT.gif or a directory for frame_NNNNN.png.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Animated glTF 2.0 (.glb): jaw joint + lip morph targets, one keyframe per frame.
    Export {
        #[command(flatten)]
        played: Played,
        /// Keyframes per second.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Output .glb.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Plot the fiducial trajectories, jaw and aperture with the phone labels (.png or .svg).
    Plot {
        #[command(flatten)]
        played: Played,
        /// Samples per second of the curves.
        #[arg(long, default_value_t = 200.0)]
        fps: f64,
        /// Output .png or .svg.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Weights or cues for the rigs people already have: ARKit, Oculus visemes, Rhubarb Lip
    /// Sync, TalkingHead.
    Curves {
        #[command(flatten)]
        speech: SpeechOpts,
        /// The rig.
        #[arg(long, value_enum)]
        rig: RigArg,
        /// Head pack whose trajectories drive the curves (default: the embedded MakeHuman head).
        #[arg(long)]
        pack: Option<PathBuf>,
        /// Frames per second.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Rhubarb: the extended shapes to use, among G, H and X (as Rhubarb's option).
        #[arg(long, default_value = "GHX")]
        extended_shapes: String,
        /// Oculus: the names of the visemes.
        #[arg(long, value_enum, default_value = "ovr")]
        oculus_names: OculusNamesArg,
        /// Output: .csv/.json (arkit, oculus), .tsv/.json/.xml (rhubarb), .json (talkinghead).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Animate an avatar's own ARKit or Oculus morph targets (glTF in, the same glTF with an
    /// animation out).
    Retarget {
        /// The avatar (.glb), skinned or not, with ARKit or Oculus morph targets.
        avatar: PathBuf,
        #[command(flatten)]
        speech: SpeechOpts,
        /// Keyframes per second.
        #[arg(long, default_value_t = 30.0)]
        fps: f64,
        /// Fit the avatar's shapes to our deformation of its own baked head (bounded least
        /// squares over the mouth, bilabials closed); reports the residual per frame.
        #[arg(long)]
        fit: bool,
        /// The rig to drive (default: ARKit when the avatar has its mouth shapes, else Oculus).
        #[arg(long, value_enum)]
        rig: Option<DriveArg>,
        /// Without --fit: head pack whose trajectories drive the mapping (default: the embedded
        /// reference head).
        #[arg(long)]
        pack: Option<PathBuf>,
        /// --fit: the avatar's up axis (default +y).
        #[arg(long)]
        up: Option<String>,
        /// --fit: where the avatar's face looks (default +z).
        #[arg(long)]
        forward: Option<String>,
        /// --fit: landmarks of the avatar's mouth (JSON, world coordinates in metres).
        #[arg(long)]
        landmarks: Option<PathBuf>,
        /// Also write the mapping, the weights and the fit's residuals as JSON.
        #[arg(long)]
        report: Option<PathBuf>,
        /// Output .glb.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Speak TEXT with espeak-ng (feature `espeak`) and write the speech with its exact phone
    /// timings: .wav, .TextGrid, .json, .tsv, or animated as .mp4/.gif (render) or .glb (export).
    Say {
        /// What to say (or --text-file).
        #[arg(required_unless_present = "text_file")]
        text: Option<String>,
        /// A UTF-8 file holding what to say.
        #[arg(long, conflicts_with = "text")]
        text_file: Option<PathBuf>,
        /// espeak-ng voice (pt-br, en-us, ...; default: from --lang, else pt-br).
        #[arg(long)]
        voice: Option<String>,
        /// espeak-ng voice variant (f1..f5, m1..m7, klatt, ...).
        #[arg(long)]
        variant: Option<String>,
        /// Speaking rate, words per minute (80 to 450).
        #[arg(long, default_value_t = 175, value_parser = clap::value_parser!(u32).range(80..=450))]
        rate: u32,
        /// Base pitch, 0 to 100.
        #[arg(long, default_value_t = 50, value_parser = clap::value_parser!(u32).range(0..=100))]
        pitch: u32,
        /// Language: pt-BR, en-US (the voice, and the table of animated outputs) or a TABLE.toml.
        #[arg(long)]
        lang: Option<String>,
        /// Head pack for .mp4/.gif/.glb (default: the embedded MakeHuman head).
        #[arg(long)]
        pack: Option<PathBuf>,
        /// Frames per second of .mp4/.gif/.glb.
        #[arg(long, default_value_t = 25.0)]
        fps: f64,
        /// Video size, WIDTHxHEIGHT pixels.
        #[arg(long, default_value = "480x480", value_parser = cmd::render::parse_size)]
        size: (u32, u32),
        /// Phonemes without a phone mapping are errors.
        #[arg(long)]
        strict: bool,
        #[command(flatten)]
        motion: MotionOpts,
        /// Output: .wav, .TextGrid, .json, .tsv, .mp4, .gif or .glb.
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Align a recording to its text (espeak-ng reference + DTW; feature `espeak`): a TextGrid
    /// with words, phones and per-word confidence.
    Align {
        /// The recording (WAVE).
        audio: PathBuf,
        /// What it says.
        #[arg(
            long,
            required_unless_present = "text_file",
            conflicts_with = "text_file"
        )]
        text: Option<String>,
        /// A UTF-8 file holding what it says.
        #[arg(long)]
        text_file: Option<PathBuf>,
        /// Language of the text: pt-BR or en-US (chooses the espeak voice).
        #[arg(long)]
        lang: Option<String>,
        /// espeak-ng voice of the reference (overrides --lang's).
        #[arg(long)]
        voice: Option<String>,
        /// Output .TextGrid (words, phones, confidence) or .json (phones).
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Serve the web player (web/) on 127.0.0.1 and print its URL: the head speaking in the
    /// browser, with drag-and-drop of your own pack, WAVE and transcription.
    Serve {
        #[command(flatten)]
        args: visema_play::serve::ServeArgs,
    },
    /// A JSON summary of a head pack.
    Inspect {
        /// Head pack.
        pack: PathBuf,
        /// Write to this file instead of stdout.
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
}

/// Runs the command; what it wrote, for the one-line summary on stderr (`None`: it wrote to
/// stdout, or has nothing to add).
fn run(command: Command, quiet: bool) -> Result<Option<String>> {
    let wrote =
        |output: &Path, details: String| Some(format!("wrote {}{details}", output.display()));
    Ok(match command {
        Command::Demo { out, fps, size } => {
            let fps = timeline::check_fps(fps)?;
            let written = cmd::demo::run(&out, fps, size, quiet)?;
            let listed: String = written
                .iter()
                .map(|p| format!("\n  {}", p.display()))
                .collect();
            Some(format!("demo: wrote{listed}"))
        }
        Command::Visemes {
            phones,
            opts,
            output,
        } => {
            let text = cmd::visemes::run(&opts.to_args(phones.into()), quiet)?;
            cmd::emit(output.as_deref(), text.as_bytes())?;
            None
        }
        Command::Trace {
            played,
            fps,
            output,
        } => {
            let text = played.play(fps, quiet, |l, stream, fps| {
                let dur = cmd::render::duration(l, played.speech.audio().as_deref(), fps, quiet)?;
                cmd::trace::csv(l, stream, Clock::checked(dur, fps)?)
            })?;
            cmd::emit(output.as_deref(), text.as_bytes())?;
            None
        }
        Command::Pose { pack, pose, output } => {
            cmd::pose::run(&pack, &pose, &output)?;
            wrote(&output, String::new())
        }
        Command::Render {
            played,
            fps,
            size,
            framing,
            supersample,
            output,
        } => {
            let r = played.play(fps, quiet, |l, stream, fps| {
                let args = cmd::render::RenderArgs {
                    audio: played.speech.audio(),
                    fps,
                    size,
                    framing: match framing {
                        FramingArg::Lower => Framing::LowerFace,
                        FramingArg::Full => Framing::FullFace,
                    },
                    supersample,
                    quiet,
                };
                cmd::render::run(l, stream, &args, &output)
            })?;
            let audio = if r.with_audio { ", with audio" } else { "" };
            let details = format!(" ({} frames at {} fps{audio})", r.frames, r.fps);
            wrote(&output, details)
        }
        Command::Export {
            played,
            fps,
            output,
        } => {
            let (clock, fps) = played.play(fps, quiet, |l, stream, fps| {
                let clock = Clock::checked(l.phones.end(), fps)?;
                cmd::export::run(l, stream, clock, &output)?;
                Ok((clock, fps))
            })?;
            wrote(
                &output,
                format!(" ({} keyframes at {fps} fps)", clock.count),
            )
        }
        Command::Plot {
            played,
            fps,
            output,
        } => {
            played.play(fps, quiet, |l, stream, fps| {
                cmd::plot::run(l, stream, Clock::checked(l.phones.end(), fps)?, &output)
            })?;
            wrote(&output, String::new())
        }
        Command::Curves {
            speech,
            rig,
            pack,
            fps,
            extended_shapes,
            oculus_names,
            output,
        } => {
            let fps = timeline::check_fps(fps)?;
            let args = cmd::curves::CurvesArgs {
                interp: speech.interp(),
                rig: match rig {
                    RigArg::Arkit => Rig::Arkit,
                    RigArg::Oculus => Rig::Oculus,
                    RigArg::Rhubarb => Rig::Rhubarb,
                    RigArg::Talkinghead => Rig::TalkingHead,
                },
                pack,
                fps,
                audio: speech.audio(),
                extended: Extended::parse(&extended_shapes).map_err(Error::bare)?,
                oculus_names: match oculus_names {
                    OculusNamesArg::Ovr => cmd::curves::OculusNames::Ovr,
                    OculusNamesArg::Rpm => cmd::curves::OculusNames::Rpm,
                },
                quiet,
            };
            let n = cmd::curves::run(&speech.args()?, &args, &output)?;
            wrote(&output, format!(" ({n} lines)"))
        }
        Command::Retarget {
            avatar,
            speech,
            fps,
            fit,
            rig,
            pack,
            up,
            forward,
            landmarks,
            report,
            output,
        } => {
            let fps = timeline::check_fps(fps)?;
            let axis = |flag: &str, v: Option<String>| -> Result<Option<Axis>> {
                v.map(|s| {
                    Axis::parse(&s).ok_or_else(|| {
                        Error::usage(format!("{flag} {s}: use +x, -x, +y, -y, +z or -z"))
                    })
                })
                .transpose()
            };
            let landmarks = match landmarks {
                Some(p) => {
                    let bytes = visema_play::input::read_bytes(&p)?;
                    let name = p.display().to_string();
                    let l = LandmarksFile::parse(&bytes, &name)
                        .map_err(|e| Error::at(&name, Cause::Usage(e.to_string())))?;
                    Some((l, name))
                }
                None => None,
            };
            let args = cmd::retarget::RetargetArgs {
                interp: speech.interp(),
                audio: speech.audio(),
                fps,
                fit,
                drive: rig.map(|r| match r {
                    DriveArg::Arkit => Drive::Arkit,
                    DriveArg::Oculus => Drive::Oculus,
                }),
                pack,
                fit_options: FitOptions {
                    up: axis("--up", up)?,
                    forward: axis("--forward", forward)?,
                    landmarks,
                },
                report,
                quiet,
            };
            let s = cmd::retarget::run(&avatar, &speech.args()?, &args, &output)?;
            let shapes = s.drive.name();
            wrote(
                &output,
                format!(
                    " ({} keyframes at {fps} fps of its {shapes} shapes)",
                    s.frames
                ),
            )
        }
        Command::Say {
            text,
            text_file,
            voice,
            variant,
            rate,
            pitch,
            lang,
            pack,
            fps,
            size,
            strict,
            motion,
            output,
        } => {
            let fps = timeline::check_fps(fps)?;
            let name = speech::source::choose_voice(voice.as_deref(), lang.as_deref())?;
            let args = cmd::say::SayArgs {
                interp: motion.interp.into(),
                text: text_arg(text, text_file),
                voice: VoiceSpec {
                    variant,
                    rate_wpm: rate,
                    pitch,
                    ..VoiceSpec::new(&name)
                },
                lang,
                pack,
                fps,
                size,
                strict,
                quiet,
            };
            let s = cmd::say::run(&args, &output)?;
            let details = format!(
                " ({:.2} s, {} words, {} phonemes)",
                s.duration_s, s.words, s.phonemes
            );
            wrote(&output, details)
        }
        Command::Align {
            audio,
            text,
            text_file,
            lang,
            voice,
            output,
        } => {
            let name = speech::source::choose_voice(voice.as_deref(), lang.as_deref())?;
            let text = text_arg(text, text_file);
            let a = cmd::align::run(&audio, &text, &AlignSpec::new(&name), &output, quiet)?;
            let a = &a.alignment;
            let details = format!(
                " ({} words, {} phonemes, confidence {:.2})",
                a.words.len(),
                a.phonemes.len(),
                a.confidence
            );
            wrote(&output, details)
        }
        Command::Serve { args } => {
            visema_play::serve::run(&args, quiet)?;
            None
        }
        Command::Inspect { pack, output } => {
            let text = cmd::inspect::run(&pack)?;
            cmd::emit(output.as_deref(), text.as_bytes())?;
            None
        }
    })
}

/// `TEXT` or `--text-file F` (clap makes sure one is given).
fn text_arg(text: Option<String>, file: Option<PathBuf>) -> Text {
    match (text, file) {
        (Some(t), _) => Text::Inline(t),
        (None, Some(f)) => Text::File(f),
        (None, None) => Text::Inline(String::new()),
    }
}

fn main() -> ExitCode {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            // --help and --version are not errors.
            if !e.use_stderr() {
                let _ = e.print();
                return ExitCode::SUCCESS;
            }
            // One line, like every other error: clap's first paragraph, joined.
            let text = e.render().to_string();
            let first = text.split("\n\n").next().unwrap_or("");
            let line: Vec<&str> = first
                .lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect();
            let line = line.join(" ");
            let line = line.strip_prefix("error: ").unwrap_or(&line);
            eprintln!("visema-play: error: {line} (see visema-play --help)");
            return ExitCode::from(2);
        }
    };
    let command = cli.command.unwrap_or(Command::Demo {
        out: PathBuf::from("out"),
        fps: 25.0,
        size: (480, 480),
    });
    match run(command, cli.quiet) {
        Ok(summary) => {
            if let Some(line) = summary.filter(|_| !cli.quiet) {
                eprintln!("{line}");
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("visema-play: error: {e}");
            ExitCode::FAILURE
        }
    }
}
