//! The web player in a real browser: serves `web/` as `visema-play serve` does (the demo
//! head, the sample WAVE and TextGrid, the two wasm modules built in the dev profile) and runs
//! `web/test/browser.mjs` (puppeteer-core driving Debian's headless Chromium, WebGL through
//! SwiftShader). That script checks the lips close on the sample's bilabials and open on its
//! [a], GPU == CPU to 1e-4 of the head size (transform feedback), playback, errors for a bad
//! dropped file, and no console errors; this test then checks the screenshots' pixels: the face
//! is there, the mouth region changes between a closed and an open frame while the eyes do not,
//! the open mouth shows its dark interior, and the GPU and CPU paths draw the same picture.
//!
//! Needs Node, Chromium (`VISEMA_CHROMIUM`, else /usr/bin/chromium), `npm ci` in web/ and the
//! wasm32 target: without them it says it is skipped on stderr (and fails under `CI=true`).

mod common;

use std::path::Path;
use std::process::Command;

use visema_play::serve::{NamedBytes, Server, Site};

struct Image {
    width: usize,
    height: usize,
    rgb: Vec<[f32; 3]>,
}

fn read_png(path: &Path) -> Image {
    let file = std::fs::File::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut d = png::Decoder::new(std::io::BufReader::new(file));
    d.set_transformations(png::Transformations::normalize_to_color8());
    let mut r = d.read_info().expect("png");
    let mut buf = vec![0; r.output_buffer_size().expect("size")];
    let info = r.next_frame(&mut buf).expect("frame");
    let ch = info.color_type.samples();
    let rgb = buf[..info.buffer_size()]
        .chunks(ch)
        .map(|p| {
            if ch >= 3 {
                [p[0] as f32, p[1] as f32, p[2] as f32]
            } else {
                [p[0] as f32; 3]
            }
        })
        .collect();
    Image {
        width: info.width as usize,
        height: info.height as usize,
        rgb,
    }
}

/// A rectangle in image pixels `[x0, y0, x1, y1)`, clipped.
type Rect = [usize; 4];

fn rect(v: &serde_json::Value, canvas: &serde_json::Value, img: &Image) -> Rect {
    let f = |k: &str| v[k].as_f64().expect("rect field");
    let (cx, cy) = (
        canvas["x"].as_f64().unwrap_or(0.0),
        canvas["y"].as_f64().unwrap_or(0.0),
    );
    let x0 = (f("x") - cx).max(0.0) as usize;
    let y0 = (f("y") - cy).max(0.0) as usize;
    let x1 = ((f("x") + f("width") - cx).ceil() as usize).min(img.width);
    let y1 = ((f("y") + f("height") - cy).ceil() as usize).min(img.height);
    [x0.min(x1), y0.min(y1), x1, y1]
}

fn union(a: Rect, b: Rect) -> Rect {
    [
        a[0].min(b[0]),
        a[1].min(b[1]),
        a[2].max(b[2]),
        a[3].max(b[3]),
    ]
}

fn pixels(img: &Image, r: Rect) -> impl Iterator<Item = [f32; 3]> + '_ {
    (r[1]..r[3]).flat_map(move |y| (r[0]..r[2]).map(move |x| img.rgb[y * img.width + x]))
}

/// Mean absolute difference (0-255, averaged over channels) of two images in a rectangle.
fn mean_diff(a: &Image, b: &Image, r: Rect) -> f32 {
    let n = ((r[2] - r[0]) * (r[3] - r[1])).max(1) as f32;
    pixels(a, r)
        .zip(pixels(b, r))
        .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).abs()).sum::<f32>() / 3.0)
        .sum::<f32>()
        / n
}

