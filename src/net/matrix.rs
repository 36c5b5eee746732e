//! The generator matrix type.

use crate::error::{Error, Result};
use crate::field::bits::high_bits;
use crate::field::{Digit, Field};

/// Most columns a matrix may have: indices are `u64`, so `b^m <= 2^64`.
pub const MAX_COLS: usize = 64;

#[derive(Clone, Debug, PartialEq, Eq, Hash)]
enum Entries {
    /// Base 2: column `c` as an MSB column (bit 63 = row 0).
    Binary(Vec<u64>),
    /// Other bases: column-major digits, entry `(row, col)` at `col * n_rows + row`.
    Digits(Vec<Digit>),
}

/// A generator matrix `C` of a digital net: `n_rows` (r) output digits by
/// `n_cols` (m) index digits, over GF(b).
///
/// **Convention** (docs/design.md §1, shared with Joe–Kuo, pbrt, LDData and
/// LatNet Builder): point `i` with digits `a_0 a_1 … a_{m-1}`, least
/// significant first, has `y = C · a` and coordinate
/// `x = Σ_k y_k b^-(k+1)`. So **row 0 is the most significant output digit
/// (the b^-1 digit), and column 0 multiplies the least significant index
/// digit**.
///
/// Limits: `n_cols <= min(64, max_digits(b))` and
/// `n_rows <= Field::max_digits` (64 in base 2, 40 in base 3), so that a
/// point index and a coordinate's digits fit a `u64` exactly.
#[derive(Clone, Debug, PartialEq, Eq, Hash)]
pub struct GenMatrix {
    field: Field,
    n_rows: usize,
    n_cols: usize,
    entries: Entries,
}

/// Check the size limits of a matrix in `field`.
pub fn check_size(field: Field, n_rows: usize, n_cols: usize) -> Result<()> {
    let max_rows = field.max_digits();
    let max_cols = MAX_COLS.min(max_rows);
    if n_cols == 0 || n_cols > max_cols {
        return Err(Error::invalid(format!(
            "m = {n_cols} columns is out of range: expected 1 to {max_cols} in base {} (b^m points must fit a 64-bit index)",
            field.base()
        )));
    }
    if n_rows == 0 || n_rows > max_rows {
        return Err(Error::invalid(format!(
            "r = {n_rows} rows is out of range: expected 1 to {max_rows} in base {} (b^r must fit 64 bits)",
            field.base()
        )));
    }
    Ok(())
}

impl GenMatrix {
    /// The zero matrix.
    ///
    /// # Errors
    /// When the size is outside the limits above.
    pub fn zeros(field: Field, n_rows: usize, n_cols: usize) -> Result<Self> {
        check_size(field, n_rows, n_cols)?;
        let entries = if field.is_binary() {
            Entries::Binary(vec![0; n_cols])
        } else {
            Entries::Digits(vec![0; n_rows * n_cols])
        };
        Ok(GenMatrix {
            field,
            n_rows,
            n_cols,
            entries,
        })
    }

    /// The identity (ones at `(k, k)`): the van der Corput radical inverse.
    pub fn identity(field: Field, n_rows: usize, n_cols: usize) -> Result<Self> {
        let mut c = Self::zeros(field, n_rows, n_cols)?;
        for k in 0..n_rows.min(n_cols) {
            c.set(k, k, 1);
        }
        Ok(c)
    }

    /// The reversed identity (ones at `(k, m-1-k)`): coordinate `i / b^m`,
    /// Hammersley's first coordinate.
    pub fn reversed_identity(field: Field, n_rows: usize, n_cols: usize) -> Result<Self> {
        let mut c = Self::zeros(field, n_rows, n_cols)?;
        for k in 0..n_rows.min(n_cols) {
            c.set(k, n_cols - 1 - k, 1);
        }
        Ok(c)
    }

