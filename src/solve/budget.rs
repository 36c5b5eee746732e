//! The budget of a solve: what the effort buys in each pass, and the
//! deadline that may cut it. Every count here is deterministic (the answer
//! depends on the seed alone); only the deadline depends on time.

use std::time::Instant;

use super::SolveOptions;
use super::plan::Block;
use super::score::Scorer;

/// How much work each pass may do.
#[derive(Clone, Copy, Debug)]
pub(super) struct Budget {
    /// Where the time limit or the cap ends the search.
    pub deadline: Option<Instant>,
    /// A time limit was given: the anytime mode (passes until no pass
    /// improves, then fresh rounds while time remains). Without one the
    /// passes are the planned ones, and only a cap may cut them.
    pub anytime: bool,
    /// The options' effort, at least 0.
    pub effort: f64,
    /// Whether the merit is optimised at all (something is scored and the
    /// effort is positive).
    pub optimise: bool,
}

/// Work units (estimated rank-search steps, [`Scorer::cost_estimate`]) one
/// block's candidates may cost per pass at effort 1.
const ORIENT_UNITS: f64 = 1.5e7;

impl Budget {
    /// The deadline `reserve` before the time limit (the work the solve
    /// does after its search), or at the cap.
    pub(super) fn new(
        options: &SolveOptions,
        start: Instant,
        scorer: &Scorer,
        reserve: std::time::Duration,
    ) -> Budget {
        let effort = options.effort.max(0.0);
        let deadline = match options.time_limit {
            Some(t) => Some(start + t.saturating_sub(reserve)),
            None => options.cap.map(|t| start + t),
        };
        Budget {
            deadline,
            anytime: options.time_limit.is_some(),
            effort,
            optimise: !scorer.is_empty() && effort > 0.0,
        }
    }

    /// `n` scaled by the effort, at least 1.
    pub(super) fn scale(&self, n: f64) -> usize {
        ((n * self.effort).round() as usize).max(1)
    }

    /// Whether the deadline has passed.
    pub(super) fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Internal solutions wanted per block.
    pub(super) fn n_internal(&self) -> usize {
        if self.optimise {
            self.scale(3.0).min(8)
        } else {
            1
        }
    }

    /// Improvement passes without a time limit.
    pub(super) fn planned_passes(&self) -> usize {
        if self.optimise {
            super::planned_passes(self.effort)
        } else {
            0
        }
    }

    /// Orientations per block and pass: as many as `ORIENT_UNITS` pays for
    /// at the block's cost, within 4 and 32 (scaled by the effort).
    pub(super) fn n_orient_for(&self, scorer: &Scorer, block: &Block) -> usize {
        let most = if self.optimise { self.scale(32.0) } else { 1 };
        let per = scorer.cost_estimate(&block.dims).max(1.0);
        let units = ORIENT_UNITS * self.effort.max(0.05);
        ((units / per) as usize).clamp(4.min(most), most)
    }
}

