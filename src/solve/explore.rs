//! Exploration (docs/design.md §2, passes 4 and 5): blocks placed one by
//! one against those before them, then improved against all the others,
//! in rounds under one budget.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;

use super::budget::{Budget, Purpose, stream};
use super::construct::Internals;
use super::lines::Lines;
use super::orientation::{Orientation, greedy_orientation};
use super::plan::Plan;
use super::polish::polish;
use super::score::{BaselineCells, Scorer, Value};
use super::{Cut, Phase, Reporter, SolveStats};
use crate::net::RowMatrix;

/// What every part of the exploration reads.
pub(super) struct Ctx<'a> {
    pub plan: &'a Plan<'a>,
    pub budget: Budget,
    pub report: &'a Reporter<'a>,
}

/// The best net of all rounds: the evaluator holding it, its rank
/// (pairs on a few lines, merit), and where a time limit cut the search.
pub(super) struct Explored {
    pub scorer: Scorer,
    pub value: (usize, Value),
    pub cut: Option<Cut>,
}

/// Rounds of placement, improvement and polish from the evaluator `base`
/// (given matrices placed). Without a time limit one round, so the result
/// depends on the seed only; with one, a round that stops improving is
/// followed by a fresh one from another stream while time remains, and
/// the best net of all rounds is kept. `sobol` holds Joe–Kuo Sobol's cells
/// for the polish where it applies.
pub(super) fn explore(
    ctx: &Ctx,
    base: &Scorer,
    internals: &mut [Internals],
    sobol: Option<&BaselineCells>,
    seed: u64,
    stats: &mut SolveStats,
) -> Explored {
    let optimise = ctx.budget.optimise;
    let mut best: Option<(Scorer, (usize, Value))> = None;
    let mut cut: Option<Cut> = None;
    let (mut round, mut total_passes) = (0, 0);
    loop {
        let rseed = if round == 0 {
            seed
        } else {
            stream(seed, Purpose::Round(round))
        };
        let mut scorer = base.clone();
        let mut current = place_all(ctx, &mut scorer, internals, rseed, stats);
        let (passes, cut_now) = improve(ctx, &mut scorer, &mut current, internals, rseed, stats);
        total_passes += passes;
        let polished = cut_now
            || !optimise
            || polish(
                ctx.plan,
                &mut scorer,
                sobol,
                rseed,
                ctx.budget.effort,
                stats,
            );
        if cut_now || !polished {
            cut = Some(Cut {
                passes_done: total_passes,
                passes_planned: (!ctx.budget.anytime).then(|| ctx.budget.planned_passes()),
                candidates: stats.candidates,
            });
        }
        let this_round = (all_clashes(ctx.plan, &scorer), scorer.value());
        if best
            .as_ref()
            .is_none_or(|(_, b)| ranks_before(&this_round, b))
        {
            best = Some((scorer, this_round));
        }
        round += 1;
        if !optimise || cut.is_some() || !ctx.budget.anytime || ctx.budget.expired() {
            break;
        }
    }
    stats.passes = total_passes;
    stats.rounds = round;
    let (scorer, value) = best.expect("one round ran");
    Explored { scorer, value, cut }
}

/// Every block placed in turn: the candidate (internal solution,
/// orientation) with the best merit against the blocks placed before it.
fn place_all(
    ctx: &Ctx,
    scorer: &mut Scorer,
    internals: &[Internals],
    rseed: u64,
    stats: &mut SolveStats,
) -> Vec<Placement> {
    let plan = ctx.plan;
    let mut current = Vec::with_capacity(plan.blocks.len());
    for (bi, own) in internals.iter().enumerate() {
        // Past the deadline every block left takes its start orientation
        // unscored: the first net is then complete at once (placing 300
        // one-dimension blocks on their merit took 6.5 s past a 2 s
        // limit). Without a deadline nothing changes.
        if ctx.budget.expired() {
            let start = start_placement(plan, bi, 0, rseed);
            scorer.commit(&plan.matrices(bi, &own.sols[0], &start.orientation));
            stats.candidates += 1;
            current.push(start);
            continue;
        }
        let cands = placements(ctx, scorer, bi, own, rseed);
        let n = cands.len() as u64;
        let lines = plan.lines(scorer.matrices(), bi);
        let best = best_of(ctx, scorer, &lines, bi, &own.sols, cands);
        stats.candidates += n;
        let (best, _) = best.expect("every block has a candidate");
        scorer.commit(&plan.matrices(bi, &own.sols[best.internal], &best.orientation));
        ctx.report
            .placed(Phase::Construct, bi, 0, stats.candidates, scorer.value());
        current.push(best);
    }
    current
}

/// Internal solution `internal` of block `bi` at its start orientation.
fn start_placement(plan: &Plan, bi: usize, internal: usize, rseed: u64) -> Placement {
    Placement {
        internal,
        orientation: plan.start_orientation(bi, stream(rseed, Purpose::Start { block: bi })),
    }
}

