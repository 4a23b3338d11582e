//! Stage 10, **preview**: a PNG to check a bake at a glance, drawn by a small software
//! rasterizer (z-buffer, per-vertex colours, Lambert shading from the viewer).
//!
//! Layout (2 x 2 panels, 420 x 520 pixels each):
//! * top row, front and right-side views of the **regions**: the upper region in red, the lower
//!   region in blue, the brightness of the colour is the factor; skin outside both is grey;
//! * bottom row, the same views of the **jaw weight** in green (brightness = weight);
//! * on every panel the **landmarks** as dots: P1 yellow, P2 magenta, P3 cyan, P4 orange, TMJ
//!   white (a ring: it lies inside the head), and the mouth line in black.
//!
//! Teeth, tongue and eyes are drawn like the skin, with their own factors. Deterministic (each
//! panel is drawn by one thread in triangle order; no time): the same pack gives the same bytes.

use glam::Vec3;
use rayon::prelude::*;
use visema_formats::pack::HeadPack;

/// Panel size in pixels.
pub const PANEL: (usize, usize) = (420, 520);

const UPPER: [f32; 3] = [0.92, 0.18, 0.15];
const LOWER: [f32; 3] = [0.15, 0.35, 0.95];
const JAW: [f32; 3] = [0.10, 0.80, 0.20];
const SKIN: [f32; 3] = [0.72, 0.72, 0.72];
const MARKS: [[u8; 3]; 5] = [
    [255, 230, 0],
    [230, 0, 230],
    [0, 230, 230],
    [255, 140, 0],
    [255, 255, 255],
];

struct Canvas {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    fn put(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x < 0 || y < 0 || x as usize >= self.w || y as usize >= self.h {
            return;
        }
        let k = (y as usize * self.w + x as usize) * 3;
        self.rgb[k..k + 3].copy_from_slice(&c);
    }
}

/// A view: screen axes and the depth axis, in head coordinates.
#[derive(Clone, Copy)]
struct View {
    u: Vec3,
    v: Vec3,
    toward: Vec3,
}

const FRONT: View = View {
    // The viewer faces the subject: the subject's right (+x) is on the image's left.
    u: Vec3::NEG_X,
    v: Vec3::NEG_Z,
    toward: Vec3::Y,
};
const SIDE: View = View {
    // From the subject's right: forward (+y) points to the image's right.
    u: Vec3::Y,
    v: Vec3::NEG_Z,
    toward: Vec3::X,
};

fn lerp3(a: [f32; 3], b: [f32; 3], t: f32) -> [f32; 3] {
    [
        a[0] + (b[0] - a[0]) * t,
        a[1] + (b[1] - a[1]) * t,
        a[2] + (b[2] - a[2]) * t,
    ]
}

