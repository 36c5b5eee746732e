//! Verification of digital nets against the definition: exact t-values of
//! the whole net, of every projection up to an order, and of every prefix
//! (the first b^k points).
//!
//! [`tvalue`] is the rank method (depth-first over shapes with an
//! incremental echelon basis, lower bounds from sub-projections, bit-packed
//! in base 2); [`brute`] is the independent oracle that counts points per
//! elementary interval. [`verify`] runs either over many projections, in
//! parallel on rayon with the `parallel` feature; its results do not depend
//! on the thread count.

pub mod brute;
pub mod compare;
pub mod degenerate;
pub mod merit;
pub mod spec_check;
pub mod tvalue;

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicUsize, Ordering};

use serde::Serialize;

pub use tvalue::RowTable;

use crate::dims::check_dims;
use crate::error::{Error, Result};
use crate::net::DigitalNet;

/// The t-value of the projection of `net` on `dims` (all its columns).
///
/// # Errors
/// When a dimension does not exist.
pub fn t_value(net: &DigitalNet, dims: &[usize]) -> Result<usize> {
    check_dims(dims, net.n_dims(), "the net")?;
    Ok(RowTable::new(net, net.n_cols()).t_value(dims))
}

/// What to compute.
#[derive(Clone, Debug)]
pub struct VerifyOptions {
    /// Projections of every order 1..=max_order (default 2).
    pub max_order: usize,
    /// Restrict to these dimensions (default: all).
    pub dims: Option<Vec<usize>>,
    /// Also the t-value of the selected dimensions at every prefix k = 1..m.
    pub prefixes: bool,
    /// Count points per elementary interval instead of ranks (small nets).
    pub brute_force: bool,
    /// Worker threads (default: rayon's global pool).
    pub threads: Option<usize>,
    /// The whole-net t is skipped when its search would visit more shapes
    /// than this (default 2e9): reported as `None` with a note.
    pub max_shapes: f64,
}

impl Default for VerifyOptions {
    fn default() -> Self {
        VerifyOptions {
            max_order: 2,
            dims: None,
            prefixes: false,
            brute_force: false,
            threads: None,
            max_shapes: 2e9,
        }
    }
}

/// The t-value of one projection.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Projection {
    /// Dimension indices of the net (0-based).
    pub dims: Vec<usize>,
    /// Its t-value.
    pub t: usize,
}

/// The t-value of the first b^m points (the first m columns).
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct PrefixT {
    /// The column count.
    pub m: usize,
    /// The t-value there, `None` when skipped for size.
    pub t: Option<usize>,
}

/// Everything [`verify`] found.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Report {
    /// b.
    pub base: u32,
    /// m (columns used).
    pub m: usize,
    /// s (dimensions selected).
    pub s: usize,
    /// The t-value of all selected dimensions together; `None` when the
    /// search was too large (see `notes`).
    pub t: Option<usize>,
    /// Every projection of order 1..=max_order, by order, then dims.
    pub projections: Vec<Projection>,
    /// Largest t per order.
    pub max_t_by_order: BTreeMap<usize, usize>,
    /// Sum of t per order.
    pub sum_t_by_order: BTreeMap<usize, usize>,
    /// Per prefix size, with `prefixes`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub prefixes: Option<Vec<PrefixT>>,
    /// Remarks (skipped computations).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// Progress of a long verification.
#[derive(Clone, Copy, Debug)]
pub struct Progress {
    /// The projection order being computed.
    pub order: usize,
    /// Projections of that order done.
    pub done: usize,
    /// Projections of that order in all.
    pub total: usize,
}

/// `binom[n][k]` for `n <= max_n`, `k <= max_k`, saturating.
fn binomials(max_n: usize, max_k: usize) -> Vec<Vec<usize>> {
    let mut b = vec![vec![0usize; max_k + 1]; max_n + 1];
    for n in 0..=max_n {
        b[n][0] = 1;
        for k in 1..=max_k.min(n) {
            b[n][k] = b[n - 1][k - 1].saturating_add(b[n - 1][k]);
        }
    }
    b
}

/// Colexicographic rank of a sorted combination.
fn colex_rank(combo: &[usize], binom: &[Vec<usize>]) -> usize {
    combo
        .iter()
        .enumerate()
        .map(|(i, &c)| binom[c][i + 1])
        .sum()
}

/// Every sorted `k`-subset of `0..n`, lexicographic.
fn combinations(n: usize, k: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    if k > n {
        return out;
    }
    let mut c: Vec<usize> = (0..k).collect();
    loop {
        out.push(c.clone());
        let Some(i) = (0..k).rev().find(|&i| c[i] < n - k + i) else {
            return out;
        };
        c[i] += 1;
        for j in i + 1..k {
            c[j] = c[j - 1] + 1;
        }
    }
}

/// Approximate count of shapes the rank search visits for `q` dimensions
/// and strength bound `rho`: C(rho + q, q).
fn shape_count(rho: usize, q: usize) -> f64 {
    (1..=q).fold(1.0, |acc, i| acc * (rho + i) as f64 / i as f64)
}

