//! SVG output of a plot: native text (IPA labels as they are), one element per line.

use std::fmt::Write;

use super::{Anchor, Painter, PlotData, Rgb, draw, height};

/// Collects SVG elements.
#[derive(Debug, Default)]
pub struct SvgPainter {
    body: String,
}

fn hex(c: Rgb) -> String {
    format!("#{:02x}{:02x}{:02x}", c[0], c[1], c[2])
}

/// Coordinates with two decimals: enough for pixels, and deterministic.
fn n(v: f32) -> String {
    let s = format!("{v:.2}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".to_string()
    } else {
        s.to_string()
    }
}

/// Escapes text for XML content and attribute values.
pub fn escape(s: &str) -> String {
    let mut o = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => o.push_str("&amp;"),
            '<' => o.push_str("&lt;"),
            '>' => o.push_str("&gt;"),
            '"' => o.push_str("&quot;"),
            // Control characters are not allowed in XML 1.0.
            c if (c as u32) < 0x20 && c != '\t' => o.push('\u{FFFD}'),
            c => o.push(c),
        }
    }
    o
}

impl Painter for SvgPainter {
    fn line(&mut self, x0: f32, y0: f32, x1: f32, y1: f32, colour: Rgb, width: f32, dashed: bool) {
        let dash = if dashed {
            r#" stroke-dasharray="4 3""#
        } else {
            ""
        };
        let _ = writeln!(
            self.body,
            r#"<line x1="{}" y1="{}" x2="{}" y2="{}" stroke="{}" stroke-width="{}"{dash}/>"#,
            n(x0),
            n(y0),
            n(x1),
            n(y1),
            hex(colour),
            n(width)
        );
    }

    fn polyline(&mut self, points: &[(f32, f32)], colour: Rgb, width: f32) {
        for run in points.split(|p| !(p.0.is_finite() && p.1.is_finite())) {
            if run.len() < 2 {
                continue;
            }
            let pts: Vec<String> = run
                .iter()
                .map(|p| format!("{},{}", n(p.0), n(p.1)))
                .collect();
            let _ = writeln!(
                self.body,
                r#"<polyline fill="none" stroke="{}" stroke-width="{}" stroke-linejoin="round" points="{}"/>"#,
                hex(colour),
                n(width),
                pts.join(" ")
            );
        }
    }

    fn rect(&mut self, x: f32, y: f32, w: f32, h: f32, colour: Rgb) {
        let _ = writeln!(
            self.body,
            r#"<rect x="{}" y="{}" width="{}" height="{}" fill="{}"/>"#,
            n(x),
            n(y),
            n(w),
            n(h),
            hex(colour)
        );
    }

    fn text(&mut self, x: f32, y: f32, text: &str, size: f32, colour: Rgb, anchor: Anchor) {
        let a = match anchor {
            Anchor::Start => "start",
            Anchor::Middle => "middle",
            Anchor::End => "end",
        };
        let _ = writeln!(
            self.body,
            r#"<text x="{}" y="{}" font-size="{}" fill="{}" text-anchor="{a}">{}</text>"#,
            n(x),
            n(y),
            n(size),
            hex(colour),
            escape(text)
        );
    }
}

/// The plot as an SVG document.
pub fn render(data: &PlotData) -> String {
    let mut p = SvgPainter::default();
    draw(data, &mut p, false);
    let h = height(data.panels.len());
    format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{w}\" height=\"{hh}\" viewBox=\"0 0 {w} {hh}\" font-family=\"DejaVu Sans, Arial, sans-serif\">\n{}</svg>\n",
        p.body,
        w = n(data.width()),
        hh = n(h)
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_and_escapes() {
        assert_eq!(n(1.0), "1");
        assert_eq!(n(2.345), "2.35");
        assert_eq!(n(-0.001), "0");
        assert_eq!(escape("a<b & \"c\""), "a&lt;b &amp; &quot;c&quot;");
    }
}
