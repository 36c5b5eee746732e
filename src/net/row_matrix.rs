//! The square matrices the solver works on: the first m rows and columns
//! of a generator matrix, held as the solver reads them.

use std::borrow::Cow;

use super::GenMatrix;
use crate::field::bits::{combine, low_bits};
use crate::field::{Digit, Field};

/// The first m rows and columns of one matrix. Base 2 keeps each row as a
/// mask (bit c = column c, the row-mask packing of [`crate::field::bits`]),
/// other bases keep the digits row-major (`d[i * m + c]`). Row 0 is the
/// most significant output digit, as in [`GenMatrix`].
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RowMatrix {
    /// Base 2: row i as a mask of its m columns.
    Binary(Vec<u64>),
    /// Other bases: the m x m digits, row-major.
    Digits(Vec<Digit>),
}

impl RowMatrix {
    /// The first `m` rows and columns of `c`.
    pub fn of(c: &GenMatrix, m: usize) -> RowMatrix {
        if c.field().is_binary() {
            RowMatrix::Binary((0..m).map(|i| c.row_mask(i) & low_bits(m)).collect())
        } else {
            let mut d = Vec::with_capacity(m * m);
            for i in 0..m {
                d.extend((0..m).map(|col| c.get(i, col)));
            }
            RowMatrix::Digits(d)
        }
    }

    /// As an m x m [`GenMatrix`] over `field`.
    ///
    /// # Errors
    /// When `m` is over [`crate::limits::MAX_COLS`].
    pub fn to_matrix(&self, field: Field, m: usize) -> crate::Result<GenMatrix> {
        let mut c = GenMatrix::zeros(field, m, m)?;
        let d = self.digits(m);
        for i in 0..m {
            for col in 0..m {
                c.set(i, col, d[i * m + col]);
            }
        }
        Ok(c)
    }

    /// The m x m identity.
    pub fn identity(field: Field, m: usize) -> RowMatrix {
        if field.is_binary() {
            RowMatrix::Binary((0..m).map(|i| 1u64 << i).collect())
        } else {
            let mut d = vec![0; m * m];
            for i in 0..m {
                d[i * m + i] = 1;
            }
            RowMatrix::Digits(d)
        }
    }

    /// A random unit upper-triangular m x m matrix: every entry above the
    /// diagonal drawn from `next_u64` (base 2: one draw per row).
    pub fn random_unit_upper(
        field: Field,
        m: usize,
        next_u64: &mut dyn FnMut() -> u64,
    ) -> RowMatrix {
        if field.is_binary() {
            RowMatrix::Binary(
                (0..m)
                    .map(|i| (1u64 << i) | (next_u64() & !low_bits(i + 1) & low_bits(m)))
                    .collect(),
            )
        } else {
            let mut d = vec![0; m * m];
            for i in 0..m {
                d[i * m + i] = 1;
                for c in i + 1..m {
                    d[i * m + c] = field.reduce(next_u64());
                }
            }
            RowMatrix::Digits(d)
        }
    }

    /// The digits row-major (`d[i * m + c]`), whichever way they are held.
    pub fn digits(&self, m: usize) -> Cow<'_, [Digit]> {
        match self {
            RowMatrix::Digits(d) => Cow::Borrowed(d),
            RowMatrix::Binary(r) => Cow::Owned(
                (0..m * m)
                    .map(|x| ((r[x / m] >> (x % m)) & 1) as Digit)
                    .collect(),
            ),
        }
    }

    /// Base 2: the rows as masks of their m columns, whichever way they
    /// are held (digits are taken mod 2).
    pub fn masks(&self, m: usize) -> Cow<'_, [u64]> {
        match self {
            RowMatrix::Binary(r) => Cow::Borrowed(r),
            RowMatrix::Digits(d) => Cow::Owned(
                (0..m)
                    .map(|i| (0..m).fold(0u64, |a, c| a | (u64::from(d[i * m + c] & 1) << c)))
                    .collect(),
            ),
        }
    }

    /// The columns as masks of their m rows (bit i = row i), base 2.
    pub fn column_masks(&self, m: usize) -> Vec<u64> {
        let r = self.masks(m);
        (0..m)
            .map(|c| (0..m).fold(0u64, |a, i| a | (((r[i] >> c) & 1) << i)))
            .collect()
    }

    /// Several matrices' rows in one form for `field`: masks when the field
    /// is base 2, digits otherwise, whichever way each is held.
    pub fn gather<'a>(field: Field, m: usize, ms: &[&'a RowMatrix]) -> RowSet<'a> {
        if field.is_binary() {
            RowSet::Binary(ms.iter().map(|x| x.masks(m)).collect())
        } else {
            RowSet::Digits(ms.iter().map(|x| x.digits(m)).collect())
        }
    }

    /// `self · other` over `field` for m x m matrices: the GF(2) product of
    /// row masks ([`combine`]) when both are base 2, else rows of digits.
    pub fn product(&self, field: Field, m: usize, other: &RowMatrix) -> RowMatrix {
        if let (RowMatrix::Binary(a), RowMatrix::Binary(b)) = (self, other) {
            return RowMatrix::Binary(a.iter().map(|&row| combine(row, b)).collect());
        }
        let (a, b) = (self.digits(m), other.digits(m));
        let mut out = vec![0; m * m];
        for i in 0..m {
            for l in 0..m {
                let x = a[i * m + l];
                if x != 0 {
                    field.axpy(&mut out[i * m..(i + 1) * m], x, &b[l * m..(l + 1) * m]);
                }
            }
        }
        RowMatrix::Digits(out)
    }
}

