//! Animated GIF: each frame gets its own 256-colour palette by median cut over a 15-bit colour
//! histogram, and frame delays follow the audio clock (cumulative centiseconds are rounded, so
//! the animation does not drift from the sound).

use std::borrow::Cow;
use std::io::Write;

use crate::render::Image;

/// Colours per palette.
const PALETTE: usize = 256;

/// One histogram bin: 5 bits per channel, with the sum of the true colours that fell in it.
#[derive(Clone, Copy, Default)]
struct Bin {
    key: u16,
    count: u32,
    sum: [u64; 3],
}

impl Bin {
    fn channel(&self, c: usize) -> u16 {
        (self.key >> (10 - 5 * c)) & 31
    }
}

/// A colour bin that no pixel of the frame fell in (mapped to its nearest colour on demand).
pub const UNMAPPED: u16 = u16::MAX;

/// The palette entry nearest to the centre of colour bin `key` (squared RGB distance; the
/// lowest index on a tie).
fn nearest(palette: &[u8], key: usize) -> u16 {
    let centre = [
        ((key >> 10) & 31) * 8 + 4,
        ((key >> 5) & 31) * 8 + 4,
        (key & 31) * 8 + 4,
    ];
    let mut best = (i64::MAX, 0u16);
    for (i, c) in palette.chunks_exact(3).enumerate() {
        let d: i64 = (0..3)
            .map(|k| (c[k] as i64 - centre[k] as i64).pow(2))
            .sum();
        if d < best.0 {
            best = (d, i as u16);
        }
    }
    best.1
}

/// Chooses at most 256 colours for `rgb` (3 bytes per pixel) by median cut. Returns the palette
/// (3 bytes per colour) and, for each of the 32768 15-bit colour bins, its palette index
/// ([`UNMAPPED`] for bins no pixel fell in).
/// Deterministic: ties are broken by bin key. Cost: one pass over the pixels plus
/// O(bins · log bins) per split, bins ≤ 32768.
pub fn palette(rgb: &[u8]) -> (Vec<u8>, Vec<u16>) {
    let key_of =
        |p: &[u8]| ((p[0] as u16 >> 3) << 10) | ((p[1] as u16 >> 3) << 5) | (p[2] as u16 >> 3);
    let mut hist = vec![Bin::default(); 1 << 15];
    for p in rgb.chunks_exact(3) {
        let k = key_of(p) as usize;
        let b = &mut hist[k];
        b.key = k as u16;
        b.count += 1;
        for (sum, &v) in b.sum.iter_mut().zip(p) {
            *sum += v as u64;
        }
    }
    let mut bins: Vec<Bin> = hist.into_iter().filter(|b| b.count > 0).collect();
    // Boxes are ranges of `bins`; split the one with the most pixels × widest channel range.
    let mut boxes: Vec<(usize, usize)> = vec![(0, bins.len())];
    while boxes.len() < PALETTE {
        let mut best: Option<(u64, usize, usize)> = None;
        for (bi, &(s, e)) in boxes.iter().enumerate() {
            if e - s < 2 {
                continue;
            }
            let (ch, range) = widest(&bins[s..e]);
            if range == 0 {
                continue;
            }
            let pixels: u64 = bins[s..e].iter().map(|b| b.count as u64).sum();
            let score = pixels * range as u64;
            if best.is_none_or(|(bs, _, _)| score > bs) {
                best = Some((score, bi, ch));
            }
        }
        let Some((_, bi, ch)) = best else { break };
        let (s, e) = boxes[bi];
        let slice = &mut bins[s..e];
        slice.sort_by_key(|b| (b.channel(ch), b.key));
        let half: u64 = slice.iter().map(|b| b.count as u64).sum::<u64>() / 2;
        let mut acc = 0u64;
        let mut cut = 1;
        for (i, b) in slice.iter().enumerate() {
            acc += b.count as u64;
            if acc >= half {
                cut = (i + 1).clamp(1, slice.len() - 1);
                break;
            }
        }
        boxes[bi] = (s, s + cut);
        boxes.push((s + cut, e));
    }
    let mut palette = Vec::with_capacity(boxes.len() * 3);
    let mut index_of = vec![UNMAPPED; 1 << 15];
    for (i, &(s, e)) in boxes.iter().enumerate() {
        let mut sum = [0u64; 3];
        let mut n = 0u64;
        for b in &bins[s..e] {
            n += b.count as u64;
            for (s, v) in sum.iter_mut().zip(b.sum) {
                *s += v;
            }
            index_of[b.key as usize] = i as u16;
        }
        let n = n.max(1);
        for s in sum {
            palette.push(((s + n / 2) / n) as u8);
        }
    }
    if palette.is_empty() {
        palette.extend_from_slice(&[0, 0, 0]);
    }
    (palette, index_of)
}

