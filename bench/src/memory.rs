//! Memory accounting of the runtime with the counting allocator ([`crate::alloc_count`]): what
//! an app holds while playing, the peak while loading, and the allocations per frame.

use visema_formats::pack;
use visema_player::{Player, Pose, StreamOptions, builtin_table};

use crate::alloc_count::{self, Snapshot};
use crate::workload::{BenchError, FPS, utterance};

/// What [`measure`] found. Bytes are heap bytes requested by the runtime, over what was live
/// before it started (the pack's bytes themselves, the app's input, are not counted).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Memory {
    /// Heap held while playing: the player (rig, rest mesh, tables) and the stream of the
    /// utterance, after the decoded pack was dropped. The app's two output buffers (24 bytes
    /// per vertex, which any player needs) are not included.
    pub steady_heap_bytes: usize,
    /// Largest heap while loading: decoding the pack, building the player (the decoded pack
    /// and the player coexist then) and pushing the phones. Playing allocates nothing more
    /// (see `allocations_per_frame`).
    pub peak_heap_bytes: usize,
    /// Allocation calls over all the frames of the utterance (pose + deform), divided by the
    /// number of frames and rounded up (so a single allocation anywhere shows as 1).
    pub allocations_per_frame: usize,
    /// Frames played.
    pub frames: usize,
    /// The pack's size, bytes.
    pub pack_bytes: usize,
}

/// Decodes `pack_bytes`, builds the player with the built-in pt-BR table, drops the decoded
/// pack, pushes the benchmark utterance and plays it at 60 fps into buffers made beforehand,
/// counting the heap throughout. Needs [`alloc_count::CountingAlloc`] as the global allocator
/// (an error otherwise). Run it with no other thread allocating.
pub fn measure(pack_bytes: &[u8]) -> Result<Memory, BenchError> {
    if !alloc_count::installed() {
        return Err("the counting allocator is not the global allocator".into());
    }
    let phones = utterance();
    let end = phones.last().map_or(0.0, |p| p.2);
    let frames = (end * FPS).ceil() as usize + 1;
    alloc_count::reset_peak();
    let base: Snapshot = alloc_count::snapshot();
    let decoded = pack::read(pack_bytes).map_err(|e| format!("decoding the pack: {e}"))?;
    let table = builtin_table("pt-BR").map_err(|e| format!("pt-BR table: {e}"))?;
    let player = Player::new(&decoded, table).map_err(|e| format!("player: {e}"))?;
    drop(decoded);
    let stream = player
        .batch(phones, StreamOptions::default())
        .map_err(|e| format!("pushing the utterance: {e}"))?;
    let loaded = alloc_count::snapshot();
    let steady = loaded.live_bytes.saturating_sub(base.live_bytes);
    // The app's output buffers, made once before playing (not counted as steady heap).
    let mut pos = player.rest_positions().to_vec();
    let mut nrm = player.rest_normals().to_vec();
    let before = alloc_count::snapshot().allocations;
    for k in 0..frames {
        let pose = stream.pose_at(k as f64 / FPS).unwrap_or(Pose::REST);
        player
            .deform(&pose, &mut pos, &mut nrm)
            .map_err(|e| format!("deform: {e}"))?;
    }
    let after = alloc_count::snapshot();
    std::hint::black_box((&pos, &nrm));
    let per_frame = (after.allocations - before).div_ceil(frames.max(1));
    Ok(Memory {
        steady_heap_bytes: steady,
        peak_heap_bytes: loaded.peak_bytes.saturating_sub(base.live_bytes),
        allocations_per_frame: per_frame,
        frames,
        pack_bytes: pack_bytes.len(),
    })
}
