//! The search's own evaluator of the figure of merit (docs/design.md §9): exact
//! t-values of the scored projections at every scored prefix size, kept
//! per projection and updated only for the projections a change touches.
//! It steers the search; what the solver reports is computed again by
//! [`crate::verify`] from the finished net.

use crate::field::Field;
use crate::linalg::{Echelon, Echelon2};
use crate::net::{RowMatrix, RowSet};
use crate::spec::{Aggregate, Condition, Spec};
use crate::verify::tvalue::{strength_binary, strength_digits};

/// A merit value: the first term, then the tie-break. Smaller is better.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Value {
    /// How far the complete (order, prefix) cells are above the baseline's
    /// max and sum (0 without a baseline).
    pub excess: f64,
    /// How far the complete cells are above the scene rule of issue 8 /
    /// `compare`'s reading of "as good as": the sum at most 1.1 times the
    /// baseline's and the max at most its + 1 (0 without a baseline).
    pub over_rule: f64,
    /// The same cells' projections above the rule's max, each counted by
    /// how far: where two projections in different blocks hold a max up,
    /// a change to one block that lowers one of them shows here.
    pub over_count: f64,
    /// With [`Scorer::rank_cell_tops`] (0 otherwise): each complete
    /// cell's max of t plus the share of its projections at that max, so a
    /// lower max at any one prefix, or fewer projections at it, counts
    /// (the floor's polish: the largest t over all prefixes alone never
    /// sees the final cell's max fall below an earlier one).
    pub cell_tops: f64,
    pub primary: f64,
    pub secondary: f64,
    /// `primary` without the soft conditions' penalty, and that penalty.
    pub t_primary: f64,
    pub soft: f64,
}

impl Value {
    pub(super) fn cmp(&self, other: &Value) -> std::cmp::Ordering {
        self.excess
            .total_cmp(&other.excess)
            .then(self.primary.total_cmp(&other.primary))
            .then(self.secondary.total_cmp(&other.secondary))
    }

    /// The polish's order: how far above the rule, then the excess, then
    /// the t-values alone (in the aggregate's order), then the soft
    /// penalty. A soft condition's
    /// penalty is a fraction of its weight, and in `cmp` it outranks any
    /// sum of t-values; one column's change moves it little and can
    /// otherwise buy it with much larger sums.
    pub(super) fn polish_cmp(&self, other: &Value) -> std::cmp::Ordering {
        self.over_rule
            .total_cmp(&other.over_rule)
            .then(self.over_count.total_cmp(&other.over_count))
            .then(self.excess.total_cmp(&other.excess))
            .then(self.t_primary.total_cmp(&other.t_primary))
            .then(self.cell_tops.total_cmp(&other.cell_tops))
            .then(self.secondary.total_cmp(&other.secondary))
            .then(self.soft.total_cmp(&other.soft))
    }
}

/// Screen keys at one prefix for many candidates ([`Scorer::screen_at`]):
/// the cell's sums move by the candidates' differences, and the max is
/// recounted only when the old top loses every projection it had.
pub(super) struct Screen<'a> {
    scorer: &'a Scorer,
    k: usize,
    ids: Vec<usize>,
    order_of: Vec<usize>,
    /// The ids in runs of one order: (the order's index, end of the run).
    runs: Vec<(usize, usize)>,
    old_t: Vec<usize>,
    /// Per order, the cell as placed.
    cells: Vec<Cell>,
}

impl Screen<'_> {
    /// What [`Scorer::screen`] gives for strengths `new` of the ids.
    pub(super) fn key(&self, new: &[usize]) -> [f64; 4] {
        const MAX_ORDERS: usize = crate::limits::MAX_MERIT_ORDER;
        let (sc, k) = (self.scorer, self.k);
        let n_orders = self.cells.len();
        if n_orders > MAX_ORDERS {
            return sc.screen(k, &self.ids, new);
        }
        let mut dt = [0i64; MAX_ORDERS];
        let mut dw = [0f64; MAX_ORDERS];
        let mut top = [0usize; MAX_ORDERS];
        // Change of the count at the placed max.
        let mut at_max = [0i64; MAX_ORDERS];
        let mut touched = [false; MAX_ORDERS];
        // Per run of ids of one order, in registers (the same sums in the
        // same sequence as one id at a time).
        let mut from = 0;
        for &(o, end) in &self.runs {
            let m = self.cells[o].max;
            let (mut d_t, mut d_w, mut tp, mut am) = (dt[o], dw[o], top[o], at_max[o]);
            for (&t_old, &st) in self.old_t[from..end].iter().zip(&new[from..end]) {
                let t_new = k - st.min(k);
                d_t += t_new as i64 - t_old as i64;
                // Where each t weighs t the weighted sum is the plain one
                // (exact in f64), set below.
                if !sc.plain_weights {
                    d_w += sc.t_weight[t_new] - sc.t_weight[t_old];
                }
                tp = tp.max(t_new);
                am += i64::from(t_new == m) - i64::from(t_old == m);
            }
            (dt[o], dw[o], top[o], at_max[o]) = (d_t, d_w, tp, am);
            touched[o] = true;
            from = end;
        }
        if sc.plain_weights {
            for (w, &t) in dw.iter_mut().zip(&dt) {
                *w = t as f64;
            }
        }
        let ki = k - sc.from;
        let mut out = [0.0; 4];
        for oi in 0..n_orders {
            if !touched[oi] {
                continue;
            }
            let w = sc.orders[oi].1;
            let placed = self.cells[oi];
            let max = if top[oi] >= placed.max {
                top[oi]
            } else if i64::from(sc.hist[oi][ki][placed.max]) + at_max[oi] > 0 {
                placed.max
            } else {
                // The old top emptied: recount from the histogram.
                let mut h = sc.hist[oi][ki].clone();
                for ((&o, &t_old), &st) in self.order_of.iter().zip(&self.old_t).zip(new) {
                    if o == oi {
                        h[t_old] -= 1;
                        h[k - st.min(k)] += 1;
                    }
                }
                h.iter().rposition(|&c| c > 0).unwrap_or(0)
            };
            let cell = Cell {
                count: placed.count,
                max,
                sum: placed.sum + dw[oi],
                t_sum: (placed.t_sum as i64 + dt[oi]) as usize,
            };
            sc.add_screen(&mut out, oi, ki, w, &cell);
        }
        out
    }
}

