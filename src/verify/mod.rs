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
pub mod pairs;
pub mod shard;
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
    /// Also, per order, the max and sum of t at every prefix size
    /// k = 1..m, the count of projections per t at m, and the worst t of
    /// each dimension's projections with the dimensions before it.
    pub profile: bool,
    /// `Some(shard)`: only that share of the projections (see [`shard`]);
    /// the whole-net t-values only in the first shard.
    pub shard: Option<shard::Shard>,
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
            profile: false,
            shard: None,
        }
    }
}

/// The t-value of one projection.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Projection {
    /// Dimension indices of the net (0-based).
    pub dims: Vec<usize>,
    /// Its t-value.
    pub t: usize,
}

/// The t-value of the first b^m points (the first m columns).
#[derive(Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct PrefixT {
    /// The column count.
    pub m: usize,
    /// The t-value there, `None` when skipped for size.
    pub t: Option<usize>,
}

/// Everything [`verify`] found.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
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
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub prefixes: Option<Vec<PrefixT>>,
    /// Per order, with `profile`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub profile: Option<BTreeMap<usize, OrderProfile>>,
    /// Remarks (skipped computations).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// The t-values of one order's projections at every prefix size.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct OrderProfile {
    /// `max_t[k - 1]`: the largest t on the first b^k points.
    pub max_t: Vec<usize>,
    /// `sum_t[k - 1]`: their sum.
    pub sum_t: Vec<u64>,
    /// `histogram[t]`: how many projections have that t at m.
    pub histogram: Vec<u64>,
    /// `worst_by_dim[i]`: the largest t at m of a projection whose last
    /// dimension is the i-th selected one (0 when there is none).
    pub worst_by_dim: Vec<usize>,
}

impl OrderProfile {
    fn new(m: usize, n: usize) -> Self {
        OrderProfile {
            max_t: vec![0; m],
            sum_t: vec![0; m],
            histogram: vec![0; m + 1],
            worst_by_dim: vec![0; n],
        }
    }

    /// Add a projection whose last dimension is `last`, strengths
    /// `rho[k - 1]` for k = 1..=m.
    fn add(&mut self, last: usize, rho: &[u8]) {
        let m = self.max_t.len();
        for k in 1..=m {
            let t = k - rho[k - 1] as usize;
            self.max_t[k - 1] = self.max_t[k - 1].max(t);
            self.sum_t[k - 1] += t as u64;
        }
        let t = m - rho[m - 1] as usize;
        self.histogram[t] += 1;
        self.worst_by_dim[last] = self.worst_by_dim[last].max(t);
    }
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

/// What one projection's strength is computed from: the net, the
/// verified dimensions, the options, the row table at m (and per prefix
/// for the profile), and the pair kernel where there is one.
struct Strength<'a> {
    net: &'a DigitalNet,
    dims: &'a [usize],
    options: &'a VerifyOptions,
    table: &'a RowTable,
    tables: &'a [RowTable],
    pairs: Option<&'a pairs::PairProfiler>,
}

impl Strength<'_> {
    /// The strength ρ = m - t of the projection on positions `c` of the
    /// verified dimensions, and with the profile, ρ_k at each prefix k
    /// (index k - 1; ρ at m - 1). `prev`: the strengths of the order
    /// below, by colex rank, which bound this one's.
    fn of(
        &self,
        c: &[usize],
        prev: Option<&[u8]>,
        binom: &[Vec<usize>],
    ) -> Result<(usize, [u8; 64])> {
        let (net, options) = (self.net, self.options);
        let m = net.n_cols();
        let order = c.len();
        let net_dims: Vec<usize> = c.iter().map(|&p| self.dims[p]).collect();
        let mut rho_k = [0u8; 64];
        let rho = if options.brute_force {
            if options.profile {
                for k in 1..m {
                    let sub = net.with_cols(k)?;
                    rho_k[k - 1] = (k - brute::t_value(&sub, &net_dims)?) as u8;
                }
            }
            m - brute::t_value(net, &net_dims)?
        } else if let (Some(pp), [a, b]) = (self.pairs, net_dims.as_slice()) {
            pp.strengths(*a, *b, &mut rho_k);
            rho_k[m - 1] as usize
        } else if let (Some(pp), [a]) = (self.pairs, net_dims.as_slice()) {
            pp.single(*a, &mut rho_k);
            rho_k[m - 1] as usize
        } else {
            let rho = if let (Some(prev), true) = (prev, order > 1) {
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
                    upper = upper.min(prev[colex_rank(&sub, binom)] as usize);
                }
                self.table.strength_given_subs(&net_dims, upper)
            } else {
                self.table.strength(&net_dims, m)
            };
            if options.profile {
                // ρ_k <= ρ_{k+1}: a shape independent on k columns stays
                // so on more.
                let mut upper = rho;
                for k in (1..m).rev() {
                    upper = self.tables[k - 1].strength(&net_dims, upper.min(k));
                    rho_k[k - 1] = upper as u8;
                }
            }
            rho
        };
        rho_k[m - 1] = rho as u8;
        Ok((rho, rho_k))
    }
}

