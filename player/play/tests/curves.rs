//! `visema-play curves`: every format read back against its own documented example, and the
//! curves of a Brazilian Portuguese utterance checked for what a user would see on the rig
//! (bilabials closed, [a] open, [u] rounded, silence idle), plus refused inputs.

mod avatar_support;
mod common;

use std::path::Path;

use avatar_support::*;
use common::{run, run_err, run_ok, s, scratch, stderr};
use visema_play::cmd::PhoneArgs;
use visema_play::cmd::load_head;
use visema_play::curves::names::{ARKIT, OCULUS};
use visema_play::curves::{arkit, rhubarb, table, talkinghead};
use visema_play::input::TranscriptOptions;

// ---- the documented examples ----

/// Rhubarb's documentation, output formats: "Hello there!" as TSV.
const RHUBARB_TSV: &str =
    "0.00\tX\n0.14\tC\n0.19\tE\n0.38\tF\n0.45\tB\n0.52\tC\n0.59\tB\n0.73\tX\n0.77\tX\n";

/// The same as JSON, as the documentation shows it (with a comma after the last cue).
const RHUBARB_JSON_DOC: &str = r#"{
  "metadata": {
    "soundFile": "C:\\Documents\\hello-there.wav",
    "duration": 0.77
  },
  "mouthCues": [
    { "start": 0.00, "end": 0.14, "value": "X" },
    { "start": 0.14, "end": 0.19, "value": "C" },
    { "start": 0.19, "end": 0.38, "value": "E" },
    { "start": 0.38, "end": 0.45, "value": "F" },
    { "start": 0.45, "end": 0.52, "value": "B" },
    { "start": 0.52, "end": 0.59, "value": "C" },
    { "start": 0.59, "end": 0.73, "value": "B" },
    { "start": 0.73, "end": 0.77, "value": "X" },
  ]
}
"#;

/// The same as XML.
const RHUBARB_XML: &str = r#"<?xml version="1.0" encoding="utf-8"?>
<rhubarbResult>
  <metadata>
    <soundFile>C:\Documents\hello-there.wav</soundFile>
    <duration>0.77</duration>
  </metadata>
  <mouthCues>
    <mouthCue start="0.00" end="0.14">X</mouthCue>
    <mouthCue start="0.14" end="0.19">C</mouthCue>
    <mouthCue start="0.19" end="0.38">E</mouthCue>
    <mouthCue start="0.38" end="0.45">F</mouthCue>
    <mouthCue start="0.45" end="0.52">B</mouthCue>
    <mouthCue start="0.52" end="0.59">C</mouthCue>
    <mouthCue start="0.59" end="0.73">B</mouthCue>
    <mouthCue start="0.73" end="0.77">X</mouthCue>
  </mouthCues>
</rhubarbResult>
"#;

#[test]
fn rhubarb_formats_round_trip_their_documented_examples() {
    let ext = rhubarb::Extended::default();
    let tsv = rhubarb::from_tsv(RHUBARB_TSV).unwrap();
    assert_eq!(rhubarb::to_tsv(&tsv, ext), RHUBARB_TSV);
    let json = rhubarb::from_json(RHUBARB_JSON_DOC).unwrap();
    // Rhubarb's exporter writes no comma after the last cue; everything else is the same.
    assert_eq!(
        rhubarb::to_json(&json),
        RHUBARB_JSON_DOC.replace("\"X\" },\n  ]", "\"X\" }\n  ]")
    );
    assert_eq!(rhubarb::from_json(&rhubarb::to_json(&json)).unwrap(), json);
    let xml = rhubarb::from_xml(RHUBARB_XML).unwrap();
    assert_eq!(rhubarb::to_xml(&xml), RHUBARB_XML);
    // The three say the same.
    assert_eq!(json.cues, tsv.cues);
    assert_eq!(xml, json);
    assert_eq!(json.duration_cs, 77);
    assert_eq!(json.sound_file, "C:\\Documents\\hello-there.wav");
    // Any file name survives the JSON: quotes, line breaks, control and non-ASCII characters.
    let mut odd = json.clone();
    odd.sound_file = "fala \"um\"\n\t\u{1}\u{8}ção.wav".into();
    assert_eq!(rhubarb::from_json(&rhubarb::to_json(&odd)).unwrap(), odd);
    // Cues that are not contiguous are not Rhubarb's.
    assert!(
        rhubarb::from_json(&RHUBARB_JSON_DOC.replace("\"start\": 0.14", "\"start\": 0.15"))
            .is_err()
    );
    assert!(rhubarb::from_tsv("0.00\tQ\n0.10\tX\n").is_err());
}

/// TalkingHead's README, "Using Blendshapes with Audio": the template's shape, with numbers.
const TALKINGHEAD_DOC: &str = r#"{
  "name": "blendshapes",
  "dt": [33, 33, 33],
  "vs": {
    "mouthRollLower": [0, 0.05, 0.1],
    "jawOpen": [0, 0.2, 0.4]
  }
}"#;

