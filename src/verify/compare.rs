//! A net against a baseline (Joe–Kuo Sobol' by default in the CLI): per
//! order and prefix size, the largest and the summed t of both, and how
//! many projections are better, equal or worse. The regression gate of
//! docs/design.md §9. Beside the t-values, the Walsh figure ([`super::walsh`])
//! of both: what the failures cost a smooth integrand, Owen-scrambled.

use std::collections::BTreeMap;

use serde::Serialize;

use super::merit::{subsets, t_profile};
use super::walsh::walsh_profile;
use crate::error::{Error, Result};
use crate::net::DigitalNet;

/// One order at one prefix size.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct CompareRow {
    /// The projection order.
    pub order: usize,
    /// The prefix size k (the first b^k points).
    pub k: usize,
    /// Projections compared.
    pub count: usize,
    /// Largest t of the net.
    pub net_max: usize,
    /// Sum of t of the net.
    pub net_sum: usize,
    /// Largest t of the baseline.
    pub base_max: usize,
    /// Sum of t of the baseline.
    pub base_sum: usize,
    /// Projections where the net's t is lower.
    pub better: usize,
    /// Projections where both are equal.
    pub equal: usize,
    /// Projections where the net's t is higher.
    pub worse: usize,
}

impl CompareRow {
    /// True when the net's max or sum exceeds the baseline's.
    pub fn net_is_worse(&self) -> bool {
        self.net_max > self.base_max || self.net_sum > self.base_sum
    }
}

/// A projection where the net's t is above the baseline's.
#[derive(Clone, Debug, PartialEq, Eq, Serialize)]
pub struct Regression {
    /// Its dimensions.
    pub dims: Vec<usize>,
    /// The prefix size.
    pub k: usize,
    /// The net's t.
    pub net_t: usize,
    /// The baseline's t.
    pub base_t: usize,
}

/// The Walsh figure of one order at one prefix size.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WalshRow {
    /// The projection order.
    pub order: usize,
    /// The prefix size.
    pub k: usize,
    /// The net's W_q (summed over its projections of this order).
    pub net: f64,
    /// The baseline's.
    pub base: f64,
}

/// Both nets' Walsh figures.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct WalshComparison {
    /// Rows by order, then prefix size (the sizes compared).
    pub rows: Vec<WalshRow>,
    /// Per order: the geometric mean over every prefix size 1..=to (where
    /// both are positive) of net / baseline, the figure that follows the
    /// ratio of RMSEs over N in the error study.
    pub geomean: Vec<(usize, f64)>,
}

/// Everything [`compare`] found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Comparison {
    /// The dimensions compared (indices of both nets).
    pub dims: Vec<usize>,
    /// Rows by order, then prefix size.
    pub rows: Vec<CompareRow>,
    /// Any row where the net's max or sum is above the baseline's.
    pub net_is_worse: bool,
    /// At the last prefix size compared, the (up to 10) projections whose t
    /// exceeds the baseline's most.
    pub regressions: Vec<Regression>,
    /// The Walsh figures of the orders compared; `None` when no order is
    /// compared or b^to points times the dimensions exceed
    /// [`super::walsh::MAX_WALSH_WORK`]. Not part of
    /// [`Comparison::net_is_worse`].
    pub walsh: Option<WalshComparison>,
}

/// Projections measured at a time by [`compare`]: the t-values of both
/// nets at up to 64 prefixes, about 16 MB.
const COMPARE_CHUNK: usize = 16_384;

/// Regressions worst first: the largest excess, then the lower order,
/// then the dimensions.
fn by_excess(r: &Regression, s: &Regression) -> std::cmp::Ordering {
    (s.net_t - s.base_t)
        .cmp(&(r.net_t - r.base_t))
        .then(r.dims.len().cmp(&s.dims.len()))
        .then(r.dims.cmp(&s.dims))
}

/// Sort regressions worst first ([`by_excess`]) and keep the first 10.
fn worst_first(regressions: &mut Vec<Regression>) {
    regressions.sort_by(by_excess);
    regressions.truncate(10);
}

/// The baseline `sobol` names: Joe–Kuo Sobol' with as many dimensions as
/// `net`, `m` columns and its rows (at most 64).
///
/// # Errors
/// When `net` has more dimensions than the Joe–Kuo table, or `m` is not a
/// valid column count.
pub fn sobol_baseline(net: &DigitalNet, m: usize) -> Result<DigitalNet> {
    let table = crate::net::JoeKuoTable::embedded();
    if net.n_dims() > table.n_dims() {
        return Err(Error::invalid(format!(
            "the net has {} dimensions; the Joe–Kuo table {}",
            net.n_dims(),
            table.n_dims()
        )));
    }
    let dims: Vec<usize> = (0..net.n_dims()).collect();
    DigitalNet::sobol(table, &dims, m, net.n_rows().min(64))
}

