//! Sobol' direction numbers by search (docs/design.md §2, "Direction
//! numbers"): `construction = "sobol"`.
//!
//! Dimension j keeps Joe–Kuo's primitive polynomial for its position and
//! gets its initial direction numbers m_1..m_s (odd, m_c < 2^c) by search:
//! every choice when there are at most `candidates` of them, else
//! `candidates` random draws, each scored on the t-values of its pairs at
//! every prefix size k = 1..m — by default first the sum over k of the
//! worst pair's t, then the sum over k and pairs of t (lower is better);
//! [`Criterion::D`] puts Joe and Kuo's D^(q) first. [`Start`]
//! says whether Joe–Kuo's table is improved (never worse on any
//! dimension) or a table is built from nothing. The table extends to 64
//! columns like Joe–Kuo's, whatever m was scored.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::net::{DigitalNet, JoeKuoEntry, JoeKuoTable};
use crate::verify::pairs::PairProfiler;

/// What to search.
#[derive(Clone, Debug)]
pub struct DirectionOptions {
    /// Dimensions s, the identity (dimension 0) included; at most 21201
    /// (Joe–Kuo's polynomials).
    pub dims: usize,
    /// The prefix sizes scored, 1..=m (m <= 64).
    pub m: usize,
    /// Candidates per dimension (default 64).
    pub candidates: usize,
    /// Whether Joe–Kuo's own initial numbers are among the candidates
    /// (default true: no dimension scores worse than theirs would against
    /// the same earlier dimensions).
    pub joe_kuo_candidate: bool,
    /// Seed of the draws.
    pub seed: u64,
    /// Stop drawing at this instant: the dimensions not reached keep
    /// Joe–Kuo's numbers, and the result says so.
    pub deadline: Option<std::time::Instant>,
    /// Where the search starts.
    pub start: Start,
    /// Passes over the dimensions when improving Joe–Kuo's table.
    pub passes: usize,
    /// Keep Sobol's Property A for every d up to this many dimensions (0:
    /// not asked). Joe–Kuo's table has it up to 1111.
    pub property_a: usize,
    /// What a dimension's score against the earlier ones is.
    pub criterion: Criterion,
}

/// A dimension's score against the earlier dimensions, from `w_k`, the
/// worst t of its pairs with them at each prefix size k = 1..m.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Criterion {
    /// Σ_k w_k (then the sum of every pair's t).
    #[default]
    TSums,
    /// Joe and Kuo's D^(q) (S. Joe and F. Y. Kuo, "Constructing Sobol
    /// sequences with better two-dimensional projections", SIAM J. Sci.
    /// Comput. 30 (2008), 2635–2654; `new-joe-kuo-6.21201` was searched on
    /// D^(6)): max_k w_k^q / (k − w_k + 1), which lets t grow with k but
    /// punishes a large t at a small k most; then [`Criterion::TSums`]'s
    /// keys. q from 1 to [`Criterion::MAX_POWER`].
    D(u32),
}

impl Criterion {
    /// The largest q of D^(q): t^q (t <= 64) times a denominator (<= 65)
    /// stays exact in 64 bits.
    pub const MAX_POWER: u32 = 9;

    /// The power q of D^(q), 0 for [`Criterion::TSums`] (how a driver
    /// passes the criterion to a worker).
    pub fn power(self) -> u32 {
        match self {
            Criterion::TSums => 0,
            Criterion::D(q) => q,
        }
    }

    /// The criterion of [`Criterion::power`] q.
    ///
    /// # Errors
    /// q past [`Criterion::MAX_POWER`].
    pub fn of_power(q: u32) -> Result<Criterion> {
        match q {
            0 => Ok(Criterion::TSums),
            1..=Self::MAX_POWER => Ok(Criterion::D(q)),
            _ => Err(Error::invalid(format!(
                "criterion D^({q}): expected a power from 1 to {}",
                Self::MAX_POWER
            ))),
        }
    }

    /// D^(q)'s first key from the worst t at each prefix 1..=m: the rank
    /// of max_k w_k^q / (k − w_k + 1) among every value the fraction takes
    /// for 0 <= t <= k <= 64 (so equal values rank equal and the order is
    /// exact); 0 for [`Criterion::TSums`].
    fn d_key(self, worst: &[u8]) -> u64 {
        let Criterion::D(q) = self else {
            return 0;
        };
        let ranks = d_ranks(q);
        worst
            .iter()
            .enumerate()
            .map(|(k, &t)| u64::from(ranks.rank[(k + 1) * 65 + t as usize]))
            .max()
            .unwrap_or(0)
    }

    /// D^(q) itself for a first key [`DimScore::d`] (0 for
    /// [`Criterion::TSums`]).
    pub fn d_value(self, key: u64) -> f64 {
        let Criterion::D(q) = self else {
            return 0.0;
        };
        let (t, k) = d_ranks(q).cell[key as usize];
        let (num, den) = d_fraction(q, t, k);
        num as f64 / den as f64
    }
}

/// t^q / (k − t + 1) as (numerator, denominator).
fn d_fraction(q: u32, t: usize, k: usize) -> (u64, u64) {
    ((t as u64).pow(q), (k - t + 1) as u64)
}

/// Per q, the rank of each D^(q) fraction (`rank[k * 65 + t]`) and one
/// (t, k) per rank.
struct DRanks {
    rank: Vec<u32>,
    cell: Vec<(usize, usize)>,
}

fn d_ranks(q: u32) -> &'static DRanks {
    static TABLES: std::sync::OnceLock<Vec<DRanks>> = std::sync::OnceLock::new();
    let tables = TABLES.get_or_init(|| {
        (0..=Criterion::MAX_POWER)
            .map(|q| {
                let mut cells: Vec<(usize, usize)> = (1..=64usize)
                    .flat_map(|k| (0..=k).map(move |t| (t, k)))
                    .collect();
                let cmp = |a: &(usize, usize), b: &(usize, usize)| {
                    let (x, y) = (d_fraction(q, a.0, a.1), d_fraction(q, b.0, b.1));
                    (u128::from(x.0) * u128::from(y.1)).cmp(&(u128::from(y.0) * u128::from(x.1)))
                };
                cells.sort_by(cmp);
                let mut rank = vec![0u32; 65 * 65];
                let mut cell = Vec::new();
                for (i, c) in cells.iter().enumerate() {
                    if i == 0 || cmp(&cells[i - 1], c) != std::cmp::Ordering::Equal {
                        cell.push(*c);
                    }
                    rank[c.1 * 65 + c.0] = (cell.len() - 1) as u32;
                }
                DRanks { rank, cell }
            })
            .collect()
    });
    &tables[q as usize]
}

/// Where a direction-number search starts.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Start {
    /// Joe–Kuo's table, improved: a dimension's numbers are replaced only
    /// when the sum of every pair's t over the prefix sizes falls and no
    /// dimension's score (its worst pair per prefix, summed) rises above
    /// what Joe–Kuo's table gives it. Never worse than Joe–Kuo on any
    /// dimension, by construction. At most 4000 dimensions.
    #[default]
    JoeKuo,
    /// Nothing: component by component, each dimension the best candidate
    /// against the dimensions already chosen.
    Scratch,
}