/// Rows of several matrices in the form their field's code reads
/// ([`RowMatrix::gather`]).
pub enum RowSet<'a> {
    /// Base 2: each matrix's rows as masks.
    Binary(Vec<Cow<'a, [u64]>>),
    /// Other bases: each matrix's digits, row-major.
    Digits(Vec<Cow<'a, [Digit]>>),
}

impl RowSet<'_> {
    /// Base 2: the masks as slices (empty in another base).
    pub fn masks(&self) -> Vec<&[u64]> {
        match self {
            RowSet::Binary(v) => v.iter().map(|x| x.as_ref()).collect(),
            RowSet::Digits(_) => Vec::new(),
        }
    }

    /// Other bases: the digits as slices (empty in base 2).
    pub fn digits(&self) -> Vec<&[Digit]> {
        match self {
            RowSet::Digits(v) => v.iter().map(|x| x.as_ref()).collect(),
            RowSet::Binary(_) => Vec::new(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The product entry by entry from the definition, on GenMatrix.
    fn product_by_definition(f: Field, a: &GenMatrix, b: &GenMatrix, m: usize) -> GenMatrix {
        let mut c = GenMatrix::zeros(f, m, m).unwrap();
        for i in 0..m {
            for j in 0..m {
                let v = (0..m).fold(0, |acc, l| f.mul_add(a.get(i, l), b.get(l, j), acc));
                c.set(i, j, v);
            }
        }
        c
    }

    #[test]
    fn products_and_round_trips_agree_with_the_definition() {
        let mut state = 0x2545_f491_4f6c_dd1du64;
        let mut next = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for (b, m) in [(2u64, 1usize), (2, 7), (2, 64), (3, 5), (7, 4)] {
            let f = Field::new(b).unwrap();
            let x = RowMatrix::random_unit_upper(f, m, &mut next);
            let y = RowMatrix::random_unit_upper(f, m, &mut next);
            let (xm, ym) = (x.to_matrix(f, m).unwrap(), y.to_matrix(f, m).unwrap());
            assert_eq!(RowMatrix::of(&xm, m), x, "round trip, base {b}, m = {m}");
            for i in 0..m {
                assert_eq!(xm.get(i, i), 1);
                assert!((0..i).all(|c| xm.get(i, c) == 0), "unit upper triangular");
            }
            let want = product_by_definition(f, &xm, &ym, m);
            assert_eq!(
                x.product(f, m, &y).to_matrix(f, m).unwrap(),
                want,
                "base {b}, m = {m}"
            );
            assert_eq!(x.product(f, m, &RowMatrix::identity(f, m)), x);
            // Held either way, the same entries.
            if b == 2 {
                let xd = RowMatrix::Digits(x.digits(m).into_owned());
                assert_eq!(xd.masks(m), x.masks(m));
                let cols = x.column_masks(m);
                assert!(
                    (0..m).all(|c| (0..m).all(|i| ((cols[c] >> i) & 1) as Digit == xm.get(i, c)))
                );
            }
            // A base-2 matrix held as digits multiplies the same.
            let xd = RowMatrix::Digits(x.digits(m).into_owned());
            assert_eq!(
                xd.product(f, m, &y).digits(m),
                x.product(f, m, &y).digits(m)
            );
        }
    }
}