/// The orders asked for that `dims` has, sorted and once each, when the
/// projections they make are few enough to compare.
fn checked_orders(orders: &[usize], dims: &[usize]) -> Result<Vec<usize>> {
    let mut orders: Vec<usize> = orders
        .iter()
        .copied()
        .filter(|&q| q >= 1 && q <= dims.len())
        .collect();
    orders.sort_unstable();
    orders.dedup();
    // Counted before any is measured; they stream through in chunks, so
    // the bound is on the time, not the memory.
    let count: f64 = orders
        .iter()
        .map(|&q| crate::combin::binomial_f64(dims.len(), q))
        .sum();
    if count > crate::limits::MAX_COMPARE_PROJECTIONS {
        return Err(Error::invalid(format!(
            "orders up to {} over {} dimensions are {count:.3e} projections; at most {:.1e} are compared (the t-values of both nets at every prefix): lower --max-order or compare fewer --dims",
            orders.iter().max().copied().unwrap_or(0),
            dims.len(),
            crate::limits::MAX_COMPARE_PROJECTIONS
        )));
    }
    Ok(orders)
}

/// The two nets compared, over the prefix sizes `from..=to`.
struct Both<'a> {
    net: &'a DigitalNet,
    baseline: &'a DigitalNet,
    from: usize,
    to: usize,
    threads: Option<usize>,
}

impl Both<'_> {
    /// One row per prefix size for the projections of order `q` over
    /// `dims`, measured [`COMPARE_CHUNK`] at a time; those worse than the
    /// baseline at `to` join `regressions` (the 10 worst kept).
    fn order_rows(
        &self,
        dims: &[usize],
        q: usize,
        regressions: &mut Vec<Regression>,
    ) -> Result<Vec<CompareRow>> {
        let (from, to) = (self.from, self.to);
        let mut rows: Vec<CompareRow> = (from..=to)
            .map(|k| CompareRow {
                order: q,
                k,
                count: 0,
                net_max: 0,
                net_sum: 0,
                base_max: 0,
                base_sum: 0,
                better: 0,
                equal: 0,
                worse: 0,
            })
            .collect();
        let mut idx: Vec<usize> = (0..q).collect();
        let mut more = true;
        while more {
            let mut chunk: Vec<Vec<usize>> = Vec::with_capacity(COMPARE_CHUNK);
            while more && chunk.len() < COMPARE_CHUNK {
                chunk.push(idx.iter().map(|&i| dims[i]).collect());
                more = crate::combin::next_combination(&mut idx, dims.len());
            }
            let projections: BTreeMap<usize, Vec<Vec<usize>>> = [(q, chunk)].into_iter().collect();
            let a = t_profile(self.net, projections.clone(), from, to, self.threads)?;
            let b = t_profile(self.baseline, projections.clone(), from, to, self.threads)?;
            for (row, k) in rows.iter_mut().zip(from..=to) {
                let (ta, tb) = (a.at(q, k), b.at(q, k));
                row.count += ta.len();
                row.net_max = row.net_max.max(a.max(q, k));
                row.net_sum += a.sum(q, k);
                row.base_max = row.base_max.max(b.max(q, k));
                row.base_sum += b.sum(q, k);
                for (x, y) in ta.iter().zip(tb) {
                    match x.cmp(y) {
                        std::cmp::Ordering::Less => row.better += 1,
                        std::cmp::Ordering::Equal => row.equal += 1,
                        std::cmp::Ordering::Greater => row.worse += 1,
                    }
                }
            }
            for ((p, &x), &y) in projections[&q].iter().zip(a.at(q, to)).zip(b.at(q, to)) {
                if x > y {
                    regressions.push(Regression {
                        dims: p.clone(),
                        k: to,
                        net_t: x,
                        base_t: y,
                    });
                }
            }
            worst_first(regressions);
        }
        Ok(rows)
    }

    /// Both nets' Walsh figures of `orders` over `dims` at each prefix
    /// size, with the geometric mean of their ratio over k = 1..to per
    /// order; `None` when no order is compared or either has no figure.
    fn walsh(&self, dims: &[usize], orders: &[usize]) -> Result<Option<WalshComparison>> {
        let (from, to) = (self.from, self.to);
        let Some(&max_order) = orders.last() else {
            return Ok(None);
        };
        let (Some(wa), Some(wb)) = (
            walsh_profile(self.net, dims, max_order, 1, to)?,
            walsh_profile(self.baseline, dims, max_order, 1, to)?,
        ) else {
            return Ok(None);
        };
        let mut rows = Vec::new();
        let mut geomean = Vec::new();
        for &q in orders {
            for k in from..=to {
                rows.push(WalshRow {
                    order: q,
                    k,
                    net: wa.at(q, k),
                    base: wb.at(q, k),
                });
            }
            let logs: Vec<f64> = (1..=to)
                .filter(|&k| wa.at(q, k) > 0.0 && wb.at(q, k) > 0.0)
                .map(|k| (wa.at(q, k) / wb.at(q, k)).ln())
                .collect();
            if !logs.is_empty() {
                geomean.push((q, (logs.iter().sum::<f64>() / logs.len() as f64).exp()));
            }
        }
        Ok(Some(WalshComparison { rows, geomean }))
    }
}

