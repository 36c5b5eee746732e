//! Digital nets: [`GenMatrix`], [`DigitalNet`] and the classical
//! constructions (van der Corput, Hammersley, Faure, Sobol').

mod matrix;
mod row_matrix;
pub mod sobol;

pub use matrix::{GenMatrix, MAX_COLS, check_size};
pub use row_matrix::{RowMatrix, RowSet};
pub use sobol::{JoeKuoEntry, JoeKuoTable};

use crate::error::{Error, Result};
use crate::field::{Digit, Field};

/// A digital net: `s` generator matrices over one field, all with `m`
/// columns and `r` rows. It has `b^m` points; its first `b^k` points are the
/// net of the first `k` columns.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DigitalNet {
    field: Field,
    n_rows: usize,
    n_cols: usize,
    matrices: Vec<GenMatrix>,
}

impl DigitalNet {
    /// A net from its matrices.
    ///
    /// # Errors
    /// When there is no matrix, or the matrices differ in base or size.
    pub fn new(matrices: Vec<GenMatrix>) -> Result<Self> {
        let first = matrices
            .first()
            .ok_or_else(|| Error::invalid("a digital net needs at least one dimension"))?;
        let (field, n_rows, n_cols) = (first.field(), first.n_rows(), first.n_cols());
        for (j, c) in matrices.iter().enumerate() {
            if c.field() != field || c.n_rows() != n_rows || c.n_cols() != n_cols {
                return Err(Error::invalid(format!(
                    "dimension {j}: matrix is {}x{} in base {}, dimension 0 is {n_rows}x{n_cols} in base {}",
                    c.n_rows(),
                    c.n_cols(),
                    c.base(),
                    field.base()
                )));
            }
        }
        Ok(DigitalNet {
            field,
            n_rows,
            n_cols,
            matrices,
        })
    }

    /// The field GF(b).
    pub fn field(&self) -> Field {
        self.field
    }

    /// The base b.
    pub fn base(&self) -> u32 {
        self.field.base()
    }

    /// r, digits per coordinate.
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// m, so the net has b^m points.
    pub fn n_cols(&self) -> usize {
        self.n_cols
    }

    /// s, the number of dimensions.
    pub fn n_dims(&self) -> usize {
        self.matrices.len()
    }

    /// The number of points, b^m (at most 2^64, hence `u128`).
    pub fn n_points(&self) -> u128 {
        self.field
            .pow_count(self.n_cols)
            .expect("b^m fits by construction")
    }

    /// The matrix of dimension `dim`.
    pub fn matrix(&self, dim: usize) -> &GenMatrix {
        &self.matrices[dim]
    }

    /// All matrices, dimension 0 first.
    pub fn matrices(&self) -> &[GenMatrix] {
        &self.matrices
    }

    /// The projection on `dims` (in that order).
    ///
    /// # Errors
    /// When a dimension is not below `s`, or `dims` is empty.
    pub fn select_dims(&self, dims: &[usize]) -> Result<Self> {
        if let Some(&d) = dims.iter().find(|&&d| d >= self.n_dims()) {
            return Err(Error::invalid(format!(
                "dimension {d} does not exist: the net has {} dimensions (0 to {})",
                self.n_dims(),
                self.n_dims() - 1
            )));
        }
        DigitalNet::new(dims.iter().map(|&d| self.matrices[d].clone()).collect())
    }

    /// The net of the first `n_cols` columns (its first b^n_cols points).
    ///
    /// # Errors
    /// When `n_cols` is 0 or more than the net has.
    pub fn with_cols(&self, n_cols: usize) -> Result<Self> {
        if n_cols == 0 || n_cols > self.n_cols {
            return Err(Error::invalid(format!(
                "cannot keep {n_cols} columns: expected 1 to {}",
                self.n_cols
            )));
        }
        DigitalNet::new(
            self.matrices
                .iter()
                .map(|c| c.with_cols(n_cols))
                .collect::<Result<_>>()?,
        )
    }

