//! `visema-play serve [PACK] [--port N]`: the web player (`web/`) on `http://127.0.0.1:N/`.
//!
//! A small HTTP/1.1 server (GET and HEAD, one thread per connection, loopback only) for the
//! page, its JavaScript, three.js from `web/node_modules` (`npm ci` in `web/`), the two wasm
//! modules of `visema-wasm` (the runtime and the transcription readers), and the head, speech
//! and transcription the page starts on (`/demo/...`): the embedded demo head (MakeHuman) and sample
//! utterance unless others are given. It serves nothing outside `web/` and those.
//!
//! The wasm modules are built with cargo from the workspace this binary was built from (the
//! size-optimised `wasm` profile; a minute the first time, then up to date in a second), or
//! read from `--wasm DIR` (`visema.wasm`, `visema-readers.wasm`).

use std::io::{BufRead, BufReader, Read, Write};
use std::net::{Ipv4Addr, SocketAddr, TcpListener, TcpStream};
use std::path::{Component, Path, PathBuf};
use std::process::Command;
use std::sync::Arc;
use std::time::Duration;

use crate::error::{Cause, Error, Result};

/// The workspace this binary was built from (for `web/` and the wasm builds).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .ancestors()
        .nth(2)
        .map(Path::to_path_buf)
        .unwrap_or_else(|| PathBuf::from("."))
}

/// A named file the server holds in memory.
#[derive(Clone, Debug)]
pub struct NamedBytes {
    /// The file name the page shows (and whose extension tells the format).
    pub name: String,
    /// Its bytes.
    pub bytes: Vec<u8>,
}

/// The two wasm modules of `visema-wasm` the page loads.
#[derive(Clone, Debug)]
pub struct WasmModules {
    /// The runtime (default features): what an app that plays downloads.
    pub runtime: Vec<u8>,
    /// The transcription readers (`--no-default-features --features readers`).
    pub readers: Vec<u8>,
}

/// What the server serves.
#[derive(Clone, Debug)]
pub struct Site {
    /// The page's directory (`web/`).
    pub web_root: PathBuf,
    /// The wasm modules.
    pub wasm: WasmModules,
    /// The head pack the page starts on.
    pub pack: NamedBytes,
    /// The speech it plays.
    pub audio: Option<NamedBytes>,
    /// The speech's transcription.
    pub transcript: Option<NamedBytes>,
}

/// A cargo profile for [`build_wasm`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WasmProfile {
    /// `dev`: quick to build, debug assertions on (the tests).
    Dev,
    /// `wasm`: what ships (size-optimised, LTO, stripped).
    Wasm,
}

/// Builds the two wasm modules with cargo (`cargo` from `$CARGO`, else PATH) in `target`
/// (the readers in `target/wasm-readers`, so the two builds never overwrite each other's
/// output) and reads them. Cost: a cargo build (up to date: about a second).
pub fn build_wasm(profile: WasmProfile, target: &Path) -> Result<WasmModules> {
    let root = workspace_root();
    if !root.join("player/wasm/Cargo.toml").is_file() {
        return Err(Error::usage(format!(
            "the visema workspace this binary was built from ({}) is not there to build the wasm modules: pass --wasm DIR with visema.wasm and visema-readers.wasm",
            root.display()
        )));
    }
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let (profile_arg, dir) = match profile {
        WasmProfile::Dev => ("dev", "debug"),
        WasmProfile::Wasm => ("wasm", "wasm"),
    };
    let build = |target: &Path, features: &[&str]| -> Result<Vec<u8>> {
        let out = Command::new(&cargo)
            .current_dir(&root)
            .args(["build", "--quiet", "-p", "visema-wasm", "--lib"])
            .args([
                "--target",
                "wasm32-unknown-unknown",
                "--profile",
                profile_arg,
            ])
            .args(features)
            .env("CARGO_TARGET_DIR", target)
            .output()
            .map_err(|e| {
                Error::usage(format!("cannot run cargo to build the wasm modules: {e}"))
            })?;
        if !out.status.success() {
            let why = String::from_utf8_lossy(&out.stderr);
            let last = why
                .lines()
                .rev()
                .find(|l| !l.trim().is_empty())
                .unwrap_or("");
            return Err(Error::usage(format!(
                "building visema-wasm for wasm32-unknown-unknown failed (is the target installed? rustup target add wasm32-unknown-unknown): {}",
                last.trim()
            )));
        }
        let path = target
            .join("wasm32-unknown-unknown")
            .join(dir)
            .join("visema_wasm.wasm");
        std::fs::read(&path).map_err(|e| Error::at(path.display(), e))
    };
    Ok(WasmModules {
        runtime: build(target, &[])?,
        readers: build(
            &target.join("wasm-readers"),
            &["--no-default-features", "--features", "readers"],
        )?,
    })
}

