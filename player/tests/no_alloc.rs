//! Zero heap allocations per frame: `Stream::pose_at` + `Player::deform`, counted by a global
//! allocator that counts only on the thread that enables it.

mod common;

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;
use std::sync::atomic::{AtomicUsize, Ordering};

struct Counting;

static ALLOCS: AtomicUsize = AtomicUsize::new(0);
thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
}

#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(|c| c.get()) {
            ALLOCS.fetch_add(1, Ordering::Relaxed);
        }
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static GLOBAL: Counting = Counting;

#[test]
fn no_allocation_per_frame() {
    let p = common::player(2.0);
    let phones = common::espeak_corpus().remove(0).1;
    let s = p
        .batch(
            phones.iter().map(|(l, a, b)| (l.as_str(), *a, *b)),
            visema_player::StreamOptions::default(),
        )
        .unwrap();
    let (mut pos, mut nrm) = (p.rest_positions().to_vec(), p.rest_normals().to_vec());
    let end = phones.last().unwrap().2;
    let mut frames = 0;
    let mut sink = 0.0f32;
    COUNTING.with(|c| c.set(true));
    let mut t = -0.2;
    while t < end + 0.3 {
        if let Ok(pose) = s.pose_at(t) {
            if p.deform(&pose, &mut pos, &mut nrm).is_ok() {
                sink += pos[0][0];
            }
            if let Some(seg) = s.segment_at(t) {
                sink += seg.phone.len() as f32;
            }
        }
        frames += 1;
        t += 1.0 / 60.0;
    }
    COUNTING.with(|c| c.set(false));
    assert!(frames > 60 && sink.is_finite());
    assert_eq!(
        ALLOCS.load(Ordering::Relaxed),
        0,
        "allocations during {frames} frames"
    );
    // The counter works: allocating while counting is seen.
    COUNTING.with(|c| c.set(true));
    let v: Vec<u8> = Vec::with_capacity(std::hint::black_box(16));
    COUNTING.with(|c| c.set(false));
    drop(v);
    assert_eq!(ALLOCS.load(Ordering::Relaxed), 1);
}