    /// The same net with coordinates of `n_rows` digits (truncated, or padded
    /// with zero digits).
    pub fn with_rows(&self, n_rows: usize) -> Result<Self> {
        DigitalNet::new(
            self.matrices
                .iter()
                .map(|c| c.with_rows(n_rows))
                .collect::<Result<_>>()?,
        )
    }

    /// `s` copies of a construction: dimension `j` is `make(j)`.
    fn from_fn(s: usize, make: impl Fn(usize) -> Result<GenMatrix>) -> Result<Self> {
        DigitalNet::new((0..s).map(make).collect::<Result<_>>()?)
    }

    /// The Faure net in base b: `C_j = P^j` where `P` is the upper triangular
    /// Pascal matrix `P[k][c] = binom(c, k) mod b`. A (0, m, s)-net (indeed a
    /// (0, s)-sequence) for `s <= b`; square, `m` rows.
    ///
    /// # Errors
    /// When `s > b` (no (0, s)-sequence exists then) or `s = 0`, or `m` is
    /// out of range.
    pub fn faure(field: Field, n_dims: usize, n_cols: usize) -> Result<Self> {
        if n_dims == 0 || n_dims > field.base() as usize {
            return Err(Error::invalid(format!(
                "a Faure net in base {} has 1 to {} dimensions, not {n_dims}",
                field.base(),
                field.base()
            )));
        }
        check_size(field, n_cols, n_cols)?;
        // P^j[k][c] = binom(c, k) j^(c-k) mod b.
        let binom = pascal_mod(field, n_cols);
        Self::from_fn(n_dims, |j| {
            let mut c = GenMatrix::zeros(field, n_cols, n_cols)?;
            let jj = field.reduce(j as u64);
            for (col, binom_col) in binom.iter().enumerate() {
                for (row, &bin) in binom_col.iter().enumerate() {
                    c.set(row, col, field.mul(bin, field.pow(jj, (col - row) as u64)));
                }
            }
            Ok(c)
        })
    }

    /// Two (0,2)-sequences in base 2 that are together a (0,4)-sequence in
    /// base 4: `(I, P, T, P·T)` with `n_cols` columns and rows, where `P` is
    /// the Pascal matrix mod 2 and `T` the binary image of the base-4 Faure
    /// matrix of ω (a root of x² + x + 1 in GF(4)): with ω written as the 2x2
    /// block `W = [[0, 1], [1, 1]]`, block (i, j) of `T` is
    /// `binom(j, i) mod 2 · W^(j − i)` (columns and rows taken in pairs, the
    /// last pair cut off when `n_cols` is odd).
    ///
    /// Dimensions (0, 1) and (2, 3) are (0,2)-sequences (t = 0 at every
    /// prefix), and at every even prefix size 2κ every elementary interval
    /// of base 4 (sides 4^-a, a₁ + ... + a₄ = κ) holds one point: the
    /// structure of the SZ sequences of Ahmed, Pharr, Ostromoukhov and Huang
    /// (arXiv:2505.20434, 2025). A spec asks for it with `shapes = {
    /// multiple_of = 2 }` (constraints/README.md); the solver starts from
    /// this net where it meets a 4-dimension block's conditions.
    ///
    /// # Errors
    /// When `n_cols` is 0 or above 64.
    pub fn base4_pairs(n_cols: usize) -> Result<Self> {
        let field = Field::BINARY;
        check_size(field, n_cols, n_cols)?;
        let id = GenMatrix::identity(field, n_cols, n_cols)?;
        let p = Self::faure(field, 2, n_cols)?.matrices[1].clone();
        // W^0, W^1, W^2 as rows of bits ([a][b] = row a, column b); W^3 = I.
        const W: [[[Digit; 2]; 2]; 3] = [[[1, 0], [0, 1]], [[0, 1], [1, 1]], [[1, 1], [1, 0]]];
        let binom = pascal_mod(field, n_cols.div_ceil(2));
        let mut t = GenMatrix::zeros(field, n_cols, n_cols)?;
        for (j, binom_col) in binom.iter().enumerate() {
            for (i, &odd) in binom_col.iter().enumerate() {
                if odd == 0 {
                    continue;
                }
                let w = &W[(j - i) % 3];
                for (a, w_row) in w.iter().enumerate() {
                    for (b, &bit) in w_row.iter().enumerate() {
                        let (row, col) = (2 * i + a, 2 * j + b);
                        if row < n_cols && col < n_cols {
                            t.set(row, col, bit);
                        }
                    }
                }
            }
        }
        let pt = p.mul_right(&t)?;
        DigitalNet::new(vec![id, p, t, pt])
    }

