//! The solver (docs/design.md §2 and §9): meet every hard condition exactly,
//! then make every projection the merit scores as good as the search can.
//!
//! A solve is a plan of passes:
//! 1. **Bounds**: theorems that rule a spec out before any search, and
//!    hard conditions on given (fixed) dimensions alone, checked as they
//!    are.
//! 2. **Blocks**: dimensions linked by hard conditions form a block (soft
//!    conditions link nothing: they are merit terms). A hard condition that
//!    holds only at the final size may be reduced to a progressive one plus
//!    a reversed identity (Hammersley's construction), but only where
//!    nothing scores that dimension's prefixes — or where the condition
//!    cannot hold progressively, with a warning.
//! 3. **Internal solutions**: each block's hard conditions are solved
//!    column by column (`search`: one affine system per column in base 2,
//!    propagation in base b), one dimension fixed to the identity
//!    (right-multiplying every matrix of a block by one invertible
//!    upper-triangular matrix changes none of its conditions), candidates
//!    ordered by the merit of the block's own projections at each prefix.
//! 4. **Orientations**: a block's solution times a unit upper-triangular T
//!    keeps its own conditions and changes every projection it shares with
//!    other blocks. Component by component, each block takes the (internal
//!    solution, T) that gives the best merit with the blocks placed before
//!    it; T is drawn from Sobol' direction numbers (base 2: a primitive
//!    polynomial and random initial numbers, the space Joe and Kuo and
//!    LatNet Builder search) or at random. With no given dimension, the
//!    first block keeps T = identity: one common right factor of the whole
//!    net changes nothing at all.
//! 5. **Improvement**: further passes redraw each block (new T, small
//!    changes of the current T, new internal solutions) against all the
//!    others and keep what improves the merit — a fixed number of passes,
//!    or until the time limit (the anytime mode).
//! 6. **Polish**: each orientable block's last three columns are chosen
//!    again with every other column of the net fixed (column c plus any
//!    combination of the columns before it keeps every rank condition
//!    within the block). Base 2: a beam of four partial tails, each
//!    candidate column — every combination, or 2^15 of them — screened at
//!    its own prefix by null-vector forms evaluated 64 candidates at a
//!    time; other bases: a few drawn columns within a work budget. Judged
//!    first by how far each (order, prefix) cell is above 1.1x Joe–Kuo
//!    Sobol's sum or its max + 1 (issue 8's rule), then by the excess
//!    over Sobol', then by the merit; a block's new tail is kept only when
//!    the exact merit of the whole net says it is better. The prefixes
//!    below the tail are untouched.
//! 7. **Sobol' floor** (base 2): a block whose own Joe–Kuo matrices (spec
//!    dimension d = Sobol' dimension d) meet its hard conditions has them
//!    as a candidate, and a lone dimension starts from its own; where
//!    Joe–Kuo Sobol' meets every hard condition, the result is nowhere
//!    worse than Sobol' in a scored cell: Sobol' polished is returned
//!    unless the search's net is nowhere worse and better on the merit
//!    (`baseline = "none"`: on the merit alone).
//!
//! Every candidate is scored by the exact t-values of the projections it
//! touches (`score`); every step is reproducible from the seed alone
//! (candidate i of block j in pass p draws from a stream of (seed, p, j,
//! i); parallel evaluation keeps the lowest index among equals), except
//! where a time limit cuts the passes. The result is checked by
//! [`crate::verify::spec_check::check_spec`], which shares no code with the
//! search, before it is returned.

mod budget;
mod conflict;
mod construct;
pub mod directions;
mod explain;
mod explore;
mod finish;
mod lines;
mod orient;
mod orientation;
mod plan;
mod polish;
mod score;
mod search;
#[cfg(test)]
mod tests;

pub use explain::{
    Ask, ERROR_NOISE, ErrorRatio, Explanation, Outcome, VariantMerit, explain, explain_with_study,
    fit_study,
};
pub use finish::far_above_sobol;

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::net::RowMatrix;
use budget::Budget;
use score::{Scorer, Value};

use crate::error::{Error, Result};
use crate::net::DigitalNet;
use crate::spec::Spec;
use crate::verify::spec_check::SpecReport;