/// Joe–Kuo's table has Property A for every dimension count up to this
/// (their notes to new-joe-kuo-6.21201; tested).
pub const JOE_KUO_PROPERTY_A: usize = 1111;

/// The most dimensions [`Start::JoeKuo`] improves (it keeps every pair's
/// t at every prefix: 4000 dimensions at m = 32 take 256 MB).
pub const MAX_IMPROVE_DIMS: usize = 4000;

impl Default for DirectionOptions {
    fn default() -> Self {
        DirectionOptions {
            dims: 2,
            m: 32,
            candidates: 64,
            joe_kuo_candidate: true,
            seed: 1,
            deadline: None,
            start: Start::JoeKuo,
            passes: 1,
            property_a: 0,
            criterion: Criterion::TSums,
        }
    }
}

/// The score of one dimension against the earlier ones, compared in the
/// order of its fields.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, serde::Serialize)]
pub struct DimScore {
    /// [`Criterion::D`]'s first key (its value: [`Criterion::d_value`]);
    /// 0 under [`Criterion::TSums`].
    pub d: u64,
    /// Σ_k max over earlier dimensions of the pair's t_k.
    pub max_sum: u64,
    /// Σ_k Σ over earlier dimensions of t_k.
    pub sum: u64,
}

impl DimScore {
    /// The score of a dimension whose worst pair t at each prefix is
    /// `worst` and whose pairs' t sum to `sum`.
    fn of(criterion: Criterion, worst: &[u8], sum: u64) -> DimScore {
        DimScore {
            d: criterion.d_key(worst),
            max_sum: worst.iter().map(|&t| u64::from(t)).sum(),
            sum,
        }
    }
}

/// What the search found.
#[derive(Clone, Debug)]
pub struct Directions {
    /// The direction numbers (dimension 1 first).
    pub table: JoeKuoTable,
    /// Per dimension 1..s, its score against the earlier ones; only the
    /// dimensions searched when a deadline cut the search from scratch,
    /// none when it cut the improving search before its pairs were known.
    pub scores: Vec<DimScore>,
    /// Candidates scored in all.
    pub candidates: u64,
    /// The dimensions searched before the deadline (the others keep
    /// Joe–Kuo's numbers).
    pub searched: usize,
}

/// Progress: dimensions done of all.
#[derive(Clone, Copy, Debug)]
pub struct DirectionProgress {
    /// Dimensions searched.
    pub done: usize,
    /// Dimensions to search.
    pub total: usize,
}

/// A dimension's first `m` rows (masks, bit c = column c) from its entry.
fn rows_of(entry: &JoeKuoEntry, m: usize) -> Vec<u64> {
    let t = JoeKuoTable::from_entries(vec![entry.clone()]);
    let cols = t.columns_msb(1, m).expect("m <= 64");
    (0..m)
        .map(|i| {
            cols.iter()
                .enumerate()
                .fold(0u64, |acc, (c, &v)| acc | ((v >> (63 - i)) & 1) << c)
        })
        .collect()
}

/// Whether `deadline` has passed.
fn past(deadline: Option<std::time::Instant>) -> bool {
    deadline.is_some_and(|d| std::time::Instant::now() >= d)
}

/// The score of `rows` against every dimension of `profiler`, or `None`
/// once its first two keys pass `bound` (it cannot win: both only grow
/// with more dimensions) or the deadline passes (looked at every 256
/// dimensions).
fn score(
    profiler: &PairProfiler,
    rows: &[u64],
    criterion: Criterion,
    bound: (u64, u64),
    deadline: Option<std::time::Instant>,
) -> Option<DimScore> {
    let m = profiler.m();
    let mut worst = [0u8; 64];
    let mut sum = 0u64;
    let mut out = [0u8; 64];
    for a in 0..profiler.n_dims() {
        if a % 256 == 255 && past(deadline) {
            return None;
        }
        profiler.strengths_rows(a, rows, &mut out);
        for k in 1..=m {
            let t = (k - out[k - 1] as usize) as u8;
            worst[k - 1] = worst[k - 1].max(t);
            sum += u64::from(t);
        }
        let so_far = DimScore::of(criterion, &worst[..m], sum);
        if (so_far.d, so_far.max_sum) > bound {
            return None;
        }
    }
    Some(DimScore::of(criterion, &worst[..m], sum))
}

/// The candidates of dimension `dim` (polynomial of degree `s`): every
/// choice when few enough, else random draws; Joe–Kuo's first when asked.
fn candidates_of(options: &DirectionOptions, dim: usize, jk: &JoeKuoEntry) -> Vec<Vec<u64>> {
    let s = jk.degree as usize;
    // Choices: m_c odd below 2^c, so 2^(c-1) of them.
    let bits: u32 = (1..=s as u32).map(|c| c - 1).sum();
    let mut out: Vec<Vec<u64>> = Vec::new();
    if options.joe_kuo_candidate {
        out.push(jk.initial.clone());
    }
    if bits < 63 && (1u64 << bits) <= options.candidates as u64 {
        for code in 0..1u64 << bits {
            let mut rest = code;
            let ms: Vec<u64> = (1..=s)
                .map(|c| {
                    let free = c - 1;
                    let v = rest & ((1u64 << free) - 1);
                    rest >>= free;
                    (v << 1) | 1
                })
                .collect();
            if !out.contains(&ms) {
                out.push(ms);
            }
        }
        return out;
    }
    let mut rng = ChaCha8Rng::seed_from_u64(crate::points::randomize::mix64(
        options.seed ^ (dim as u64).wrapping_mul(0x9e37_79b9_7f4a_7c15),
    ));
    while out.len() < options.candidates.max(1) {
        let ms: Vec<u64> = (1..=s)
            .map(|c| {
                let free = c - 1;
                let v = if free == 0 {
                    0
                } else {
                    rng.next_u64() & ((1u64 << free) - 1)
                };
                (v << 1) | 1
            })
            .collect();
        out.push(ms);
    }
    out
}

/// Search direction numbers as `options` asks; `progress` after each
/// dimension.
///
/// # Errors
/// When `dims` is 0 or past Joe–Kuo's 21201, m is not 1..=64, or there is
/// no candidate.
pub fn search(
    options: &DirectionOptions,
    progress: &(dyn Fn(DirectionProgress) + Sync),
) -> Result<Directions> {
    check_options(options)?;
    match options.start {
        Start::JoeKuo => improve(options, progress),
        Start::Scratch => scratch(options, progress),
    }
}

/// What [`search`] refuses.
fn check_options(options: &DirectionOptions) -> Result<()> {
    let jk = JoeKuoTable::embedded();
    if options.dims == 0 || options.dims > jk.n_dims() {
        return Err(Error::invalid(format!(
            "construction = \"sobol\": dims = {}: expected 1 to {} (Joe–Kuo's polynomials)",
            options.dims,
            jk.n_dims()
        )));
    }
    if !(1..=64).contains(&options.m) {
        return Err(Error::invalid(format!(
            "construction = \"sobol\": m = {}: expected 1 to 64",
            options.m
        )));
    }
    if options.candidates == 0 && !options.joe_kuo_candidate {
        return Err(Error::invalid(
            "construction = \"sobol\": no candidate (candidates = 0 without Joe–Kuo's own)",
        ));
    }
    Ok(())
}

