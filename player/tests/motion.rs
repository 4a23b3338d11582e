//! Jaw and lips (eqs. 1-8), trajectories (the damped model and eq. 9), closure and aperture,
//! deformation; and the motion on real heads (the reference head, MakeHuman and the MediaPipe
//! face) for real speech (the espeak-ng pt-BR corpus and the sample utterances): the speed of
//! the lips, the closures, the open vowels and the speech envelope.

mod common;

use common::{Rng, aperture_of, head, player};
use visema_player::pose::{JawGeometry, JawTransform};
use visema_player::{Fiducials, Interp, Player, Pose, Stream, StreamOptions, damped};

fn with(interp: Interp) -> StreamOptions {
    StreamOptions {
        interp,
        ..Default::default()
    }
}

/// How far below the clamp's floor a measured aperture may read: the synthetic mesh stores
/// f32 metres about 1.6 m from its origin, whose spacing there is 1.2e-4 mm.
const MESH_EPS_MM: f32 = 3.0e-4;

/// A known jaw pose (rotation dθ about C, translation τ along the radius, the paper's
/// convention) and known lip offsets give trajectories of P1..P4; eqs. 1-8 recover them.
#[test]
fn round_trip_recovers_jaw_pose_and_lip_offsets() {
    let pack = head(3.0, 50.0);
    let g = JawGeometry::new(&pack.rig).unwrap();
    let rest = g.rest.to_array().map(glam::Vec3::from_array);
    for k in 0..=50 {
        let s = k as f32 / 50.0;
        // A smooth "trajectory" of known poses: opening up to 12 degrees, τ up to 2 mm.
        let jaw_deg = 12.0 * (std::f32::consts::PI * s).sin();
        let tau = 2.0 * s - 0.5;
        let lower = [0.4 * s, 3.0 * s - 1.0, 1.5 - 2.0 * s];
        let upper = [0.1, 2.0 * s, -0.5 * s];
        let corner = [-3.0 * s, 2.0 * s, 0.3];
        let dtheta = -jaw_deg.to_radians();
        let th4 = g.theta4 + dtheta;
        let c = g.center;
        // P4(t) = C + (r4 + τ) u(θ4), so T = τ u(θ4).
        let p4 = [
            rest[3].x,
            c.y + (g.r4 + tau) * th4.cos(),
            c.z + (g.r4 + tau) * th4.sin(),
        ];
        let pose_known = Pose {
            jaw_deg,
            jaw_ty_mm: tau * th4.cos(),
            jaw_tz_mm: tau * th4.sin(),
            lower,
            ..Pose::REST
        };
        let jaw = JawTransform::new(&pose_known, c);
        let p3_rest_plus = rest[2] + glam::Vec3::from_array(lower);
        let p3 = p3_rest_plus + jaw.displacement(p3_rest_plus);
        let disp = [
            upper,
            corner,
            (p3 - rest[2]).to_array(),
            [p4[0] - rest[3].x, p4[1] - rest[3].y, p4[2] - rest[3].z],
        ];
        let pose = g.solve(&Fiducials::from_array(disp));
        let close =
            |a: f32, b: f32, what: &str| assert!((a - b).abs() < 2e-4, "s={s} {what}: {a} vs {b}");
        close(pose.jaw_deg, jaw_deg, "jaw_deg");
        close(pose.jaw_ty_mm, tau * th4.cos(), "ty");
        close(pose.jaw_tz_mm, tau * th4.sin(), "tz");
        for i in 0..3 {
            close(pose.lower[i], lower[i], "lower");
            close(pose.upper[i], upper[i], "upper");
            close(pose.corner[i], corner[i], "corner");
        }
        // And the inverse: the pose puts P3 back where the trajectory says.
        let back = g.lower_lip_displacement(&pose);
        for i in 0..3 {
            close(back[i], disp[2][i], "P3");
        }
    }
    // Rest: exactly the identity.
    assert_eq!(g.solve(&Fiducials::ZERO), Pose::REST);
}

fn sentence() -> Vec<(&'static str, f64, f64)> {
    // "o rato roeu a roupa", hand-timed, with a pause, a diphthong and a cluster.
    let labels = [
        "_", "ʊ", "x", "a", "t", "ʊ", "x", "o", "eʊ", "a", "x", "o", "w", "p", "ɐ", "_", "p", "ɾ",
        "a", "t", "ʊ", "_",
    ];
    let mut t = 0.0;
    labels
        .iter()
        .map(|&l| {
            let d = if l == "_" {
                0.3
            } else {
                0.06 + 0.01 * (l.len() as f64)
            };
            let seg = (l, t, t + d);
            t += d;
            seg
        })
        .collect()
}

/// Asserts that no coordinate of `now` differs from the previous sample's by `bound` or more,
/// then keeps `now` as the previous sample.
fn no_jump(prev: &mut Option<[f64; 12]>, now: [f64; 12], bound: f64, what: &str, t: f64) {
    if let Some(p) = prev {
        for k in 0..12 {
            assert!(
                (now[k] - p[k]).abs() < bound,
                "{what} of coordinate {k} jumps at {t} s: {} -> {}",
                p[k],
                now[k]
            );
        }
    }
    *prev = Some(now);
}

