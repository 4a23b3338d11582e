//! The binary driven end to end on a code-built head and a short utterance: exact headers, one
//! row per frame or interval, determinism, outputs that decode, and one-line errors that leave
//! no partial output.

mod common;

use std::path::Path;

use common::*;
use visema_testkit::file_names as entries;

const TRACE_HEADER: &str = "time_s,phone,viseme,jaw_deg,jaw_ty_mm,jaw_tz_mm,p1_x_mm,p1_y_mm,p1_z_mm,p2_x_mm,p2_y_mm,p2_z_mm,p3_x_mm,p3_y_mm,p3_z_mm,p4_x_mm,p4_y_mm,p4_z_mm,aperture_mm,aperture_min_mm,width_mm,protrusion_mm";

#[test]
fn visemes_lists_every_interval_contiguously() {
    let d = scratch("visemes");
    let tg = textgrid(&d);
    let o = run_ok(&d, &["visemes", s(&tg)]);
    let text = stdout(&o);
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("start_s\tend_s\tphone\tviseme\ttarget_s")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split('\t').collect()).collect();
    // 6 phones and the two pauses around them.
    assert_eq!(rows.len(), 8, "{text}");
    let mut prev_end = 0.0;
    for r in &rows {
        assert_eq!(r.len(), 5);
        let (a, b): (f64, f64) = (r[0].parse().unwrap(), r[1].parse().unwrap());
        assert!((a - prev_end).abs() < 1e-9 && b > a, "{r:?}");
        prev_end = b;
        if r[2] == "_" {
            assert_eq!(r[3], "rest");
        }
        if let Ok(t) = r[4].parse::<f64>() {
            assert!(
                t >= a - 1e-9 && t <= b + 1e-9,
                "target outside its interval: {r:?}"
            );
        }
    }
    assert!((prev_end - 1.0).abs() < 1e-9);
    // Bilabials get a p viseme, /a/ the a viseme.
    assert!(
        rows[1][2] == "p" && rows[1][3].starts_with('p') && rows[2][3] == "a",
        "{rows:?}"
    );
    // English through ARPAbet and the en-US table.
    let lab = d.join("hello.lab");
    std::fs::write(&lab, "0 1000000 sil\n1000000 2000000 HH\n2000000 3500000 AH0\n3500000 4500000 L\n4500000 6500000 OW1\n6500000 8000000 sil\n").unwrap();
    let o = run_ok(&d, &["visemes", s(&lab), "--lang", "en-US"]);
    assert!(stdout(&o).lines().count() >= 6, "{}", stdout(&o));
}

#[test]
fn trace_has_the_exact_header_and_one_row_per_frame() {
    let (d, pack, tg) = sphere_and_textgrid("trace");
    for (fps, frames) in [("25", 25), ("30", 30), ("60", 60)] {
        let o = run_ok(&d, &["trace", s(&pack), s(&tg), "--fps", fps]);
        let text = stdout(&o);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines[0], TRACE_HEADER);
        assert_eq!(lines.len() - 1, frames, "fps {fps}");
        let cols = TRACE_HEADER.split(',').count();
        assert!(lines[1..].iter().all(|l| l.split(',').count() == cols));
        // Frame k is at k / fps.
        let fps: f64 = fps.parse().unwrap();
        for (k, l) in lines[1..].iter().enumerate() {
            let t: f64 = l.split(',').next().unwrap().parse().unwrap();
            assert!((t - k as f64 / fps).abs() < 1e-6);
        }
    }
    // The jaw opens for /a/ and the lips close for /p/, on the deformed mesh.
    let o = run(&d, &["trace", s(&pack), s(&tg), "--fps", "100"]);
    let text = stdout(&o);
    let rows: Vec<Vec<&str>> = text
        .lines()
        .skip(1)
        .map(|l| l.split(',').collect())
        .collect();
    let col = |name: &str| TRACE_HEADER.split(',').position(|c| c == name).unwrap();
    let at = |t: usize, c: &str| rows[t][col(c)].parse::<f64>().unwrap();
    assert!(at(25, "jaw_deg") > 3.0 && at(25, "aperture_mm") > at(12, "aperture_mm") + 3.0);
    // Written to a file atomically with -o, same bytes as stdout.
    let out = d.join("t.csv");
    run_ok(
        &d,
        &["trace", s(&pack), s(&tg), "--fps", "100", "-o", s(&out)],
    );
    assert_eq!(std::fs::read_to_string(&out).unwrap(), text);
}