/// [`Start::Scratch`]: component by component, each dimension the best
/// candidate against the dimensions already chosen.
fn scratch(
    options: &DirectionOptions,
    progress: &(dyn Fn(DirectionProgress) + Sync),
) -> Result<Directions> {
    let jk = JoeKuoTable::embedded();
    let m = options.m;
    // Dimension 0: the identity.
    let mut profiler = profiler_of(&[], m);
    let total = options.dims - 1;
    let mut property_a = PropertyA::new(options.property_a.min(options.dims));
    let mut entries: Vec<JoeKuoEntry> = Vec::with_capacity(total);
    let mut scores = Vec::with_capacity(total);
    let mut tried = 0u64;
    let mut searched = 0;
    for dim in 1..options.dims {
        let own = &jk.entries()[dim - 1];
        let Some((entry, score, n)) = best_of_dimension(options, &profiler, &property_a, dim, own)?
        else {
            unscored_rest(options, dim, &mut property_a, &mut entries);
            break;
        };
        searched += 1;
        tried += n;
        property_a.push(&entry);
        profiler.push(&rows_of(&entry, m));
        entries.push(entry);
        scores.push(score);
        progress(DirectionProgress { done: dim, total });
    }
    Ok(Directions {
        table: JoeKuoTable::from_entries(entries),
        scores,
        candidates: tried,
        searched,
    })
}

/// Out of time at dimension `from`: Joe–Kuo's numbers, unscored, for it
/// and every later dimension (where Property A is asked, the first draw
/// that keeps it).
fn unscored_rest(
    options: &DirectionOptions,
    from: usize,
    property_a: &mut PropertyA,
    entries: &mut Vec<JoeKuoEntry>,
) {
    for d in from..options.dims {
        let own = &JoeKuoTable::embedded().entries()[d - 1];
        let mut pick = own.clone();
        if property_a.reduce(&pick).is_none()
            && let Some(ms) = candidates_of(options, d, own)
                .into_iter()
                .find(|ms| property_a.reduce(&with_initial(own, ms)).is_some())
        {
            pick.initial = ms;
        }
        if property_a.reduce(&pick).is_some() {
            property_a.push(&pick);
        }
        entries.push(pick);
    }
}

/// Dimension `dim`'s best candidate against the dimensions of
/// `profiler`: the lowest (score, index) that keeps Property A where it
/// is asked, with more random draws until one does; with its score and
/// how many candidates were scored. `None` when the deadline passed
/// before the first was scored.
///
/// # Errors
/// When 64 rounds of draws find none that keeps Property A.
fn best_of_dimension(
    options: &DirectionOptions,
    profiler: &PairProfiler,
    property_a: &PropertyA,
    dim: usize,
    own: &JoeKuoEntry,
) -> Result<Option<(JoeKuoEntry, DimScore, u64)>> {
    let m = options.m;
    let entry_of = |ms: &Vec<u64>| with_initial(own, ms);
    let score_of = |ms: &Vec<u64>, bound, deadline| {
        score(
            profiler,
            &rows_of(&entry_of(ms), m),
            options.criterion,
            bound,
            deadline,
        )
    };
    let mut cands = candidates_of(options, dim, own);
    // The first candidate's full score bounds the rest's pruning; the
    // winner is the lowest (score, index) either way.
    if past(options.deadline) {
        return Ok(None);
    }
    let Some(first) = score_of(&cands[0], (u64::MAX, u64::MAX), options.deadline) else {
        return Ok(None);
    };
    let bound = (first.d, first.max_sum);
    let rest: Vec<Option<DimScore>> = crate::par::map_in_order((1..cands.len()).collect(), |i| {
        score_of(&cands[i], bound, options.deadline)
    });
    let mut tried = cands.len() as u64;
    // By score, then index; the first that keeps Property A where it is
    // asked. When none does, more random draws until one does.
    let mut ranked: Vec<(DimScore, usize)> = std::iter::once(Some(first))
        .chain(rest)
        .enumerate()
        .filter_map(|(i, s)| s.map(|s| (s, i)))
        .collect();
    ranked.sort();
    let mut best = ranked
        .iter()
        .copied()
        .find(|&(_, ci)| property_a.reduce(&entry_of(&cands[ci])).is_some());
    let mut round = 1u64;
    while best.is_none() {
        if round > 64 {
            return Err(Error::invalid(format!(
                "construction = \"sobol\": no initial numbers of dimension {dim} among {} draws keep Property A; lower property_a",
                cands.len()
            )));
        }
        let more = candidates_of(
            &DirectionOptions {
                seed: options.seed ^ round.wrapping_mul(0xa076_1d64_78bd_642f),
                joe_kuo_candidate: false,
                ..options.clone()
            },
            dim,
            own,
        );
        round += 1;
        let admitted: Vec<Vec<u64>> = more
            .into_iter()
            .filter(|ms| property_a.reduce(&entry_of(ms)).is_some())
            .collect();
        tried += admitted.len() as u64;
        for ms in admitted {
            let Some(sc) = score_of(&ms, (u64::MAX, u64::MAX), None) else {
                continue;
            };
            cands.push(ms);
            if best.is_none_or(|(b, _)| sc < b) {
                best = Some((sc, cands.len() - 1));
            }
        }
    }
    let (sc, ci) = best.expect("found");
    Ok(Some((entry_of(&cands[ci]), sc, tried)))
}

/// The leading binary digit of the direction numbers v_1..v_len of an
/// entry, as bits of words (bit c of word c / 64: v_{c+1}). The top digit
/// of v_c = m_c / 2^c is bit c - 1 of m_c for c <= s; past s the
/// recurrence's shift clears the top digit of its last term, so the top
/// digits follow the polynomial's linear recurrence alone.
fn leading_digits(entry: Option<&JoeKuoEntry>, len: usize) -> Vec<u64> {
    let mut bits = vec![false; len];
    match entry {
        // Dimension 0, the identity: v_1 = 1/2, v_c = 2^-c.
        None => {
            if len > 0 {
                bits[0] = true;
            }
        }
        Some(e) => {
            let s = e.degree as usize;
            for c in 0..len {
                bits[c] = if c < s {
                    e.initial[c] >> c & 1 == 1
                } else {
                    let mut x = bits[c - s];
                    for k in 1..s {
                        if (e.coefficients >> (s - 1 - k)) & 1 == 1 {
                            x ^= bits[c - k];
                        }
                    }
                    x
                };
            }
        }
    }
    let mut words = vec![0u64; len.div_ceil(64)];
    for (c, &b) in bits.iter().enumerate() {
        if b {
            words[c / 64] |= 1 << (c % 64);
        }
    }
    words
}

/// Whether the first `d` dimensions of `entries` (dimension 0 the
/// identity; entry i is dimension i + 1) have Sobol's Property A for
/// every dimension count up to `d`: the d x d matrix of the leading digits
/// of v_1..v_d of dimensions 0..d has every leading minor non-zero (Sobol'
/// 1976; Joe and Kuo, ACM TOMS 29 (2003) 49–57). Elimination without row
/// exchanges: a zero pivot is a zero minor.
pub fn has_property_a(entries: &[JoeKuoEntry], d: usize) -> bool {
    let d = d.min(entries.len() + 1);
    let mut rows: Vec<Vec<u64>> = (0..d)
        .map(|j| leading_digits(if j == 0 { None } else { Some(&entries[j - 1]) }, d))
        .collect();
    for c in 0..d {
        let (w, b) = (c / 64, 1u64 << (c % 64));
        if rows[c][w] & b == 0 {
            return false;
        }
        let (head, tail) = rows.split_at_mut(c + 1);
        let pivot = &head[c];
        for r in tail.iter_mut() {
            if r[w] & b != 0 {
                for (x, y) in r.iter_mut().zip(pivot) {
                    *x ^= y;
                }
            }
        }
    }
    true
}