/// With eq. 9 every fiducial is C1: at each target (the junctions of the Hermite pieces) both
/// one-sided derivatives vanish, and the curve passes through the target exactly.
#[test]
fn hermite_fiducials_are_c1_across_every_target() {
    let p = player(2.0);
    let mut seqs = vec![sentence()];
    for (_, s) in common::espeak_corpus().into_iter().take(6) {
        seqs.push(
            s.into_iter()
                .map(|(l, a, b)| (&*Box::leak(l.into_boxed_str()), a, b))
                .collect(),
        );
    }
    for seq in seqs {
        let s = p.batch(seq, with(Interp::Hermite)).unwrap();
        let h = 1.0e-5;
        for tg in s.targets() {
            let at = s
                .displacements_at(tg.time_s)
                .unwrap()
                .unwrap_or(Fiducials::ZERO)
                .to_array();
            assert_eq!(
                at,
                tg.disp.to_array(),
                "the curve passes through the target exactly"
            );
            let l = s
                .displacements_at(tg.time_s - h)
                .unwrap()
                .unwrap_or(Fiducials::ZERO)
                .to_array();
            let r = s
                .displacements_at(tg.time_s + h)
                .unwrap()
                .unwrap_or(Fiducials::ZERO)
                .to_array();
            for k in 0..4 {
                for c in 0..3 {
                    let vl = (at[k][c] - l[k][c]) as f64 / h;
                    let vr = (r[k][c] - at[k][c]) as f64 / h;
                    assert!(
                        vl.abs() < 60.0 && vr.abs() < 60.0,
                        "P{} velocity {vl} / {vr} mm/s at target {}",
                        k + 1,
                        tg.time_s
                    );
                }
            }
        }
        // Between targets the velocity is continuous: sample central differences densely and
        // check no jump larger than the Hermite acceleration bound allows.
        let (t0, t1) = s.span_s().unwrap();
        let d = 1.0e-4;
        let mut prev_v: Option<[f64; 12]> = None;
        let mut t = t0;
        while t < t1 {
            let a = s
                .displacements_at(t - d)
                .unwrap()
                .unwrap_or_default()
                .to_array();
            let b = s
                .displacements_at(t + d)
                .unwrap()
                .unwrap_or_default()
                .to_array();
            let mut v = [0.0; 12];
            for k in 0..12 {
                v[k] = (b[k / 3][k % 3] - a[k / 3][k % 3]) as f64 / (2.0 * d);
            }
            // 1 ms steps; |a| <= 6 A / T^2 < 2e6 mm/s^2 for these sequences -> < 2000 mm/s per ms.
            no_jump(&mut prev_v, v, 2000.0, "velocity (mm/s)", t);
            t += 1.0e-3;
        }
    }
}

/// The damped model: where nothing stops the lips its trajectories are C2 (no jump in
/// acceleration, where a second-order model would jump by ω² × the goal's step), the poses'
/// fiducials never jump even where the clamp stops the lips at contact, and once the goal is
/// back at rest the face is at rest exactly.
#[test]
fn damped_trajectories_are_smooth_and_settle_exactly() {
    let p = player(2.0);
    let no_lips: Vec<_> = sentence()
        .into_iter()
        .map(|(l, a, b)| (if l == "p" { "t" } else { l }, a, b))
        .collect();
    let at = |s: &Stream, t: f64| {
        s.displacements_at(t)
            .unwrap()
            .unwrap_or_default()
            .to_array()
    };
    let s = p.batch(no_lips, StreamOptions::default()).unwrap();
    let (t0, t1) = s.span_s().unwrap();
    let d = 2.0e-3;
    let mut prev: Option<[f64; 12]> = None;
    let mut t = t0;
    let mut largest = 0.0f64;
    while t < t1 {
        let (a, b, c) = (at(&s, t - d), at(&s, t), at(&s, t + d));
        let mut acc = [0.0; 12];
        for (k, x) in acc.iter_mut().enumerate() {
            let (i, j) = (k / 3, k % 3);
            *x = (a[i][j] as f64 - 2.0 * b[i][j] as f64 + c[i][j] as f64) / (d * d);
            largest = largest.max(x.abs());
        }
        no_jump(&mut prev, acc, 10_000.0, "acceleration (mm/s²)", t);
        t += 1.0e-3;
    }
    assert!(
        largest > 10_000.0,
        "the check means something: {largest} mm/s²"
    );
    // With bilabials: the fiducials of the poses move at most 0.35 mm per millisecond.
    let s = p.batch(sentence(), StreamOptions::default()).unwrap();
    let (t0, t1) = s.span_s().unwrap();
    let mut last = s.pose_at(t0).unwrap().fiducials.to_array();
    let mut t = t0;
    while t < t1 + 0.1 {
        t += 1.0e-3;
        let f = s.pose_at(t).unwrap().fiducials.to_array();
        for k in 0..4 {
            let step = (0..3)
                .map(|c| (f[k][c] - last[k][c]).powi(2))
                .sum::<f32>()
                .sqrt();
            assert!(step < 0.35, "P{} jumps {step} mm at {t} s", k + 1);
        }
        last = f;
    }
    // Rest, bit for bit, from the end of the span on (and nothing moves before it starts).
    for t in [t1, t1 + 1e-3, t1 + 1.0, 1e9] {
        assert_eq!(s.pose_at(t), Ok(Pose::REST), "at {t} s");
    }
    assert_eq!(s.pose_at(t0 - 1e-3), Ok(Pose::REST));
    assert!(
        t1 - sentence().last().unwrap().2 < 0.5,
        "settles within 0.5 s: {t1}"
    );
}

fn check_closure(gap: f32) {
    let pack = head(gap, 50.0);
    let p = Player::new(&pack, common::pt()).unwrap();
    let (mut pos, mut nrm) = (p.rest_positions().to_vec(), p.rest_normals().to_vec());
    let mut aperture = |s: &Stream, t: f64| {
        p.deform(&s.pose_at(t).unwrap(), &mut pos, &mut nrm)
            .unwrap();
        aperture_of(&pack, &pos)
    };
    // Eq. 9: exactly closed at both instants of the hold and between them.
    let s = p.batch(sentence(), with(Interp::Hermite)).unwrap();
    let mut checked = 0;
    for v in s
        .visemes()
        .filter(|v| v.viseme.starts_with('p') && v.viseme.len() == 2)
    {
        for t in [v.target_s, 0.5 * (v.target_s + v.release_s), v.release_s] {
            let a = aperture(&s, t);
            assert!(
                a.abs() < 1e-4,
                "gap {gap}: aperture {a} mm at the {} closure ({t} s)",
                v.phone
            );
            checked += 1;
        }
    }
    assert_eq!(checked, 6, "two /p/ in the sentence, three instants each");
    // The damped model: the lips meet, still moving (the goal lies beyond contact), and stay
    // closed through the hold.
    let s = p.batch(sentence(), StreamOptions::default()).unwrap();
    let mut closures = 0;
    for v in s
        .visemes()
        .filter(|v| v.viseme.starts_with('p') && v.viseme.len() == 2)
    {
        let mid = 0.5 * (v.target_s + v.release_s);
        let a = aperture(&s, mid);
        assert!(
            a.abs() < MESH_EPS_MM,
            "gap {gap}: aperture {a} mm in the middle of the {} closure ({mid} s)",
            v.phone
        );
        // Back from the middle to the millisecond the lips touched, then how fast they were
        // closing just before.
        let mut t = mid;
        while t > mid - 0.2 && aperture(&s, t - 1.0e-3) <= MESH_EPS_MM {
            t -= 1.0e-3;
        }
        // (A closure from lips that were already nearly together is not a closing movement.)
        if t > mid - 0.2 && aperture(&s, t - 0.03) > 1.0 {
            let speed = (aperture(&s, t - 0.005) - aperture(&s, t)) / 0.005;
            assert!(
                speed > 50.0,
                "gap {gap}: the lips touch at {t} s closing at only {speed} mm/s"
            );
            closures += 1;
        }
    }
    assert!(closures >= 1, "gap {gap}: no closure from open lips");
    assert!(p.pose_for_viseme("p2").is_ok());
    assert!(p.aperture_mm(&p.pose_for_viseme("p1").unwrap()).abs() < 1e-4);
}