    /// Base 2 from MSB columns (bit 63 = row 0); bits below row `n_rows - 1`
    /// must be zero.
    pub fn from_columns_msb(n_rows: usize, cols_msb: Vec<u64>) -> Result<Self> {
        check_size(Field::BINARY, n_rows, cols_msb.len())?;
        if let Some(c) = cols_msb.iter().position(|&v| v & !high_bits(n_rows) != 0) {
            return Err(Error::invalid(format!(
                "column {c} has bits below row {n_rows}"
            )));
        }
        Ok(GenMatrix {
            field: Field::BINARY,
            n_rows,
            n_cols: cols_msb.len(),
            entries: Entries::Binary(cols_msb),
        })
    }

    /// From column integers in the dnet/JSON encoding: the base-b digits of
    /// `values[c]`, most significant first, are rows `0..n_rows` of column `c`.
    ///
    /// # Errors
    /// When a value is `>= b^n_rows` (it does not fit `n_rows` digits); the
    /// message names the column.
    pub fn from_column_values(field: Field, n_rows: usize, values: &[u64]) -> Result<Self> {
        let mut c = Self::zeros(field, n_rows, values.len())?;
        let limit = field.pow_count(n_rows).expect("checked by check_size");
        for (col, &v) in values.iter().enumerate() {
            if v as u128 >= limit {
                return Err(Error::invalid(format!(
                    "column {col}: value {v} does not fit {n_rows} digits in base {} (expected < {limit})",
                    field.base()
                )));
            }
            let mut rest = v;
            for row in (0..n_rows).rev() {
                c.set(row, col, field.reduce(rest));
                rest /= field.base() as u64;
            }
        }
        Ok(c)
    }

    /// From rows of digits (`rows[k][c]` = entry `(k, c)`).
    ///
    /// # Errors
    /// When rows differ in length or a digit is `>= b`.
    pub fn from_rows(field: Field, rows: &[Vec<Digit>]) -> Result<Self> {
        let n_rows = rows.len();
        let n_cols = rows.first().map_or(0, |r| r.len());
        let mut c = Self::zeros(field, n_rows, n_cols)?;
        for (k, row) in rows.iter().enumerate() {
            if row.len() != n_cols {
                return Err(Error::invalid(format!(
                    "row {k} has {} entries, row 0 has {n_cols}",
                    row.len()
                )));
            }
            for (col, &d) in row.iter().enumerate() {
                if d >= field.base() {
                    return Err(Error::invalid(format!(
                        "row {k}, column {col}: digit {d} is not below the base {}",
                        field.base()
                    )));
                }
                c.set(k, col, d);
            }
        }
        Ok(c)
    }

    /// The field GF(b).
    #[inline]
    pub fn field(&self) -> Field {
        self.field
    }

    /// The base b.
    #[inline]
    pub fn base(&self) -> u32 {
        self.field.base()
    }

    /// r, the number of output digits.
    #[inline]
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// m, the number of index digits.
    #[inline]
    pub fn n_cols(&self) -> usize {
        self.n_cols
    }

    /// Entry `(row, col)`.
    ///
    /// # Panics
    /// Out of range.
    #[inline]
    pub fn get(&self, row: usize, col: usize) -> Digit {
        assert!(row < self.n_rows && col < self.n_cols, "entry out of range");
        match &self.entries {
            Entries::Binary(cols) => ((cols[col] >> (63 - row)) & 1) as Digit,
            Entries::Digits(d) => d[col * self.n_rows + row],
        }
    }

    /// Set entry `(row, col)` to `value`.
    ///
    /// # Panics
    /// Out of range, or `value >= b`.
    #[inline]
    pub fn set(&mut self, row: usize, col: usize, value: Digit) {
        assert!(row < self.n_rows && col < self.n_cols, "entry out of range");
        assert!(value < self.field.base(), "digit not below the base");
        match &mut self.entries {
            Entries::Binary(cols) => {
                let bit = 1u64 << (63 - row);
                if value == 1 {
                    cols[col] |= bit
                } else {
                    cols[col] &= !bit
                }
            }
            Entries::Digits(d) => d[col * self.n_rows + row] = value,
        }
    }

    /// Base 2: the MSB columns (bit 63 = row 0). `None` in other bases.
    #[inline]
    pub fn columns_msb(&self) -> Option<&[u64]> {
        match &self.entries {
            Entries::Binary(cols) => Some(cols),
            Entries::Digits(_) => None,
        }
    }