/// Maps `rgb` (rows of `width` pixels) onto `palette` with Floyd-Steinberg error diffusion, so
/// smooth shading does not band. The palette index of a colour is looked up by its 15-bit bin
/// (`index_of`, from [`palette`]; bins the diffused error reaches that no pixel had get their
/// nearest colour, remembered). Integer arithmetic in a fixed order: deterministic.
pub fn dither(rgb: &[u8], width: usize, palette: &[u8], index_of: &mut [u16]) -> Vec<u8> {
    let width = width.max(1);
    let n = rgb.len() / 3;
    let mut out = vec![0u8; n];
    // Errors (×16) for the current and the next row, with one pixel of margin on each side.
    let mut cur = vec![[0i32; 3]; width + 2];
    let mut next = vec![[0i32; 3]; width + 2];
    for (i, p) in rgb.chunks_exact(3).enumerate() {
        let x = i % width;
        if x == 0 && i > 0 {
            std::mem::swap(&mut cur, &mut next);
            next.iter_mut().for_each(|e| *e = [0; 3]);
        }
        let mut v = [0u8; 3];
        for c in 0..3 {
            v[c] = (p[c] as i32 + cur[x + 1][c] / 16).clamp(0, 255) as u8;
        }
        let key = ((v[0] as usize >> 3) << 10) | ((v[1] as usize >> 3) << 5) | (v[2] as usize >> 3);
        if index_of[key] == UNMAPPED {
            index_of[key] = nearest(palette, key);
        }
        let k = index_of[key] as u8;
        out[i] = k;
        let q = palette
            .get(k as usize * 3..k as usize * 3 + 3)
            .unwrap_or(&[0, 0, 0]);
        for c in 0..3 {
            let e = v[c] as i32 - q[c] as i32;
            cur[x + 2][c] += e * 7;
            next[x][c] += e * 3;
            next[x + 1][c] += e * 5;
            next[x + 2][c] += e;
        }
    }
    out
}

/// [`palette`] then [`dither`]: the palette (3 bytes per colour) and every pixel's index.
pub fn quantize(rgb: &[u8], width: usize) -> (Vec<u8>, Vec<u8>) {
    let (pal, mut index_of) = palette(rgb);
    let idx = dither(rgb, width, &pal, &mut index_of);
    (pal, idx)
}

fn widest(bins: &[Bin]) -> (usize, u16) {
    let mut best = (0, 0);
    for c in 0..3 {
        let lo = bins.iter().map(|b| b.channel(c)).min().unwrap_or(0);
        let hi = bins.iter().map(|b| b.channel(c)).max().unwrap_or(0);
        if hi - lo > best.1 {
            best = (c, hi - lo);
        }
    }
    best
}

/// Why a GIF could not be written.
#[derive(Debug, thiserror::Error)]
pub enum GifError {
    /// The frame size does not fit GIF's 16-bit sides, or frames differ in size.
    #[error("GIF frames must all be the same size, at most 65535 pixels per side (got {0}x{1})")]
    Size(u32, u32),
    /// The encoder or the file failed.
    #[error("{0}")]
    Encode(#[from] ::gif::EncodingError),
}

/// Writes an endlessly looping animated GIF frame by frame.
pub struct GifWriter<W: Write> {
    enc: ::gif::Encoder<W>,
    width: u32,
    height: u32,
    fps: f64,
    frames: usize,
}

impl<W: Write> GifWriter<W> {
    /// Starts a `width × height` animation at `fps` frames per second.
    pub fn new(w: W, width: u32, height: u32, fps: f64) -> Result<GifWriter<W>, GifError> {
        if width == 0 || height == 0 || width > u16::MAX as u32 || height > u16::MAX as u32 {
            return Err(GifError::Size(width, height));
        }
        let mut enc = ::gif::Encoder::new(w, width as u16, height as u16, &[])?;
        enc.set_repeat(::gif::Repeat::Infinite)?;
        Ok(GifWriter {
            enc,
            width,
            height,
            fps,
            frames: 0,
        })
    }

