//! Base-2 bit packing.
//!
//! Two packings are used, each named where it appears:
//! - a **row mask**: bit `c` is the entry in column `c` (least significant
//!   bit = column 0 = the least significant index digit). Rows of a matrix
//!   restricted to its first `k` columns are `mask & low_bits(k)`.
//! - an **MSB column** (`_msb`): the column of a matrix as a `u64` whose
//!   bit 63 is row 0, the most significant output digit (pbrt's and the
//!   dnet convention, left-aligned in 64 bits). XOR of such columns is
//!   directly `floor(x · 2^64)`.

/// The mask of the `k` lowest bits (`k <= 64`).
#[inline]
pub fn low_bits(k: usize) -> u64 {
    debug_assert!(k <= 64);
    if k >= 64 { u64::MAX } else { (1u64 << k) - 1 }
}

/// Parity of the set bits: the GF(2) dot product of two masks is
/// `parity(a & b)`.
#[inline]
pub fn parity(x: u64) -> u32 {
    x.count_ones() & 1
}

/// The mask of the `r` highest bits (`r <= 64`): the rows `0..r` of an MSB
/// column.
#[inline]
pub fn high_bits(r: usize) -> u64 {
    debug_assert!(r <= 64);
    if r == 0 { 0 } else { u64::MAX << (64 - r) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn masks_have_the_right_popcount() {
        for k in 0..=64 {
            assert_eq!(low_bits(k).count_ones() as usize, k);
            assert_eq!(high_bits(k).count_ones() as usize, k);
            assert_eq!(high_bits(k).leading_ones() as usize, k);
        }
        assert_eq!(parity(0b1011), 1);
        assert_eq!(parity(0b1001), 0);
    }
}
