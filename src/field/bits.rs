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

/// The GF(2) product of a row vector and a matrix: the XOR of the rows
/// `rows[l]` for every bit `l` set in `bits` (bits past `rows` must be
/// clear). With `rows` the rows of B as masks, `combine(a_i, rows)` is row
/// i of A · B; the solver's products all go through here.
#[inline]
pub fn combine(bits: u64, rows: &[u64]) -> u64 {
    let mut out = 0u64;
    let mut rest = bits;
    while rest != 0 {
        out ^= rows[rest.trailing_zeros() as usize];
        rest &= rest - 1;
    }
    out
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

    #[test]
    fn combine_is_the_gf2_product() {
        // A · B entry by entry: (A B)[i][j] = parity of row i of A and
        // column j of B.
        let b = [0b0110u64, 0b1011, 0b0001, 0b1110];
        for a in 0u64..16 {
            let got = combine(a, &b);
            for j in 0..4 {
                let col: u64 = (0..4).map(|l| ((b[l] >> j) & 1) << l).sum();
                assert_eq!(
                    (got >> j) & 1,
                    u64::from(parity(a & col)),
                    "a = {a:#b}, j = {j}"
                );
            }
        }
        assert_eq!(combine(0, &[]), 0);
    }
}
