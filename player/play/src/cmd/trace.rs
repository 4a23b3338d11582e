//! `visema-play trace PACK PHONES`: one CSV row per frame with the pose, the fiducial
//! displacements and the mouth measured on the deformed mesh: `aperture_mm` is the signed
//! vertical opening at the lip pair and `aperture_min_mm` its smallest value along the mouth
//! line (the player's one definition, `visema_player::aperture`; negative = interpenetration).

use std::fmt::Write;

use visema_formats::lang::REST;
use visema_player::Stream;

use super::{Loaded, fixed};
use crate::error::Result;
use crate::timeline::{self, Buffers, Clock};

/// The CSV header, exactly.
pub const HEADER: &str = "time_s,phone,viseme,jaw_deg,jaw_ty_mm,jaw_tz_mm,p1_x_mm,p1_y_mm,p1_z_mm,p2_x_mm,p2_y_mm,p2_z_mm,p3_x_mm,p3_y_mm,p3_z_mm,p4_x_mm,p4_y_mm,p4_z_mm,aperture_mm,aperture_min_mm,width_mm,protrusion_mm";

/// A CSV cell: quoted when it holds a comma, a quote or a line break.
fn cell(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// The trace of `stream` on `clock` as CSV text (header + one row per frame). Times have 6
/// decimals, angles and millimetres 4. Cost: one deformation per frame.
pub fn csv(l: &Loaded, stream: &Stream, clock: Clock) -> Result<String> {
    let gauges = l.gauges()?;
    let mut buf = Buffers::rest(&l.pack);
    let mut out = String::with_capacity(200 * (clock.count + 1));
    out.push_str(HEADER);
    out.push('\n');
    for k in 0..clock.count {
        let t = clock.time(k);
        let pose = timeline::pose_at(stream, t);
        buf.deform(&l.player, &pose)?;
        let m = gauges.measure(&l.pack, &buf.positions);
        // Outside every phone, and in every pause, the viseme is `rest` (as in `visemes`);
        // a phone the table does not know has none.
        let (phone, viseme) = match stream.segment_at(t) {
            Some(s) if s.phone.is_empty() || s.phone == "_" => ("_", REST),
            Some(s) => (s.phone, s.viseme.unwrap_or("")),
            None => ("_", REST),
        };
        let _ = write!(out, "{},{},{}", fixed(t, 6), cell(phone), cell(viseme));
        let mm = |v: f32| fixed(v as f64, 4);
        let _ = write!(
            out,
            ",{},{},{}",
            mm(pose.jaw_deg),
            mm(pose.jaw_ty_mm),
            mm(pose.jaw_tz_mm)
        );
        for p in &pose.fiducials.to_array() {
            let _ = write!(out, ",{},{},{}", mm(p[0]), mm(p[1]), mm(p[2]));
        }
        let _ = writeln!(
            out,
            ",{},{},{},{}",
            mm(m.aperture_mm),
            mm(m.aperture_min_mm),
            mm(m.width_mm),
            mm(m.protrusion_mm)
        );
    }
    Ok(out)
}
