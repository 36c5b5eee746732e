//! The guard against pairs on a few lines (docs/design.md §9).
//!
//! For two dimensions with upper-triangular matrices (nonzero diagonal),
//! rows 0 and 1 of one matrix are independent on any k >= 2 columns, so
//! the pair's strength at prefix k is below 2 — t_k >= k - 1, its first
//! b^k points on b lines — exactly when the two first rows are dependent
//! on the first k columns. That holds for every k up to some K once it
//! holds at K, so a pair is degenerate at some prefix from
//! k0 = [`min_prefix`](crate::verify::degenerate::min_prefix) on iff the
//! first rows agree, up to a factor, on the first k0 columns — what
//! `genmat solve` and `verify` warn about. Comparing those leading rows
//! costs nothing beside the merit, so the solver counts such pairs for
//! every pair of dimensions in different blocks, scored by the merit or
//! not (past 64 dimensions the default merit scores neighbours only), and
//! prefers the candidates that make fewer.

use std::collections::HashMap;

use crate::field::{Digit, Field};
use crate::net::RowMatrix;

/// The first row of a matrix on the first k0 columns, scaled so that its
/// first nonzero digit is 1; `None` for a zero row (on a few lines with
/// every dimension).
type Lead = Option<Vec<Digit>>;

/// Leading rows of placed dimensions, to count clashes with.
pub(super) struct Lines {
    field: Field,
    k0: usize,
    /// How many placed dimensions outside the block have each lead.
    placed: HashMap<Vec<Digit>, usize>,
    /// Placed dimensions outside the block.
    n_placed: usize,
    /// False when m < k0: no prefix is looked at, nothing clashes.
    on: bool,
}

impl Lines {
    /// The leads of every placed dimension not in `block`.
    pub(super) fn new(
        field: Field,
        m: usize,
        mats: &[Option<RowMatrix>],
        block: &[usize],
    ) -> Lines {
        let k0 = crate::verify::degenerate::min_prefix(m);
        let mut lines = Lines {
            field,
            k0,
            placed: HashMap::new(),
            n_placed: 0,
            on: k0 <= m,
        };
        if !lines.on {
            return lines;
        }
        for (d, r) in mats.iter().enumerate() {
            if let Some(r) = r
                && !block.contains(&d)
            {
                lines.n_placed += 1;
                if let Some(l) = lines.lead(r) {
                    *lines.placed.entry(l).or_insert(0) += 1;
                }
            }
        }
        lines
    }

    /// The lead of one matrix.
    fn lead(&self, r: &RowMatrix) -> Lead {
        lead(self.field, self.k0, r)
    }

    /// Pairs (a dimension of `mats`, a placed dimension outside the block)
    /// on a few lines from k0 on.
    pub(super) fn clashes<'a>(&self, mats: impl IntoIterator<Item = &'a RowMatrix>) -> usize {
        if !self.on {
            return 0;
        }
        mats.into_iter()
            .map(|r| match self.lead(r) {
                None => self.n_placed,
                Some(l) => self.placed.get(&l).copied().unwrap_or(0),
            })
            .sum()
    }
}

/// The first row of `r` on the first `k0` columns, scaled so that its
/// first nonzero digit is 1.
fn lead(field: Field, k0: usize, r: &RowMatrix) -> Lead {
    let row: Vec<Digit> = match r {
        RowMatrix::Binary(rows) => (0..k0)
            .map(|c| rows.first().map_or(0, |r0| ((r0 >> c) & 1) as Digit))
            .collect(),
        RowMatrix::Digits(d) => d.iter().take(k0).copied().collect(),
    };
    let first = row.iter().copied().find(|&x| x != 0)?;
    let inv = field.inv(first).expect("nonzero");
    Some(row.iter().map(|&x| field.mul(x, inv)).collect())
}