#[test]
fn talkinghead_template_round_trips_its_documented_example() {
    let t = talkinghead::from_json(TALKINGHEAD_DOC).unwrap();
    assert_eq!(t.name, "blendshapes");
    assert_eq!(t.dt, [33.0, 33.0, 33.0]);
    let again = talkinghead::from_json(&talkinghead::to_json(&t)).unwrap();
    let sorted = |t: &talkinghead::Template| {
        let mut v = t.vs.clone();
        v.sort_by(|a, b| a.0.cmp(&b.0));
        v
    };
    assert_eq!(again.dt, t.dt);
    assert_eq!(sorted(&again), sorted(&t));
    assert!(talkinghead::from_json(r#"{"dt":[33],"vs":{"jawOpen":[0,1]}}"#).is_err());
}

// ---- the utterance on every rig ----

/// The sample utterance's units on the demo head (the head `curves` uses by default).
fn ref_units() -> Vec<Unit> {
    let args = PhoneArgs {
        source: utterance("TextGrid").into(),
        read: TranscriptOptions::default(),
        lang: None,
    };
    units(&load_head(None, &args, true).unwrap().pack)
}

/// Runs `curves UTTERANCE --rig RIG --audio WAV -o DIR/FILE [extra]` and returns what it wrote.
fn curves(dir: &Path, rig: &str, file: &str, extra: &[&str]) -> String {
    let out = dir.join(file);
    let (tg, wav) = (utterance("TextGrid"), utterance("wav"));
    let mut args = vec![
        "curves",
        s(&tg),
        "--rig",
        rig,
        "--audio",
        s(&wav),
        "-o",
        s(&out),
    ];
    args.extend_from_slice(extra);
    run_ok(dir, &args);
    std::fs::read_to_string(&out).unwrap()
}

/// The frame nearest `t` (30 fps).
fn frame(t: f64) -> usize {
    (t * 30.0).round() as usize
}

#[test]
fn arkit_curves_close_open_and_round_as_the_speech_does() {
    let d = scratch("curves-arkit");
    let csv = curves(&d, "arkit", "a.csv", &[]);
    let c = table::from_csv(&csv, 30.0).unwrap();
    assert_eq!(c.names, ARKIT);
    assert_eq!(c.times.len(), 144, "4.77 s of audio at 30 fps");
    assert!(c.weights.iter().flatten().all(|w| (0.0..=1.0).contains(w)));
    let json = curves(&d, "arkit", "a.json", &[]);
    let j = table::from_json(&json).unwrap();
    assert_eq!(j.names, c.names);
    for (a, b) in j.weights.iter().flatten().zip(c.weights.iter().flatten()) {
        assert!((a - b).abs() < 6e-5);
    }
    let get = |f: usize, n: &str| c.weights[f][ARKIT.iter().position(|x| *x == n).unwrap()];
    // Only the jaw and mouth move: eyes, brows, nose, cheeks and tongue stay at 0.
    for (i, n) in ARKIT.iter().enumerate() {
        if !arkit::DRIVEN.contains(n) {
            assert!(c.weights.iter().all(|w| w[i] == 0.0), "{n} moved");
        }
    }
    let u = ref_units();
    let jaw = |v: &[&str]| -> f32 {
        let fs: Vec<usize> = u
            .iter()
            .filter(|x| v.contains(&x.viseme.as_str()))
            .map(|x| frame(x.target))
            .collect();
        fs.iter().map(|&f| get(f, "jawOpen")).sum::<f32>() / fs.len() as f32
    };
    let (a, i) = (jaw(&["a"]), jaw(&["i1", "i2", "e"]));
    assert!(a >= 1.3 * i && a > 0.3, "jawOpen at [a] {a}, at [i e] {i}");
    for x in u.iter().filter(|x| x.closure) {
        let f = frame(x.target);
        let (j, cl) = (get(f, "jawOpen"), get(f, "mouthClose"));
        assert!(
            j > 0.0 && cl >= 0.95 * j,
            "{} at {}: jawOpen {j}, mouthClose {cl}",
            x.phone,
            x.target
        );
        assert!(get(f, "mouthPressLeft") > 0.2);
    }
    for x in u.iter().filter(|x| x.viseme == "u") {
        let f = frame(x.target);
        let round = get(f, "mouthFunnel") + get(f, "mouthPucker");
        assert!(round > 0.5, "[u] at {}: funnel + pucker {round}", x.target);
        assert_eq!(get(f, "mouthStretchLeft"), 0.0);
    }
}

#[test]
fn oculus_curves_name_each_viseme() {
    let d = scratch("curves-oculus");
    let j = table::from_json(&curves(&d, "oculus", "o.json", &[])).unwrap();
    assert_eq!(j.names, OCULUS);
    let rpm = table::from_csv(
        &curves(&d, "oculus", "o.csv", &["--oculus-names", "rpm"]),
        30.0,
    )
    .unwrap();
    assert_eq!(rpm.names[10], "viseme_aa");
    let top = |f: usize| {
        let w = &j.weights[f];
        OCULUS[(0..15).max_by(|&a, &b| w[a].total_cmp(&w[b])).unwrap()]
    };
    assert_eq!(top(0), "sil");
    for Unit {
        viseme: v,
        phone,
        start,
        end,
        target,
        closure,
        ..
    } in ref_units()
    {
        // A closure is judged at its phone's most closed frame (the damped trajectories reach
        // contact inside the phone, not at one fixed instant); the others at their target.
        let f = if closure {
            (frame(start)..=frame(end))
                .max_by(|&a, &b| j.weights[a][1].total_cmp(&j.weights[b][1]))
                .unwrap()
        } else {
            frame(target)
        };
        let expect = match (v.as_str(), phone.as_str()) {
            _ if closure => "PP",
            ("f1" | "f2", _) => "FF",
            ("a", _) => "aa",
            ("u", _) => "ou",
            (_, "s" | "z") => "SS",
            _ => continue,
        };
        assert_eq!(top(f), expect, "{phone} ({v}) at {target}");
        if closure {
            assert!(
                j.weights[f][1] > 0.95,
                "PP at {target}: {}",
                j.weights[f][1]
            );
        }
    }
}

#[test]
fn rhubarb_cues_read_back_in_all_three_formats() {
    let d = scratch("curves-rhubarb");
    let tsv = rhubarb::from_tsv(&curves(&d, "rhubarb", "r.tsv", &[])).unwrap();
    let json = rhubarb::from_json(&curves(&d, "rhubarb", "r.json", &[])).unwrap();
    let xml = rhubarb::from_xml(&curves(&d, "rhubarb", "r.xml", &[])).unwrap();
    assert_eq!(json, xml);
    assert_eq!(tsv.cues, json.cues);
    assert_eq!(json.duration_cs, 477, "the audio's 4.77 s");
    assert!(
        json.sound_file.ends_with("ptbr-visemes.wav"),
        "{}",
        json.sound_file
    );
    let shape_at = |t: f64| {
        let cs = (t * 100.0).round() as u32;
        json.cues
            .iter()
            .find(|c| c.start_cs <= cs && cs < c.end_cs)
            .map(|c| c.shape)
    };
    for Unit {
        viseme: v,
        phone,
        target,
        release,
        closure,
        ..
    } in ref_units()
    {
        let mid = 0.5 * (target + release);
        if closure {
            assert_eq!(shape_at(mid), Some('A'), "{phone} at {mid}");
        }
        if v == "rest" && release - target > 0.05 {
            assert_eq!(shape_at(mid), Some('X'), "pause at {mid}");
        }
        if v.starts_with('f') {
            assert_eq!(shape_at(mid), Some('G'), "{phone} at {mid}");
        }
        if v == "a" {
            assert_eq!(shape_at(mid), Some('D'), "[a] at {mid}");
        }
    }
    // Without extended shapes, Rhubarb's basic replacements.
    let basic =
        rhubarb::from_tsv(&curves(&d, "rhubarb", "b.tsv", &["--extended-shapes", ""])).unwrap();
    assert!(
        basic
            .cues
            .iter()
            .all(|c| !matches!(c.shape, 'G' | 'H' | 'X'))
    );
}

#[test]
fn talkinghead_template_lasts_as_long_as_the_audio() {
    let d = scratch("curves-talkinghead");
    let t = talkinghead::from_json(&curves(&d, "talkinghead", "t.json", &[])).unwrap();
    assert_eq!(t.name, "visema");
    let audio = visema_play::input::read_wav(&utterance("wav"))
        .unwrap()
        .duration_s();
    assert_eq!(t.dt.iter().sum::<f64>(), (audio * 1000.0).round());
    let mut keys: Vec<&str> = t.vs.iter().map(|v| v.0.as_str()).collect();
    keys.sort_unstable();
    let mut driven = arkit::DRIVEN.to_vec();
    driven.sort_unstable();
    assert_eq!(keys, driven);
    assert!(t.vs.iter().all(|v| v.1.len() == t.dt.len()));
}

#[test]
fn wrong_outputs_and_options_are_refused() {
    let d = scratch("curves-bad");
    let tg = utterance("TextGrid");
    for (rig, file, expect) in [
        ("arkit", "a.tsv", "written as .csv or .json"),
        ("rhubarb", "r.csv", "written as .tsv, .json or .xml"),
        ("talkinghead", "t.csv", "written as .json"),
    ] {
        let out = d.join(file);
        let e = run_err(&d, &["curves", s(&tg), "--rig", rig, "-o", s(&out)]);
        assert!(e.contains(expect), "{e}");
        assert!(!out.exists());
    }
    let out = d.join("r.tsv");
    let o = run(
        &d,
        &[
            "curves",
            s(&tg),
            "--rig",
            "rhubarb",
            "--extended-shapes",
            "GQ",
            "-o",
            s(&out),
        ],
    );
    assert!(!o.status.success());
    assert!(stderr(&o).contains("--extended-shapes"), "{}", stderr(&o));
    // A transcription longer than the audio.
    let o = run(
        &d,
        &[
            "curves",
            s(&tg),
            "--rig",
            "arkit",
            "--audio",
            s(&short_utterance("wav")),
            "-o",
            s(&d.join("x.csv")),
        ],
    );
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("after the end of the audio"),
        "{}",
        stderr(&o)
    );
    assert!(!d.join("x.csv").exists());
}