/// One cell as [`Scorer::cells`] gives it: (projections counted, max t,
/// plain sum of t).
#[cfg(test)]
pub(super) type CellSummary = (u32, usize, usize);

/// A baseline's cells per (order, prefix), from [`Scorer::baseline_of`].
#[derive(Clone, Debug)]
pub(super) struct BaselineCells(Vec<Vec<Cell>>);

/// One (order, prefix) cell of a baseline net: its projection count, max
/// t and weighted sum.
#[derive(Clone, Copy, Debug)]
struct Cell {
    count: u32,
    max: usize,
    /// The t-values summed as the merit weighs them (its power).
    sum: f64,
    /// The plain sum of t, as `genmat compare` prints it.
    t_sum: usize,
}

impl Cell {
    /// How far a cell with this plain sum and max of t is above this
    /// baseline cell: (above the rule — the sum at most 1.1 times the
    /// baseline's, exactly 10·sum <= 11·base, and the max at most its + 1;
    /// the excess — above the sum and the max themselves).
    fn above(&self, t_sum: usize, max: usize) -> (f64, f64) {
        let over = (10 * t_sum).saturating_sub(11 * self.t_sum) as f64 / 10.0
            + max.saturating_sub(self.max + 1) as f64;
        let excess = crate::spec::cell_excess(max, t_sum, self.max, self.t_sum) as f64;
        (over, excess)
    }
}

#[derive(Clone)]
struct Proj {
    dims: Vec<usize>,
    /// Index into `Scorer::orders`.
    order: usize,
    /// The sub-projections with one dimension fewer, when all are scored
    /// (then the positive-part search applies); 1-D subs need no entry.
    subs: Option<Vec<usize>>,
    /// The prefix sizes scored: the merit's `from..=to`, or one prefix for
    /// the pairs outside its window ([`crate::spec::Merit::far_pairs`]).
    first: usize,
    last: usize,
}

#[derive(Clone)]
struct Soft {
    cond: Condition,
    /// Allowed shapes at each prefix k (index k), which no matrix changes.
    totals: Vec<usize>,
}

/// What the greedy orientation steers by ([`Scorer::steering`]): the
/// projections with their weights, and per projection the prefix sizes
/// (first, last) its t counts at.
pub(super) type Steering = (Vec<(Vec<usize>, f64)>, Vec<(usize, usize)>);

/// Exact merit of a partial or complete set of matrices.
#[derive(Clone)]
pub(super) struct Scorer {
    field: Field,
    m: usize,
    from: usize,
    to: usize,
    aggregate: Aggregate,
    /// What a t-value adds to the sums, per t (the merit's power).
    t_weight: Vec<f64>,
    /// Every t weighs t (power 1): weighted sums are plain sums.
    plain_weights: bool,
    /// (order, weight).
    orders: Vec<(usize, f64)>,
    projs: Vec<Proj>,
    by_dim: Vec<Vec<usize>>,
    soft: Vec<Soft>,
    soft_by_dim: Vec<Vec<usize>>,
    mats: Vec<Option<RowMatrix>>,
    /// Strength per projection and prefix `from..=to` (valid when placed).
    strength: Vec<Vec<u8>>,
    placed: Vec<bool>,
    /// Per (order, prefix): how many placed projections have each t.
    hist: Vec<Vec<Vec<u32>>>,
    soft_pen: Vec<Option<f64>>,
    /// Per soft condition and prefix k (index k): its shapes met, kept
    /// with its penalty.
    soft_met: Vec<Option<Vec<usize>>>,
    /// Per (order, prefix): the baseline's cell ([`Scorer::set_baseline`]).
    baseline: Option<Vec<Vec<Cell>>>,
    /// Whether values count [`Value::cell_tops`] (the floor's polish).
    cell_tops: bool,
}

