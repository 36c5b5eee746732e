//! The polish (pass 6 of docs/design.md §2): each orientable block's last
//! columns chosen again with every other column of the net fixed, and the
//! repair of a projection above the rule at a smaller prefix size.

use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::SolveStats;
use super::budget::{Purpose, stream};
use super::orient;
use super::plan::Plan;
use super::score::{self, Scorer, Value};
use crate::field::Field;
use crate::net::RowMatrix;

/// Other bases: candidates the polish scores exactly per (block, column),
/// at effort 1 (every one when a column has no more, else draws).
const POLISH_DRAWS: usize = 256;
/// Other bases: the work budget of one (block, column) of the polish, in
/// the units of [`Scorer::cost_estimate`] (about 1 ns each here).
const POLISH_BUDGET: f64 = 1.5e6;
/// The polish revisits this many last columns.
const POLISH_COLUMNS: usize = 3;
/// Sweeps of the polish at most (a further one only while a cell is above
/// the rule, or, in the floor's polish, while the sweep found something).
const POLISH_SWEEPS: usize = 2;
/// The repair (`[merit] repair = true`) of cells above the rule out of
/// the tail's reach: windows of columns chosen again, at most this many.
const REPAIR_WINDOWS: usize = 6;
/// The repair's effort, against the tail's: twice the beam and the draws
/// (at the tail's, `pathtracer.toml` kept triples at Sobol's + 2 where
/// Sobol' has 6 at 2^12, with twice, + 1).
const REPAIR_EFFORT: f64 = 2.0;
/// Base 2: candidate columns screened per partial tail and column, at
/// effort 1 (every one when the column has no more).
const SCREEN_DRAWS: usize = 1 << 15;
/// Base 2: partial tails kept per column (the beam).
const TAIL_BEAM: usize = 4;
/// Base 2: the polish's work budget, in candidates times the projections
/// each is screened on.
const POLISH_UNITS: f64 = 4e8;

/// Matrix `r` with `u` (one digit per column `0..c`) times those columns
/// added to column `c`: `r` times a unit upper-triangular matrix that is
/// the identity but in column `c`, which keeps the span of every leading
/// set of columns, so every rank condition within a block.
fn add_columns(
    field: Field,
    m: usize,
    r: &RowMatrix,
    c: usize,
    u: &[crate::field::Digit],
) -> RowMatrix {
    match r {
        RowMatrix::Binary(rows) => {
            let mask = u
                .iter()
                .enumerate()
                .fold(0u64, |a, (j, &x)| a | (u64::from(x & 1) << j));
            RowMatrix::Binary(add_columns2(rows, c, mask))
        }
        RowMatrix::Digits(d) => {
            let mut d = d.clone();
            for i in 0..m {
                let mut v = d[i * m + c];
                for (j, &x) in u.iter().enumerate() {
                    v = field.mul_add(x, d[i * m + j], v);
                }
                d[i * m + c] = v;
            }
            RowMatrix::Digits(d)
        }
    }
}

/// [`add_columns`] in base 2, `u` as a mask of the columns below `c`.
fn add_columns2(rows: &[u64], c: usize, u: u64) -> Vec<u64> {
    rows.iter()
        .map(|&row| row ^ (u64::from((row & u).count_ones() & 1) << c))
        .collect()
}

