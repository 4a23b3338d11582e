//! Bake stages of **the mouth**: the line where the lips meet, and the cut along it.
//!
//! 1. [`trace`]: the frontal trace ([`mouthline::trace`]) from the landmarks' midline mouth
//!    point, refused when implausible ([`plausible`]). A turned or asymmetric face has its nose
//!    tip (and so the first midline) off the mouth's middle: when the traced corners' middle is
//!    more than [`RECENTRE_MM`] off it, the landmarks and the line are found again there, and
//!    kept when plausible too.
//! 2. [`hole_line`]: when the mouth is a hole in the skin, the hole's medial line
//!    ([`contour::find`], spade CDT in the frontal plane) replaces the trace, whose crease may
//!    sit off the hole behind it, if the two agree in width and height.
//! 3. [`cut`]: the joining triangles and the closed-seam vertices along the final line
//!    ([`mouthline::cut`]).
//!
//! [`mouthline::trace`]: crate::mouthline::trace
//! [`mouthline::cut`]: crate::mouthline::cut
//! [`plausible`]: crate::plausible
//! [`contour::find`]: crate::contour::find

use crate::contour;
use crate::error::BakeError;
use crate::frame::FrameChoice;
use crate::landmarks::{self, Found, LandmarksFile};
use crate::mouthline::{self, LinePoint, MouthCut, MouthKind, MouthLine};
use crate::plausible;
use crate::surface::Surface;
use crate::topology::Topology;

/// Lateral offset (mm) between the profile's midline and the middle of the traced corners
/// above which the landmarks are found again on the mouth's middle.
pub const RECENTRE_MM: f32 = 1.5;

/// How the mouth line was found: the frontal trace.
pub const TRACED: &str = "frontal trace";
/// How the mouth line was found: the medial line of the mouth hole.
pub const HOLE_MEDIAL: &str = "hole medial line (CDT)";

/// Traces the mouth line from `found`, checks it and re-centres it (step 1 of the module docs).
/// `given` are the user's landmarks. Errors name `file`.
pub fn trace(
    file: &str,
    surface: &Surface,
    fc: &FrameChoice,
    given: Option<&LandmarksFile>,
    found: Found,
) -> Result<(Found, MouthLine), BakeError> {
    let line = mouthline::trace(surface, &found.seed()).map_err(|reason| BakeError::NoMouth {
        file: file.to_string(),
        reason: format!("{reason}; check --up/--forward, or give p1, p2, p3 in a landmarks file"),
    })?;
    plausible::check_mouth(file, fc, &found, &line)?;
    let (found, mut line) = recentre(file, surface, fc, given, found, line);
    line.warnings
        .extend(plausible::proportion_warning(&found, &line));
    Ok((found, line))
}

/// Finds the landmarks and the mouth line again on the middle of the traced corners when it
/// is more than [`RECENTRE_MM`] off the first midline (and the landmarks file does not fix the
/// midline); keeps the first result when the second is not plausible.
fn recentre(
    file: &str,
    surface: &Surface,
    fc: &FrameChoice,
    given: Option<&LandmarksFile>,
    found: Found,
    line: MouthLine,
) -> (Found, MouthLine) {
    let fixed = given.is_some_and(|l| (l.p1.is_some() && l.p3.is_some()) || l.p2.is_some());
    let c = 0.5 * (line.left().x + line.right().x);
    if fixed || (c - found.midline.x_mid).abs() <= RECENTRE_MM {
        return (found, line);
    }
    let again = landmarks::find_at(file, surface, fc, given, Some(c))
        .ok()
        .and_then(|f| {
            let l = mouthline::trace(surface, &f.seed()).ok()?;
            plausible::mouth_problem(fc, &f, &l)
                .is_none()
                .then_some((f, l))
        });
    match again {
        Some((mut f, mut l)) => {
            let note = format!(
                "the midline was moved {:.1} mm from the nose tip to the middle of the mouth corners",
                c - found.midline.x_mid
            );
            for lm in [&mut f.p1, &mut f.p3, &mut f.p4] {
                if lm.method.starts_with("detected") {
                    lm.method.push_str(" (on the mouth's middle)");
                }
            }
            l.warnings.push(note);
            (f, l)
        }
        None => (found, line),
    }
}