/// Reads prebuilt modules: `DIR/visema.wasm` and `DIR/visema-readers.wasm`.
pub fn read_wasm(dir: &Path) -> Result<WasmModules> {
    let read = |n: &str| {
        let p = dir.join(n);
        std::fs::read(&p).map_err(|e| Error::at(p.display(), e))
    };
    Ok(WasmModules {
        runtime: read("visema.wasm")?,
        readers: read("visema-readers.wasm")?,
    })
}

/// A bound server.
pub struct Server {
    listener: TcpListener,
    site: Arc<Site>,
}

impl Server {
    /// Binds `127.0.0.1:port` (0: any free port). Checks that the page and three.js are there.
    pub fn bind(site: Site, port: u16) -> Result<Server> {
        for need in ["index.html", "visema.mjs"] {
            let p = site.web_root.join(need);
            if !p.is_file() {
                return Err(Error::at(
                    p.display(),
                    Cause::Usage("the web player's files are missing (pass --web DIR)".into()),
                ));
            }
        }
        let three = site
            .web_root
            .join("node_modules/three/build/three.module.js");
        if !three.is_file() {
            return Err(Error::at(
                three.display(),
                Cause::Usage(format!(
                    "three.js is not installed: run `npm ci` in {}",
                    site.web_root.display()
                )),
            ));
        }
        let addr = SocketAddr::from((Ipv4Addr::LOCALHOST, port));
        let listener = TcpListener::bind(addr).map_err(|e| {
            Error::usage(format!(
                "cannot listen on {addr}: {e} (choose another --port, or 0 for any free one)"
            ))
        })?;
        Ok(Server {
            listener,
            site: Arc::new(site),
        })
    }

    /// The page's URL.
    pub fn url(&self) -> String {
        match self.listener.local_addr() {
            Ok(a) => format!("http://{a}/"),
            Err(_) => "http://127.0.0.1/".into(),
        }
    }

    /// Serves until the process ends.
    pub fn run(self) {
        for conn in self.listener.incoming() {
            let Ok(stream) = conn else { continue };
            let site = Arc::clone(&self.site);
            std::thread::spawn(move || {
                let _ = handle(&site, stream);
            });
        }
    }

    /// Serves from a background thread; returns the URL.
    pub fn spawn(self) -> String {
        let url = self.url();
        std::thread::spawn(move || self.run());
        url
    }
}

/// The content type of a file name.
fn content_type(name: &str) -> &'static str {
    let ext = name.rsplit('.').next().unwrap_or("").to_ascii_lowercase();
    match ext.as_str() {
        "html" => "text/html; charset=utf-8",
        "js" | "mjs" => "text/javascript; charset=utf-8",
        "css" => "text/css; charset=utf-8",
        "json" => "application/json",
        "wasm" => "application/wasm",
        "wav" => "audio/wav",
        "png" => "image/png",
        "svg" => "image/svg+xml",
        "ts" | "txt" | "md" | "textgrid" | "lab" | "tsv" | "csv" | "pho" => {
            "text/plain; charset=utf-8"
        }
        _ => "application/octet-stream",
    }
}

/// Where a request path maps in `web/`: only plain components (no `..`, no hidden files).
fn web_file(root: &Path, path: &str) -> Option<PathBuf> {
    let rel = Path::new(path.trim_start_matches('/'));
    let plain = rel.components().all(|c| match c {
        Component::Normal(s) => !s.to_string_lossy().starts_with('.'),
        _ => false,
    });
    let p = root.join(rel);
    (plain && p.is_file()).then_some(p)
}