/// What a random stream is for. Every draw of a solve comes from the
/// stream of one purpose, derived from the seed of the level above it (the
/// spec's seed, a round's, a sweep's), and no two purposes of one level
/// share a stream. One pair shares words across levels: internal solution
/// j of a block (from the spec's seed) and its placement orientation j of
/// internal solution 0 (from round 0's seed, which is the spec's), kept
/// so that outputs stay as they were (see [`Purpose::words`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Purpose {
    /// Round `r` of placement and improvement (round 0 uses the seed
    /// itself): from the spec's seed.
    Round(usize),
    /// Internal solution `index` of a block: from the spec's seed.
    Internal { block: usize, index: usize },
    /// A block's first orientation (a random one in bases > 2): from the
    /// round's seed.
    Start { block: usize },
    /// The greedy orientation of a block in pass `pass` (0: placement),
    /// `variant` 1 for the commuting one at placement: from the round's
    /// seed.
    Greedy {
        pass: usize,
        block: usize,
        variant: usize,
    },
    /// Fresh or perturbed orientation `index` (below 2^16) of a block in
    /// pass `pass` (0: placement, for internal solution `internal`; 0 in
    /// the improvement passes): from the round's seed.
    Orientation {
        pass: usize,
        block: usize,
        internal: usize,
        index: usize,
    },
    /// A further internal solution of a block in improvement pass `pass`:
    /// from the round's seed.
    Extra { pass: usize, block: usize },
    /// Sweep `sweep` of the polish: from the round's seed.
    Sweep(usize),
    /// The polish's repair `round` of the cells above the rule at prefix
    /// size `prefix`, out of the tail's reach: from the round's seed.
    Repair { prefix: usize, round: usize },
    /// Other bases: the polish's draws for a block's column: from the
    /// sweep's stream.
    PolishColumn { block: usize, column: usize },
    /// Base 2: the polish's draws for partial tail `tail` (below the beam
    /// width, at most 64) of a block's column (at least 1): from the
    /// sweep's stream.
    PolishTail {
        tail: usize,
        block: usize,
        column: usize,
    },
}

/// The polish's words lie at the top of the range, far above any pass.
const SWEEP_WORD: u64 = u64::MAX - 2;
const COLUMN_WORD: u64 = u64::MAX;
/// Tail t takes `TAIL_WORD - t`; with a column of at least 1 it cannot be
/// a sweep's words (whose last is 0).
const TAIL_WORD: u64 = u64::MAX - 1;
/// Within a pass, the third word tells the purposes apart: orientations
/// below 2^20 (`internal << 16 | index`), the start at 2^20, the greedy at
/// 2^22 (+ variant), further internal solutions at 2^24.
const START_WORD: u64 = 1 << 20;
const GREEDY_WORD: u64 = 1 << 22;
const EXTRA_WORD: u64 = 1 << 24;

impl Purpose {
    /// The words the stream mixes: (level word, block, purpose word).
    /// Their values are the ones the solver has drawn from since its merit
    /// search began, so a run without a time limit gives the nets it gave
    /// (any fresh assignment tried moved `default.toml` off the scene rule
    /// at one cell: BENCHMARKS.md, "The solver in parts").
    fn words(self) -> [u64; 3] {
        let w = |x: usize| x as u64;
        match self {
            // Mixed with a fourth word (see `stream`): no other purpose's.
            Purpose::Round(r) => [w(r), 0, 0],
            Purpose::Internal { block, index } => [0, w(block), w(index)],
            Purpose::Start { block } => [0, w(block), START_WORD],
            Purpose::Greedy {
                pass,
                block,
                variant,
            } => [w(pass), w(block), GREEDY_WORD + w(variant)],
            Purpose::Orientation {
                pass,
                block,
                internal,
                index,
            } => [w(pass), w(block), (w(internal) << 16) + w(index)],
            Purpose::Extra { pass, block } => [w(pass), w(block), EXTRA_WORD],
            Purpose::Sweep(s) => [SWEEP_WORD, w(s), 0],
            Purpose::Repair { prefix, round } => [SWEEP_WORD, w(prefix), 1 + w(round)],
            Purpose::PolishColumn { block, column } => [COLUMN_WORD, w(block), w(column)],
            Purpose::PolishTail {
                tail,
                block,
                column,
            } => [TAIL_WORD - w(tail), w(block), w(column)],
        }
    }
}

/// The stream of `purpose` under `seed`: SplitMix64's mixer over the
/// seed and the purpose's words; a round's seed gets one more word, so it
/// is no stream of the passes or the polish (before, round 2's seed was
/// the first polish sweep's).
pub(super) fn stream(seed: u64, purpose: Purpose) -> u64 {
    let mut x = seed ^ 0x9e37_79b9_7f4a_7c15;
    let round = matches!(purpose, Purpose::Round(_)).then_some(0x5244_4e44);
    for v in purpose.words().into_iter().chain(round) {
        x = (x ^ v).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x ^= x >> 31;
    }
    x
}
