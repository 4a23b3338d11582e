//! Bake stage **landmarks**: the fiducial points P1 (middle of the upper lip), P2 (right mouth
//! corner), P3 (middle of the lower lip), P4 (chin) and the TMJ centre (paper-notes §2), either
//! from a landmarks file (mesh coordinates, optional `"unit"`) or detected from the geometry.
//!
//! ## Detection (documented method)
//! 1. A coarse frontal depth map of the skin (obvhs BVH ray casts along -y). The **nose tip** is
//!    the most forward point near the middle; its x is the **midline** (the bounding-box centre
//!    if the tip is far from it).
//! 2. The **sagittal profile**: the depth along the midline every 0.1 mm, from the nose tip down.
//! 3. The **mouth** on the midline is the profile valley of largest prominence 12 to 80 mm below
//!    the nose tip (ridges: everything up to the nose above, 25 mm below); its centre is halfway
//!    between the half-prominence crossings (see [`crate::mouthline`]).
//! 4. **P1** is the first ridge of the profile above the mouth (the most forward point of the
//!    upper lip), **P3** the first ridge below.
//! 5. **P4**, the chin: below the mentolabial sulcus (the first trough under P3), the
//!    lowest-forward point of the profile, the one that maximises `y - z` (furthest along
//!    forward-and-down at 45°), searched down to 75 mm and stopping where the profile falls
//!    30 mm behind the lower lip (under the chin, towards the neck).
//! 6. **P2** is the right (+x) end of the traced mouth line, snapped to the nearest skin vertex.
//! 7. **TMJ** from head proportions: with `h` the height from the mouth line down to the chin,
//!    the condyle sits `2.0 h` behind the lips and `0.7 h` above the mouth line, on the midline
//!    (the jaw hinges about the line through both condyles). This is the guess the
//!    [`crate::tmj`] stage replaces by the condyle measured in front of the ears, when it finds
//!    them (low confidence otherwise).
//!
//! Detected points lie on the surface (ray hits or vertices). File points are snapped to the
//! closest skin point; one further than `max(3 mm, 1.5 % of the head height)` is refused as off
//! the mesh. Every set of points is checked for order (P1 above the mouth above P3 above P4, P2
//! lateral, the TMJ behind the lips); a failure names the landmark and says how to supply it.

use glam::Vec3;
use serde::Deserialize;

use crate::error::BakeError;
use crate::frame::{FrameChoice, Unit};
use crate::mouthline::{TraceSeed, analyse_column};
use crate::surface::{DepthGrid, Surface};

/// Landmark names in report order.
pub const NAMES: [&str; 5] = ["p1", "p2", "p3", "p4", "tmj"];

/// Landmarks as read from a file: mesh coordinates in `unit` (the mesh's unit when `None`).
/// Any subset may be given; the others are detected.
#[derive(Clone, Debug, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LandmarksFile {
    /// Middle of the upper lip.
    pub p1: Option<[f64; 3]>,
    /// A mouth corner: the right one (+x in the head frame), or the left one, which the bake
    /// mirrors across the midline.
    pub p2: Option<[f64; 3]>,
    /// Middle of the lower lip.
    pub p3: Option<[f64; 3]>,
    /// Chin.
    pub p4: Option<[f64; 3]>,
    /// Centre of the temporomandibular joint.
    pub tmj: Option<[f64; 3]>,
    /// Unit of the coordinates (`m`, `dm`, `cm`, `mm`, `um`).
    pub unit: Option<String>,
}

impl LandmarksFile {
    /// Parses the JSON bytes of a landmarks file; `file` names it in errors (with line/column).
    pub fn parse(bytes: &[u8], file: &str) -> Result<LandmarksFile, BakeError> {
        let lf: LandmarksFile =
            serde_json::from_slice(bytes).map_err(|e| BakeError::LandmarksFile {
                file: file.to_string(),
                reason: e.to_string(),
            })?;
        for (name, p) in NAMES.iter().zip(lf.points()) {
            if let Some(p) = p
                && !p.iter().all(|c| c.is_finite() && c.abs() < 1e9)
            {
                return Err(BakeError::Landmark {
                    file: file.to_string(),
                    name,
                    reason: "coordinate is not a finite number".to_string(),
                });
            }
        }
        if let Some(u) = &lf.unit
            && Unit::parse(u).is_none()
        {
            return Err(BakeError::LandmarksFile {
                file: file.to_string(),
                reason: format!("unknown unit {u:?} (use m, dm, cm, mm or um)"),
            });
        }
        Ok(lf)
    }