    /// The Hammersley-style net: dimension 0 is the reversed identity
    /// (`i / b^m`), dimensions `1..s` are the identity (van der Corput) —
    /// a (0, m, 2)-net for `s = 2`.
    pub fn hammersley2(field: Field, n_cols: usize) -> Result<Self> {
        DigitalNet::new(vec![
            GenMatrix::reversed_identity(field, n_cols, n_cols)?,
            GenMatrix::identity(field, n_cols, n_cols)?,
        ])
    }

    /// Sobol' points from a Joe–Kuo table: `dims` are 0-based (0 is the
    /// identity, `d` uses line `d + 1` of the table), `n_cols` columns and
    /// `n_rows` rows, each at most 64.
    pub fn sobol(
        table: &JoeKuoTable,
        dims: &[usize],
        n_cols: usize,
        n_rows: usize,
    ) -> Result<Self> {
        if dims.is_empty() {
            return Err(Error::invalid("no dimensions selected"));
        }
        DigitalNet::new(
            dims.iter()
                .map(|&d| table.matrix(d, n_cols, n_rows))
                .collect::<Result<_>>()?,
        )
    }

    /// The digits of point `index` in dimension `dim`, written into `out`
    /// (length r). Slow and simple: the reference for fast paths.
    pub fn point_digits(&self, index: u64, dim: usize, out: &mut [Digit]) {
        let digits = index_digits(self.field, index, self.n_cols);
        self.matrices[dim].apply(&digits, out);
    }
}

/// The base-b digits of `index`, least significant first, `n` of them.
pub fn index_digits(field: Field, mut index: u64, n: usize) -> Vec<Digit> {
    let b = field.base() as u64;
    (0..n)
        .map(|_| {
            let d = (index % b) as Digit;
            index /= b;
            d
        })
        .collect()
}

/// `binom[c][k] = binom(c, k) mod b` for `c < n`.
fn pascal_mod(field: Field, n: usize) -> Vec<Vec<Digit>> {
    let mut t: Vec<Vec<Digit>> = Vec::with_capacity(n);
    for c in 0..n {
        let mut row = vec![0; c + 1];
        row[0] = 1 % field.base();
        row[c] = 1 % field.base();
        for k in 1..c {
            row[k] = field.add(t[c - 1][k - 1], t[c - 1][k]);
        }
        t.push(row);
    }
    t
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn faure_dimension_one_is_pascal() {
        let f = Field::new(3).unwrap();
        let net = DigitalNet::faure(f, 3, 4).unwrap();
        assert_eq!(net.matrix(0), &GenMatrix::identity(f, 4, 4).unwrap());
        // binom(c, k) mod 3 for c = 0..3 along columns.
        let expected = [[1, 1, 1, 1], [0, 1, 2, 0], [0, 0, 1, 0], [0, 0, 0, 1]];
        for (k, row) in expected.iter().enumerate() {
            assert_eq!(net.matrix(1).row_digits(k), row.to_vec());
        }
        assert!(DigitalNet::faure(f, 4, 4).is_err());
    }

    #[test]
    fn column_values_round_trip() {
        let f = Field::new(5).unwrap();
        let c = GenMatrix::from_column_values(f, 3, &[0, 124, 31, 5]).unwrap();
        assert_eq!(c.row_digits(0), vec![0, 4, 1, 0]);
        assert_eq!(c.row_digits(2), vec![0, 4, 1, 0]);
        assert_eq!(
            (0..4).map(|k| c.column_value(k)).collect::<Vec<_>>(),
            vec![0, 124, 31, 5]
        );
        assert!(GenMatrix::from_column_values(f, 3, &[125]).is_err());
    }
}