/// The scored projections of every order (`lists`, by order index), each
/// with its sub-projections where all are scored, then the pairs outside
/// the merit's window at [`crate::spec::Merit::all_pairs_at`].
fn scored_projections(
    spec: &Spec,
    lists: Vec<Vec<Vec<usize>>>,
    from: usize,
    to: usize,
) -> Vec<Proj> {
    let far: Option<(usize, usize, Vec<Vec<usize>>)> = spec.merit().and_then(|mr| {
        let k = mr.all_pairs_at()?;
        let oi = mr.orders().iter().position(|&q| q == 2)?;
        Some((oi, k, mr.far_pairs()))
    });
    let mut projs: Vec<Proj> = Vec::new();
    let mut index: std::collections::HashMap<Vec<usize>, usize> = Default::default();
    for (oi, list) in lists.into_iter().enumerate() {
        for dims in list {
            let subs = if dims.len() <= 2 {
                Some(Vec::new())
            } else {
                (0..dims.len())
                    .map(|skip| {
                        let sub: Vec<usize> = dims
                            .iter()
                            .enumerate()
                            .filter(|&(i, _)| i != skip)
                            .map(|(_, &d)| d)
                            .collect();
                        index.get(&sub).copied()
                    })
                    .collect::<Option<Vec<usize>>>()
            };
            index.insert(dims.clone(), projs.len());
            projs.push(Proj {
                dims,
                order: oi,
                subs,
                first: from,
                last: to,
            });
        }
    }
    if let Some((oi, k, pairs)) = far {
        for dims in pairs {
            projs.push(Proj {
                dims,
                order: oi,
                subs: Some(Vec::new()),
                first: k,
                last: k,
            });
        }
    }
    projs
}

impl Scorer {
    /// An evaluator for `spec`'s merit and soft conditions, with no matrix
    /// set yet.
    pub(super) fn new(spec: &Spec) -> Scorer {
        let s = spec.n_dims();
        let m = spec.m();
        let (from, to, aggregate, orders, lists) = match spec.merit() {
            Some(mr) => (
                mr.from(),
                mr.to(),
                mr.aggregate(),
                mr.orders()
                    .iter()
                    .copied()
                    .zip(mr.order_weights().iter().copied())
                    .collect::<Vec<_>>(),
                mr.orders()
                    .iter()
                    .map(|&q| mr.projections(q))
                    .collect::<Vec<_>>(),
            ),
            None => (1, 0, Aggregate::MaxThenSum, Vec::new(), Vec::new()),
        };
        let projs = scored_projections(spec, lists, from, to);
        let mut by_dim = vec![Vec::new(); s];
        for (i, p) in projs.iter().enumerate() {
            for &d in &p.dims {
                by_dim[d].push(i);
            }
        }
        let soft: Vec<Soft> = spec
            .conditions()
            .iter()
            .filter(|c| !c.is_hard())
            .map(|c| Soft {
                cond: c.clone(),
                totals: (0..=m).map(|k| c.shape_count_at(k)).collect(),
            })
            .collect();
        let mut soft_by_dim = vec![Vec::new(); s];
        for (i, c) in soft.iter().enumerate() {
            for &d in &c.cond.dims {
                soft_by_dim[d].push(i);
            }
        }
        let n_k = (to + 1).saturating_sub(from);
        let power = spec.merit().map_or(1.0, |mr| mr.power());
        Scorer {
            t_weight: (0..=m)
                .map(|t| crate::spec::power_weight(power, t))
                .collect(),
            plain_weights: power == 1.0,
            field: spec.field(),
            m,
            from,
            to,
            aggregate,
            hist: vec![vec![vec![0; m + 1]; n_k]; orders.len()],
            orders,
            strength: vec![Vec::new(); projs.len()],
            placed: vec![false; projs.len()],
            projs,
            by_dim,
            soft_pen: vec![None; soft.len()],
            soft_met: vec![None; soft.len()],
            soft,
            soft_by_dim,
            mats: vec![None; s],
            baseline: None,
            cell_tops: false,
        }
    }

    /// Values from now on count [`Value::cell_tops`], which the polish
    /// ranks after the largest t of each order.
    pub(super) fn rank_cell_tops(&mut self) {
        self.cell_tops = true;
    }

    pub(super) fn ranks_cell_tops(&self) -> bool {
        self.cell_tops
    }

    /// True when the merit scores nothing and there is no soft condition.
    pub(super) fn is_empty(&self) -> bool {
        self.projs.is_empty() && self.soft.is_empty()
    }

