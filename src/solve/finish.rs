//! Finish (docs/design.md §2, passes 7 and 8): the Sobol' floor, the
//! matrices assembled, checked by the independent checker, and the
//! warnings.

use std::time::Instant;

use super::construct::{Internals, sobol_fits};
use super::explore::{Explored, all_clashes, ranks_before};
use super::plan::{Plan, describe};
use super::polish::polish;
use super::score::{BaselineCells, Scorer};
use super::{Solution, SolveStats, Warning};
use crate::error::{Error, Result};
use crate::net::RowMatrix;
use crate::net::{DigitalNet, GenMatrix};
use crate::spec::Spec;
use crate::verify::spec_check::check_spec;

/// What the floor starts from: every dimension's own Joe–Kuo matrix, and
/// Sobol's cells where the spec names no baseline (the polish's judge).
pub(super) struct Floor<'a> {
    pub own_sobol: Option<&'a [(usize, RowMatrix)]>,
    pub sobol_cells: Option<&'a BaselineCells>,
    pub seed: u64,
    pub effort: f64,
}

/// The floor: where Joe–Kuo Sobol' itself meets every hard condition
/// (every block with conditions has its Sobol' start, and no dimension
/// was reduced), the result is nowhere worse than Sobol' in any scored
/// (order, prefix) cell's max and sum. Sobol' is polished here (its
/// blocks' last columns chosen again, never above Sobol' in a cell, so
/// better or equal on the merit), before the search, so that a time
/// limit the search fills never leaves Sobol' unpolished; [`floor_pick`]
/// then takes it wherever the search's net is above Sobol' in some cell,
/// or is not better on the merit. `None` where there is no floor.
pub(super) fn polished_sobol(
    plan: &Plan,
    base: &Scorer,
    internals: &[Internals],
    floor: &Floor,
    optimise: bool,
    stats: &mut SolveStats,
) -> Option<Explored> {
    let meets = sobol_fits(plan.spec, plan.spec.n_dims())
        && plan.fixed.iter().all(Option::is_none)
        && plan
            .blocks
            .iter()
            .zip(internals)
            .all(|(b, own)| b.hard.is_empty() || own.sobol.is_some());
    let (true, true, Some(rows)) = (optimise, meets, floor.own_sobol) else {
        return None;
    };
    stats.sobol_floor = floor.sobol_cells.is_some() || base.has_baseline();
    let mut sobol = base.clone();
    sobol.commit(rows);
    sobol.rank_cell_tops();
    polish(
        plan,
        &mut sobol,
        floor.sobol_cells,
        floor.seed,
        floor.effort,
        stats,
    );
    let value = (all_clashes(plan, &sobol), sobol.value());
    Some(Explored {
        scorer: sobol,
        value,
        cut: None,
    })
}

/// The search's net `found` or the polished Sobol' of [`polished_sobol`]:
/// Sobol' wherever `found` is above Sobol' in some cell (judged against
/// Sobol's cells here when the spec names no baseline, whose values put
/// the excess first), or ranks after it.
pub(super) fn floor_pick(floor: &Floor, polished: Option<Explored>, found: Explored) -> Explored {
    let Some(mut polished) = polished else {
        return found;
    };
    let above = floor.sobol_cells.is_some_and(|cells| {
        let mut judged = found.scorer.clone();
        judged.set_baseline_cells(cells);
        judged.value().excess > 0.0
    });
    if above || ranks_before(&polished.value, &found.value) {
        polished.cut = found.cut;
        polished
    } else {
        found
    }
}

/// The net assembled from the given matrices and the evaluator's, with
/// the spec's rows, checked by the independent checker; a net that fails
/// it is an internal error, never an output.
pub(super) fn finish(
    plan: &Plan,
    found: Explored,
    internals: &[Internals],
    mut warnings: Vec<Warning>,
    mut stats: SolveStats,
    start: Instant,
    deadline: Option<Instant>,
) -> Result<Solution> {
    let spec = plan.spec;
    let mut mats: Vec<GenMatrix> = Vec::with_capacity(spec.n_dims());
    for (d, f) in plan.fixed.iter().enumerate() {
        let c = match (f, found.scorer.matrix(d)) {
            (Some(f), _) => f.clone(),
            (None, Some(r)) => r.to_matrix(plan.field, plan.m)?,
            (None, None) => {
                return Err(Error::Internal(format!(
                    "dimension {d} is in no block; please report this spec"
                )));
            }
        };
        mats.push(c.with_rows(spec.n_rows())?);
    }
    let net = DigitalNet::new(mats)?;
    let report = check_spec(&net, spec, None)?;
    if let Some(f) = report.fixed.iter().find(|f| !f.ok) {
        return Err(Error::Internal(format!(
            "the solver changed the given matrix of dimension {} on the independent check; please report this spec",
            f.dim
        )));
    }
    if let Some(bad) = report.conditions.iter().find(|c| c.hard && !c.ok) {
        return Err(Error::Internal(format!(
            "the solver's matrices fail `{}` at prefix sizes {:?} on the independent check; please report this spec",
            bad.name, bad.failed_at
        )));
    }
    warnings.extend(degeneracy_warnings(&net, spec, plan, internals, deadline));
    stats.seconds = start.elapsed().as_secs_f64();
    Ok(Solution {
        net,
        report,
        stats,
        cut: found.cut,
        warnings,
        directions: None,
    })
}

