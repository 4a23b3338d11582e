//! Mutation loops over valid packs (thousands of cases, deterministic PRNG).
//!
//! Two families:
//! * **raw** corruption (bit flips, byte changes, truncations, extensions): every byte of a pack
//!   is covered by a checksum, a fixed value or the zero-padding rule, so every such file must
//!   be rejected, and the error must name the part that was hit;
//! * **re-sealed** corruption: after the edit all checksums are recomputed, so hostile values
//!   (counts like 0xFFFFFFFF, offsets past the end, edited table entries) reach the validators.
//!   The reader must never panic; when it accepts the file the result must itself be a valid
//!   pack: it writes, reads back to the same data (but for the order of the triangles within
//!   their sub-meshes, which the writer chooses), and that is a fixpoint, byte for byte.

mod pack_support;

use std::panic::{AssertUnwindSafe, catch_unwind};

use pack_support::{Rng, equal_but_triangle_order, mediapipe_pack, reseal, sample_pack};
use visema_formats::pack::{
    self, HeadPack, PackError, PackErrorKind, PackView, Section, SectionInfo,
};

/// `read`, turning a panic into a test failure that names the case.
fn read_case(bytes: &[u8], case: &dyn Fn() -> String) -> Result<HeadPack, PackError> {
    match catch_unwind(AssertUnwindSafe(|| pack::read(bytes))) {
        Ok(r) => r,
        Err(_) => panic!("reader panicked on case {}", case()),
    }
}

/// The error is typed and located inside the file, and its message says where.
fn assert_located(e: &PackError, len: usize, case: &dyn Fn() -> String) {
    assert!(
        e.offset <= len,
        "offset {} past the end ({len}) in {}",
        e.offset,
        case()
    );
    let msg = e.to_string();
    assert!(
        msg.contains(&format!(" at byte {}: ", e.offset)),
        "message {msg:?} in {}",
        case()
    );
}

/// A reader's accepted result is a valid pack: it writes and reads back unchanged but for the
/// triangle order (a hostile stream may code a walk the writer would not take), and the
/// rewritten file is a fixpoint.
fn assert_valid_result(p: &HeadPack, case: &dyn Fn() -> String) {
    let bytes = pack::write(p)
        .unwrap_or_else(|e| panic!("accepted pack does not write ({e}) in {}", case()));
    let back = pack::read(&bytes)
        .unwrap_or_else(|e| panic!("rewritten pack does not read ({e}) in {}", case()));
    assert!(
        equal_but_triangle_order(&back, p),
        "accepted pack does not survive a rewrite in {}",
        case()
    );
    let again = pack::write(&back).unwrap();
    assert!(again == bytes, "rewrite is not a fixpoint in {}", case());
}

/// Re-seals a mutated file and reads it: what the reader accepts must be a valid pack, what it
/// refuses must be located. The error of a refusal.
fn check_resealed(bad: &mut [u8], case: &dyn Fn() -> String) -> Option<PackError> {
    reseal(bad);
    match read_case(bad, case) {
        Ok(p) => {
            assert_valid_result(&p, case);
            None
        }
        Err(e) => {
            assert_located(&e, bad.len(), case);
            Some(e)
        }
    }
}

/// The part of the file that byte `at` belongs to.
fn region(sections: &[SectionInfo], at: usize) -> Section {
    if at < 32 {
        return Section::Header;
    }
    let table_end = 32 + 32 * sections.len();
    if at < table_end {
        return Section::Table;
    }
    sections
        .iter()
        .find(|s| (s.offset..s.offset + s.length).contains(&at))
        .map_or(Section::Padding, |s| s.section)
}

/// Raw single-byte corruption must be rejected, with the error naming the part hit.
fn assert_raw_rejected(good: &[u8], sections: &[SectionInfo], at: usize, bad: &[u8], what: &str) {
    let case = || format!("{what} at byte {at}");
    let e = match read_case(bad, &case) {
        Ok(_) => panic!("corrupt file accepted: {}", case()),
        Err(e) => e,
    };
    assert_located(&e, bad.len(), &case);
    match region(sections, at) {
        Section::Header => {
            if at < 8 {
                assert_eq!(
                    (e.kind.clone(), e.offset),
                    (PackErrorKind::BadMagic, at),
                    "{}",
                    case()
                );
            }
        }
        Section::Table => {
            assert_eq!(e.section, Section::Table, "{}", case());
            assert!(
                matches!(e.kind, PackErrorKind::Checksum { .. }),
                "{e} in {}",
                case()
            );
        }
        Section::Padding => {
            assert_eq!(
                (e.section, e.offset),
                (Section::Padding, at),
                "{e} in {}",
                case()
            );
            assert_eq!(e.kind, PackErrorKind::NonZeroPadding { value: bad[at] });
        }
        s => {
            let info = sections.iter().find(|i| i.section == s).unwrap();
            assert_eq!((e.section, e.offset), (s, info.offset), "{e} in {}", case());
            assert!(
                matches!(e.kind, PackErrorKind::Checksum { .. }),
                "{e} in {}",
                case()
            );
        }
    }
    let _ = good;
}