    /// The five points in [`NAMES`] order.
    pub fn points(&self) -> [Option<[f64; 3]>; 5] {
        [self.p1, self.p2, self.p3, self.p4, self.tmj]
    }
}

/// How sure the bake is of a landmark it found, from how it was found. The distances are what
/// the tests measure against an anatomist's placement on the real heads they bake (MakeHuman,
/// MediaPipe, the menpo3d scan and template, the reference head): a guide, not a bound.
///
/// | level | what found it | typical error |
/// |---|---|---|
/// | `given` | the landmarks file (snapped to the skin) | the user's |
/// | `high` | a clear feature: a profile ridge that falls on both sides (P1, P3); the chin's lowest-forward point below a mentolabial sulcus (P4); a mouth line whose ends are symmetric and whose width fits the face's proportions (P2); the condyle in front of a detected ear (TMJ) | ≤ 3 mm |
/// | `medium` | a weaker feature: a lip's bulge out of a chord where the profile has no ridge; a chin without a sulcus; corners more than 20 % asymmetric | ≤ 6 mm |
/// | `low` | head proportions only (a TMJ without an ear: a face mask), or a mouth line narrower or wider than the face's proportions allow (with a warning) | 10 mm or more |
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Confidence {
    /// From head proportions, or a feature that disagrees with them.
    Low,
    /// From a weaker feature of the mesh.
    Medium,
    /// From a clear feature of the mesh.
    High,
    /// Given in the landmarks file.
    Given,
}

impl Confidence {
    /// `given`, `high`, `medium` or `low`, as the report writes it.
    pub fn name(self) -> &'static str {
        match self {
            Confidence::Given => "given",
            Confidence::High => "high",
            Confidence::Medium => "medium",
            Confidence::Low => "low",
        }
    }
}

/// One landmark, working coordinates (head axes, mm).
#[derive(Clone, Debug, PartialEq)]
pub struct Landmark {
    /// `p1`, `p2`, `p3`, `p4` or `tmj`.
    pub name: &'static str,
    /// Position, working coordinates, mm.
    pub point: Vec3,
    /// How it was found (e.g. `file, snapped 0.4 mm`, `detected: first ridge above the mouth`).
    pub method: String,
    /// How sure the bake is of it ([`Confidence`]).
    pub confidence: Confidence,
}

/// The midline features found on the sagittal profile.
#[derive(Clone, Debug, PartialEq)]
pub struct Midline {
    /// Midline x, mm.
    pub x_mid: f32,
    /// Mouth line height on the midline.
    pub z_mouth: f32,
    /// Depth of the lips' front at the line.
    pub level: f32,
    /// Valley prominence, mm.
    pub prominence: f32,
    /// Nose tip (most forward point), if found.
    pub nose_tip: Option<Vec3>,
    /// Subnasale height (deepest point between P1 and the nose), if found.
    pub z_subnasale: Option<f32>,
    /// Mentolabial sulcus height (deepest point between P3 and P4), if found.
    pub z_sulcus: Option<f32>,
}

const PROFILE_STEP: f32 = 0.1;

/// The sagittal profile at `x`: depth every 0.1 mm from `z_lo` to `z_hi`.
struct Profile {
    z0: f32,
    col: Vec<f32>,
}

impl Profile {
    fn cast(surface: &Surface, x: f32, z_lo: f32, z_hi: f32) -> Profile {
        let n = (((z_hi - z_lo) / PROFILE_STEP).ceil() as usize + 1).min(20_000);
        let g = DepthGrid::render(surface, x, z_lo, PROFILE_STEP, 1, n);
        Profile {
            z0: z_lo,
            col: g.depth,
        }
    }
    fn z(&self, j: usize) -> f32 {
        self.z0 + j as f32 * PROFILE_STEP
    }
    fn row(&self, z: f32) -> usize {
        (((z - self.z0) / PROFILE_STEP).round().max(0.0) as usize)
            .min(self.col.len().saturating_sub(1))
    }
    fn y(&self, j: usize) -> Option<f32> {
        self.col.get(j).copied().filter(|d| d.is_finite())
    }
}