#[test]
fn bilabial_closure_is_exact_on_a_mesh_with_a_rest_gap() {
    check_closure(6.0);
}

#[test]
fn bilabial_closure_is_exact_on_a_mesh_with_touching_lips() {
    check_closure(0.0);
}

/// The lips never interpenetrate: random phone sequences (all phones of the table, pauses,
/// diphthongs, unknown labels), random durations, on three meshes.
#[test]
fn aperture_never_negative_over_random_sequences() {
    let mut rng = Rng(0x5eed_1234_abcd);
    let table = common::pt();
    let mut labels: Vec<String> = table
        .classes
        .iter()
        .flat_map(|c| c.phones.clone())
        .collect();
    labels.extend(["_", "eɪ", "ɐ̃ʊ̃", "aʊ", "zz?"].map(String::from));
    let mut frames = 0usize;
    let mut min_a = f32::INFINITY;
    for (gap, width) in [(0.0, 50.0), (5.0, 44.0), (1.0, 62.0)] {
        let pack = head(gap, width);
        let p = Player::new(&pack, table.clone()).unwrap();
        let (mut pos, mut nrm) = (p.rest_positions().to_vec(), p.rest_normals().to_vec());
        for _ in 0..60 {
            let mut t = rng.unit() * 0.5;
            let mut seq = Vec::new();
            for _ in 0..(5 + rng.below(25)) {
                let d = 0.015 + rng.unit() * 0.25;
                seq.push((labels[rng.below(labels.len())].clone(), t, t + d));
                t += d;
            }
            for interp in Interp::ALL {
                let s = p.batch(seq.clone(), with(interp)).unwrap();
                let mut x = -0.2;
                while x < t + 0.3 {
                    let pose = s.pose_at(x).unwrap();
                    p.deform(&pose, &mut pos, &mut nrm).unwrap();
                    let a = aperture_of(&pack, &pos);
                    min_a = min_a.min(a);
                    assert!(
                        a >= -MESH_EPS_MM,
                        "gap {gap}, {interp:?}: aperture {a} mm at {x} s"
                    );
                    frames += 1;
                    x += 0.004;
                }
            }
        }
    }
    assert!(frames > 40_000, "{frames} frames");
    assert!(
        min_a < 0.01,
        "the clamp was exercised (closures reach 0): min {min_a}"
    );
}

/// Facts of paper-notes §8 hold for the built-in table's visemes on a head.
#[test]
fn visemes_respect_the_phonetic_facts() {
    let p = player(2.0);
    let pose = |n: &str| p.pose_for_viseme(n).unwrap();
    let max_jaw = p
        .table()
        .visemes
        .iter()
        .map(|v| pose(&v.name).jaw_deg)
        .fold(f32::MIN, f32::max);
    assert_eq!(pose("a").jaw_deg, max_jaw, "/a/ opens the jaw most");
    assert!(pose("a").jaw_deg > 4.0);
    for n in ["u", "p2", "f2", "ʃ2"] {
        assert!(
            pose(n).fiducials.upper_lip[1] > 2.0,
            "{n} protrudes the upper lip"
        );
        assert!(pose(n).corner[0] < -2.5, "{n} narrows the mouth");
    }
    assert!(pose("i1").corner[0] > 2.0, "/i/ spreads the corners");
    let f1 = pose("f1");
    assert!(
        f1.lower[2] > 1.0 && f1.lower[1] < -2.0,
        "labiodental: lower lip up and back"
    );
    for n in ["p1", "p2"] {
        assert!(p.aperture_mm(&pose(n)).abs() < 1e-4, "{n} closes the lips");
    }
    assert!(p.aperture_mm(&pose("a")) > 10.0, "/a/ opens the lips");
    assert!(p.pose_for_viseme("nope").is_err());
    assert_eq!(pose("rest"), Pose::REST);
}

/// Targets scale with the head's mouth width.
#[test]
fn targets_scale_with_mouth_width() {
    let a = Player::new(&head(0.0, 50.0), common::pt()).unwrap();
    let b = Player::new(&head(0.0, 40.0), common::pt()).unwrap();
    assert_eq!(b.target_scale(), 0.8);
    let (ua, ub) = (
        a.pose_for_viseme("u").unwrap(),
        b.pose_for_viseme("u").unwrap(),
    );
    for k in 0..3 {
        assert!((ub.upper[k] - 0.8 * ua.upper[k]).abs() < 1e-5);
        assert!((ub.corner[k] - 0.8 * ua.corner[k]).abs() < 1e-5);
    }
}