    /// The first prefix size the merit scores for dimension `d` (`None`
    /// when nothing scores it).
    pub(super) fn first_prefix_of(&self, d: usize) -> Option<usize> {
        let merit = self.by_dim[d].iter().map(|&p| self.projs[p].first).min();
        let soft = self.soft_by_dim[d]
            .iter()
            .map(|&i| self.soft[i].cond.from)
            .min();
        match (merit, soft) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, b) => a.or(b),
        }
    }

    pub(super) fn matrix(&self, d: usize) -> Option<&RowMatrix> {
        self.mats[d].as_ref()
    }

    /// A deterministic estimate of what one evaluation of a change to
    /// `block` costs (rank-search work units): its scored projections times
    /// their prefixes, plus the shapes of its soft conditions.
    pub(super) fn cost_estimate(&self, block: &[usize]) -> f64 {
        let mut ids: Vec<usize> = block
            .iter()
            .flat_map(|&d| self.by_dim[d].iter().copied())
            .collect();
        ids.sort_unstable();
        ids.dedup();
        let projs: f64 = ids
            .iter()
            .map(|&p| {
                let pr = &self.projs[p];
                let q = pr.dims.len() as f64;
                let n_k = (pr.last + 1).saturating_sub(pr.first) as f64;
                q * q * n_k * self.m as f64
            })
            .sum();
        let mut soft: Vec<usize> = block
            .iter()
            .flat_map(|&d| self.soft_by_dim[d].iter().copied())
            .collect();
        soft.sort_unstable();
        soft.dedup();
        let shapes: f64 = soft
            .iter()
            .map(|&i| {
                let c = &self.soft[i].cond;
                c.shape_count_bound() * (c.dims.len() * self.m) as f64
            })
            .sum();
        projs + shapes
    }

    /// Every dimension's matrix where set.
    pub(super) fn matrices(&self) -> &[Option<RowMatrix>] {
        &self.mats
    }

    /// What one t-value adds to the sums, indexed by t.
    pub(super) fn t_weights(&self) -> &[f64] {
        &self.t_weight
    }

    /// The scored projections that contain a dimension of `block` and
    /// whose other dimensions are set, with their order's weight.
    pub(super) fn touching(&self, block: &[usize]) -> Vec<(Vec<usize>, f64)> {
        let mut ids: Vec<usize> = block
            .iter()
            .flat_map(|&d| self.by_dim[d].iter().copied())
            .filter(|&p| {
                let pr = &self.projs[p];
                (pr.first, pr.last) == (self.from, self.to) && self.set_beside(&pr.dims, block)
            })
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids.into_iter()
            .map(|p| {
                (
                    self.projs[p].dims.clone(),
                    self.orders[self.projs[p].order].1,
                )
            })
            .collect()
    }

    /// Whether every dimension of `dims` is in `block` or already set.
    fn set_beside(&self, dims: &[usize], block: &[usize]) -> bool {
        dims.iter()
            .all(|d| block.contains(d) || self.mats[*d].is_some())
    }

    /// What the greedy orientation of `block` steers by: the scored
    /// projections of [`Scorer::touching`] at every prefix, then the soft
    /// conditions that contain a dimension of `block` and whose other
    /// dimensions are set, each as one projection of its weight at the
    /// prefixes its penalty counts (`from..=to` past its t). Without them
    /// a soft condition counted only when whole candidates were compared,
    /// and the greedy, which builds the early columns, never saw it
    /// (docs/design.md §2, soft conditions).
    pub(super) fn steering(&self, block: &[usize]) -> Steering {
        let mut projs = self.touching(block);
        let mut windows = vec![(1, self.m); projs.len()];
        for s in &self.soft {
            let c = &s.cond;
            if c.dims.iter().any(|d| block.contains(d)) && self.set_beside(&c.dims, block) {
                projs.push((c.dims.clone(), c.weight.unwrap_or(0.0)));
                windows.push((c.from.max(c.t + 1), c.to));
            }
        }
        (projs, windows)
    }

    /// The placed projections that contain a dimension of `block` and
    /// score prefix `k`: (id, dimensions, order weight).
    pub(super) fn scored_at(&self, block: &[usize], k: usize) -> Vec<(usize, Vec<usize>, f64)> {
        let mut ids: Vec<usize> = block
            .iter()
            .flat_map(|&d| self.by_dim[d].iter().copied())
            .filter(|&p| {
                let pr = &self.projs[p];
                self.placed[p] && (pr.first..=pr.last).contains(&k)
            })
            .collect();
        ids.sort_unstable();
        ids.dedup();
        ids.into_iter()
            .map(|p| {
                let pr = &self.projs[p];
                (p, pr.dims.clone(), self.orders[pr.order].1)
            })
            .collect()
    }

    /// The kept strength of placed projection `id` at prefix `k`.
    pub(super) fn strength_of(&self, id: usize, k: usize) -> Option<usize> {
        let pr = &self.projs[id];
        (self.placed[id] && (pr.first..=pr.last).contains(&k))
            .then(|| self.strength[id][k - pr.first] as usize)
    }

    /// A quick look at prefix `k` alone if projections `ids` had strengths
    /// `new` there: the cell's (over the rule, excess, weighted max,
    /// weighted sum) summed over orders, ordered as [`Value::polish_cmp`]
    /// orders the whole merit (soft conditions left out).
    pub(super) fn screen(&self, k: usize, ids: &[usize], new: &[usize]) -> [f64; 4] {
        let ki = k - self.from;
        let mut out = [0.0; 4];
        for (oi, &(_, w)) in self.orders.iter().enumerate() {
            let src = &self.hist[oi][ki];
            let mut buf = [0u32; 65];
            let h = &mut buf[..src.len()];
            h.copy_from_slice(src);
            let mut touched = false;
            for (&p, &st) in ids.iter().zip(new) {
                if self.projs[p].order == oi {
                    let old = k - self.strength[p][k - self.projs[p].first] as usize;
                    h[old] -= 1;
                    h[k - st.min(k)] += 1;
                    touched = true;
                }
            }
            if !touched {
                continue;
            }
            self.add_screen(&mut out, oi, ki, w, &self.cell(h));
        }
        out
    }

    /// Add cell (order `oi`, prefix index `ki`) of weight `w` to a screen
    /// key: (over the rule, excess over the baseline, max, sum), the first
    /// two where the baseline has the same projections there.
    fn add_screen(&self, out: &mut [f64; 4], oi: usize, ki: usize, w: f64, c: &Cell) {
        if let Some(b) = self.baseline.as_ref().map(|b| b[oi][ki])
            && b.count == c.count
        {
            let (over, excess) = b.above(c.t_sum, c.max);
            out[0] += w * over;
            out[1] += w * excess;
        }
        out[2] += w * c.max as f64;
        out[3] += w * c.sum;
    }

    /// [`Scorer::screen`] made ready for many candidates of the same
    /// projections `ids` at prefix `k`.
    pub(super) fn screen_at(&self, k: usize, ids: &[usize]) -> Screen<'_> {
        let ki = k - self.from;
        let order_of: Vec<usize> = ids.iter().map(|&p| self.projs[p].order).collect();
        let mut runs: Vec<(usize, usize)> = Vec::new();
        for (i, &o) in order_of.iter().enumerate() {
            match runs.last_mut() {
                Some((last, end)) if *last == o => *end = i + 1,
                _ => runs.push((o, i + 1)),
            }
        }
        Screen {
            scorer: self,
            k,
            ids: ids.to_vec(),
            order_of,
            runs,
            old_t: ids
                .iter()
                .map(|&p| k - self.strength[p][k - self.projs[p].first] as usize)
                .collect(),
            cells: (0..self.orders.len())
                .map(|oi| self.cell(&self.hist[oi][ki]))
                .collect(),
        }
    }

    /// The smallest prefix size whose cell (any order) is above the rule
    /// [`Value::over_rule`] counts, with a baseline.
    pub(super) fn first_over_rule(&self) -> Option<usize> {
        self.over_rule_prefixes().next()
    }

    /// The dimensions of the placed projections whose t at prefix `k` is
    /// above the rule's max for their order (the baseline's + 1), in a
    /// complete cell (none without a baseline).
    pub(super) fn above_rule_max(&self, k: usize) -> Vec<&[usize]> {
        let Some(base) = self.baseline.as_ref() else {
            return Vec::new();
        };
        let Some(ki) = k.checked_sub(self.from).filter(|&ki| ki < base[0].len()) else {
            return Vec::new();
        };
        // Per order, the rule's max where the cell is complete.
        let limit: Vec<Option<usize>> = self
            .hist
            .iter()
            .zip(base)
            .map(|(per_k, b)| (b[ki].count == self.cell(&per_k[ki]).count).then_some(b[ki].max + 1))
            .collect();
        self.projs
            .iter()
            .enumerate()
            .filter_map(|(id, pr)| {
                let (st, lim) = (self.strength_of(id, k)?, limit[pr.order]?);
                (k - st.min(k) > lim).then_some(pr.dims.as_slice())
            })
            .collect()
    }

    /// Every prefix size with a complete cell above the rule, in order
    /// (none without a baseline).
    pub(super) fn over_rule_prefixes(&self) -> impl Iterator<Item = usize> + '_ {
        // Without a baseline the zip is empty: nothing is above the rule.
        let base = self.baseline.as_deref().unwrap_or_default();
        (0..(self.to + 1).saturating_sub(self.from))
            .filter(move |&ki| {
                self.hist.iter().zip(base).any(|(per_k, b)| {
                    let (c, b) = (self.cell(&per_k[ki]), b[ki]);
                    b.count == c.count && b.above(c.t_sum, c.max).0 > 0.0
                })
            })
            .map(|ki| ki + self.from)
    }

    /// Per scored order q and prefix k (`from..=to`), the cell of what is
    /// set now: (q, per prefix (projections counted, max t, plain sum of
    /// t)). `verify::merit` reports the same as `by_order[q].max` and
    /// `.sum`; the oracle test compares the two.
    #[cfg(test)]
    pub(super) fn cells(&self) -> Vec<(usize, Vec<CellSummary>)> {
        self.orders
            .iter()
            .zip(&self.hist)
            .map(|(&(q, _), per_k)| {
                let cells = per_k
                    .iter()
                    .map(|h| {
                        let c = self.cell(h);
                        (c.count, c.max, c.t_sum)
                    })
                    .collect();
                (q, cells)
            })
            .collect()
    }

    /// The merit of what is set now.
    pub(super) fn value(&self) -> Value {
        let pen: f64 = self.soft_pen.iter().flatten().sum();
        self.fold(&self.hist, pen)
    }

    fn cell(&self, h: &[u32]) -> Cell {
        Cell {
            count: h.iter().sum(),
            max: h.iter().rposition(|&c| c > 0).unwrap_or(0),
            sum: h
                .iter()
                .zip(&self.t_weight)
                .map(|(&c, &tw)| c as f64 * tw)
                .sum(),
            t_sum: h.iter().enumerate().map(|(t, &c)| t * c as usize).sum(),
        }
    }

    fn fold(&self, hist: &[Vec<Vec<u32>>], soft_pen: f64) -> Value {
        let (mut maxes, mut sums, mut excess, mut over_rule) = (0.0, 0.0, 0.0, 0.0);
        let (mut over_count, mut cell_tops) = (0.0, 0.0);
        for (oi, &(_, w)) in self.orders.iter().enumerate() {
            let mut max = 0;
            for (ki, h) in hist[oi].iter().enumerate() {
                let c = self.cell(h);
                max = max.max(c.max);
                sums += w * c.sum;
                if self.cell_tops && c.count > 0 {
                    cell_tops +=
                        w * (c.max as f64 + f64::from(h[c.max]) / (f64::from(c.count) + 1.0));
                }
                if let Some(b) = self.baseline.as_ref().map(|b| b[oi][ki])
                    && b.count == c.count
                {
                    let (over, ex) = b.above(c.t_sum, c.max);
                    excess += w * ex;
                    over_rule += w * over;
                    // Only a max above the rule's puts a projection above it.
                    if c.max > b.max + 1 {
                        let above: usize = h
                            .iter()
                            .enumerate()
                            .skip(b.max + 2)
                            .map(|(t, &n)| (t - b.max - 1) * n as usize)
                            .sum();
                        over_count += w * above as f64;
                    }
                }
            }
            maxes += w * max as f64;
        }
        let (primary, secondary) = self.aggregate.terms(maxes, sums, soft_pen);
        Value {
            excess,
            over_rule,
            over_count,
            cell_tops,
            primary,
            secondary,
            t_primary: self.aggregate.terms(maxes, sums, 0.0).0,
            soft: soft_pen,
        }
    }

    /// Judge complete nets first by how far they are above `base` (every
    /// dimension's matrix) in each (order, prefix) cell's max and sum.
    pub(super) fn has_baseline(&self) -> bool {
        self.baseline.is_some()
    }

    pub(super) fn set_baseline(&mut self, base: &[(usize, RowMatrix)]) {
        self.baseline = Some(self.baseline_of(base).0);
    }

    /// The cells [`Scorer::set_baseline`] would set, to set later with
    /// [`Scorer::set_baseline_cells`] (computing them commits every
    /// matrix of `base`).
    pub(super) fn baseline_of(&self, base: &[(usize, RowMatrix)]) -> BaselineCells {
        let mut s = self.clone();
        s.baseline = None;
        s.commit(base);
        BaselineCells(
            s.hist
                .iter()
                .map(|per_k| per_k.iter().map(|h| s.cell(h)).collect())
                .collect(),
        )
    }

    pub(super) fn set_baseline_cells(&mut self, cells: &BaselineCells) {
        self.baseline = Some(cells.0.clone());
    }

    /// Strengths at every scored prefix of projection `p` with `changes`
    /// applied; `fresh` holds the strengths already recomputed under the
    /// same changes (for the sub-projection bounds). Below prefix size
    /// `unchanged_below` the changes alter no column, so a placed
    /// projection keeps its strengths there.
    fn strengths_of<'f>(
        &self,
        p: usize,
        rows: &[&RowMatrix],
        fresh: &dyn Fn(usize) -> Option<&'f [u8]>,
        unchanged_below: usize,
    ) -> Vec<u8> {
        let proj = &self.projs[p];
        let mut out = Vec::with_capacity(proj.last + 1 - proj.first);
        for k in proj.first..=proj.last {
            let ki = k - self.from;
            if k < unchanged_below && self.placed[p] {
                out.push(self.strength[p][k - proj.first]);
                continue;
            }
            let (upper, positive) = match &proj.subs {
                Some(subs) => {
                    let mut u = k;
                    for &sp in subs {
                        let st: &[u8] = match fresh(sp) {
                            Some(x) => x,
                            None => &self.strength[sp],
                        };
                        u = u.min(st[ki] as usize);
                    }
                    // 1-D bounds of a pair.
                    if proj.dims.len() == 2 {
                        for r in rows {
                            u = u.min(self.one_d(r, k));
                        }
                    }
                    (u, true)
                }
                None => (k, false),
            };
            out.push(self.strength_at(rows, k, upper, positive) as u8);
        }
        out
    }

    fn one_d(&self, r: &RowMatrix, k: usize) -> usize {
        self.strength_at(&[r], k, k, false)
    }

    fn strength_at(&self, rows: &[&RowMatrix], k: usize, upper: usize, positive: bool) -> usize {
        match RowMatrix::gather(self.field, self.m, rows) {
            set @ RowSet::Binary(_) => strength_binary(&set.masks(), k, upper, positive),
            set @ RowSet::Digits(_) => {
                strength_digits(self.field, &set.digits(), self.m, k, upper, positive)
            }
        }
    }

    /// The soft penalty of condition `i` with `mats` (all its dims set),
    /// and its shapes met per prefix k (index k). Below prefix size
    /// `unchanged_below` the kept counts stand, where there are any.
    fn soft_penalty(
        &self,
        i: usize,
        rows: &[&RowMatrix],
        unchanged_below: usize,
    ) -> (f64, Vec<usize>) {
        let c = &self.soft[i].cond;
        let w = c.weight.unwrap_or(0.0);
        let kept = self.soft_met[i].as_deref();
        // Weight − earned: the weight times the mean, over prefix sizes
        // with shapes, of the fraction of shapes unmet.
        let (mut unmet, mut n) = (0.0, 0usize);
        let mut mets = vec![0; self.m + 1];
        for k in c.from..=c.to {
            if k <= c.t {
                continue;
            }
            let total = self.soft[i].totals[k];
            let met = match kept {
                Some(kept) if k < unchanged_below => kept[k],
                _ => count_independent(self.field, rows, self.m, k, k - c.t, c),
            };
            mets[k] = met;
            if total > 0 {
                unmet += 1.0 - met as f64 / total as f64;
                n += 1;
            }
        }
        (if n == 0 { 0.0 } else { w * unmet / n as f64 }, mets)
    }

    /// Projections and soft conditions that `changed` touches and that are
    /// complete once the change is made.
    fn affected(&self, changed: &[usize], set: &dyn Fn(usize) -> bool) -> (Vec<usize>, Vec<usize>) {
        let mut projs: Vec<usize> = changed
            .iter()
            .flat_map(|&d| self.by_dim[d].iter().copied())
            .filter(|&p| self.projs[p].dims.iter().all(|&d| set(d)))
            .collect();
        projs.sort_unstable();
        projs.dedup();
        let mut soft: Vec<usize> = changed
            .iter()
            .flat_map(|&d| self.soft_by_dim[d].iter().copied())
            .filter(|&i| self.soft[i].cond.dims.iter().all(|&d| set(d)))
            .collect();
        soft.sort_unstable();
        soft.dedup();
        (projs, soft)
    }

    /// The merit if `changes` (dimension, matrix) were set, nothing
    /// changed. Only the projections they touch are recomputed.
    pub(super) fn evaluate(&self, changes: &[(usize, &RowMatrix)]) -> Value {
        let (_, _, value) = self.recompute(changes, 0);
        value
    }

    /// [`Scorer::evaluate`] for changes that leave the first
    /// `unchanged_below - 1` columns of every matrix as they are: the
    /// prefixes below `unchanged_below` are not recomputed.
    pub(super) fn evaluate_from(
        &self,
        changes: &[(usize, &RowMatrix)],
        unchanged_below: usize,
    ) -> Value {
        let (_, _, value) = self.recompute(changes, unchanged_below);
        value
    }

    /// The fresh strengths of the projections `changes` touch, the fresh
    /// penalties of the soft conditions, the histograms with them applied,
    /// and the merit they give.
    #[allow(clippy::type_complexity)]
    fn recompute(
        &self,
        changes: &[(usize, &RowMatrix)],
        unchanged_below: usize,
    ) -> (
        (Vec<(usize, Vec<u8>)>, Vec<(usize, (f64, Vec<usize>))>),
        Vec<Vec<Vec<u32>>>,
        Value,
    ) {
        // The changes by dimension (the first of a dimension wins), so that
        // a first placement of every dimension at once is not quadratic.
        let mut by_dim: Vec<(usize, &RowMatrix)> = changes.to_vec();
        by_dim.sort_by_key(|e| e.0);
        let lookup = |d: usize| -> Option<&RowMatrix> {
            let i = by_dim.partition_point(|e| e.0 < d);
            match by_dim.get(i) {
                Some(&(x, r)) if x == d => Some(r),
                _ => self.mats[d].as_ref(),
            }
        };
        let changed: Vec<usize> = changes.iter().map(|(d, _)| *d).collect();
        let (projs, softs) = self.affected(&changed, &|d| lookup(d).is_some());
        // The matrices of `dims`, every one set (what `affected` keeps).
        let all_of = |dims: &[usize]| -> Option<Vec<&RowMatrix>> {
            dims.iter().map(|&d| lookup(d)).collect()
        };
        let mut fresh: Vec<(usize, Vec<u8>)> = Vec::with_capacity(projs.len());
        for &p in &projs {
            let Some(rows) = all_of(&self.projs[p].dims) else {
                continue;
            };
            let st = {
                let fr = |sp: usize| -> Option<&[u8]> {
                    fresh
                        .binary_search_by_key(&sp, |e| e.0)
                        .ok()
                        .map(|i| fresh[i].1.as_slice())
                };
                self.strengths_of(p, &rows, &fr, unchanged_below)
            };
            fresh.push((p, st));
        }
        let mut hist = self.hist.clone();
        for (p, st) in &fresh {
            let pr = &self.projs[*p];
            for (i, &r) in st.iter().enumerate() {
                let k = pr.first + i;
                let ki = k - self.from;
                if self.placed[*p] {
                    let old = k - self.strength[*p][i] as usize;
                    hist[pr.order][ki][old] -= 1;
                }
                hist[pr.order][ki][k - r as usize] += 1;
            }
        }
        let mut pens: Vec<(usize, (f64, Vec<usize>))> = Vec::with_capacity(softs.len());
        for &i in &softs {
            if let Some(rows) = all_of(&self.soft[i].cond.dims) {
                pens.push((i, self.soft_penalty(i, &rows, unchanged_below)));
            }
        }
        let pen: f64 = (0..self.soft.len())
            .map(|i| {
                pens.iter()
                    .find(|e| e.0 == i)
                    .map(|e| e.1.0)
                    .or(self.soft_pen[i])
                    .unwrap_or(0.0)
            })
            .sum();
        let value = self.fold(&hist, pen);
        ((fresh, pens), hist, value)
    }

    /// Set `changes` (dimension, matrix) and update the kept t-values.
    pub(super) fn commit(&mut self, changes: &[(usize, RowMatrix)]) {
        let refs: Vec<(usize, &RowMatrix)> = changes.iter().map(|(d, r)| (*d, r)).collect();
        let ((fresh, pens), hist, _) = self.recompute(&refs, 0);
        for (d, r) in changes {
            self.mats[*d] = Some(r.clone());
        }
        self.hist = hist;
        for (p, st) in fresh {
            self.strength[p] = st;
            self.placed[p] = true;
        }
        for (i, (v, met)) in pens {
            self.soft_pen[i] = Some(v);
            self.soft_met[i] = Some(met);
        }
    }
}

