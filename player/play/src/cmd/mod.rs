//! The subcommands, one module each, and what they share: loading a pack (or the embedded
//! reference head) with a transcription into a player stream, and writing outputs atomically.

pub mod align;
pub mod curves;
pub mod demo;
pub mod export;
pub mod inspect;
pub mod plot;
pub mod pose;
pub mod render;
pub mod retarget;
pub mod say;
pub mod trace;
pub mod visemes;

use std::path::Path;

use visema_formats::pack::{self, HeadPack};
use visema_player::{Interp, Player, Stream, StreamOptions};

use crate::atomic;
use crate::error::{Error, Result};
use crate::input::{self, Phones, TranscriptOptions};
use crate::measure::Gauges;
use crate::speech::source::{self, PhoneSource};
use crate::timeline;

/// How a transcription is read and interpreted (`--tier`, `--alphabet`, `--lang`, `--strict`).
#[derive(Clone, Debug)]
pub struct PhoneArgs {
    /// The transcription file, or a recording with its text.
    pub source: PhoneSource,
    /// Reading options.
    pub read: TranscriptOptions,
    /// `--lang`: a built-in tag or a TABLE.toml.
    pub lang: Option<String>,
}

/// A pack, a transcription and the player built from them.
pub struct Loaded {
    /// The pack's path (for messages).
    pub pack_path: String,
    /// The decoded pack.
    pub pack: HeadPack,
    /// The timed phones.
    pub phones: Phones,
    /// The player.
    pub player: Player,
}

impl Loaded {
    /// The player for `pack` (called `pack_path` in messages) and `phones`, with the language
    /// table `lang` (a built-in tag or a TABLE.toml), else the pack's, else the one the phones'
    /// alphabet implies.
    pub fn new(
        pack: HeadPack,
        pack_path: String,
        phones: Phones,
        lang: Option<&str>,
    ) -> Result<Loaded> {
        let table = input::choose_language(lang, Some(&pack), phones.seq.alphabet)?;
        let player = Player::new(&pack, table).map_err(|e| Error::at(&pack_path, e))?;
        Ok(Loaded {
            pack_path,
            pack,
            phones,
            player,
        })
    }

    /// Streams the phones through the player: unknown phones are errors with `strict`, the
    /// fiducials move by `interp`; the player's warnings go to stderr unless `quiet`.
    pub fn stream(&self, strict: bool, interp: Interp, quiet: bool) -> Result<Stream> {
        let options = StreamOptions { strict, interp };
        timeline::stream(&self.player, &self.phones, options, quiet)
    }

    /// The gauges that measure the mouth on the deformed mesh; an error naming the pack when
    /// its rig's lip or corner vertices are not in the mesh.
    pub fn gauges(&self) -> Result<Gauges> {
        Gauges::new(&self.pack).ok_or_else(|| {
            Error::at(
                &self.pack_path,
                crate::error::Cause::Usage(
                    "the rig's lip or corner vertices are outside the mesh".into(),
                ),
            )
        })
    }
}

/// What messages call the head that commands play when no pack is given.
pub const EMBEDDED_HEAD: &str = demo::DEMO_HEAD;

/// The pack at `path`, or with `None` the embedded demo head baked ([`demo::bake_demo_head`]) (saying so unless
/// `quiet`), and the name messages give it.
pub fn read_head(path: Option<&Path>, quiet: bool) -> Result<(HeadPack, String)> {
    match path {
        Some(p) => Ok((input::read_pack(p)?, p.display().to_string())),
        None => {
            if !quiet {
                eprintln!("visema-play: baking the {EMBEDDED_HEAD} (give --pack for another)");
            }
            let baked = demo::bake_demo_head()?;
            let pack = pack::read(&baked.bytes).map_err(|e| Error::at(EMBEDDED_HEAD, e))?;
            Ok((pack, EMBEDDED_HEAD.to_string()))
        }
    }
}

/// Reads the pack (or bakes the embedded demo head, [`read_head`]) and the phones, and
/// builds the player; `--lang`, else the language of the recording's voice, chooses the table.
pub fn load_head(pack: Option<&Path>, args: &PhoneArgs, quiet: bool) -> Result<Loaded> {
    load_head_checked(pack, args, quiet, |_| Ok(()))
}

/// [`load_head`], with `check` run on the phones before the head is read or baked, so that
/// phones that do not fit the rest of the input are refused first.
pub fn load_head_checked(
    pack: Option<&Path>,
    args: &PhoneArgs,
    quiet: bool,
    check: impl FnOnce(&Phones) -> Result<()>,
) -> Result<Loaded> {
    let phones = source::read_phones(&args.source, &args.read, args.lang.as_deref(), quiet)?;
    check(&phones)?;
    let (pack, name) = read_head(pack, quiet)?;
    let lang = args.lang.as_deref().or(args.source.implied_lang());
    Loaded::new(pack, name, phones, lang)
}

/// Reads the pack at `pack_path` and the phones, and builds the player ([`load_head`]).
pub fn load(pack_path: &Path, args: &PhoneArgs, quiet: bool) -> Result<Loaded> {
    load_head(Some(pack_path), args, quiet)
}

/// Writes `bytes` to `path` atomically, or to stdout when `path` is `None` or `-`.
pub fn emit(path: Option<&Path>, bytes: &[u8]) -> Result<()> {
    match path {
        Some(p) if p.as_os_str() != "-" => {
            atomic::write_file(p, bytes).map_err(|e| Error::at(p.display(), e))
        }
        _ => {
            use std::io::Write;
            let mut out = std::io::stdout().lock();
            out.write_all(bytes)
                .and_then(|_| out.flush())
                .map_err(|e| Error::at("<stdout>", e))
        }
    }
}

/// The lower-case extension of a path (empty when none).
pub fn extension(p: &Path) -> String {
    p.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

/// Fixed-decimal number text with no negative zero (deterministic CSV/TSV cells).
pub fn fixed(v: f64, decimals: usize) -> String {
    if !v.is_finite() {
        return "nan".into();
    }
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    #[test]
    fn fixed_has_no_negative_zero() {
        assert_eq!(super::fixed(-0.00001, 4), "0.0000");
        assert_eq!(super::fixed(-1.5, 2), "-1.50");
        assert_eq!(super::fixed(f64::NAN, 2), "nan");
    }
}
