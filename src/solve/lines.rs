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
//!
//! The same holds one order up for the merit's groups of four
//! ([`crate::spec::Merit::groups`]): a 4-D projection's shape (1, 1, 1, 1)
//! fails at prefix k — so t_k >= k - 3 — exactly when its four first rows
//! are dependent on the first k columns (every other shape of sum 4 lives
//! in a sub-projection). Two base-2 (0,2)-pairs oriented by matrices that
//! commute with their internal solution (I, P) have dependent first rows
//! on every prefix the commuting reaches: pixel + lens measured t_k =
//! k - 3 up to k = 9 on `pathtracer.toml`, a first-digit parity fixed for
//! 512 points, which the max over prefixes does not see. So a group that
//! spans blocks and whose first rows are dependent on the first k0
//! columns counts as a clash too.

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
    /// The groups that touch the block and some placed dimension outside
    /// it (every other dimension placed).
    groups: Vec<Group>,
}

/// A group of four across a block's edge: its dimensions, and the first
/// rows of those outside the block (`None` for those in it).
type Group = (Vec<usize>, Vec<Option<Vec<Digit>>>);

impl Lines {
    /// The leads of every placed dimension not in `block`.
    pub(super) fn new(
        field: Field,
        m: usize,
        mats: &[Option<RowMatrix>],
        block: &[usize],
        groups: &[Vec<usize>],
    ) -> Lines {
        let k0 = crate::verify::degenerate::min_prefix(m);
        let mut lines = Lines {
            field,
            k0,
            placed: HashMap::new(),
            n_placed: 0,
            on: k0 <= m,
            groups: Vec::new(),
        };
        if !lines.on {
            return lines;
        }
        for g in groups {
            let inside = g.iter().filter(|d| block.contains(d)).count();
            if inside == 0 || inside == g.len() {
                continue;
            }
            let rows: Option<Vec<Option<Vec<Digit>>>> = g
                .iter()
                .map(|&d| {
                    if block.contains(&d) {
                        Some(None)
                    } else {
                        mats[d].as_ref().map(|r| Some(first_row(k0, r)))
                    }
                })
                .collect();
            if let Some(rows) = rows {
                lines.groups.push((g.clone(), rows));
            }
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
    /// on a few lines from k0 on, and groups across the block's edge whose
    /// first rows are dependent there; `mats` are the block's dimensions
    /// with their matrices.
    pub(super) fn clashes(&self, mats: &[(usize, &RowMatrix)]) -> usize {
        if !self.on {
            return 0;
        }
        let pairs: usize = mats
            .iter()
            .map(|(_, r)| match self.lead(r) {
                None => self.n_placed,
                Some(l) => self.placed.get(&l).copied().unwrap_or(0),
            })
            .sum();
        let groups = self
            .groups
            .iter()
            .filter(|(g, outside)| {
                let rows: Option<Vec<Vec<Digit>>> = g
                    .iter()
                    .zip(outside)
                    .map(|(d, o)| match o {
                        Some(row) => Some(row.clone()),
                        None => mats
                            .iter()
                            .find(|(x, _)| x == d)
                            .map(|(_, r)| first_row(self.k0, r)),
                    })
                    .collect();
                rows.is_some_and(|rows| dependent(self.field, rows))
            })
            .count();
        pairs + groups
    }
}

/// Row 0 of `r` on its first `k0` columns.
fn first_row(k0: usize, r: &RowMatrix) -> Vec<Digit> {
    match r {
        RowMatrix::Binary(rows) => (0..k0)
            .map(|c| rows.first().map_or(0, |r0| ((r0 >> c) & 1) as Digit))
            .collect(),
        RowMatrix::Digits(d) => d.iter().take(k0).copied().collect(),
    }
}

/// Whether `rows` (equal lengths) are linearly dependent over `field`.
pub(super) fn dependent(field: Field, rows: Vec<Vec<Digit>>) -> bool {
    crate::linalg::rank(field, &rows) < rows.len()
}

/// The first row of `r` on the first `k0` columns, scaled so that its
/// first nonzero digit is 1.
fn lead(field: Field, k0: usize, r: &RowMatrix) -> Lead {
    let row = first_row(k0, r);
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
    groups: &[Vec<usize>],
) -> usize {
    let k0 = crate::verify::degenerate::min_prefix(m);
    if k0 > m {
        return 0;
    }
    let blocks: Vec<&[usize]> = blocks.into_iter().collect();
    let mut block_of: Vec<Option<usize>> = vec![None; mats.len()];
    for (b, block) in blocks.iter().enumerate() {
        for &d in *block {
            block_of[d] = Some(b);
        }
    }
    // A group across blocks is counted from each block it touches.
    let mut total: usize = 0;
    for g in groups {
        let mut touched: Vec<usize> = g.iter().filter_map(|&d| block_of[d]).collect();
        touched.sort_unstable();
        touched.dedup();
        let whole = touched.len() == 1 && g.iter().all(|&d| block_of[d] == Some(touched[0]));
        if whole {
            continue;
        }
        let rows: Option<Vec<Vec<Digit>>> = g
            .iter()
            .map(|&d| mats[d].as_ref().map(|r| first_row(k0, r)))
            .collect();
        if rows.is_some_and(|rows| dependent(field, rows)) {
            total += touched.len();
        }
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
    for block in blocks.iter().copied() {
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
                // Groups of four: random, some inside one block.
                let mut groups: Vec<Vec<usize>> = Vec::new();
                while s >= 4 && groups.len() < 8 {
                    let mut g: Vec<usize> = (0..4).map(|_| rng.random_range(0..s)).collect();
                    g.sort_unstable();
                    g.dedup();
                    if g.len() == 4 {
                        groups.push(g);
                    }
                }
                if let Some(b) = blocks.iter().find(|b| b.len() == 3)
                    && let Some(d) = (0..s).find(|d| !b.contains(d))
                {
                    let mut g = vec![b[0], b[1], b[2], d];
                    g.sort_unstable();
                    groups.push(g);
                }
                let want: usize = blocks
                    .iter()
                    .map(|bl| {
                        let own: Vec<(usize, &RowMatrix)> = bl
                            .iter()
                            .filter_map(|&d| mats[d].as_ref().map(|r| (d, r)))
                            .collect();
                        Lines::new(field, m, &mats, bl, &groups).clashes(&own)
                    })
                    .sum();
                let got = total_clashes(field, m, &mats, blocks.iter().map(Vec::as_slice), &groups);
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
        let lines = Lines::new(f, m, &[Some(a.clone()), None], &[1], &[]);
        assert_eq!(lines.clashes(&[(1, &b)]), 1);
        assert_eq!(lines.clashes(&[(1, &c)]), 0);
        assert_eq!(lines.clashes(&[(1, &b), (1, &b), (1, &c)]), 2);
        // A zero first row is on a few lines with every placed dimension.
        let zero = RowMatrix::Digits(vec![0; m * m]);
        assert_eq!(lines.clashes(&[(1, &zero)]), 1);
        // Below m = 6 no prefix is looked at.
        let small = Lines::new(f, 5, &[Some(RowMatrix::Digits(vec![0; 25]))], &[1], &[]);
        let zero5 = RowMatrix::Digits(vec![0; 25]);
        assert_eq!(small.clashes(&[(1, &zero5)]), 0);
    }

    /// A group of four across blocks clashes exactly when its first rows
    /// are dependent on the first k0 columns: beside the pair (I, P), P
    /// Pascal's matrix, the pair (T, P T) with T = I plus a 1 at row 0,
    /// column 1 has first rows e0 + e1 and 1 + e1, so the four sum to
    /// zero (and no two are proportional: no pair clash); a second pair
    /// with first rows e0 + e1 and 1 + e2 has none. Checked against the
    /// t-value search: the shape (1, 1, 1, 1) fails at k0 in the first
    /// case only.
    #[test]
    fn a_group_with_dependent_first_rows_clashes() {
        let m = 12;
        let f = Field::new(2).unwrap();
        let k0 = crate::verify::degenerate::min_prefix(m);
        let id = RowMatrix::identity(f, m);
        // Pascal: column c has bit i set when C(c, i) is odd.
        let pascal = RowMatrix::Binary(
            (0..m)
                .map(|i| (0..m).filter(|&c| (c & i) == i).map(|c| 1u64 << c).sum())
                .collect(),
        );
        let mats = vec![Some(id.clone()), Some(pascal.clone()), None, None];
        let groups = vec![vec![0, 1, 2, 3]];
        let lines = Lines::new(f, m, &mats, &[2, 3], &groups);
        let mut t = id.masks(m).into_owned();
        t[0] |= 1 << 1;
        let t = RowMatrix::Binary(t);
        let pt = pascal.product(f, m, &t);
        assert_eq!(lines.clashes(&[(2, &t), (3, &pt)]), 1);
        let mut v = pascal.masks(m).into_owned();
        v[0] ^= 1 << 2;
        v[2] |= 1 << 3;
        let v = RowMatrix::Binary(v);
        assert_eq!(lines.clashes(&[(2, &t), (3, &v)]), 0);
        // Outside a group, nothing but pairs counts.
        let none = Lines::new(f, m, &mats, &[2, 3], &[]);
        assert_eq!(none.clashes(&[(2, &t), (3, &pt)]), 0);
        let fair = |c: &RowMatrix, d: &RowMatrix| {
            let rows: Vec<Vec<u64>> = [&id, &pascal, c, d]
                .iter()
                .map(|r| r.masks(m).into_owned())
                .collect();
            let refs: Vec<&[u64]> = rows.iter().map(Vec::as_slice).collect();
            // Positive shapes of sum at most 4: the one shape (1, 1, 1, 1).
            crate::verify::tvalue::strength_binary(&refs, k0, 4, true) == 4
        };
        assert!(!fair(&t, &pt));
        assert!(fair(&t, &v));
    }

    /// `dependent` agrees with trying every nonzero combination, on random
    /// sets of 4 rows of 5 digits in bases 2, 3 and 5.
    #[test]
    fn dependence_is_what_every_combination_says() {
        use rand::{RngExt, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for base in [2u64, 3, 5] {
            let f = Field::new(base).unwrap();
            let (mut yes, mut no) = (0, 0);
            for _ in 0..300 {
                let rows: Vec<Vec<Digit>> = (0..4)
                    .map(|_| {
                        (0..5)
                            .map(|_| rng.random_range(0..base.min(3)) as Digit)
                            .collect()
                    })
                    .collect();
                let mut brute = false;
                for code in 1..base.pow(4) {
                    let coef: Vec<Digit> = (0..4)
                        .map(|i| ((code / base.pow(i)) % base) as Digit)
                        .collect();
                    let zero = (0..5).all(|c| {
                        (0..4).fold(0, |acc, i| f.add(acc, f.mul(coef[i], rows[i][c]))) == 0
                    });
                    brute |= zero;
                }
                assert_eq!(dependent(f, rows.clone()), brute, "base {base}: {rows:?}");
                if brute { yes += 1 } else { no += 1 }
            }
            assert!(
                yes > 10 && no > 10,
                "base {base}: {yes} dependent, {no} not"
            );
        }
    }
}
