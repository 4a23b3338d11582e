//! The variable-length codes of head pack v1 (SPEC.md §5.5 and §5.8): LEB128 varints, the
//! nibble index code of `INDX` and the flagged records of `RIG_`. Encoders here; the decoders
//! live in the reader, next to its error reporting, and follow the same definitions.

use alloc::vec::Vec;

/// Slots of the recent-vertex FIFO of the index code (codes 1..=12).
pub const FIFO_LEN: usize = 12;
/// Index code: the next new vertex (`high water`).
pub const CODE_NEW: u8 = 0;
/// Index code: `anchor + 1`.
pub const CODE_NEXT: u8 = 13;
/// Index code: `anchor - 1`.
pub const CODE_PREV: u8 = 14;
/// Index code: a varint `zigzag(index - anchor)` follows.
pub const CODE_ESCAPE: u8 = 15;

/// Rig record flag bits, in field order.
pub const RIG_UPPER: u8 = 1;
/// Lower-lip factor present.
pub const RIG_LOWER: u8 = 2;
/// Corner blend present.
pub const RIG_CORNER: u8 = 4;
/// Jaw weight present.
pub const RIG_JAW: u8 = 8;
/// Side present.
pub const RIG_SIDE: u8 = 16;
/// Bits of the record head that hold the flags.
pub const RIG_FLAG_BITS: u32 = 5;

/// Appends `v` as unsigned LEB128 (7 bits per byte, least significant group first, high bit
/// set on every byte but the last; the shortest form).
pub fn put_varint(out: &mut Vec<u8>, mut v: u64) {
    while v >= 0x80 {
        out.push((v as u8 & 0x7F) | 0x80);
        v >>= 7;
    }
    out.push(v as u8);
}

/// Zigzag: 0, -1, 1, -2, ... → 0, 1, 2, 3, ...
pub fn zigzag(d: i64) -> u64 {
    ((d << 1) ^ (d >> 63)) as u64
}

/// Inverse of [`zigzag`].
pub fn unzigzag(v: u64) -> i64 {
    ((v >> 1) as i64) ^ -((v & 1) as i64)
}

/// The state both sides of the index code keep per sub-mesh.
pub struct IndexState {
    /// One past the largest index so far (starts at the sub-mesh's first vertex).
    pub high: u64,
    /// The last index coded with 13, 14 or 15 (starts at the first vertex).
    pub anchor: u64,
    /// Recent vertices, most recent first (at most [`FIFO_LEN`]).
    pub fifo: [u64; FIFO_LEN],
    /// Number of filled FIFO slots.
    pub filled: usize,
}

impl IndexState {
    /// The state at the start of a sub-mesh whose first vertex is `first`.
    pub fn new(first: u64) -> Self {
        IndexState {
            high: first,
            anchor: first,
            fifo: [0; FIFO_LEN],
            filled: 0,
        }
    }

    fn push(&mut self, i: u64) {
        self.fifo.copy_within(0..FIFO_LEN - 1, 1);
        self.fifo[0] = i;
        self.filled = (self.filled + 1).min(FIFO_LEN);
    }

    /// Updates the state after index `i` was coded with `code` (SPEC.md §5.5).
    pub fn update(&mut self, code: u8, i: u64) {
        match code {
            CODE_NEW => self.push(i),
            1..=12 => {}
            _ => {
                self.anchor = i;
                self.push(i);
            }
        }
        self.high = self.high.max(i + 1);
    }

    /// The code the writer chooses for `i`: the first that applies of new, FIFO slot (lowest),
    /// anchor + 1, anchor - 1, escape.
    pub fn choose(&self, i: u64) -> u8 {
        if i == self.high {
            return CODE_NEW;
        }
        if let Some(k) = self.fifo[..self.filled].iter().position(|&f| f == i) {
            return 1 + k as u8;
        }
        if i == self.anchor + 1 {
            CODE_NEXT
        } else if i.checked_add(1) == Some(self.anchor) {
            CODE_PREV
        } else {
            CODE_ESCAPE
        }
    }
}

/// Encodes the indices of one sub-mesh (values already validated to lie in its range).
pub fn encode_indices(out: &mut Vec<u8>, first_vertex: u32, indices: &[u32]) {
    let mut st = IndexState::new(first_vertex as u64);
    for pair in indices.chunks(2) {
        let mut byte = 0u8;
        let mut escapes: [Option<i64>; 2] = [None, None];
        for (k, &i) in pair.iter().enumerate() {
            let i = i as u64;
            let code = st.choose(i);
            if code == CODE_ESCAPE {
                escapes[k] = Some(i as i64 - st.anchor as i64);
            }
            byte |= code << (4 * k);
            st.update(code, i);
        }
        out.push(byte);
        for d in escapes.into_iter().flatten() {
            put_varint(out, zigzag(d));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn varints_and_zigzag() {
        let mut b = Vec::new();
        put_varint(&mut b, 0);
        put_varint(&mut b, 127);
        put_varint(&mut b, 128);
        put_varint(&mut b, 300);
        assert_eq!(b, [0, 0x7F, 0x80, 0x01, 0xAC, 0x02]);
        for d in [0i64, -1, 1, -2, 2, i32::MAX as i64, -(u32::MAX as i64)] {
            assert_eq!(unzigzag(zigzag(d)), d);
        }
        assert_eq!([zigzag(0), zigzag(-1), zigzag(1), zigzag(-2)], [0, 1, 2, 3]);
    }

    #[test]
    fn a_strip_of_quads_takes_about_half_a_byte_per_index() {
        // Two rows of 101 vertices, 100 quads as two triangles each.
        let mut idx = Vec::new();
        for i in 0..100u32 {
            let (a, b, c, d) = (i, i + 1, i + 101, i + 102);
            idx.extend_from_slice(&[a, b, d, a, d, c]);
        }
        let mut out = Vec::new();
        encode_indices(&mut out, 0, &idx);
        assert!(out.len() <= idx.len() / 2 + 8, "{} bytes", out.len());
    }
}