/// `%XX` escapes decoded (invalid ones kept as they are).
fn percent_decode(s: &str) -> String {
    let b = s.as_bytes();
    let mut out = Vec::with_capacity(b.len());
    let mut i = 0;
    while i < b.len() {
        let hex = |c: u8| (c as char).to_digit(16);
        if b[i] == b'%'
            && i + 2 < b.len()
            && let (Some(h), Some(l)) = (hex(b[i + 1]), hex(b[i + 2]))
        {
            out.push((h * 16 + l) as u8);
            i += 3;
        } else {
            out.push(b[i]);
            i += 1;
        }
    }
    String::from_utf8_lossy(&out).into_owned()
}

/// The page's start files, as JSON.
fn info(site: &Site) -> String {
    let name = |f: &Option<NamedBytes>| match f {
        Some(n) => serde_json::Value::String(n.name.clone()),
        None => serde_json::Value::Null,
    };
    serde_json::json!({
        "pack": site.pack.name,
        "audio": name(&site.audio),
        "transcript": name(&site.transcript),
        "sentence": if site.audio.as_ref().is_some_and(|a| a.name == "ptbr-visemes.wav") {
            Some(crate::cmd::demo::SAMPLE_SENTENCE)
        } else {
            None
        },
    })
    .to_string()
}

fn handle(site: &Site, mut stream: TcpStream) -> std::io::Result<()> {
    stream.set_read_timeout(Some(Duration::from_secs(10)))?;
    let mut reader = BufReader::new(stream.try_clone()?);
    let mut line = String::new();
    reader.by_ref().take(8192).read_line(&mut line)?;
    // Headers: read and ignore (bounded).
    let mut header = String::new();
    let mut total = 0;
    loop {
        header.clear();
        let n = reader.by_ref().take(8192).read_line(&mut header)?;
        total += n;
        if n == 0 || header == "\r\n" || header == "\n" || total > 65536 {
            break;
        }
    }
    let mut parts = line.split_whitespace();
    let (method, target) = (parts.next().unwrap_or(""), parts.next().unwrap_or("/"));
    if method != "GET" && method != "HEAD" {
        return respond(
            &mut stream,
            405,
            "text/plain",
            b"only GET and HEAD\n",
            false,
        );
    }
    let path = percent_decode(target.split(['?', '#']).next().unwrap_or("/"));
    let demo = |f: &Option<NamedBytes>| f.as_ref().map(|n| (n.name.clone(), n.bytes.clone()));
    let found: Option<(String, Vec<u8>)> = match path.as_str() {
        "/" => std::fs::read(site.web_root.join("index.html"))
            .ok()
            .map(|b| ("index.html".into(), b)),
        "/visema.wasm" => Some(("visema.wasm".into(), site.wasm.runtime.clone())),
        "/visema-readers.wasm" => Some(("visema-readers.wasm".into(), site.wasm.readers.clone())),
        "/demo/info.json" => Some(("info.json".into(), info(site).into_bytes())),
        "/demo/head.vpk" => Some((site.pack.name.clone(), site.pack.bytes.clone())),
        "/demo/audio" => demo(&site.audio),
        "/demo/transcript" => demo(&site.transcript),
        p => web_file(&site.web_root, p).and_then(|f| {
            let name = f.file_name()?.to_string_lossy().into_owned();
            std::fs::read(&f).ok().map(|b| (name, b))
        }),
    };
    match found {
        Some((name, body)) => respond(
            &mut stream,
            200,
            content_type(&name),
            &body,
            method == "HEAD",
        ),
        None => respond(
            &mut stream,
            404,
            "text/plain",
            b"not found\n",
            method == "HEAD",
        ),
    }
}

fn respond(
    stream: &mut TcpStream,
    status: u16,
    kind: &str,
    body: &[u8],
    head_only: bool,
) -> std::io::Result<()> {
    let reason = match status {
        200 => "OK",
        404 => "Not Found",
        _ => "Method Not Allowed",
    };
    let head = format!(
        "HTTP/1.1 {status} {reason}\r\nContent-Type: {kind}\r\nContent-Length: {}\r\nCache-Control: no-cache\r\nX-Content-Type-Options: nosniff\r\nCross-Origin-Opener-Policy: same-origin\r\nCross-Origin-Embedder-Policy: require-corp\r\nConnection: close\r\n\r\n",
        body.len()
    );
    stream.write_all(head.as_bytes())?;
    if !head_only {
        stream.write_all(body)?;
    }
    stream.flush()
}

