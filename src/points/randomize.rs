//! Randomizations of digital nets, each seeded and reproducible.
//!
//! | kind | what | keeps the t-value |
//! |---|---|---|
//! | [`Randomization::Shift`] | random digital shift: `y_k + e_k mod b` per digit (base 2: XOR of all 64 bits) | yes |
//! | [`Randomization::Owen`] | nested uniform scrambling: digit `k` permuted by a permutation that depends on the digits before it | yes |
//! | [`Randomization::Lms`] | linear matrix scrambling `C'_j = L_j C_j` (L lower triangular, nonzero diagonal), then a digital shift | yes |
//! | [`Randomization::Rotation`] | Cranley–Patterson rotation `x + u mod 1` | not in general |
//!
//! Base-2 Owen scrambling is hash based, in the style of Laine–Karras and
//! Burley ("Practical Hash-based Owen Scrambling", JCGT 2020): on the
//! bit-reversed 64-bit fraction, adding a constant and `x ^= x * even`
//! change each bit by a function of the bits below it only, which after
//! reversing is a flip of each digit decided by the digits above it — a
//! nested scramble of all 64 digits. Other bases draw one random
//! permutation per (dimension, digit, prefix) from a hash.

use crate::error::{Error, Result};
use crate::field::{Digit, Field};
use crate::net::{DigitalNet, GenMatrix};

/// Which randomization.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Randomization {
    /// None: the net itself.
    #[default]
    None,
    /// Random digital shift.
    Shift,
    /// Owen (nested uniform) scrambling.
    Owen,
    /// Linear matrix scrambling plus a digital shift.
    Lms,
    /// Cranley–Patterson rotation.
    Rotation,
}

impl std::str::FromStr for Randomization {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s {
            "none" => Randomization::None,
            "shift" => Randomization::Shift,
            "owen" => Randomization::Owen,
            "lms" => Randomization::Lms,
            "rotation" => Randomization::Rotation,
            other => {
                return Err(Error::invalid(format!(
                    "unknown randomization `{other}`: expected none, shift, owen, lms or rotation"
                )));
            }
        })
    }
}

/// SplitMix64: a fast, well-mixed hash of a 64-bit value.
#[inline]
pub fn mix64(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9e37_79b9_7f4a_7c15);
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Base-2 nested scramble of a 64-bit fraction with a per-dimension seed.
#[inline]
pub fn owen_scramble_base2(fraction: u64, seed: u64) -> u64 {
    let mut x = fraction.reverse_bits();
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c_d3a9_1e02);
    x ^= x.wrapping_mul(0xb82f_1e52_7c4b_a4d6);
    x ^= x.wrapping_mul(0xc7af_e638_9a6d_55e4);
    x ^= x.wrapping_mul(0x8d22_f6e6_1c3f_0b5a);
    x ^= (x ^ seed.rotate_left(17)).wrapping_mul(0x2c1b_3c6d_5e7f_8a92) & !1;
    x.reverse_bits()
}

/// Per-dimension randomization state, drawn from `(seed, dimension)`.
#[derive(Clone, Debug)]
pub struct Randomizer {
    kind: Randomization,
    field: Field,
    /// Per dimension: a 64-bit word (base-2 shift mask, rotation offset, Owen seed).
    words: Vec<u64>,
    /// Per dimension: digit shifts (other bases).
    digit_shifts: Vec<Vec<Digit>>,
}

impl Randomizer {
    /// The randomization of the `n_dims` dimensions of a net in `field`
    /// with `n_rows` digits.
    pub fn new(kind: Randomization, field: Field, n_rows: usize, n_dims: usize, seed: u64) -> Self {
        let words: Vec<u64> = (0..n_dims as u64)
            .map(|d| mix64(seed ^ mix64(d ^ 0x5ca1_ab1e)))
            .collect();
        let digit_shifts = words
            .iter()
            .map(|&w| {
                (0..n_rows as u64)
                    .map(|k| field.reduce(mix64(w ^ k)))
                    .collect()
            })
            .collect();
        Randomizer {
            kind,
            field,
            words,
            digit_shifts,
        }
    }

    /// Randomize the fraction `floor(x · 2^64)` of dimension `dim` (base 2,
    /// or rotation in any base).
    #[inline]
    pub fn apply_fraction(&self, dim: usize, x: u64) -> u64 {
        let w = self.words[dim];
        match self.kind {
            Randomization::None => x,
            Randomization::Shift | Randomization::Lms => x ^ w,
            Randomization::Owen => owen_scramble_base2(x, w),
            Randomization::Rotation => x.wrapping_add(w),
        }
    }

    /// Randomize the digits of one coordinate of dimension `dim` (bases
    /// other than 2; rotation is done on the fraction instead).
    pub fn apply_digits(&self, dim: usize, y: &mut [Digit]) {
        let f = self.field;
        match self.kind {
            Randomization::None | Randomization::Rotation => {}
            Randomization::Shift | Randomization::Lms => {
                for (d, &e) in y.iter_mut().zip(&self.digit_shifts[dim]) {
                    *d = f.add(*d, e);
                }
            }
            Randomization::Owen => {
                let b = f.base();
                let mut prefix = self.words[dim];
                for d in y.iter_mut() {
                    // The permutation of this digit depends on the digits before it.
                    let mut h = mix64(prefix);
                    let mut perm: Vec<Digit> = (0..b).collect();
                    for i in (1..b as usize).rev() {
                        h = mix64(h);
                        perm.swap(i, (h % (i as u64 + 1)) as usize);
                    }
                    let orig = *d;
                    *d = perm[orig as usize];
                    prefix = mix64(prefix ^ (orig as u64 + 1).wrapping_mul(0x9e37_79b9));
                }
            }
        }
    }

    /// The kind.
    pub fn kind(&self) -> Randomization {
        self.kind
    }
}

/// Linear matrix scrambling: `C'_j = L_j · C_j` with `L_j` a random lower
/// triangular r x r matrix with nonzero diagonal (the digital shift of LMS
/// is applied to points by [`Randomizer`]). A digital net again, with the
/// same t-value of every projection.
pub fn linear_scramble(net: &DigitalNet, seed: u64) -> Result<DigitalNet> {
    let f = net.field();
    let r = net.n_rows();
    let mut out = Vec::with_capacity(net.n_dims());
    for (j, c) in net.matrices().iter().enumerate() {
        let mut h = mix64(seed ^ mix64(j as u64 ^ 0x1a5));
        let mut l = vec![vec![0 as Digit; r]; r];
        for (k, row) in l.iter_mut().enumerate() {
            for (i, v) in row.iter_mut().enumerate().take(k + 1) {
                h = mix64(h);
                *v = if i == k {
                    1 + (h % (f.base() as u64 - 1)) as Digit
                } else {
                    f.reduce(h)
                };
            }
        }
        let mut m = GenMatrix::zeros(f, r, c.n_cols())?;
        for col in 0..c.n_cols() {
            let y = c.column_digits(col);
            for (k, row) in l.iter().enumerate() {
                m.set(k, col, f.dot(&row[..=k], &y[..=k]));
            }
        }
        out.push(m);
    }
    DigitalNet::new(out)
}