/// The polish (step 6): each orientable block's last `POLISH_COLUMNS`
/// columns chosen again with every other column of the net fixed, through
/// [`add_columns`] (so no hard condition can break), judged first by how
/// far each (order, prefix) cell is above the issue-8 rule against Joe–Kuo
/// Sobol' where Sobol' exists, then by the excess over Sobol', then by the
/// merit (see [`Value::polish_cmp`]). A block's new columns replace its
/// old ones only when the whole net's exact merit says so. Then, where
/// the spec asks for it ([`crate::spec::Merit::repair`]), the repair: where a projection is above the rule's max at a prefix size
/// the tail does not change, its blocks choose their columns from just
/// below that size to the last again, judged the same way. `false` when
/// the deadline cut it.
pub(super) fn polish(
    plan: &Plan,
    scorer: &mut Scorer,
    sobol: Option<&score::BaselineCells>,
    seed: u64,
    effort: f64,
    stats: &mut SolveStats,
) -> bool {
    // Judged against Joe–Kuo Sobol' where it exists (the gate of `genmat
    // compare`), whether or not the spec names it as its baseline.
    let mut own = scorer.clone();
    if let Some(cells) = sobol
        && !own.has_baseline()
    {
        own.set_baseline_cells(cells);
    }
    let c0 = plan.m.saturating_sub(POLISH_COLUMNS).max(1);
    let mut done = true;
    for sweep in 0..POLISH_SWEEPS {
        let window = Window {
            c0,
            end: plan.m,
            seed: stream(seed, Purpose::Sweep(sweep)),
            blocks: None,
        };
        let Some(improved) = sweep_blocks(plan, &mut own, &window, effort, stats) else {
            done = false;
            break;
        };
        // Again while the sweep found something and a cell is above the
        // rule (or this is the floor's polish, which ranks every cell's max).
        if !improved || (own.first_over_rule().is_none() && !own.ranks_cell_tops()) {
            break;
        }
    }
    // The repair: a cell above the rule at a prefix size k <= c0 is out of
    // the tail's reach. Columns from just below k to the last are chosen
    // again (the later ones with the new, or the repair breaks the larger
    // prefixes), judged on the whole net as the tail is; the smallest such
    // k first, one not yet tried since the last change.
    let mut tried: Vec<usize> = (c0 + 1..=plan.m).collect();
    let windows = if plan.spec.merit().is_some_and(|mr| mr.repair()) {
        REPAIR_WINDOWS
    } else {
        0
    };
    for round in 0..windows {
        if !done {
            break;
        }
        let Some(k) = own.over_rule_prefixes().find(|k| !tried.contains(k)) else {
            break;
        };
        // The blocks of the projections above the rule's max there (a sum
        // above the rule alone is left to the tail and the search).
        let offending: Vec<usize> = own.above_rule_max(k).concat();
        let blocks: Vec<bool> = plan
            .blocks
            .iter()
            .map(|bl| bl.dims.iter().any(|d| offending.contains(d)))
            .collect();
        let from = k.saturating_sub(POLISH_COLUMNS).clamp(1, c0);
        let window = Window {
            c0: from,
            end: plan.m,
            seed: stream(seed, Purpose::Repair { prefix: k, round }),
            blocks: Some(&blocks),
        };
        match sweep_blocks(plan, &mut own, &window, REPAIR_EFFORT * effort, stats) {
            None => done = false,
            Some(true) => tried.clear(),
            Some(false) => tried.push(k),
        }
    }
    let changed: Vec<(usize, RowMatrix)> = plan
        .blocks
        .iter()
        .filter(|bl| bl.orientable)
        .flat_map(|bl| bl.dims.iter())
        .filter_map(|&d| {
            let r = own.matrix(d)?;
            (scorer.matrix(d) != Some(r)).then(|| (d, r.clone()))
        })
        .collect();
    if !changed.is_empty() {
        scorer.commit(&changed);
    }
    done
}

/// The columns a sweep chooses again.
struct Window<'a> {
    c0: usize,
    /// The column after the last.
    end: usize,
    /// The sweep's stream.
    seed: u64,
    /// The blocks swept (every orientable one without).
    blocks: Option<&'a [bool]>,
}

/// One sweep over the orientable blocks of `window`, each choosing its
/// columns `window.c0..window.end` again: whether any block kept new
/// columns, `None` when the deadline cut it.
fn sweep_blocks(
    plan: &Plan,
    own: &mut Scorer,
    window: &Window,
    effort: f64,
    stats: &mut SolveStats,
) -> Option<bool> {
    let (c0, end, seed) = (window.c0, window.end, window.seed);
    let limit = screen_limit(plan, own, c0, end, effort);
    let mut improved = false;
    for (bi, block) in plan.blocks.iter().enumerate() {
        let chosen = window.blocks.is_none_or(|b| b[bi]);
        if !chosen || !block.orientable || (plan.field.is_binary() && limit < 1024) {
            continue;
        }
        if plan.deadline.is_some_and(|d| Instant::now() >= d) {
            return None;
        }
        let tail = Tail {
            bi,
            c0,
            end,
            seed,
            effort,
            limit,
        };
        improved |= polish_block(plan, own, &tail, stats);
    }
    Some(improved)
}