    /// The digits of column `col`, rows `0..r`.
    pub fn column_digits(&self, col: usize) -> Vec<Digit> {
        (0..self.n_rows).map(|k| self.get(k, col)).collect()
    }

    /// Column `col` as an integer: its digits, row 0 most significant
    /// (the dnet/JSON encoding). Below `b^r <= 2^64`.
    pub fn column_value(&self, col: usize) -> u64 {
        match &self.entries {
            Entries::Binary(cols) => cols[col] >> (64 - self.n_rows),
            Entries::Digits(d) => {
                let b = self.field.base() as u64;
                d[col * self.n_rows..(col + 1) * self.n_rows]
                    .iter()
                    .fold(0u64, |acc, &y| acc.wrapping_mul(b).wrapping_add(y as u64))
            }
        }
    }

    /// Base 2: row `row` as a row mask over the first `n_cols` columns
    /// (bit `c` = entry `(row, c)`).
    pub fn row_mask(&self, row: usize) -> u64 {
        let cols = self.columns_msb().expect("row_mask is for base 2");
        let mut mask = 0u64;
        for (c, &v) in cols.iter().enumerate() {
            mask |= ((v >> (63 - row)) & 1) << c;
        }
        mask
    }

    /// Row `row`, columns `0..n_cols`, as digits.
    pub fn row_digits(&self, row: usize) -> Vec<Digit> {
        (0..self.n_cols).map(|c| self.get(row, c)).collect()
    }

    /// The first `n_cols` columns (the first b^n_cols points of the net).
    pub fn with_cols(&self, n_cols: usize) -> Result<Self> {
        let mut c = Self::zeros(self.field, self.n_rows, n_cols)?;
        for col in 0..n_cols.min(self.n_cols) {
            for row in 0..self.n_rows {
                c.set(row, col, self.get(row, col));
            }
        }
        Ok(c)
    }

    /// The first `n_rows` rows (coordinates truncated to that many digits);
    /// more rows than there are pads with zero rows.
    pub fn with_rows(&self, n_rows: usize) -> Result<Self> {
        let mut c = Self::zeros(self.field, n_rows, self.n_cols)?;
        for col in 0..self.n_cols {
            for row in 0..n_rows.min(self.n_rows) {
                c.set(row, col, self.get(row, col));
            }
        }
        Ok(c)
    }

    /// True when every entry below the diagonal is zero and every diagonal
    /// entry (up to `min(r, m)`) is nonzero: a Sobol'-like matrix.
    pub fn is_upper_triangular_unit(&self) -> bool {
        (0..self.n_cols).all(|c| {
            (c >= self.n_rows || self.get(c, c) != 0)
                && (c + 1..self.n_rows).all(|k| self.get(k, c) == 0)
        })
    }

    /// The product `C · T` (r x m times m x m), e.g. with `T` invertible
    /// upper triangular, which permutes the points of every prefix.
    ///
    /// # Errors
    /// When `T` is not m x m over the same field.
    pub fn mul_right(&self, t: &GenMatrix) -> Result<GenMatrix> {
        if t.field != self.field || t.n_rows != self.n_cols || t.n_cols != self.n_cols {
            return Err(Error::invalid(
                "mul_right needs an m x m matrix over the same field",
            ));
        }
        let mut out = Self::zeros(self.field, self.n_rows, self.n_cols)?;
        for col in 0..self.n_cols {
            for row in 0..self.n_rows {
                let mut acc = 0;
                for k in 0..self.n_cols {
                    acc = self.field.mul_add(self.get(row, k), t.get(k, col), acc);
                }
                out.set(row, col, acc);
            }
        }
        Ok(out)
    }

    /// `y = C · a` for the index digits `a` (least significant first; missing
    /// digits are 0), written into `out` (length `n_rows`).
    pub fn apply(&self, digits: &[Digit], out: &mut [Digit]) {
        out.iter_mut().for_each(|y| *y = 0);
        for (col, &a) in digits.iter().enumerate().take(self.n_cols) {
            if a == 0 {
                continue;
            }
            for (row, y) in out.iter_mut().enumerate() {
                *y = self.field.mul_add(a, self.get(row, col), *y);
            }
        }
    }
}