/// The first candidates for block `bi`: for each internal solution its
/// start orientation, the greedy's (for solution 0) and fresh ones; the
/// block's own Joe–Kuo matrices as they are.
fn placements(
    ctx: &Ctx,
    scorer: &Scorer,
    bi: usize,
    own: &Internals,
    rseed: u64,
) -> Vec<Placement> {
    let (plan, budget) = (ctx.plan, &ctx.budget);
    let block = &plan.blocks[bi];
    let turns = block.orientable && !block.anchored && budget.optimise;
    let mut cands: Vec<Placement> = Vec::new();
    for internal in 0..own.sols.len() {
        cands.push(start_placement(plan, bi, internal, rseed));
        if turns && internal == 0 {
            for commute in [true, false] {
                if commute && block.dims.len() < 2 {
                    continue;
                }
                let g = stream(
                    rseed,
                    Purpose::Greedy {
                        pass: 0,
                        block: bi,
                        variant: commute as usize,
                    },
                );
                if let Some(o) =
                    greedy_orientation(plan, scorer, bi, &own.sols[0], commute, g, budget)
                {
                    cands.push(Placement {
                        internal,
                        orientation: o,
                    });
                }
            }
        }
        if turns {
            for j in 1..budget.n_orient_for(scorer, block) {
                let purpose = Purpose::Orientation {
                    pass: 0,
                    block: bi,
                    internal,
                    index: j,
                };
                let mut rng = ChaCha8Rng::seed_from_u64(stream(rseed, purpose));
                cands.push(Placement {
                    internal,
                    orientation: plan.fresh_orientation(bi, &mut rng),
                });
            }
        }
    }
    if let Some(internal) = own.sobol {
        cands.push(Placement {
            internal,
            orientation: Orientation::Identity,
        });
    }
    cands
}

/// Improvement passes: each block redrawn against all the others, the
/// change kept where it ranks before the current net. A fixed number of
/// passes, or under a time limit until `QUIET_PASSES` passes in a row
/// improve nothing. Returns the passes completed and whether the deadline
/// cut them.
fn improve(
    ctx: &Ctx,
    scorer: &mut Scorer,
    current: &mut [Placement],
    internals: &mut [Internals],
    rseed: u64,
    stats: &mut SolveStats,
) -> (usize, bool) {
    let budget = &ctx.budget;
    let (mut pass, mut quiet) = (0, 0);
    while budget.optimise
        && if budget.anytime {
            quiet < QUIET_PASSES
        } else {
            pass < budget.planned_passes()
        }
    {
        let mut improved = false;
        for (bi, own) in internals.iter_mut().enumerate() {
            if budget.expired() {
                return (pass, true);
            }
            improved |= improve_block(ctx, scorer, bi, current, own, rseed, pass, stats);
        }
        pass += 1;
        quiet = if improved { 0 } else { quiet + 1 };
    }
    (pass, false)
}

/// One block of one improvement pass; `true` when it changed.
#[allow(clippy::too_many_arguments)]
fn improve_block(
    ctx: &Ctx,
    scorer: &mut Scorer,
    bi: usize,
    current: &mut [Placement],
    own: &mut Internals,
    rseed: u64,
    pass: usize,
    stats: &mut SolveStats,
) -> bool {
    let plan = ctx.plan;
    let block = &plan.blocks[bi];
    let cands = redraws(ctx, scorer, bi, &current[bi], own, rseed, pass, stats);
    if cands.is_empty() {
        return false;
    }
    let now = scorer.value();
    let lines = plan.lines(scorer.matrices(), bi);
    let placed: Vec<(usize, &RowMatrix)> = block
        .dims
        .iter()
        .filter_map(|&d| scorer.matrix(d).map(|r| (d, r)))
        .collect();
    let now_clashes = lines.clashes(&placed);
    stats.candidates += cands.len() as u64;
    let best = best_of(ctx, scorer, &lines, bi, &own.sols, cands);
    let mut improved = false;
    if let Some((best, value)) = best
        && ranks_before(&value, &(now_clashes, now))
    {
        scorer.commit(&plan.matrices(bi, &own.sols[best.internal], &best.orientation));
        current[bi] = best;
        stats.improvements += 1;
        improved = true;
    }
    ctx.report
        .placed(Phase::Improve, bi, pass, stats.candidates, scorer.value());
    improved
}

