//! Stage 6, **jaw** weights: how much of the jaw's rigid motion (rotation about the TMJ) each
//! vertex follows, in [0, 1].
//!
//! * By role: lower teeth and tongue 1; upper teeth, eyes and other parts 0.
//! * Skin, away from the mouth: a **band** in the sagittal angle about the TMJ. With `φ` the angle
//!   of a point seen from the TMJ (forward 0, up positive) and `φc` that of the mouth corner,
//!   the weight is `1 - smoothstep((φ - (φc - δd)) / (δu + δd))`: 1 below the band (the chin and
//!   the face below the lower lip), 0 above it (nose, cheeks, skull). `δu = 0.15 W / r`,
//!   `δd = 0.5 W / r` (`W` the mouth width, `r` the corner's distance to the TMJ): an angular
//!   band spreads the jaw's rotation evenly (the displacement and the band's width both grow
//!   with the distance to the TMJ), so the skin stretches by the same ratio everywhere in it.
//!   The weight fades to 0 behind the TMJ (over 0.3 W) and down the neck (from 0.1 h to 0.9 h
//!   below the chin, `h` the mouth-to-chin height), so the back of the head and the neck stay.
//! * Skin near the mouth: the lip a vertex belongs to decides (1 for the lower lip, 0 for the
//!   upper lip), blended into the band by `t = zone · (1 - lateral)`, where `zone` is the region
//!   factor of spheroids 1.35 times the lips' and `lateral = smoothstep((|x|/(W/2) - 0.7)/0.3)`
//!   hands over to the band towards the corners, where the lips join and no cut separates them.
//!
//! All the pieces are C1 functions of position, so the weight field has no crease; the only
//! discontinuity is across the mouth line, where the mesh is cut anyway.

use glam::Vec3;

use crate::regions::{Lip, Spheroids, smoothstep};

/// What the jaw weights are computed from (working coordinates, mm).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct JawModel {
    /// TMJ centre.
    pub tmj: Vec3,
    /// Right mouth corner (P2).
    pub corner: Vec3,
    /// Chin (P4).
    pub chin: Vec3,
    /// Mouth centre (the head frame's origin).
    pub origin: Vec3,
    /// Half the mouth width, mm.
    pub half_width: f32,
    /// The lip zone (region spheroids scaled up).
    pub zone: Spheroids,
}

impl JawModel {
    /// Builds the model; the zone is the region spheroids scaled by 1.35.
    pub fn new(tmj: Vec3, corner: Vec3, chin: Vec3, origin: Vec3, regions: &Spheroids) -> Self {
        JawModel {
            tmj,
            corner,
            chin,
            origin,
            half_width: regions.half_width,
            zone: regions.scaled(1.35),
        }
    }

    /// The band weight of a skin point (ignoring the lips).
    pub fn band(&self, p: Vec3) -> f32 {
        let w = 2.0 * self.half_width;
        let t = self.tmj;
        let rc = ((self.corner.y - t.y).powi(2) + (self.corner.z - t.z).powi(2))
            .sqrt()
            .max(1.0);
        let phi_c = (self.corner.z - t.z).atan2(self.corner.y - t.y);
        let (du, dd) = (0.15 * w / rc, 0.5 * w / rc);
        let phi = (p.z - t.z).atan2(p.y - t.y);
        let band = 1.0 - smoothstep((phi - (phi_c - dd)) / (du + dd));
        let back = smoothstep((p.y - t.y) / (0.3 * w));
        let h = (self.origin.z - self.chin.z).max(1.0);
        let neck = 1.0 - smoothstep(((self.chin.z - 0.1 * h) - p.z) / (0.8 * h));
        band * back * neck
    }

    /// The jaw weight of a skin point of lip `lip`.
    pub fn skin(&self, p: Vec3, lip: Lip) -> f32 {
        let band = self.band(p);
        let label = match lip {
            Lip::Upper => 0.0,
            Lip::Lower => 1.0,
            Lip::None => return band,
        };
        let zone = self.zone.factor(p - self.origin);
        let u = (p.x - self.origin.x).abs() / self.half_width.max(1e-6);
        let lateral = smoothstep((u - 0.7) / 0.3);
        let t = zone * (1.0 - lateral);
        band + t * (label - band)
    }
}