/// Property A kept dimension by dimension: the leading-digit rows of the
/// dimensions so far, eliminated without row exchanges (row c has its
/// pivot at column c and nothing before it).
struct PropertyA {
    n: usize,
    rows: Vec<Vec<u64>>,
}

impl PropertyA {
    fn new(n: usize) -> Self {
        let mut a = PropertyA {
            n,
            rows: Vec::new(),
        };
        if n > 0 {
            a.rows.push(leading_digits(None, n));
        }
        a
    }

    /// The next dimension's row, eliminated, when the next leading minor
    /// stays non-zero (always `Some` past `n` dimensions: not asked).
    fn reduce(&self, entry: &JoeKuoEntry) -> Option<Vec<u64>> {
        let j = self.rows.len();
        if j >= self.n {
            return Some(Vec::new());
        }
        let mut r = leading_digits(Some(entry), self.n);
        for (c, u) in self.rows.iter().enumerate() {
            if r[c / 64] >> (c % 64) & 1 == 1 {
                for (x, y) in r.iter_mut().zip(u) {
                    *x ^= y;
                }
            }
        }
        (r[j / 64] >> (j % 64) & 1 == 1).then_some(r)
    }

    fn push(&mut self, entry: &JoeKuoEntry) {
        if self.rows.len() < self.n {
            let r = self.reduce(entry).expect("admitted");
            self.rows.push(r);
        }
    }
}

/// Per (dimension l, prefix k): how many earlier dimensions i give the
/// pair (i, l) each t, so the worst t without one of them is at hand.
struct Counts {
    m: usize,
    c: Vec<u32>,
}

impl Counts {
    const T: usize = 65;

    fn at(&self, l: usize, k: usize) -> &[u32] {
        let o = (l * self.m + k) * Self::T;
        &self.c[o..o + Self::T]
    }

    fn add(&mut self, l: usize, k: usize, t: u8, delta: i32) {
        let o = (l * self.m + k) * Self::T + t as usize;
        self.c[o] = self.c[o].wrapping_add_signed(delta);
    }

    /// The worst t of dimension l at prefix k + 1 over its earlier
    /// dimensions, one pair of t = `without` left out (when `drop`).
    fn worst(&self, l: usize, k: usize, without: Option<u8>) -> u8 {
        let c = self.at(l, k);
        let mut t = Self::T;
        while t > 0 {
            t -= 1;
            let n = c[t] - u32::from(without == Some(t as u8));
            if n > 0 {
                return t as u8;
            }
        }
        0
    }
}

/// The index of pair (i, j), i < j, in a triangle of pairs.
fn tri(i: usize, j: usize) -> usize {
    let (i, j) = if i < j { (i, j) } else { (j, i) };
    j * (j - 1) / 2 + i
}

/// [`Start::JoeKuo`]: Joe–Kuo's table improved dimension by dimension.
fn improve(
    options: &DirectionOptions,
    progress: &(dyn Fn(DirectionProgress) + Sync),
) -> Result<Directions> {
    let Some(mut state) = Improver::new(options)? else {
        // Out of time before every pair was known: Joe–Kuo's table.
        return Ok(Directions {
            table: JoeKuoTable::from_entries(
                JoeKuoTable::embedded().entries()[..options.dims - 1].to_vec(),
            ),
            scores: Vec::new(),
            candidates: 0,
            searched: 0,
        });
    };
    let n = state.n;
    let total = (n - 1) * options.passes.max(1);
    let mut done = 0;
    'passes: for _ in 0..options.passes.max(1) {
        for j in 1..n {
            if past(options.deadline) {
                break 'passes;
            }
            let cands = state.candidates(j);
            let judge = state.judge_of(j);
            let deltas = judge.judge_all(
                &state.profiler,
                &state.entries[j - 1],
                &cands,
                options.deadline,
            );
            state.choose(&judge, &cands, &deltas);
            done += 1;
            progress(DirectionProgress { done, total });
        }
    }
    Ok(state.finish())
}

/// The improving search ([`Start::JoeKuo`]) in steps that a driver can
/// spread over machines: [`Improver::candidates`] of a dimension, what
/// judging them needs of the state ([`Improver::judge_of`], a few bytes
/// per dimension), the candidates judged from the table's initial numbers
/// and that ([`judge_candidates`], the expensive part), then
/// [`Improver::choose_by_deltas`], which keeps the best exactly as
/// [`search`] does: the same steps in the same order give the same table.
pub struct Improver {
    options: DirectionOptions,
    n: usize,
    m: usize,
    entries: Vec<JoeKuoEntry>,
    profiler: PairProfiler,
    /// Every pair's t at every prefix ([`tri`] order, m per pair).
    t: Vec<u8>,
    counts: Counts,
    /// Joe–Kuo's score of each dimension: the bound no change may pass.
    bound: Vec<u64>,
    tried: u64,
    searched: usize,
}

/// The pair profiler of dimension 0 (the identity) and `entries`, on `m`
/// prefixes.
fn profiler_of(entries: &[JoeKuoEntry], m: usize) -> PairProfiler {
    let mut profiler = PairProfiler::empty(m);
    profiler.push(&(0..m).map(|i| 1u64 << i).collect::<Vec<_>>());
    for e in entries {
        profiler.push(&rows_of(e, m));
    }
    profiler
}

/// What the improving search needs to judge the candidates of one
/// dimension j, taken from its state ([`Improver::judge_of`]): a few bytes
/// per dimension, so a worker elsewhere judges them as [`search`] does.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Judge {
    /// The dimension.
    pub j: usize,
    /// The prefix sizes scored.
    pub m: usize,
    /// Pair (i, j)'s t at prefix k + 1 as it stands, `old[i * m + k]` (i =
    /// j: 0).
    pub old: Vec<u8>,
    /// For i > j: dimension i's worst t at prefix k + 1 over its earlier
    /// dimensions with pair (i, j) left out, `without[i * m + k]`.
    pub without: Vec<u8>,
    /// Each dimension's bound: Joe–Kuo's score, which no change may pass.
    pub bound: Vec<u64>,
    /// What a dimension's score is: its bound is the t sums or D^(q)'s key.
    pub criterion: Criterion,
}

