//! Constraint specs: what a user asks of a set of generator matrices.
//!
//! Two stages (docs/design.md §6): a raw serde layer that reads the TOML as
//! typed, with `deny_unknown_fields` and line numbers ([`toml_spec`]), or a
//! MatBuilder profile ([`matbuilder`]); then a validated [`Spec`] whose
//! [`Condition`]s expand into rank conditions, one per prefix size and shape.

pub mod matbuilder;
pub mod toml_spec;

use crate::error::{Error, Location, Result};
use crate::field::Field;
use crate::net::GenMatrix;

/// Which elementary-interval shapes a condition requires.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeFilter {
    /// Every shape (the (t, k, s)-net property).
    All,
    /// Near-cubic shapes only: every part is `floor(K/q)` or one more
    /// (MatBuilder's `stratified`).
    Stratified,
    /// Shapes whose nonzero parts differ by at most this much
    /// (MatBuilder's `net uU`).
    MaxUnbalance(usize),
    /// Shapes whose every part is a multiple of r: the elementary
    /// intervals of base b^r. With t = 0 at prefix size k = r·κ this is a
    /// (0, κ, s)-net in base b^r; at k − t not a multiple of r there is no
    /// shape. Two binary (0,2)-sequences that together are a base-4
    /// (0,4)-sequence (Ahmed, Pharr, Ostromoukhov and Huang, "SZ
    /// sequences", 2025) are this with r = 2 on their four dimensions.
    MultipleOf(usize),
}

/// How the matrices are built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Construction {
    /// Column by column under the spec's conditions (the default).
    #[default]
    Columns,
    /// Sobol' direction numbers: Joe–Kuo's polynomial per dimension and
    /// initial numbers searched dimension by dimension
    /// ([`crate::solve::directions`]).
    Sobol {
        /// Candidates per dimension.
        candidates: usize,
        /// Joe–Kuo's own initial numbers among them (from scratch).
        joe_kuo: bool,
        /// Improve Joe–Kuo's table (true) or start from nothing.
        improve: bool,
        /// Passes over the dimensions when improving.
        passes: usize,
        /// Keep Property A up to this many dimensions (0: not asked).
        property_a: usize,
        /// A dimension's score: 0 for the t sums, q for Joe and Kuo's
        /// D^(q) (1 to 9; [`crate::solve::directions::Criterion`]).
        criterion: u32,
    },
}

/// The generator-matrix structure the solver searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Structure {
    /// Upper triangular with unit diagonal (Sobol'-like), the default:
    /// every prefix's matrices are nonsingular.
    UpperTriangular,
    /// Every entry free.
    Full,
}

/// One requirement on a projection: at every prefix size `k` in
/// `from..=to`, every allowed shape of `k - t` rows is independent.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// A readable name, e.g. `net 0 1` (MatBuilder style) or the spec's `name`.
    pub name: String,
    /// Dimensions (0-based, distinct, sorted).
    pub dims: Vec<usize>,
    /// Quality parameter t.
    pub t: usize,
    /// First prefix size (columns) where it holds.
    pub from: usize,
    /// Last prefix size where it holds.
    pub to: usize,
    /// Which shapes.
    pub shapes: ShapeFilter,
    /// `Some(w)` for a soft condition: maximised with weight `w`.
    pub weight: Option<f64>,
    /// Where it was written.
    pub line: Option<usize>,
}

impl Condition {
    /// True for a hard (required) condition.
    pub fn is_hard(&self) -> bool {
        self.weight.is_none()
    }

    /// True when `shape` (parts per dimension, summing to `k - t`) is one
    /// this condition requires.
    pub fn allows(&self, shape: &[usize]) -> bool {
        match self.shapes {
            ShapeFilter::All => true,
            ShapeFilter::Stratified => {
                let total: usize = shape.iter().sum();
                let lo = total / shape.len();
                shape.iter().all(|&d| d == lo || d == lo + 1)
            }
            ShapeFilter::MaxUnbalance(u) => {
                let nz = shape.iter().filter(|&&d| d > 0);
                match (nz.clone().min(), nz.max()) {
                    (Some(lo), Some(hi)) => hi - lo <= u,
                    _ => true,
                }
            }
            ShapeFilter::MultipleOf(r) => shape.iter().all(|&d| d % r == 0),
        }
    }

    /// An upper bound on the number of shapes over all its prefix sizes
    /// (compositions of `k - t` into `|dims|` parts), as a float.
    pub fn shape_count_bound(&self) -> f64 {
        let q = self.dims.len() as f64;
        (self.from..=self.to)
            .filter(|&k| k > self.t)
            .map(|k| {
                let n = (k - self.t) as f64;
                // C(n + q - 1, q - 1) = C(n + q - 1, n)
                (1..=(k - self.t))
                    .fold(1.0, |acc, i| acc * (q - 1.0 + i as f64) / i as f64)
                    .min(f64::MAX / 2.0)
                    .max(n.min(1.0))
            })
            .sum()
    }

    /// What checking and searching this condition costs, the measure its
    /// limits follow ([`crate::limits`]): a hard condition the memory of
    /// its lowered rank conditions (from the bound on its shapes, or their
    /// exact count where the bound is over the budget and the count is
    /// cheap), a soft one the shapes counted every time it is scored.
    pub fn cost(&self) -> ConditionCost {
        use crate::limits::{MAX_ENUMERATED_SHAPES, MAX_LOWERED_BYTES, lowered_bytes};
        let bound = self.shape_count_bound();
        if !self.is_hard() {
            return ConditionCost {
                lowered_bytes: 0.0,
                soft_shapes: bound,
            };
        }
        let bytes_of = |count: &dyn Fn(usize) -> f64| -> f64 {
            (self.from..=self.to)
                .filter(|&k| k > self.t)
                .map(|k| count(k) * lowered_bytes(k - self.t))
                .sum()
        };
        let mut bytes = bytes_of(&|k| self.composition_bound(k - self.t));
        if bytes > MAX_LOWERED_BYTES && bound <= MAX_ENUMERATED_SHAPES {
            bytes = bytes_of(&|k| self.shape_count_at(k) as f64);
        }
        ConditionCost {
            lowered_bytes: bytes,
            soft_shapes: 0.0,
        }
    }

