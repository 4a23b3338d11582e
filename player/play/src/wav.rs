//! The RIFF/WAVE header: enough to know an audio file's sample rate, layout and duration.
//!
//! Chunks are walked from byte 12 (with their padding to even sizes) until both `fmt ` and
//! `data` are found. A `data` chunk whose declared size runs past the end of the file (streaming
//! writers leave 0 or 0xFFFFFFFF there) is taken to end at the end of the file; any other chunk
//! that runs past the end is an error.

/// What the header says.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct WavInfo {
    /// Format tag: 1 PCM, 3 IEEE float, 6 A-law, 7 µ-law, 0xFFFE extensible.
    pub format_tag: u16,
    /// Interleaved channels.
    pub channels: u16,
    /// Sample frames per second, Hz.
    pub sample_rate: u32,
    /// Bytes per sample frame (all channels).
    pub block_align: u16,
    /// Bits per sample of one channel.
    pub bits_per_sample: u16,
    /// Byte offset of the first sample in the file.
    pub data_offset: u64,
    /// Bytes of sample data present in the file.
    pub data_bytes: u64,
}

impl WavInfo {
    /// Whole sample frames in the data.
    pub fn frames(&self) -> u64 {
        self.data_bytes / self.block_align as u64
    }

    /// Duration, seconds.
    pub fn duration_s(&self) -> f64 {
        self.frames() as f64 / self.sample_rate as f64
    }
}

/// Why a file is not a usable WAVE file; offsets are bytes from the start of the file.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum WavError {
    /// Fewer than 12 bytes.
    #[error("too short to be a WAVE file ({0} bytes)")]
    TooShort(usize),
    /// The file does not start with `RIFF....WAVE`.
    #[error("not a RIFF/WAVE file (no 'RIFF' + 'WAVE' at byte 0)")]
    NotWave,
    /// A 64-bit RIFF (RF64/BW64), which this reader does not handle.
    #[error("RF64/BW64 WAVE files are not supported; convert to a plain WAVE file")]
    Rf64,
    /// A chunk header or body runs past the end of the file.
    #[error("chunk '{id}' at byte {offset} runs past the end of the file")]
    Truncated {
        /// Chunk id (printable form).
        id: String,
        /// Offset of its header.
        offset: u64,
    },
    /// The `fmt ` chunk is missing, or comes after `data` and cannot be found.
    #[error("no 'fmt ' chunk")]
    NoFmt,
    /// No `data` chunk.
    #[error("no 'data' chunk")]
    NoData,
    /// The `fmt ` chunk's content is unusable.
    #[error("bad 'fmt ' chunk at byte {offset}: {why}")]
    BadFmt {
        /// Offset of the chunk header.
        offset: u64,
        /// What is wrong.
        why: &'static str,
    },
}

fn u16_at(b: &[u8], o: usize) -> Option<u16> {
    Some(u16::from_le_bytes(b.get(o..o + 2)?.try_into().ok()?))
}

fn u32_at(b: &[u8], o: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(o..o + 4)?.try_into().ok()?))
}

fn printable(id: &[u8]) -> String {
    id.iter()
        .map(|&c| {
            if (0x20..0x7f).contains(&c) {
                c as char
            } else {
                '?'
            }
        })
        .collect()
}

/// Reads the header of a WAVE file held in `bytes`. Never panics; cost: one walk over the chunk
/// headers.
pub fn parse(bytes: &[u8]) -> Result<WavInfo, WavError> {
    if bytes.len() < 12 {
        return Err(WavError::TooShort(bytes.len()));
    }
    match &bytes[0..4] {
        b"RIFF" => {}
        b"RF64" | b"BW64" => return Err(WavError::Rf64),
        _ => return Err(WavError::NotWave),
    }
    if &bytes[8..12] != b"WAVE" {
        return Err(WavError::NotWave);
    }
    let mut fmt: Option<(u64, u16, u16, u32, u16, u16)> = None;
    let mut data: Option<(u64, u64)> = None;
    let mut off = 12usize;
    while off + 8 <= bytes.len() && (fmt.is_none() || data.is_none()) {
        let id = &bytes[off..off + 4];
        let size = u32_at(bytes, off + 4).unwrap_or(0) as usize;
        let body = off + 8;
        let available = bytes.len() - body;
        if id == b"data" {
            data = Some((body as u64, size.min(available) as u64));
            if size > available {
                break;
            }
        } else if size > available {
            return Err(WavError::Truncated {
                id: printable(id),
                offset: off as u64,
            });
        } else if id == b"fmt " {
            let bad = |why| WavError::BadFmt {
                offset: off as u64,
                why,
            };
            if size < 16 {
                return Err(bad("shorter than 16 bytes"));
            }
            let b = &bytes[body..body + size];
            let mut tag = u16_at(b, 0).unwrap_or(0);
            let channels = u16_at(b, 2).unwrap_or(0);
            let rate = u32_at(b, 4).unwrap_or(0);
            let align = u16_at(b, 12).unwrap_or(0);
            let bits = u16_at(b, 14).unwrap_or(0);
            if tag == 0xFFFE && size >= 26 {
                // WAVE_FORMAT_EXTENSIBLE: the real tag opens the sub-format GUID.
                tag = u16_at(b, 24).unwrap_or(tag);
            }
            if channels == 0 {
                return Err(bad("zero channels"));
            }
            if rate == 0 {
                return Err(bad("zero sample rate"));
            }
            if align == 0 {
                return Err(bad("zero block alignment"));
            }
            fmt = Some((off as u64, tag, channels, rate, align, bits));
        }
        // Chunks are padded to an even size.
        off = body.saturating_add(size).saturating_add(size & 1);
    }
    let (_, format_tag, channels, sample_rate, block_align, bits_per_sample) =
        fmt.ok_or(WavError::NoFmt)?;
    let (data_offset, data_bytes) = data.ok_or(WavError::NoData)?;
    Ok(WavInfo {
        format_tag,
        channels,
        sample_rate,
        block_align,
        bits_per_sample,
        data_offset,
        data_bytes,
    })
}