#[test]
fn the_web_player_speaks_in_headless_chromium() {
    let web = common::root().join("web");
    let chromium = std::env::var("VISEMA_CHROMIUM").unwrap_or_else(|_| "/usr/bin/chromium".into());
    let check = "the web player speaks in a real browser (lips, GPU = CPU, screenshot)";
    visema_testkit::require!(
        check,
        visema_testkit::tool("node", &["--version"], "apt-get install nodejs")
    );
    if !Path::new(&chromium).is_file() {
        return common::skip(
            check,
            "Chromium",
            &format!("no browser at {chromium}"),
            "apt-get install chromium, or set VISEMA_CHROMIUM",
        );
    }
    for need in [
        "node_modules/puppeteer-core/package.json",
        "node_modules/three/build/three.module.js",
    ] {
        if !web.join(need).is_file() {
            return common::skip(
                check,
                &format!("web/{need}"),
                "not installed",
                "npm ci in web/",
            );
        }
    }
    let Some(wasm) = common::wasm_modules(check) else {
        return;
    };
    let read = |name: &str| NamedBytes {
        name: name.into(),
        bytes: std::fs::read(common::utterance(name)).expect("sample"),
    };
    let site = Site {
        web_root: web.clone(),
        wasm,
        // The page as it starts: the demo head (MakeHuman), as `visema-play serve` bakes it.
        pack: NamedBytes {
            name: "head.vpk".into(),
            bytes: visema_play::cmd::demo::bake_demo_head()
                .expect("the demo head bakes")
                .bytes,
        },
        audio: Some(read("ptbr-visemes.wav")),
        transcript: Some(read("ptbr-visemes.TextGrid")),
    };
    let url = Server::bind(site, 0).expect("bind").spawn();
    let out_dir = common::scratch("browser");
    visema_testkit::checked_output(
        "web/test/browser.mjs",
        Command::new("node")
            .arg(web.join("test/browser.mjs"))
            .arg(&url)
            .arg(&out_dir)
            .arg(&chromium),
    );
    eprintln!("browser test screenshots: {}", out_dir.display());

    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out_dir.join("browser.json")).expect("browser.json"))
            .expect("JSON");
    let shot = |name: &str| read_png(&out_dir.join(format!("{name}.png")));
    let (closed, open, open_cpu) = (shot("closed"), shot("open"), shot("open-cpu"));
    let shots = &report["shots"];
    let canvas = &shots["closed"]["rects"]["canvas"];
    let r = |s: &str, k: &str| rect(&shots[s]["rects"][k], canvas, &closed);
    let mouth = union(r("closed", "mouth"), r("open", "mouth"));
    let face = r("closed", "face");

    // The face is there: the middle of its projected box is skin, not background.
    let (fw, fh) = (face[2] - face[0], face[3] - face[1]);
    let middle = [
        face[0] + fw * 3 / 10,
        face[1] + fh * 3 / 10,
        face[2] - fw * 3 / 10,
        face[3] - fh * 3 / 10,
    ];
    let bg = closed.rgb[0];
    let skin: Vec<[f32; 3]> = pixels(&closed, middle).collect();
    let not_bg = skin
        .iter()
        .filter(|p| (0..3).map(|k| (p[k] - bg[k]).abs()).sum::<f32>() > 30.0)
        .count() as f32
        / skin.len().max(1) as f32;
    let mean =
        |ps: &[[f32; 3]], k: usize| ps.iter().map(|p| p[k]).sum::<f32>() / ps.len().max(1) as f32;
    let (mr, mg, mb) = (mean(&skin, 0), mean(&skin, 1), mean(&skin, 2));
    assert!(
        not_bg > 0.95,
        "the face is not in the picture ({:.0} % of its middle is background)",
        100.0 * (1.0 - not_bg)
    );
    assert!(
        mr > 120.0 && mr > mg && mg > mb,
        "the face is not skin-coloured (mean RGB {mr:.0} {mg:.0} {mb:.0})"
    );

    // The mouth region changes between the closed and the open frame; the eyes do not.
    let mouth_change = mean_diff(&closed, &open, mouth);
    let eyes = [face[0], face[1] + fh / 4, face[2], face[1] + fh * 2 / 5];
    let eyes_change = mean_diff(&closed, &open, eyes);
    assert!(
        mouth_change > 8.0,
        "the mouth region barely changes between closed and open ({mouth_change:.2}/255)"
    );
    assert!(
        eyes_change < mouth_change / 10.0,
        "the eyes change as much as the mouth ({eyes_change:.2} vs {mouth_change:.2})"
    );
    // Opening shows the mouth's interior, shaded dark as in the desktop render: the open
    // mouth has half as many again very dark pixels as the closed one. (The demo head's teeth sit
    // behind its lips in this frontal view; render_faces.rs checks the teeth on the desktop
    // renders.)
    let count = |img: &Image, f: &dyn Fn(f32) -> bool| {
        pixels(img, mouth)
            .filter(|p| f(0.3 * p[0] + 0.59 * p[1] + 0.11 * p[2]))
            .count()
    };
    let dark = |l: f32| l < 60.0;
    let (dark_open, dark_closed) = (count(&open, &dark), count(&closed, &dark));
    eprintln!("mouth region: {dark_open} dark pixels open, {dark_closed} closed");
    assert!(
        2 * dark_open > 3 * dark_closed,
        "no dark mouth interior shows when the mouth opens ({dark_open} dark pixels, {dark_closed} closed)"
    );
    // The GPU and the CPU path draw the same picture.
    let whole = [0, 0, open.width, open.height];
    let paths = mean_diff(&open, &open_cpu, whole);
    assert!(
        paths < 0.5,
        "the GPU and the CPU path draw different pictures ({paths:.3}/255)"
    );
}
