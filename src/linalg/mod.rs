//! Linear algebra over GF(b): incremental echelon bases with push/pop
//! (undo), rank, left null vectors and affine systems.
//!
//! Base 2 is bit-packed: [`Echelon2`] and [`left_null_vector2`] take rows of
//! at most 64 entries as `u64` row masks (bit `c` = entry `c`), and
//! [`AffineSystem2`] takes rows of any length as bit vectors. The general
//! versions ([`Echelon`], [`left_null_vector`], [`solve_affine`]) take
//! [`Digit`] slices and a [`Field`]. Nothing here knows about nets.

mod affine;

pub use affine::{AffineSolution, AffineSolution2, AffineSystem2, Bits, solve_affine};

use crate::field::{Digit, Field};

/// An echelon basis of row masks of at most 64 entries over GF(2), built
/// by pushing rows one at a time and undone by popping them (last in, first
/// out).
///
/// Invariant: every stored row's lowest set bit (its pivot) is distinct, and
/// `slot[p]` holds the row with pivot `p` (0 = none). A vector reduces to
/// zero iff it lies in the span: XORing the row of its lowest set bit only
/// raises the lowest set bit, so at most 64 steps.
#[derive(Clone, Debug)]
pub struct Echelon2 {
    slot: [u64; 64],
    pivots: [u8; 64],
    len: usize,
}

impl Default for Echelon2 {
    fn default() -> Self {
        Self::new()
    }
}

impl Echelon2 {
    /// An empty basis.
    pub fn new() -> Self {
        Echelon2 {
            slot: [0; 64],
            pivots: [0; 64],
            len: 0,
        }
    }

    /// The number of rows held (the rank of what was pushed successfully).
    #[inline]
    pub fn rank(&self) -> usize {
        self.len
    }

    /// What is left of `row` after subtracting the span of the basis: zero
    /// iff `row` is in the span.
    #[inline]
    pub fn reduce(&self, mut row: u64) -> u64 {
        while row != 0 {
            let p = row.trailing_zeros() as usize;
            let s = self.slot[p];
            if s == 0 {
                break;
            }
            row ^= s;
        }
        row
    }

    /// Add `row` if it is independent of the basis. Returns `true` (and the
    /// basis grows by one, undone by [`pop`](Self::pop)) or `false` (nothing
    /// changes).
    #[inline]
    pub fn push(&mut self, row: u64) -> bool {
        let r = self.reduce(row);
        if r == 0 {
            return false;
        }
        let p = r.trailing_zeros() as usize;
        self.slot[p] = r;
        self.pivots[self.len] = p as u8;
        self.len += 1;
        true
    }

    /// Remove the row added by the last successful [`push`](Self::push).
    ///
    /// # Panics
    /// When the basis is empty.
    #[inline]
    pub fn pop(&mut self) {
        assert!(self.len > 0, "pop on an empty echelon basis");
        self.len -= 1;
        self.slot[self.pivots[self.len] as usize] = 0;
    }

    /// Remove every row.
    pub fn clear(&mut self) {
        while self.len > 0 {
            self.pop();
        }
    }
}

/// The rank over GF(2) of row masks.
pub fn rank2(rows: &[u64]) -> usize {
    let mut e = Echelon2::new();
    rows.iter().filter(|&&r| e.push(r)).count()
}

/// A nonzero combination of the rows that sums to zero, as a mask over the
/// rows (bit `i` = row `i` taken), or `None` when the rows are independent.
///
/// # Panics
/// With more than 64 rows.
pub fn left_null_vector2(rows: &[u64]) -> Option<u64> {
    left_null_vectors2(rows, 1).first().copied()
}

