//! The search's own evaluator of the figure of merit (DESIGN.md §9): exact
//! t-values of the scored projections at every scored prefix size, kept
//! per projection and updated only for the projections a change touches.
//! It steers the search; what the solver reports is computed again by
//! [`crate::verify`] from the finished net.

use crate::field::{Digit, Field};
use crate::linalg::{Echelon, Echelon2};
use crate::net::GenMatrix;
use crate::spec::{Aggregate, Condition, Spec};
use crate::verify::tvalue::{strength_binary, strength_digits};

/// The first `m` rows and columns of one matrix, as the evaluator reads
/// them: base 2 as row masks (bit c = column c), other bases row-major.
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) enum Rows {
    Binary(Vec<u64>),
    Digits(Vec<Digit>),
}

impl Rows {
    pub(super) fn of(c: &GenMatrix, m: usize) -> Rows {
        if c.field().is_binary() {
            Rows::Binary(
                (0..m)
                    .map(|i| c.row_mask(i) & crate::field::bits::low_bits(m))
                    .collect(),
            )
        } else {
            let mut d = Vec::with_capacity(m * m);
            for i in 0..m {
                d.extend((0..m).map(|col| c.get(i, col)));
            }
            Rows::Digits(d)
        }
    }

    pub(super) fn to_matrix(&self, field: Field, m: usize) -> crate::Result<GenMatrix> {
        let mut c = GenMatrix::zeros(field, m, m)?;
        for i in 0..m {
            for col in 0..m {
                let v = match self {
                    Rows::Binary(r) => ((r[i] >> col) & 1) as Digit,
                    Rows::Digits(d) => d[i * m + col],
                };
                c.set(i, col, v);
            }
        }
        Ok(c)
    }
}

/// A merit value: the first term, then the tie-break. Smaller is better.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(super) struct Value {
    /// How far the complete (order, prefix) cells are above the baseline's
    /// max and sum (0 without a baseline).
    pub excess: f64,
    pub primary: f64,
    pub secondary: f64,
}