    /// C(n + q − 1, q − 1): the compositions of n into this condition's q
    /// parts, as a float.
    fn composition_bound(&self, n: usize) -> f64 {
        let q = self.dims.len() as f64;
        (1..=n)
            .fold(1.0, |acc, i| acc * (q - 1.0 + i as f64) / i as f64)
            .min(f64::MAX / 2.0)
    }

    /// How many shapes [`Condition::shapes_at`] gives at prefix size `k`,
    /// counted as they are enumerated (none is kept).
    pub fn shape_count_at(&self, k: usize) -> usize {
        if k < self.from || k > self.to || self.t >= k {
            return 0;
        }
        let mut n = 0;
        crate::combin::for_each_composition(k - self.t, self.dims.len(), &mut |d| {
            n += usize::from(self.allows(d));
            true
        });
        n
    }

    /// Every required shape at prefix size `k` (empty outside `from..=to`
    /// or when `t >= k`).
    pub fn shapes_at(&self, k: usize) -> Vec<Vec<usize>> {
        if k < self.from || k > self.to || self.t >= k {
            return Vec::new();
        }
        let total = k - self.t;
        let mut out = Vec::new();
        crate::combin::for_each_composition(total, self.dims.len(), &mut |d| {
            if self.allows(d) {
                out.push(d.to_vec());
            }
            true
        });
        out
    }
}

/// How the t-values of the scored projections are folded into one merit
/// (docs/design.md §9). With t_k(P) the t-value of projection P on the first
/// b^k points, per order q: `M_q` = the largest t_k(P) over the scored
/// projections of order q and the scored prefixes k, `S_q` = the sum of
/// t_k(P) over both. Merits compare lexicographically, smaller better.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Aggregate {
    /// (Σ_q w_q M_q + soft penalties, Σ_q w_q S_q): the worst projection
    /// first, then the total. With one prefix and power 1 (the default
    /// here) this is LatNet Builder's `-q inf` merit with its `-q 1` as
    /// the tie-break; a larger [`power`](Merit::power) makes the
    /// tie-break count the projections at the top t first.
    MaxThenSum,
    /// (Σ_q w_q S_q + soft penalties, Σ_q w_q M_q), where S_q sums each
    /// t as (ρ^t − 1)/(ρ − 1) with the merit's [`power`](Merit::power) ρ
    /// (t itself at ρ = 1): the total first, a high t weighing more than
    /// several low ones.
    SumThenMax,
}

/// What a condition costs ([`Condition::cost`]), summed over a spec's
/// conditions with `+`.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ConditionCost {
    /// Bytes of the rank conditions the column search holds (hard
    /// conditions).
    pub lowered_bytes: f64,
    /// Shapes counted each time a candidate is scored (soft conditions).
    pub soft_shapes: f64,
}

impl std::ops::Add for ConditionCost {
    type Output = ConditionCost;

    fn add(self, other: ConditionCost) -> ConditionCost {
        ConditionCost {
            lowered_bytes: self.lowered_bytes + other.lowered_bytes,
            soft_shapes: self.soft_shapes + other.soft_shapes,
        }
    }
}

impl ConditionCost {
    /// Why this cost is over a budget of [`crate::limits`], as the end of
    /// a sentence ("would hold ... ", "have about ..."), or `None`.
    pub fn over_budget(&self) -> Option<String> {
        use crate::limits::{MAX_LOWERED_BYTES, MAX_SOFT_SHAPES};
        if self.lowered_bytes > MAX_LOWERED_BYTES {
            return Some(format!(
                "would hold about {:.1} GiB of rank conditions in the search, more than its {:.0} GiB",
                self.lowered_bytes / (1u64 << 30) as f64,
                MAX_LOWERED_BYTES / (1u64 << 30) as f64
            ));
        }
        if self.soft_shapes > MAX_SOFT_SHAPES {
            return Some(format!(
                "have about {:.1e} soft shapes, more than the {MAX_SOFT_SHAPES:.0e} that can be counted \
                 for every candidate in reasonable time (about 0.3 µs a shape)",
                self.soft_shapes
            ));
        }
        None
    }
}

impl Aggregate {
    /// The merit's (first term, tie-break), smaller better, from
    /// Σ_q w_q M_q (`maxes`), Σ_q w_q S_q (`sums`) and what the soft
    /// conditions did not earn: the one place where the terms are ordered
    /// (the solver's evaluator and `verify::merit` both fold through it).
    pub fn terms(self, maxes: f64, sums: f64, soft_penalty: f64) -> (f64, f64) {
        match self {
            Aggregate::MaxThenSum => (maxes + soft_penalty, sums),
            Aggregate::SumThenMax => (sums + soft_penalty, maxes),
        }
    }

    /// The name specs and reports use.
    pub fn name(self) -> &'static str {
        match self {
            Aggregate::MaxThenSum => "max-then-sum",
            Aggregate::SumThenMax => "sum-then-max",
        }
    }
}

/// How far one (order, prefix) cell with this max and plain sum of t is
/// above a baseline's cell: max(0, max − base max) + max(0, sum − base
/// sum) (`baseline = "sobol"`, docs/design.md §9).
pub fn cell_excess(max: usize, sum: usize, base_max: usize, base_sum: usize) -> usize {
    sum.saturating_sub(base_sum) + max.saturating_sub(base_max)
}

/// The figure of merit a spec optimises under its hard conditions: the
/// t-values of every projection of the scored orders over the scored
/// dimensions, at every scored prefix size (docs/design.md §9).
#[derive(Clone, Debug, PartialEq)]
pub struct Merit {
    orders: Vec<usize>,
    order_weights: Vec<f64>,
    dims: Vec<usize>,
    from: usize,
    to: usize,
    aggregate: Aggregate,
    power: f64,
    neighbours: Option<usize>,
    all_pairs_at: Option<usize>,
    baseline: Option<Baseline>,
    /// `Some`: order 4 scores these projections only (its groups).
    groups: Option<Vec<Vec<usize>>>,
    repair: bool,
}

/// Which 4-D projections a merit scores where its `orders` leave 4 out
/// ([`MeritParts::groups`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub enum GroupAsk {
    /// With the default orders, up to [`DEFAULT_TRIPLES_UP_TO`] scored
    /// dimensions: the groups the conditions name together and every four
    /// consecutive scored dimensions ([`default_groups`]); none otherwise.
    #[default]
    Default,
    /// No 4-D projection beyond what `orders` asks.
    Off,
    /// These projections (4 distinct scored dimensions each).
    These(Vec<Vec<usize>>),
}