/// The t of all the verified dimensions together, at m and at each
/// prefix: by the row table's strength search, by brute force with
/// `--brute-force`, or skipped (with a note) past `max_shapes`.
struct Whole<'a> {
    net: &'a DigitalNet,
    dims: &'a [usize],
    options: &'a VerifyOptions,
}

impl Whole<'_> {
    /// At `k` columns (`table` is the row table at k), knowing the
    /// strength is at most `upper`.
    fn t(
        &self,
        table: &RowTable,
        k: usize,
        upper: usize,
        notes: &mut Vec<String>,
    ) -> Result<Option<usize>> {
        let n = self.dims.len();
        if self.options.brute_force {
            let sub = self.net.with_cols(k)?;
            return Ok(Some(brute::t_value(&sub, self.dims)?));
        }
        if shape_count(upper, n) > self.options.max_shapes {
            // Not the estimate itself: in a sharded run its bound comes
            // from the first shard's projections alone.
            notes.push(format!(
                "t of all {n} dimensions at m = {k} skipped: its search would visit more than {:.1e} shapes (--whole computes it anyway)",
                self.options.max_shapes
            ));
            return Ok(None);
        }
        Ok(Some(k - table.strength(self.dims, upper)))
    }

    /// At every prefix k = 1..m, the last being `at_m`.
    fn prefixes(&self, at_m: Option<usize>, notes: &mut Vec<String>) -> Result<Vec<PrefixT>> {
        let m = self.net.n_cols();
        let mut v = Vec::with_capacity(m);
        for k in 1..=m {
            let tk = if k == m {
                at_m
            } else {
                self.t(&RowTable::new(self.net, k), k, k, notes)?
            };
            v.push(PrefixT { m: k, t: tk });
        }
        Ok(v)
    }
}

/// The projections a report lists: every one, or with `keep` the worst
/// `keep` (ties to the earlier in order), trimmed as they come so the list
/// stays within twice that.
struct Worst {
    keep: Option<usize>,
    list: Vec<Projection>,
    /// The least t in `list` after the last trim.
    least: usize,
}

impl Worst {
    fn new(keep: Option<usize>) -> Self {
        Worst {
            keep,
            list: Vec::new(),
            least: 0,
        }
    }

    /// Offer the projection on `dims` with `t`. With a bound on what is
    /// kept, a projection that ties the worst kept comes later in order and
    /// loses the tie.
    fn offer(&mut self, dims: impl FnOnce() -> Vec<usize>, t: usize) {
        if self
            .keep
            .is_none_or(|k| self.list.len() < k || t > self.least)
        {
            self.list.push(Projection { dims: dims(), t });
        }
        if let Some(k) = self.keep
            && self.list.len() >= 2 * k.max(1024)
        {
            trim_worst(&mut self.list, k);
            self.least = self.list.iter().map(|p| p.t).min().unwrap_or(0);
        }
    }

    /// The list, the worst `keep` of `all` (with a note) when there were
    /// more.
    fn finish(mut self, all: u128, notes: &mut Vec<String>) -> Vec<Projection> {
        if let Some(k) = self.keep
            && all > k as u128
        {
            trim_worst(&mut self.list, k);
            notes.push(format!(
                "projections: the {k} worst of {all} are listed; max and sum cover all of them"
            ));
        }
        self.list
    }
}

/// One order's totals over this shard's projections.
struct OrderTally {
    max: usize,
    sum: usize,
    count: u128,
    profile: Option<OrderProfile>,
    /// The least strength seen.
    min_rho: usize,
    /// Every projection's strength by colex rank (this shard's and the
    /// others'), for the next order's bounds, when there are few enough.
    strengths: Option<Vec<u8>>,
}

/// The projections of one order, `order` of the `n` verified dimensions.
struct OrderPass<'a> {
    strength: &'a Strength<'a>,
    shard: shard::Shard,
    order: usize,
    /// Whether this order's strengths are kept for the next order.
    keep_strengths: bool,
    progress: &'a (dyn Fn(Progress) + Sync),
}