/// Base 2: the screen's draws per column within `POLISH_UNITS`
/// (candidates times the projections each is screened on, summed over
/// blocks, columns and the beam), the same for every block, in runs of 64;
/// with fewer than 1024 nothing is polished.
fn screen_limit(plan: &Plan, own: &Scorer, c0: usize, end: usize, effort: f64) -> u64 {
    let width = ((TAIL_BEAM as f64 * effort).round() as usize).max(1) as f64;
    let draws = (SCREEN_DRAWS as f64 * effort).round().max(64.0);
    let projections: f64 = plan
        .blocks
        .iter()
        .filter(|bl| bl.orientable)
        .map(|bl| own.scored_at(&bl.dims, plan.m).len() as f64)
        .sum();
    let units = projections * width * (end - c0) as f64 * draws;
    let scale = (POLISH_UNITS * effort / units.max(1.0)).min(1.0);
    (draws * scale) as u64 / 64 * 64
}

/// One block's polish within one sweep.
struct Tail {
    /// The block.
    bi: usize,
    /// Its first column chosen again.
    c0: usize,
    /// The column after its last (`m` for the tail).
    end: usize,
    /// The sweep's stream.
    seed: u64,
    effort: f64,
    /// Base 2: the screen's draws per column ([`screen_limit`]).
    limit: u64,
}

/// Block `tail.bi`'s last columns chosen again in `own`; `true` when a new
/// tail was kept (the whole net's exact merit, [`Value::polish_cmp`], says
/// it is better).
fn polish_block(plan: &Plan, own: &mut Scorer, tail: &Tail, stats: &mut SolveStats) -> bool {
    let block = &plan.blocks[tail.bi];
    // Every block is placed before the polish; one that is not is left.
    let Some(cur) = block
        .dims
        .iter()
        .map(|&d| own.matrix(d).map(|r| (d, r.clone())))
        .collect::<Option<Vec<(usize, RowMatrix)>>>()
    else {
        return false;
    };
    let lines = plan.lines(own.matrices(), tail.bi);
    let before =
        |a: &(usize, Value), b: &(usize, Value)| a.0.cmp(&b.0).then(a.1.polish_cmp(&b.1)).is_lt();
    let cur_refs: Vec<(usize, &RowMatrix)> = cur.iter().map(|(d, r)| (*d, r)).collect();
    let mut now = (lines.clashes(&cur_refs), own.value());
    let tails: Vec<(usize, Vec<Vec<RowMatrix>>)> = if plan.field.is_binary() {
        vec![(tail.c0, tail_beam(plan, own, &cur, tail, stats))]
    } else {
        // One column at a time, each scored exactly.
        (tail.c0..tail.end)
            .map(|c| {
                (
                    c,
                    column_draws(plan, own, tail.bi, c, tail.seed, tail.effort),
                )
            })
            .collect()
    };
    let mut improved = false;
    for (c, cands) in tails {
        stats.candidates += cands.len() as u64;
        let scored = crate::par::map_in_order(cands, |rows| {
            let mats: Vec<(usize, RowMatrix)> = block.dims.iter().copied().zip(rows).collect();
            let refs: Vec<(usize, &RowMatrix)> = mats.iter().map(|(d, r)| (*d, r)).collect();
            let v = own.evaluate_from(&refs, c + 1);
            let clashes = lines.clashes(&refs);
            (mats, (clashes, v))
        });
        let mut best: Option<Scored> = None;
        for (mats, v) in scored {
            if best.as_ref().is_none_or(|(_, bv)| before(&v, bv)) {
                best = Some((mats, v));
            }
        }
        if let Some((mats, v)) = best
            && before(&v, &now)
        {
            own.commit(&mats);
            now = v;
            stats.improvements += 1;
            improved = true;
        }
    }
    improved
}

/// A block's matrices with the pairs they put on a few lines and their
/// merit.
type Scored = (Vec<(usize, RowMatrix)>, (usize, Value));