#[test]
fn deform_writes_rig_vertices_from_rest_and_nothing_else() {
    let pack = head(2.0, 50.0);
    let p = Player::new(&pack, common::pt()).unwrap();
    let n = pack.mesh.positions.len();
    let nose = n - 1;
    let (mut pos, mut nrm) = (p.rest_positions().to_vec(), p.rest_normals().to_vec());
    pos[nose] = [9.0; 3];
    nrm[nose] = [9.0; 3];
    // Rest: bit-identical rest buffers for every rig vertex.
    p.deform(&Pose::REST, &mut pos, &mut nrm).unwrap();
    for i in 0..nose {
        assert_eq!(pos[i], pack.mesh.positions[i]);
        assert_eq!(nrm[i], pack.mesh.normals[i]);
    }
    assert_eq!(pos[nose], [9.0; 3], "a non-rig vertex is never touched");
    let pose = p.pose_for_viseme("a").unwrap();
    p.deform(&pose, &mut pos, &mut nrm).unwrap();
    let once = (pos.clone(), nrm.clone());
    p.deform(&pose, &mut pos, &mut nrm).unwrap();
    assert_eq!((pos.clone(), nrm.clone()), once, "no accumulation");
    assert_eq!(pos[nose], [9.0; 3]);
    // The chin moved down (head frame) and its normal stayed unit length.
    let chin = pack
        .rig
        .vertices
        .iter()
        .find(|v| v.jaw == 1.0 && v.upper == 0.0 && v.lower == 0.0)
        .unwrap()
        .index;
    let moved = pack.frame.to_head(pos[chin as usize])[2]
        - pack.frame.to_head(pack.mesh.positions[chin as usize])[2];
    assert!(moved < -5.0, "the chin goes down for /a/: {moved} mm");
    for v in &nrm[..nose] {
        let l = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
        assert!((l - 1.0).abs() < 1e-5);
    }
    // Wrong buffer sizes are an error, not a panic.
    assert!(p.deform(&pose, &mut pos[..3], &mut nrm).is_err());
}

/// A pack that cannot drive the player is a typed error, never a panic.
#[test]
fn bad_rigs_are_errors() {
    use visema_player::PlayerError;
    type Mutation = Box<dyn Fn(&mut visema_formats::pack::HeadPack)>;
    let cases: Vec<(&str, Mutation)> = vec![
        (
            "index out of mesh",
            Box::new(|p| p.rig.vertices[3].index = 10_000),
        ),
        ("unsorted", Box::new(|p| p.rig.vertices.swap(1, 2))),
        (
            "NaN factor",
            Box::new(|p| p.rig.vertices[0].upper = f32::NAN),
        ),
        ("factor > 1", Box::new(|p| p.rig.vertices[0].jaw = 1.5)),
        ("side", Box::new(|p| p.rig.vertices[0].side = -3.0)),
        ("zero width", Box::new(|p| p.rig.mouth_width_mm = 0.0)),
        ("NaN tmj", Box::new(|p| p.rig.tmj[1] = f32::NAN)),
        ("tmj on chin", Box::new(|p| p.rig.tmj = p.rig.p4)),
        (
            "lip pair out of mesh",
            Box::new(|p| p.rig.lip_pair[1] = 99_999),
        ),
        (
            "lip pair not rigged",
            Box::new(|p| p.rig.lip_pair = [p.rig.corners[0] + 2, p.rig.corners[0] + 3]),
        ),
        ("lip pair swapped", Box::new(|p| p.rig.lip_pair.reverse())),
        (
            "corner out of mesh",
            Box::new(|p| p.rig.corners[0] = 99_999),
        ),
        (
            "normals missing",
            Box::new(|p| p.mesh.normals.pop().map(drop).unwrap_or(())),
        ),
        ("bad scale", Box::new(|p| p.frame.mm_per_unit = -1.0)),
        ("not a rotation", Box::new(|p| p.frame.rotation[0][0] = 2.0)),
    ];
    for (what, mutate) in cases {
        let mut pack = head(1.0, 50.0);
        mutate(&mut pack);
        match Player::new(&pack, common::pt()) {
            Err(PlayerError::Rig(_) | PlayerError::RigVertex { .. }) => {}
            other => panic!("{what}: {other:?}"),
        }
    }
}

/// A pack may carry its language table; `from_pack` uses it (else the built-in pt-BR).
#[test]
fn the_pack_can_carry_its_language() {
    let mut pack = head(1.0, 50.0);
    assert_eq!(Player::from_pack(&pack).unwrap().table().name, "pt-BR");
    pack.language = Some(common::en().to_bytes());
    assert_eq!(Player::from_pack(&pack).unwrap().table().name, "en-US");
    pack.language = Some(vec![1, 2, 3]);
    assert!(matches!(
        Player::from_pack(&pack),
        Err(visema_player::PlayerError::Language(_))
    ));
    assert!(visema_player::builtin_table("xx-XX").is_err());
    use visema_player::Builtin;
    assert_eq!(
        visema_player::LanguageTable::builtin("en-US").unwrap().name,
        "en-US"
    );
}

/// Labiodentals: the lower lip reaches the upper incisors on any mesh: the aperture at the /f/
/// targets is the table's `aperture_mm` (scaled), whatever the rest gap, exactly with eq. 9;
/// the damped model, which aims a little past the incisors' edge, comes within 0.5 mm of it
/// during the frication and never past its goal.
#[test]
fn labiodental_contact_is_reached_whatever_the_rest_gap() {
    for (gap, width) in [(0.0, 50.0), (6.0, 50.0), (3.0, 40.0)] {
        let pack = head(gap, width);
        let p = Player::new(&pack, common::pt()).unwrap();
        let want = 2.0 * p.target_scale();
        let phones = [("a", 0.0, 0.15), ("f", 0.15, 0.25), ("ɐ", 0.25, 0.4)];
        let (mut pos, mut nrm) = (p.rest_positions().to_vec(), p.rest_normals().to_vec());
        for interp in Interp::ALL {
            let s = p.batch(phones, with(interp)).unwrap();
            let f = s.visemes().find(|v| v.phone == "f").unwrap();
            assert_eq!(f.viseme, "f1");
            let mut closest = f32::INFINITY;
            let mut t = f.start_s;
            while t <= f.end_s {
                p.deform(&s.pose_at(t).unwrap(), &mut pos, &mut nrm)
                    .unwrap();
                let a = aperture_of(&pack, &pos);
                // The damped model presses the lip against the teeth: its goal lies
                // LABIODENTAL_DEPTH_MM (scaled) past the contact.
                let past = match interp {
                    Interp::Hermite => 0.0,
                    Interp::Damped => damped::LABIODENTAL_DEPTH_MM * p.target_scale(),
                };
                assert!(
                    a > want - past - 0.05,
                    "gap {gap}, {interp:?}: the lower lip went past its goal: {a}"
                );
                closest = closest.min(a);
                t += 1.0e-3;
            }
            match interp {
                Interp::Hermite => {
                    for t in [f.target_s, f.release_s] {
                        p.deform(&s.pose_at(t).unwrap(), &mut pos, &mut nrm)
                            .unwrap();
                        let a = aperture_of(&pack, &pos);
                        assert!(
                            (a - want).abs() < 1e-4,
                            "gap {gap}: aperture {a} mm, want {want}"
                        );
                    }
                }
                Interp::Damped => assert!(
                    closest - want < 0.5,
                    "gap {gap}: the lower lip came only within {} mm of the incisors",
                    closest - want
                ),
            }
        }
    }
}