fn packs() -> Vec<(&'static str, Vec<u8>)> {
    vec![
        (
            "small+uv+lang",
            pack::write(&sample_pack(9, 7, true, 2)).unwrap(),
        ),
        (
            "medium",
            pack::write(&sample_pack(20, 15, false, 3)).unwrap(),
        ),
        ("mediapipe", pack::write(&mediapipe_pack()).unwrap()),
    ]
}

#[test]
fn every_single_bit_flip_of_a_small_pack_is_rejected() {
    let good = pack::write(&sample_pack(9, 7, true, 2)).unwrap();
    let sections = pack::list_sections(&good).unwrap();
    let mut n = 0;
    for at in 0..good.len() {
        for bit in 0..8 {
            let mut bad = good.clone();
            bad[at] ^= 1 << bit;
            assert_raw_rejected(&good, &sections, at, &bad, &format!("flip of bit {bit}"));
            n += 1;
        }
    }
    assert!(n > 10_000, "{n} cases");
}

#[test]
fn every_byte_change_is_rejected_and_located() {
    let mut rng = Rng(0xB17E);
    let mut n = 0;
    for (name, good) in packs() {
        let sections = pack::list_sections(&good).unwrap();
        // Every byte of every pack, three random changes each.
        for at in 0..good.len() {
            for _ in 0..3 {
                let mut bad = good.clone();
                bad[at] ^= 1 + rng.below(255) as u8;
                assert_raw_rejected(&good, &sections, at, &bad, &format!("{name}: byte change"));
                n += 1;
            }
        }
    }
    assert!(n > 20_000, "{n} cases");
}

#[test]
fn every_truncation_and_extension_is_rejected() {
    for (name, good) in packs() {
        for len in 0..good.len() {
            let case = || format!("{name} truncated to {len}");
            let e = read_case(&good[..len], &case).expect_err("truncated file accepted");
            assert_located(&e, len, &case);
            if len >= 32 {
                assert_eq!(
                    e.kind,
                    PackErrorKind::FileSize {
                        header: good.len() as u64,
                        actual: len as u64
                    },
                    "{}",
                    case()
                );
            }
        }
        for extra in 1..=40usize {
            let mut longer = good.clone();
            longer.extend(std::iter::repeat_n(0u8, extra));
            let case = || format!("{name} extended by {extra}");
            let e = read_case(&longer, &case).expect_err("extended file accepted");
            assert_eq!(e.section, Section::Header, "{}", case());
        }
    }
}

/// Values that break naive readers: all-ones, sign bits, the 16-bit boundary, the file length.
fn hostile_u32(rng: &mut Rng, len: usize) -> u32 {
    let v = [
        0,
        1,
        2,
        3,
        0xFFFF_FFFF,
        0xFFFF_FFFE,
        0x8000_0000,
        0x7FFF_FFFF,
        0xFFFF,
        0x1_0000,
        0x1_0001,
        len as u32,
        len as u32 + 1,
        (len / 6) as u32,
        0x7FC0_0000, // a NaN when read as f32
        0xFF80_0000, // -infinity
    ];
    if rng.below(4) == 0 {
        rng.next_u64() as u32
    } else {
        v[rng.below(v.len())]
    }
}