/// Other bases: block `bi`'s matrices with column `c` changed by
/// [`add_columns`], for every combination when there are few, else
/// `POLISH_DRAWS` drawn ones, fewer within `POLISH_BUDGET`, none when
/// fewer than 8 would fit.
fn column_draws(
    plan: &Plan,
    scorer: &Scorer,
    bi: usize,
    c: usize,
    seed: u64,
    effort: f64,
) -> Vec<Vec<RowMatrix>> {
    let (field, m) = (plan.field, plan.m);
    let b = u64::from(field.base());
    // Within a work budget (estimated rank-search units, deterministic):
    // a block whose every evaluation is costly is left as it is.
    let per = scorer.cost_estimate(&plan.blocks[bi].dims).max(1.0);
    let draws = ((POLISH_DRAWS as f64 * effort).round() as usize)
        .min((POLISH_BUDGET * effort / per) as usize);
    if draws < 8 {
        return Vec::new();
    }
    let us: Vec<Vec<crate::field::Digit>> = match b.checked_pow(c as u32) {
        Some(space) if space <= draws as u64 => (1..space)
            .map(|mut x| {
                (0..c)
                    .map(|_| {
                        let dgt = (x % b) as crate::field::Digit;
                        x /= b;
                        dgt
                    })
                    .collect()
            })
            .collect(),
        _ => {
            let purpose = Purpose::PolishColumn {
                block: bi,
                column: c,
            };
            let mut rng = ChaCha8Rng::seed_from_u64(stream(seed, purpose));
            (0..draws)
                .map(|_| (0..c).map(|_| field.reduce(rng.next_u64())).collect())
                .collect()
        }
    };
    let dims = &plan.blocks[bi].dims;
    us.iter()
        .map(|u| {
            dims.iter()
                .map(|&d| add_columns(field, m, scorer.matrix(d).expect("placed"), c, u))
                .collect()
        })
        .collect()
}

/// Base 2: block `bi`'s columns `c0..m` chosen again, one column at a
/// time with a beam of `TAIL_BEAM` partial tails. Each candidate column c
/// (every combination of the columns below it, or `SCREEN_DRAWS` of them)
/// is screened at prefix c + 1 alone through the greedy's null-vector
/// forms (one parity per form, no rank search) by [`score::Screen`], and
/// the tails are ranked by their screens summed over their columns
/// (`limit`: the draws per column where there are more). The final beam
/// is returned for the exact score.
fn tail_beam(
    plan: &Plan,
    scorer: &Scorer,
    cur: &[(usize, RowMatrix)],
    tail: &Tail,
    stats: &mut SolveStats,
) -> Vec<Vec<RowMatrix>> {
    let block = &plan.blocks[tail.bi];
    let width = ((TAIL_BEAM as f64 * tail.effort).round() as usize).max(1);
    // (the block's rows, summed screen).
    let mut beam: Vec<(Vec<Vec<u64>>, [f64; 4])> = vec![(
        cur.iter()
            .map(|(_, r)| r.masks(plan.m).into_owned())
            .collect(),
        [0.0; 4],
    )];
    for c in tail.c0..tail.end {
        let scored = scorer.scored_at(&block.dims, c + 1);
        if scored.is_empty() {
            continue;
        }
        let mut children: Vec<(Vec<Vec<u64>>, [f64; 4])> = Vec::new();
        for (pi, (rows, key)) in beam.iter().enumerate() {
            let step = Step {
                c,
                pi,
                width,
                scored: &scored,
            };
            children.extend(tail_children(plan, scorer, tail, &step, rows, key, stats));
        }
        children.sort_by(|a, b| cmp_keys(&a.1, &b.1));
        children.dedup_by(|a, b| a.0 == b.0);
        children.truncate(width);
        beam = children;
    }
    beam.into_iter()
        .map(|(rows, _)| rows.into_iter().map(RowMatrix::Binary).collect())
        .collect()
}

/// One column of the tail beam for one partial tail.
struct Step<'a> {
    /// The column.
    c: usize,
    /// The partial tail's index in the beam.
    pi: usize,
    /// The beam's width.
    width: usize,
    /// The placed projections the block shares at prefix c + 1 (id,
    /// dimensions, weight).
    scored: &'a [(usize, Vec<usize>, f64)],
}