// ---- Real heads, real speech ---------------------------------------------------------------
//
// The reference head (assets/head), the MakeHuman demo head (assets/heads/makehuman) and the
// MediaPipe canonical face (testdata/meshes), baked with the default options, play the 14 espeak-ng pt-BR utterances (testdata/phones, espeak-ng's
// default rate) and the sample utterances (assets/utterances) at 100 frames per second. Every
// measure is taken on the deformed mesh or on the poses the player returns, with the one
// aperture definition (`visema_player::aperture`).

use std::path::Path;
use std::sync::OnceLock;

use visema_formats::pack::HeadPack;
use visema_player::aperture::{self, MouthLine};

const FPS: f64 = 100.0;

/// One utterance: its name, canonical phones and speech.
struct Utterance {
    name: String,
    phones: Vec<(&'static str, f64, f64)>,
    /// Mono samples and their rate (Hz).
    samples: Vec<f32>,
    rate: u32,
}

fn utterances() -> &'static [Utterance] {
    static U: OnceLock<Vec<Utterance>> = OnceLock::new();
    U.get_or_init(|| {
        let mut files = visema_testkit::testdata_files("phones/espeak-ptbr", "TextGrid");
        files.extend(visema_testkit::asset_files("utterances", "TextGrid"));
        files.sort();
        assert_eq!(files.len(), 18, "14 espeak-ng utterances and 4 samples");
        files
            .iter()
            .map(|p| {
                let name = p.file_stem().unwrap().to_string_lossy().into_owned();
                let opts = visema_formats::transcript::ReadOptions::new(name.clone());
                let t = visema_formats::transcript::read_file(p, &opts)
                    .unwrap_or_else(|e| panic!("{e}"));
                let seq = visema_formats::phone::map_transcript(&t, None)
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                let (samples, rate) = read_wav(&p.with_extension("wav"));
                Utterance {
                    name,
                    phones: seq
                        .phones
                        .iter()
                        .map(|x| (x.phone, x.start, x.end))
                        .collect(),
                    samples,
                    rate,
                }
            })
            .collect()
    })
}

/// A 16-bit PCM WAVE file as mono samples in [-1, 1] and its sample rate.
fn read_wav(path: &Path) -> (Vec<f32>, u32) {
    let b = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    assert!(
        &b[..4] == b"RIFF" && &b[8..12] == b"WAVE",
        "{}",
        path.display()
    );
    let (mut channels, mut rate, mut data) = (0usize, 0u32, None);
    let mut at = 12;
    while at + 8 <= b.len() {
        let id = &b[at..at + 4];
        let len = u32::from_le_bytes(b[at + 4..at + 8].try_into().unwrap()) as usize;
        let body = &b[at + 8..(at + 8 + len).min(b.len())];
        if id == b"fmt " {
            assert_eq!(u16::from_le_bytes([body[0], body[1]]), 1, "PCM");
            assert_eq!(u16::from_le_bytes([body[14], body[15]]), 16, "16-bit");
            channels = u16::from_le_bytes([body[2], body[3]]) as usize;
            rate = u32::from_le_bytes(body[4..8].try_into().unwrap());
        } else if id == b"data" {
            data = Some(body);
        }
        at += 8 + len + (len & 1);
    }
    let data = data.expect("a data chunk");
    let frames = data.chunks_exact(2 * channels);
    let samples = frames
        .map(|f| {
            f.chunks_exact(2)
                .map(|s| i16::from_le_bytes([s[0], s[1]]) as f32 / 32768.0)
                .sum::<f32>()
                / channels as f32
        })
        .collect();
    (samples, rate)
}

/// The speech envelope at each frame time: the RMS, over 30 ms centred on the frame, of the
/// 1-3 kHz band (the F2-F3 region, whose envelope tracks the mouth's opening most closely:
/// Grant & Seitz 2000, JASA 108(3); Chandrasekaran et al. 2009, PLoS Comput Biol 5(7)), after
/// a second-order high-pass at 1 kHz and low-pass at 3 kHz (RBJ biquads).
fn envelope(u: &Utterance, frames: usize) -> Vec<f64> {
    let biquad = |x: &[f64], high: bool, f0: f64| -> Vec<f64> {
        let w0 = 2.0 * std::f64::consts::PI * f0 / u.rate as f64;
        let (cw, alpha) = (w0.cos(), w0.sin() / (2.0 * std::f64::consts::FRAC_1_SQRT_2));
        let b = if high {
            [(1.0 + cw) / 2.0, -(1.0 + cw), (1.0 + cw) / 2.0]
        } else {
            [(1.0 - cw) / 2.0, 1.0 - cw, (1.0 - cw) / 2.0]
        };
        let a0 = 1.0 + alpha;
        let (a1, a2) = (-2.0 * cw / a0, (1.0 - alpha) / a0);
        let (mut x1, mut x2, mut y1, mut y2) = (0.0, 0.0, 0.0, 0.0);
        x.iter()
            .map(|&v| {
                let y = (b[0] * v + b[1] * x1 + b[2] * x2) / a0 - a1 * y1 - a2 * y2;
                (x2, x1, y2, y1) = (x1, v, y1, y);
                y
            })
            .collect()
    };
    let x: Vec<f64> = u.samples.iter().map(|&v| v as f64).collect();
    let band = biquad(&biquad(&x, true, 1000.0), false, 3000.0);
    let half = (0.015 * u.rate as f64) as usize;
    (0..frames)
        .map(|k| {
            let c = (k as f64 / FPS * u.rate as f64) as usize;
            let (a, b) = (c.saturating_sub(half), (c + half).min(band.len()));
            if b <= a {
                return 0.0;
            }
            (band[a..b].iter().map(|v| v * v).sum::<f64>() / (b - a) as f64).sqrt()
        })
        .collect()
}