/// Up to `max` independent combinations of the rows that sum to zero (masks
/// over the rows), found in row order; fewer when the left null space is
/// smaller. With `max = 2`, one result means the rank is exactly
/// `rows.len() - 1`.
///
/// # Panics
/// With more than 64 rows.
pub fn left_null_vectors2(rows: &[u64], max: usize) -> Vec<u64> {
    assert!(rows.len() <= 64, "left_null_vectors2 takes at most 64 rows");
    // slot[p] = (row, combination) with pivot p.
    let mut slot: [(u64, u64); 64] = [(0, 0); 64];
    let mut found = Vec::new();
    for (i, &row) in rows.iter().enumerate() {
        let (mut r, mut comb) = (row, 1u64 << i);
        while r != 0 {
            let p = r.trailing_zeros() as usize;
            let (s, c) = slot[p];
            if s == 0 {
                break;
            }
            r ^= s;
            comb ^= c;
        }
        if r == 0 {
            found.push(comb);
            if found.len() >= max {
                break;
            }
        } else {
            slot[r.trailing_zeros() as usize] = (r, comb);
        }
    }
    found
}

/// The rank deficiency of row masks, capped at 2, and the first
/// combination that sums to zero (a mask over the rows), without
/// allocating: `(0, None)` when independent, `(1, Some(y))` when the rank
/// is exactly `rows.len() - 1`, `(2, Some(y))` when it is lower.
///
/// # Panics
/// With more than 64 rows.
pub fn null_space2_summary(rows: &[u64]) -> (u8, Option<u64>) {
    assert!(
        rows.len() <= 64,
        "null_space2_summary takes at most 64 rows"
    );
    let mut slot: [(u64, u64); 64] = [(0, 0); 64];
    let mut first: Option<u64> = None;
    for (i, &row) in rows.iter().enumerate() {
        let (mut r, mut comb) = (row, 1u64 << i);
        while r != 0 {
            let p = r.trailing_zeros() as usize;
            let (s, c) = slot[p];
            if s == 0 {
                break;
            }
            r ^= s;
            comb ^= c;
        }
        if r == 0 {
            if first.is_some() {
                return (2, first);
            }
            first = Some(comb);
        } else {
            slot[r.trailing_zeros() as usize] = (r, comb);
        }
    }
    (first.is_some() as u8, first)
}

/// An echelon basis of digit rows of a fixed length over GF(b), with push
/// and pop like [`Echelon2`]. Each stored row is scaled so its pivot (first
/// nonzero entry) is 1.
#[derive(Clone, Debug)]
pub struct Echelon {
    field: Field,
    n_cols: usize,
    /// Stored rows, `n_cols` digits each, in push order.
    rows: Vec<Digit>,
    /// Pivot column of each stored row.
    pivots: Vec<usize>,
    /// `slot[c]` = index of the stored row with pivot `c`.
    slot: Vec<Option<usize>>,
    scratch: Vec<Digit>,
}

impl Echelon {
    /// An empty basis for rows of `n_cols` entries.
    pub fn new(field: Field, n_cols: usize) -> Self {
        Echelon {
            field,
            n_cols,
            rows: Vec::new(),
            pivots: Vec::new(),
            slot: vec![None; n_cols],
            scratch: vec![0; n_cols],
        }
    }

    /// The number of rows held.
    pub fn rank(&self) -> usize {
        self.pivots.len()
    }

    /// Reduce `v` in place against the basis; returns the first nonzero
    /// column left, or `None` when `v` is in the span.
    fn reduce_in_place(&self, v: &mut [Digit]) -> Option<usize> {
        let f = self.field;
        let mut c = 0;
        while c < self.n_cols {
            if v[c] == 0 {
                c += 1;
                continue;
            }
            match self.slot[c] {
                None => return Some(c),
                Some(i) => {
                    let row = &self.rows[i * self.n_cols..(i + 1) * self.n_cols];
                    let factor = f.neg(v[c]);
                    f.axpy(&mut v[c..], factor, &row[c..]);
                    c += 1;
                }
            }
        }
        None
    }

    /// True when `row` lies in the span of the basis.
    pub fn contains(&mut self, row: &[Digit]) -> bool {
        assert_eq!(row.len(), self.n_cols);
        let mut v = std::mem::take(&mut self.scratch);
        v.copy_from_slice(row);
        let r = self.reduce_in_place(&mut v).is_none();
        self.scratch = v;
        r
    }