/// The weight of order 4 when it scores groups only
/// ([`MeritParts::group_weight`]): measured on `default.toml` and
/// `pathtracer.toml` over seeds (BENCHMARKS.md, "Order 4 in the default
/// merit"), it protects the pixel + lens and neighbouring 4-D projections
/// without raising the pairs' and triples' maxima.
pub const DEFAULT_GROUP_WEIGHT: f64 = 0.5;

/// At most this many groups are derived from the conditions; past it (a
/// group such as `all-pairs` names every 4-subset) only the conditions of
/// order 4 and the consecutive windows are scored.
pub const MAX_DEFAULT_GROUPS: usize = 64;

/// The default groups of a merit over `dims` (ascending): every
/// condition's dimensions that are exactly four scored ones, every union
/// of two conditions' dimensions that is, and every four consecutive
/// scored dimensions; sorted, without repeats. Past
/// [`MAX_DEFAULT_GROUPS`] unions, the unions are left out.
pub fn default_groups(conditions: &[Condition], dims: &[usize]) -> Vec<Vec<usize>> {
    let scored = |g: &[usize]| g.len() == 4 && g.iter().all(|d| dims.binary_search(d).is_ok());
    let mut own: Vec<Vec<usize>> = conditions
        .iter()
        .map(|c| c.dims.clone())
        .filter(|g| scored(g))
        .collect();
    own.extend(dims.windows(4).map(<[usize]>::to_vec));
    let sets: Vec<&[usize]> = {
        let mut v: Vec<&[usize]> = conditions
            .iter()
            .map(|c| c.dims.as_slice())
            .filter(|d| (2..4).contains(&d.len()))
            .collect();
        v.sort_unstable();
        v.dedup();
        v
    };
    let mut unions: Vec<Vec<usize>> = Vec::new();
    'outer: for (i, a) in sets.iter().enumerate() {
        for b in &sets[i + 1..] {
            let mut u: Vec<usize> = a.iter().chain(b.iter()).copied().collect();
            u.sort_unstable();
            u.dedup();
            if scored(&u) {
                unions.push(u);
                if unions.len() > MAX_DEFAULT_GROUPS {
                    unions.clear();
                    break 'outer;
                }
            }
        }
    }
    own.extend(unions);
    own.sort_unstable();
    own.dedup();
    own
}

/// A net the merit judges complete candidates against first
/// ([`Merit::baseline`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Baseline {
    /// Joe–Kuo Sobol' with the spec's dimensions and m (base 2): spec
    /// dimension d is Sobol' dimension d.
    Sobol,
    /// None: not even the default floor where Joe–Kuo Sobol' meets every
    /// hard condition (the result nowhere worse than Sobol' in a scored
    /// cell); the merit alone decides there, no worse than Sobol' on it.
    None,
}

pub use crate::limits::MAX_FAR_PAIRS;

/// The default [`Merit::power`] of `sum-then-max` (`max-then-sum`'s is 1,
/// its sums being the tie-break only): measured on
/// `default.toml` with `--effort 2` over 8 seeds (BENCHMARKS.md), 1.2 kept
/// every prefix's largest t within one of Joe–Kuo Sobol's on 6 seeds,
/// where plain sums (1.0) let one triple reach t = 8 where Sobol's worst
/// is 4, at about the same total.
pub const DEFAULT_POWER: f64 = 1.2;

/// The largest [`Merit::power`] a spec may ask for.
pub const MAX_POWER: f64 = 4.0;

pub use crate::limits::MAX_CONDITIONS;

/// Up to this many merit dimensions, the default merit scores pairs and
/// triples.
pub const DEFAULT_TRIPLES_UP_TO: usize = 16;
/// Up to this many merit dimensions, the default merit scores every pair;
/// past it, only pairs of dimensions less than [`DEFAULT_NEIGHBOURS`]
/// apart.
pub const DEFAULT_ALL_PAIRS_UP_TO: usize = 64;
/// The window of the default merit past [`DEFAULT_ALL_PAIRS_UP_TO`]
/// dimensions.
pub const DEFAULT_NEIGHBOURS: usize = 16;

impl Merit {
    /// The scored projection orders, ascending.
    pub fn orders(&self) -> &[usize] {
        &self.orders
    }

    /// The weight of each order in [`orders`](Self::orders).
    pub fn order_weights(&self) -> &[f64] {
        &self.order_weights
    }

    /// The scored dimensions, ascending.
    pub fn dims(&self) -> &[usize] {
        &self.dims
    }

    /// The first scored prefix size k.
    pub fn from(&self) -> usize {
        self.from
    }

    /// The last scored prefix size k.
    pub fn to(&self) -> usize {
        self.to
    }

    /// How t-values are folded.
    pub fn aggregate(&self) -> Aggregate {
        self.aggregate
    }

    /// ρ of the sums: each t-value counts as (ρ^t − 1)/(ρ − 1) (t itself
    /// at ρ = 1), so one high t weighs more than several low ones. By
    /// default [`DEFAULT_POWER`] with `sum-then-max` and 1 with
    /// `max-then-sum`.
    pub fn power(&self) -> f64 {
        self.power
    }

    /// What one projection's t-value adds to the sums: (ρ^t − 1)/(ρ − 1),
    /// or t when ρ = 1.
    pub fn t_weight(&self, t: usize) -> f64 {
        power_weight(self.power, t)
    }

    /// `Some(w)`: only projections whose dimensions lie within `w`
    /// consecutive entries of [`dims`](Self::dims) are scored.
    pub fn neighbours(&self) -> Option<usize> {
        self.neighbours
    }

    /// `Some(k)`: the pairs the window leaves out are scored too, at
    /// prefix k only ([`far_pairs`](Self::far_pairs)); they join order 2's
    /// maximum and sum at k.
    pub fn all_pairs_at(&self) -> Option<usize> {
        self.all_pairs_at
    }