/// A 16-bit PCM mono WAVE file of `samples` (used by tests and the demo's fallbacks).
pub fn pcm16_mono(sample_rate: u32, samples: &[i16]) -> Vec<u8> {
    let data = (samples.len() * 2) as u32;
    let mut v = Vec::with_capacity(44 + data as usize);
    v.extend_from_slice(b"RIFF");
    v.extend_from_slice(&(36 + data).to_le_bytes());
    v.extend_from_slice(b"WAVEfmt ");
    v.extend_from_slice(&16u32.to_le_bytes());
    v.extend_from_slice(&1u16.to_le_bytes());
    v.extend_from_slice(&1u16.to_le_bytes());
    v.extend_from_slice(&sample_rate.to_le_bytes());
    v.extend_from_slice(&(sample_rate * 2).to_le_bytes());
    v.extend_from_slice(&2u16.to_le_bytes());
    v.extend_from_slice(&16u16.to_le_bytes());
    v.extend_from_slice(b"data");
    v.extend_from_slice(&data.to_le_bytes());
    for s in samples {
        v.extend_from_slice(&s.to_le_bytes());
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn duration_of_a_plain_file() {
        let w = pcm16_mono(22050, &vec![0; 22050 * 3 / 2]);
        let i = parse(&w).unwrap();
        assert_eq!(
            (i.channels, i.sample_rate, i.bits_per_sample),
            (1, 22050, 16)
        );
        assert!((i.duration_s() - 1.5).abs() < 1e-12);
    }

    #[test]
    fn extra_chunks_padding_and_streamed_size() {
        let mut w = pcm16_mono(16000, &vec![0; 1600]);
        // Insert an odd-sized LIST chunk before fmt.
        let mut list = b"LIST".to_vec();
        list.extend_from_slice(&3u32.to_le_bytes());
        list.extend_from_slice(b"abc\0");
        w.splice(12..12, list);
        assert!((parse(&w).unwrap().duration_s() - 0.1).abs() < 1e-12);
        // A streaming writer's 0xFFFFFFFF data size: the data ends at the end of the file.
        let n = w.len();
        let d = n - 3200 - 4;
        w[d..d + 4].copy_from_slice(&u32::MAX.to_le_bytes());
        assert!((parse(&w).unwrap().duration_s() - 0.1).abs() < 1e-12);
    }

    #[test]
    fn corrupt_files_are_errors_not_panics() {
        let w = pcm16_mono(8000, &[1, 2, 3, 4]);
        assert_eq!(parse(&w[..5]), Err(WavError::TooShort(5)));
        assert_eq!(parse(b"RIFX\0\0\0\0WAVEfmt "), Err(WavError::NotWave));
        let mut z = w.clone();
        z[24..28].copy_from_slice(&0u32.to_le_bytes());
        assert!(matches!(
            parse(&z),
            Err(WavError::BadFmt { offset: 12, .. })
        ));
        assert_eq!(
            parse(&w[..20]),
            Err(WavError::Truncated {
                id: "fmt ".into(),
                offset: 12
            })
        );
        assert_eq!(parse(&w[..36]), Err(WavError::NoData));
        // Every truncation and every single-byte corruption: no panic.
        for n in 0..w.len() {
            let _ = parse(&w[..n]);
            for v in [0u8, 0xff] {
                let mut c = w.clone();
                c[n] = v;
                let _ = parse(&c);
            }
        }
    }
}
