//! Our pose as the 52 ARKit blend-shape weights.
//!
//! ARKit's shapes are defined by what a face does (Apple's `ARFaceAnchor.BlendShapeLocation`):
//! `jawOpen` opens the jaw, `mouthClose` closes the lips *while the jaw is open* (so
//! `mouthClose = jawOpen` means lips together with the jaw at that opening), `mouthFunnel` and
//! `mouthPucker` round the lips open or closed, `mouthStretch*`, `mouthSmile*` and `mouthFrown*`
//! move the corners, `mouthRollLower` tucks the lower lip in, `mouthUpperUp*` and
//! `mouthLowerDown*` raise the upper and lower the lower lip on their own, `mouthPress*` presses
//! the lips together. The mapping reads a [`Sample`] (reference-face mm, head frame: x the
//! subject's right, y forward, z up) and sets, each clamped to [0, 1]:
//!
//! | shape | weight | full scale |
//! |---|---|---|
//! | `jawOpen` | chin drop / [`JAW_FULL_MM`] | 25 mm chin drop |
//! | `mouthClose` | `jawOpen` × (jaw-only aperture − aperture) / (jaw-only aperture − rest aperture), when the lips are closer than the jaw alone leaves them | lips at rest closure |
//! | `mouthUpperUp{Left,Right}` | upper-lip rise / [`UPPER_FULL_MM`] | 5 mm |
//! | `mouthLowerDown{Left,Right}` | voluntary lower-lip drop / [`LOWER_FULL_MM`] | 6 mm |
//! | `mouthRollLower` | lower-lip retraction (labiodental contact) / [`ROLL_FULL_MM`] | 4 mm back |
//! | `mouthFunnel` | rounding × open share | rounding: max(protrusion / 5 mm, narrowing / 6 mm) |
//! | `mouthPucker` | rounding × (1 − open share) | open share: aperture / [`FUNNEL_OPEN_MM`] (6 mm) |
//! | `mouthStretch{Left,Right}` | ½ × widening / [`SPREAD_FULL_MM`] | 6 mm per corner |
//! | `mouthSmile{Left,Right}` | ½ × widening / 6 mm + corner rise / [`CORNER_Z_FULL_MM`] | 4 mm |
//! | `mouthFrown{Left,Right}` | corner fall / 4 mm | 4 mm |
//! | `mouthDimple{Left,Right}` | corner pulled back / [`DIMPLE_FULL_MM`] | 4 mm |
//! | `mouthPress{Left,Right}` | [`PRESS`] × (1 − aperture / 1 mm) inside a bilabial closure | 0.5 |
//!
//! Protrusion is the mean forward displacement of the two lips; narrowing and widening are the
//! corner's inward and outward lateral displacement; the "open share" splits rounding between
//! the open funnel and the closed pucker. Widening goes half to `mouthStretch` and half to
//! `mouthSmile`, whose vertical pulls cancel, so a spread /i/ keeps its corners level. Every
//! other shape (eyes, brows, cheeks, nose, `jawForward/Left/Right`, `mouthLeft/Right`,
//! `mouthRollUpper`, `mouthShrug*`, `tongueOut`) stays 0: our model moves the jaw and lips
//! symmetrically and nothing else. Left and right weights are equal.
//!
//! Bilabials end with the lips closed in ARKit's own terms: at a closure the pose's aperture is
//! the rest aperture (0 for lips that touch at rest), so `mouthClose = jawOpen`, and
//! `mouthPress` adds the pressure of a closure.

use std::ops::Range;

use super::names::{ARKIT, arkit_index};
use super::{Sample, unit};

/// Chin drop (mm, reference face) at `jawOpen = 1`. Our widest /a/ drops the chin 11 mm:
/// `jawOpen` 0.44, in the range face capture reports for open vowels in speech.
pub const JAW_FULL_MM: f32 = 25.0;
/// Upper-lip rise (mm) at `mouthUpperUp = 1`.
pub const UPPER_FULL_MM: f32 = 5.0;
/// Voluntary lower-lip drop (mm) at `mouthLowerDown = 1`.
pub const LOWER_FULL_MM: f32 = 6.0;
/// Lower-lip retraction (mm) at `mouthRollLower = 1` (labiodentals retract 3.5 mm).
pub const ROLL_FULL_MM: f32 = 4.0;
/// Lip protrusion (mm) at full rounding.
pub const PROTRUSION_FULL_MM: f32 = 5.0;
/// Corner narrowing (mm per corner) at full rounding.
pub const NARROW_FULL_MM: f32 = 6.0;
/// Aperture (mm) from which rounding is all `mouthFunnel` (below it, part `mouthPucker`).
pub const FUNNEL_OPEN_MM: f32 = 6.0;
/// Corner widening (mm per corner) at full spread.
pub const SPREAD_FULL_MM: f32 = 6.0;
/// Corner rise or fall (mm) at `mouthSmile`/`mouthFrown = 1`.
pub const CORNER_Z_FULL_MM: f32 = 4.0;
/// Corner retraction (mm) at `mouthDimple = 1`.
pub const DIMPLE_FULL_MM: f32 = 4.0;
/// `mouthPress` at a full closure.
pub const PRESS: f32 = 0.5;

/// The ARKit shapes this mapping can make non-zero (the rest are always 0), in [`ARKIT`]
/// order: `jawOpen` to `mouthPucker`, `mouthSmileLeft` to `mouthRollLower`, and
/// `mouthPressLeft` to `mouthUpperUpRight` (`mouthLeft`, `mouthRight`, `mouthRollUpper` and
/// the shrugs stay 0).
pub const DRIVEN: [&str; 19] = select(&ARKIT, [17..21, 23..32, 35..41]);