/// Compute t-values of `net` as `options` asks. `progress` is called as
/// projections finish (from worker threads).
///
/// # Errors
/// When a dimension does not exist, `max_order` is 0, or brute force is
/// asked for a net too large for it.
pub fn verify(
    net: &DigitalNet,
    options: &VerifyOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Report> {
    let dims: Vec<usize> = match &options.dims {
        Some(d) => {
            check_dims(d, net.n_dims(), "the net")?;
            d.clone()
        }
        None => (0..net.n_dims()).collect(),
    };
    if dims.is_empty() {
        return Err(Error::invalid("no dimensions selected"));
    }
    if options.max_order == 0 {
        return Err(Error::invalid("--max-order must be at least 1"));
    }
    if options.brute_force && net.n_points() > brute::MAX_POINTS {
        return Err(Error::invalid(format!(
            "brute force counts every point: b^m = {} is more than {}; use --m to keep fewer columns",
            net.n_points(),
            brute::MAX_POINTS
        )));
    }
    crate::par::with_threads(options.threads, || run(net, &dims, options, progress))?
}

fn run(
    net: &DigitalNet,
    dims: &[usize],
    options: &VerifyOptions,
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<Report> {
    let m = net.n_cols();
    let n = dims.len();
    let table = RowTable::new(net, m);
    let max_order = options.max_order.min(n);
    let binom = binomials(n, max_order);
    let mut projections = Vec::new();
    let mut max_t = BTreeMap::new();
    let mut sum_t = BTreeMap::new();
    let mut notes = Vec::new();
    // Strengths of the previous order, by colex rank.
    let mut prev: Vec<u8> = Vec::new();
    let mut min_rho = m;
    for order in 1..=max_order {
        let combos = combinations(n, order);
        let total = combos.len();
        let done = AtomicUsize::new(0);
        let prev_ref = &prev;
        let binom_ref = &binom;
        let table_ref = &table;
        let results: Vec<Result<(usize, usize)>> = crate::par::map_in_order(combos, |combo| {
            let net_dims: Vec<usize> = combo.iter().map(|&p| dims[p]).collect();
            let rho = if options.brute_force {
                m - brute::t_value(net, &net_dims)?
            } else {
                // A projection is no stronger than any sub-projection.
                let mut upper = m;
                if order > 1 {
                    let mut sub = Vec::with_capacity(order - 1);
                    for skip in 0..order {
                        sub.clear();
                        sub.extend(
                            combo
                                .iter()
                                .enumerate()
                                .filter(|&(i, _)| i != skip)
                                .map(|(_, &c)| c),
                        );
                        upper = upper.min(prev_ref[colex_rank(&sub, binom_ref)] as usize);
                    }
                }
                table_ref.strength_given_subs(&net_dims, upper)
            };
            let d = done.fetch_add(1, Ordering::Relaxed) + 1;
            if d % 256 == 0 || d == total {
                progress(Progress {
                    order,
                    done: d,
                    total,
                });
            }
            Ok((colex_rank(&combo, binom_ref), rho))
        });
        let mut cur = vec![0u8; binom[n][order]];
        let combos = combinations(n, order);
        for (combo, res) in combos.into_iter().zip(results) {
            let (rank, rho) = res?;
            cur[rank] = rho as u8;
            min_rho = min_rho.min(rho);
            let t = m - rho;
            let worst = max_t.entry(order).or_insert(0);
            *worst = (*worst).max(t);
            *sum_t.entry(order).or_insert(0) += t;
            projections.push(Projection {
                dims: combo.iter().map(|&p| dims[p]).collect(),
                t,
            });
        }
        prev = cur;
    }
    let whole = |table: &RowTable,
                 k: usize,
                 upper: usize,
                 notes: &mut Vec<String>|
     -> Result<Option<usize>> {
        if options.brute_force {
            let sub = net.with_cols(k)?;
            return Ok(Some(brute::t_value(&sub, dims)?));
        }
        if shape_count(upper, n) > options.max_shapes {
            notes.push(format!(
                "t of all {n} dimensions at m = {k} skipped: the search would visit about {:.1e} shapes",
                shape_count(upper, n)
            ));
            return Ok(None);
        }
        Ok(Some(k - table.strength(dims, upper)))
    };
    let t = if n == max_order {
        projections.last().map(|p| p.t)
    } else {
        whole(&table, m, min_rho, &mut notes)?
    };
    let prefixes = if options.prefixes {
        let mut v = Vec::with_capacity(m);
        for k in 1..=m {
            let tk = if k == m {
                t
            } else {
                whole(&RowTable::new(net, k), k, k, &mut notes)?
            };
            v.push(PrefixT { m: k, t: tk });
        }
        Some(v)
    } else {
        None
    };
    Ok(Report {
        base: net.base(),
        m,
        s: n,
        t,
        projections,
        max_t_by_order: max_t,
        sum_t_by_order: sum_t,
        prefixes,
        notes,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn combinations_and_ranks_agree() {
        let binom = binomials(7, 3);
        let c = combinations(7, 3);
        assert_eq!(c.len(), 35);
        let mut ranks: Vec<usize> = c.iter().map(|x| colex_rank(x, &binom)).collect();
        ranks.sort_unstable();
        assert_eq!(ranks, (0..35).collect::<Vec<_>>());
    }
}