#[test]
fn resealed_mutations_never_panic_and_accepted_files_are_valid() {
    let mut rng = Rng(0x5EA1);
    let (mut ok, mut err, mut total) = (0usize, 0usize, 0usize);
    for (name, good) in packs() {
        let sections = pack::list_sections(&good).unwrap();
        let rounds = if good.len() > 40_000 { 1_000 } else { 2_500 };
        for round in 0..rounds {
            let mut bad = good.clone();
            let what: String;
            match round % 5 {
                // A few random byte changes anywhere after the header.
                0 => {
                    let k = 1 + rng.below(4);
                    for _ in 0..k {
                        let at = 32 + rng.below(bad.len() - 32);
                        bad[at] = rng.next_u64() as u8;
                    }
                    what = format!("{k} byte changes");
                }
                // A hostile 32-bit value in a field position of a section.
                1 | 2 => {
                    let s = &sections[rng.below(sections.len())];
                    if s.length < 4 {
                        continue;
                    }
                    let at = s.offset + 4 * rng.below(s.length / 4);
                    let v = hostile_u32(&mut rng, bad.len());
                    bad[at..at + 4].copy_from_slice(&v.to_le_bytes());
                    what = format!("{:?} u32 at {at} := {v:#x}", s.section);
                }
                // An edited section table entry.
                3 => {
                    let i = rng.below(sections.len());
                    let e = 32 + 32 * i;
                    let field = rng.below(6);
                    match field {
                        0 => {
                            let kinds: [&[u8; 4]; 7] = [
                                b"MESH",
                                b"META",
                                b"LANG",
                                b"RIG_",
                                b"MLIN",
                                b"ZZZZ",
                                b"\0\0\0\0",
                            ];
                            bad[e..e + 4].copy_from_slice(kinds[rng.below(kinds.len())]);
                        }
                        1 => {
                            let f = [0u32, 1, 2, 3, 0x8000_0000][rng.below(5)];
                            bad[e + 4..e + 8].copy_from_slice(&f.to_le_bytes());
                        }
                        2 | 3 => {
                            let at = e + 8 + 8 * (field - 2);
                            let old = u64::from_le_bytes(bad[at..at + 8].try_into().unwrap());
                            let v = match rng.below(8) {
                                0 => old.wrapping_add(1),
                                1 => old.wrapping_sub(1),
                                2 => old.wrapping_add(16),
                                3 => old.wrapping_sub(16),
                                4 => u64::MAX,
                                5 => bad.len() as u64,
                                6 => 0,
                                _ => rng.next_u64() >> rng.below(64),
                            };
                            bad[at..at + 8].copy_from_slice(&v.to_le_bytes());
                        }
                        4 => bad[e + 24] ^= 0x10, // stored checksum (fixed again by reseal)
                        _ => bad[e + 28] = 1,     // reserved
                    }
                    what = format!("table entry {i} field {field}");
                }
                // Section count edits.
                _ => {
                    let c = [0u32, 1, 5, 9, 11, 12, 0xFFFF_FFFF, 0x0800_0000][rng.below(8)];
                    bad[24..28].copy_from_slice(&c.to_le_bytes());
                    what = format!("section count {c}");
                }
            }
            total += 1;
            let case = || format!("{name} round {round}: {what}");
            match check_resealed(&mut bad, &case) {
                None => ok += 1,
                Some(_) => err += 1,
            }
        }
    }
    eprintln!("re-sealed mutations: {total} cases, {ok} accepted (valid), {err} rejected");
    assert!(total > 5_000);
    // Most hostile edits must be caught by the validators behind the checksums; some are
    // legitimately valid (e.g. a changed quantized position), which the fixpoint check covers.
    assert!(err > total / 2, "{err} of {total} rejected");
    assert!(ok > 0);
}

#[test]
fn the_view_agrees_with_the_reader() {
    // Any file the view opens either decodes or fails in a named section, never in the table.
    let mut rng = Rng(77);
    let good = pack::write(&sample_pack(9, 7, true, 2)).unwrap();
    let table_end = 32 + 32 * pack::list_sections(&good).unwrap().len();
    for _ in 0..1_000 {
        let mut bad = good.clone();
        let at = table_end + rng.below(good.len() - table_end);
        bad[at] = rng.next_u64() as u8;
        reseal(&mut bad);
        if let Ok(view) = PackView::open(&bad)
            && let Err(e) = view.decode()
        {
            assert!(
                !matches!(
                    e.section,
                    Section::Header | Section::Table | Section::Padding
                ),
                "{e}"
            );
        }
    }
}

#[test]
fn stream_mutations_never_panic_and_accepted_streams_are_valid() {
    // Hostile bytes inside the range-coded streams, where a checksum is the only thing that
    // would catch them: after re-sealing, the decoders see every kind of garbage.
    let mut rng = Rng(0x57AE);
    let (mut ok, mut total) = (0usize, 0usize);
    for (name, good) in packs() {
        let sections = pack::list_sections(&good).unwrap();
        for s in sections.iter().filter(|s| {
            matches!(
                &s.kind,
                b"INDX" | b"VPOS" | b"VNRM" | b"VTEX" | b"RIG_" | b"SUBM" | b"MLIN"
            )
        }) {
            let header = match &s.kind {
                b"VPOS" => 28,
                b"VTEX" => 20,
                b"VNRM" => 4,
                b"RIG_" => 84,
                _ => 0,
            };
            if s.length <= header {
                continue;
            }
            for round in 0..300 {
                let mut bad = good.clone();
                let k = 1 + rng.below(3);
                for _ in 0..k {
                    let at = s.offset + header + rng.below(s.length - header);
                    bad[at] ^= 1 + rng.below(255) as u8;
                }
                total += 1;
                let kind = String::from_utf8_lossy(&s.kind).into_owned();
                let case = || format!("{name} {kind} round {round}: {k} byte changes");
                match check_resealed(&mut bad, &case) {
                    None => ok += 1,
                    Some(e) => {
                        // The error is in a section (the changed one or one whose stream
                        // depends on it, e.g. the normal corrections on the triangles).
                        assert!(
                            !matches!(
                                e.section,
                                Section::Header | Section::Table | Section::Padding
                            ),
                            "{e} in {}",
                            case()
                        );
                    }
                }
            }
        }
    }
    eprintln!("stream mutations: {total} cases, {ok} accepted (valid)");
    assert!(total > 5_000);
}