impl Judge {
    /// A candidate for dimension j judged from its strengths (`fill(i,
    /// out)` writes pair (i, j)'s at every prefix): its change of the
    /// total, or `None` when it would lift a dimension's score above its
    /// bound (or the deadline passed); its t against every dimension into
    /// `new_t` when given.
    fn judge(
        &self,
        fill: &mut dyn FnMut(usize, &mut [u8]),
        deadline: Option<std::time::Instant>,
        mut new_t: Option<&mut [u8]>,
    ) -> Option<i64> {
        let (j, m) = (self.j, self.m);
        let n = self.bound.len();
        let mut out = [0u8; 64];
        let mut delta = 0i64;
        let mut worst_j = [0u8; 64];
        let mut worst_l = [0u8; 64];
        for i in (0..n).filter(|&i| i != j) {
            if i % 256 == 255 && past(deadline) {
                return None;
            }
            fill(i, &mut out[..m]);
            for k in 0..m {
                let tn = (k + 1 - out[k] as usize) as u8;
                if let Some(t) = new_t.as_deref_mut() {
                    t[i * m + k] = tn;
                }
                delta += i64::from(tn) - i64::from(self.old[i * m + k]);
                if i < j {
                    worst_j[k] = worst_j[k].max(tn);
                } else {
                    worst_l[k] = self.without[i * m + k].max(tn);
                }
            }
            if i > j && bound_key(self.criterion, &worst_l[..m]) > self.bound[i] {
                return None;
            }
            if i + 1 == j && bound_key(self.criterion, &worst_j[..m]) > self.bound[j] {
                return None;
            }
        }
        Some(delta)
    }

    /// Each of `candidates`, as the initial numbers of `own` (dimension j's
    /// entry), judged against the dimensions of `profiler`, in parallel on
    /// the rayon pool: what the one-process search and a worker
    /// ([`judge_candidates`]) both compute.
    fn judge_all(
        &self,
        profiler: &PairProfiler,
        own: &JoeKuoEntry,
        candidates: &[Vec<u64>],
        deadline: Option<std::time::Instant>,
    ) -> Vec<Option<i64>> {
        crate::par::map_in_order(candidates.iter().collect(), |ms| {
            let rows = rows_of(&with_initial(own, ms), self.m);
            self.judge(
                &mut |i, out| profiler.strengths_rows(i, &rows, out),
                deadline,
                None,
            )
        })
    }
}

/// What the improving search holds a dimension to, from its worst t at
/// each prefix: the sum of those under [`Criterion::TSums`], D^(q)'s key
/// under [`Criterion::D`].
fn bound_key(criterion: Criterion, worst: &[u8]) -> u64 {
    match criterion {
        Criterion::TSums => worst.iter().map(|&t| u64::from(t)).sum(),
        Criterion::D(_) => criterion.d_key(worst),
    }
}

/// `own` (a dimension's polynomial) with `initial` as its initial numbers.
fn with_initial(own: &JoeKuoEntry, initial: &[u64]) -> JoeKuoEntry {
    JoeKuoEntry {
        initial: initial.to_vec(),
        ..own.clone()
    }
}

/// What a worker computes for the improving search: `judge`'s dimension of
/// `table` (dimension 0 the identity, `table`'s entry d − 1 dimension d)
/// with each of `candidates` as its initial numbers, judged — its change
/// of the total t, or `None` where it would pass a bound — in parallel on
/// the rayon pool. [`Improver::choose_by_deltas`] takes the result.
///
/// # Errors
/// When the judge does not fit the table (dimension 0 or past it, m not
/// 1..=64, lengths not s·m and s), or a candidate does not fit the
/// dimension's polynomial (deg odd numbers, m_c < 2^c).
pub fn judge_candidates(
    table: &JoeKuoTable,
    judge: &Judge,
    candidates: &[Vec<u64>],
) -> Result<Vec<Option<i64>>> {
    let n = table.n_dims();
    let (j, m) = (judge.j, judge.m);
    if j == 0
        || j >= n
        || !(1..=64).contains(&m)
        || judge.old.len() != n * m
        || judge.without.len() != n * m
        || judge.bound.len() != n
    {
        return Err(Error::invalid(format!(
            "judge_candidates: a judge of dimension {j} (m = {m}, {} + {} bytes, {} bounds) for a table of {n} dimensions",
            judge.old.len(),
            judge.without.len(),
            judge.bound.len()
        )));
    }
    let own = &table.entries()[j - 1];
    if let Some(bad) = candidates.iter().find(|ms| !own.initial_fits(ms)) {
        return Err(Error::invalid(format!(
            "judge_candidates: initial numbers {bad:?} for dimension {j} (degree {}): expected {} odd numbers, m_c < 2^c",
            own.degree, own.degree
        )));
    }
    let profiler = profiler_of(table.entries(), m);
    Ok(judge.judge_all(&profiler, own, candidates, None))
}

/// Joe–Kuo's polynomials for dimensions 1..=`initials.len()` with these
/// initial numbers: the table an [`Improver`] holds, as a worker rebuilds
/// it from the numbers alone.
///
/// # Errors
/// Past Joe–Kuo's 21201 dimensions, or numbers that do not fit a
/// polynomial (one per degree, odd, m_c < 2^c).
pub fn table_with_initials(initials: &[Vec<u64>]) -> Result<JoeKuoTable> {
    let jk = JoeKuoTable::embedded();
    if initials.len() >= jk.n_dims() {
        return Err(Error::invalid(format!(
            "{} dimensions of initial numbers: Joe–Kuo's polynomials give {}",
            initials.len() + 1,
            jk.n_dims()
        )));
    }
    let entries = initials
        .iter()
        .zip(jk.entries())
        .enumerate()
        .map(|(d, (ms, own))| {
            if !own.initial_fits(ms) {
                return Err(Error::invalid(format!(
                    "dimension {}: initial numbers {ms:?} for a polynomial of degree {}: expected {} odd numbers, m_c < 2^c",
                    d + 1,
                    own.degree,
                    own.degree
                )));
            }
            Ok(with_initial(own, ms))
        })
        .collect::<Result<Vec<_>>>()?;
    Ok(JoeKuoTable::from_entries(entries))
}

impl Improver {
    /// The state of Joe–Kuo's table on `options`' dimensions and m: every
    /// pair's t at every prefix. `None` when `options`' deadline passed
    /// first.
    ///
    /// # Errors
    /// Past [`MAX_IMPROVE_DIMS`], or a Property A past Joe–Kuo's own.
    pub fn new(options: &DirectionOptions) -> Result<Option<Improver>> {
        let n = options.dims;
        if n > MAX_IMPROVE_DIMS {
            return Err(Error::invalid(format!(
                "construction = \"sobol\": improving Joe–Kuo's table keeps every pair's t-values, so at most {MAX_IMPROVE_DIMS} dimensions (dims = {n}); start = \"scratch\" has no bound"
            )));
        }
        if options.property_a > JOE_KUO_PROPERTY_A {
            return Err(Error::invalid(format!(
                "construction = \"sobol\": property_a = {}: Joe–Kuo's table, where start = \"joe-kuo\" starts, has Property A up to {JOE_KUO_PROPERTY_A} dimensions only",
                options.property_a
            )));
        }
        let m = options.m;
        let entries: Vec<JoeKuoEntry> = JoeKuoTable::embedded().entries()[..n - 1].to_vec();
        let profiler = profiler_of(&entries, m);
        // Every pair's t at every prefix, 64 dimensions at a time between
        // looks at the deadline.
        let mut t: Vec<u8> = Vec::with_capacity(n * n.saturating_sub(1) / 2 * m);
        for chunk in (0..n).collect::<Vec<_>>().chunks(64) {
            if past(options.deadline) {
                return Ok(None);
            }
            let per_j: Vec<Vec<u8>> = crate::par::map_in_order(chunk.to_vec(), |j| {
                let mut v = vec![0u8; j * m];
                let mut out = [0u8; 64];
                for i in 0..j {
                    profiler.strengths(i, j, &mut out);
                    for k in 1..=m {
                        v[i * m + k - 1] = (k - out[k - 1] as usize) as u8;
                    }
                }
                v
            });
            t.extend(per_j.into_iter().flatten());
        }
        let mut counts = Counts {
            m,
            c: vec![0u32; n * m * Counts::T],
        };
        for j in 1..n {
            for i in 0..j {
                for k in 0..m {
                    counts.add(j, k, t[tri(i, j) * m + k], 1);
                }
            }
        }
        let bound: Vec<u64> = (0..n)
            .map(|l| bound_key(options.criterion, &Self::worst_of(&counts, m, l)))
            .collect();
        Ok(Some(Improver {
            options: options.clone(),
            n,
            m,
            entries,
            profiler,
            t,
            counts,
            bound,
            tried: 0,
            searched: 0,
        }))
    }