impl Value {
    pub(super) fn cmp(&self, other: &Value) -> std::cmp::Ordering {
        self.excess
            .total_cmp(&other.excess)
            .then(self.primary.total_cmp(&other.primary))
            .then(self.secondary.total_cmp(&other.secondary))
    }
}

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
    /// (order, weight).
    orders: Vec<(usize, f64)>,
    projs: Vec<Proj>,
    by_dim: Vec<Vec<usize>>,
    soft: Vec<Soft>,
    soft_by_dim: Vec<Vec<usize>>,
    mats: Vec<Option<Rows>>,
    /// Strength per projection and prefix `from..=to` (valid when placed).
    strength: Vec<Vec<u8>>,
    placed: Vec<bool>,
    /// Per (order, prefix): how many placed projections have each t.
    hist: Vec<Vec<Vec<u32>>>,
    soft_pen: Vec<Option<f64>>,
    /// Per (order, prefix): the baseline's cell ([`Scorer::set_baseline`]).
    baseline: Option<Vec<Vec<Cell>>>,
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
                totals: (0..=m).map(|k| c.shapes_at(k).len()).collect(),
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
            soft,
            soft_by_dim,
            mats: vec![None; s],
            baseline: None,
        }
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

    pub(super) fn matrix(&self, d: usize) -> Option<&Rows> {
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
    pub(super) fn matrices(&self) -> &[Option<Rows>] {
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
                (pr.first, pr.last) == (self.from, self.to)
                    && pr
                        .dims
                        .iter()
                        .all(|d| block.contains(d) || self.mats[*d].is_some())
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
        let (mut maxes, mut sums, mut excess) = (0.0, 0.0, 0.0);
        for (oi, &(_, w)) in self.orders.iter().enumerate() {
            let mut max = 0;
            for (ki, h) in hist[oi].iter().enumerate() {
                let c = self.cell(h);
                max = max.max(c.max);
                sums += w * c.sum;
                if let Some(b) = self.baseline.as_ref().map(|b| b[oi][ki])
                    && b.count == c.count
                {
                    excess +=
                        w * (c.t_sum.saturating_sub(b.t_sum) + c.max.saturating_sub(b.max)) as f64;
                }
            }
            maxes += w * max as f64;
        }
        match self.aggregate {
            Aggregate::MaxThenSum => Value {
                excess,
                primary: maxes + soft_pen,
                secondary: sums,
            },
            Aggregate::SumThenMax => Value {
                excess,
                primary: sums + soft_pen,
                secondary: maxes,
            },
        }
    }

    /// Judge complete nets first by how far they are above `base` (every
    /// dimension's matrix) in each (order, prefix) cell's max and sum.
    pub(super) fn set_baseline(&mut self, base: &[(usize, Rows)]) {
        let mut s = self.clone();
        s.baseline = None;
        s.commit(base);
        let cells = s
            .hist
            .iter()
            .map(|per_k| per_k.iter().map(|h| s.cell(h)).collect())
            .collect();
        self.baseline = Some(cells);
    }

    /// Strengths at every scored prefix of projection `p` with `changes`
    /// applied; `fresh` holds the strengths already recomputed under the
    /// same changes (for the sub-projection bounds).
    fn strengths_of<'m, 'f>(
        &self,
        p: usize,
        mats: &dyn Fn(usize) -> Option<&'m Rows>,
        fresh: &dyn Fn(usize) -> Option<&'f [u8]>,
    ) -> Vec<u8> {
        let proj = &self.projs[p];
        let rows: Vec<&Rows> = proj
            .dims
            .iter()
            .map(|&d| mats(d).expect("placed"))
            .collect();
        let mut out = Vec::with_capacity(proj.last + 1 - proj.first);
        for k in proj.first..=proj.last {
            let ki = k - self.from;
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
                        for r in &rows {
                            u = u.min(self.one_d(r, k));
                        }
                    }
                    (u, true)
                }
                None => (k, false),
            };
            out.push(self.strength_at(&rows, k, upper, positive) as u8);
        }
        out
    }

    fn one_d(&self, r: &Rows, k: usize) -> usize {
        self.strength_at(&[r], k, k, false)
    }

    fn strength_at(&self, rows: &[&Rows], k: usize, upper: usize, positive: bool) -> usize {
        match rows[0] {
            Rows::Binary(_) => {
                let v: Vec<&[u64]> = rows
                    .iter()
                    .map(|r| match r {
                        Rows::Binary(x) => x.as_slice(),
                        Rows::Digits(_) => unreachable!("one base"),
                    })
                    .collect();
                strength_binary(&v, k, upper, positive)
            }
            Rows::Digits(_) => {
                let v: Vec<&[Digit]> = rows
                    .iter()
                    .map(|r| match r {
                        Rows::Digits(x) => x.as_slice(),
                        Rows::Binary(_) => unreachable!("one base"),
                    })
                    .collect();
                strength_digits(self.field, &v, self.m, k, upper, positive)
            }
        }
    }

    /// The soft penalty of condition `i` with `mats` (all its dims set).
    fn soft_penalty<'m>(&self, i: usize, mats: &dyn Fn(usize) -> Option<&'m Rows>) -> f64 {
        let c = &self.soft[i].cond;
        let w = c.weight.unwrap_or(0.0);
        let rows: Vec<&Rows> = c.dims.iter().map(|&d| mats(d).expect("placed")).collect();
        // Weight − earned: the weight times the mean, over prefix sizes
        // with shapes, of the fraction of shapes unmet.
        let (mut unmet, mut n) = (0.0, 0usize);
        for k in c.from..=c.to {
            if k <= c.t {
                continue;
            }
            let total = self.soft[i].totals[k];
            let met = count_independent(self.field, &rows, self.m, k, k - c.t, c);
            if total > 0 {
                unmet += 1.0 - met as f64 / total as f64;
                n += 1;
            }
        }
        if n == 0 { 0.0 } else { w * unmet / n as f64 }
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
    pub(super) fn evaluate(&self, changes: &[(usize, &Rows)]) -> Value {
        let (_, _, value) = self.recompute(changes);
        value
    }

    /// The fresh strengths of the projections `changes` touch, the fresh
    /// penalties of the soft conditions, the histograms with them applied,
    /// and the merit they give.
    #[allow(clippy::type_complexity)]
    fn recompute(
        &self,
        changes: &[(usize, &Rows)],
    ) -> (
        (Vec<(usize, Vec<u8>)>, Vec<(usize, f64)>),
        Vec<Vec<Vec<u32>>>,
        Value,
    ) {
        let lookup = |d: usize| -> Option<&Rows> {
            changes
                .iter()
                .find(|(x, _)| *x == d)
                .map(|(_, r)| *r)
                .or(self.mats[d].as_ref())
        };
        let changed: Vec<usize> = changes.iter().map(|(d, _)| *d).collect();
        let (projs, softs) = self.affected(&changed, &|d| lookup(d).is_some());
        let mut fresh: Vec<(usize, Vec<u8>)> = Vec::with_capacity(projs.len());
        for &p in &projs {
            let st = {
                let fr = |sp: usize| -> Option<&[u8]> {
                    fresh
                        .binary_search_by_key(&sp, |e| e.0)
                        .ok()
                        .map(|i| fresh[i].1.as_slice())
                };
                self.strengths_of(p, &lookup, &fr)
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
        let mut pens: Vec<(usize, f64)> = Vec::with_capacity(softs.len());
        for &i in &softs {
            pens.push((i, self.soft_penalty(i, &lookup)));
        }
        let pen: f64 = (0..self.soft.len())
            .map(|i| {
                pens.iter()
                    .find(|e| e.0 == i)
                    .map(|e| e.1)
                    .or(self.soft_pen[i])
                    .unwrap_or(0.0)
            })
            .sum();
        let value = self.fold(&hist, pen);
        ((fresh, pens), hist, value)
    }

    /// Set `changes` (dimension, matrix) and update the kept t-values.
    pub(super) fn commit(&mut self, changes: &[(usize, Rows)]) {
        let refs: Vec<(usize, &Rows)> = changes.iter().map(|(d, r)| (*d, r)).collect();
        let ((fresh, pens), hist, _) = self.recompute(&refs);
        for (d, r) in changes {
            self.mats[*d] = Some(r.clone());
        }
        self.hist = hist;
        for (p, st) in fresh {
            self.strength[p] = st;
            self.placed[p] = true;
        }
        for (i, v) in pens {
            self.soft_pen[i] = Some(v);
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
    rows: &[&Rows],
    m: usize,
    k: usize,
    total: usize,
    c: &Condition,
) -> usize {
    let q = rows.len();
    let mut shape = vec![0usize; q];
    let mut out = 0usize;
    match rows[0] {
        Rows::Binary(_) => {
            let v: Vec<&[u64]> = rows
                .iter()
                .map(|r| match r {
                    Rows::Binary(x) => x.as_slice(),
                    Rows::Digits(_) => unreachable!("one base"),
                })
                .collect();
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
        Rows::Digits(_) => {
            let v: Vec<&[Digit]> = rows
                .iter()
                .map(|r| match r {
                    Rows::Digits(x) => x.as_slice(),
                    Rows::Binary(_) => unreachable!("one base"),
                })
                .collect();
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