    /// Add `row` if independent; see [`Echelon2::push`].
    ///
    /// # Panics
    /// When `row` does not have `n_cols` entries.
    pub fn push(&mut self, row: &[Digit]) -> bool {
        assert_eq!(row.len(), self.n_cols, "row length differs from the basis");
        let mut v = std::mem::take(&mut self.scratch);
        v.copy_from_slice(row);
        let pivot = self.reduce_in_place(&mut v);
        let added = if let Some(p) = pivot {
            let inv = self.field.inv(v[p]).expect("pivot is nonzero");
            self.field.scale(&mut v[p..], inv);
            self.slot[p] = Some(self.pivots.len());
            self.pivots.push(p);
            self.rows.extend_from_slice(&v);
            true
        } else {
            false
        };
        self.scratch = v;
        added
    }

    /// Remove the row added by the last successful push.
    ///
    /// # Panics
    /// When the basis is empty.
    pub fn pop(&mut self) {
        let p = self.pivots.pop().expect("pop on an empty echelon basis");
        self.slot[p] = None;
        self.rows.truncate(self.pivots.len() * self.n_cols);
    }
}

/// The rank over GF(b) of digit rows, all of one length.
pub fn rank(field: Field, rows: &[Vec<Digit>]) -> usize {
    let Some(first) = rows.first() else { return 0 };
    let mut e = Echelon::new(field, first.len());
    rows.iter().filter(|r| e.push(r)).count()
}

/// A nonzero `y` with `Σ y_i · rows[i] = 0`, or `None` when the rows are
/// independent. Rows all have one length.
pub fn left_null_vector(field: Field, rows: &[Vec<Digit>]) -> Option<Vec<Digit>> {
    let n = rows.len();
    let n_cols = rows.first()?.len();
    // Eliminate on [row | e_i]; a row whose left part vanishes gives y.
    let mut reduced: Vec<(usize, Vec<Digit>)> = Vec::new(); // (pivot, augmented row)
    for (i, row) in rows.iter().enumerate() {
        assert_eq!(row.len(), n_cols, "rows of different lengths");
        let mut v = Vec::with_capacity(n_cols + n);
        v.extend_from_slice(row);
        v.resize(n_cols + n, 0);
        v[n_cols + i] = 1;
        for (p, r) in &reduced {
            let x = v[*p];
            if x != 0 {
                field.axpy(&mut v, field.neg(x), r);
            }
        }
        match v[..n_cols].iter().position(|&d| d != 0) {
            None => return Some(v[n_cols..].to_vec()),
            Some(p) => {
                let inv = field.inv(v[p]).expect("nonzero");
                field.scale(&mut v, inv);
                // Keep earlier rows free of this pivot so the order of
                // reduction does not matter.
                for (_, r) in reduced.iter_mut() {
                    let x = r[p];
                    if x != 0 {
                        field.axpy(r, field.neg(x), &v);
                    }
                }
                reduced.push((p, v));
            }
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn echelon2_push_pop_restores_the_span() {
        let mut e = Echelon2::new();
        assert!(e.push(0b011));
        assert!(e.push(0b110));
        assert!(!e.push(0b101), "0b101 = 0b011 ^ 0b110");
        assert_eq!(e.rank(), 2);
        e.pop();
        assert!(e.push(0b101));
        assert!(!e.push(0b110));
        assert!(!e.push(0));
    }

    #[test]
    fn null_vector2_combines_to_zero() {
        let rows = [0b1100, 0b0110, 0b0011, 0b1111 ^ 0b0101];
        let y = left_null_vector2(&rows).unwrap();
        let sum = rows
            .iter()
            .enumerate()
            .filter(|(i, _)| y >> i & 1 == 1)
            .fold(0, |a, (_, r)| a ^ r);
        assert_ne!(y, 0);
        assert_eq!(sum, 0);
        assert_eq!(left_null_vector2(&[1, 2, 4]), None);
    }
}
