//! "Never allocate more than the file size justifies": a counting global allocator measures the
//! peak memory the reader holds while reading hostile files (huge counts and lengths in every
//! field position, checksums re-sealed). This binary has a single test so nothing else allocates
//! concurrently.

mod pack_support;

use std::alloc::{GlobalAlloc, Layout, System};
use std::sync::atomic::{AtomicUsize, Ordering::SeqCst};

use pack_support::{reseal, sample_pack};
use visema_formats::pack;

struct Counting;
static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);

#[allow(unsafe_code)]
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, l: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(l) };
        if !p.is_null() {
            let now = LIVE.fetch_add(l.size(), SeqCst) + l.size();
            PEAK.fetch_max(now, SeqCst);
        }
        p
    }
    unsafe fn dealloc(&self, p: *mut u8, l: Layout) {
        unsafe { System.dealloc(p, l) };
        LIVE.fetch_sub(l.size(), SeqCst);
    }
}

#[global_allocator]
static A: Counting = Counting;

/// Peak extra bytes held while reading `b`.
fn peak_while_reading(b: &[u8]) -> (usize, bool) {
    let base = LIVE.load(SeqCst);
    PEAK.store(base, SeqCst);
    let ok = pack::read(b).is_ok();
    (PEAK.load(SeqCst) - base, ok)
}

#[test]
fn reading_hostile_files_allocates_at_most_a_small_multiple_of_their_size() {
    let good = pack::write(&sample_pack(20, 15, true, 2)).unwrap();
    let (valid_peak, ok) = peak_while_reading(&good);
    assert!(ok);
    // The decoded pack of a valid file: f32 arrays from 16-bit codes, about 2-3 × the file.
    assert!(
        valid_peak <= 4 * good.len(),
        "valid read peak {valid_peak} for {} bytes",
        good.len()
    );

    let sections = pack::list_sections(&good).unwrap();
    let mut worst = 0usize;
    let mut cases = 0usize;
    for s in &sections {
        for rel in (0..s.length.saturating_sub(3)).step_by(4) {
            for v in [u32::MAX, 0x8000_0000, 0x1000_0000, 0x0100_0000] {
                let mut b = good.clone();
                b[s.offset + rel..s.offset + rel + 4].copy_from_slice(&v.to_le_bytes());
                reseal(&mut b);
                let (peak, _) = peak_while_reading(&b);
                worst = worst.max(peak);
                cases += 1;
            }
        }
    }
    for count in [u32::MAX, 1 << 20, 1 << 27] {
        let mut b = good.clone();
        b[24..28].copy_from_slice(&count.to_le_bytes());
        reseal(&mut b);
        worst = worst.max(peak_while_reading(&b).0);
        cases += 1;
    }
    eprintln!(
        "{cases} hostile files of {} bytes: worst peak {worst} bytes",
        good.len()
    );
    assert!(cases > 1_000);
    assert!(
        worst <= 4 * good.len(),
        "peak {worst} bytes for a {} byte file",
        good.len()
    );
}