    /// `Some(b)`: a complete net is judged first by how far it is above
    /// the baseline b, summed over each scored (order, prefix): the
    /// weighted excess of its max t and of its sum of t over b's, 0 when it
    /// is nowhere worse (what `genmat compare NET sobol --fail-if-worse`
    /// checks); the aggregate only breaks ties. Partial nets, while the
    /// solver places its blocks, are judged by the aggregate alone.
    pub fn baseline(&self) -> Option<Baseline> {
        self.baseline
    }

    /// Whether the polish also repairs, where Joe–Kuo Sobol' exists, a
    /// projection whose t at a prefix size below the polished columns is
    /// more than Sobol's max + 1 there (docs/design.md §2, step 6):
    /// `[merit] repair = true`. It costs up to a few polishes more
    /// (`pathtracer.toml`: 6 s to 12 s), so it is asked, not default.
    pub fn repair(&self) -> bool {
        self.repair
    }

    /// `Some`: order 4 scores these projections only, not every 4-subset
    /// ([`GroupAsk`]).
    pub fn groups(&self) -> Option<&[Vec<usize>]> {
        self.groups.as_deref()
    }

    /// How many projections of order `q` are scored (what
    /// [`projections`](Self::projections) lists, counted without listing
    /// them).
    pub fn projection_count(&self, q: usize) -> f64 {
        use crate::combin::binomial_f64;
        let n = self.dims.len();
        match (&self.groups, self.neighbours) {
            _ if q == 0 || !self.orders.contains(&q) => 0.0,
            (Some(g), _) if q == 4 => g.len() as f64,
            (_, Some(w)) => (0..n)
                .map(|i| binomial_f64((n - i - 1).min(w.saturating_sub(1)), q - 1))
                .sum(),
            (_, None) => binomial_f64(n, q),
        }
    }

    /// How many pairs [`far_pairs`](Self::far_pairs) lists.
    pub fn far_pair_count(&self) -> f64 {
        match (self.all_pairs_at, self.neighbours) {
            (Some(_), Some(w)) => {
                let n = self.dims.len();
                (0..n).map(|i| n.saturating_sub(i + w) as f64).sum()
            }
            _ => 0.0,
        }
    }

    /// The pairs of [`dims`](Self::dims) outside the window, scored at
    /// [`all_pairs_at`](Self::all_pairs_at) (empty without it).
    pub fn far_pairs(&self) -> Vec<Vec<usize>> {
        let (Some(_), Some(w)) = (self.all_pairs_at, self.neighbours) else {
            return Vec::new();
        };
        let n = self.dims.len();
        (0..n)
            .flat_map(|i| (i + w..n).map(move |j| (i, j)))
            .map(|(i, j)| vec![self.dims[i], self.dims[j]])
            .collect()
    }

    /// Every scored projection of order `q` (dimension indices of the
    /// net, ascending), in lexicographic order.
    pub fn projections(&self, q: usize) -> Vec<Vec<usize>> {
        if let (4, Some(g)) = (q, &self.groups) {
            return g.clone();
        }
        let n = self.dims.len();
        if q == 0 || q > n {
            return Vec::new();
        }
        let mut out = Vec::new();
        let Some(w) = self.neighbours else {
            let mut idx: Vec<usize> = (0..q).collect();
            loop {
                out.push(idx.iter().map(|&i| self.dims[i]).collect());
                if !crate::combin::next_combination(&mut idx, n) {
                    return out;
                }
            }
        };
        // Within a window: per first index i, the rest drawn from the w - 1
        // after it (the same lexicographic order, without walking every
        // combination of n).
        for i in 0..n {
            let after = (n - i - 1).min(w.saturating_sub(1));
            if after < q - 1 {
                continue;
            }
            let mut idx: Vec<usize> = (0..q - 1).collect();
            loop {
                out.push(
                    std::iter::once(self.dims[i])
                        .chain(idx.iter().map(|&j| self.dims[i + 1 + j]))
                        .collect(),
                );
                if !crate::combin::next_combination(&mut idx, after) {
                    break;
                }
            }
        }
        out
    }

    /// The weight of order `q` (0 when it is not scored).
    pub fn weight_of(&self, q: usize) -> f64 {
        self.orders
            .iter()
            .position(|&o| o == q)
            .map_or(0.0, |i| self.order_weights[i])
    }
}

/// (ρ^t − 1)/(ρ − 1), or t when ρ = 1: the weight of a t-value in a
/// merit's sums with power ρ (either aggregate).
pub fn power_weight(rho: f64, t: usize) -> f64 {
    if rho == 1.0 {
        t as f64
    } else {
        (rho.powi(t as i32) - 1.0) / (rho - 1.0)
    }
}

/// A merit as written, before validation: `None` fields take the
/// documented defaults (see [`Spec::new`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MeritParts {
    /// Projection orders (default `[2, 3]`, narrowed past
    /// [`DEFAULT_TRIPLES_UP_TO`] dimensions).
    pub orders: Option<Vec<usize>>,
    /// Weight per order, same length as `orders` (default 1 each).
    pub weights: Option<Vec<f64>>,
    /// Scored dimensions (default all).
    pub dims: Option<Vec<usize>>,
    /// First scored prefix (default 1).
    pub from: Option<usize>,
    /// Last scored prefix (default m).
    pub to: Option<usize>,
    /// Folding (default [`Aggregate::MaxThenSum`]).
    pub aggregate: Option<Aggregate>,
    /// ρ of the sums (default [`DEFAULT_POWER`] with `sum-then-max`, 1
    /// with `max-then-sum`).
    pub power: Option<f64>,
    /// Window of consecutive scored dimensions (default none, or
    /// [`DEFAULT_NEIGHBOURS`] past [`DEFAULT_ALL_PAIRS_UP_TO`] dimensions).
    pub neighbours: Option<usize>,
    /// The prefix at which the pairs outside the window are scored too
    /// (default `to` where the default window applies and there are at
    /// most [`MAX_FAR_PAIRS`] of them).
    pub all_pairs_at: Option<usize>,
    /// The net complete candidates are judged against first (default
    /// none).
    pub baseline: Option<Baseline>,
    /// The 4-D projections scored where `orders` leave 4 out (default
    /// [`GroupAsk::Default`]).
    pub groups: GroupAsk,
    /// The weight of order 4 over its groups (default
    /// [`DEFAULT_GROUP_WEIGHT`]).
    pub group_weight: Option<f64>,
    /// Whether the polish repairs projections above the per-prefix rule
    /// at the smaller prefix sizes too (default false; [`Merit::repair`]).
    pub repair: Option<bool>,
    /// Where the `[merit]` table was written (a line), for messages.
    pub line: Option<usize>,
}