    /// Dimension l's worst pair t at each prefix.
    fn worst_of(counts: &Counts, m: usize, l: usize) -> Vec<u8> {
        (0..m).map(|k| counts.worst(l, k, None)).collect()
    }

    /// Dimensions s (the identity included).
    pub fn n_dims(&self) -> usize {
        self.n
    }

    /// The prefix sizes scored, 1..=m.
    pub fn m(&self) -> usize {
        self.m
    }

    /// Passes over the dimensions the options ask for (at least 1).
    pub fn passes(&self) -> usize {
        self.options.passes.max(1)
    }

    /// The initial numbers of dimensions 1..s as they stand.
    pub fn initials(&self) -> Vec<Vec<u64>> {
        self.entries.iter().map(|e| e.initial.clone()).collect()
    }

    /// Whether j is a dimension the search changes (1 to s − 1).
    ///
    /// # Errors
    /// When it is not.
    pub fn check_dimension(&self, j: usize) -> Result<()> {
        if j == 0 || j >= self.n {
            return Err(Error::invalid(format!(
                "dimension {j}: expected 1 to {}",
                self.n - 1
            )));
        }
        Ok(())
    }

    /// The candidates of dimension j (1 ≤ j < s): the options' draws
    /// without its present numbers.
    pub fn candidates(&self, j: usize) -> Vec<Vec<u64>> {
        let own = &self.entries[j - 1];
        let mut cands = candidates_of(
            &DirectionOptions {
                joe_kuo_candidate: false,
                ..self.options.clone()
            },
            j,
            own,
        );
        cands.retain(|c| *c != own.initial);
        cands
    }

    /// What judging dimension j's candidates needs of the state.
    pub fn judge_of(&self, j: usize) -> Judge {
        let (n, m) = (self.n, self.m);
        let mut old = vec![0u8; n * m];
        let mut without = vec![0u8; n * m];
        for i in (0..n).filter(|&i| i != j) {
            for k in 0..m {
                let t = self.t[tri(i, j) * m + k];
                old[i * m + k] = t;
                if i > j {
                    without[i * m + k] = self.counts.worst(i, k, Some(t));
                }
            }
        }
        Judge {
            j,
            m,
            old,
            without,
            bound: self.bound.clone(),
            criterion: self.options.criterion,
        }
    }

    /// Keep for the judge's dimension j (`judge` what [`Improver::judge_of`]
    /// gives now) the judged candidate with the largest fall of the total
    /// (ties to the earlier; with Property A asked over j, the first that
    /// keeps it), if any falls; its index.
    fn choose(
        &mut self,
        judge: &Judge,
        cands: &[Vec<u64>],
        deltas: &[Option<i64>],
    ) -> Option<usize> {
        let (n, m, j) = (self.n, self.m, judge.j);
        self.searched += 1;
        self.tried += cands.len() as u64;
        let mut ranked: Vec<(i64, usize)> = deltas
            .iter()
            .enumerate()
            .filter_map(|(ci, d)| d.map(|x| (x, ci)))
            .filter(|&(delta, _)| delta < 0)
            .collect();
        ranked.sort();
        let a_dims = self.options.property_a.min(n);
        let (_, ci) = ranked.into_iter().find(|&(_, ci)| {
            j >= a_dims || {
                let mut e = self.entries.clone();
                e[j - 1].initial = cands[ci].clone();
                has_property_a(&e[..a_dims - 1], a_dims)
            }
        })?;
        // The winner's t against every dimension, computed again (one
        // candidate of many).
        let entry = with_initial(&self.entries[j - 1], &cands[ci]);
        let rows = rows_of(&entry, m);
        let mut new_t = vec![0u8; n * m];
        let judged = judge.judge(
            &mut |i, out| self.profiler.strengths_rows(i, &rows, out),
            None,
            Some(&mut new_t),
        );
        debug_assert_eq!(judged, deltas[ci]);
        for i in (0..n).filter(|&i| i != j) {
            let l = i.max(j);
            for k in 0..m {
                let slot = tri(i, j) * m + k;
                self.counts.add(l, k, self.t[slot], -1);
                self.counts.add(l, k, new_t[i * m + k], 1);
                self.t[slot] = new_t[i * m + k];
            }
        }
        self.entries[j - 1] = entry;
        self.profiler.replace(j, &rows);
        Some(ci)
    }

    /// [`Improver::candidates`] of dimension j, judged by
    /// [`judge_candidates`] (in the same order, from the judge
    /// [`Improver::judge_of`] gave), and the best kept as [`search`] keeps
    /// it; the index kept among the candidates.
    ///
    /// # Errors
    /// When j is 0 or past the table, or the deltas are not one per
    /// candidate.
    pub fn choose_by_deltas(&mut self, j: usize, deltas: &[Option<i64>]) -> Result<Option<usize>> {
        self.check_dimension(j)?;
        let cands = self.candidates(j);
        if cands.len() != deltas.len() {
            return Err(Error::invalid(format!(
                "choose_by_deltas: {} judgements for {} candidates of dimension {j}",
                deltas.len(),
                cands.len()
            )));
        }
        Ok(self.choose(&self.judge_of(j), &cands, deltas))
    }

    /// The table and each dimension's score.
    pub fn finish(self) -> Directions {
        let (m, t, counts) = (self.m, &self.t, &self.counts);
        let criterion = self.options.criterion;
        let scores = (1..self.n)
            .map(|l| {
                let sum = (0..l)
                    .map(|i| (0..m).map(|k| u64::from(t[tri(i, l) * m + k])).sum::<u64>())
                    .sum();
                DimScore::of(criterion, &Self::worst_of(counts, m, l), sum)
            })
            .collect();
        Directions {
            table: JoeKuoTable::from_entries(self.entries),
            scores,
            candidates: self.tried,
            searched: self.searched,
        }
    }
}

/// The search a spec with `construction = "sobol"` asks for (its `[sobol]`
/// table, its dimensions, m and seed; no deadline), or `None` for any
/// other construction.
pub fn options_of(spec: &crate::spec::Spec) -> Option<DirectionOptions> {
    let crate::spec::Construction::Sobol {
        candidates,
        joe_kuo,
        improve,
        passes,
        property_a,
        criterion,
    } = spec.construction()
    else {
        return None;
    };
    Some(DirectionOptions {
        dims: spec.n_dims(),
        m: spec.m(),
        candidates,
        joe_kuo_candidate: joe_kuo,
        seed: spec.seed(),
        deadline: None,
        start: if improve {
            Start::JoeKuo
        } else {
            Start::Scratch
        },
        passes,
        property_a,
        // The parser admits 0 to 9 only.
        criterion: Criterion::of_power(criterion).unwrap_or_default(),
    })
}

