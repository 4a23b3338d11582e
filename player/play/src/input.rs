//! Reading the command's inputs: head packs, transcriptions (any format and alphabet the formats
//! crate reads), language tables (built in or TOML), WAVE headers. Every error names the file.

use std::path::Path;

use visema_formats::lang::LanguageTable;
use visema_formats::pack::{self, HeadPack};
use visema_formats::phone::{self, Alphabet, MapOptions, PhoneSequence};
use visema_formats::transcript::{self, ReadOptions};

use crate::error::{Error, Result};
use crate::wav::{self, WavInfo};

/// Reads a whole file.
pub fn read_bytes(path: &Path) -> Result<Vec<u8>> {
    std::fs::read(path).map_err(|e| Error::at(path.display(), e))
}

/// Reads and validates a head pack.
pub fn read_pack(path: &Path) -> Result<HeadPack> {
    let bytes = read_bytes(path)?;
    pack::read(&bytes).map_err(|e| Error::at(path.display(), e))
}

/// How to read a transcription (the `--tier`, `--item`, `--alphabet`, `--strict` options).
#[derive(Clone, Debug, Default)]
pub struct TranscriptOptions {
    /// TextGrid tier (or delimited label column, or aligner JSON tier).
    pub tier: Option<String>,
    /// HTK master label file: the entry to read (its file name or stem, e.g. `sa1`).
    pub item: Option<String>,
    /// Alphabet name (`ipa`, `xsampa`, `espeak`, `arpabet`); detected when `None`.
    pub alphabet: Option<String>,
    /// Unknown labels are errors (otherwise pauses with a warning).
    pub strict: bool,
}

/// A transcription read and mapped onto canonical phones.
#[derive(Clone, Debug)]
pub struct Phones {
    /// The file it came from.
    pub path: String,
    /// The timed phones (pauses `_`, contiguous from 0).
    pub seq: PhoneSequence,
}

impl Phones {
    /// End of the last phone, seconds.
    pub fn end(&self) -> f64 {
        self.seq.phones.last().map_or(0.0, |p| p.end)
    }
}

/// Reads a transcription file and maps its labels. Warnings (unknown labels in lenient mode,
/// dropped zero-length segments) are printed on stderr unless `quiet`.
pub fn read_phones(path: &Path, opts: &TranscriptOptions, quiet: bool) -> Result<Phones> {
    let bytes = read_bytes(path)?;
    let name = path.display().to_string();
    let ro = ReadOptions {
        tier: opts.tier.clone(),
        item: opts.item.clone(),
        ..ReadOptions::new(name.clone())
    };
    let t = transcript::read(&bytes, &ro).map_err(|e| Error::at(&name, e))?;
    let alphabet = match &opts.alphabet {
        None => None,
        Some(a) => Some(Alphabet::from_name(a).ok_or_else(|| {
            Error::usage(format!(
                "unknown alphabet '{a}' (use ipa, xsampa, espeak or arpabet)"
            ))
        })?),
    };
    let seq = phone::map_transcript_with(
        &t,
        &MapOptions {
            alphabet,
            lenient: !opts.strict,
        },
    )
    .map_err(|e| Error::at(&name, e))?;
    if !quiet {
        for w in &seq.warnings {
            eprintln!("visema-play: warning: {name}: {w}");
        }
    }
    if seq.phones.is_empty() {
        return Err(Error::at(
            &name,
            crate::error::Cause::Usage("the transcription has no phones".into()),
        ));
    }
    Ok(Phones { path: name, seq })
}

/// The language table named by `--lang` (a built-in tag or a TOML file); `None` when not given.
pub fn read_language(lang: Option<&str>) -> Result<Option<LanguageTable>> {
    let Some(l) = lang else { return Ok(None) };
    if visema_player::BUILTIN_LANGUAGES.contains(&l) {
        return visema_player::builtin_table(l)
            .map(Some)
            .map_err(Error::bare);
    }
    let p = Path::new(l);
    let is_file = p
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("toml"))
        || p.exists();
    if !is_file {
        return Err(Error::usage(format!(
            "unknown language '{l}': use {} or a TABLE.toml file",
            visema_player::BUILTIN_LANGUAGES.join(", ")
        )));
    }
    let bytes = read_bytes(p)?;
    let src = String::from_utf8(bytes).map_err(|e| {
        Error::at(
            p.display(),
            crate::error::Cause::Usage(format!(
                "not UTF-8 text (byte {})",
                e.utf8_error().valid_up_to()
            )),
        )
    })?;
    LanguageTable::from_toml_named(&src, &p.display().to_string())
        .map(Some)
        .map_err(Error::bare)
}

/// The table to use: `--lang` if given, else the pack's own, else by the transcription's
/// alphabet (ARPAbet → en-US, otherwise pt-BR).
pub fn choose_language(
    lang: Option<&str>,
    pack: Option<&HeadPack>,
    alphabet: Alphabet,
) -> Result<LanguageTable> {
    if let Some(t) = read_language(lang)? {
        return Ok(t);
    }
    if let Some(bytes) = pack.and_then(|p| p.language.as_ref()) {
        return LanguageTable::from_bytes(bytes).map_err(Error::bare);
    }
    let tag = if alphabet == Alphabet::Arpabet {
        "en-US"
    } else {
        "pt-BR"
    };
    visema_player::builtin_table(tag).map_err(Error::bare)
}

/// Reads a WAVE file's header.
pub fn read_wav(path: &Path) -> Result<WavInfo> {
    let bytes = read_bytes(path)?;
    wav::parse(&bytes).map_err(|e| Error::at(path.display(), e))
}
