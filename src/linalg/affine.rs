//! Affine systems `A x = c`: bit-packed over GF(2) for any number of
//! variables, and over GF(b) with digit rows.

use bitvec::prelude::*;
use rand::Rng;

use crate::field::{Digit, Field};

/// A bit vector of any length, in `u64` words (bit `i` = variable `i`).
pub type Bits = BitVec<u64, Lsb0>;

fn xor_words(dst: &mut Bits, src: &Bits) {
    for (d, s) in dst.as_raw_mut_slice().iter_mut().zip(src.as_raw_slice()) {
        *d ^= *s;
    }
}

fn and_parity(a: &Bits, b: &Bits) -> bool {
    let ones: u32 = a
        .as_raw_slice()
        .iter()
        .zip(b.as_raw_slice())
        .map(|(x, y)| (x & y).count_ones())
        .sum();
    ones & 1 == 1
}

/// An affine system over GF(2) in `n_vars` variables, one equation
/// `row · x = rhs` at a time.
#[derive(Clone, Debug)]
pub struct AffineSystem2 {
    n_vars: usize,
    rows: Vec<(Bits, bool)>,
}

impl AffineSystem2 {
    /// A system with no equations yet.
    pub fn new(n_vars: usize) -> Self {
        AffineSystem2 {
            n_vars,
            rows: Vec::new(),
        }
    }

    /// The number of variables.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// The number of equations added.
    pub fn n_equations(&self) -> usize {
        self.rows.len()
    }

    /// Add the equation `Σ_{i in vars} x_i = rhs`.
    ///
    /// # Panics
    /// When a variable index is not below `n_vars`.
    pub fn add_equation(&mut self, vars: impl IntoIterator<Item = usize>, rhs: bool) {
        let mut row = bitvec![u64, Lsb0; 0; self.n_vars];
        for v in vars {
            let bit = !row[v];
            row.set(v, bit);
        }
        self.rows.push((row, rhs));
    }

    /// Add the equation `row · x = rhs` with `row` given as bits.
    ///
    /// # Panics
    /// When `row` does not have `n_vars` bits.
    pub fn add_row(&mut self, row: Bits, rhs: bool) {
        assert_eq!(
            row.len(),
            self.n_vars,
            "equation length differs from n_vars"
        );
        self.rows.push((row, rhs));
    }

    /// The index of the first equation that, added after all earlier ones,
    /// makes the system inconsistent (`None` when it is consistent): the
    /// equation to blame.
    pub fn first_inconsistent(&self) -> Option<usize> {
        // Rows reduced against earlier pivots (lowest set bit).
        let mut basis: Vec<(usize, Bits, bool)> = Vec::new();
        for (i, (row, rhs)) in self.rows.iter().enumerate() {
            let (mut r, mut c) = (row.clone(), *rhs);
            for (p, b, bc) in &basis {
                if r[*p] {
                    xor_words(&mut r, b);
                    c ^= bc;
                }
            }
            match r.first_one() {
                Some(p) => basis.push((p, r, c)),
                None if c => return Some(i),
                None => {}
            }
        }
        None
    }

    /// Gauss–Jordan elimination: the solution set, or `None` when the
    /// equations contradict each other.
    pub fn solve(&self) -> Option<AffineSolution2> {
        let mut rows = self.rows.clone();
        let mut pivots: Vec<usize> = Vec::new();
        let mut next = 0usize; // rows[..next] are pivot rows
        for col in 0..self.n_vars {
            let Some(found) = (next..rows.len()).find(|&i| rows[i].0[col]) else {
                continue;
            };
            rows.swap(next, found);
            let (pivot_row, pivot_rhs) = rows[next].clone();
            for (i, (row, rhs)) in rows.iter_mut().enumerate() {
                if i != next && row[col] {
                    xor_words(row, &pivot_row);
                    *rhs ^= pivot_rhs;
                }
            }
            pivots.push(col);
            next += 1;
        }
        if rows[next..].iter().any(|(_, rhs)| *rhs) {
            return None;
        }
        rows.truncate(next);
        let mut is_pivot = bitvec![u64, Lsb0; 0; self.n_vars];
        for &p in &pivots {
            is_pivot.set(p, true);
        }
        let free: Vec<usize> = (0..self.n_vars).filter(|&v| !is_pivot[v]).collect();
        Some(AffineSolution2 { rows, pivots, free })
    }
}

/// The solutions of an [`AffineSystem2`] in reduced row echelon form:
/// pivot variables are determined by the free ones.
#[derive(Clone, Debug)]
pub struct AffineSolution2 {
    rows: Vec<(Bits, bool)>,
    pivots: Vec<usize>,
    free: Vec<usize>,
}