/// Checks what a direction-number search of `spec` can build.
///
/// # Errors
/// m or rows past 64.
pub fn check_fits(spec: &crate::spec::Spec) -> Result<()> {
    let m = spec.m();
    if m > 64 || spec.n_rows() > 64 {
        return Err(Error::invalid(format!(
            "{}: construction = \"sobol\" builds at most 64 columns and rows (m = {m}, rows = {})",
            spec.source(),
            spec.n_rows()
        )));
    }
    Ok(())
}

/// `genmat solve` of a spec with `construction = "sobol"`: the search on
/// the spec's dimensions and m (seed, time limit or cap from `options`),
/// the net on the spec's rows, its report from the independent checker.
pub(crate) fn solve_spec(
    spec: &crate::spec::Spec,
    options: &super::SolveOptions,
    how: &DirectionOptions,
    progress: &(dyn Fn(&super::SolveProgress) + Sync),
) -> Result<super::Solution> {
    let start = std::time::Instant::now();
    check_fits(spec)?;
    let m = spec.m();
    let limit = options.time_limit.or(options.cap);
    let dopts = DirectionOptions {
        seed: options.seed.unwrap_or(spec.seed()),
        deadline: limit.map(|t| start + t),
        ..how.clone()
    };
    let found = search(&dopts, &|p| {
        progress(&super::SolveProgress {
            phase: super::Phase::Construct,
            block: p.done.saturating_sub(1),
            n_blocks: p.total,
            pass: 0,
            column: 0,
            n_cols: m,
            restarts: 0,
            candidates: 0,
            merit: None,
            passes_planned: Some(0),
        })
    })?;
    solution_of(spec, found, start)
}

/// The solution `solve` gives for `spec` when the search found `found`
/// (begun at `start`): the net on the spec's rows, checked by the
/// independent checker.
///
/// # Errors
/// The net's construction or check.
pub fn solution_of(
    spec: &crate::spec::Spec,
    found: Directions,
    start: std::time::Instant,
) -> Result<super::Solution> {
    let m = spec.m();
    let all: Vec<usize> = (0..spec.n_dims()).collect();
    let net = DigitalNet::sobol(&found.table, &all, m, spec.n_rows())?;
    let report = crate::verify::spec_check::check_spec(&net, spec, None)?;
    let stats = super::SolveStats {
        seconds: start.elapsed().as_secs_f64(),
        blocks: spec.n_dims(),
        candidates: found.candidates,
        ..Default::default()
    };
    let cut = (found.searched + 1 < spec.n_dims()).then_some(super::Cut {
        passes_done: 0,
        passes_planned: Some(1),
        candidates: found.candidates,
    });
    Ok(super::Solution {
        net,
        report,
        stats,
        cut,
        warnings: Vec::new(),
        directions: Some(found.table),
    })
}