/// The `serve` command's options.
#[derive(clap::Args, Clone, Debug, Default)]
pub struct ServeArgs {
    /// Head pack to start on (default: the embedded MakeHuman head).
    pub pack: Option<PathBuf>,
    /// Port (0: any free one).
    #[arg(long, default_value_t = 8765)]
    pub port: u16,
    /// Speech to start on (WAVE; default: the embedded sample).
    #[arg(long)]
    pub audio: Option<PathBuf>,
    /// Its transcription (default: the embedded sample's).
    #[arg(long)]
    pub phones: Option<PathBuf>,
    /// The page's directory (default: web/ of this workspace).
    #[arg(long)]
    pub web: Option<PathBuf>,
    /// Directory with prebuilt visema.wasm and visema-readers.wasm (default: built with cargo).
    #[arg(long)]
    pub wasm: Option<PathBuf>,
}

fn named(path: &Path) -> Result<NamedBytes> {
    Ok(NamedBytes {
        name: path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_else(|| path.display().to_string()),
        bytes: crate::input::read_bytes(path)?,
    })
}

/// Gathers what to serve and binds: the command without its serving loop (for tests).
pub fn prepare(args: &ServeArgs, quiet: bool) -> Result<Server> {
    let say = |s: &str| {
        if !quiet {
            eprintln!("{s}");
        }
    };
    let pack = match &args.pack {
        Some(p) => {
            let n = named(p)?;
            // Refuse a bad pack here, with the reader's message, rather than in the page.
            visema_formats::pack::read(&n.bytes).map_err(|e| Error::at(p.display(), e))?;
            n
        }
        None => {
            let file = crate::cmd::demo::DEMO_HEAD_FILE;
            say(&format!(
                "serve: baking the demo head ({file}, MakeHuman, CC0)"
            ));
            NamedBytes {
                name: "head.vpk".into(),
                bytes: crate::cmd::demo::bake_demo_head()?.bytes,
            }
        }
    };
    let audio = match &args.audio {
        Some(p) => named(p)?,
        None => NamedBytes {
            name: "ptbr-visemes.wav".into(),
            bytes: crate::cmd::demo::SAMPLE_WAV.to_vec(),
        },
    };
    let transcript = match &args.phones {
        Some(p) => {
            // Refuse an unreadable transcription here, with the reader's line and column.
            crate::input::read_phones(p, &Default::default(), quiet)?;
            named(p)?
        }
        None => NamedBytes {
            name: "ptbr-visemes.TextGrid".into(),
            bytes: crate::cmd::demo::SAMPLE_TEXTGRID.to_vec(),
        },
    };
    let wasm = match &args.wasm {
        Some(d) => read_wasm(d)?,
        None => {
            say(
                "serve: building the wasm modules (cargo, profile wasm; the first time takes a minute)",
            );
            let target = std::env::var_os("CARGO_TARGET_DIR")
                .map(PathBuf::from)
                .unwrap_or_else(|| workspace_root().join("target"));
            build_wasm(WasmProfile::Wasm, &target)?
        }
    };
    let site = Site {
        web_root: args
            .web
            .clone()
            .unwrap_or_else(|| workspace_root().join("web")),
        wasm,
        pack,
        audio: Some(audio),
        transcript: Some(transcript),
    };
    Server::bind(site, args.port)
}

/// Runs the command: prints the URL on stdout, then serves until interrupted.
pub fn run(args: &ServeArgs, quiet: bool) -> Result<()> {
    let server = prepare(args, quiet)?;
    println!("{}", server.url());
    if !quiet {
        eprintln!(
            "serve: the web player is at {} (Ctrl-C to stop)",
            server.url()
        );
    }
    let _ = std::io::stdout().flush();
    server.run();
    Ok(())
}