/// How to search.
#[derive(Clone, Debug)]
pub struct SolveOptions {
    /// Overrides the spec's seed.
    pub seed: Option<u64>,
    /// Worker threads (default: rayon's pool). The result does not depend
    /// on it.
    pub threads: Option<usize>,
    /// Search until this much time has passed: without a net that meets
    /// the hard conditions by then, [`Error::TimeLimit`]; with one, the
    /// merit optimisation stops there and the best net found is returned
    /// (its [`Solution::cut`] says how far it got). Without a limit the
    /// optimisation runs a fixed number of passes.
    pub time_limit: Option<Duration>,
    /// Scales the candidates and passes of the merit optimisation (1 =
    /// the default; 0 keeps only the first feasible net's construction).
    pub effort: f64,
    /// A wall-clock cap for a run without a time limit: the passes are
    /// planned as without one (the result depends on the seed alone), but
    /// past the cap the search stops as at a time limit — the best net so
    /// far with [`Solution::cut`] set, or [`Error::TimeLimit`] without one.
    /// Ignored when `time_limit` is set. The CLI sets
    /// [`DEFAULT_CAP_SECS`](crate::limits::DEFAULT_CAP_SECS).
    pub cap: Option<Duration>,
}

/// Improvement passes a run without a time limit plans at `effort`.
pub fn planned_passes(effort: f64) -> usize {
    if effort > 0.0 {
        ((2.0 * effort).round() as usize).max(1)
    } else {
        0
    }
}

impl SolveOptions {
    /// Options from plain values as a command line or a binding has them
    /// (the time limit in seconds), validated.
    ///
    /// # Errors
    /// [`Error::Input`] naming the value, for a time limit that is not a
    /// number of seconds above 0 and at most
    /// [`MAX_TIME_LIMIT_SECS`](crate::limits::MAX_TIME_LIMIT_SECS), an
    /// effort outside 0 to [`MAX_EFFORT`](crate::limits::MAX_EFFORT), or
    /// threads outside 1 to [`MAX_THREADS`](crate::limits::MAX_THREADS).
    pub fn from_values(
        seed: Option<u64>,
        threads: Option<usize>,
        time_limit_secs: Option<f64>,
        effort: f64,
    ) -> Result<SolveOptions> {
        use crate::limits::MAX_TIME_LIMIT_SECS;
        if let Some(t) = time_limit_secs
            && !(t.is_finite() && t > 0.0 && t <= MAX_TIME_LIMIT_SECS)
        {
            return Err(Error::invalid(format!(
                "time limit {t:?}: expected a number of seconds above 0 and at most {MAX_TIME_LIMIT_SECS}"
            )));
        }
        let options = SolveOptions {
            seed,
            threads,
            time_limit: time_limit_secs.map(Duration::from_secs_f64),
            effort,
            cap: None,
        };
        options.validate()?;
        Ok(options)
    }

    /// Check the options against [`crate::limits`]; [`solve`] does.
    ///
    /// # Errors
    /// As [`SolveOptions::from_values`].
    pub fn validate(&self) -> Result<()> {
        use crate::limits::{MAX_EFFORT, MAX_THREADS, MAX_TIME_LIMIT_SECS};
        if let Some(t) = self.time_limit.or(self.cap)
            && (t.is_zero() || t.as_secs_f64() > MAX_TIME_LIMIT_SECS)
        {
            return Err(Error::invalid(format!(
                "time limit {} s: expected above 0 and at most {MAX_TIME_LIMIT_SECS}",
                t.as_secs_f64()
            )));
        }
        if !(self.effort.is_finite() && (0.0..=MAX_EFFORT).contains(&self.effort)) {
            return Err(Error::invalid(format!(
                "effort {}: expected a number from 0 to {MAX_EFFORT}",
                self.effort
            )));
        }
        if let Some(n) = self.threads
            && !(1..=MAX_THREADS).contains(&n)
        {
            return Err(Error::invalid(format!(
                "threads = {n}: expected 1 to {MAX_THREADS}"
            )));
        }
        Ok(())
    }
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            seed: None,
            threads: None,
            time_limit: None,
            effort: 1.0,
            cap: None,
        }
    }
}

/// Which pass a solve is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Solving a block's hard conditions and placing it.
    Construct,
    /// Redrawing blocks to improve the merit.
    Improve,
}

/// What a progress callback sees.
#[derive(Clone, Copy, Debug)]
pub struct SolveProgress {
    /// The pass.
    pub phase: Phase,
    /// Index of the block being worked on.
    pub block: usize,
    /// Number of blocks.
    pub n_blocks: usize,
    /// Improvement passes done.
    pub pass: usize,
    /// Deepest column reached by the current block's hard search (1-based).
    pub column: usize,
    /// Columns to fill.
    pub n_cols: usize,
    /// Restarts of the current block's hard search.
    pub restarts: u64,
    /// Candidates scored so far.
    pub candidates: u64,
    /// The merit of the blocks placed so far: (first term, tie-break).
    pub merit: Option<(f64, f64)>,
    /// The improvement passes planned, when they are known (no time
    /// limit: the effort's passes; `None` under a time limit, when the
    /// passes run until the limit).
    pub passes_planned: Option<usize>,
}