    /// Appends the next frame (shown from `k / fps` to `(k + 1) / fps`).
    pub fn add(&mut self, img: &Image) -> Result<(), GifError> {
        if img.width != self.width || img.height != self.height {
            return Err(GifError::Size(img.width, img.height));
        }
        let (palette, indices) = quantize(&img.rgb, self.width as usize);
        let k = self.frames as f64;
        let cs = |t: f64| (t * 100.0 / self.fps).round() as i64;
        let delay = (cs(k + 1.0) - cs(k)).clamp(1, u16::MAX as i64) as u16;
        let frame = ::gif::Frame {
            width: self.width as u16,
            height: self.height as u16,
            delay,
            palette: Some(palette),
            buffer: Cow::Owned(indices),
            ..::gif::Frame::default()
        };
        self.enc.write_frame(&frame)?;
        self.frames += 1;
        Ok(())
    }

    /// Writes the trailer and returns the underlying writer.
    pub fn finish(self) -> Result<W, GifError> {
        Ok(self.enc.into_inner().map_err(::gif::EncodingError::from)?)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn few_colours_are_kept_exactly() {
        let mut rgb = Vec::new();
        for i in 0..100u32 {
            let c = [(i % 5 * 50) as u8, (i % 3 * 100) as u8, 7];
            rgb.extend_from_slice(&c);
        }
        let (pal, idx) = quantize(&rgb, 64);
        assert!(pal.len() / 3 <= 15);
        for (p, &i) in rgb.chunks_exact(3).zip(&idx) {
            let q = &pal[i as usize * 3..i as usize * 3 + 3];
            // Within the 5-bit bin of the true colour (exact here: one colour per bin).
            assert_eq!(p, q);
        }
    }

    #[test]
    fn gradient_error_is_small() {
        let mut rgb = Vec::new();
        for y in 0..64u32 {
            for x in 0..64u32 {
                rgb.extend_from_slice(&[(x * 4) as u8, (y * 4) as u8, ((x + y) * 2) as u8]);
            }
        }
        let (pal, idx) = quantize(&rgb, 64);
        assert_eq!(pal.len(), 256 * 3);
        let mut worst = 0i32;
        for (p, &i) in rgb.chunks_exact(3).zip(&idx) {
            for c in 0..3 {
                worst = worst.max((p[c] as i32 - pal[i as usize * 3 + c] as i32).abs());
            }
        }
        assert!(worst <= 40, "{worst}");
        // Dithering keeps local averages: 8x8 blocks within 2 levels of the original.
        for by in 0..8 {
            for bx in 0..8 {
                for c in 0..3 {
                    let (mut a, mut b) = (0i32, 0i32);
                    for y in by * 8..by * 8 + 8 {
                        for x in bx * 8..bx * 8 + 8 {
                            let i = y * 64 + x;
                            a += rgb[i * 3 + c] as i32;
                            b += pal[idx[i] as usize * 3 + c] as i32;
                        }
                    }
                    assert!(
                        (a - b).abs() <= 2 * 64,
                        "block {bx},{by} channel {c}: {a} vs {b}"
                    );
                }
            }
        }
    }

    #[test]
    fn delays_follow_the_clock_and_file_decodes() {
        let img = Image {
            width: 4,
            height: 2,
            rgb: vec![100; 24],
        };
        let mut w = GifWriter::new(Vec::new(), 4, 2, 30.0).unwrap();
        for _ in 0..30 {
            w.add(&img).unwrap();
        }
        let bytes = w.finish().unwrap();
        let mut opts = ::gif::DecodeOptions::new();
        opts.set_color_output(::gif::ColorOutput::Indexed);
        let mut d = opts.read_info(std::io::Cursor::new(bytes)).unwrap();
        let mut total = 0u32;
        let mut n = 0;
        while let Some(f) = d.read_next_frame().unwrap() {
            total += f.delay as u32;
            n += 1;
        }
        assert_eq!((n, total), (30, 100));
        assert!(GifWriter::new(Vec::new(), 70000, 2, 30.0).is_err());
    }
}