impl OrderPass<'_> {
    /// Every projection of the order, in chunks of [`CHUNK`] on the pool,
    /// bounded by `prev` (the order below's strengths by colex rank) when
    /// there is one; this shard's go to `worst` and the tally.
    fn run(&self, prev: Option<&[u8]>, worst: &mut Worst) -> Result<OrderTally> {
        let (order, n) = (self.order, self.strength.dims.len());
        let m = self.strength.net.n_cols();
        let total_u = binomial(n, order);
        let total = usize::try_from(total_u).unwrap_or(usize::MAX);
        let binom = if self.keep_strengths || prev.is_some() {
            binomials(n, order)
        } else {
            Vec::new()
        };
        let share = self.shard.share(total);
        let done = AtomicUsize::new(0);
        let mut tally = OrderTally {
            max: 0,
            sum: 0,
            count: 0,
            profile: self
                .strength
                .options
                .profile
                .then(|| OrderProfile::new(m, n)),
            min_rho: m,
            strengths: self.keep_strengths.then(|| vec![0u8; total]),
        };
        let mut combo: Vec<usize> = (0..order).collect();
        let mut index = 0usize;
        let mut more = true;
        while more {
            // A chunk of combinations, flat: `order` indices each, with
            // whether each is this shard's. Another shard's projection is
            // computed only when the next order's bounds need it.
            let mut flat: Vec<usize> = Vec::with_capacity(CHUNK * order);
            let mut ours: Vec<bool> = Vec::with_capacity(CHUNK);
            while more && ours.len() < CHUNK {
                let mine = self.shard.contains(index);
                if mine || self.keep_strengths {
                    flat.extend_from_slice(&combo);
                    ours.push(mine);
                }
                index += 1;
                more = next_combination(&mut combo, n);
            }
            let chunk: Vec<&[usize]> = flat.chunks_exact(order).collect();
            let results: Vec<Result<(usize, [u8; 64])>> =
                crate::par::map_in_order(chunk.clone(), |c| {
                    let out = self.strength.of(c, prev, &binom);
                    let d = done.fetch_add(1, Ordering::Relaxed) + 1;
                    if d.is_multiple_of(256) || d == total {
                        (self.progress)(Progress {
                            order,
                            done: d.min(share),
                            total: share,
                        });
                    }
                    out
                });
            for ((c, res), mine) in chunk.into_iter().zip(results).zip(ours) {
                let (rho, rho_k) = res?;
                if let Some(s) = tally.strengths.as_mut() {
                    s[colex_rank(c, &binom)] = rho as u8;
                }
                if mine {
                    tally.add(c, rho, &rho_k[..m], m);
                    let dims = self.strength.dims;
                    worst.offer(|| c.iter().map(|&p| dims[p]).collect(), m - rho);
                }
            }
        }
        Ok(tally)
    }
}

impl OrderTally {
    /// This shard's projection on positions `c`: strength `rho` at m, and
    /// `rho_k` at each prefix for the profile.
    fn add(&mut self, c: &[usize], rho: usize, rho_k: &[u8], m: usize) {
        self.min_rho = self.min_rho.min(rho);
        let t = m - rho;
        self.max = self.max.max(t);
        self.sum += t;
        self.count += 1;
        if let Some(p) = self.profile.as_mut() {
            p.add(c[c.len() - 1], rho_k);
        }
    }
}

/// Every order's tallies, as [`Report`] keeps them, and the smallest
/// strength at m of any projection.
struct Orders {
    max_t: BTreeMap<usize, usize>,
    sum_t: BTreeMap<usize, usize>,
    count_by_order: BTreeMap<usize, u128>,
    profile: BTreeMap<usize, OrderProfile>,
    notes: Vec<String>,
    min_rho: usize,
}