fn pearson(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len().min(b.len()) as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut ab, mut aa, mut bb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        ab += (x - ma) * (y - mb);
        aa += (x - ma) * (x - ma);
        bb += (y - mb) * (y - mb);
    }
    ab / (aa * bb).sqrt()
}

/// One frame of a played utterance.
struct Frame {
    /// The pose's fiducials (P1..P4 displacements from rest, mm, head frame).
    fiducials: [[f32; 3]; 4],
    /// Head-frame positions (mm) of the deformed vertices nearest to rest P1..P4.
    points: [[f32; 3]; 4],
    /// The aperture (lip pair) and its smallest value along the mouth line, mm.
    aperture: f32,
    line_min: f32,
}

/// A unit of the time line: phone label, span (s), whether its viseme is a bilabial closure,
/// and its contact aperture (labiodentals, mm, scaled).
struct Unit {
    phone: &'static str,
    start: f64,
    end: f64,
    closure: bool,
    contact: Option<f32>,
}

struct Played {
    head: &'static str,
    utterance: usize,
    interp: Interp,
    frames: Vec<Frame>,
    units: Vec<Unit>,
    /// The aperture of the static [a], mm.
    static_a: f32,
    /// How far the lips press past contact along the mouth line in the static bilabial pose
    /// (`p1`, its lip pair exactly closed), mm (0 when nowhere).
    closure_press: f32,
}

/// Every utterance on every head with both models, played once per test binary.
fn played() -> &'static [Played] {
    static P: OnceLock<Vec<Played>> = OnceLock::new();
    P.get_or_init(|| {
        let heads = [
            ("reference", visema_testkit::asset("head/reference.glb")),
            (
                "makehuman",
                visema_testkit::asset("heads/makehuman/head.obj"),
            ),
            (
                "mediapipe",
                visema_testkit::testdata(
                    "meshes/mediapipe-canonical-face/canonical_face_model.obj",
                ),
            ),
        ];
        let mut out = Vec::new();
        for (head, path) in heads {
            let baked = visema_bake::bake_file(&path, &Default::default())
                .unwrap_or_else(|e| panic!("baking {}: {e}", path.display()));
            let pack: HeadPack = visema_formats::pack::read(&baked.bytes).unwrap();
            let player = Player::from_pack(&pack).unwrap();
            let line = MouthLine::from_pack(&pack);
            let nearest = |q: [f32; 3]| {
                (0..pack.mesh.positions.len())
                    .min_by(|&a, &b| {
                        let d = |i: usize| {
                            let h = pack.frame.to_head(pack.mesh.positions[i]);
                            (0..3).map(|c| (h[c] - q[c]).powi(2)).sum::<f32>()
                        };
                        d(a).total_cmp(&d(b))
                    })
                    .unwrap()
            };
            let r = &pack.rig;
            let gauges = [nearest(r.p1), nearest(r.p2), nearest(r.p3), nearest(r.p4)];
            let static_a = player.aperture_mm(&player.pose_for_viseme("a").unwrap());
            let closure_press = {
                let (mut pos, mut nrm) = (
                    player.rest_positions().to_vec(),
                    player.rest_normals().to_vec(),
                );
                let p1 = player.pose_for_viseme("p1").unwrap();
                player.deform(&p1, &mut pos, &mut nrm).unwrap();
                (-line.min_opening_mm(&pack.frame, &pos)).max(0.0)
            };
            for (ui, u) in utterances().iter().enumerate() {
                let n = (u.samples.len() as f64 / u.rate as f64 * FPS) as usize + 1;
                for interp in Interp::ALL {
                    let s = player
                        .batch(u.phones.iter().copied(), with(interp))
                        .unwrap_or_else(|e| panic!("{}: {e}", u.name));
                    let (mut pos, mut nrm) = (
                        player.rest_positions().to_vec(),
                        player.rest_normals().to_vec(),
                    );
                    let frames = (0..n)
                        .map(|k| {
                            let pose = s.pose_at(k as f64 / FPS).unwrap();
                            player.deform(&pose, &mut pos, &mut nrm).unwrap();
                            Frame {
                                fiducials: pose.fiducials.to_array(),
                                points: gauges.map(|i| pack.frame.to_head(pos[i])),
                                aperture: aperture::aperture_mm(&pack, &pos),
                                line_min: line.min_opening_mm(&pack.frame, &pos),
                            }
                        })
                        .collect();
                    let table = player.table();
                    let units = s
                        .visemes()
                        .map(|v| {
                            let vis = table
                                .viseme_index(v.viseme)
                                .map(|i| &table.visemes[usize::from(i.0)]);
                            Unit {
                                phone: u.phones[v.phone_index.unwrap_or(0)].0,
                                start: v.start_s,
                                end: v.end_s,
                                closure: vis.is_some_and(|x| x.closure),
                                contact: vis
                                    .and_then(|x| x.aperture_mm)
                                    .map(|a| a * player.target_scale()),
                            }
                        })
                        .collect();
                    out.push(Played {
                        head,
                        utterance: ui,
                        interp,
                        frames,
                        units,
                        static_a,
                        closure_press,
                    });
                }
            }
        }
        out
    })
}

impl Played {
    fn name(&self) -> String {
        format!(
            "{} / {} / {}",
            self.head,
            utterances()[self.utterance].name,
            self.interp.name()
        )
    }