/// Replaces the traced `line` by the medial line of the mouth hole when the mouth is a hole in
/// the skin triangles `skin_tris` and its contour agrees with the trace (step 2 of the module
/// docs); returns the line used and how it was found ([`TRACED`] or [`HOLE_MEDIAL`]), and adds
/// what it decided to `warnings`.
pub fn hole_line(
    fc: &FrameChoice,
    found: &Found,
    topo: &Topology,
    indices: &[u32],
    skin_tris: &[u32],
    line: MouthLine,
    warnings: &mut Vec<String>,
) -> (MouthLine, &'static str) {
    let z_mid = line.z_at(line.x_mid);
    let lip = (found.p1.point.z - z_mid)
        .max(z_mid - found.p3.point.z)
        .max(1.0);
    let seed = contour::HoleSeed {
        x_mid: line.x_mid,
        z_mid,
        lip,
    };
    let Some(c) = contour::find(topo, indices, skin_tris, &seed) else {
        return (line, TRACED);
    };
    let (w_hole, w_trace) = (c.right.x - c.left.x, 2.0 * line.half_width);
    let z_hole = mouthline::interp_pairs(&c.medial, line.x_mid);
    if !(0.6 * w_trace..=1.6 * w_trace).contains(&w_hole) || (z_hole - z_mid).abs() > 1.5 * lip {
        warnings.push(format!(
            "a hole {w_hole:.0} mm wide near the mouth does not match the traced mouth line ({w_trace:.0} mm): kept the trace"
        ));
        return (line, TRACED);
    }
    // Beyond the traced corners the hole's line runs on to the hole's corners; its depth goes
    // from the trace's corner depth towards the hole's, at most a quarter width deeper.
    let (l, r) = (line.left(), line.right());
    let y_of = |x: f32| -> f32 {
        if x < l.x {
            let t = ((l.x - x) / (l.x - c.left.x).max(1e-3)).clamp(0.0, 1.0);
            l.y + t * (c.left.y.max(l.y - 0.25 * w_trace) - l.y)
        } else if x > r.x {
            let t = ((x - r.x) / (c.right.x - r.x).max(1e-3)).clamp(0.0, 1.0);
            r.y + t * (c.right.y.max(r.y - 0.25 * w_trace) - r.y)
        } else {
            line.y_at(x)
        }
    };
    let points: Vec<LinePoint> = c
        .medial
        .iter()
        .zip(&c.gap)
        .map(|(&(x, z), &g)| LinePoint {
            x,
            z,
            y: y_of(x),
            prominence: line.prominence_at(x),
            gap: g,
        })
        .collect();
    let hl = line.x_mid - c.left.x;
    let hr = c.right.x - line.x_mid;
    let mut hw = Vec::new();
    if (hl - hr).abs() > 0.2 * hl.max(hr) {
        hw.push(format!(
            "mouth corners are asymmetric ({hl:.1} mm left, {hr:.1} mm right of the midline)"
        ));
    }
    let hole = MouthLine::from_points(points, line.x_mid, 0.5 * (hl + hr), hw);
    if plausible::mouth_problem(fc, found, &hole).is_some() {
        return (line, TRACED);
    }
    warnings.extend(hole.warnings.iter().cloned());
    warnings.push(format!(
        "the mouth is a hole in the skin ({} boundary vertices): its medial line ({} CDT edges across it) is the mouth line",
        c.loop_len, c.cdt_edges
    ));
    (hole, HOLE_MEDIAL)
}

/// The cut along the final `line` through the skin triangles `skin_tris` (step 3 of the module
/// docs). A welded vertex within a tenth of the lips' half height (P1 to P3, at least 0.05 mm)
/// of the line is on it. A closed seam adds a warning to `warnings`.
pub fn cut(
    line: &MouthLine,
    found: &Found,
    topo: &Topology,
    indices: &[u32],
    skin_tris: &[u32],
    warnings: &mut Vec<String>,
) -> MouthCut {
    let seam_eps = 0.1 * (found.p1.point.z - found.p3.point.z).abs().max(1.0) / 2.0;
    let cut = mouthline::cut(line, topo, indices, skin_tris, seam_eps);
    if cut.kind == MouthKind::Seam {
        warnings.push(format!(
            "the lips meet in a closed seam ({} shared vertices, {} triangles across the line): they separate in the rig but those triangles stretch when the mouth opens",
            cut.seam_vertices,
            cut.joining.len()
        ));
    }
    cut
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::testkit;

    #[test]
    fn the_reference_mouth_is_traced_between_its_corners() {
        let s = testkit::reference();
        let w = 2.0 * s.line.half_width;
        assert!((48.0..60.0).contains(&w), "{w}");
        assert!(s.line.left().x < -20.0 && s.line.right().x > 20.0);
        assert!(s.line.warnings.is_empty(), "{:?}", s.line.warnings);
        // Between the lips.
        let z = s.line.z_at(s.line.x_mid);
        assert!(s.found.p1.point.z > z && z > s.found.p3.point.z);
    }

    #[test]
    fn a_midline_off_the_mouth_is_moved_to_its_middle() {
        let s = testkit::reference();
        let mut off = s.found.clone();
        off.midline.x_mid += 4.0;
        let (f, line) = trace("r.glb", &s.surface, &s.fc, None, off).unwrap();
        crate::testkit::assert_warned(&line.warnings, "midline was moved");
        assert!((f.midline.x_mid - s.found.midline.x_mid).abs() < 0.5);
        assert!(
            f.p1.method.ends_with("(on the mouth's middle)"),
            "{:?}",
            f.p1
        );
        // A landmarks file with P2 fixes the midline: no second search.
        let given = LandmarksFile {
            p2: Some([0.0; 3]),
            ..LandmarksFile::default()
        };
        let mut off = s.found.clone();
        off.midline.x_mid += 4.0;
        let (f, _) = trace("r.glb", &s.surface, &s.fc, Some(&given), off).unwrap();
        assert_eq!(f.midline.x_mid, s.found.midline.x_mid + 4.0);
    }

    #[test]
    fn a_mouth_that_is_no_hole_keeps_its_trace_and_its_gap() {
        let s = testkit::reference();
        let tris = &s.skin.triangles;
        let mut notes = Vec::new();
        let (line, how) = hole_line(
            &s.fc,
            &s.found,
            &s.topo,
            &s.src.indices,
            tris,
            s.line.clone(),
            &mut notes,
        );
        assert_eq!(how, TRACED);
        assert_eq!(line, s.line);
        assert!(notes.is_empty(), "{notes:?}");
        let cut = cut(&line, &s.found, &s.topo, &s.src.indices, tris, &mut notes);
        assert_eq!(cut.kind, MouthKind::Gap);
        assert!(cut.fill.is_empty() && cut.seam.is_empty());
        assert_eq!(cut.depth_mm, 0.25 * 2.0 * line.half_width);
        assert!(notes.is_empty(), "{notes:?}");
    }
}