/// `--interp` chooses the trajectories: the damped default and eq. 9 trace differently, both
/// close the lips for the /p/, and an unknown model is a one-line usage error.
#[test]
fn trace_interp_chooses_the_trajectories() {
    let (d, pack, tg) = sphere_and_textgrid("trace-interp");
    let col = |name: &str| TRACE_HEADER.split(',').position(|c| c == name).unwrap();
    let mut traces = Vec::new();
    for interp in [None, Some("damped"), Some("hermite")] {
        let mut args = vec!["trace", s(&pack), s(&tg), "--fps", "100"];
        if let Some(i) = interp {
            args.extend(["--interp", i]);
        }
        let o = run_ok(&d, &args);
        let text = stdout(&o);
        let ap: Vec<f64> = text
            .lines()
            .skip(1)
            .map(|l| {
                l.split(',')
                    .nth(col("aperture_mm"))
                    .unwrap()
                    .parse()
                    .unwrap()
            })
            .collect();
        // The first /p/ (0.10-0.18 s) closes the lips.
        let closed = ap[10..18].iter().cloned().fold(f64::INFINITY, f64::min);
        assert!(closed <= 0.5, "{interp:?}: {closed} mm at the /p/");
        traces.push((text, ap));
    }
    assert_eq!(traces[0].0, traces[1].0, "damped is the default");
    assert_ne!(traces[1].0, traces[2].0, "the models differ");
    let o = run(&d, &["trace", s(&pack), s(&tg), "--interp", "linear"]);
    assert_eq!(o.status.code(), Some(2));
    let err = stderr(&o);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("linear") && err.contains("hermite"), "{err}");
}

#[test]
fn trace_follows_the_audio_clock_and_warns_on_a_length_mismatch() {
    let (d, pack, tg) = sphere_and_textgrid("trace-audio");
    let wav = d.join("a.wav");
    // 1.5 s of silence at 16 kHz: half a second longer than the transcription.
    std::fs::write(&wav, visema_play::wav::pcm16_mono(16000, &vec![0; 24000])).unwrap();
    let o = run_ok(&d, &["trace", s(&pack), s(&tg), "--audio", s(&wav)]);
    assert_eq!(
        stdout(&o).lines().count() - 1,
        38,
        "ceil(1.5 s x 25 fps) frames"
    );
    assert!(
        stderr(&o).contains("warning") && stderr(&o).contains("a.wav"),
        "{}",
        stderr(&o)
    );
    // A matching length gives no warning.
    std::fs::write(&wav, visema_play::wav::pcm16_mono(16000, &vec![0; 16010])).unwrap();
    let o = run(&d, &["trace", s(&pack), s(&tg), "--audio", s(&wav)]);
    assert!(
        o.status.success() && !stderr(&o).contains("warning"),
        "{}",
        stderr(&o)
    );
}

/// Renders the pack speaking the transcription at 64x48 pixels and `fps` into `out` (a
/// directory of PNGs or a .gif); the test fails unless it succeeds.
fn render_64x48(d: &Path, pack: &Path, tg: &Path, fps: &str, out: &Path) {
    run_ok(
        d,
        &[
            "render",
            s(pack),
            s(tg),
            "--size",
            "64x48",
            "--fps",
            fps,
            "-o",
            s(out),
        ],
    );
}

