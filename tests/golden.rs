//! The golden SHA-256 hashes (lower-case hex). Each one is checked next to the property it
//! protects (see the test that names it). Update deliberately: run the tests with
//! `VISEMA_BLESS=1`, paste the printed `GOLDEN <name> <hash>` values here, and say in the commit
//! message why the bytes changed. A change without a reason is a regression.

/// `visema-bake assets/head/reference.glb` (default options): the pack's bytes.
/// Test: `packs::reference_pack`.
pub const REFERENCE_PACK: &str = "b4fbb71ff740908516844353208f20743690d38abad46ac797afeed02bdce9f6";

/// `visema-bake` of the MediaPipe canonical face (shared corpus, default options).
/// Test: `packs::mediapipe_pack`.
pub const MEDIAPIPE_PACK: &str = "8e816d62defd411c68a9d9f3b285773581a593d537da95b861fe7f781eff4f50";

/// `visema-play trace <reference pack> assets/utterances/ptbr-bolo.TextGrid --fps 100`: the CSV.
/// Test: `processes::trace_csv`.
pub const TRACE_BOLO: &str = "a43d57bd476942eab8707d6ffd38f74b8eeceb69ed9c994a05c97e46661d13dc";

/// The player's frame buffers (positions then normals, f32 little-endian, every frame at
/// 25 fps) for each sample utterance on the reference pack. Test: `frames::frame_buffers`.
pub const FRAMES: &[(&str, &str)] = &[
    (
        "ptbr-bolo",
        "3286a26e7985920dff578e437ddbf6cf965585a70198ecaa61a3b05d28b3076c",
    ),
    (
        "ptbr-bomdia",
        "722f07c59396eb9571ee45b9e49f1989927d90f5305d701fa737a78207f749f5",
    ),
    (
        "ptbr-carro",
        "3587c44db54c602a68d86ae2891b396889e563b4375191df1d9bbb3f6c59bef6",
    ),
    (
        "ptbr-visemes",
        "7be3094f2f4df3e4753cbaee5452b3d8daaace1e418863bf418d4e8f7c18ada4",
    ),
];