/// Everything a spec says, as read: the input of [`Spec::new`], which
/// checks it. Readers fill it; nothing else builds a [`Spec`].
#[derive(Clone, Debug)]
pub struct SpecParts {
    /// GF(b).
    pub field: Field,
    /// Columns m.
    pub m: usize,
    /// Rows r.
    pub n_rows: usize,
    /// Dimension names (or their indices as text).
    pub dim_names: Vec<String>,
    /// The search seed.
    pub seed: u64,
    /// Conditions, in the order written.
    pub conditions: Vec<Condition>,
    /// Dimensions given, not searched: (dimension, matrix, line).
    pub fixed: Vec<(usize, GenMatrix, Option<usize>)>,
    /// The structure to search.
    pub structure: Structure,
    /// How the matrices are built.
    pub construction: Construction,
    /// `None`: no merit (`merit = false`); otherwise the merit as written.
    pub merit: Option<MeritParts>,
    /// The spec's source name.
    pub source: String,
    /// A hash of the spec's text.
    pub hash: String,
}

/// A validated spec: every condition names existing dimensions with a
/// meaningful range, fixed matrices have the spec's base and size, the
/// merit's orders, dimensions and range fit. Built only by [`Spec::new`].
#[derive(Clone, Debug)]
pub struct Spec {
    field: Field,
    m: usize,
    n_rows: usize,
    dim_names: Vec<String>,
    seed: u64,
    conditions: Vec<Condition>,
    fixed: Vec<(usize, GenMatrix)>,
    structure: Structure,
    construction: Construction,
    merit: Option<Merit>,
    source: String,
    hash: String,
}

impl Spec {
    /// Check `parts` and build the spec.
    ///
    /// # Errors
    /// [`Error::Input`] naming the source and line of the first problem:
    /// a size out of range, duplicate or unknown dimensions, a condition
    /// whose range is empty or whose t says nothing, a non-positive weight,
    /// a fixed matrix of the wrong base or size or fixed twice, a merit
    /// order of 0 or above the number of its dimensions.
    pub fn new(parts: SpecParts) -> Result<Spec> {
        let SpecParts {
            field,
            m,
            n_rows,
            dim_names,
            seed,
            conditions,
            fixed,
            structure,
            construction,
            merit,
            source,
            hash,
        } = parts;
        let whole = || Location::source(&source);
        let at = |line: Option<usize>, msg: String| match line {
            Some(l) => Error::at_line(&source, l, msg),
            None => Error::input_at(whole(), msg),
        };
        crate::net::check_size(field, m, m).map_err(|e| e.in_source(&source))?;
        if n_rows < m {
            return Err(at(
                None,
                format!("rows = {n_rows} is below m = {m}: expected at least m"),
            ));
        }
        crate::net::check_size(field, n_rows, m).map_err(|e| e.in_source(&source))?;
        let s = dim_names.len();
        if s == 0 {
            return Err(at(None, "the spec has no dimension".into()));
        }
        if s > crate::limits::MAX_SPEC_DIMS {
            return Err(at(
                None,
                format!(
                    "{s} dimensions: a spec has at most {}",
                    crate::limits::MAX_SPEC_DIMS
                ),
            ));
        }
        let mut seen = std::collections::HashSet::with_capacity(s);
        if let Some(n) = dim_names.iter().find(|n| !seen.insert(n.as_str())) {
            return Err(at(None, format!("dimension name `{n}` appears twice")));
        }
        check_conditions(&conditions, s, m, &at)?;
        let fixed_ok = check_fixed(fixed, field, m, &dim_names, &at)?;
        let merit = match merit {
            None => None,
            Some(mp) => Some(validate_merit(mp, s, m, field, &conditions, &at)?),
        };
        Ok(Spec {
            field,
            m,
            n_rows,
            dim_names,
            seed,
            conditions,
            fixed: fixed_ok,
            structure,
            construction,
            merit,
            source,
            hash,
        })
    }

    /// How the matrices are built.
    pub fn construction(&self) -> Construction {
        self.construction
    }

    /// GF(b).
    pub fn field(&self) -> Field {
        self.field
    }

    /// Columns m: the largest net has b^m points.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Rows r (at least m).
    pub fn n_rows(&self) -> usize {
        self.n_rows
    }

    /// The number of dimensions s.
    pub fn n_dims(&self) -> usize {
        self.dim_names.len()
    }

    /// Dimension names (their indices as text where the spec gave a count).
    pub fn dim_names(&self) -> &[String] {
        &self.dim_names
    }

    /// The search seed.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Conditions, in the order written.
    pub fn conditions(&self) -> &[Condition] {
        &self.conditions
    }

    /// Dimensions given, not searched: (dimension, m x m matrix).
    pub fn fixed(&self) -> &[(usize, GenMatrix)] {
        &self.fixed
    }

    /// The structure to search.
    pub fn structure(&self) -> Structure {
        self.structure
    }

    /// The figure of merit, `None` with `merit = false`.
    pub fn merit(&self) -> Option<&Merit> {
        self.merit.as_ref()
    }

    /// The same spec with `conditions` in place of its own (what
    /// `explain` varies: one dropped, or one with a larger t).
    pub fn with_conditions(&self, conditions: Vec<Condition>) -> Spec {
        let mut other = self.clone();
        other.conditions = conditions;
        other
    }

    /// The same spec without its merit (`merit = false`).
    pub fn without_merit(&self) -> Spec {
        let mut other = self.clone();
        other.merit = None;
        other
    }

    /// The same spec with only the hard conditions `keep` (indices into
    /// [`Spec::conditions`]), no soft condition and no merit, searched with
    /// `structure`: a question about feasibility alone.
    pub fn hard_subset(&self, keep: &[usize], structure: Structure) -> Spec {
        let mut sub = self.clone();
        sub.conditions = keep
            .iter()
            .filter_map(|&i| self.conditions.get(i))
            .filter(|c| c.is_hard())
            .cloned()
            .collect();
        sub.merit = None;
        sub.structure = structure;
        sub
    }

    /// The spec's source name.
    pub fn source(&self) -> &str {
        &self.source
    }