/// Walks from row `start` in direction `dir` (+1 up, -1 down) to the first extremum of
/// `sign * y` (`sign` +1: a ridge, -1: a trough): the running extremum, ended when the profile
/// turns back 0.3 mm from it or after `cap` mm. Returns the extremum's row and height, and
/// whether the walk ended on the turn (false: it ran to the cap or the profile's end).
fn first_extremum(
    p: &Profile,
    start: usize,
    dir: i64,
    cap: f32,
    sign: f32,
) -> Option<(usize, f32, bool)> {
    let steps = (cap / PROFILE_STEP) as i64;
    // The best `sign * y` so far and its row (negation is exact: a trough is a ridge of -y).
    let mut best: Option<(f32, usize)> = None;
    let mut turned = false;
    for k in 0..=steps {
        let j = start as i64 + dir * k;
        if j < 0 || j as usize >= p.col.len() {
            break;
        }
        let j = j as usize;
        let Some(y) = p.y(j) else { continue };
        let v = sign * y;
        match best {
            None => best = Some((v, j)),
            Some((m, _)) if v > m => best = Some((v, j)),
            Some((m, _)) if v < m - 0.3 => {
                turned = true;
                break;
            }
            _ => {}
        }
    }
    best.map(|(v, j)| (j, sign * v, turned))
}

/// Walks from row `start` in direction `dir` (+1 up, -1 down) to the first ridge: the running
/// maximum, ended when the profile falls 0.3 mm below it or after `cap` mm. The flag is true
/// when the walk ended on a fall (a real ridge); false when it ran to the cap or the profile's
/// end still climbing (no ridge: a tilted head or a retruded lip, see [`chord_peak`]).
fn first_ridge(p: &Profile, start: usize, dir: i64, cap: f32) -> Option<(usize, bool)> {
    let (jb, m, fell) = first_extremum(p, start, dir, cap, 1.0)?;
    // The middle of the ridge's top (within 0.1 mm of the maximum), not the argmax itself:
    // a flat-topped ridge would otherwise move with every rounding of the mesh.
    let top = |j: i64| {
        j >= 0 && (j as usize) < p.col.len() && p.y(j as usize).is_some_and(|y| y >= m - 0.1)
    };
    let (mut a, mut b) = (jb as i64, jb as i64);
    while top(a - 1) {
        a -= 1;
    }
    while top(b + 1) {
        b += 1;
    }
    Some((((a + b) / 2) as usize, fell))
}

/// The row between `ja` and `jb` (inclusive, either order) where the profile stands furthest
/// in front of (`sign` +1) or behind (`sign` -1) the chord joining the profile at `ja` and
/// `jb`, and that distance along y (mm, >= 0 in the asked direction). This is the lip's
/// (or the subnasale's) most prominent point relative to its neighbours, which does not need
/// the face to be upright: a head pitched back, or an upper lip behind the subnasale, has no
/// local maximum of y on the lip, but the lip still bulges out of the chord.
fn chord_peak(p: &Profile, ja: usize, jb: usize, sign: f32) -> Option<(usize, f32)> {
    let (ja, jb) = (ja.min(jb), ja.max(jb));
    let (ya, yb) = (p.y(ja)?, p.y(jb)?);
    if jb <= ja + 1 {
        return None;
    }
    let span = (jb - ja) as f32;
    (ja + 1..jb)
        .filter_map(|j| {
            let t = (j - ja) as f32 / span;
            p.y(j).map(|y| (sign * (y - (ya + t * (yb - ya))), j))
        })
        .max_by(|a, b| a.0.total_cmp(&b.0).then(b.1.cmp(&a.1)))
        .map(|(d, j)| (j, d))
}

/// Walks from row `start` in direction `dir` to the first trough: the running minimum, ended
/// when the profile rises 0.3 mm above it or after `cap` mm. Returns its height.
fn first_trough(p: &Profile, start: usize, dir: i64, cap: f32) -> Option<f32> {
    first_extremum(p, start, dir, cap, -1.0).map(|(j, _, _)| p.z(j))
}

fn refuse(file: &str, name: &'static str, why: &str) -> BakeError {
    BakeError::Landmark {
        file: file.to_string(),
        name,
        reason: format!(
            "{why}; supply it in a landmarks file (--landmarks L.json with \"{name}\": [x, y, z] in mesh coordinates)"
        ),
    }
}