/// The candidates of one improvement pass for block `bi`: a new internal
/// solution with the current orientation (where the first ones came
/// cheaply), the greedy again with every other block placed (for blocks of
/// several dimensions: a single one does better with Sobol' direction
/// numbers, whose recurrence keeps late prefixes good), and small changes
/// of the current orientation alternating with fresh ones.
#[allow(clippy::too_many_arguments)]
fn redraws(
    ctx: &Ctx,
    scorer: &Scorer,
    bi: usize,
    cur: &Placement,
    own: &mut Internals,
    rseed: u64,
    pass: usize,
    stats: &mut SolveStats,
) -> Vec<Placement> {
    let plan = ctx.plan;
    let block = &plan.blocks[bi];
    let mut cands: Vec<Placement> = Vec::new();
    if !block.hard.is_empty() && own.searched() >= 2 && own.sols.len() < 16 {
        let mut ist = super::construct::InternalStats::default();
        let extra = stream(
            rseed,
            Purpose::Extra {
                pass: pass + 1,
                block: bi,
            },
        );
        if let Ok(Some(sol)) = plan.internal(bi, extra, &mut ist, own.cap(plan.m), &|_| {}) {
            stats.restarts += ist.restarts;
            stats.backtracks += ist.backtracks;
            if !own.sols.contains(&sol) {
                own.sols.push(sol);
                cands.push(Placement {
                    internal: own.sols.len() - 1,
                    orientation: cur.orientation.clone(),
                });
            }
        }
    }
    if !block.orientable || block.anchored {
        return cands;
    }
    if block.dims.len() >= 2 {
        let g = stream(
            rseed,
            Purpose::Greedy {
                pass: pass + 1,
                block: bi,
                variant: 0,
            },
        );
        let internal = &own.sols[cur.internal];
        if let Some(o) = greedy_orientation(
            plan,
            scorer,
            bi,
            internal,
            pass.is_multiple_of(2),
            g,
            &ctx.budget,
        ) {
            cands.push(Placement {
                internal: cur.internal,
                orientation: o,
            });
        }
    }
    for j in 0..ctx.budget.n_orient_for(scorer, block) {
        let purpose = Purpose::Orientation {
            pass: pass + 1,
            block: bi,
            internal: 0,
            index: j,
        };
        let mut rng = ChaCha8Rng::seed_from_u64(stream(rseed, purpose));
        let orientation = if j % 2 == 0 {
            plan.perturb(&cur.orientation, &mut rng)
        } else {
            plan.fresh_orientation(bi, &mut rng)
        };
        cands.push(Placement {
            internal: cur.internal,
            orientation,
        });
    }
    cands
}

/// One candidate for a block: its internal solution and orientation.
#[derive(Clone, Debug)]
pub(super) struct Placement {
    /// Index into the block's internal solutions.
    pub internal: usize,
    pub orientation: Orientation,
}

/// Under a time limit, the optimisation also stops after this many passes
/// in a row that improve nothing (a small spec has nothing left to find).
const QUIET_PASSES: usize = 25;

/// Score every candidate for block `b` (in parallel, in order) and return
/// the best (lowest index among equals) with the pairs it puts on a few
/// lines and its merit (fewest such pairs first, then the merit); `None`
/// without candidates.
fn best_of(
    ctx: &Ctx,
    scorer: &Scorer,
    lines: &Lines,
    b: usize,
    internals: &[Vec<RowMatrix>],
    cands: Vec<Placement>,
) -> Option<(Placement, (usize, Value))> {
    // Past the deadline the candidates left are not scored (the first
    // always is): at a large effort they are thousands.
    let indexed: Vec<(usize, Placement)> = cands.into_iter().enumerate().collect();
    let values: Vec<Option<(Placement, (usize, Value))>> =
        crate::par::map_in_order(indexed, |(i, c)| {
            if i > 0 && ctx.budget.expired() {
                return None;
            }
            let mats = ctx.plan.matrices(b, &internals[c.internal], &c.orientation);
            let refs: Vec<(usize, &RowMatrix)> = mats.iter().map(|(d, r)| (*d, r)).collect();
            let v = scorer.evaluate(&refs);
            Some((c, (lines.clashes(&refs), v)))
        });
    let mut best: Option<(Placement, (usize, Value))> = None;
    for (c, v) in values.into_iter().flatten() {
        if best.as_ref().is_none_or(|(_, bv)| ranks_before(&v, bv)) {
            best = Some((c, v));
        }
    }
    best
}

/// Pairs on a few lines from
/// [`min_prefix`](crate::verify::degenerate::min_prefix) on (see
/// [`lines`]) between a block's dimension and one outside the block,
/// counted from each block's side (for comparing placements).
pub(super) fn all_clashes(plan: &Plan, scorer: &Scorer) -> usize {
    super::lines::total_clashes(
        plan.field,
        plan.m,
        scorer.matrices(),
        plan.blocks.iter().map(|bl| bl.dims.as_slice()),
        plan.groups(),
    )
}

/// Whether `(pairs on a few lines, merit)` `a` ranks before `b`: fewer
/// such pairs first, then the better merit.
pub(super) fn ranks_before(a: &(usize, Value), b: &(usize, Value)) -> bool {
    a.0.cmp(&b.0).then(a.1.cmp(&b.1)).is_lt()
}