impl AffineSolution2 {
    /// The free variables (dimension of the solution space = their count).
    pub fn free_vars(&self) -> &[usize] {
        &self.free
    }

    /// The solution whose free variables take the bits of `code` (bit `i`
    /// of `code` is free variable `i`; at most 64 free variables read).
    pub fn from_code(&self, code: u64) -> Bits {
        let n = self.free.len() + self.pivots.len();
        let mut x = bitvec![u64, Lsb0; 0; n];
        for (i, &v) in self.free.iter().enumerate().take(64) {
            x.set(v, (code >> i) & 1 == 1);
        }
        self.complete(x)
    }

    /// The solution whose free variables take the given values (a bit
    /// vector over all variables; its pivot positions are ignored).
    pub fn complete(&self, mut x: Bits) -> Bits {
        for &p in &self.pivots {
            x.set(p, false);
        }
        for ((row, rhs), &p) in self.rows.iter().zip(&self.pivots) {
            // row has zeros at every other pivot, and x is zero at p.
            let v = *rhs ^ and_parity(row, &x);
            x.set(p, v);
        }
        x
    }

    /// The solution with every free variable 0.
    pub fn particular(&self) -> Bits {
        let n = self.free.len() + self.pivots.len();
        self.complete(bitvec![u64, Lsb0; 0; n])
    }

    /// A uniformly random solution.
    pub fn sample<R: Rng + ?Sized>(&self, rng: &mut R) -> Bits {
        let n = self.free.len() + self.pivots.len();
        let mut x = bitvec![u64, Lsb0; 0; n];
        for w in x.as_raw_mut_slice() {
            *w = rng.next_u64();
        }
        x.truncate(n);
        x.set_uninitialized(false);
        self.complete(x)
    }
}

/// The solutions of `A x = c` over GF(b): a particular solution and a basis
/// of the null space of `A`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct AffineSolution {
    /// One solution.
    pub particular: Vec<Digit>,
    /// A basis of `{x : A x = 0}`.
    pub null_basis: Vec<Vec<Digit>>,
}

impl AffineSolution {
    /// A uniformly random solution.
    pub fn sample<R: Rng + ?Sized>(&self, field: Field, rng: &mut R) -> Vec<Digit> {
        let mut x = self.particular.clone();
        for v in &self.null_basis {
            let c = field.reduce(rng.next_u64());
            field.axpy(&mut x, c, v);
        }
        x
    }
}

/// Solve `A x = c` over GF(b) (rows of `A` all of length `n_vars`).
/// `None` when the system is inconsistent.
///
/// # Panics
/// When a row's length is not `n_vars` or `rhs` does not have one entry per row.
pub fn solve_affine(
    field: Field,
    n_vars: usize,
    rows: &[Vec<Digit>],
    rhs: &[Digit],
) -> Option<AffineSolution> {
    assert_eq!(rows.len(), rhs.len(), "one right-hand side per row");
    let mut aug: Vec<Vec<Digit>> = rows
        .iter()
        .zip(rhs)
        .map(|(r, &c)| {
            assert_eq!(r.len(), n_vars, "row length differs from n_vars");
            let mut v = r.clone();
            v.push(c);
            v
        })
        .collect();
    let mut pivots = Vec::new();
    let mut next = 0;
    for col in 0..n_vars {
        let Some(found) = (next..aug.len()).find(|&i| aug[i][col] != 0) else {
            continue;
        };
        aug.swap(next, found);
        let inv = field.inv(aug[next][col]).expect("nonzero");
        field.scale(&mut aug[next], inv);
        let pivot_row = aug[next].clone();
        for (i, row) in aug.iter_mut().enumerate() {
            if i != next && row[col] != 0 {
                let f = field.neg(row[col]);
                field.axpy(row, f, &pivot_row);
            }
        }
        pivots.push(col);
        next += 1;
    }
    if aug[next..].iter().any(|r| r[n_vars] != 0) {
        return None;
    }
    let mut particular = vec![0; n_vars];
    for (row, &p) in aug.iter().zip(&pivots) {
        particular[p] = row[n_vars];
    }
    let mut is_pivot = vec![false; n_vars];
    for &p in &pivots {
        is_pivot[p] = true;
    }
    let null_basis = (0..n_vars)
        .filter(|&f| !is_pivot[f])
        .map(|f| {
            let mut v = vec![0; n_vars];
            v[f] = 1;
            for (row, &p) in aug.iter().zip(&pivots) {
                v[p] = field.neg(row[f]);
            }
            v
        })
        .collect();
    Some(AffineSolution {
        particular,
        null_basis,
    })
}