#[test]
fn renders_are_deterministic_and_decode() {
    let (d, pack, tg) = sphere_and_textgrid("render");
    let a = d.join("a");
    let b = d.join("b");
    for dir in [&a, &b] {
        render_64x48(&d, &pack, &tg, "10", dir);
    }
    let names = entries(&a);
    assert_eq!(names.len(), 10);
    assert_eq!(names[0], "frame_00000.png");
    for n in &names {
        assert_eq!(
            std::fs::read(a.join(n)).unwrap(),
            std::fs::read(b.join(n)).unwrap(),
            "{n} differs between runs"
        );
    }
    // Frames differ over time (the face moves) and decode at the asked size.
    assert_ne!(
        std::fs::read(a.join("frame_00000.png")).unwrap(),
        std::fs::read(a.join("frame_00003.png")).unwrap()
    );
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(a.join("frame_00003.png")).unwrap(),
    ));
    let r = dec.read_info().unwrap();
    assert_eq!((r.info().width, r.info().height), (64, 48));
    // Rendering again into the same directory replaces our frames.
    render_64x48(&d, &pack, &tg, "5", &a);
    assert_eq!(entries(&a).len(), 5);
    // A GIF with one frame per tick of the clock.
    let gif = d.join("a.gif");
    render_64x48(&d, &pack, &tg, "20", &gif);
    let mut opts = gif::DecodeOptions::new();
    opts.set_color_output(gif::ColorOutput::RGBA);
    let mut dec = opts.read_info(std::fs::File::open(&gif).unwrap()).unwrap();
    let mut n = 0;
    let mut cs = 0u32;
    while let Some(f) = dec.read_next_frame().unwrap() {
        n += 1;
        cs += f.delay as u32;
    }
    assert_eq!((n, cs), (20, 100), "20 frames lasting 1 s");
}

#[test]
fn mp4_has_video_and_audio_when_ffmpeg_is_installed() {
    let check = "mp4 output (H.264 video and AAC audio, through ffmpeg)";
    visema_testkit::require!(
        check,
        visema_testkit::tool("ffmpeg", &["-version"], "apt-get install ffmpeg")
    );
    visema_testkit::require!(
        check,
        visema_testkit::tool("ffprobe", &["-version"], "apt-get install ffmpeg")
    );
    let (d, pack, tg) = sphere_and_textgrid("mp4");
    let wav = d.join("a.wav");
    let tone: Vec<i16> = (0..16000)
        .map(|i| ((i as f32 * 0.05).sin() * 8000.0) as i16)
        .collect();
    std::fs::write(&wav, visema_play::wav::pcm16_mono(16000, &tone)).unwrap();
    let mp4 = d.join("a.mp4");
    run_ok(
        &d,
        &[
            "render",
            s(&pack),
            s(&tg),
            "--audio",
            s(&wav),
            "--size",
            "63x47",
            "-o",
            s(&mp4),
        ],
    );
    let probe = std::process::Command::new("ffprobe")
        .args([
            "-v",
            "error",
            "-show_entries",
            "stream=codec_name,nb_frames",
            "-of",
            "csv=p=0",
        ])
        .arg(&mp4)
        .output()
        .unwrap();
    let info = String::from_utf8_lossy(&probe.stdout);
    assert!(info.contains("h264,25") && info.contains("aac"), "{info}");
    assert_eq!(
        entries(&d).iter().filter(|n| n.starts_with('.')).count(),
        0,
        "no temporary left"
    );
}

#[test]
fn pose_writes_the_mesh_in_its_own_frame() {
    let d = scratch("pose");
    let pack_path = sphere_pack(&d);
    let pack = visema_formats::pack::read(&std::fs::read(&pack_path).unwrap()).unwrap();
    let read_v = |p: &Path| -> Vec<[f64; 3]> {
        std::fs::read_to_string(p)
            .unwrap()
            .lines()
            .filter(|l| l.starts_with("v "))
            .map(|l| {
                let v: Vec<f64> = l[2..].split(' ').map(|x| x.parse().unwrap()).collect();
                [v[0], v[1], v[2]]
            })
            .collect()
    };
    let rest = d.join("rest.obj");
    assert!(
        run(&d, &["pose", s(&pack_path), "-o", s(&rest)])
            .status
            .success()
    );
    let v = read_v(&rest);
    assert_eq!(v.len(), pack.mesh.positions.len());
    for (a, b) in v.iter().zip(&pack.mesh.positions) {
        for k in 0..3 {
            assert!((a[k] - b[k] as f64).abs() < 1e-6);
        }
    }
    let open = d.join("open.obj");
    run_ok(
        &d,
        &[
            "pose",
            s(&pack_path),
            "--jaw-deg",
            "12",
            "--lower",
            "0,-1.5,0",
            "-o",
            s(&open),
        ],
    );
    let w = read_v(&open);
    let moved = v
        .iter()
        .zip(&w)
        .filter(|(a, b)| (0..3).any(|k| (a[k] - b[k]).abs() > 1e-4))
        .count();
    assert!(moved > 100, "{moved}");
    let vis = d.join("u.glb");
    run_ok(&d, &["pose", s(&pack_path), "--viseme", "u", "-o", s(&vis)]);
    assert_eq!(&std::fs::read(&vis).unwrap()[..4], b"glTF");
    // Mixed or unknown requests are one-line errors.
    run_err(
        &d,
        &[
            "pose",
            s(&pack_path),
            "--viseme",
            "a",
            "--jaw-deg",
            "3",
            "-o",
            s(&open),
        ],
    );
    let o = run(
        &d,
        &["pose", s(&pack_path), "--viseme", "nope", "-o", s(&open)],
    );
    assert!(!o.status.success() && stderr(&o).contains("nope"));
    let o = run(
        &d,
        &["pose", s(&pack_path), "--upper", "1,2", "-o", s(&open)],
    );
    assert!(!o.status.success() && stderr(&o).contains("X,Y,Z"));
}