/// Renders the preview of `pack`; `line` is the mouth line (head frame mm) to overlay.
/// Cost: O(triangles + pixels).
pub fn render(pack: &HeadPack, line: &[[f32; 3]]) -> Result<Vec<u8>, String> {
    let mesh = &pack.mesh;
    let n = mesh.positions.len();
    let head: Vec<Vec3> = mesh
        .positions
        .iter()
        .map(|p| Vec3::from(pack.frame.to_head(*p)))
        .collect();
    let mut upper = vec![0.0f32; n];
    let mut lower = vec![0.0f32; n];
    let mut jaw = vec![0.0f32; n];
    for v in &pack.rig.vertices {
        let i = v.index as usize;
        if i < n {
            upper[i] = v.upper;
            lower[i] = v.lower;
            jaw[i] = v.jaw;
        }
    }
    let region_colour: Vec<[f32; 3]> = (0..n)
        .map(|i| {
            if upper[i] > 0.0 {
                lerp3(SKIN, UPPER, 0.25 + 0.75 * upper[i])
            } else if lower[i] > 0.0 {
                lerp3(SKIN, LOWER, 0.25 + 0.75 * lower[i])
            } else {
                SKIN
            }
        })
        .collect();
    let jaw_colour: Vec<[f32; 3]> = (0..n).map(|i| lerp3(SKIN, JAW, jaw[i])).collect();
    // Fit: the same scale for all panels, from the bounding box of the mesh.
    let (mut lo, mut hi) = (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
    for p in &head {
        lo = lo.min(*p);
        hi = hi.max(*p);
    }
    let t = Vec3::from(pack.rig.tmj);
    lo = lo.min(t);
    hi = hi.max(t);
    if !(lo.is_finite() && hi.is_finite()) {
        return Err("the mesh has no finite vertex".to_string());
    }
    let ext = hi - lo;
    let (pw, ph) = PANEL;
    let scale_of = |view: &View| {
        let eu = ext.dot(view.u.abs());
        let ev = ext.dot(view.v.abs());
        (0.9 * pw as f32 / eu.max(1e-6)).min(0.9 * ph as f32 / ev.max(1e-6))
    };
    let scale = scale_of(&FRONT).min(scale_of(&SIDE));
    let centre = 0.5 * (lo + hi);
    let marks: Vec<Vec3> = [
        pack.rig.p1,
        pack.rig.p2,
        pack.rig.p3,
        pack.rig.p4,
        pack.rig.tmj,
    ]
    .iter()
    .map(|p| Vec3::from(*p))
    .collect();
    let mut canvas = Canvas {
        w: 2 * pw,
        h: 2 * ph,
        rgb: vec![40; 2 * pw * 2 * ph * 3],
    };
    let panels = [
        (0, 0, FRONT, &region_colour),
        (pw, 0, SIDE, &region_colour),
        (0, ph, FRONT, &jaw_colour),
        (pw, ph, SIDE, &jaw_colour),
    ];
    // Panels are independent: render them in parallel, each into its own canvas, then blit.
    let rendered: Vec<(usize, usize, Canvas)> = panels
        .par_iter()
        .map(|&(bx, by, view, colours)| {
            let (ox, oy) = (0usize, 0usize);
            let mut canvas = Canvas {
                w: pw,
                h: ph,
                rgb: vec![40; pw * ph * 3],
            };
            let project = |p: Vec3| -> (f32, f32, f32) {
                let d = p - centre;
                (
                    ox as f32 + 0.5 * pw as f32 + scale * d.dot(view.u),
                    oy as f32 + 0.5 * ph as f32 + scale * d.dot(view.v),
                    d.dot(view.toward),
                )
            };
            let mut zbuf = vec![f32::NEG_INFINITY; pw * ph];
            for tri in mesh.indices.chunks_exact(3) {
                let ix = [tri[0] as usize, tri[1] as usize, tri[2] as usize];
                if ix.iter().any(|&i| i >= n) {
                    continue;
                }
                let (a, b, c) = (head[ix[0]], head[ix[1]], head[ix[2]]);
                let nrm = (b - a).cross(c - a).normalize_or_zero();
                let shade = 0.3 + 0.7 * nrm.dot(view.toward).abs();
                let s = [project(a), project(b), project(c)];
                let minx = s
                    .iter()
                    .map(|p| p.0)
                    .fold(f32::INFINITY, f32::min)
                    .floor()
                    .max(ox as f32) as i64;
                let maxx = s
                    .iter()
                    .map(|p| p.0)
                    .fold(f32::NEG_INFINITY, f32::max)
                    .ceil()
                    .min((ox + pw - 1) as f32) as i64;
                let miny = s
                    .iter()
                    .map(|p| p.1)
                    .fold(f32::INFINITY, f32::min)
                    .floor()
                    .max(oy as f32) as i64;
                let maxy = s
                    .iter()
                    .map(|p| p.1)
                    .fold(f32::NEG_INFINITY, f32::max)
                    .ceil()
                    .min((oy + ph - 1) as f32) as i64;
                let area =
                    (s[1].0 - s[0].0) * (s[2].1 - s[0].1) - (s[2].0 - s[0].0) * (s[1].1 - s[0].1);
                if area.abs() < 1e-9 {
                    continue;
                }
                for py in miny..=maxy {
                    for px in minx..=maxx {
                        let (x, y) = (px as f32 + 0.5, py as f32 + 0.5);
                        let w0 = ((s[1].0 - x) * (s[2].1 - y) - (s[2].0 - x) * (s[1].1 - y)) / area;
                        let w1 = ((s[2].0 - x) * (s[0].1 - y) - (s[0].0 - x) * (s[2].1 - y)) / area;
                        let w2 = 1.0 - w0 - w1;
                        if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                            continue;
                        }
                        let z = w0 * s[0].2 + w1 * s[1].2 + w2 * s[2].2;
                        let zi = (py as usize - oy) * pw + (px as usize - ox);
                        if z <= zbuf[zi] {
                            continue;
                        }
                        zbuf[zi] = z;
                        let col = [0, 1, 2].map(|k| {
                            let v = w0 * colours[ix[0]][k]
                                + w1 * colours[ix[1]][k]
                                + w2 * colours[ix[2]][k];
                            (v * shade * 255.0).clamp(0.0, 255.0) as u8
                        });
                        canvas.put(px, py, col);
                    }
                }
            }
            // Mouth line.
            for seg in line.windows(2) {
                let (a, b) = (project(Vec3::from(seg[0])), project(Vec3::from(seg[1])));
                let steps =
                    ((b.0 - a.0).abs().max((b.1 - a.1).abs()).ceil() as usize).clamp(1, 4096);
                for k in 0..=steps {
                    let t = k as f32 / steps as f32;
                    canvas.put(
                        (a.0 + t * (b.0 - a.0)) as i64,
                        (a.1 + t * (b.1 - a.1)) as i64,
                        [0, 0, 0],
                    );
                }
            }
            // Landmarks.
            for (k, m) in marks.iter().enumerate() {
                let (x, y, _) = project(*m);
                let (cx, cy) = (x as i64, y as i64);
                for dy in -6i64..=6 {
                    for dx in -6i64..=6 {
                        let r2 = dx * dx + dy * dy;
                        let ring = k == 4;
                        if r2 <= 36 && r2 > 20 {
                            canvas.put(cx + dx, cy + dy, [0, 0, 0]);
                        } else if r2 <= 20 && (!ring || r2 > 8) {
                            canvas.put(cx + dx, cy + dy, MARKS[k]);
                        }
                    }
                }
            }
            (bx, by, canvas)
        })
        .collect();
    for (bx, by, panel) in rendered {
        for y in 0..ph {
            let src = &panel.rgb[y * pw * 3..(y + 1) * pw * 3];
            let k = ((by + y) * canvas.w + bx) * 3;
            canvas.rgb[k..k + pw * 3].copy_from_slice(src);
        }
    }
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, canvas.w as u32, canvas.h as u32);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(|e| e.to_string())?;
        wr.write_image_data(&canvas.rgb)
            .map_err(|e| e.to_string())?;
    }
    Ok(out)
}