/// Search statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolveStats {
    /// Wall time.
    pub seconds: f64,
    /// Restarts of the hard searches, over all blocks.
    pub restarts: u64,
    /// Backtracks of the hard searches.
    pub backtracks: u64,
    /// Blocks of hard-linked dimensions (free dimensions are blocks of one).
    pub blocks: usize,
    /// Candidates scored.
    pub candidates: u64,
    /// Improvement passes completed.
    pub passes: usize,
    /// Candidates that replaced a block during improvement.
    pub improvements: u64,
    /// Rounds of placement and improvement (more than one only under a
    /// time limit).
    pub rounds: usize,
    /// Joe–Kuo Sobol' met every hard condition, so the result is held to
    /// be nowhere worse than Sobol' in any scored cell (the Sobol' floor;
    /// docs/design.md §2, step 7).
    pub sobol_floor: bool,
}

/// Where a time limit stopped the optimisation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cut {
    /// Improvement passes completed before the limit.
    pub passes_done: usize,
    /// Passes the default plan has (`None`: unbounded, the anytime mode).
    pub passes_planned: Option<usize>,
    /// Candidates scored.
    pub candidates: u64,
}

/// Something about the net a user should know.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// The dimensions concerned.
    pub dims: Vec<usize>,
    /// The prefix sizes concerned.
    pub prefixes: Vec<usize>,
    /// `Some(conditions)` when the hard conditions force it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forced_by: Option<Vec<String>>,
    /// A sentence.
    pub message: String,
}

impl Warning {
    /// A warning about the whole solve, no dimension or prefix in
    /// particular.
    pub fn of_the_solve(message: String) -> Self {
        Warning {
            dims: Vec::new(),
            prefixes: Vec::new(),
            forced_by: None,
            message,
        }
    }
}

/// A solved spec.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The matrices (`rows` x `m`, one per dimension of the spec).
    pub net: DigitalNet,
    /// Every condition and the merit, as the independent checker found
    /// them.
    pub report: SpecReport,
    /// Statistics.
    pub stats: SolveStats,
    /// `Some` when the time limit stopped the optimisation.
    pub cut: Option<Cut>,
    /// Degenerate projections and what forced them.
    pub warnings: Vec<Warning>,
    /// With `construction = "sobol"`: the direction numbers, which extend
    /// the net to 64 columns.
    pub directions: Option<crate::net::JoeKuoTable>,
}

/// Solve `spec`. `progress` is called from worker threads now and then.
///
/// # Errors
/// [`Error::Infeasible`] when a theorem or an exhaustive search shows no
/// solution exists (with the searched structure) or given matrices break a
/// hard condition; [`Error::TimeLimit`] when the time limit ends the
/// search before every hard condition is met; [`Error::Input`] for a bad
/// thread count; [`Error::Internal`] if the result fails the independent
/// check (a bug).
pub fn solve(
    spec: &Spec,
    options: &SolveOptions,
    progress: &(dyn Fn(&SolveProgress) + Sync),
) -> Result<Solution> {
    options.validate()?;
    if let Some(how) = directions::options_of(spec) {
        return crate::par::with_threads(options.threads, || {
            directions::solve_spec(spec, options, &how, progress)
        })?;
    }
    crate::par::with_threads(options.threads, || solve_named(spec, options, progress))?
}

/// [`solve_in_pool`], an infeasible spec's error naming its conflicts as a
/// set (the minimal conflict among the hard conditions).
fn solve_named(
    spec: &Spec,
    options: &SolveOptions,
    progress: &(dyn Fn(&SolveProgress) + Sync),
) -> Result<Solution> {
    let start = Instant::now();
    solve_in_pool(spec, options, progress).map_err(|e| match e {
        Error::Infeasible { reason, column, .. } => {
            // Under a time limit the conflict search ends by the limit plus
            // half a second (the contract allows a second past it).
            let until = options
                .time_limit
                .map(|t| start + t + Duration::from_millis(500));
            conflict::explain(
                spec,
                options.seed.unwrap_or(spec.seed()),
                reason,
                column,
                until,
            )
        }
        other => other,
    })
}