/// The best `step.width` children of the partial tail `rows` (its summed
/// screen `key`) at column `step.c`: candidate columns screened at prefix
/// c + 1 by [`score::Screen`] (the lowest index among equals).
fn tail_children(
    plan: &Plan,
    scorer: &Scorer,
    tail: &Tail,
    step: &Step,
    rows: &[Vec<u64>],
    key: &[f64; 4],
    stats: &mut SolveStats,
) -> Vec<(Vec<Vec<u64>>, [f64; 4])> {
    let (c, block) = (step.c, &plan.blocks[tail.bi]);
    let ids: Vec<usize> = step.scored.iter().map(|x| x.0).collect();
    let internal: Vec<RowMatrix> = rows.iter().map(|r| RowMatrix::Binary(r.clone())).collect();
    let problem = orient::OrientProblem {
        field: plan.field,
        m: plan.m,
        internal: &internal,
        block: &block.dims,
        mats: scorer.matrices(),
        projs: step
            .scored
            .iter()
            .map(|(_, d, w)| (d.clone(), *w))
            .collect(),
        t_weight: scorer.t_weights(),
        windows: Vec::new(),
    };
    let starts = start_strengths(scorer, &block.dims, step, rows, c == tail.c0);
    let cands = tail_candidates(tail, step);
    stats.candidates += cands.len() as u64;
    let screen = scorer.screen_at(c + 1, &ids);
    let keys = problem.score_column(c, &starts, &cands, &|st| screen.key(st));
    let mut order: Vec<usize> = (0..cands.len()).collect();
    let by = |a: &usize, b: &usize| cmp_keys(&keys[*a], &keys[*b]).then(a.cmp(b));
    if order.len() > step.width {
        order.select_nth_unstable_by(step.width, by);
        order.truncate(step.width);
    }
    order.sort_by(by);
    order
        .iter()
        .map(|&i| {
            let mut sum = *key;
            for (x, y) in sum.iter_mut().zip(&keys[i]) {
                *x += y;
            }
            (
                rows.iter().map(|r| add_columns2(r, c, cands[i])).collect(),
                sum,
            )
        })
        .collect()
}

/// The strengths at prefix c of the projections `step.scored`, which
/// column c does not change: kept by the scorer while the tail is
/// `unchanged`, else computed on the partial tail's `rows`.
fn start_strengths(
    scorer: &Scorer,
    block: &[usize],
    step: &Step,
    rows: &[Vec<u64>],
    unchanged: bool,
) -> Vec<usize> {
    let c = step.c;
    step.scored
        .iter()
        .map(|(id, dims, _)| match scorer.strength_of(*id, c) {
            Some(st) if unchanged => st,
            _ => {
                // Every row list holds the m rows of one matrix.
                let m = rows[0].len();
                let held: Vec<std::borrow::Cow<[u64]>> = dims
                    .iter()
                    .map(|d| match block.iter().position(|x| x == d) {
                        Some(j) => std::borrow::Cow::Borrowed(rows[j].as_slice()),
                        None => scorer.matrix(*d).expect("placed").masks(m),
                    })
                    .collect();
                let rs: Vec<&[u64]> = held.iter().map(|x| x.as_ref()).collect();
                crate::verify::tvalue::strength_binary(&rs, c, c, false)
            }
        })
        .collect()
}

/// The changes u of column `step.c` to screen: every combination of the
/// columns below it when they fit `tail.limit`, else runs of 64 that share
/// all but the six low bits (scored 64 at a time), the first run holding
/// the column as it is.
fn tail_candidates(tail: &Tail, step: &Step) -> Vec<u64> {
    let c = step.c;
    if c < 63 && (1u64 << c) <= tail.limit {
        return (0..1u64 << c).collect();
    }
    let mut rng = ChaCha8Rng::seed_from_u64(stream(
        tail.seed,
        Purpose::PolishTail {
            tail: step.pi,
            block: tail.bi,
            column: c,
        },
    ));
    let high = crate::field::bits::low_bits(c) & !63;
    (0..tail.limit.div_ceil(64))
        .flat_map(|r| {
            let base = if r == 0 { 0 } else { rng.next_u64() & high };
            (0..64).map(move |j| base | j)
        })
        .collect()
}

/// Lexicographic order of screen keys.
fn cmp_keys(a: &[f64; 4], b: &[f64; 4]) -> std::cmp::Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne())
        .unwrap_or(std::cmp::Ordering::Equal)
}