/// All five landmarks and the midline, before P2 (which the mouth line gives).
#[derive(Clone, Debug, PartialEq)]
pub struct Found {
    /// The midline features.
    pub midline: Midline,
    /// P1, P3, P4, TMJ (P2 comes later from the mouth line unless the file gives it).
    pub p1: Landmark,
    /// Middle of the lower lip.
    pub p3: Landmark,
    /// Chin.
    pub p4: Landmark,
    /// TMJ centre.
    pub tmj: Landmark,
    /// P2 from the file, if given (working coordinates, snapped).
    pub p2_file: Option<Landmark>,
}

impl Found {
    /// The seed of the mouth-line trace.
    pub fn seed(&self) -> TraceSeed {
        TraceSeed {
            x_mid: self.midline.x_mid,
            z_mid: self.midline.z_mouth,
            h_up: (self.p1.point.z - self.midline.z_mouth).max(0.5),
            h_lo: (self.midline.z_mouth - self.p3.point.z).max(0.5),
            prominence: self.midline.prominence,
            half_width: self
                .p2_file
                .as_ref()
                .map(|p| (p.point.x - self.midline.x_mid).abs()),
        }
    }
}

/// Converts the file's points to working coordinates and snaps P1..P4 to the surface.
fn file_points(
    file: &str,
    lf: &LandmarksFile,
    frame: &FrameChoice,
    surface: &Surface,
) -> Result<[Option<Landmark>; 5], BakeError> {
    let unit_mm = lf
        .unit
        .as_deref()
        .and_then(Unit::parse)
        .map_or(frame.mm_per_unit, |u| u.mm());
    let to_mesh = unit_mm / frame.mm_per_unit;
    let tol = (0.015 * frame.head_height_mm).max(3.0);
    let mut out: [Option<Landmark>; 5] = Default::default();
    for (k, (name, p)) in NAMES.iter().zip(lf.points()).enumerate() {
        let Some(p) = p else { continue };
        let mesh = Vec3::new(p[0] as f32, p[1] as f32, p[2] as f32) * to_mesh;
        let w = frame.to_working(mesh);
        if !w.is_finite() {
            return Err(refuse(file, name, "coordinate out of range"));
        }
        if *name == "tmj" {
            let size = (surface.hi - surface.lo).length();
            let c = 0.5 * (surface.hi + surface.lo);
            if w.distance(c) > size {
                return Err(BakeError::Landmark {
                    file: file.to_string(),
                    name,
                    reason: format!(
                        "{:.0} mm from the head's centre, outside the head",
                        w.distance(c)
                    ),
                });
            }
            out[k] = Some(Landmark {
                name,
                point: w,
                method: "file".to_string(),
                confidence: Confidence::Given,
            });
            continue;
        }
        let Some((q, d)) = surface.closest_point(w) else {
            return Err(refuse(file, name, "no skin surface"));
        };
        if d > tol {
            return Err(BakeError::Landmark {
                file: file.to_string(),
                name,
                reason: format!(
                    "{d:.1} mm off the mesh surface (more than {tol:.1} mm): check its coordinates and \"unit\""
                ),
            });
        }
        out[k] = Some(Landmark {
            name,
            point: q,
            method: format!("file, snapped {d:.2} mm to the surface"),
            confidence: Confidence::Given,
        });
    }
    Ok(out)
}

/// [`find`] whose errors about a landmark given in `lf` name `lf_name`, the landmarks file,
/// instead of the mesh `file`.
pub fn find_given(
    file: &str,
    lf_name: &str,
    surface: &Surface,
    frame: &FrameChoice,
    lf: Option<&LandmarksFile>,
) -> Result<Found, BakeError> {
    find(file, surface, frame, lf).map_err(|e| match e {
        BakeError::Landmark { name, reason, .. } if lf.is_some() => BakeError::Landmark {
            file: lf_name.to_string(),
            name,
            reason,
        },
        other => other,
    })
}

/// Finds P1, P3, P4, the TMJ and the midline mouth point (P2 follows from the mouth line).
pub fn find(
    file: &str,
    surface: &Surface,
    frame: &FrameChoice,
    lf: Option<&LandmarksFile>,
) -> Result<Found, BakeError> {
    find_at(file, surface, frame, lf, None)
}

