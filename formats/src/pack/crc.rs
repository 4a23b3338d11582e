//! CRC-32C (Castagnoli), the checksum of the head pack's section table and sections.
//!
//! Parameters (the "CRC-32/ISCSI" of the CRC catalogue): polynomial 0x1EDC6F41 (reflected
//! 0x82F63B78), initial value 0xFFFFFFFF, input and output reflected, final XOR 0xFFFFFFFF.
//! Check value: `crc32c(b"123456789") == 0xE3069283`.
//!
//! It detects every error burst up to 32 bits long, so every single-byte change of a checksummed
//! range is caught. Implemented here (byte-wise table, built at compile time) to keep the crate
//! free of dependencies.

/// The reflected Castagnoli polynomial.
const POLY_REFLECTED: u32 = 0x82F6_3B78;

/// Byte-wise lookup table: `TABLE[b]` is the CRC register after shifting byte `b` through.
const TABLE: [u32; 256] = build_table();

const fn build_table() -> [u32; 256] {
    let mut table = [0u32; 256];
    let mut b = 0;
    while b < 256 {
        let mut c = b as u32;
        let mut bit = 0;
        while bit < 8 {
            c = if c & 1 != 0 {
                (c >> 1) ^ POLY_REFLECTED
            } else {
                c >> 1
            };
            bit += 1;
        }
        table[b] = c;
        b += 1;
    }
    table
}

/// An incremental CRC-32C computation (for checksums over several byte ranges).
#[derive(Clone, Copy, Debug)]
pub struct Crc32c {
    state: u32,
}

impl Default for Crc32c {
    fn default() -> Self {
        Self::new()
    }
}

impl Crc32c {
    /// A fresh computation (register = 0xFFFFFFFF).
    pub const fn new() -> Self {
        Crc32c { state: 0xFFFF_FFFF }
    }

    /// Feeds `bytes`. Cost: one table look-up per byte.
    pub fn update(&mut self, bytes: &[u8]) {
        let mut c = self.state;
        for &b in bytes {
            c = TABLE[((c ^ b as u32) & 0xFF) as usize] ^ (c >> 8);
        }
        self.state = c;
    }

    /// The checksum of everything fed so far.
    pub const fn finish(self) -> u32 {
        self.state ^ 0xFFFF_FFFF
    }
}

/// CRC-32C of `bytes` (see the module documentation for the parameters).
pub fn crc32c(bytes: &[u8]) -> u32 {
    let mut c = Crc32c::new();
    c.update(bytes);
    c.finish()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn check_value() {
        assert_eq!(crc32c(b"123456789"), 0xE306_9283);
        assert_eq!(crc32c(b""), 0);
        // RFC 3720 B.4: 32 bytes of zeros.
        assert_eq!(crc32c(&[0u8; 32]), 0x8A91_36AA);
        assert_eq!(crc32c(&[0xFFu8; 32]), 0x62A8_AB43);
    }

    #[test]
    fn incremental_matches_one_shot() {
        let data: alloc::vec::Vec<u8> = (0..1000u32).map(|i| (i * 7 + 3) as u8).collect();
        let mut c = Crc32c::new();
        c.update(&data[..333]);
        c.update(&data[333..]);
        assert_eq!(c.finish(), crc32c(&data));
    }
}