/// The names of `all` in `ranges` (indices into `all`), in order: a sub-list written by where
/// it stands in the full list rather than by copying its names.
const fn select<const N: usize>(
    all: &[&'static str],
    ranges: [Range<usize>; 3],
) -> [&'static str; N] {
    let mut out = [""; N];
    let (mut n, mut r) = (0, 0);
    while r < ranges.len() {
        let mut i = ranges[r].start;
        while i < ranges[r].end {
            out[n] = all[i];
            n += 1;
            i += 1;
        }
        r += 1;
    }
    // The ranges must fill the list exactly (a compile error otherwise: this is const).
    assert!(n == N, "the ranges do not cover the list");
    out
}

/// The 52 weights (in [`ARKIT`] order) for one sample.
pub fn weights(s: &Sample) -> [f32; 52] {
    let mut w = [0.0f32; 52];
    let mut set = |name: &str, v: f32| {
        if let Some(i) = arkit_index(name) {
            w[i] = unit(v);
        }
    };
    let pair = |set: &mut dyn FnMut(&str, f32), base: &str, v: f32| {
        set(&format!("{base}Left"), v);
        set(&format!("{base}Right"), v);
    };

    let jaw = unit(s.chin_down / JAW_FULL_MM);
    set("jawOpen", jaw);
    // Lips closer than the jaw alone leaves them: mouthClose, as a share of jawOpen.
    let free = s.jaw_aperture - s.rest_aperture;
    let close = if jaw > 0.0 && s.aperture < s.jaw_aperture {
        if free > 1e-3 {
            jaw * unit((s.jaw_aperture - s.aperture) / free)
        } else {
            jaw
        }
    } else {
        0.0
    };
    set("mouthClose", close);
    pair(&mut set, "mouthUpperUp", s.upper[2] / UPPER_FULL_MM);
    pair(&mut set, "mouthLowerDown", -s.lower[2] / LOWER_FULL_MM);
    set("mouthRollLower", -s.lower[1] / ROLL_FULL_MM);

    let protrusion = 0.5 * (s.upper[1] + s.lower[1]);
    let rounding = unit((protrusion / PROTRUSION_FULL_MM).max(-s.corner[0] / NARROW_FULL_MM));
    let open = unit(s.aperture / FUNNEL_OPEN_MM);
    set("mouthFunnel", rounding * open);
    set("mouthPucker", rounding * (1.0 - open));

    let spread = unit(s.corner[0] / SPREAD_FULL_MM);
    let lift = s.corner[2] / CORNER_Z_FULL_MM;
    pair(&mut set, "mouthStretch", 0.5 * spread);
    pair(&mut set, "mouthSmile", 0.5 * spread + lift.max(0.0));
    pair(&mut set, "mouthFrown", (-lift).max(0.0));
    pair(&mut set, "mouthDimple", -s.corner[1] / DIMPLE_FULL_MM);

    let press = if s.closure {
        PRESS * unit(1.0 - (s.aperture - s.rest_aperture.min(0.0)))
    } else {
        0.0
    };
    pair(&mut set, "mouthPress", press);
    w
}

/// The ARKit curves of a list of samples (52 names, [`ARKIT`] order).
pub fn curves(samples: &[Sample], fps: f64) -> super::Curves {
    super::Curves {
        names: ARKIT.iter().map(|s| s.to_string()).collect(),
        fps,
        times: samples.iter().map(|s| s.t).collect(),
        weights: samples.iter().map(|s| weights(s).to_vec()).collect(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn get(w: &[f32; 52], n: &str) -> f32 {
        w[arkit_index(n).unwrap()]
    }

    #[test]
    fn rest_is_all_zero() {
        let w = weights(&Sample::default());
        assert!(w.iter().all(|&x| x == 0.0));
    }

    #[test]
    fn a_closure_closes_the_lips_against_the_open_jaw() {
        let s = Sample {
            chin_down: 1.5,
            jaw_aperture: 1.2,
            aperture: 0.0,
            rest_aperture: 0.0,
            closure: true,
            ..Sample::default()
        };
        let w = weights(&s);
        assert!(get(&w, "jawOpen") > 0.0);
        assert_eq!(get(&w, "mouthClose"), get(&w, "jawOpen"));
        assert_eq!(get(&w, "mouthPressLeft"), PRESS);
    }

    #[test]
    fn open_vowels_open_the_jaw_and_rounded_ones_round() {
        let a = weights(&Sample {
            chin_down: 11.0,
            jaw_aperture: 9.0,
            aperture: 9.5,
            ..Sample::default()
        });
        assert!((get(&a, "jawOpen") - 0.44).abs() < 1e-6);
        assert_eq!(get(&a, "mouthClose"), 0.0);
        let u = weights(&Sample {
            chin_down: 3.0,
            upper: [0.0, 4.5, 0.0],
            lower: [0.0, 4.0, 0.0],
            corner: [-5.0, 4.0, 0.0],
            aperture: 2.0,
            jaw_aperture: 2.5,
            ..Sample::default()
        });
        let round = get(&u, "mouthFunnel") + get(&u, "mouthPucker");
        assert!(round > 0.8, "{round}");
        assert_eq!(get(&u, "mouthStretchLeft"), 0.0);
        let i = weights(&Sample {
            corner: [3.0, -1.5, 0.0],
            ..Sample::default()
        });
        assert_eq!(get(&i, "mouthStretchLeft"), get(&i, "mouthSmileRight"));
        assert!(get(&i, "mouthDimpleLeft") > 0.0);
    }
}
