//! Exact t-values by the rank criterion (docs/design.md §3).
//!
//! The net restricted to its first `k` columns has strength
//! `ρ = k - t`: every set "first `d_j` rows of each `C_j`" with
//! `Σ d_j <= ρ` is linearly independent. The search goes depth-first over
//! the parts `d_1, d_2, …`, pushing one row at a time onto an echelon basis
//! and popping on return; the last dimension takes every row it can. A row
//! that reduces to zero at running total `S` proves a dependent shape of
//! size `S`, so `ρ < S` from then on, and the search never looks past the
//! current `ρ` again. An upper bound on `ρ` from sub-projections (a
//! projection's t is at least each sub-projection's) caps it from the start.

use crate::field::bits::low_bits;
use crate::field::{Digit, Field};
use crate::linalg::{Echelon, Echelon2};
use crate::net::DigitalNet;

/// Rows of every dimension of a net, restricted to its first `k` columns,
/// ready for rank tests.
#[derive(Clone, Debug)]
pub struct RowTable {
    field: Field,
    n_rows: usize,
    n_cols: usize,
    rows: RowData,
}

#[derive(Clone, Debug)]
enum RowData {
    /// Row masks, `masks[dim * r + row]`, bit `c` = column `c < k`.
    Binary(Vec<u64>),
    /// Digit rows of length `k`, `digits[(dim * r + row) * k + c]`.
    Digits(Vec<Digit>),
}

impl RowTable {
    /// The rows of `net` on its first `n_cols` columns (`n_cols <= m`).
    ///
    /// # Panics
    /// When `n_cols` exceeds the net's column count.
    pub fn new(net: &DigitalNet, n_cols: usize) -> Self {
        assert!(n_cols <= net.n_cols(), "more columns than the net has");
        let r = net.n_rows();
        let rows = if net.field().is_binary() {
            let mask = low_bits(n_cols);
            RowData::Binary(
                net.matrices()
                    .iter()
                    .flat_map(|c| (0..r).map(move |k| c.row_mask(k) & mask))
                    .collect(),
            )
        } else {
            let mut d = Vec::with_capacity(net.n_dims() * r * n_cols);
            for c in net.matrices() {
                for k in 0..r {
                    d.extend((0..n_cols).map(|col| c.get(k, col)));
                }
            }
            RowData::Digits(d)
        };
        RowTable {
            field: net.field(),
            n_rows: r,
            n_cols,
            rows,
        }
    }

    /// The column count k the rows are restricted to.
    pub fn n_cols(&self) -> usize {
        self.n_cols
    }

    /// The strength ρ = k - t of the projection on `dims`, at most `upper`.
    pub fn strength(&self, dims: &[usize], upper: usize) -> usize {
        self.strength_impl(dims, upper, false)
    }

    /// Like [`strength`](Self::strength), when `upper` is known to be at
    /// most the strength of every projection on `dims` less one dimension.
    /// Then every shape with a zero part is already known independent, and
    /// only shapes with every part at least 1 are searched (Marion, Godin
    /// and L'Ecuyer's observation) — far fewer in high orders.
    pub fn strength_given_subs(&self, dims: &[usize], upper: usize) -> usize {
        self.strength_impl(dims, upper, dims.len() > 1)
    }

    fn strength_impl(&self, dims: &[usize], upper: usize, positive: bool) -> usize {
        let r = self.n_rows;
        match &self.rows {
            RowData::Binary(masks) => {
                // Up to 16 dimensions without allocating (the common case).
                let mut small: [&[u64]; 16] = [&[]; 16];
                if dims.len() <= 16 {
                    for (slot, &d) in small.iter_mut().zip(dims) {
                        *slot = &masks[d * r..(d + 1) * r];
                    }
                    strength_binary(&small[..dims.len()], self.n_cols, upper, positive)
                } else {
                    let rows: Vec<&[u64]> =
                        dims.iter().map(|&d| &masks[d * r..(d + 1) * r]).collect();
                    strength_binary(&rows, self.n_cols, upper, positive)
                }
            }
            RowData::Digits(digits) => {
                let k = self.n_cols;
                let rows: Vec<&[Digit]> = dims
                    .iter()
                    .map(|&d| &digits[d * r * k..(d + 1) * r * k])
                    .collect();
                strength_digits(self.field, &rows, k, k, upper, positive)
            }
        }
    }

    /// The t-value of the projection on `dims` (k - strength).
    pub fn t_value(&self, dims: &[usize]) -> usize {
        self.n_cols - self.strength(dims, self.n_cols)
    }
}

