//! Mouth measurements on the deformed mesh (not on the fiducial curves), head frame, mm:
//! the aperture at the lip pair and its smallest value along the mouth line (both the player's
//! one definition, [`visema_player::aperture`]), the mouth width and the lip protrusion.

use visema_formats::pack::HeadPack;
use visema_player::aperture::{self, MouthLine};

/// Which vertices are measured; found once from the rest mesh.
#[derive(Clone, Debug, PartialEq)]
pub struct Gauges {
    /// Inner-lip midline pair `[upper, lower]` (the rig's `lip_pair`).
    pub lip_pair: [usize; 2],
    /// Mouth corners `[left, right]` (the rig's `corners`).
    pub corners: [usize; 2],
    /// The vertices nearest to the rest P1 (upper lip midpoint) and P3 (lower lip midpoint).
    pub lip_mids: [usize; 2],
    /// Rest head-frame y (forward) of `lip_mids`, mm.
    rest_y: [f32; 2],
    /// The vertex pairs across the mouth line.
    pub mouth_line: MouthLine,
}

/// One frame's measurements, mm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Mouth {
    /// The aperture: the signed vertical opening at the lip pair ([`aperture::aperture_mm`]);
    /// negative where the lips interpenetrate.
    pub aperture_mm: f32,
    /// The smallest signed vertical opening over the mouth line's vertex pairs, corner to
    /// corner ([`MouthLine::min_opening_mm`]): negative if the lips interpenetrate anywhere.
    pub aperture_min_mm: f32,
    /// Distance between the deformed mouth corners.
    pub width_mm: f32,
    /// Mean forward (head y) displacement of the deformed upper and lower lip midpoints.
    pub protrusion_mm: f32,
}

impl Gauges {
    /// Picks the vertices. `None` when the rig's landmark indices are outside the mesh or the
    /// mesh is empty. Cost: one pass over the vertices.
    pub fn new(pack: &HeadPack) -> Option<Gauges> {
        let n = pack.mesh.positions.len();
        let idx = |i: u32| ((i as usize) < n).then_some(i as usize);
        let lip_pair = [idx(pack.rig.lip_pair[0])?, idx(pack.rig.lip_pair[1])?];
        let corners = [idx(pack.rig.corners[0])?, idx(pack.rig.corners[1])?];
        let nearest = |target: [f32; 3]| {
            let mut best = (f32::INFINITY, None);
            for (i, p) in pack.mesh.positions.iter().enumerate() {
                let h = pack.frame.to_head(*p);
                let d = (0..3).map(|k| (h[k] - target[k]).powi(2)).sum::<f32>();
                if d < best.0 {
                    best = (d, Some(i));
                }
            }
            best.1
        };
        let lip_mids = [nearest(pack.rig.p1)?, nearest(pack.rig.p3)?];
        let rest_y = [
            pack.frame.to_head(pack.mesh.positions[lip_mids[0]])[1],
            pack.frame.to_head(pack.mesh.positions[lip_mids[1]])[1],
        ];
        Some(Gauges {
            lip_pair,
            corners,
            lip_mids,
            rest_y,
            mouth_line: MouthLine::from_pack(pack),
        })
    }

    /// Measures deformed `positions` (mesh frame, same vertex order as the pack). Cost: O(1).
    pub fn measure(&self, pack: &HeadPack, positions: &[[f32; 3]]) -> Mouth {
        let h = |i: usize| {
            positions
                .get(i)
                .map(|p| pack.frame.to_head(*p))
                .unwrap_or([f32::NAN; 3])
        };
        let dist =
            |a: [f32; 3], b: [f32; 3]| (0..3).map(|k| (a[k] - b[k]).powi(2)).sum::<f32>().sqrt();
        let up = h(self.lip_mids[0]);
        let lo = h(self.lip_mids[1]);
        Mouth {
            aperture_mm: aperture::aperture_mm(pack, positions),
            aperture_min_mm: self.mouth_line.min_opening_mm(&pack.frame, positions),
            width_mm: dist(h(self.corners[0]), h(self.corners[1])),
            protrusion_mm: 0.5 * ((up[1] - self.rest_y[0]) + (lo[1] - self.rest_y[1])),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::export::rig::reference_deform;
    use crate::testmesh;
    use visema_player::Pose;

    #[test]
    fn opening_and_protruding_show_in_the_measures() {
        let pack = testmesh::sphere_head(32);
        let g = Gauges::new(&pack).unwrap();
        let rest = g.measure(&pack, &pack.mesh.positions);
        assert!(rest.protrusion_mm.abs() < 1e-4);
        assert!((rest.width_mm - 48.0).abs() < 6.0, "{rest:?}");
        let open = reference_deform(
            &pack,
            &Pose {
                jaw_deg: 10.0,
                ..Pose::REST
            },
        );
        let m = g.measure(&pack, &open);
        assert!(m.aperture_mm > rest.aperture_mm + 1.0, "{rest:?} {m:?}");
        let pout = reference_deform(
            &pack,
            &Pose {
                upper: [0.0, 3.0, 0.0],
                lower: [0.0, 3.0, 0.0],
                ..Pose::REST
            },
        );
        let m = g.measure(&pack, &pout);
        assert!(m.protrusion_mm > 1.0, "{m:?}");
    }
}
