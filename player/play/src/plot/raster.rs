//! PNG output of a plot: anti-aliased lines and the project's bitmap font drawn into an RGB
//! image (labels spelled in ASCII).

use super::font::{DESCENDERS, GLYPH_H, GLYPH_W, glyph};
use super::{Anchor, Painter, PlotData, Rgb, draw, height};
use crate::render::Image;

/// An RGB image being drawn on.
#[derive(Debug)]
pub struct Canvas {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    /// A white canvas.
    pub fn new(w: usize, h: usize) -> Canvas {
        Canvas {
            w,
            h,
            rgb: vec![255; w * h * 3],
        }
    }

    /// Blends `c` over pixel (x, y) with coverage `a` in [0, 1]; outside pixels are ignored.
    fn blend(&mut self, x: i64, y: i64, c: Rgb, a: f32) {
        if x < 0 || y < 0 || x >= self.w as i64 || y >= self.h as i64 || a <= 0.0 {
            return;
        }
        let a = a.min(1.0);
        let o = (y as usize * self.w + x as usize) * 3;
        for (dst, &src) in self.rgb[o..o + 3].iter_mut().zip(&c) {
            *dst = (*dst as f32 * (1.0 - a) + src as f32 * a + 0.5) as u8;
        }
    }

    /// The finished image.
    pub fn into_image(self) -> Image {
        Image {
            width: self.w as u32,
            height: self.h as u32,
            rgb: self.rgb,
        }
    }

    fn segment(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, c: Rgb, width: f32) {
        // Coverage from the distance of each pixel centre to the segment.
        let half = 0.5 * width.max(0.5);
        let minx = (x0.min(x1) - half - 1.0).floor() as i64;
        let maxx = (x0.max(x1) + half + 1.0).ceil() as i64;
        let miny = (y0.min(y1) - half - 1.0).floor() as i64;
        let maxy = (y0.max(y1) + half + 1.0).ceil() as i64;
        let (dx, dy) = (x1 - x0, y1 - y0);
        let len2 = dx * dx + dy * dy;
        for y in miny.max(0)..=maxy.min(self.h as i64 - 1) {
            for x in minx.max(0)..=maxx.min(self.w as i64 - 1) {
                let (px, py) = (x as f32 + 0.5, y as f32 + 0.5);
                let t = if len2 > 0.0 {
                    (((px - x0) * dx + (py - y0) * dy) / len2).clamp(0.0, 1.0)
                } else {
                    0.0
                };
                let (qx, qy) = (x0 + t * dx - px, y0 + t * dy - py);
                let d = (qx * qx + qy * qy).sqrt();
                let cov = (half + 0.5 - d).clamp(0.0, 1.0);
                if cov > 0.0 {
                    self.blend_max(x, y, c, cov);
                }
            }
        }
    }

    /// Like [`Canvas::blend`], but joints of a polyline do not darken twice: the stroke's
    /// coverage of a pixel is only raised.
    fn blend_max(&mut self, x: i64, y: i64, c: Rgb, a: f32) {
        let o = (y as usize * self.w + x as usize) * 3;
        let cur = [self.rgb[o], self.rgb[o + 1], self.rgb[o + 2]];
        let mut target = [0u8; 3];
        for k in 0..3 {
            target[k] = (cur[k] as f32 * (1.0 - a) + c[k] as f32 * a + 0.5) as u8;
        }
        // Keep whichever is closer to the stroke colour.
        let dist = |p: [u8; 3]| {
            (0..3)
                .map(|k| (p[k] as i32 - c[k] as i32).abs())
                .sum::<i32>()
        };
        if dist(target) < dist(cur) {
            self.rgb[o..o + 3].copy_from_slice(&target);
        }
    }
}

impl Painter for Canvas {
    fn line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, colour: Rgb, width: f32, dashed: bool) {
        if !dashed {
            self.segment(x0, y0, x1, y1, colour, width);
            return;
        }
        let len = ((x1 - x0).powi(2) + (y1 - y0).powi(2)).sqrt();
        let n = (len / 7.0).ceil().max(1.0) as usize;
        for i in 0..n {
            let a = i as f32 / n as f32;
            let b = (i as f32 + 0.57) / n as f32;
            self.segment(
                x0 + a * (x1 - x0),
                y0 + a * (y1 - y0),
                x0 + b * (x1 - x0),
                y0 + b * (y1 - y0),
                colour,
                width,
            );
        }
    }

    fn polyline(&mut self, points: &[(f32, f32)], colour: Rgb, width: f32) {
        for w in points.windows(2) {
            let (a, b) = (w[0], w[1]);
            if a.0.is_finite() && a.1.is_finite() && b.0.is_finite() && b.1.is_finite() {
                self.segment(a.0, a.1, b.0, b.1, colour, width);
            }
        }
    }

    fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, colour: Rgb) {
        let (x0, y0) = (x.round() as i64, y.round() as i64);
        let (x1, y1) = ((x + w).round() as i64, (y + h).round() as i64);
        for py in y0.max(0)..y1.min(self.h as i64) {
            for px in x0.max(0)..x1.min(self.w as i64) {
                self.blend(px, py, colour, 1.0);
            }
        }
    }

    fn text(&mut self, x: f32, y: f32, text: &str, size: f32, colour: Rgb, anchor: Anchor) {
        // Font pixels of `scale` image pixels; glyph cell = 6 font pixels wide.
        let scale = ((size / 8.0).round() as i64).max(1);
        let chars: Vec<char> = text.chars().filter(|c| !is_combining(*c)).collect();
        let width = chars.len() as i64 * (GLYPH_W as i64 + 1) * scale - scale;
        let left = match anchor {
            Anchor::Start => x.round() as i64,
            Anchor::Middle => (x - 0.5 * width as f32).round() as i64,
            Anchor::End => x.round() as i64 - width,
        };
        let top = y.round() as i64 - GLYPH_H as i64 * scale;
        for (i, c) in chars.iter().enumerate() {
            let gx = left + i as i64 * (GLYPH_W as i64 + 1) * scale;
            // Letters with descenders hang two font pixels below the baseline.
            let drop = if DESCENDERS.contains(c) { 2 * scale } else { 0 };
            let top = top + drop;
            for (row, bits) in glyph(*c).iter().enumerate() {
                for col in 0..GLYPH_W {
                    if bits & (0x10 >> col) != 0 {
                        for sy in 0..scale {
                            for sx in 0..scale {
                                self.blend(
                                    gx + col as i64 * scale + sx,
                                    top + row as i64 * scale + sy,
                                    colour,
                                    1.0,
                                );
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Combining marks are folded into the preceding letter by [`super::font::ascii_name`]; any left
/// over take no cell.
fn is_combining(c: char) -> bool {
    ('\u{300}'..='\u{36f}').contains(&c)
}

/// The plot as an image.
pub fn render(data: &PlotData) -> Image {
    let mut c = Canvas::new(data.width() as usize, height(data.panels.len()) as usize);
    draw(data, &mut c, true);
    c.into_image()
}
