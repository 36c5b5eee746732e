//! Conversions of exact fractions to floats, truncating (never rounding
//! up), so every float is the largest one not above the exact value and is
//! below 1.0.

/// The largest `f64` not above `x / 2^64`.
#[inline]
pub fn fraction_to_f64(x: u64) -> f64 {
    // Keep the top 53 significant bits; the rest would round.
    let significant = 64 - x.leading_zeros();
    let kept = if significant > 53 {
        x & !((1u64 << (significant - 53)) - 1)
    } else {
        x
    };
    kept as f64 * f64::from_bits(0x3bf0_0000_0000_0000) // 2^-64, exact
}

/// The largest `f32` not above `x / 2^64`.
#[inline]
pub fn fraction_to_f32(x: u64) -> f32 {
    let significant = 64 - x.leading_zeros();
    let kept = if significant > 24 {
        x & !((1u64 << (significant - 24)) - 1)
    } else {
        x
    };
    kept as f32 * f32::from_bits(0x1f80_0000) // 2^-64, exact
}

/// An `f64`'s bits with its mantissa cut to the top 24 significant bits
/// (the low 29 of its 52 cleared): an `f32` holds the value exactly.
/// [`u32_to_f32`] and the Owen kernels' vector conversions use it.
pub(super) const KEEP_F32_BITS: u64 = !((1 << 29) - 1);

/// The largest `f32` not above `x / 2^32` (branch-free, vectorizes): the
/// exact `f64` of `x` with its low mantissa bits cleared is representable
/// as an `f32`. (Clearing the low bits of `x` itself and converting the
/// integer is as exact, and was measured slower here: 1.5–1.7x in random
/// access and up to 2x in fills, where the `f64` route vectorizes better.)
#[inline]
pub fn u32_to_f32(x: u32) -> f32 {
    let wide = f64::from_bits((x as f64).to_bits() & KEEP_F32_BITS);
    wide as f32 * f32::from_bits(0x2f80_0000) // 2^-32, exact
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn u32_to_f32_is_the_integer_truncation_and_the_64_digit_one() {
        // Every bit length, its extremes and a spread of values between.
        let mut xs: Vec<u32> = vec![0, 1, u32::MAX];
        for len in 1..=32u32 {
            let lo = 1u32 << (len - 1);
            let hi = if len == 32 {
                u32::MAX
            } else {
                (1u32 << len) - 1
            };
            xs.extend([lo, lo + 1, hi, hi - 1, lo | (lo >> 1), hi & !1]);
            let mut z = len as u64 * 0x9e37_79b9_7f4a_7c15;
            for _ in 0..4096 {
                z = z
                    .wrapping_mul(6364136223846793005)
                    .wrapping_add(1442695040888963407);
                xs.push(lo | ((z >> 33) as u32 & (hi ^ lo)));
            }
        }
        for x in xs {
            // Independently: clear the bits below the top 24, convert.
            let len = 32 - x.leading_zeros();
            let y = if len > 24 {
                x >> (len - 24) << (len - 24)
            } else {
                x
            };
            let integer_route = y as f32 * 2f32.powi(-32);
            assert_eq!(u32_to_f32(x).to_bits(), integer_route.to_bits(), "{x:#x}");
            let from_64 = fraction_to_f32((x as u64) << 32);
            assert_eq!(u32_to_f32(x).to_bits(), from_64.to_bits(), "{x:#x}");
        }
    }

    #[test]
    fn powers_of_two_in_the_constants() {
        assert_eq!(f64::from_bits(0x3bf0_0000_0000_0000), 2f64.powi(-64));
        assert_eq!(f32::from_bits(0x1f80_0000), 2f32.powi(-64));
        assert_eq!(f32::from_bits(0x2f80_0000), 2f32.powi(-32));
    }

    #[test]
    fn extremes_stay_below_one() {
        assert!(fraction_to_f64(u64::MAX) < 1.0);
        assert!(fraction_to_f32(u64::MAX) < 1.0);
        assert!(u32_to_f32(u32::MAX) < 1.0);
        assert_eq!(fraction_to_f64(0), 0.0);
        assert_eq!(fraction_to_f64(1 << 63), 0.5);
        assert_eq!(u32_to_f32(1), 2f32.powi(-32));
    }
}
