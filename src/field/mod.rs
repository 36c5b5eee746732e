//! Arithmetic in GF(b) for a prime base b.
//!
//! Every digit of a generator matrix or of a point is a [`Digit`], and every
//! operation on digits goes through a [`Field`]: code elsewhere never writes
//! `% base`. Prime powers (4, 8, 9) would change only this module.
//!
//! Base 2 has a bit-packed representation as well: a row or a column of at
//! most 64 entries is one `u64` (see [`bits`]); `linalg` and `verify` use it.

pub mod bits;

use crate::error::{Error, Result};

/// One element of GF(b), always in `0..b`.
pub type Digit = u32;

/// The prime field GF(b).
///
/// Limits: `b` is a prime from 2 to [`Field::MAX_BASE`] = 65521 (so that a
/// product of two digits fits a `u32`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Field {
    base: u32,
    /// `u64::MAX / base + 1`: reduction by two multiplications instead of a
    /// division (Lemire, Kaser and Kurz, "Faster remainder by direct
    /// computation", 2019), exact for every `u32`.
    magic: u64,
}

/// True when `n` is a prime (trial division; `n` is small here).
pub fn is_prime(n: u64) -> bool {
    if n < 2 {
        return false;
    }
    let mut d = 2u64;
    while d <= n / d {
        if n.is_multiple_of(d) {
            return false;
        }
        d += 1;
    }
    true
}

impl Field {
    /// Largest base accepted.
    pub const MAX_BASE: u32 = 65521;

    /// GF(2).
    pub const BINARY: Field = Field {
        base: 2,
        magic: u64::MAX / 2 + 1,
    };

    /// The field with `base` elements.
    ///
    /// # Errors
    /// [`Error::Input`] when `base` is not a prime in `2..=MAX_BASE`.
    pub fn new(base: u64) -> Result<Field> {
        if base > Self::MAX_BASE as u64 {
            return Err(Error::invalid(format!(
                "base {base} is out of range: expected a prime from 2 to {}",
                Self::MAX_BASE
            )));
        }
        if !is_prime(base) {
            return Err(Error::invalid(format!(
                "base {base} is not a prime: expected a prime from 2 to {} (prime powers are not supported yet)",
                Self::MAX_BASE
            )));
        }
        Ok(Field {
            base: base as u32,
            magic: u64::MAX / base + 1,
        })
    }

    /// The number of elements b.
    #[inline]
    pub fn base(self) -> u32 {
        self.base
    }

    /// True for GF(2), which has bit-packed fast paths.
    #[inline]
    pub fn is_binary(self) -> bool {
        self.base == 2
    }

    /// `a + b`.
    #[inline]
    pub fn add(self, a: Digit, b: Digit) -> Digit {
        debug_assert!(a < self.base && b < self.base);
        let s = a + b;
        if s >= self.base { s - self.base } else { s }
    }

    /// `a - b`.
    #[inline]
    pub fn sub(self, a: Digit, b: Digit) -> Digit {
        debug_assert!(a < self.base && b < self.base);
        if a >= b { a - b } else { a + self.base - b }
    }

    /// `-a`.
    #[inline]
    pub fn neg(self, a: Digit) -> Digit {
        debug_assert!(a < self.base);
        if a == 0 { 0 } else { self.base - a }
    }

    /// `x mod b` for any `u32` x.
    #[inline]
    fn rem32(self, x: u32) -> Digit {
        let low = self.magic.wrapping_mul(x as u64);
        ((low as u128 * self.base as u128) >> 64) as Digit
    }

    /// `a · b`.
    #[inline]
    pub fn mul(self, a: Digit, b: Digit) -> Digit {
        debug_assert!(a < self.base && b < self.base);
        self.rem32(a * b)
    }

    /// `a · b + c` (all digits: below b <= 65521, so it fits a `u32`).
    #[inline]
    pub fn mul_add(self, a: Digit, b: Digit, c: Digit) -> Digit {
        debug_assert!(a < self.base && b < self.base && c < self.base);
        self.rem32(a * b + c)
    }