/// Among the shapes of `total` rows over the matrices `rows` that the
/// condition allows, how many are independent on the first `k` columns.
/// Depth first with one echelon basis, so shapes that share leading parts
/// share their work; a dependent leading part ends its branch (every shape
/// under it is dependent).
fn count_independent(
    field: Field,
    rows: &[&RowMatrix],
    m: usize,
    k: usize,
    total: usize,
    c: &Condition,
) -> usize {
    let q = rows.len();
    let mut shape = vec![0usize; q];
    let mut out = 0usize;
    match RowMatrix::gather(field, m, rows) {
        set @ RowSet::Binary(_) => {
            let v = set.masks();
            let mask = crate::field::bits::low_bits(k);
            let mut e = Echelon2::new();
            let mut push = |j: usize, i: usize, e: &mut Echelon2| i < m && e.push(v[j][i] & mask);
            dfs_count(
                0,
                total,
                &mut shape,
                &mut e,
                &mut push,
                &mut |e: &mut Echelon2| e.pop(),
                c,
                &mut out,
            );
        }
        set @ RowSet::Digits(_) => {
            let v = set.digits();
            let mut e = Echelon::new(field, k);
            let mut push =
                |j: usize, i: usize, e: &mut Echelon| i < m && e.push(&v[j][i * m..i * m + k]);
            dfs_count(
                0,
                total,
                &mut shape,
                &mut e,
                &mut push,
                &mut |e: &mut Echelon| e.pop(),
                c,
                &mut out,
            );
        }
    }
    out
}