/// The strength (k - t) of a projection in base 2, at most `upper`:
/// `rows[j][i]` is row i of the projection's j-th matrix as a row mask
/// (bit c = column c), used on its first `k` columns. With `positive`,
/// `upper` must be at most the strength of every sub-projection with one
/// dimension fewer, and only shapes whose every part is at least 1 are
/// searched.
pub fn strength_binary(rows: &[&[u64]], k: usize, upper: usize, positive: bool) -> usize {
    let upper = upper.min(k);
    if rows.is_empty() || upper == 0 {
        return upper;
    }
    let r = rows.iter().map(|x| x.len()).min().unwrap_or(0);
    let mut p = Bin {
        rows,
        mask: low_bits(k),
        e: Echelon2::new(),
    };
    run(&mut p, rows.len(), r, upper, positive && rows.len() > 1)
}

/// Like [`strength_binary`] in any base: `rows[j]` holds the j-th matrix's
/// rows one after another, `row_len` digits each, used on their first `k`
/// (`k <= row_len`).
pub fn strength_digits(
    field: Field,
    rows: &[&[Digit]],
    row_len: usize,
    k: usize,
    upper: usize,
    positive: bool,
) -> usize {
    let upper = upper.min(k);
    if rows.is_empty() || upper == 0 {
        return upper;
    }
    let r = rows.iter().map(|x| x.len() / row_len).min().unwrap_or(0);
    let mut p = Gen {
        rows,
        row_len,
        k,
        e: Echelon::new(field, k),
    };
    run(&mut p, rows.len(), r, upper, positive && rows.len() > 1)
}

/// Push row `row` of projection dimension `j`; pop the last pushed.
trait Pusher {
    fn push(&mut self, j: usize, row: usize) -> bool;
    fn pop(&mut self);
}

struct Bin<'a> {
    rows: &'a [&'a [u64]],
    mask: u64,
    e: Echelon2,
}

impl Pusher for Bin<'_> {
    #[inline]
    fn push(&mut self, j: usize, row: usize) -> bool {
        self.e.push(self.rows[j][row] & self.mask)
    }
    #[inline]
    fn pop(&mut self) {
        self.e.pop()
    }
}

struct Gen<'a> {
    rows: &'a [&'a [Digit]],
    row_len: usize,
    k: usize,
    e: Echelon,
}

impl Pusher for Gen<'_> {
    fn push(&mut self, j: usize, row: usize) -> bool {
        let at = row * self.row_len;
        self.e.push(&self.rows[j][at..at + self.k])
    }
    fn pop(&mut self) {
        self.e.pop()
    }
}

fn run<P: Pusher>(p: &mut P, q: usize, r: usize, upper: usize, positive: bool) -> usize {
    let mut best = upper;
    if positive {
        if q <= upper {
            dfs_positive(p, 0, q, r, 0, &mut best);
        }
    } else {
        dfs(p, 0, q, r, 0, &mut best);
    }
    best
}

/// Like [`dfs`], over shapes whose every part is at least 1: dimension `j`
/// takes 1 or more rows and leaves at least one for each later dimension.
fn dfs_positive<P: Pusher>(p: &mut P, j: usize, q: usize, r: usize, used: usize, best: &mut usize) {
    let later = q - 1 - j;
    let mut pushed = 0;
    while used + pushed + later < *best {
        if pushed >= r || !p.push(j, pushed) {
            // Only a shape with every part >= 1 is news here; with later
            // dimensions still at 0 this one is a sub-projection's shape,
            // independent by assumption — unless it is the last dimension.
            *best = used + pushed + later;
            break;
        }
        pushed += 1;
        if later > 0 {
            dfs_positive(p, j + 1, q, r, used + pushed, best);
        }
    }
    for _ in 0..pushed {
        p.pop();
    }
}

/// Explore every shape whose first parts are fixed by what is pushed
/// (`used` rows so far), dimension `j` next; lower `best` on a dependency.
fn dfs<P: Pusher>(p: &mut P, j: usize, q: usize, r: usize, used: usize, best: &mut usize) {
    let last = j + 1 == q;
    if !last {
        dfs(p, j + 1, q, r, used, best);
    }
    let mut pushed = 0;
    while used + pushed < *best {
        // A row past r is zero: dependent.
        if pushed >= r || !p.push(j, pushed) {
            *best = used + pushed;
            break;
        }
        pushed += 1;
        if !last && used + pushed < *best {
            dfs(p, j + 1, q, r, used + pushed, best);
        }
    }
    for _ in 0..pushed {
        p.pop();
    }
}
