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
    /// Where the time limit ends the search.
    pub deadline: Option<Instant>,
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
    pub(super) fn new(options: &SolveOptions, start: Instant, scorer: &Scorer) -> Budget {
        let effort = options.effort.max(0.0);
        Budget {
            deadline: options.time_limit.map(|t| start + t),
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
        if self.optimise { self.scale(2.0) } else { 0 }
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

/// The stream of candidate `i` of block `b` in pass `pass`.
pub(super) fn stream(seed: u64, pass: usize, b: usize, i: usize) -> u64 {
    let mut x = seed ^ 0x9e37_79b9_7f4a_7c15;
    for v in [pass as u64, b as u64, i as u64] {
        x = (x ^ v).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x ^= x >> 31;
    }
    x
}
