//! The golden SHA-256 hashes (lower-case hex). Each one is checked next to the property it
//! protects (see the test that names it). Update deliberately: run the tests with
//! `VISEMA_BLESS=1`, paste the printed `GOLDEN <name> <hash>` values here, and say in the commit
//! message why the bytes changed. A change without a reason is a regression.

/// `visema-bake assets/head/reference.glb` (default options): the pack's bytes.
/// Test: `packs::reference_pack`.
pub const REFERENCE_PACK: &str = "b4945cef5dab5d27abecef3247ac56ab7ad92ca0d1adbf53e9e5394c4cce065f";

/// `visema-bake` of the MediaPipe canonical face (shared corpus, default options).
/// Test: `packs::mediapipe_pack`.
pub const MEDIAPIPE_PACK: &str = "ba1f17c9c2d61c612d0a24e5b1219c951cfaf467503c12efea4f9bccec86f150";

/// `visema-play trace <reference pack> assets/utterances/ptbr-bolo.TextGrid --fps 100`: the CSV.
/// Test: `processes::trace_csv`.
pub const TRACE_BOLO: &str = "a43d57bd476942eab8707d6ffd38f74b8eeceb69ed9c994a05c97e46661d13dc";

/// The player's frame buffers (positions then normals, f32 little-endian, every frame at
/// 25 fps) for each sample utterance on the reference pack. Test: `frames::frame_buffers`.
pub const FRAMES: &[(&str, &str)] = &[
    (
        "ptbr-bolo",
        "80374b87e1d58e08e158bfb62af0711424caea38f68db1c72ef4a260c12a75f8",
    ),
    (
        "ptbr-bomdia",
        "cb5a47bae5349038f423470e6a14be29c49cf4a8f5c6329f2b39aa2665cfdd1f",
    ),
    (
        "ptbr-carro",
        "c11f9c60a1edcf0d826a9ee3abf90e008ce1ed9b5ae80ea39586dc104df02aa3",
    ),
    (
        "ptbr-visemes",
        "0cf0563a61ecc2108a321fc7a333bb459275805b628cf500f51dc69dc9eac112",
    ),
];