    /// A hash of the spec's text (FNV-1a, 64 bits, hex).
    pub fn hash(&self) -> &str {
        &self.hash
    }
}

/// One condition of a spec of `s` dimensions and m columns: dimensions given,
/// distinct, sorted and in range; 1 <= from <= to <= m; t below `to`; a
/// positive weight if any; its rank conditions within the budget.
fn check_condition(c: &Condition, s: usize, m: usize, at: &dyn Fn(String) -> Error) -> Result<()> {
    if c.dims.is_empty() {
        return Err(at(format!("`{}` names no dimension", c.name)));
    }
    if c.dims.windows(2).any(|w| w[0] >= w[1]) {
        return Err(at(format!(
            "`{}`: dimensions must be distinct (and are kept sorted)",
            c.name
        )));
    }
    if let Some(&d) = c.dims.iter().find(|&&d| d >= s) {
        return Err(at(format!(
            "`{}`: dimension {d} does not exist (the spec has {s} dimensions, 0 to {})",
            c.name,
            s - 1
        )));
    }
    if c.from == 0 || c.from > c.to || c.to > m {
        return Err(at(format!(
            "`{}`: from = {} and to = {} must satisfy 1 <= from <= to <= m = {m}",
            c.name, c.from, c.to
        )));
    }
    if c.t >= c.to {
        return Err(at(format!(
            "`{}`: t = {} is not below every prefix size (to = {}): the condition says nothing",
            c.name, c.t, c.to
        )));
    }
    if let Some(w) = c.weight
        && !(w.is_finite() && w > 0.0)
    {
        return Err(at(format!(
            "`{}`: weight {} must be a positive number",
            c.name,
            shown(w)
        )));
    }
    if let Some(why) = c.cost().over_budget() {
        return Err(at(format!(
            "`{}`: its {} dimensions at prefix sizes {} to {} {why}; split it into smaller projections or raise t",
            c.name,
            c.dims.len(),
            c.from,
            c.to
        )));
    }
    Ok(())
}

/// Each condition against the spec's dimensions and size, then their
/// count and joint cost.
fn check_conditions(
    conditions: &[Condition],
    s: usize,
    m: usize,
    at: &dyn Fn(Option<usize>, String) -> Error,
) -> Result<()> {
    for c in conditions {
        check_condition(c, s, m, &|msg| at(c.line, msg))?;
    }
    if conditions.len() > MAX_CONDITIONS {
        return Err(at(
            None,
            format!(
                "{} conditions: a spec has at most {MAX_CONDITIONS}",
                conditions.len()
            ),
        ));
    }
    let total = conditions
        .iter()
        .map(Condition::cost)
        .fold(ConditionCost::default(), |a, b| a + b);
    if let Some(why) = total.over_budget() {
        return Err(at(
            None,
            format!(
                "the conditions together {why}: ask for fewer projections, fewer prefix sizes or a larger t"
            ),
        ));
    }
    Ok(())
}

/// The given matrices: each of an existing dimension, once, m x m in the
/// spec's base.
fn check_fixed(
    fixed: Vec<(usize, GenMatrix, Option<usize>)>,
    field: Field,
    m: usize,
    dim_names: &[String],
    at: &dyn Fn(Option<usize>, String) -> Error,
) -> Result<Vec<(usize, GenMatrix)>> {
    let s = dim_names.len();
    let mut fixed_ok: Vec<(usize, GenMatrix)> = Vec::with_capacity(fixed.len());
    for (d, mat, line) in fixed {
        let e = |msg| at(line, msg);
        if d >= s {
            return Err(e(format!(
                "fixed dimension {d} does not exist (the spec has {s}, 0 to {})",
                s - 1
            )));
        }
        if fixed_ok.iter().any(|(x, _)| *x == d) {
            return Err(e(format!("dimension `{}` is fixed twice", dim_names[d])));
        }
        if mat.field() != field || mat.n_cols() != m || mat.n_rows() != m {
            return Err(e(format!(
                "the matrix fixed for `{}` is {}x{} in base {}; the spec needs {m}x{m} in base {}",
                dim_names[d],
                mat.n_rows(),
                mat.n_cols(),
                mat.base(),
                field.base()
            )));
        }
        fixed_ok.push((d, mat));
    }
    Ok(fixed_ok)
}

fn validate_merit(
    mp: MeritParts,
    s: usize,
    m: usize,
    field: Field,
    conditions: &[Condition],
    at: &dyn Fn(Option<usize>, String) -> Error,
) -> Result<Merit> {
    let e = |msg: String| at(mp.line, msg);
    if mp.baseline == Some(Baseline::Sobol) {
        check_sobol_baseline(s, m, field, &e)?;
    }
    let dims = merit_dims(mp.dims, s, &e)?;
    let n = dims.len();
    let (default_orders, default_neighbours) = if n <= DEFAULT_TRIPLES_UP_TO {
        (vec![2, 3], None)
    } else if n <= DEFAULT_ALL_PAIRS_UP_TO {
        (vec![2], None)
    } else {
        (vec![2], Some(DEFAULT_NEIGHBOURS))
    };
    let explicit_orders = mp.orders.is_some();
    let mut pairs = orders_and_weights(mp.orders, mp.weights, default_orders, n, &e)?;
    let from = mp.from.unwrap_or(1);
    let to = mp.to.unwrap_or(m);
    if from == 0 || from > to || to > m {
        return Err(e(format!(
            "[merit]: from = {from} and to = {to} must satisfy 1 <= from <= to <= m = {m}"
        )));
    }
    let neighbours = match mp.neighbours {
        Some(0) => return Err(e("[merit]: neighbours must be at least 1".into())),
        Some(w) => Some(w),
        None if explicit_orders => None,
        None => default_neighbours,
    };
    let aggregate = mp.aggregate.unwrap_or(Aggregate::MaxThenSum);
    let power = merit_power(aggregate, mp.power, &e)?;
    let has_order_4 = pairs.iter().any(|p| p.0 == 4);
    let groups = match mp.groups {
        GroupAsk::Off => Vec::new(),
        GroupAsk::Default if explicit_orders || !(4..=DEFAULT_TRIPLES_UP_TO).contains(&n) => {
            Vec::new()
        }
        GroupAsk::Default => default_groups(conditions, &dims),
        GroupAsk::These(_) if has_order_4 => {
            return Err(e(
                "[merit]: groups choose 4-D projections where `orders` leave 4 out; with 4 among the orders every 4-D projection is scored already".into(),
            ));
        }
        GroupAsk::These(list) => merit_groups(list, &dims, &e)?,
    };
    let group_weight = merit_group_weight(mp.group_weight, !groups.is_empty(), has_order_4, &e)?;
    if !groups.is_empty() {
        pairs.push((4, group_weight));
        pairs.sort_by_key(|p| p.0);
    }
    let has_pairs = pairs.iter().any(|p| p.0 == 2);
    let window = PairWindow {
        neighbours,
        written: mp.neighbours.is_some(),
        has_pairs,
        n,
        from,
        to,
    };
    let all_pairs_at = merit_all_pairs_at(mp.all_pairs_at, &window, &e)?;
    check_merit_size(&pairs, n, &groups, neighbours, all_pairs_at, &e)?;
    Ok(Merit {
        orders: pairs.iter().map(|p| p.0).collect(),
        order_weights: pairs.iter().map(|p| p.1).collect(),
        dims,
        from,
        to,
        aggregate,
        power,
        neighbours,
        all_pairs_at,
        baseline: mp.baseline,
        groups: (!groups.is_empty()).then_some(groups),
        repair: mp.repair.unwrap_or(false),
    })
}

