//! SPEC.md §11 shows the first bytes of a small pack as a hex dump: this checks every row of
//! that dump against what the writer produces for the same pack, so the worked example cannot
//! drift from the format. `cargo test -p visema-formats --test pack_spec_example -- --nocapture`
//! prints the rows (to paste into SPEC.md after a format change).

mod pack_support;

use pack_support::sample_pack;
use visema_formats::pack;

/// The pack of SPEC.md §11: a 9 × 7 skin patch plus the 8-vertex teeth box (71 vertices), UVs,
/// the 37-byte language table (even seed).
fn example_bytes() -> Vec<u8> {
    pack::write(&sample_pack(9, 7, true, 2)).expect("the sample pack is valid")
}

/// One `xxd`-style row: offset, then eight groups of two bytes.
fn row(bytes: &[u8], at: usize) -> String {
    let mut s = format!("{at:08x}:");
    for pair in bytes[at..at + 16].chunks(2) {
        s.push_str(&format!(" {:02x}{:02x}", pair[0], pair[1]));
    }
    s
}

/// The rows of the dump in SPEC.md §11 (`offset: hex` without the comments).
fn spec_rows() -> Vec<(usize, String)> {
    let spec =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/SPEC.md")).expect("SPEC.md");
    let section = spec
        .split("### 11. Example")
        .nth(1)
        .expect("SPEC.md has §11")
        .split("```")
        .nth(1)
        .expect("§11 has a code block");
    section
        .lines()
        .filter(|l| l.len() >= 49 && l.as_bytes()[8] == b':')
        .map(|l| {
            let at = usize::from_str_radix(&l[..8], 16).expect("hex offset");
            (at, l[..49].to_string())
        })
        .collect()
}

#[test]
fn spec_example_rows_are_the_writers_bytes() {
    let bytes = example_bytes();
    let rows = spec_rows();
    assert!(rows.len() >= 8, "SPEC.md §11 lost its dump: {rows:?}");
    for (at, text) in &rows {
        assert!(at + 16 <= bytes.len(), "row {at:#x} is past the end");
        assert_eq!(*text, row(&bytes, *at), "SPEC.md §11 row {at:#x} is stale");
    }
    // The prose of §11 states the file size and the table end; keep them true.
    let size = u64::from_le_bytes(bytes[16..24].try_into().unwrap());
    assert_eq!(size as usize, bytes.len());
    let spec = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/SPEC.md")).unwrap();
    assert!(
        spec.contains(&format!("{} bytes", bytes.len())),
        "SPEC.md §11 must state the file size {}",
        bytes.len()
    );
}

/// Prints the header and section table rows with their meaning (for SPEC.md §11).
#[test]
fn print_spec_example() {
    let b = example_bytes();
    let u32_at = |at: usize| u32::from_le_bytes(b[at..at + 4].try_into().unwrap());
    let u64_at = |at: usize| u64::from_le_bytes(b[at..at + 8].try_into().unwrap());
    let n = u32_at(24) as usize;
    println!("file {} bytes, {n} sections", b.len());
    println!("{}   magic, version 1.0, flags 0", row(&b, 0));
    println!(
        "{}   file_size {}, {n} sections, table CRC {:#010X}",
        row(&b, 16),
        u64_at(16),
        u32_at(28)
    );
    let mut prev_end = 32 + 32 * n as u64;
    for i in 0..n {
        let e = 32 + 32 * i;
        let kind = String::from_utf8_lossy(&b[e..e + 4]).into_owned();
        let flags = u32_at(e + 4);
        let off = u64_at(e + 8);
        let len = u64_at(e + 16);
        println!(
            "{}   {kind}, {}, offset {off} = align16({prev_end})",
            row(&b, e),
            if flags & 1 == 1 {
                "critical"
            } else {
                "not critical"
            }
        );
        println!(
            "{}   length {len}, CRC {:#010X}",
            row(&b, e + 16),
            u32_at(e + 24)
        );
        prev_end = off + len;
    }
    let m = u64_at(40) as usize;
    println!(
        "{}   MESH: V = {}, I = {}, index_coding {}, bounds_min x",
        row(&b, m),
        u32_at(m),
        u32_at(m + 4),
        b[m + 8]
    );
    println!("{}   bounds_min y z, bounds_max x y", row(&b, m + 16));
    println!("{}   bounds_max z, reserved", row(&b, m + 32));
}
