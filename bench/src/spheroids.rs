//! Baseline (b), the paper's desktop approach: nothing precomputed but the rest mesh; every
//! frame, every vertex of the mesh is tested against the lip spheroids and gets its movement
//! factor, corner blend, side and jaw weight evaluated, then deformed with the same formula as
//! the player (ARCHITECTURE.md).
//!
//! The region functions are the bake's own ([`visema_bake::regions::Spheroids::factor`],
//! `corner`, `side` and [`visema_bake::jaw::JawModel::skin`]), with the spheroids rebuilt from
//! the bake's report, so this does the same math per vertex that the bake does once. What the
//! desktop approach cannot have is the bake's geodesic flood (which lip a vertex belongs to is
//! decided by connectivity across the mouth line, offline): here, as in the paper, the side of
//! the mouth plane (`z >= 0` in the head frame) decides. Teeth and tongue follow the jaw
//! rigidly, other parts stay, exactly as the bake assigns them.

use glam::{Mat3, Vec3};
use visema_bake::jaw::JawModel;
use visema_bake::regions::{Lip, Spheroids};
use visema_bake::report::RegionReport;
use visema_formats::pack::{HeadPack, Role};
use visema_player::Pose;
use visema_player::pose::JawTransform;

/// What one vertex is, for the per-frame evaluation (static; the factors are not stored).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Skin,
    Jaw,
    Still,
}

/// The desktop-style player: rest mesh in both frames, and the region functions.
pub struct DesktopSpheroids {
    rest_mesh: Vec<Vec3>,
    rest_head: Vec<Vec3>,
    normal_mesh: Vec<Vec3>,
    normal_head: Vec<Vec3>,
    kind: Vec<Kind>,
    spheroids: Spheroids,
    jaw_model: JawModel,
    tmj: Vec3,
    to_mesh: Mat3,
    inv_scale: f32,
}

impl DesktopSpheroids {
    /// Builds it from the decoded pack (mesh, frame, landmarks) and the bake's spheroid sizes.
    /// Memory: 4 × 12 bytes + 1 per vertex. Cost: O(vertices).
    pub fn new(pack: &HeadPack, regions: &RegionReport) -> DesktopSpheroids {
        let f = &pack.frame;
        let to_head = Mat3::from_cols_array_2d(&f.rotation).transpose();
        let rest_mesh: Vec<Vec3> = pack.mesh.positions.iter().map(|p| Vec3::from(*p)).collect();
        let rest_head = pack
            .mesh
            .positions
            .iter()
            .map(|p| Vec3::from(f.to_head(*p)))
            .collect();
        let normal_mesh: Vec<Vec3> = pack.mesh.normals.iter().map(|n| Vec3::from(*n)).collect();
        let normal_head = normal_mesh.iter().map(|n| to_head * *n).collect();
        let mut kind = vec![Kind::Still; rest_mesh.len()];
        for s in &pack.mesh.submeshes {
            let k = match s.role {
                Role::Skin => Kind::Skin,
                Role::LowerTeeth | Role::Tongue => Kind::Jaw,
                _ => Kind::Still,
            };
            let a = s.first_vertex as usize;
            let b = (a + s.vertex_count as usize).min(kind.len());
            for slot in kind.get_mut(a..b).into_iter().flatten() {
                *slot = k;
            }
        }
        // The bake sizes `a` as 1.1 half-widths (regions.rs), which gives the half-width back.
        let spheroids = Spheroids {
            a: regions.lateral_mm,
            b_front: regions.forward_front_mm,
            b_back: regions.forward_back_mm,
            c_up: regions.upper_vertical_mm,
            c_down: regions.lower_vertical_mm,
            kappa: regions.kappa_per_mm,
            half_width: regions.lateral_mm[0] / 1.1,
        };
        let r = &pack.rig;
        let jaw_model = JawModel::new(
            Vec3::from(r.tmj),
            Vec3::from(r.p2),
            Vec3::from(r.p4),
            Vec3::ZERO,
            &spheroids,
        );
        DesktopSpheroids {
            rest_mesh,
            rest_head,
            normal_mesh,
            normal_head,
            kind,
            spheroids,
            jaw_model,
            tmj: Vec3::from(r.tmj),
            to_mesh: to_head.transpose(),
            inv_scale: 1.0 / f.mm_per_unit,
        }
    }

    /// Number of mesh vertices.
    pub fn len(&self) -> usize {
        self.rest_mesh.len()
    }

    /// True for an empty mesh.
    pub fn is_empty(&self) -> bool {
        self.rest_mesh.is_empty()
    }

    /// Number of vertices the spheroid evaluation moves at some pose (non-zero factor or jaw
    /// weight), for comparison with the pack's rig. Cost: one evaluation of every vertex.
    pub fn affected(&self) -> usize {
        (0..self.len())
            .filter(|&i| {
                let (fu, fl, _, _, w) = self.factors(i);
                fu > 0.0 || fl > 0.0 || w > 0.0
            })
            .count()
    }

    /// The rig values of vertex `i`: upper, lower, corner, side, jaw.
    #[inline]
    fn factors(&self, i: usize) -> (f32, f32, f32, f32, f32) {
        let x = self.rest_head[i];
        let s = &self.spheroids;
        let (corner, side) = (s.corner(x.x), s.side(x.x));
        match self.kind[i] {
            Kind::Skin => {
                let f = s.factor(x);
                let lip = if f > 0.0 {
                    if x.z >= 0.0 { Lip::Upper } else { Lip::Lower }
                } else {
                    Lip::None
                };
                let (fu, fl) = match lip {
                    Lip::Upper => (f, 0.0),
                    Lip::Lower => (0.0, f),
                    Lip::None => (0.0, 0.0),
                };
                (fu, fl, corner, side, self.jaw_model.skin(x, lip))
            }
            Kind::Jaw => (0.0, 0.0, corner, side, 1.0),
            Kind::Still => (0.0, 0.0, corner, side, 0.0),
        }
    }

    /// One frame: evaluates every vertex's factors and writes every vertex's position and
    /// normal (mesh frame) for `pose`. Cost: O(vertices) with a spheroid test, a jaw-band
    /// `atan2` and the deformation per vertex; no allocation. Buffers shorter than the mesh
    /// are filled as far as they go.
    pub fn frame(&self, pose: &Pose, positions: &mut [[f32; 3]], normals: &mut [[f32; 3]]) {
        let jaw = JawTransform::new(pose, self.tmj);
        let up = Vec3::from(pose.upper);
        let lo = Vec3::from(pose.lower);
        let out = positions.iter_mut().zip(normals.iter_mut());
        for (i, (p, n)) in out.enumerate().take(self.len()) {
            let (fu, fl, c, s, w) = self.factors(i);
            let k = Vec3::new(s * pose.corner[0], pose.corner[1], pose.corner[2]);
            let x = self.rest_head[i];
            let d = fu * (up + c * (k - up)) + fl * (lo + c * (k - lo));
            let dh = d + w * jaw.displacement(x + d);
            *p = (self.rest_mesh[i] + self.to_mesh * dh * self.inv_scale).to_array();
            let nh = self.normal_head[i];
            let nm = self.normal_mesh[i] + self.to_mesh * (w * (jaw.rotate(nh) - nh));
            let len = nm.length();
            *n = if len > 1e-12 {
                (nm / len).to_array()
            } else {
                self.normal_mesh[i].to_array()
            };
        }
    }
}
