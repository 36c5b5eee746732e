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
pub mod walsh;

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
    /// `Some(k)`: keep only the k worst projections in the report (ties by
    /// dimensions), so memory does not grow with their count; the per-order
    /// max and sum still cover every projection.
    pub keep_worst: Option<usize>,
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
            keep_worst: None,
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
    /// Projections per order (all of them, also when only the worst are
    /// listed in `projections`).
    pub count_by_order: BTreeMap<usize, u128>,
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

/// Keep the `k` projections with the largest t (ties: by order, then
/// dimensions), in the report's order (by order, then dimensions).
fn trim_worst(projections: &mut Vec<Projection>, k: usize) {
    projections.sort_by(|a, b| {
        b.t.cmp(&a.t)
            .then(a.dims.len().cmp(&b.dims.len()))
            .then(a.dims.cmp(&b.dims))
    });
    projections.truncate(k);
    projections.sort_by(|a, b| a.dims.len().cmp(&b.dims.len()).then(a.dims.cmp(&b.dims)));
}

/// Colexicographic rank of a sorted combination.
fn colex_rank(combo: &[usize], binom: &[Vec<usize>]) -> usize {
    combo
        .iter()
        .enumerate()
        .map(|(i, &c)| binom[c][i + 1])
        .sum()
}

/// Approximate count of shapes the rank search visits for `q` dimensions
/// and strength bound `rho`: C(rho + q, q).
fn shape_count(rho: usize, q: usize) -> f64 {
    (1..=q).fold(1.0, |acc, i| acc * (rho + i) as f64 / i as f64)
}

/// An upper estimate of the shapes the whole-net t search of `n_dims`
/// dimensions at `m` columns visits.
pub fn whole_net_shapes(n_dims: usize, m: usize) -> f64 {
    shape_count(m, n_dims)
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
        return Err(Error::invalid("max_order must be at least 1"));
    }
    if options.brute_force && net.n_points() > brute::MAX_POINTS {
        return Err(Error::invalid(format!(
            "brute force counts every point: b^m = {} is more than {}; keep fewer columns",
            net.n_points(),
            brute::MAX_POINTS
        )));
    }
    crate::par::with_threads(options.threads, || run(net, &dims, options, progress))?
}

/// Projections are enumerated and scored in chunks of this many, so that
/// memory does not grow with their count.
const CHUNK: usize = 1 << 15;

/// The strengths of one order are kept (for the next order's bounds) only
/// when there are at most this many.
const MAX_KEPT_STRENGTHS: u128 = 1 << 28;

use crate::combin::next_combination;

