//! The C API from C: `examples/c/trace.c` compiled with the system C compiler against
//! `include/visema.h` and the static library, then run on the reference pack. Its CSV must be
//! byte for byte what `visema-play trace` writes (the same library calls `main.rs` makes, on the
//! same files), on the sample utterance and others, both trajectory models, several frame
//! rates. A second C program checks that every struct of the header has the size and field
//! offsets the Rust side uses.
//!
//! Needs a C compiler (`$CC`, else `cc`): without one the test says it is skipped on stderr
//! (and fails under `CI=true`).

mod common;

use std::path::{Path, PathBuf};
use std::process::Command;

use visema_play::cmd::{self, PhoneArgs};
use visema_play::speech::source::PhoneSource;
use visema_play::timeline::{self, Clock};
use visema_player::{Interp, StreamOptions};

/// The C compiler, if one runs; else the skip is reported (a failure under `CI=true`).
#[track_caller]
fn compiler() -> Option<String> {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    if common::runs(&cc) {
        return Some(cc);
    }
    common::skip(
        "a C program compiles against include/visema.h and the static library",
        "a C compiler",
        &format!("neither $CC nor cc runs (tried {cc})"),
        "apt-get install gcc, or set CC",
    );
    None
}

/// The static library of this profile, built by cargo (a no-op when fresh).
fn static_library() -> PathBuf {
    let target = common::target_dir();
    let exe = std::env::current_exe().expect("current_exe");
    let profile = exe
        .parent()
        .and_then(Path::parent)
        .and_then(Path::file_name)
        .and_then(|n| n.to_str())
        .unwrap_or("debug")
        .to_string();
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut c = Command::new(cargo);
    c.current_dir(common::root())
        .args(["build", "--quiet", "-p", "visema-wasm", "--lib"])
        .env("CARGO_TARGET_DIR", &target);
    match profile.as_str() {
        "debug" => {}
        "release" => {
            c.arg("--release");
        }
        p => {
            c.args(["--profile", p]);
        }
    }
    visema_testkit::checked_output("cargo build -p visema-wasm", &mut c);
    let lib = target.join(&profile).join(if cfg!(windows) {
        "visema_wasm.lib"
    } else {
        "libvisema_wasm.a"
    });
    assert!(lib.is_file(), "{} was not built", lib.display());
    lib
}

/// Compiles C sources with the header and the static library into `exe`.
fn compile(cc: &str, sources: &[PathBuf], lib: &Path, exe: &Path) {
    let mut c = Command::new(cc);
    c.args([
        "-std=c99",
        "-O1",
        "-Wall",
        "-Wextra",
        "-Werror",
        "-pedantic",
    ])
    .arg("-ffp-contract=off")
    .arg("-I")
    .arg(common::root().join("include"))
    .args(sources)
    .arg(lib)
    .arg("-o")
    .arg(exe);
    // The native libraries the Rust standard library needs (`--print native-static-libs`).
    if cfg!(target_os = "macos") {
        c.args(["-framework", "CoreFoundation", "-lSystem"]);
    } else {
        c.args(["-lpthread", "-ldl", "-lm"]);
    }
    visema_testkit::checked_output(cc, &mut c);
}

/// What `visema-play trace PACK PHONES --fps FPS [--interp I]` writes (main.rs's calls).
fn desktop_trace(pack: &Path, phones: &Path, fps: f64, interp: Interp) -> String {
    let args = PhoneArgs {
        source: PhoneSource::File(phones.to_path_buf()),
        read: Default::default(),
        lang: None,
    };
    let l = cmd::load(pack, &args, true).expect("load");
    let options = StreamOptions {
        strict: false,
        interp,
    };
    let stream = timeline::stream(&l.player, &l.phones, options, true).expect("stream");
    let dur = cmd::render::duration(&l, None, fps, true).expect("duration");
    cmd::trace::csv(&l, &stream, Clock::checked(dur, fps).expect("clock")).expect("csv")
}