    /// The frames whose time lies in `[start, end)`.
    fn during(&self, start: f64, end: f64) -> impl Iterator<Item = &Frame> {
        self.frames
            .iter()
            .enumerate()
            .filter(move |(k, _)| {
                let t = *k as f64 / FPS;
                t >= start && t < end
            })
            .map(|(_, f)| f)
    }
}

fn dist(a: [f32; 3], b: [f32; 3]) -> f32 {
    (0..3).map(|c| (a[c] - b[c]).powi(2)).sum::<f32>().sqrt()
}

/// The largest movement of any fiducial (and of the mesh vertex at each fiducial) between two
/// frames 10 ms apart, mm.
fn fastest(p: &Played) -> (f32, f32) {
    let (mut fid, mut mesh) = (0.0f32, 0.0f32);
    for w in p.frames.windows(2) {
        for k in 0..4 {
            fid = fid.max(dist(w[0].fiducials[k], w[1].fiducials[k]));
            mesh = mesh.max(dist(w[0].points[k], w[1].points[k]));
        }
    }
    (fid, mesh)
}

/// At 100 fps no fiducial, and no mesh vertex at a fiducial, moves more than 3 mm in 10 ms
/// (300 mm/s) with the damped model; eq. 9, which reaches every target however short the
/// phone, does (that is why the damped model is the default).
#[test]
fn lips_move_no_faster_than_real_lips() {
    let mut hermite_max = 0.0f32;
    for p in played() {
        let (fid, mesh) = fastest(p);
        match p.interp {
            Interp::Damped => {
                eprintln!(
                    "{}: fastest fiducial {fid:.2} mm / 10 ms, mesh {mesh:.2}",
                    p.name()
                );
                assert!(
                    fid <= 3.0,
                    "{}: a fiducial moved {fid} mm in 10 ms",
                    p.name()
                );
                assert!(
                    mesh <= 3.0,
                    "{}: a fiducial's vertex moved {mesh} mm in 10 ms",
                    p.name()
                );
            }
            Interp::Hermite => hermite_max = hermite_max.max(fid),
        }
    }
    eprintln!("eq. 9: fastest fiducial {hermite_max:.2} mm / 10 ms");
    assert!(
        hermite_max > 3.0,
        "the bar is not one eq. 9 clears: {hermite_max}"
    );
}

/// Every p b m reaches an aperture of 0.5 mm or less within its phone, with both models.
#[test]
fn every_bilabial_closes_the_lips() {
    let mut count = 0;
    for p in played() {
        for u in p.units.iter().filter(|u| u.closure) {
            let min = p
                .during(u.start, u.end)
                .map(|f| f.aperture)
                .fold(f32::INFINITY, f32::min);
            assert!(
                min <= 0.5,
                "{}: the {} at {:.3}-{:.3} s comes only to {min} mm",
                p.name(),
                u.phone,
                u.start,
                u.end
            );
            count += 1;
        }
    }
    assert!(count > 100, "{count} bilabials");
}

/// [a] opens the mouth at least 1.3 times as much as [i] and [e] (mean of the largest aperture
/// in each such phone, per utterance that has both), and a stressed [a] of normal length (100
/// ms or more) reaches at least 80 % of the opening of the [a] target.
#[test]
fn open_vowels_open_the_mouth_most() {
    let mut utterances_checked = 0;
    for p in played() {
        let peak = |u: &Unit| {
            p.during(u.start, u.end)
                .map(|f| f.aperture)
                .fold(f32::NEG_INFINITY, f32::max)
        };
        let mean = |v: &[f32]| v.iter().sum::<f32>() / v.len() as f32;
        let a: Vec<f32> = p
            .units
            .iter()
            .filter(|u| u.phone == "a")
            .map(peak)
            .collect();
        let ie: Vec<f32> = p
            .units
            .iter()
            .filter(|u| u.phone == "i" || u.phone == "e")
            .map(peak)
            .collect();
        if !a.is_empty() && !ie.is_empty() {
            let ratio = mean(&a) / mean(&ie);
            eprintln!("{}: [a] / [i e] = {ratio:.2}", p.name());
            assert!(
                ratio >= 1.3,
                "{}: [a] opens only {ratio} times [i e]",
                p.name()
            );
            utterances_checked += 1;
        }
        for u in p
            .units
            .iter()
            .filter(|u| u.phone == "a" && u.end - u.start >= 0.1)
        {
            let reached = peak(u) / p.static_a;
            assert!(
                reached >= 0.8,
                "{}: the [a] at {:.3} s opens to {:.0} % of its target",
                p.name(),
                u.start,
                100.0 * reached
            );
        }
    }
    assert!(utterances_checked >= 40, "{utterances_checked}");
}

/// Every labiodental brings the lower lip to the upper incisors: at some frame of the phone
/// the aperture is within 1 mm of its contact aperture.
#[test]
fn labiodentals_reach_the_incisors() {
    let mut misses = Vec::new();
    let mut count = 0;
    for p in played() {
        for u in &p.units {
            let Some(contact) = u.contact else { continue };
            let closest = p
                .during(u.start, u.end)
                .map(|f| (f.aperture - contact).abs())
                .fold(f32::INFINITY, f32::min);
            if closest > 1.0 {
                misses.push(format!(
                    "{}: the {} at {:.3} s ({:.0} ms) comes within {closest:.2} mm",
                    p.name(),
                    u.phone,
                    u.start,
                    1000.0 * (u.end - u.start)
                ));
            }
            count += 1;
        }
    }
    assert!(count > 40, "{count} labiodentals");
    assert!(misses.is_empty(), "{}", misses.join("\n"));
}

