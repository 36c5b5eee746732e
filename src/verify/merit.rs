//! The figure of merit of a net, computed by the verifier from exact
//! t-values (docs/design.md §9): for each scored order q and prefix size k, the
//! t-value `t_k(P)` of every scored projection P on the first b^k points,
//! and per (q, k) their maximum and sum. `genmat verify --spec`, `genmat
//! compare` and the report `genmat solve` writes all come from here, never
//! from the search's own bookkeeping.

use std::collections::BTreeMap;

use serde::Serialize;

use super::tvalue::RowTable;
use crate::error::{Error, Result};
use crate::net::DigitalNet;
use crate::spec::Merit;

/// Exact t-values of a set of projections at a range of prefix sizes.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TProfile {
    /// The first prefix size.
    pub from: usize,
    /// The last prefix size.
    pub to: usize,
    /// The projections of each order (dimension indices, ascending).
    pub projections: BTreeMap<usize, Vec<Vec<usize>>>,
    /// `t[q][k - from][i]`: the t-value of projection i of order q on the
    /// first b^k points.
    pub t: BTreeMap<usize, Vec<Vec<usize>>>,
}

impl TProfile {
    /// The largest t of order q at prefix size k (0 with no projection).
    pub fn max(&self, q: usize, k: usize) -> usize {
        self.at(q, k).iter().copied().max().unwrap_or(0)
    }

    /// The sum of t of order q at prefix size k.
    pub fn sum(&self, q: usize, k: usize) -> usize {
        self.at(q, k).iter().sum()
    }

    /// The t-values of order q at prefix size k, one per projection.
    pub fn at(&self, q: usize, k: usize) -> &[usize] {
        self.t
            .get(&q)
            .and_then(|v| v.get(k.wrapping_sub(self.from)))
            .map_or(&[], |v| v.as_slice())
    }
}

pub use crate::combin::subsets;

/// The t-values of `projections` (by order) of `net` at every prefix size
/// `from..=to`, by the rank method. A projection of order q uses the
/// strengths of its sub-projections of order q − 1 as an upper bound when
/// they are among the projections too (or q = 2: 1-D strengths are always
/// computed), and searches every shape otherwise.
///
/// # Errors
/// When the range is empty or exceeds the net's columns, or a projection
/// names a dimension the net does not have.
pub fn t_profile(
    net: &DigitalNet,
    projections: BTreeMap<usize, Vec<Vec<usize>>>,
    from: usize,
    to: usize,
    threads: Option<usize>,
) -> Result<TProfile> {
    if from == 0 || from > to || to > net.n_cols() {
        return Err(Error::invalid(format!(
            "prefix sizes {from} to {to}: expected 1 <= from <= to <= m = {}",
            net.n_cols()
        )));
    }
    for p in projections.values().flatten() {
        crate::dims::check_dims(p, net.n_dims(), "the net")?;
    }
    crate::par::with_threads(threads, || {
        let mut t: BTreeMap<usize, Vec<Vec<usize>>> =
            projections.keys().map(|&q| (q, Vec::new())).collect();
        // Base-2 pairs at every prefix at once (verify::pairs).
        let pair_rho: Option<Vec<[u8; 64]>> = projections.get(&2).and_then(|pairs| {
            let profiler = super::pairs::PairProfiler::new(net, to)?;
            Some(crate::par::map_in_order((0..pairs.len()).collect(), |i| {
                let mut out = [0u8; 64];
                profiler.strengths(pairs[i][0], pairs[i][1], &mut out);
                out
            }))
        });
        for k in from..=to {
            let table = RowTable::new(net, k);
            // 1-D strengths of every dimension, for the pairs' bound.
            let one: Vec<usize> = (0..net.n_dims()).map(|d| table.strength(&[d], k)).collect();
            let mut prev: Option<(usize, std::collections::HashMap<Vec<usize>, usize>)> = None;
            for (&q, projs) in &projections {
                let sub_known = |p: &[usize]| -> Option<usize> {
                    if let [a, b] = p {
                        // A pair's parts are single dimensions.
                        return Some(k.min(one[*a]).min(one[*b]));
                    }
                    let mut upper = k;
                    for skip in 0..p.len() {
                        let sub: Vec<usize> = p
                            .iter()
                            .enumerate()
                            .filter(|&(i, _)| i != skip)
                            .map(|(_, &d)| d)
                            .collect();
                        let s = if sub.len() == 1 {
                            one[sub[0]]
                        } else {
                            match &prev {
                                Some((pq, map)) if *pq == q - 1 => *map.get(&sub)?,
                                _ => return None,
                            }
                        };
                        upper = upper.min(s);
                    }
                    Some(upper)
                };
                let strengths: Vec<usize> = if let (2, Some(rho)) = (q, &pair_rho) {
                    rho.iter().map(|r| r[k - 1] as usize).collect()
                } else {
                    crate::par::map_in_order((0..projs.len()).collect(), |i| {
                        let p = &projs[i];
                        if p.len() == 1 {
                            return one[p[0]];
                        }
                        match sub_known(p) {
                            Some(upper) => table.strength_given_subs(p, upper),
                            None => table.strength(p, k),
                        }
                    })
                };
                t.get_mut(&q)
                    .expect("order present")
                    .push(strengths.iter().map(|&r| k - r).collect());
                // Kept only for the order above, when it is measured.
                prev = projections
                    .contains_key(&(q + 1))
                    .then(|| (q, projs.iter().cloned().zip(strengths).collect()));
            }
        }
        TProfile {
            from,
            to,
            projections,
            t,
        }
    })
}