/// The score of every dimension of a table against its earlier ones, as
/// [`search`] scores a candidate (the first `dims` dimensions, prefixes
/// 1..=m): Joe–Kuo's own table measured on the search's criterion.
///
/// # Errors
/// When the table has fewer dimensions or m is not 1..=64.
pub fn table_scores(
    table: &JoeKuoTable,
    dims: usize,
    m: usize,
    criterion: Criterion,
) -> Result<Vec<DimScore>> {
    if dims > table.n_dims() || !(1..=64).contains(&m) {
        return Err(Error::invalid(format!(
            "{dims} dimensions at m = {m}: the table has {} (m 1 to 64)",
            table.n_dims()
        )));
    }
    let all: Vec<usize> = (0..dims).collect();
    let net = DigitalNet::sobol(table, &all, m, m)?;
    let p = PairProfiler::new(&net, m).expect("base 2, m <= 64");
    Ok(crate::par::map_in_order((1..dims).collect(), |j| {
        let m = p.m();
        let mut worst = [0u8; 64];
        let mut sum = 0u64;
        let mut out = [0u8; 64];
        for a in 0..j {
            p.strengths(a, j, &mut out);
            for k in 1..=m {
                let t = (k - out[k - 1] as usize) as u8;
                worst[k - 1] = worst[k - 1].max(t);
                sum += u64::from(t);
            }
        }
        DimScore::of(criterion, &worst[..m], sum)
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::RngExt;

    #[test]
    fn the_search_is_never_worse_than_joe_kuo_s_own_numbers_on_its_earlier_dimensions() {
        let options = DirectionOptions {
            dims: 40,
            m: 12,
            candidates: 16,
            start: Start::Scratch,
            ..Default::default()
        };
        let found = search(&options, &|_| {}).unwrap();
        assert_eq!(found.table.n_dims(), 40);
        // Each dimension's score, recomputed from the table by the other
        // path (the whole net's pairs), is what the search recorded.
        assert_eq!(
            table_scores(&found.table, 40, 12, Criterion::TSums).unwrap(),
            found.scores
        );
        // Against the same earlier dimensions, Joe–Kuo's own numbers for
        // dimension j score no better than the choice.
        for j in 1..40 {
            let mut entries = found.table.entries()[..j].to_vec();
            entries[j - 1] = JoeKuoTable::embedded().entries()[j - 1].clone();
            let theirs = table_scores(
                &JoeKuoTable::from_entries(entries),
                j + 1,
                12,
                Criterion::TSums,
            )
            .unwrap();
            assert!(found.scores[j - 1] <= theirs[j - 1], "dimension {j}");
        }
        // The same seed, the same table.
        let again = search(&options, &|_| {}).unwrap();
        assert_eq!(again.table, found.table);
    }

    /// Joe and Kuo's D^(q) of dimension j of `table` against dimensions
    /// 0..j at prefixes 1..=m, from t-values by the verifier (each pair's
    /// net of k columns, `crate::verify::t_value`), not the pair profiler
    /// the search uses.
    fn d_by_verifier(q: i32, table: &JoeKuoTable, j: usize, m: usize) -> f64 {
        (1..=m)
            .map(|k| {
                let w = (0..j)
                    .map(|i| {
                        let net = DigitalNet::sobol(table, &[i, j], k, k).unwrap();
                        crate::verify::t_value(&net, &[0, 1]).unwrap()
                    })
                    .max()
                    .unwrap_or(0);
                (w as f64).powi(q) / ((k - w + 1) as f64)
            })
            .fold(0.0, f64::max)
    }

    /// Every initial-number choice of a polynomial of degree `s`.
    fn every_choice(s: usize) -> Vec<Vec<u64>> {
        let bits: usize = (1..=s).map(|c| c - 1).sum();
        (0..1u64 << bits)
            .map(|code| {
                let mut rest = code;
                (1..=s)
                    .map(|c| {
                        let v = rest & ((1u64 << (c - 1)) - 1);
                        rest >>= c - 1;
                        (v << 1) | 1
                    })
                    .collect()
            })
            .collect()
    }

    /// D^(q)'s keys order the worst-t profiles as the fraction does, and
    /// give its value back; q outside 1..=9 is refused.
    #[test]
    fn the_d_keys_order_profiles_as_joe_and_kuo_s_fraction() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for q in [1u32, 5, 6, 7, 9] {
            let c = Criterion::D(q);
            let value = |w: &[u8]| {
                w.iter()
                    .enumerate()
                    .map(|(k, &t)| (t as f64).powi(q as i32) / ((k + 1 - t as usize + 1) as f64))
                    .fold(0.0, f64::max)
            };
            for _ in 0..2000 {
                let m = 1 + rng.random_range(0..64usize);
                let profile = |rng: &mut ChaCha8Rng| -> Vec<u8> {
                    (1..=m)
                        .map(|k| rng.random_range(0..=k.min(12)) as u8)
                        .collect()
                };
                let (a, b) = (profile(&mut rng), profile(&mut rng));
                let (ka, kb) = (c.d_key(&a), c.d_key(&b));
                assert_eq!(c.d_value(ka), value(&a), "q = {q}, {a:?}");
                assert_eq!(ka.cmp(&kb), value(&a).total_cmp(&value(&b)), "q = {q}");
            }
        }
        assert_eq!(Criterion::TSums.d_key(&[3, 4]), 0);
        assert!(Criterion::of_power(10).is_err());
        assert_eq!(Criterion::of_power(6).unwrap(), Criterion::D(6));
        assert_eq!(Criterion::of_power(0).unwrap(), Criterion::TSums);
    }

    /// From scratch on D^(6): where a dimension's choices are few enough to
    /// be tried in full, the one kept has the least D^(6) of them all, each
    /// measured by the verifier; its recorded score is the verifier's
    /// D^(6). The t-sum search keeps a different table, whose D^(6) is
    /// higher in some dimension: the criterion is what chose.
    #[test]
    fn the_d6_search_keeps_the_least_d6_by_the_verifier() {
        let (dims, m) = (7, 10);
        let options = |criterion| DirectionOptions {
            dims,
            m,
            candidates: 64,
            start: Start::Scratch,
            criterion,
            ..Default::default()
        };
        let d6 = Criterion::D(6);
        let found = search(&options(d6), &|_| {}).unwrap();
        let sums = search(&options(Criterion::TSums), &|_| {}).unwrap();
        let mut higher = 0;
        for j in 1..dims {
            let ours = d_by_verifier(6, &found.table, j, m);
            assert_eq!(d6.d_value(found.scores[j - 1].d), ours, "dimension {j}");
            let own = &found.table.entries()[j - 1];
            let choices = every_choice(own.degree as usize);
            if choices.len() <= 64 {
                let least = choices
                    .iter()
                    .map(|ms| {
                        let mut e = found.table.entries()[..j].to_vec();
                        e[j - 1] = with_initial(own, ms);
                        d_by_verifier(6, &JoeKuoTable::from_entries(e), j, m)
                    })
                    .fold(f64::INFINITY, f64::min);
                assert_eq!(ours, least, "dimension {j}");
            }
            if d_by_verifier(6, &sums.table, j, m) > ours {
                higher += 1;
            }
        }
        assert!(higher > 0, "the t-sum search's table has the same D^(6)");
    }

    /// Improving Joe–Kuo's table on D^(6): no dimension's D^(6) above
    /// Joe–Kuo's, the sum of every pair's t lower — D^(6) by the verifier.
    #[test]
    fn the_table_improved_on_d6_is_never_worse_than_joe_kuo_on_d6() {
        let (dims, m) = (30, 12);
        let options = DirectionOptions {
            dims,
            m,
            candidates: 128,
            start: Start::JoeKuo,
            criterion: Criterion::D(6),
            ..Default::default()
        };
        let found = search(&options, &|_| {}).unwrap();
        assert_ne!(&found.table, JoeKuoTable::embedded());
        for j in 1..dims {
            let ours = d_by_verifier(6, &found.table, j, m);
            let theirs = d_by_verifier(6, JoeKuoTable::embedded(), j, m);
            assert!(ours <= theirs, "dimension {j}: {ours} > {theirs}");
        }
        let total = |t: &JoeKuoTable| -> u64 {
            table_scores(t, dims, m, Criterion::TSums)
                .unwrap()
                .iter()
                .map(|x| x.sum)
                .sum()
        };
        assert!(total(&found.table) < total(JoeKuoTable::embedded()));
    }

    /// Joe–Kuo's table has Property A up to dimension 1111, as they state
    /// (ACM TOMS 29 (2003) and new-joe-kuo-6's notes); a table whose
    /// second and third dimensions share their leading digits has not.
    #[test]
    fn joe_kuo_s_table_has_property_a_up_to_1111_dimensions() {
        let jk = JoeKuoTable::embedded().entries();
        assert!(has_property_a(jk, JOE_KUO_PROPERTY_A));
        let mut bad = jk[..9].to_vec();
        bad[1] = bad[0].clone();
        assert!(!has_property_a(&bad, 10));
        assert!(has_property_a(&bad, 2));
    }

    /// Asked, Property A holds; unasked, the search from scratch loses it
    /// at 5 dimensions, and past 26 greedy choices leave no initial
    /// numbers that keep it (the error says so).
    #[test]
    fn property_a_is_kept_where_asked() {
        let options = |start, property_a| DirectionOptions {
            dims: 40,
            m: 12,
            candidates: 64,
            start,
            property_a,
            ..Default::default()
        };
        let free = search(&options(Start::Scratch, 0), &|_| {}).unwrap();
        assert!(!has_property_a(free.table.entries(), 5));
        let kept = search(&options(Start::Scratch, 20), &|_| {}).unwrap();
        assert!(has_property_a(kept.table.entries(), 20));
        let e = search(&options(Start::Scratch, 40), &|_| {}).unwrap_err();
        assert!(e.to_string().contains("keep Property A"), "{e}");
        let improved = search(&options(Start::JoeKuo, 40), &|_| {}).unwrap();
        assert!(has_property_a(improved.table.entries(), 40));
        assert!(search(&options(Start::JoeKuo, 1112), &|_| {}).is_err());
    }

    /// Improving Joe–Kuo's table: every dimension's score at most
    /// Joe–Kuo's, the sum of every pair's t lower — both recomputed from
    /// the tables by the verifier's path, not taken from the search.
    #[test]
    fn the_improved_table_is_never_worse_than_joe_kuo_and_better_in_sum() {
        let options = DirectionOptions {
            dims: 60,
            m: 14,
            candidates: 256,
            start: Start::JoeKuo,
            ..Default::default()
        };
        let found = search(&options, &|_| {}).unwrap();
        let ours = table_scores(&found.table, 60, 14, Criterion::TSums).unwrap();
        assert_eq!(ours, found.scores);
        let theirs = table_scores(JoeKuoTable::embedded(), 60, 14, Criterion::TSums).unwrap();
        for (j, (a, b)) in ours.iter().zip(&theirs).enumerate() {
            assert!(a.max_sum <= b.max_sum, "dimension {}: {a:?} > {b:?}", j + 1);
        }
        let total = |s: &[DimScore]| s.iter().map(|x| x.sum).sum::<u64>();
        assert!(
            total(&ours) < total(&theirs),
            "{} vs {}",
            total(&ours),
            total(&theirs)
        );
        assert_ne!(&found.table, JoeKuoTable::embedded());
    }
}