/// Under a time limit shorter than the merit's full evaluations take
/// (about [`limits::FULL_EVALUATIONS`](crate::limits::FULL_EVALUATIONS)
/// of them, whatever the limit), the spec without its merit and the
/// warning that says so; `None` otherwise.
fn too_slow_to_score(
    spec: &Spec,
    options: &SolveOptions,
    once: Option<f64>,
) -> Option<(Spec, Warning)> {
    let (limit, once) = (options.time_limit?, once?);
    if crate::limits::FULL_EVALUATIONS * once <= limit.as_secs_f64() {
        return None;
    }
    let message = format!(
        "the merit was neither optimised nor measured: one evaluation of it takes about {once:.1} s here and a solve makes {} of them, past the time limit of {} s; give more time, or score fewer dimensions or prefixes ([merit] dims, neighbours, from); `genmat verify --spec` measures it",
        crate::limits::FULL_EVALUATIONS,
        limit.as_secs_f64()
    );
    Some((spec.without_merit(), Warning::of_the_solve(message)))
}

/// Projections timed per order to estimate a merit's evaluation.
const TIMED_PER_ORDER: usize = 256;

/// About how long one evaluation of `merit` takes on the pool: the
/// t-values of [`TIMED_PER_ORDER`] projections of each order at every
/// scored prefix, timed on random matrices, scaled to the merit's
/// projection counts. `None` for a merit too small to be worth timing.
fn evaluation_seconds(spec: &Spec, merit: &crate::spec::Merit) -> Option<f64> {
    let total: f64 = merit
        .orders()
        .iter()
        .map(|&q| merit.projection_count(q))
        .sum::<f64>()
        + merit.far_pair_count();
    if total <= (4 * TIMED_PER_ORDER) as f64 {
        return None;
    }
    let (field, m) = (spec.field(), spec.m());
    let mut rng = <rand_chacha::ChaCha8Rng as rand::SeedableRng>::seed_from_u64(1);
    let mut next = || rand::Rng::next_u64(&mut rng);
    let width = merit.orders().iter().max().copied().unwrap_or(2).max(2) * 4;
    let mats: Vec<crate::net::GenMatrix> = (0..width)
        .map(|_| RowMatrix::random_unit_upper(field, m, &mut next).to_matrix(field, m))
        .collect::<Result<_>>()
        .ok()?;
    let net = DigitalNet::new(mats).ok()?;
    let mut seconds = 0.0;
    let mut time = |q: usize, from: usize, to: usize, count: f64| -> Option<()> {
        if count == 0.0 || q > width {
            return Some(());
        }
        let sample: Vec<Vec<usize>> = (0..TIMED_PER_ORDER)
            .map(|i| {
                (0..q)
                    .map(|j| (i + j * (1 + i % 3)) % width)
                    .collect::<Vec<_>>()
            })
            .map(|mut p| {
                p.sort_unstable();
                p.dedup();
                p
            })
            .filter(|p| p.len() == q)
            .collect();
        let n = sample.len();
        let clock = Instant::now();
        crate::verify::merit::t_profile(&net, [(q, sample)].into_iter().collect(), from, to, None)
            .ok()?;
        seconds += clock.elapsed().as_secs_f64() * count / n.max(1) as f64;
        Some(())
    };
    for &q in merit.orders() {
        time(q, merit.from(), merit.to(), merit.projection_count(q))?;
    }
    if let Some(k) = merit.all_pairs_at() {
        time(2, k, k, merit.far_pair_count())?;
    }
    Some(seconds)
}