/// The merit of one order.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct OrderMerit {
    /// Projections scored (for order 2, with the pairs scored only at
    /// [`MeritReport::all_pairs_at`]).
    pub count: usize,
    /// The order's weight.
    pub weight: f64,
    /// Largest t at each prefix size `from..=to`.
    pub max: Vec<usize>,
    /// Sum of t at each prefix size `from..=to`.
    pub sum: Vec<usize>,
}

/// A net's figure of merit under a spec (docs/design.md §9).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct MeritReport {
    /// The scored dimensions.
    pub dims: Vec<usize>,
    /// The first scored prefix size.
    pub from: usize,
    /// The last scored prefix size.
    pub to: usize,
    /// `"max-then-sum"` or `"sum-then-max"`.
    pub aggregate: &'static str,
    /// ρ of the sums (each t counted as (ρ^t − 1)/(ρ − 1)).
    pub power: f64,
    /// Where the pairs outside the merit's window are scored too (they
    /// join order 2's max and sum at that prefix).
    pub all_pairs_at: Option<usize>,
    /// Per order.
    pub by_order: BTreeMap<usize, OrderMerit>,
    /// With a [`baseline`](crate::spec::Merit::baseline): its name and
    /// how far this net is above it — per order (weighted) and scored
    /// prefix, the excess of the max t and of the sum of t over the
    /// baseline's; 0 when it is nowhere worse.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub baseline: Option<BaselineExcess>,
    /// What the soft conditions did not earn (weight − earned, summed).
    pub soft_penalty: f64,
    /// The first term, smaller better: with `max-then-sum`, Σ_q w_q · (the
    /// largest t of order q at any scored prefix); with `sum-then-max`,
    /// Σ_q w_q · (the sum over projections and prefixes of (ρ^t − 1)/(ρ − 1),
    /// t itself at ρ = 1); plus the soft penalty.
    pub primary: f64,
    /// The second term, the tie-break.
    pub secondary: f64,
}

/// A net's excess over a merit's baseline ([`MeritReport::baseline`]).
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct BaselineExcess {
    /// `"sobol"`.
    pub name: &'static str,
    /// Σ_q w_q Σ_k (max(0, max_k − base max_k) + max(0, sum_k − base sum_k)).
    pub excess: f64,
}

impl MeritReport {
    /// `Less` when `self` is the better merit.
    pub fn cmp_merit(&self, other: &MeritReport) -> std::cmp::Ordering {
        self.primary
            .total_cmp(&other.primary)
            .then(self.secondary.total_cmp(&other.secondary))
    }
}

/// The scored projections of a merit, by order.
pub fn merit_projections(merit: &Merit) -> BTreeMap<usize, Vec<Vec<usize>>> {
    merit
        .orders()
        .iter()
        .map(|&q| (q, merit.projections(q)))
        .collect()
}