/// Every block's [`Lines::clashes`] with the placed dimensions outside
/// it, summed over `blocks`, in one pass over the dimensions: the leads
/// are counted once over every placed dimension and once per block, and
/// a block's clashes are the dimensions outside it with its leads. The
/// same count as a [`Lines`] per block, in O(s) rather than O(s · blocks)
/// (4,000 one-dimension blocks took 2.5 s).
pub(super) fn total_clashes<'a>(
    field: Field,
    m: usize,
    mats: &[Option<RowMatrix>],
    blocks: impl IntoIterator<Item = &'a [usize]>,
) -> usize {
    let k0 = crate::verify::degenerate::min_prefix(m);
    if k0 > m {
        return 0;
    }
    let leads: Vec<Option<Lead>> = mats
        .iter()
        .map(|r| r.as_ref().map(|r| lead(field, k0, r)))
        .collect();
    let mut all: HashMap<&Vec<Digit>, usize> = HashMap::new();
    let n_all = leads.iter().flatten().count();
    for l in leads.iter().flatten().flatten() {
        *all.entry(l).or_insert(0) += 1;
    }
    let mut total = 0;
    for block in blocks {
        let mut inside: HashMap<&Vec<Digit>, usize> = HashMap::new();
        let mut n_in = 0;
        for &d in block {
            if let Some(l) = &leads[d] {
                n_in += 1;
                if let Some(l) = l {
                    *inside.entry(l).or_insert(0) += 1;
                }
            }
        }
        for &d in block {
            total += match &leads[d] {
                None => 0,
                Some(None) => n_all - n_in,
                Some(Some(l)) => all[l] - inside[l],
            };
        }
    }
    total
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The one-pass count is the per-block [`Lines`] count, on random
    /// matrices with many repeated leads (few columns drawn), some
    /// dimensions unplaced, blocks of several sizes, in base 2 and 3.
    #[test]
    fn the_one_pass_count_is_the_per_block_count() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        for (base, m) in [(2u64, 12usize), (3, 12), (2, 4)] {
            let field = Field::new(base).unwrap();
            for _ in 0..20 {
                let s = rng.random_range(2..40);
                let mats: Vec<Option<RowMatrix>> = (0..s)
                    .map(|_| {
                        if rng.random_range(0..5) == 0 {
                            return None;
                        }
                        Some(if base == 2 {
                            RowMatrix::Binary((0..m).map(|_| rng.random_range(0..4u64)).collect())
                        } else {
                            RowMatrix::Digits(
                                (0..m * m)
                                    .map(|_| rng.random_range(0..base) as Digit)
                                    .collect(),
                            )
                        })
                    })
                    .collect();
                let mut blocks: Vec<Vec<usize>> = Vec::new();
                let mut d = 0;
                while d < s {
                    let w = rng.random_range(1..4).min(s - d);
                    blocks.push((d..d + w).collect());
                    d += w;
                }
                let want: usize = blocks
                    .iter()
                    .map(|bl| {
                        Lines::new(field, m, &mats, bl)
                            .clashes(bl.iter().filter_map(|&d| mats[d].as_ref()))
                    })
                    .sum();
                let got = total_clashes(field, m, &mats, blocks.iter().map(Vec::as_slice));
                assert_eq!(got, want, "base {base}, s = {s}");
            }
        }
    }

    #[test]
    fn leads_agree_up_to_a_factor_and_on_the_first_columns_only() {
        // Base 3, m = 12 (k0 = 6): row 0 of b is twice row 0 of a on the
        // first 6 columns, then differs; c's row 0 differs at column 5.
        let m = 12;
        let f = Field::new(3).unwrap();
        let mut a = vec![0; m * m];
        let mut b = vec![0; m * m];
        let mut c = vec![0; m * m];
        for i in 0..m {
            a[i * m + i] = 1;
            b[i * m + i] = 2;
            c[i * m + i] = 1;
        }
        for col in 0..m {
            a[col] = [1, 2, 0, 1, 1, 2, 0, 0, 1, 2, 2, 1][col];
            b[col] = f.mul(a[col], 2);
            c[col] = a[col];
        }
        b[7] = 1;
        c[5] = 0;
        let (a, b, c) = (
            RowMatrix::Digits(a),
            RowMatrix::Digits(b),
            RowMatrix::Digits(c),
        );
        let lines = Lines::new(f, m, &[Some(a.clone()), None], &[1]);
        assert_eq!(lines.clashes([&b]), 1);
        assert_eq!(lines.clashes([&c]), 0);
        assert_eq!(lines.clashes([&b, &b, &c]), 2);
        // A zero first row is on a few lines with every placed dimension.
        assert_eq!(lines.clashes([&RowMatrix::Digits(vec![0; m * m])]), 1);
        // Below m = 6 no prefix is looked at.
        let small = Lines::new(f, 5, &[Some(RowMatrix::Digits(vec![0; 25]))], &[1]);
        assert_eq!(small.clashes([&RowMatrix::Digits(vec![0; 25])]), 0);
    }
}