fn solve_in_pool(
    spec: &Spec,
    options: &SolveOptions,
    progress: &(dyn Fn(&SolveProgress) + Sync),
) -> Result<Solution> {
    let start = Instant::now();
    plan::check_bounds(spec)?;
    // One evaluation of the merit, timed where a time limit must hold.
    let once = match (options.time_limit, spec.merit()) {
        (Some(_), Some(mr)) => evaluation_seconds(spec, mr),
        _ => None,
    };
    if let Some(lean) = too_slow_to_score(spec, options, once) {
        let mut sol = solve_in_pool(&lean.0, options, progress)?;
        sol.warnings.insert(0, lean.1);
        return Ok(sol);
    }
    let seed = options.seed.unwrap_or(spec.seed());
    let mut scorer = Scorer::new(spec);
    let own_sobol = own_sobol(spec)?;
    if let (Some(crate::spec::Baseline::Sobol), Some(rows)) =
        (spec.merit().and_then(|mr| mr.baseline()), &own_sobol)
    {
        scorer.set_baseline(rows);
    }
    // The evaluations after the search (the Joe–Kuo floor's pick, the
    // final check) come out of the time limit.
    let reserve = once.map_or(0.0, |s| s * (crate::limits::FULL_EVALUATIONS - 1.0));
    let budget = Budget::new(options, start, &scorer, Duration::from_secs_f64(reserve));
    let deadline = budget.deadline;
    let mut warnings: Vec<Warning> = Vec::new();
    let plan = plan::Plan::new(spec, &scorer, budget.deadline, &mut warnings)?;
    for (d, f) in plan.fixed.iter().enumerate() {
        if let Some(f) = f {
            scorer.commit(&[(d, RowMatrix::of(f, plan.m))]);
        }
    }
    let mut stats = SolveStats {
        blocks: plan.blocks.len(),
        ..SolveStats::default()
    };
    let report = Reporter {
        progress,
        n_blocks: plan.blocks.len(),
        n_cols: plan.m,
        // Under a time limit the passes run until it (none without a merit).
        passes_planned: (!(budget.anytime && budget.optimise)).then(|| budget.planned_passes()),
    };
    let mut internals = construct::construct(&plan, &budget, seed, &mut stats, &report)?;
    // Joe–Kuo Sobol's cells, which the polish measures against (a spec
    // baseline has set them already).
    let sobol_cells = match (&own_sobol, budget.optimise) {
        (Some(rows), true) if !scorer.has_baseline() => Some(scorer.baseline_of(rows)),
        _ => None,
    };
    // `baseline = "none"` leaves the floor to the merit alone.
    let per_cell = spec.merit().and_then(|mr| mr.baseline()) != Some(crate::spec::Baseline::None);
    let floor = finish::Floor {
        own_sobol: own_sobol.as_deref(),
        sobol_cells: sobol_cells.as_ref().filter(|_| per_cell),
        seed,
        effort: budget.effort,
    };
    let polished = finish::polished_sobol(
        &plan,
        &scorer,
        &internals,
        &floor,
        budget.optimise,
        &mut stats,
    );
    let ctx = explore::Ctx {
        plan: &plan,
        budget,
        report: &report,
    };
    let found = explore::explore(
        &ctx,
        &scorer,
        &mut internals,
        sobol_cells.as_ref(),
        seed,
        &mut stats,
    );
    let found = finish::floor_pick(&floor, polished, found);
    finish::finish(&plan, found, &internals, warnings, stats, start, deadline)
}

/// Every dimension's own Joe–Kuo matrix, for the baseline and the floor,
/// where Sobol' fits the spec or the spec names it as its baseline (the
/// spec's validation keeps a baseline to base 2 and Joe–Kuo's range).
fn own_sobol(spec: &Spec) -> Result<Option<Vec<(usize, RowMatrix)>>> {
    let s = spec.n_dims();
    let baseline = spec.merit().and_then(|mr| mr.baseline());
    if !construct::sobol_fits(spec, s) && baseline != Some(crate::spec::Baseline::Sobol) {
        return Ok(None);
    }
    let (_, rows) = construct::sobol_rows(&(0..s).collect::<Vec<_>>(), spec.m())?;
    Ok(Some(rows.into_iter().enumerate().collect()))
}

/// How the passes tell the caller's progress callback where they are.
struct Reporter<'a> {
    progress: &'a (dyn Fn(&SolveProgress) + Sync),
    n_blocks: usize,
    n_cols: usize,
    passes_planned: Option<usize>,
}

impl Reporter<'_> {
    /// Block `block`'s hard search reached a column.
    fn searching(&self, block: usize, p: search::SearchProgress) {
        (self.progress)(&SolveProgress {
            phase: Phase::Construct,
            block,
            n_blocks: self.n_blocks,
            pass: 0,
            column: p.column,
            n_cols: self.n_cols,
            restarts: p.restarts,
            candidates: 0,
            merit: None,
            passes_planned: self.passes_planned,
        })
    }

    /// Block `block` was placed or redrawn in `phase`.
    fn placed(&self, phase: Phase, block: usize, pass: usize, candidates: u64, value: Value) {
        (self.progress)(&SolveProgress {
            phase,
            block,
            n_blocks: self.n_blocks,
            pass,
            column: 0,
            n_cols: self.n_cols,
            restarts: 0,
            candidates,
            merit: Some((value.primary, value.secondary)),
            passes_planned: self.passes_planned,
        })
    }
}