/// `[merit] power`: within 1..=MAX_POWER, or the aggregate's default.
fn merit_power(
    aggregate: Aggregate,
    power: Option<f64>,
    e: &dyn Fn(String) -> Error,
) -> Result<f64> {
    Ok(match (aggregate, power) {
        (_, Some(p)) if !(p.is_finite() && (1.0..=MAX_POWER).contains(&p)) => {
            return Err(e(format!(
                "[merit]: power = {}: expected a number from 1 to {MAX_POWER}",
                shown(p)
            )));
        }
        (_, Some(p)) => p,
        (Aggregate::MaxThenSum, None) => 1.0,
        (Aggregate::SumThenMax, None) => DEFAULT_POWER,
    })
}

/// `[merit] group_weight`: only where the merit scores groups and order 4
/// is not among the orders (then its weight is in `weights`).
fn merit_group_weight(
    weight: Option<f64>,
    has_groups: bool,
    has_order_4: bool,
    e: &dyn Fn(String) -> Error,
) -> Result<f64> {
    match weight {
        Some(w) if !(w.is_finite() && w >= 0.0) => Err(e(format!(
            "[merit]: group_weight {} must be a number >= 0",
            shown(w)
        ))),
        Some(_) if !has_groups && !has_order_4 => Err(e(
            "[merit]: group_weight weighs the groups, and this merit scores none (groups = false, `orders` given, or fewer than 4 or more than 16 scored dimensions)".into(),
        )),
        Some(_) if has_order_4 => Err(e(
            "[merit]: group_weight weighs order 4 over its groups; with 4 among the orders its weight is in `weights`".into(),
        )),
        w => Ok(w.unwrap_or(DEFAULT_GROUP_WEIGHT)),
    }
}

/// What `all_pairs_at` is checked against: the merit's window of
/// neighbours (and whether the spec wrote it), whether pairs are scored,
/// the scored dimensions and prefixes.
struct PairWindow {
    neighbours: Option<usize>,
    written: bool,
    has_pairs: bool,
    n: usize,
    from: usize,
    to: usize,
}

/// `[merit] all_pairs_at`: a prefix in `from..=to`, with a window and
/// pairs; by default `to` under the default window when the pairs it
/// leaves out are few enough.
fn merit_all_pairs_at(
    asked: Option<usize>,
    w: &PairWindow,
    e: &dyn Fn(String) -> Error,
) -> Result<Option<usize>> {
    let (from, to) = (w.from, w.to);
    match (asked, w.neighbours) {
        (Some(_), None) => Err(e(
            "[merit]: all_pairs_at scores the pairs `neighbours` leaves out; without neighbours every pair of the scored orders is scored already".into(),
        )),
        (Some(_), Some(_)) if !w.has_pairs => Err(e(
            "[merit]: all_pairs_at scores pairs, but 2 is not among the orders".into(),
        )),
        (Some(k), Some(_)) if k < from || k > to => Err(e(format!(
            "[merit]: all_pairs_at = {k}: expected a prefix from {from} to {to}"
        ))),
        (Some(k), Some(_)) => Ok(Some(k)),
        (None, Some(nb)) if !w.written && w.has_pairs && far_pairs(w.n, nb) <= MAX_FAR_PAIRS => {
            Ok(Some(to))
        }
        (None, _) => Ok(None),
    }
}

/// `baseline = "sobol"` needs base 2 and a size Joe–Kuo's table covers.
fn check_sobol_baseline(
    s: usize,
    m: usize,
    field: Field,
    e: &dyn Fn(String) -> Error,
) -> Result<()> {
    let sobol_dims = crate::net::JoeKuoTable::embedded().n_dims();
    if !field.is_binary() {
        return Err(e(format!(
            "[merit] baseline = \"sobol\": Sobol' is a base-2 net; this spec is in base {}",
            field.base()
        )));
    }
    if s > sobol_dims || m > 64 {
        return Err(e(format!(
            "[merit] baseline = \"sobol\": Joe–Kuo Sobol' has {sobol_dims} dimensions and at most 64 columns; this spec has {s} and m = {m}"
        )));
    }
    Ok(())
}

/// The scored dimensions (default all `s`), sorted: none twice, each
/// in range, at least one.
fn merit_dims(
    dims: Option<Vec<usize>>,
    s: usize,
    e: &dyn Fn(String) -> Error,
) -> Result<Vec<usize>> {
    let mut dims = dims.unwrap_or_else(|| (0..s).collect());
    dims.sort_unstable();
    if dims.windows(2).any(|w| w[0] == w[1]) {
        return Err(e("[merit] names a dimension twice".into()));
    }
    if let Some(&d) = dims.iter().find(|&&d| d >= s) {
        return Err(e(format!(
            "[merit]: dimension {d} does not exist (the spec has {s}, 0 to {})",
            s - 1
        )));
    }
    if dims.is_empty() {
        return Err(e("[merit] scores no dimension".into()));
    }
    Ok(dims)
}