/// Compare the projections of orders `orders` over `dims` of `net` and
/// `baseline` at the prefix sizes `from..=to`.
///
/// # Errors
/// When the nets differ in base, a dimension is missing from either, or
/// the prefix range exceeds either net's columns.
pub fn compare(
    net: &DigitalNet,
    baseline: &DigitalNet,
    dims: &[usize],
    orders: &[usize],
    from: usize,
    to: usize,
    threads: Option<usize>,
) -> Result<Comparison> {
    if net.base() != baseline.base() {
        return Err(Error::invalid(format!(
            "the net is base {} and the baseline base {}: t-values compare only in one base",
            net.base(),
            baseline.base()
        )));
    }
    let orders = checked_orders(orders, dims)?;
    let both = Both {
        net,
        baseline,
        from,
        to,
        threads,
    };
    let mut rows: Vec<CompareRow> = Vec::new();
    let mut regressions: Vec<Regression> = Vec::new();
    for &q in &orders {
        rows.extend(both.order_rows(dims, q, &mut regressions)?);
    }
    if orders.is_empty() {
        // Nothing to measure, but the prefix range is checked as ever.
        t_profile(net, BTreeMap::new(), from, to, threads)?;
        t_profile(baseline, BTreeMap::new(), from, to, threads)?;
    }
    Ok(Comparison {
        dims: dims.to_vec(),
        net_is_worse: rows.iter().any(|r| r.net_is_worse()),
        rows,
        regressions,
        walsh: both.walsh(dims, &orders)?,
    })
}

/// Most dimensions [`far_above`] looks at: every projection of order 2 to
/// 4 of 16 dimensions is 2,380 projections at each prefix.
pub const FAR_ABOVE_MAX_DIMS: usize = 16;

/// The projections of orders 2 to `max_order` over `dims` whose t-value at
/// some prefix size `1..=to` is more than `margin` above the baseline's
/// (what a renderer integrating them would feel), worst first: one entry
/// per projection, at the prefix where it is furthest above (the smallest
/// such k). Empty past [`FAR_ABOVE_MAX_DIMS`] dimensions.
///
/// # Errors
/// As [`compare`].
pub fn far_above(
    net: &DigitalNet,
    baseline: &DigitalNet,
    dims: &[usize],
    max_order: usize,
    margin: usize,
    to: usize,
    threads: Option<usize>,
) -> Result<Vec<Regression>> {
    if dims.len() > FAR_ABOVE_MAX_DIMS || net.base() != baseline.base() {
        return Ok(Vec::new());
    }
    let projections: BTreeMap<usize, Vec<Vec<usize>>> = (2..=max_order.min(dims.len()))
        .map(|q| (q, subsets(dims, q)))
        .collect();
    if projections.is_empty() {
        return Ok(Vec::new());
    }
    let a = t_profile(net, projections.clone(), 1, to, threads)?;
    let b = t_profile(baseline, projections.clone(), 1, to, threads)?;
    let mut out: Vec<Regression> = Vec::new();
    for (&q, projs) in &projections {
        for (i, p) in projs.iter().enumerate() {
            let worst = (1..=to)
                .map(|k| (a.at(q, k)[i], b.at(q, k)[i], k))
                .filter(|&(x, y, _)| x > y + margin)
                .max_by(|(x1, y1, k1), (x2, y2, k2)| (x1 - y1).cmp(&(x2 - y2)).then(k2.cmp(k1)));
            if let Some((net_t, base_t, k)) = worst {
                out.push(Regression {
                    dims: p.clone(),
                    k,
                    net_t,
                    base_t,
                });
            }
        }
    }
    out.sort_by(by_excess);
    Ok(out)
}