/// Joe–Kuo Sobol' in the spec's layout (spec dimension d = Sobol'
/// dimension d, m columns and rows), the net a spec's results are judged
/// beside, where it has one: base 2, m <= 64, at most the table's
/// dimensions. (Whether the solver may start from it asks more:
/// `construct::sobol_fits`.)
pub(super) fn sobol_counterpart(spec: &Spec) -> Result<Option<DigitalNet>> {
    let table = crate::JoeKuoTable::embedded();
    if !spec.field().is_binary() || spec.m() > 64 || spec.n_dims() > table.n_dims() {
        return Ok(None);
    }
    let all: Vec<usize> = (0..spec.n_dims()).collect();
    DigitalNet::sobol(table, &all, spec.m(), spec.m()).map(Some)
}

/// The projections of order 2 to 4 of `spec`'s scored dimensions whose t
/// at some prefix is more than 2 above Joe–Kuo Sobol's with the same
/// layout, by the verifier, worst first — what `genmat solve` warns of.
/// Empty where Sobol' does not fit (another base, more dimensions or
/// columns than the table) or past
/// [`FAR_ABOVE_MAX_DIMS`](crate::verify::compare::FAR_ABOVE_MAX_DIMS)
/// scored dimensions. It costs about as much as the t-values of every
/// such projection of both nets at every prefix, so `solve` leaves it to
/// the caller.
///
/// # Errors
/// When `net` has fewer dimensions or columns than `spec`.
pub fn far_above_sobol(
    spec: &Spec,
    net: &DigitalNet,
) -> Result<Vec<crate::verify::compare::Regression>> {
    let dims: Vec<usize> = match spec.merit() {
        Some(mr) => mr.dims().to_vec(),
        None => (0..spec.n_dims()).collect(),
    };
    if dims.len() > crate::verify::compare::FAR_ABOVE_MAX_DIMS {
        return Ok(Vec::new());
    }
    let Some(sobol) = sobol_counterpart(spec)? else {
        return Ok(Vec::new());
    };
    let mine = net.with_cols(spec.m())?;
    crate::verify::compare::far_above(&mine, &sobol, &dims, 4, 2, spec.m(), None)
}

fn degeneracy_warnings(
    net: &DigitalNet,
    spec: &Spec,
    plan: &Plan,
    internals: &[Internals],
    deadline: Option<Instant>,
) -> Vec<Warning> {
    let dims: Vec<usize> = (0..net.n_dims()).collect();
    let checked = crate::verify::degenerate::pairs_until(net, &dims, deadline);
    let cut = (checked.checked < checked.total).then(|| {
        Warning::of_the_solve(format!(
            "the time limit ended the check for degenerate pairs after {} of its {} pairs; `genmat verify` checks them all",
            checked.checked, checked.total
        ))
    });
    checked
        .found
        .into_iter()
        .map(|d| {
            let p = d.dims;
            // Forced: both in one block whose internal solutions were all
            // alike there (searches from different streams found the same
            // matrices up to the common right factor), so the hard
            // conditions leave no choice.
            let forced_by = plan.blocks.iter().enumerate().find_map(|(bi, bl)| {
                let (ia, ib) = (
                    bl.dims.iter().position(|&x| x == p[0])?,
                    bl.dims.iter().position(|&x| x == p[1])?,
                );
                let sols = &internals[bi].sols;
                let alike = sols.len() >= 2
                    && sols
                        .iter()
                        .all(|x| x[ia] == sols[0][ia] && x[ib] == sols[0][ib]);
                alike.then(|| {
                    bl.hard
                        .iter()
                        .filter(|(_, c)| c.dims.contains(&p[0]) || c.dims.contains(&p[1]))
                        .map(|(_, c)| describe(c))
                        .collect::<Vec<_>>()
                })
            });
            let mut message = crate::verify::degenerate::describe(
                &d,
                spec.field().base() as usize,
                Some(spec.dim_names()),
            );
            if let Some(f) = &forced_by {
                message += &format!("; forced by the hard conditions {}", f.join(", "));
            }
            Warning {
                dims: p.to_vec(),
                prefixes: d.prefixes,
                forced_by,
                message,
            }
        })
        .chain(cut)
        .collect()
}