/// The merit of `net` (its first `merit.to()` columns matter) with the
/// soft conditions' penalty already computed by the spec checker.
///
/// # Errors
/// When the merit's range or dimensions exceed the net.
pub fn merit_report(
    net: &DigitalNet,
    merit: &Merit,
    soft_penalty: f64,
    threads: Option<usize>,
) -> Result<MeritReport> {
    let mut report = report_of(net, merit, soft_penalty, threads)?;
    if let Some(crate::spec::Baseline::Sobol) = merit.baseline() {
        let dims: Vec<usize> = (0..net.n_dims()).collect();
        let sobol = DigitalNet::sobol(
            crate::net::JoeKuoTable::embedded(),
            &dims,
            merit.to(),
            merit.to(),
        )?;
        let base = report_of(&sobol, merit, 0.0, threads)?;
        report.baseline = Some(BaselineExcess {
            name: "sobol",
            excess: excess_over(&report, &base),
        });
    }
    Ok(report)
}

/// [`merit_report`] without the baseline.
fn report_of(
    net: &DigitalNet,
    merit: &Merit,
    soft_penalty: f64,
    threads: Option<usize>,
) -> Result<MeritReport> {
    let profile = t_profile(
        net,
        merit_projections(merit),
        merit.from(),
        merit.to(),
        threads,
    )?;
    let far = match merit.all_pairs_at() {
        Some(k) => Some(t_profile(
            net,
            [(2, merit.far_pairs())].into_iter().collect(),
            k,
            k,
            threads,
        )?),
        None => None,
    };
    Ok(report_from_profile(
        merit,
        &profile,
        far.as_ref(),
        soft_penalty,
    ))
}

/// Σ_q w_q Σ_k (max(0, max_k − base max_k) + max(0, sum_k − base sum_k)).
pub(crate) fn excess_over(net: &MeritReport, base: &MeritReport) -> f64 {
    net.by_order
        .iter()
        .map(|(q, o)| {
            let b = &base.by_order[q];
            let per_k: usize = (0..o.max.len())
                .map(|i| crate::spec::cell_excess(o.max[i], o.sum[i], b.max[i], b.sum[i]))
                .sum();
            o.weight * per_k as f64
        })
        .sum()
}

/// Fold a [`TProfile`] of a merit's projections (and one of its
/// [`far_pairs`](Merit::far_pairs) at [`all_pairs_at`](Merit::all_pairs_at),
/// which join order 2 there) into its report.
pub fn report_from_profile(
    merit: &Merit,
    profile: &TProfile,
    far: Option<&TProfile>,
    soft_penalty: f64,
) -> MeritReport {
    let mut by_order = BTreeMap::new();
    let (mut maxes, mut sums) = (0.0, 0.0);
    let far_at = merit.all_pairs_at().zip(far);
    for (i, &q) in merit.orders().iter().enumerate() {
        let w = merit.order_weights()[i];
        let ks = merit.from()..=merit.to();
        // The t-values of order q at each prefix k, far pairs included.
        let per_k: Vec<Vec<usize>> = ks
            .map(|k| {
                let mut ts = profile.at(q, k).to_vec();
                if let Some((fk, fp)) = far_at
                    && q == 2
                    && k == fk
                {
                    ts.extend_from_slice(fp.at(2, k));
                }
                ts
            })
            .collect();
        let max: Vec<usize> = per_k
            .iter()
            .map(|ts| ts.iter().copied().max().unwrap_or(0))
            .collect();
        let sum: Vec<usize> = per_k.iter().map(|ts| ts.iter().sum()).collect();
        maxes += w * max.iter().copied().max().unwrap_or(0) as f64;
        sums += w * per_k
            .iter()
            .flatten()
            .map(|&t| merit.t_weight(t))
            .sum::<f64>();
        let far_count = match far_at {
            Some((_, fp)) if q == 2 => fp.projections.get(&2).map_or(0, |v| v.len()),
            _ => 0,
        };
        by_order.insert(
            q,
            OrderMerit {
                count: profile.projections.get(&q).map_or(0, |v| v.len()) + far_count,
                weight: w,
                max,
                sum,
            },
        );
    }
    let (primary, secondary) = merit.aggregate().terms(maxes, sums, soft_penalty);
    let aggregate = merit.aggregate().name();
    MeritReport {
        dims: merit.dims().to_vec(),
        from: merit.from(),
        to: merit.to(),
        aggregate,
        power: merit.power(),
        all_pairs_at: far_at.map(|(k, _)| k),
        by_order,
        baseline: None,
        soft_penalty,
        primary,
        secondary,
    }
}