/// C(n, k) without overflow (saturating at u128::MAX).
fn binomial(n: usize, k: usize) -> u128 {
    if k > n {
        return 0;
    }
    (0..k).fold(1u128, |acc, i| {
        acc.saturating_mul((n - i) as u128) / (i as u128 + 1)
    })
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
    let mut projections: Vec<Projection> = Vec::new();
    let mut max_t = BTreeMap::new();
    let mut sum_t = BTreeMap::new();
    let mut count_by_order = BTreeMap::new();
    let mut notes = Vec::new();
    // Strengths of the previous order, by colex rank (when not too many).
    let mut prev: Option<Vec<u8>> = None;
    let mut binom = binomials(n, 1);
    let mut min_rho = m;
    let keep = options.keep_worst;
    for order in 1..=max_order {
        let total_u = binomial(n, order);
        let total = usize::try_from(total_u).unwrap_or(usize::MAX);
        let keep_this = total_u <= MAX_KEPT_STRENGTHS && order < max_order;
        if keep_this || prev.is_some() {
            binom = binomials(n, order);
        }
        let mut cur: Option<Vec<u8>> = keep_this.then(|| vec![0u8; total]);
        let done = AtomicUsize::new(0);
        let mut combo: Vec<usize> = (0..order).collect();
        let mut more = true;
        let mut order_max = 0usize;
        let mut order_sum = 0usize;
        let mut kept_min_t = 0usize;
        while more {
            // A chunk of combinations, flat: `order` indices each.
            let mut flat: Vec<usize> = Vec::with_capacity(CHUNK * order);
            while more && flat.len() < CHUNK * order {
                flat.extend_from_slice(&combo);
                more = next_combination(&mut combo, n);
            }
            let chunk: Vec<&[usize]> = flat.chunks_exact(order).collect();
            let prev_ref = prev.as_deref();
            let binom_ref = &binom;
            let table_ref = &table;
            let results: Vec<Result<usize>> = crate::par::map_in_order(chunk.clone(), |c| {
                let net_dims: Vec<usize> = c.iter().map(|&p| dims[p]).collect();
                let rho = if options.brute_force {
                    m - brute::t_value(net, &net_dims)?
                } else if let (Some(prev), true) = (prev_ref, order > 1) {
                    // A projection is no stronger than any sub-projection.
                    let mut upper = m;
                    let mut sub = Vec::with_capacity(order - 1);
                    for skip in 0..order {
                        sub.clear();
                        sub.extend(
                            c.iter()
                                .enumerate()
                                .filter(|&(i, _)| i != skip)
                                .map(|(_, &x)| x),
                        );
                        upper = upper.min(prev[colex_rank(&sub, binom_ref)] as usize);
                    }
                    table_ref.strength_given_subs(&net_dims, upper)
                } else {
                    table_ref.strength(&net_dims, m)
                };
                let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                if d.is_multiple_of(256) || d == total {
                    progress(Progress {
                        order,
                        done: d,
                        total,
                    });
                }
                Ok(rho)
            });
            for (c, res) in chunk.into_iter().zip(results) {
                let rho = res?;
                if let Some(cur) = cur.as_mut() {
                    cur[colex_rank(c, &binom)] = rho as u8;
                }
                min_rho = min_rho.min(rho);
                let t = m - rho;
                order_max = order_max.max(t);
                order_sum += t;
                // With a bound on what is kept, a projection that ties the
                // worst kept comes later in order and loses the tie.
                if keep.is_none_or(|k| projections.len() < k || t > kept_min_t) {
                    projections.push(Projection {
                        dims: c.iter().map(|&p| dims[p]).collect(),
                        t,
                    });
                }
                if let Some(k) = keep
                    && projections.len() >= 2 * k.max(1024)
                {
                    trim_worst(&mut projections, k);
                    kept_min_t = projections.iter().map(|p| p.t).min().unwrap_or(0);
                }
            }
        }
        max_t.insert(order, order_max);
        sum_t.insert(order, order_sum);
        count_by_order.insert(order, total_u);
        if order < max_order && cur.is_none() {
            notes.push(format!(
                "order {}: {total_u} projections, too many to keep for the next order's bounds; its projections are searched in full",
                order
            ));
        }
        prev = cur;
    }
    if let Some(k) = keep {
        let all: u128 = (1..=max_order).map(|q| binomial(n, q)).sum();
        if all > k as u128 {
            trim_worst(&mut projections, k);
            notes.push(format!(
                "projections: the {k} worst of {all} are listed; max and sum cover all of them"
            ));
        }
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
                "t of all {n} dimensions at m = {k} skipped: the search would visit about {:.1e} shapes (--whole computes it anyway)",
                shape_count(upper, n)
            ));
            return Ok(None);
        }
        Ok(Some(k - table.strength(dims, upper)))
    };
    let t = if n == max_order {
        max_t.get(&n).copied()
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
        count_by_order,
        prefixes,
        notes,
    })
}

/// A one-line summary of `net`'s t-values: the whole net (when its search
/// is affordable) and the max and sum per order up to 3, for up to 64
/// dimensions (empty past that).
pub fn t_summary(net: &DigitalNet) -> Option<String> {
    if net.n_dims() > 64 {
        return None;
    }
    let opts = VerifyOptions {
        max_order: 3.min(net.n_dims()),
        keep_worst: Some(0),
        max_shapes: 1e8,
        ..Default::default()
    };
    let r = verify(net, &opts, &|_| {}).ok()?;
    let mut parts = vec![match r.t {
        Some(t) => format!("t = {t}"),
        None => "t of the whole net not computed".to_string(),
    }];
    for (q, max) in &r.max_t_by_order {
        parts.push(format!(
            "order {q}: max t {max}, sum {}",
            r.sum_t_by_order[q]
        ));
    }
    Some(format!("verified: {}", parts.join("; ")))
}

#[cfg(test)]
mod tests {
    use super::*;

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

    #[test]
    fn next_combination_walks_every_subset_once() {
        let all = combinations(9, 4);
        let mut c: Vec<usize> = (0..4).collect();
        let mut walked = vec![c.clone()];
        while next_combination(&mut c, 9) {
            walked.push(c.clone());
        }
        assert_eq!(walked, all);
        assert_eq!(binomial(9, 4), all.len() as u128);
        assert_eq!(binomial(21201, 2), 224_730_600);
    }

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
