//! The global allocator of the wasm32 build: segregated free lists over a bump region.
//!
//! Every block is a power of two bytes (16 B at least). A freed block goes onto the free list of
//! its size class and is reused by the next request of that class; new blocks come from a bump
//! pointer at the end of the used memory, which grows the linear memory by whole 64 KiB pages
//! when needed. Memory is never returned to the host (wasm cannot shrink), but it is reused, so
//! loading a pack, dropping it and loading it again does not grow the heap. The worst-case
//! waste is under 2× per block, the price of about 100 bytes of code. Single-threaded, as
//! `wasm32-unknown-unknown` is.

use core::alloc::{GlobalAlloc, Layout};
use core::cell::UnsafeCell;
use core::ptr::null_mut;

const PAGE: usize = 65_536;
const MIN_CLASS: u32 = 4; // 16 bytes
const CLASSES: usize = 32;

struct State {
    /// Next free byte of the bump region (0: not started).
    next: usize,
    /// End of the linear memory, bytes.
    end: usize,
    /// Head of each size class's free list (0: empty); a free block stores the next one.
    free: [usize; CLASSES],
}

/// The allocator (see the module docs).
pub struct FreeListAlloc {
    state: UnsafeCell<State>,
}

// SAFETY: wasm32-unknown-unknown has one thread; nothing else can reach the state.
unsafe impl Sync for FreeListAlloc {}

impl FreeListAlloc {
    /// An allocator that starts at the end of the module's initial memory.
    pub const fn new() -> Self {
        FreeListAlloc {
            state: UnsafeCell::new(State {
                next: 0,
                end: 0,
                free: [0; CLASSES],
            }),
        }
    }
}

impl Default for FreeListAlloc {
    fn default() -> Self {
        Self::new()
    }
}

/// Size class of a layout: log2 of the block size.
fn class(layout: &Layout) -> Option<u32> {
    let size = layout.size().max(layout.align()).max(1 << MIN_CLASS);
    let c = usize::BITS - (size - 1).leading_zeros();
    ((c as usize) < CLASSES).then_some(c)
}

// SAFETY: blocks handed out never overlap (each comes from the bump region once, and is on a
// free list only while not handed out); every block is at least `layout.size()` bytes and
// aligned to `layout.align()` (checked when reusing, enforced when bumping).
unsafe impl GlobalAlloc for FreeListAlloc {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let Some(c) = class(&layout) else {
            return null_mut();
        };
        // SAFETY: single-threaded (see the Sync impl), and no reference outlives this call.
        let s = unsafe { &mut *self.state.get() };
        let head = s.free[c as usize];
        if head != 0 && head % layout.align() == 0 {
            // SAFETY: `head` is a free block of this class; its first word holds the next one.
            s.free[c as usize] = unsafe { *(head as *const usize) };
            return head as *mut u8;
        }
        if s.next == 0 {
            s.next = core::arch::wasm32::memory_size(0) * PAGE;
            s.end = s.next;
        }
        let size = 1usize << c;
        let align = layout.align().max(16);
        let start = (s.next + align - 1) & !(align - 1);
        let Some(stop) = start.checked_add(size) else {
            return null_mut();
        };
        if stop > s.end {
            let pages = (stop - s.end).div_ceil(PAGE);
            if core::arch::wasm32::memory_grow(0, pages) == usize::MAX {
                return null_mut();
            }
            s.end += pages * PAGE;
        }
        s.next = stop;
        start as *mut u8
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        let Some(c) = class(&layout) else {
            return;
        };
        // SAFETY: single-threaded; `ptr` is a block of this class that the caller gives back,
        // at least 16 bytes, so it can hold the link.
        unsafe {
            let s = &mut *self.state.get();
            *(ptr as *mut usize) = s.free[c as usize];
            s.free[c as usize] = ptr as usize;
        }
    }
}