#[test]
fn inspect_summarises_and_a_corrupt_pack_is_a_one_line_error() {
    let d = scratch("inspect");
    let pack = sphere_pack(&d);
    let o = run_ok(&d, &["inspect", s(&pack)]);
    let j: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let n = visema_play::testmesh::sphere_head(32).mesh.positions.len();
    assert_eq!(j["mesh"]["vertices"].as_u64(), Some(n as u64));
    assert_eq!(j["mesh"]["submeshes"][1]["role"], "lower-teeth");
    assert_eq!(
        run(&d, &["inspect", s(&pack)]).stdout,
        o.stdout,
        "deterministic"
    );
    let mut bytes = std::fs::read(&pack).unwrap();
    let mid = bytes.len() / 2;
    bytes[mid] ^= 0x40;
    let bad = d.join("bad.vpk");
    std::fs::write(&bad, &bytes).unwrap();
    let o = run(&d, &["inspect", s(&bad)]);
    assert_eq!(o.status.code(), Some(1));
    let e = stderr(&o);
    assert!(e.lines().count() == 1 && e.contains("bad.vpk"), "{e}");
    std::fs::write(&bad, &bytes[..40]).unwrap();
    let o = run(&d, &["inspect", s(&bad)]);
    assert!(!o.status.success() && stderr(&o).contains("bad.vpk"));
}

#[test]
fn bad_inputs_are_one_line_errors_and_leave_no_output() {
    let (d, pack, tg) = sphere_and_textgrid("bad");
    let out = d.join("frames");
    let before = entries(&d);
    let check = |args: &[&str], needle: &str| {
        let e = run_err(&d, args);
        assert!(e.contains(needle), "{args:?}: {e}");
    };
    check(
        &["render", "missing.vpk", s(&tg), "-o", s(&out)],
        "missing.vpk",
    );
    check(
        &["render", s(&pack), "missing.TextGrid", "-o", s(&out)],
        "missing.TextGrid",
    );
    let broken = d.join("broken.TextGrid");
    std::fs::write(
        &broken,
        "File type = \"ooTextFile\"\nObject class = \"TextGrid\"\nxmin = 0\nxmax = oops\n",
    )
    .unwrap();
    check(&["trace", s(&pack), s(&broken)], "broken.TextGrid:");
    check(
        &["render", s(&pack), s(&tg), "--fps", "0", "-o", s(&out)],
        "--fps",
    );
    check(&["render", s(&pack), s(&tg), "-o", "x.avi"], ".avi");
    check(
        &["render", s(&pack), s(&tg), "--size", "10", "-o", s(&out)],
        "WIDTHxHEIGHT",
    );
    check(&["plot", s(&pack), s(&tg), "-o", "p.jpg"], ".png or .svg");
    check(&["export", s(&pack), s(&tg), "-o", "e.gltf"], ".glb");
    let junk = d.join("junk.wav");
    std::fs::write(&junk, b"RIFF\x10\0\0\0WAVEdata").unwrap();
    check(
        &[
            "render",
            s(&pack),
            s(&tg),
            "--audio",
            s(&junk),
            "-o",
            s(&out),
        ],
        "junk.wav",
    );
    let odd = d.join("odd.TextGrid");
    std::fs::write(
        &odd,
        std::fs::read_to_string(&tg)
            .unwrap()
            .replace("\"ʃ\"", "\"Q9\""),
    )
    .unwrap();
    check(&["visemes", s(&odd), "--strict"], "Q9");
    // Lenient: a warning, and the unknown label is a pause.
    let o = run(&d, &["visemes", s(&odd)]);
    assert!(o.status.success() && stderr(&o).contains("Q9"));
    check(&["visemes", s(&tg), "--lang", "xx-YY"], "xx-YY");
    check(&["visemes", s(&tg), "--alphabet", "klingon"], "klingon");
    // Nothing was written, not even temporaries (junk.wav, odd and broken are ours).
    let mut after = entries(&d);
    after.retain(|n| !["junk.wav", "odd.TextGrid", "broken.TextGrid"].contains(&n.as_str()));
    assert_eq!(after, before);
    // A directory holding someone else's files is not replaced.
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), b"mine").unwrap();
    check(
        &["render", s(&pack), s(&tg), "--size", "32x32", "-o", s(&out)],
        "notes.txt",
    );
    assert_eq!(entries(&out), vec!["notes.txt".to_string()]);
}