#[test]
fn the_c_example_writes_the_desktop_trace_bit_for_bit() {
    let Some(cc) = compiler() else {
        return;
    };
    let dir = common::scratch("c-example");
    let lib = static_library();
    let exe = dir.join("trace");
    compile(
        &cc,
        &[common::root().join("examples/c/trace.c")],
        &lib,
        &exe,
    );
    let pack = dir.join("reference.vpk");
    std::fs::write(&pack, common::reference_pack()).expect("pack");

    let cases = [
        ("ptbr-visemes.TextGrid", 25.0, Interp::Damped, "damped"),
        ("ptbr-visemes.TextGrid", 60.0, Interp::Hermite, "hermite"),
        ("ptbr-bomdia.TextGrid", 30.0, Interp::Damped, "damped"),
        ("ptbr-carro.TextGrid", 48.0, Interp::Damped, "damped"),
    ];
    for (utt, fps, interp, name) in cases {
        let phones = common::utterance(utt);
        let want = desktop_trace(&pack, &phones, fps, interp);
        let out = visema_testkit::checked_output(
            &format!("trace {utt}"),
            Command::new(&exe).arg(&pack).arg(&phones).args([
                "--fps",
                &fps.to_string(),
                "--interp",
                name,
            ]),
        );
        let got = String::from_utf8(out.stdout).expect("UTF-8");
        assert!(want.lines().count() > 30, "{utt}: a real trace");
        if got != want {
            let line = got
                .lines()
                .zip(want.lines())
                .position(|(a, b)| a != b)
                .unwrap_or(0);
            panic!(
                "{utt} at {fps} fps ({name}): the C trace differs from visema-play's at line {}:\n  C:    {}\n  Rust: {}",
                line + 1,
                got.lines().nth(line).unwrap_or("<none>"),
                want.lines().nth(line).unwrap_or("<none>")
            );
        }
        // The trace shows speech: the mouth opens and closes.
        let apertures: Vec<f64> = got
            .lines()
            .skip(1)
            .filter_map(|l| l.split(',').nth(18)?.parse().ok())
            .collect();
        let max = apertures.iter().cloned().fold(f64::MIN, f64::max);
        assert!(max > 5.0, "{utt}: the mouth never opened ({max} mm)");
    }

    // Bad input: one line naming the file, a non-zero exit.
    let bad = dir.join("bad.vpk");
    std::fs::write(&bad, b"not a pack").expect("bad");
    let out = Command::new(&exe)
        .arg(&bad)
        .arg(common::utterance("ptbr-bolo.TextGrid"))
        .output()
        .expect("run trace");
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("bad.vpk: header at byte 0:") && err.lines().count() == 1,
        "{err}"
    );
}

/// A C program printing `sizeof` and `offsetof` of every field of the header's structs.
fn layout_program() -> String {
    let structs: [(&str, &[&str]); 7] = [
        (
            "VisemaErrorInfo",
            &[
                "code",
                "line",
                "column",
                "section_kind",
                "offset",
                "section",
                "message",
            ],
        ),
        (
            "VisemaOptions",
            &["language", "language_len", "table", "table_len", "flags"],
        ),
        (
            "VisemaWarning",
            &["kind", "phone_index", "start_s", "label", "label_len"],
        ),
        (
            "VisemaSegment",
            &[
                "phone_index",
                "start_s",
                "end_s",
                "phone",
                "phone_len",
                "viseme",
                "viseme_len",
            ],
        ),
        (
            "VisemaSubmesh",
            &[
                "first_vertex",
                "vertex_count",
                "first_index",
                "index_count",
                "role",
                "role_name",
                "role_name_len",
                "name",
                "name_len",
            ],
        ),
        (
            "VisemaReadOptions",
            &["tier", "tier_len", "item", "item_len", "alphabet", "flags"],
        ),
        (
            "VisemaPhone",
            &["phone", "phone_len", "start_s", "end_s", "segment"],
        ),
    ];
    let mut c = String::from(
        "#include <stddef.h>\n#include <stdio.h>\n#include \"visema.h\"\nint main(void) {\n",
    );
    for (s, fields) in structs {
        c.push_str(&format!("    printf(\"{s} %zu\\n\", sizeof({s}));\n"));
        for f in fields {
            c.push_str(&format!(
                "    printf(\"{s}.{f} %zu\\n\", offsetof({s}, {f}));\n"
            ));
        }
    }
    c.push_str("    return 0;\n}\n");
    c
}

fn rust_layout() -> String {
    use std::mem::{offset_of, size_of};
    use visema_wasm::*;
    let mut s = String::new();
    macro_rules! layout {
        ($t:ident: $($f:ident),*) => {
            s.push_str(&format!("{} {}\n", stringify!($t), size_of::<$t>()));
            $( s.push_str(&format!("{}.{} {}\n", stringify!($t), stringify!($f), offset_of!($t, $f))); )*
        };
    }
    layout!(VisemaErrorInfo: code, line, column, section_kind, offset, section, message);
    layout!(VisemaOptions: language, language_len, table, table_len, flags);
    layout!(VisemaWarning: kind, phone_index, start_s, label, label_len);
    layout!(VisemaSegment: phone_index, start_s, end_s, phone, phone_len, viseme, viseme_len);
    layout!(VisemaSubmesh: first_vertex, vertex_count, first_index, index_count, role, role_name, role_name_len, name, name_len);
    layout!(VisemaReadOptions: tier, tier_len, item, item_len, alphabet, flags);
    layout!(VisemaPhone: phone, phone_len, start_s, end_s, segment);
    s
}

#[test]
fn the_headers_structs_are_laid_out_as_rusts() {
    let Some(cc) = compiler() else {
        return;
    };
    let dir = common::scratch("c-layout");
    let src = dir.join("layout.c");
    std::fs::write(&src, layout_program()).expect("layout.c");
    let exe = dir.join("layout");
    compile(&cc, &[src], &static_library(), &exe);
    let out = Command::new(&exe).output().expect("run layout");
    assert!(out.status.success());
    assert_eq!(String::from_utf8_lossy(&out.stdout), rust_layout());
}
