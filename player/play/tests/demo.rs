//! The README's main command: `visema-play` with no arguments bakes the embedded MakeHuman head,
//! plays the embedded sample and writes everything under `out/`.

mod common;

use common::*;

#[test]
fn demo_writes_video_trace_plot_preview_and_pack() {
    let d = scratch("demo");
    run_ok(&d, &["-q"]);
    let out = d.join("out");
    let has = |n: &str| out.join(n).is_file();
    // The video is an mp4 when ffmpeg is installed, else a gif (the command says so).
    match visema_testkit::tool("ffmpeg", &["-version"], "apt-get install ffmpeg") {
        Ok(()) => assert!(
            has("speech.mp4") && !has("speech.gif"),
            "ffmpeg is here: an mp4"
        ),
        Err(_) => assert!(has("speech.gif") && !has("speech.mp4"), "no ffmpeg: a gif"),
    }
    // Every other file the command lists (the video is one of the two above).
    let listed = visema_play::cmd::demo::FILES.iter();
    for n in listed.filter(|n| !matches!(**n, "speech.mp4" | "speech.gif")) {
        assert!(has(n), "{n} missing");
    }
    // The trace covers the sample's audio on the 25 fps clock.
    let wav = visema_play::wav::parse(&std::fs::read(out.join("sample.wav")).unwrap()).unwrap();
    let frames = visema_play::output::frame_count(wav.duration_s(), 25.0);
    let trace = std::fs::read_to_string(out.join("trace.csv")).unwrap();
    assert_eq!(trace.lines().count() - 1, frames);
    // The pack is a valid pack, the same on another run (a smaller, faster video there).
    let again = d.join("again");
    run_ok(
        &d,
        &[
            "-q",
            "demo",
            "--out",
            again.to_str().unwrap(),
            "--size",
            "64x64",
        ],
    );
    assert_eq!(
        std::fs::read(out.join("head.vpk")).unwrap(),
        std::fs::read(again.join("head.vpk")).unwrap()
    );
    assert_eq!(
        std::fs::read(out.join("trace.csv")).unwrap(),
        std::fs::read(again.join("trace.csv")).unwrap()
    );
    assert!(visema_formats::pack::read(&std::fs::read(out.join("head.vpk")).unwrap()).is_ok());
    // No temporary directory is left beside the outputs.
    let left: Vec<_> = std::fs::read_dir(&d)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().starts_with('.'))
        .collect();
    assert!(left.is_empty(), "{left:?}");
}