#[test]
fn plot_and_export_write_files_that_decode() {
    let (d, pack, tg) = sphere_and_textgrid("plot");
    let png_out = d.join("p.png");
    run_ok(&d, &["plot", s(&pack), s(&tg), "-o", s(&png_out)]);
    let dec = png::Decoder::new(std::io::BufReader::new(
        std::fs::File::open(&png_out).unwrap(),
    ));
    assert_eq!(dec.read_info().unwrap().info().width, 1600);
    let svg = d.join("p.svg");
    assert!(
        run(&d, &["plot", s(&pack), s(&tg), "-o", s(&svg)])
            .status
            .success()
    );
    let text = std::fs::read_to_string(&svg).unwrap();
    assert!(text.starts_with("<?xml") && text.contains(">ʃ</text>") && text.contains("P4 chin"));
    let glb = d.join("e.glb");
    run_ok(&d, &["export", s(&pack), s(&tg), "-o", s(&glb)]);
    let (doc, _, _) = gltf::import(&glb).unwrap();
    assert_eq!(doc.animations().count(), 1);
    let names = doc
        .meshes()
        .next()
        .unwrap()
        .extras()
        .as_ref()
        .unwrap()
        .get()
        .to_string();
    assert!(
        names.contains("targetNames") && names.contains("upper_z-"),
        "{names}"
    );
}

#[test]
fn absurd_lengths_are_refused_not_allocated() {
    let d = scratch("long");
    let pack = sphere_pack(&d);
    let lab = d.join("long.lab");
    // One phone lasting about 11.6 days.
    std::fs::write(&lab, "0 10000000000000 a\n").unwrap();
    let o = run(&d, &["trace", s(&pack), s(&lab)]);
    assert!(
        !o.status.success() && stderr(&o).contains("frames"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn item_chooses_the_entry_of_an_htk_master_label_file() {
    let d = scratch("mlf");
    let mlf = d.join("aligned.mlf");
    std::fs::write(
        &mlf,
        "#!MLF!#\n\"*/one.lab\"\n0 1500000 sil\n1500000 2500000 b\n2500000 4500000 o\n\
         4500000 9000000 sil\n.\n\"*/two.lab\"\n0 2000000 sil\n2000000 3000000 m\n\
         3000000 5000000 a\n.\n",
    )
    .unwrap();
    // Two entries and no choice: a one-line error naming both.
    let o = run(&d, &["visemes", s(&mlf)]);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("one")
            && err.contains("two")
            && err.contains("--item")
            && err.lines().count() == 1,
        "{err}"
    );
    // --item by stem, and by a file name that has the stem.
    for item in ["two", "audio/two.wav"] {
        let o = run_ok(&d, &["visemes", s(&mlf), "--item", item, "--lang", "pt-BR"]);
        let phones: Vec<String> = stdout(&o)
            .lines()
            .skip(1)
            .map(|l| l.split('\t').nth(2).unwrap_or("").to_string())
            .collect();
        assert_eq!(phones, ["_", "m", "a"], "--item {item}");
    }
    let o = run(&d, &["visemes", s(&mlf), "--item", "three"]);
    assert!(!o.status.success(), "an unknown item must fail");
}
