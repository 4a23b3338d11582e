//! The golden SHA-256 hashes (lower-case hex). Each one is checked next to the property it
//! protects (see the test that names it). Update deliberately: run the tests with
//! `VISEMA_BLESS=1`, paste the printed `GOLDEN <name> <hash>` values here, and say in the commit
//! message why the bytes changed. A change without a reason is a regression.

/// `visema-bake assets/head/reference.glb` (default options): the pack's bytes.
/// Test: `packs::reference_pack`.
pub const REFERENCE_PACK: &str = "73120f5bb5896acfdb58b7bb542b80a476f1848e8c89b835899f1c895cb85bf4";

/// `visema-bake` of the MediaPipe canonical face (shared corpus, default options).
/// Test: `packs::mediapipe_pack`.
pub const MEDIAPIPE_PACK: &str = "5e576bc9f2a003048242b4cfd550345563e0645ee6c9a5d644c50b45847dc5b6";

/// `visema-play trace <reference pack> assets/utterances/ptbr-bolo.TextGrid --fps 100`: the CSV.
/// Test: `processes::trace_csv`.
pub const TRACE_BOLO: &str = "8910c284f4a561bddb1978564109865bff7f6704547ff45b6e05fbd0f69bc1c4";

/// The player's frame buffers (positions then normals, f32 little-endian, every frame at
/// 25 fps) for each sample utterance on the reference pack. Test: `frames::frame_buffers`.
pub const FRAMES: &[(&str, &str)] = &[
    (
        "ptbr-bolo",
        "c3f76a5b0f62cb0f23edb4b6af4674dd1526c53158f5f66571c8dbbee61ad912",
    ),
    (
        "ptbr-bomdia",
        "0f9a99f4e01686517250a044369b8c9b5345a82f2ea76afc17370e005615d9a6",
    ),
    (
        "ptbr-carro",
        "0576966301ebea6adcd119d27d4edcdcb8f5ba1d4f3a4f08decd5fb79a8c46f9",
    ),
    (
        "ptbr-visemes",
        "4f4c49cf410973a753f6bc5a393e1d43fcc06016d3a8f7c42ba1bb8ecd3fa527",
    ),
];