    /// The multiplicative inverse of `a`, or `None` for `a = 0`.
    pub fn inv(self, a: Digit) -> Option<Digit> {
        debug_assert!(a < self.base);
        if a == 0 {
            return None;
        }
        // Extended Euclid on (a, p).
        let (mut r0, mut r1) = (self.base as i64, a as i64);
        let (mut t0, mut t1) = (0i64, 1i64);
        while r1 != 0 {
            let q = r0 / r1;
            (r0, r1) = (r1, r0 - q * r1);
            (t0, t1) = (t1, t0 - q * t1);
        }
        debug_assert_eq!(r0, 1);
        Some(t0.rem_euclid(self.base as i64) as Digit)
    }

    /// `a^e`.
    pub fn pow(self, a: Digit, mut e: u64) -> Digit {
        let mut result = 1 % self.base;
        let mut x = a;
        while e > 0 {
            if e & 1 == 1 {
                result = self.mul(result, x);
            }
            x = self.mul(x, x);
            e >>= 1;
        }
        result
    }

    /// Reduce any integer into the field.
    #[inline]
    pub fn reduce(self, a: u64) -> Digit {
        (a % self.base as u64) as Digit
    }

    /// `dst += factor · src`, entry by entry.
    #[inline]
    pub fn axpy(self, dst: &mut [Digit], factor: Digit, src: &[Digit]) {
        debug_assert_eq!(dst.len(), src.len());
        if factor == 0 {
            return;
        }
        for (d, &s) in dst.iter_mut().zip(src) {
            *d = self.mul_add(factor, s, *d);
        }
    }

    /// `v *= factor`, entry by entry.
    #[inline]
    pub fn scale(self, v: &mut [Digit], factor: Digit) {
        for d in v.iter_mut() {
            *d = self.mul(*d, factor);
        }
    }

    /// The dot product of two digit vectors.
    pub fn dot(self, a: &[Digit], b: &[Digit]) -> Digit {
        debug_assert_eq!(a.len(), b.len());
        let p = self.base as u64;
        let mut acc = 0u64;
        for (&x, &y) in a.iter().zip(b) {
            acc = (acc + x as u64 * y as u64) % p;
        }
        acc as Digit
    }

    /// The largest digit count `r` with `b^r <= 2^64`: how many digits of a
    /// coordinate fit one `u64` exactly (64 for base 2, 40 for base 3).
    pub fn max_digits(self) -> usize {
        let mut r = 0usize;
        let mut pow: u128 = 1;
        while pow * self.base as u128 <= 1u128 << 64 {
            pow *= self.base as u128;
            r += 1;
        }
        r
    }

    /// `b^k` as `u128`, or `None` when it exceeds `2^64`.
    pub fn pow_count(self, k: usize) -> Option<u128> {
        let mut pow: u128 = 1;
        for _ in 0..k {
            pow = pow.checked_mul(self.base as u128)?;
            if pow > 1u128 << 64 {
                return None;
            }
        }
        Some(pow)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rejects_non_primes_and_out_of_range() {
        for b in [0u64, 1, 4, 6, 8, 9, 15, 255, 65535, 65537, 1 << 40] {
            assert!(Field::new(b).is_err(), "base {b} accepted");
        }
        for b in [2u64, 3, 5, 7, 251, 257, 65521] {
            assert!(Field::new(b).is_ok(), "base {b} rejected");
        }
    }

    #[test]
    fn inverse_times_value_is_one_in_every_small_field() {
        for b in (2..=251u64).filter(|&b| is_prime(b)) {
            let f = Field::new(b).unwrap();
            assert_eq!(f.inv(0), None);
            for a in 1..f.base() {
                assert_eq!(f.mul(a, f.inv(a).unwrap()), 1, "base {b}, a = {a}");
                assert_eq!(f.add(a, f.neg(a)), 0);
                assert_eq!(f.pow(a, b - 1), 1, "Fermat fails for {a} mod {b}");
            }
        }
    }

    #[test]
    fn max_digits_are_the_largest_exact_power() {
        assert_eq!(Field::BINARY.max_digits(), 64);
        assert_eq!(Field::new(3).unwrap().max_digits(), 40);
        assert_eq!(Field::new(251).unwrap().max_digits(), 8);
        let f = Field::new(5).unwrap();
        let r = f.max_digits();
        assert!(f.pow_count(r).is_some() && f.pow_count(r + 1).is_none());
    }
}
