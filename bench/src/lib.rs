//! visema-bench: the numbers a user would compare, each against a baseline in the same run, on
//! the reference head at about 10k, 100k and 1M triangles (issue 6).
//!
//! * [`workload`]: one size of the reference head, baked, with the player and the baselines
//!   ready to run frames of the same utterance: used by the criterion benches
//!   (`cargo bench -p visema-bench`) and by the `visema-bench` binary alike.
//! * [`baselines`]: (a) dense blend shapes with 15 morph targets, (c) the buffer copy;
//!   [`spheroids`]: (b) the paper's desktop approach (spheroids evaluated every frame).
//! * [`timing`]: the binary's robust timing (warm-up, samples, median).
//! * [`alloc_count`] and [`memory`]: heap accounting with a counting global allocator.
//! * [`wasm`]: the runtime's size for `wasm32-unknown-unknown`.
//! * [`web`]: the web page's costs in headless Chromium (`web/measure.mjs`).
//! * [`align`]: `visema-bench align`, the forced aligner against the even-spread baseline.
//! * [`packsize`]: the pack beside `gltfpack -cc` of the same mesh, and its decode time.
//! * [`report`]: the table and the JSON (`--json FILE`).

#[macro_use]
pub mod isa;

pub mod align;
pub mod alloc_count;
pub mod baselines;
pub mod memory;
pub mod packsize;
pub mod report;
pub mod skin_morph;
pub mod sparse;
pub mod spheroids;
pub mod timing;
pub mod wasm;
pub mod web;
pub mod workload;