/// [`find`] with the midline forced to `x_mid` (mm, working coordinates) instead of the nose
/// tip's x; the bake uses it to re-centre the profile between the traced mouth corners of a
/// face turned or asymmetric enough that the nose tip is off the mouth's middle. Landmarks
/// given in the file still decide the midline when both P1 and P3 are given.
pub fn find_at(
    file: &str,
    surface: &Surface,
    frame: &FrameChoice,
    lf: Option<&LandmarksFile>,
    x_mid: Option<f32>,
) -> Result<Found, BakeError> {
    let x_force = x_mid;
    let given = match lf {
        Some(lf) => file_points(file, lf, frame, surface)?,
        None => Default::default(),
    };
    let [g1, g2, g3, g4, gt] = given;
    let (lo, hi) = (surface.lo, surface.hi);
    let ext = hi - lo;
    // 1. Coarse depth map, nose tip, midline.
    let step = (ext.x.max(ext.z) / 160.0).max(0.05);
    let nx = ((ext.x / step).ceil() as usize).max(1);
    let nxs = nx / 2;
    let xc = 0.5 * (lo.x + hi.x);
    let nz = ((ext.z / step).ceil() as usize).max(1);
    let coarse = DepthGrid::render(
        surface,
        xc - nxs as f32 * step,
        lo.z,
        step,
        2 * nxs + 1,
        nz + 1,
    );
    let mut tip: Option<Vec3> = None;
    for i in 0..coarse.nx {
        let x = coarse.x(i);
        if (x - xc).abs() > 0.1 * ext.x {
            continue;
        }
        for j in 0..coarse.nz {
            if let Some(d) = coarse.get(i, j)
                && tip.is_none_or(|t| d > t.y)
            {
                tip = Some(Vec3::new(x, d, coarse.z(j)));
            }
        }
    }
    let x_mid = match (&g1, &g3) {
        (Some(a), Some(b)) => 0.5 * (a.point.x + b.point.x),
        _ if x_force.is_some() => x_force.unwrap_or(xc),
        _ => match tip {
            Some(t) if (t.x - xc).abs() < 0.08 * ext.x => t.x,
            _ => xc,
        },
    };
    let Some(tip) = tip.or_else(|| g1.as_ref().map(|p| p.point + Vec3::Z * 30.0)) else {
        return Err(BakeError::Degenerate {
            file: file.to_string(),
            reason: "no surface faces the front (+forward); check --up and --forward".to_string(),
        });
    };
    // 2. Profile.
    let z_top = tip.z.min(hi.z);
    let z_bot = (tip.z - 170.0).max(lo.z);
    let prof = Profile::cast(surface, x_mid, z_bot, z_top);
    let floor = lo.y - 10.0;
    // 3. Mouth valley.
    let (s_lo, s_hi) = match (&g1, &g3) {
        (Some(a), Some(b)) => (b.point.z.min(a.point.z), a.point.z.max(b.point.z)),
        _ => (tip.z - 80.0, tip.z - 12.0),
    };
    let search = (prof.row(s_lo), prof.row(s_hi) + 1);
    let w_up = prof.col.len();
    let w_dn = (25.0 / PROFILE_STEP) as usize;
    let valley = analyse_column(&prof.col, prof.z0, PROFILE_STEP, floor, search, w_up, w_dn)
        .filter(|v| v.prominence >= 0.3)
        .ok_or_else(|| BakeError::NoMouth {
            file: file.to_string(),
            reason: format!(
                "no valley between lips on the midline (x = {x_mid:.1} mm) 12-80 mm below the nose tip; check --up/--forward or give p1 and p3 in a landmarks file"
            ),
        })?;
    let z_mouth = valley.z_center;
    // 4. P1 and P3.
    let cap_up = (0.6 * (tip.z - z_mouth)).clamp(3.0, 25.0);
    // Without a real ridge above the mouth (the profile climbs all the way to the nose), the
    // subnasale is the deepest point behind the chord from the mouth to the nose tip, and P1
    // the upper lip's bulge out of the chord from the mouth to the subnasale.
    let j_up = prof.row(valley.z_upper);
    let chord_subnasale =
        || chord_peak(&prof, j_up, prof.row(tip.z), -1.0).filter(|&(_, d)| d >= 0.5);
    let mut z_subnasale_chord = None;
    let p1 = match g1 {
        Some(p) => p,
        None => {
            let (j, fell) = first_ridge(&prof, j_up, 1, cap_up)
                .ok_or_else(|| refuse(file, "p1", "no upper lip above the mouth line"))?;
            if fell {
                Landmark {
                    name: "p1",
                    point: Vec3::new(x_mid, prof.y(j).unwrap_or(valley.front), prof.z(j)),
                    method: "detected: first ridge of the sagittal profile above the mouth line"
                        .to_string(),
                    confidence: Confidence::High,
                }
            } else {
                let (j_sn, _) = chord_subnasale().ok_or_else(|| {
                    refuse(
                        file,
                        "p1",
                        "no upper lip between the mouth line and the nose",
                    )
                })?;
                z_subnasale_chord = Some(prof.z(j_sn));
                let (j, _) = chord_peak(&prof, j_up, j_sn, 1.0)
                    .filter(|&(_, d)| d >= 0.3)
                    .ok_or_else(|| refuse(file, "p1", "the upper lip does not bulge"))?;
                Landmark {
                    name: "p1",
                    point: Vec3::new(x_mid, prof.y(j).unwrap_or(valley.front), prof.z(j)),
                    method: "detected: upper lip's bulge out of the chord from the mouth line to the subnasale (no ridge: tilted head or retruded lip)"
                        .to_string(),
                    confidence: Confidence::Medium,
                }
            }
        }
    };
    let j_dn = prof.row(valley.z_lower);
    let p3 = match g3 {
        Some(p) => p,
        None => {
            let (j, fell) = first_ridge(&prof, j_dn, -1, 25.0)
                .ok_or_else(|| refuse(file, "p3", "no lower lip below the mouth line"))?;
            let j = if fell {
                Some((
                    j,
                    "first ridge of the sagittal profile below the mouth line",
                    Confidence::High,
                ))
            } else {
                chord_peak(&prof, j_dn, prof.row(valley.z_lower - 25.0), 1.0)
                    .filter(|&(_, d)| d >= 0.3)
                    .map(|(j, _)| {
                        (
                            j,
                            "lower lip's bulge out of the chord from the mouth line to 25 mm below (no ridge)",
                            Confidence::Medium,
                        )
                    })
            };
            let (j, how, confidence) =
                j.ok_or_else(|| refuse(file, "p3", "the lower lip does not bulge"))?;
            Landmark {
                name: "p3",
                point: Vec3::new(x_mid, prof.y(j).unwrap_or(valley.front), prof.z(j)),
                method: format!("detected: {how}"),
                confidence,
            }
        }
    };
    // Subnasale and sulcus (sizes of the regions).
    let z_subnasale = z_subnasale_chord.or_else(|| {
        first_trough(
            &prof,
            prof.row(p1.point.z),
            1,
            (tip.z - p1.point.z).max(0.0),
        )
    });
    // 5. P4: from the sulcus down, the lowest-forward point of the chin, not past where the
    // profile falls 30 mm behind the lower lip (under the chin, towards the neck).
    let z_sulcus = first_trough(&prof, prof.row(p3.point.z), -1, 40.0);
    let p4 = match g4 {
        Some(p) => p,
        None => {
            let start = z_sulcus.unwrap_or(p3.point.z - 5.0).min(p3.point.z - 3.0);
            let j0 = prof.row(start);
            let steps = (75.0 / PROFILE_STEP) as usize;
            let mut best: Option<(f32, usize)> = None;
            for j in (j0.saturating_sub(steps)..=j0).rev() {
                let Some(y) = prof.y(j) else { break };
                if y < p3.point.y - 30.0 {
                    break;
                }
                let score = y - prof.z(j);
                if best.is_none_or(|(b, _)| score > b) {
                    best = Some((score, j));
                }
            }
            let Some((_, j)) = best.filter(|&(_, j)| prof.z(j) < p3.point.z - 3.0) else {
                return Err(refuse(file, "p4", "no chin below the lower lip"));
            };
            Landmark {
                name: "p4",
                point: Vec3::new(x_mid, prof.y(j).unwrap_or(p3.point.y), prof.z(j)),
                method: "detected: lowest-forward point (max y - z) of the sagittal profile below the lower lip"
                    .to_string(),
                confidence: if z_sulcus.is_some() {
                    Confidence::High
                } else {
                    Confidence::Medium
                },
            }
        }
    };
    // Order checks (these also catch impossible file landmarks).
    if p1.point.z <= z_mouth {
        return Err(refuse(file, "p1", "it is not above the mouth line"));
    }
    if p3.point.z >= z_mouth {
        return Err(refuse(file, "p3", "it is not below the mouth line"));
    }
    if p4.point.z >= p3.point.z - 2.0 {
        return Err(BakeError::Landmark {
            file: file.to_string(),
            name: "p4",
            reason: format!(
                "the chin is not below the lower lip (p4 {:.1} mm vs p3 {:.1} mm up the head): impossible order",
                p4.point.z, p3.point.z
            ),
        });
    }
    let h = z_mouth - p4.point.z;
    // 7. TMJ.
    let tmj = match gt {
        Some(p) => p,
        None => Landmark {
            name: "tmj",
            point: Vec3::new(x_mid, valley.front - 2.0 * h, z_mouth + 0.7 * h),
            method: "detected: head proportions (2.0 h behind the lips, 0.7 h above the mouth line, h = mouth line to chin)".to_string(),
            confidence: Confidence::Low,
        },
    };
    if tmj.point.y >= p1.point.y.min(p3.point.y) - 10.0 {
        return Err(refuse(file, "tmj", "it is not behind the lips"));
    }
    if tmj.point.z <= p4.point.z {
        return Err(refuse(file, "tmj", "it is below the chin"));
    }
    Ok(Found {
        midline: Midline {
            x_mid,
            z_mouth,
            level: valley.front,
            prominence: valley.prominence,
            nose_tip: Some(tip),
            z_subnasale,
            z_sulcus,
        },
        p1,
        p3,
        p4,
        tmj,
        p2_file: g2,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit;

    #[test]
    fn landmarks_files_are_checked() {
        let lf = LandmarksFile::parse(br#"{"p1": [0, 1, 2], "unit": "cm"}"#, "l.json").unwrap();
        assert_eq!(lf.p1, Some([0.0, 1.0, 2.0]));
        assert_eq!(lf.points()[1..], [None; 4]);
        for (json, expect) in [
            (&br#"{"p5": [0, 1, 2]}"#[..], "unknown field"),
            (br#"{"unit": "inch"}"#, "unknown unit"),
            (br#"{"p4": [0, 1e12, 2]}"#, "landmark p4"),
            (br#"{"p1": [0, 1]"#, "bad landmarks file"),
        ] {
            let e = LandmarksFile::parse(json, "l.json")
                .unwrap_err()
                .to_string();
            assert!(e.starts_with("l.json: ") && e.contains(expect), "{e}");
        }
    }

    #[test]
    fn detected_landmarks_are_in_order_on_the_midline() {
        let s = testkit::reference();
        let f = find("r.glb", &s.surface, &s.fc, None).unwrap();
        let z = |l: &Landmark| l.point.z;
        assert!(z(&f.p1) > f.midline.z_mouth && f.midline.z_mouth > z(&f.p3));
        assert!(z(&f.p3) > z(&f.p4));
        for l in [&f.p1, &f.p3, &f.p4, &f.tmj] {
            assert!((l.point.x - f.midline.x_mid).abs() < 1.0, "{l:?}");
            assert!(l.method.starts_with("detected"), "{l:?}");
        }
        // The TMJ is behind the lips, the chin below and not far behind them.
        assert!(f.tmj.point.y < f.p1.point.y - 50.0);
        assert!(f.p4.point.y > f.p3.point.y - 15.0);
        assert!(f.p2_file.is_none());
    }

    #[test]
    fn a_given_point_off_the_mesh_names_the_landmarks_file() {
        let s = testkit::reference();
        // P1 half a metre in front of the face (the reference head is in metres).
        let lf = LandmarksFile {
            p1: Some([0.0, 0.0, 0.5]),
            ..LandmarksFile::default()
        };
        let e = find_given("r.glb", "l.json", &s.surface, &s.fc, Some(&lf)).unwrap_err();
        let e = e.to_string();
        assert!(
            e.starts_with("l.json: landmark p1") && e.contains("off the mesh"),
            "{e}"
        );
        // A point on the lips is snapped and kept.
        let p1 = s.fc.to_mesh(s.found.p1.point);
        let lf = LandmarksFile {
            p1: Some([p1.x as f64, p1.y as f64, p1.z as f64]),
            ..LandmarksFile::default()
        };
        let f = find_given("r.glb", "l.json", &s.surface, &s.fc, Some(&lf)).unwrap();
        assert!(f.p1.method.starts_with("file"), "{:?}", f.p1);
        assert!(f.p1.point.distance(s.found.p1.point) < 0.01);
    }
}