/// The aperture follows the speech: its Pearson correlation with the speech envelope (1-3 kHz,
/// see `envelope`), frame by frame with no lag, is at least 0.3 on every utterance on the
/// reference head and on MakeHuman. On the MediaPipe face the bar is 0.25: its lips rest 5.5 mm apart and its
/// rig keeps them open through consonants, so nasal-rich sentences (ptbr05 "Um bom homem
/// cantou uma canção", whose velar nasal codas have open lips and little F2-band energy) stay
/// below 0.3 even with eq. 9 (0.30), and the damped model, which cannot snap open after a
/// closure, reaches 0.26 there. The same measure rejects the aperture of another utterance,
/// and falls on average by more than 0.2 for an aperture 70 ms late, so the bar is not one
/// any motion clears.
#[test]
fn the_aperture_follows_the_speech_envelope() {
    let bar = |head: &str| if head == "mediapipe" { 0.25 } else { 0.3 };
    let mut failures = Vec::new();
    let mut lowest = f64::INFINITY;
    let (mut sum, mut late_sum) = (0.0, 0.0);
    for p in played() {
        let env = envelope(&utterances()[p.utterance], p.frames.len());
        let ap: Vec<f64> = p.frames.iter().map(|f| f.aperture as f64).collect();
        let r = pearson(&ap, &env);
        eprintln!("{}: r = {r:.2}", p.name());
        lowest = lowest.min(r);
        if r < bar(p.head) {
            failures.push(format!("{}: r = {r:.2}", p.name()));
        }
        // 70 ms late (about half a syllable), the same aperture follows the speech much less.
        let late = 7;
        late_sum += pearson(&ap[..ap.len() - late], &env[late..]);
        sum += r;
    }
    let count = played().len() as f64;
    assert!(
        late_sum / count < sum / count - 0.2,
        "mean r {:.2}, 70 ms late {:.2}",
        sum / count,
        late_sum / count
    );
    assert!(failures.is_empty(), "{}", failures.join("\n"));
    // Another utterance's aperture (the next one, on the same head and model) does not.
    let mut unrelated = 0;
    let n = utterances().len();
    for p in played().iter() {
        let q = played()
            .iter()
            .find(|q| {
                q.head == p.head && q.interp == p.interp && q.utterance == (p.utterance + 1) % n
            })
            .unwrap();
        let env = envelope(&utterances()[p.utterance], p.frames.len());
        let ap: Vec<f64> = q.frames.iter().map(|f| f.aperture as f64).collect();
        if pearson(&ap, &env) < 0.25 {
            unrelated += 1;
        }
    }
    assert!(
        unrelated * 10 >= played().len() * 8,
        "{unrelated} of {} mismatched pairs fall below 0.25",
        played().len()
    );
    assert!(lowest > 0.2, "{lowest}");
}

/// The lips never pass through each other along the mouth line while the lip pair is open (1
/// mm or more), on every head, and the mouth line's smallest opening is never more than the
/// lip pair's (the lip pair is on the line). At a closure, where the lip pair meets, the lips
/// press past contact nowhere deeper than in the static bilabial pose (`p1`) itself, + 0.05
/// mm: the lip around the midline follows P1 and P3 alike, so where it rests nearer closed
/// than at the lip pair it meets first and presses on. MakeHuman's lips rest 0.92 mm apart at
/// the lip pair but 0.34 mm 2 mm to either side (the upper lip's tubercle): its `p1` presses
/// 0.54 mm there, as pressed lips do (the render of [m] shows closed lips). The reference head
/// and the MediaPipe face press nowhere: their bound is 0.05 mm.
#[test]
fn the_lips_never_interpenetrate_along_the_mouth_line() {
    for p in played() {
        let pressed = -0.05 - p.closure_press;
        let deepest = p
            .frames
            .iter()
            .map(|f| f.line_min)
            .fold(f32::INFINITY, f32::min);
        eprintln!(
            "{}: smallest opening along the mouth line {deepest:.2} mm (the static p1 presses {:.2} mm)",
            p.name(),
            p.closure_press
        );
        for (k, f) in p.frames.iter().enumerate() {
            let bound = if f.aperture >= 1.0 { -0.05 } else { pressed };
            assert!(
                f.line_min >= bound,
                "{} at {} s: the mouth line opens {} mm (lip pair {} mm)",
                p.name(),
                k as f64 / FPS,
                f.line_min,
                f.aperture
            );
            assert!(f.line_min <= f.aperture + 1e-6);
        }
    }
}

/// The mouth line's pairs span the mouth, corner to corner, and its smallest opening shows
/// lips that pass through each other anywhere, where the lip pair's aperture does not.
#[test]
fn interpenetration_anywhere_shows_on_the_mouth_line() {
    let pack = head(1.0, 50.0);
    let line = MouthLine::from_pack(&pack);
    let pairs = line.pairs();
    assert!(pairs.contains(&pack.rig.lip_pair));
    assert!(pairs.len() >= 9, "{pairs:?}");
    let x = |i: u32| pack.frame.to_head(pack.mesh.positions[i as usize])[0];
    let (first, last) = (pairs[0], pairs[pairs.len() - 1]);
    assert!(x(first[0]) < -15.0 && x(last[0]) > 15.0, "{pairs:?}");
    for w in pairs.windows(2) {
        assert!(
            x(w[0][0]) + x(w[0][1]) <= x(w[1][0]) + x(w[1][1]),
            "left to right"
        );
    }
    let rest = &pack.mesh.positions;
    let at_rest = line.min_opening_mm(&pack.frame, rest);
    assert!((0.0..=1.0 + 1e-3).contains(&at_rest), "{at_rest}");
    // Push the upper lip 2 mm down through the lower one near the left corner only.
    let mut pos = rest.clone();
    let [u, l] = pairs[1];
    let before = aperture::opening_at(&pack.frame, rest, u, l);
    assert!(before < 1.5 && u != pack.rig.lip_pair[0], "{before}");
    let down = pack.frame.vector_to_mesh([0.0, 0.0, -2.0]);
    for c in 0..3 {
        pos[u as usize][c] += down[c];
    }
    assert!(
        (aperture::aperture_mm(&pack, &pos) - 1.0).abs() < 1e-3,
        "the lip pair did not move"
    );
    let min = line.min_opening_mm(&pack.frame, &pos);
    assert!(
        min < 0.0 && (min - (before - 2.0)).abs() < 1e-3,
        "the mouth line shows {min} mm"
    );
    // Outside the buffer: NaN, not a panic.
    assert!(line.min_opening_mm(&pack.frame, &pos[..3]).is_nan());
}
