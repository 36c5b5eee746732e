//! Conflicts as a set: when a spec is proved infeasible, a minimal set of
//! its hard conditions that cannot hold together (docs/design.md §2). A
//! deletion filter over the solver's own proofs: in a fixed order of the
//! conditions' content (so the set does not depend on the order of lines),
//! each condition is dropped when the rest are still proved infeasible.
//! A condition kept is one whose dropping left a spec that solved, so every
//! member is necessary; where a check neither solved nor proved within its
//! time, the set is said to be possibly not minimal.

use std::time::{Duration, Instant};

use super::{SolveOptions, solve_in_pool};
use crate::error::Error;
use crate::spec::{Condition, Spec, Structure};

/// Most hard conditions the deletion filter works on: each costs a solve.
const MAX_FILTERED: usize = 64;

/// Time one feasibility check may take.
const CHECK_TIME: Duration = Duration::from_millis(250);

/// Time the whole filter may take; past it the conditions not yet visited
/// stay in the set, which is then said to be possibly not minimal.
const FILTER_TIME: Duration = Duration::from_secs(3);

/// What a feasibility check found.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Verdict {
    Solves,
    Proved,
    Unknown,
}

/// Whether the hard conditions `keep` of `spec` alone hold (`structure`
/// searched), within [`CHECK_TIME`].
fn check(
    spec: &Spec,
    keep: &[usize],
    structure: Structure,
    seed: u64,
    until: Option<Instant>,
) -> Verdict {
    let limit = match until {
        Some(u) => match u.checked_duration_since(Instant::now()) {
            Some(left) if !left.is_zero() => left.min(CHECK_TIME),
            _ => return Verdict::Unknown,
        },
        None => CHECK_TIME,
    };
    let sub = spec.hard_subset(keep, structure);
    let options = SolveOptions {
        seed: Some(seed),
        threads: None,
        time_limit: Some(limit),
        effort: 0.0,
        cap: None,
    };
    match solve_in_pool(&sub, &options, &|_| {}) {
        Ok(_) => Verdict::Solves,
        Err(Error::Infeasible { .. }) => Verdict::Proved,
        Err(_) => Verdict::Unknown,
    }
}

/// A condition's content, the order the filter visits them in.
fn content(c: &Condition) -> (Vec<usize>, usize, usize, usize, String) {
    let mut dims = c.dims.clone();
    dims.sort_unstable();
    (dims, c.t, c.from, c.to, format!("{:?}", c.shapes))
}

/// The error for an infeasible `spec`, with the solver's `reason`: the
/// minimal set of hard conditions that conflict, each by name and line,
/// whether each is shown necessary, and, for a proof over upper-triangular
/// matrices, whether full matrices would do. The search ends after
/// [`FILTER_TIME`], or at `until` (a time limit's end) if that is sooner.
pub(super) fn explain(
    spec: &Spec,
    seed: u64,
    reason: String,
    column: Option<usize>,
    until: Option<Instant>,
) -> Error {
    let conds = spec.conditions();
    let mut order: Vec<usize> = (0..conds.len()).filter(|&i| conds[i].is_hard()).collect();
    if order.len() > MAX_FILTERED {
        return Error::Infeasible {
            reason: format!(
                "{reason} (the {} hard conditions are more than the {MAX_FILTERED} the conflict search narrows down)",
                order.len()
            ),
            column,
            conditions: order
                .iter()
                .map(|&i| super::plan::describe(&conds[i]))
                .collect(),
        };
    }
    order.sort_by_key(|&i| content(&conds[i]));
    let structure = spec.structure();
    let mut set = order.clone();
    let mut all_shown = true;
    let end = Instant::now() + FILTER_TIME;
    let filter_until = Some(until.map_or(end, |u| u.min(end)));
    for &c in &order {
        if filter_until.is_some_and(|u| Instant::now() >= u) {
            all_shown = false;
            break;
        }
        let rest: Vec<usize> = set.iter().copied().filter(|&x| x != c).collect();
        match check(spec, &rest, structure, seed, filter_until) {
            Verdict::Proved => set = rest,
            Verdict::Solves => {}
            Verdict::Unknown => all_shown = false,
        }
    }
    set.sort_unstable();
    let names: Vec<String> = set
        .iter()
        .map(|&i| super::plan::describe(&conds[i]))
        .collect();
    let mut text = reason;
    text += &match (set.len(), all_shown) {
        (1, true) => format!("; {} cannot hold on its own", names[0]),
        (_, true) => format!(
            "; these {} conditions cannot hold together, and each is needed: drop any one and the rest solve: {}",
            set.len(),
            names.join(", ")
        ),
        (_, false) => format!(
            "; these {} conditions cannot hold together (some subsets were neither solved nor proved in time, so the set may not be minimal): {}",
            set.len(),
            names.join(", ")
        ),
    };
    if structure == Structure::UpperTriangular {
        text += &match check(spec, &set, Structure::Full, seed, until) {
            Verdict::Solves => {
                " — the proof holds for upper-triangular (Sobol'-like) matrices only: with `structure = \"full\"` \
                 these conditions solve"
                    .to_string()
            }
            Verdict::Proved => " — with `structure = \"full\"` too".to_string(),
            Verdict::Unknown => format!(
                " — the proof holds for upper-triangular matrices; `structure = \"full\"` may solve (not decided within {} ms)",
                CHECK_TIME.as_millis()
            ),
        };
    }
    Error::Infeasible {
        reason: text,
        column,
        conditions: names,
    }
}