/// The scored orders with their weights, sorted by order: the given ones
/// or the defaults (which stop at the `n` scored dimensions; one
/// dimension: its own 1-D t), one weight >= 0 per order, each order once
/// and in range.
fn orders_and_weights(
    orders: Option<Vec<usize>>,
    weights: Option<Vec<f64>>,
    default_orders: Vec<usize>,
    n: usize,
    e: &dyn Fn(String) -> Error,
) -> Result<Vec<(usize, f64)>> {
    let default_orders: Vec<usize> = match default_orders
        .into_iter()
        .filter(|&q| q <= n)
        .collect::<Vec<_>>()
    {
        v if v.is_empty() => vec![1],
        v => v,
    };
    let orders = orders.unwrap_or(default_orders);
    let weights = match weights {
        None => vec![1.0; orders.len()],
        Some(w) if w.len() == orders.len() => w,
        Some(w) => {
            return Err(e(format!(
                "[merit]: {} weights for {} orders: expected one weight per order",
                w.len(),
                orders.len()
            )));
        }
    };
    if let Some(w) = weights.iter().find(|w| !(w.is_finite() && **w >= 0.0)) {
        return Err(e(format!(
            "[merit]: weight {} must be a number >= 0",
            shown(*w)
        )));
    }
    let mut pairs: Vec<(usize, f64)> = orders.into_iter().zip(weights).collect();
    pairs.sort_by_key(|p| p.0);
    if pairs.windows(2).any(|w| w[0].0 == w[1].0) {
        return Err(e("[merit]: an order is listed twice".into()));
    }
    if let Some(&(q, _)) = pairs.iter().find(|p| p.0 == 0 || p.0 > n.max(1)) {
        return Err(e(format!(
            "[merit]: order {q} is out of range: expected 1 to the {n} scored dimensions"
        )));
    }
    if let Some(&(q, _)) = pairs.iter().find(|p| p.0 > crate::limits::MAX_MERIT_ORDER) {
        return Err(e(format!(
            "[merit]: order {q}: orders above {} are not scored (their cost explodes)",
            crate::limits::MAX_MERIT_ORDER
        )));
    }
    Ok(pairs)
}

/// `groups = [[...], ...]`: each four distinct scored dimensions, sorted;
/// the list sorted, each group once.
fn merit_groups(
    list: Vec<Vec<usize>>,
    dims: &[usize],
    e: &dyn Fn(String) -> Error,
) -> Result<Vec<Vec<usize>>> {
    let mut out = Vec::with_capacity(list.len());
    for mut g in list {
        g.sort_unstable();
        g.dedup();
        if g.len() != 4 {
            return Err(e(format!(
                "[merit]: a group has {} distinct dimensions: expected 4",
                g.len()
            )));
        }
        if let Some(d) = g.iter().find(|d| dims.binary_search(d).is_err()) {
            return Err(e(format!(
                "[merit]: a group names dimension {d}, which the merit does not score"
            )));
        }
        out.push(g);
    }
    out.sort_unstable();
    out.dedup();
    Ok(out)
}

/// The pairs of `n` dimensions more than `w - 1` apart: those a window
/// of `w` neighbours leaves out.
fn far_pairs(n: usize, w: usize) -> usize {
    (0..n).map(|i| n.saturating_sub(i + w)).sum()
}

/// The merit's size, before anything is built: projections per order
/// (within the window where there is one, the groups for order 4 where
/// they stand for it), and the far pairs; at most the limit.
fn check_merit_size(
    pairs: &[(usize, f64)],
    n: usize,
    groups: &[Vec<usize>],
    neighbours: Option<usize>,
    all_pairs_at: Option<usize>,
    e: &dyn Fn(String) -> Error,
) -> Result<()> {
    let window = |q: usize| -> f64 {
        if q == 4 && !groups.is_empty() {
            return groups.len() as f64;
        }
        match neighbours {
            None => crate::combin::binomial_f64(n, q),
            Some(w) => (0..n)
                .map(|i| crate::combin::binomial_f64((w - 1).min(n - 1 - i), q - 1))
                .sum(),
        }
    };
    let count: f64 = pairs.iter().map(|&(q, _)| window(q)).sum::<f64>()
        + all_pairs_at
            .zip(neighbours)
            .map_or(0.0, |(_, w)| far_pairs(n, w) as f64);
    if count > crate::limits::MAX_MERIT_PROJECTIONS {
        let orders: Vec<String> = pairs.iter().map(|p| p.0.to_string()).collect();
        return Err(e(format!(
            "[merit]: orders [{}] over {n} dimensions score {count:.3e} projections (about {:.1} GB); at most {:.0e} are scored: score fewer `dims`, lower `orders`, or set `neighbours`",
            orders.join(", "),
            count * 200.0 / 1e9,
            crate::limits::MAX_MERIT_PROJECTIONS
        )));
    }
    Ok(())
}

/// FNV-1a of a text, as 16 hex digits.
pub fn text_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

pub use crate::formats::looks_like_matbuilder;

/// Read a spec, TOML or MatBuilder profile (detected by content), and
/// validate it.
pub fn parse_spec(text: &str, source: &str) -> Result<Spec> {
    let head = text.trim_start();
    let kind = if head.starts_with('{') {
        Some("a JSON file (genmat's matrix format, for verify, points or export)")
    } else if head.starts_with("# dnet") {
        Some("a dnet matrix file (for verify, points or export)")
    } else if head.starts_with("//") && text.contains("Generator matrices written by genmat") {
        Some("a C or Rust source genmat wrote")
    } else {
        None
    };
    if let Some(kind) = kind {
        return Err(Error::input_at(
            Location::source(source),
            format!("this is {kind}, not a spec: expected a TOML spec or a MatBuilder profile"),
        ));
    }
    let parts = if looks_like_matbuilder(text) {
        matbuilder::parse(text, source)?
    } else {
        toml_spec::parse(text, source)?
    };
    Spec::new(parts)
}

pub(crate) use crate::error::line_col;

/// A number of the spec as an error message shows it: as written (`5`,
/// `0.5`, `inf`), or with an exponent where that would run past a dozen
/// characters (`1e308`, not 309 digits).
fn shown(x: f64) -> String {
    let plain = x.to_string();
    if plain.len() > 12 {
        format!("{x:e}")
    } else {
        plain
    }
}