impl Strength<'_> {
    /// Orders 1 to `max_order` in turn, each bounded by the one below
    /// where its strengths were few enough to keep; this shard's share.
    fn orders(
        &self,
        shard: shard::Shard,
        max_order: usize,
        progress: &(dyn Fn(Progress) + Sync),
        worst: &mut Worst,
    ) -> Result<Orders> {
        let n = self.dims.len();
        let mut out = Orders {
            max_t: BTreeMap::new(),
            sum_t: BTreeMap::new(),
            count_by_order: BTreeMap::new(),
            profile: BTreeMap::new(),
            notes: Vec::new(),
            min_rho: self.net.n_cols(),
        };
        // Strengths of the previous order, by colex rank (when not too many).
        let mut prev: Option<Vec<u8>> = None;
        for order in 1..=max_order {
            let total_u = binomial(n, order);
            let pass = OrderPass {
                strength: self,
                shard,
                order,
                keep_strengths: total_u <= MAX_KEPT_STRENGTHS && order < max_order,
                progress,
            };
            let tally = pass.run(prev.as_deref(), worst)?;
            out.min_rho = out.min_rho.min(tally.min_rho);
            out.max_t.insert(order, tally.max);
            out.sum_t.insert(order, tally.sum);
            out.count_by_order.insert(order, tally.count);
            if let Some(p) = tally.profile {
                out.profile.insert(order, p);
            }
            if order < max_order && tally.strengths.is_none() {
                out.notes.push(format!(
                    "order {order}: {total_u} projections, too many to keep for the next order's bounds; its projections are searched in full"
                ));
            }
            prev = tally.strengths;
        }
        Ok(out)
    }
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
    let mut worst = Worst::new(options.keep_worst);
    let shard = options.shard.unwrap_or(shard::Shard::WHOLE);
    // Pairs (and single dimensions) of a base-2 net at every prefix at
    // once; at m alone it is also the fastest rank search of a pair.
    let pair_profiler = if options.brute_force {
        None
    } else {
        pairs::PairProfiler::new(net, m)
    };
    // Per-prefix tables, for the profile of what the pair kernel does not
    // cover.
    let needs_tables =
        options.profile && !options.brute_force && (max_order >= 3 || pair_profiler.is_none());
    let tables: Vec<RowTable> = if needs_tables {
        (1..=m).map(|k| RowTable::new(net, k)).collect()
    } else {
        Vec::new()
    };
    let strength = Strength {
        net,
        dims,
        options,
        table: &table,
        tables: &tables,
        pairs: pair_profiler.as_ref(),
    };
    let Orders {
        max_t,
        sum_t,
        count_by_order,
        profile,
        mut notes,
        min_rho,
    } = strength.orders(shard, max_order, progress, &mut worst)?;
    let all: u128 = (1..=max_order).map(|q| binomial(n, q)).sum();
    let projections = worst.finish(all, &mut notes);
    let (t, prefixes) = if shard.is_first() {
        let whole = Whole { net, dims, options };
        // All n dimensions were an order of their own when n <= max_order.
        let t = if n == max_order {
            max_t.get(&n).copied()
        } else {
            whole.t(&table, m, min_rho, &mut notes)?
        };
        let prefixes = if options.prefixes {
            Some(whole.prefixes(t, &mut notes)?)
        } else {
            None
        };
        (t, prefixes)
    } else {
        (None, None)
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
        profile: options.profile.then_some(profile),
        notes,
    })
}

/// The JSON document of a verification, as `genmat verify --json` writes
/// it: the [`Report`] with every dimension renumbered by `original`
/// (`original[i]`: the user's number of the net's dimension i), and the
/// degenerate pairs under `"degenerate"`. With `options.shard`, that
/// shard's part, with its identity under [`shard::KEY`] for
/// [`shard::merge`].
///
/// # Errors
/// As [`verify`]; when `original` does not number every dimension.
pub fn document(
    net: &DigitalNet,
    options: &VerifyOptions,
    original: &[usize],
    progress: &(dyn Fn(Progress) + Sync),
) -> Result<serde_json::Value> {
    if original.len() != net.n_dims() {
        return Err(Error::invalid(format!(
            "{} numbers for {} dimensions",
            original.len(),
            net.n_dims()
        )));
    }
    let mut report = verify(net, options, progress)?;
    for p in report.projections.iter_mut() {
        for d in p.dims.iter_mut() {
            *d = original[*d];
        }
    }
    let shard = options.shard.unwrap_or(shard::Shard::WHOLE);
    let all: Vec<usize> = (0..net.n_dims()).collect();
    let mut degenerate = degenerate::pairs_of_shard(net, &all, None, shard).found;
    for d in degenerate.iter_mut() {
        d.dims = [original[d.dims[0]], original[d.dims[1]]];
    }
    let internal = |e: serde_json::Error| Error::Internal(e.to_string());
    let mut v = serde_json::to_value(&report).map_err(internal)?;
    v["degenerate"] = serde_json::to_value(&degenerate).map_err(internal)?;
    if let Some(s) = options.shard {
        // What must agree for shards to merge: the net, the options that
        // change the report, and the numbering.
        let mut h = shard::Fingerprint::new();
        h.write(
            format!(
                "{} {} {} {} {:?} {} {} {} {:?} {:?}|",
                net.base(),
                net.n_rows(),
                net.n_cols(),
                net.n_dims(),
                options.dims,
                options.max_order,
                options.prefixes,
                options.brute_force,
                options.max_shapes,
                options.profile
            )
            .as_bytes(),
        );
        for c in net.matrices() {
            for i in 0..c.n_rows() {
                if net.field().is_binary() {
                    h.write(&c.row_mask(i).to_le_bytes());
                } else {
                    for d in c.row_digits(i) {
                        h.write(&d.to_le_bytes());
                    }
                }
            }
        }
        v[shard::KEY] = serde_json::json!({
            "index": s.index + 1,
            "count": s.count,
            "keep": options.keep_worst,
            "dims": original,
            "fingerprint": h.hex(),
        });
    }
    Ok(v)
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
