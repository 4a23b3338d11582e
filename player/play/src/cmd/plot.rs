//! `visema-play plot PACK PHONES -o OUT.png|OUT.svg`: the fiducial trajectories, jaw angle and
//! aperture over time with the phone and viseme labels, like the paper's figures.

use std::path::Path;

use visema_player::Stream;

use super::{Loaded, emit, extension};
use crate::error::{Error, Result};
use crate::output::png;
use crate::plot::{Curve, Interval, Panel, PlotData, raster, svg};
use crate::timeline::{self, Buffers, Clock};

const RED: [u8; 3] = [214, 58, 48];
const BLUE: [u8; 3] = [38, 96, 214];
const GREEN: [u8; 3] = [36, 150, 72];
const GREY: [u8; 3] = [120, 120, 128];
const PURPLE: [u8; 3] = [140, 60, 170];

/// The plot's data for `stream` sampled on `clock`.
pub fn data(l: &Loaded, stream: &Stream, clock: Clock, title: &str) -> Result<PlotData> {
    let gauges = l.gauges()?;
    let mut buf = Buffers::rest(&l.pack);
    let n = clock.count;
    let mut fid: Vec<Vec<Vec<f32>>> = (0..4)
        .map(|_| (0..3).map(|_| Vec::with_capacity(n)).collect())
        .collect();
    let mut jaw = Vec::with_capacity(n);
    let mut aperture = Vec::with_capacity(n);
    let mut aperture_min = Vec::with_capacity(n);
    let mut times = Vec::with_capacity(n);
    for k in 0..n {
        let t = clock.time(k);
        let pose = timeline::pose_at(stream, t);
        buf.deform(&l.player, &pose)?;
        for (p, f) in fid.iter_mut().zip(&pose.fiducials.to_array()) {
            for c in 0..3 {
                p[c].push(f[c]);
            }
        }
        jaw.push(pose.jaw_deg);
        let m = gauges.measure(&l.pack, &buf.positions);
        aperture.push(m.aperture_mm);
        aperture_min.push(m.aperture_min_mm);
        times.push(t);
    }
    let curve = |label: &str, colour, values: &Vec<f32>| Curve {
        label: label.into(),
        colour,
        values: values.clone(),
    };
    let yz = |i: usize| {
        vec![
            curve("y (forward)", RED, &fid[i][1]),
            curve("z (up)", BLUE, &fid[i][2]),
        ]
    };
    let mut p2 = vec![curve("x (lateral)", GREY, &fid[1][0])];
    p2.extend(yz(1));
    let panels = vec![
        Panel {
            title: "P1 upper lip (mm)".into(),
            curves: yz(0),
        },
        Panel {
            title: "P2 mouth corner (mm)".into(),
            curves: p2,
        },
        Panel {
            title: "P3 lower lip (mm)".into(),
            curves: yz(2),
        },
        Panel {
            title: "P4 chin (mm)".into(),
            curves: yz(3),
        },
        Panel {
            title: "jaw opening (deg)".into(),
            curves: vec![curve("angle", GREEN, &jaw)],
        },
        Panel {
            title: "lip aperture (mm)".into(),
            curves: vec![
                curve("at the lip pair", PURPLE, &aperture),
                curve("smallest on the mouth line", GREY, &aperture_min),
            ],
        },
    ];
    let intervals = super::visemes::rows(stream, &l.phones)
        .into_iter()
        .map(|r| Interval {
            start: r.start,
            end: r.end,
            phone: if r.phone == "_" {
                String::new()
            } else {
                r.phone
            },
            viseme: r.viseme,
            target: r.target,
        })
        .collect();
    Ok(PlotData {
        title: title.to_string(),
        times,
        panels,
        intervals,
    })
}

/// Runs the command: writes `out` as SVG or PNG by its extension.
pub fn run(l: &Loaded, stream: &Stream, clock: Clock, out: &Path) -> Result<()> {
    let ext = extension(out);
    if ext != "png" && ext != "svg" {
        return Err(Error::usage(format!(
            "{}: the output must end in .png or .svg",
            out.display()
        )));
    }
    let title = format!(
        "{}: {} phones, {:.2} s, {} trajectories",
        Path::new(&l.phones.path)
            .file_name()
            .map(|f| f.to_string_lossy().into_owned())
            .unwrap_or_default(),
        l.phones
            .seq
            .phones
            .iter()
            .filter(|p| p.phone != "_")
            .count(),
        l.phones.end(),
        stream.interp().name()
    );
    let d = data(l, stream, clock, &title)?;
    let bytes = if ext == "svg" {
        svg::render(&d).into_bytes()
    } else {
        png::encode(&raster::render(&d)).map_err(|e| Error::at(out.display(), e))?
    };
    emit(Some(out), &bytes)
}