/// Parts `shape[j..]` take `rest` rows; the rows pushed so far are
/// independent. Pushed rows of dimension j are popped on return.
#[allow(clippy::too_many_arguments)]
fn dfs_count<E>(
    j: usize,
    rest: usize,
    shape: &mut Vec<usize>,
    e: &mut E,
    push: &mut dyn FnMut(usize, usize, &mut E) -> bool,
    pop: &mut dyn FnMut(&mut E),
    c: &Condition,
    out: &mut usize,
) {
    let q = shape.len();
    if j + 1 == q {
        shape[j] = rest;
        if !c.allows(shape) {
            return;
        }
        let mut pushed = 0;
        let mut ok = true;
        while pushed < rest {
            if push(j, pushed, e) {
                pushed += 1;
            } else {
                ok = false;
                break;
            }
        }
        for _ in 0..pushed {
            pop(e);
        }
        *out += ok as usize;
        return;
    }
    let mut pushed = 0;
    for d in 0..=rest {
        shape[j] = d;
        dfs_count(j + 1, rest - d, shape, e, push, pop, c, out);
        // Grow part j by one row for the next d; a dependent row ends it.
        if d < rest {
            if push(j, d, e) {
                pushed += 1;
            } else {
                break;
            }
        }
    }
    for _ in 0..pushed {
        pop(e);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_rows(m: usize, rng: &mut ChaCha8Rng) -> RowMatrix {
        RowMatrix::Binary(
            (0..m)
                .map(|i| {
                    (1u64 << i)
                        | (rng.next_u64()
                            & !crate::field::bits::low_bits(i + 1)
                            & crate::field::bits::low_bits(m))
                })
                .collect(),
        )
    }

    /// The polish's incremental screen equals the one that rebuilds each
    /// cell's histogram, on random strengths (so that tops empty and grow),
    /// with a baseline for the rule and excess terms.
    #[test]
    fn the_incremental_screen_equals_the_recount() {
        // Power 1 (weighted sums are plain sums) and power 1.2.
        for extra in ["", "aggregate = \"sum-then-max\"\n"] {
            incremental_screen_equals_the_recount(extra);
        }
    }

    fn incremental_screen_equals_the_recount(extra: &str) {
        let m = 10;
        let spec = crate::spec::parse_spec(
            &format!("base = 2\nm = {m}\ndims = 5\n[merit]\norders = [2, 3]\n{extra}"),
            "screen.toml",
        )
        .unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut scorer = Scorer::new(&spec);
        let base: Vec<(usize, RowMatrix)> = (0..5).map(|d| (d, random_rows(m, &mut rng))).collect();
        let cells = scorer.baseline_of(&base);
        let mats: Vec<(usize, RowMatrix)> = (0..5).map(|d| (d, random_rows(m, &mut rng))).collect();
        scorer.commit(&mats);
        scorer.set_baseline_cells(&cells);
        for k in 1..=m {
            // Every projection (a block of all five dimensions), so that a
            // cell's top can empty.
            let ids: Vec<usize> = scorer
                .scored_at(&[0, 1, 2, 3, 4], k)
                .into_iter()
                .map(|x| x.0)
                .collect();
            assert_eq!(ids.len(), 10 + 10, "k = {k}: every pair and triple");
            let screen = scorer.screen_at(k, &ids);
            for _ in 0..200 {
                let new: Vec<usize> = ids
                    .iter()
                    .map(|&id| {
                        let old = scorer.strength_of(id, k).unwrap();
                        // Mostly near the old strength, sometimes anywhere.
                        match rng.next_u64() % 4 {
                            0 => (rng.next_u64() % (k as u64 + 1)) as usize,
                            1 => old.saturating_sub(1),
                            2 => (old + 1).min(k),
                            _ => old,
                        }
                    })
                    .collect();
                let (a, b) = (screen.key(&new), scorer.screen(k, &ids, &new));
                for (x, y) in a.iter().zip(&b) {
                    assert!((x - y).abs() < 1e-9, "k = {k}: {a:?} against {b:?}");
                }
            }
        }
    }
}
