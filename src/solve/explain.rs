//! The price of every ask (`genmat explain`): for each hard condition of
//! a spec, the merit of the spec as written, with that condition dropped
//! and with its t raised by one, each solved and measured by the verifier
//! (`verify::merit`), beside whether Joe–Kuo Sobol' with the same layout
//! already meets it.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{SolveOptions, solve_in_pool};
use crate::error::{Error, Result};
use crate::net::{DigitalNet, JoeKuoTable};
use crate::spec::{Condition, Spec};
use crate::verify::merit::MeritReport;
use crate::verify::spec_check::{check_condition, check_spec};

/// How one variant of the spec came out.
#[derive(Clone, Debug, PartialEq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// Solved; its merit follows.
    Solved,
    /// Proved infeasible.
    Infeasible,
    /// The time limit ended it before every hard condition was met.
    TimeLimit,
}

/// The merit of one variant at the final size, as the verifier measures it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct VariantMerit {
    /// How it came out.
    pub outcome: Outcome,
    /// Per scored order: (max t, sum of t) at the merit's last prefix.
    pub final_size: BTreeMap<usize, (usize, usize)>,
    /// The largest ratio, over the scored orders and prefixes, of this
    /// net's sum of t to Joe–Kuo Sobol's (where Sobol' fits the spec).
    pub worst_prefix_ratio: Option<f64>,
    /// The merit's two terms, smaller better.
    pub primary: f64,
    /// The tie-break.
    pub secondary: f64,
}

/// One hard condition and what it costs.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Ask {
    /// Its index among the spec's conditions.
    pub condition: usize,
    /// Its name, as reports give it.
    pub name: String,
    /// Where it was written.
    pub line: Option<usize>,
    /// Its dimensions.
    pub dims: Vec<usize>,
    /// What it asks, in a few words (`t <= 0 at k = 1..16`).
    pub asks: String,
    /// Whether Joe–Kuo Sobol' with the spec's layout meets it (`None`
    /// where Sobol' does not fit: another base, or more dimensions or
    /// columns than the table has).
    pub sobol_meets: Option<bool>,
    /// The spec without it.
    pub dropped: VariantMerit,
    /// The spec with its t raised by one (`None` where that would ask
    /// nothing at any of its prefixes).
    pub loosened: Option<VariantMerit>,
}

/// What `explain` found.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Explanation {
    /// The spec as written.
    pub as_written: VariantMerit,
    /// Every hard condition, most bought by dropping it first.
    pub asks: Vec<Ask>,
    /// A sentence naming the asks that cost most and the ones that cost
    /// nothing.
    pub summary: String,
}

/// The variants solved: the spec as written, then per hard condition the
/// spec without it and, where it asks something still, with its t + 1.
fn variants(spec: &Spec) -> Vec<(Option<usize>, Spec)> {
    let conds = spec.conditions();
    let mut out = vec![(None, spec.clone())];
    for (i, c) in conds.iter().enumerate().filter(|(_, c)| c.is_hard()) {
        let mut rest: Vec<Condition> = conds.to_vec();
        rest.remove(i);
        out.push((Some(i), spec.with_conditions(rest)));
        if c.t + 1 < c.to {
            let mut looser: Vec<Condition> = conds.to_vec();
            looser[i].t += 1;
            looser[i].from = looser[i].from.max(looser[i].t + 1);
            out.push((Some(i), spec.with_conditions(looser)));
        }
    }
    out
}

/// The verifier's merit of a solve's outcome, beside Sobol's per prefix.
fn measured(
    spec: &Spec,
    result: Result<super::Solution>,
    sobol: Option<&MeritReport>,
) -> Result<VariantMerit> {
    let sol = match result {
        Ok(s) => s,
        Err(Error::Infeasible { .. }) => return Ok(unsolved(Outcome::Infeasible)),
        Err(Error::TimeLimit { .. }) => return Ok(unsolved(Outcome::TimeLimit)),
        Err(e) => return Err(e),
    };
    let report = check_spec(&sol.net, spec, None)?;
    let Some(merit) = report.merit else {
        return Ok(VariantMerit {
            outcome: Outcome::Solved,
            final_size: BTreeMap::new(),
            worst_prefix_ratio: None,
            primary: 0.0,
            secondary: 0.0,
        });
    };
    let final_size = merit
        .by_order
        .iter()
        .map(|(&q, o)| {
            (
                q,
                (*o.max.last().unwrap_or(&0), *o.sum.last().unwrap_or(&0)),
            )
        })
        .collect();
    let worst_prefix_ratio = sobol.map(|s| {
        merit
            .by_order
            .iter()
            .flat_map(|(q, o)| {
                let base = &s.by_order[q];
                o.sum
                    .iter()
                    .zip(&base.sum)
                    .filter(|(_, b)| **b > 0)
                    .map(|(&a, &b)| a as f64 / b as f64)
                    .collect::<Vec<_>>()
            })
            .fold(0.0, f64::max)
    });
    Ok(VariantMerit {
        outcome: Outcome::Solved,
        final_size,
        worst_prefix_ratio,
        primary: merit.primary,
        secondary: merit.secondary,
    })
}

fn unsolved(outcome: Outcome) -> VariantMerit {
    VariantMerit {
        outcome,
        final_size: BTreeMap::new(),
        worst_prefix_ratio: None,
        primary: f64::INFINITY,
        secondary: f64::INFINITY,
    }
}

/// Joe–Kuo Sobol' with the spec's layout (spec dimension d = Sobol'
/// dimension d), where it fits.
fn sobol_of(spec: &Spec) -> Option<DigitalNet> {
    let table = JoeKuoTable::embedded();
    (spec.field().is_binary() && spec.n_dims() <= table.n_dims() && spec.m() <= 64)
        .then(|| {
            DigitalNet::sobol(
                table,
                &(0..spec.n_dims()).collect::<Vec<_>>(),
                spec.m(),
                spec.m(),
            )
            .ok()
        })
        .flatten()
}

/// What a condition asks, in a few words.
fn asks(c: &Condition) -> String {
    let shapes = match c.shapes {
        crate::spec::ShapeFilter::All => String::new(),
        other => format!(", {other:?} shapes").to_lowercase(),
    };
    format!("t <= {} at k = {}..{}{shapes}", c.t, c.from, c.to)
}

/// Explain `spec`: every variant solved with `options` (in parallel on
/// the rayon pool, each deterministic for the seed), measured by the
/// verifier.
///
/// # Errors
/// A variant's input or internal error; [`Error::Infeasible`] or
/// [`Error::TimeLimit`] when the spec as written does not solve (its
/// conflicts are what `solve` names).
pub fn explain(spec: &Spec, options: &SolveOptions) -> Result<Explanation> {
    options.validate()?;
    crate::par::with_threads(options.threads, || explain_in_pool(spec, options))?
}

fn explain_in_pool(spec: &Spec, options: &SolveOptions) -> Result<Explanation> {
    let sobol = sobol_of(spec);
    let sobol_merit = match (&sobol, spec.merit()) {
        (Some(net), Some(mr)) => Some(crate::verify::merit::merit_report(net, mr, 0.0, None)?),
        _ => None,
    };
    let jobs = variants(spec);
    let results: Vec<(Option<usize>, Result<VariantMerit>)> =
        crate::par::map_in_order(jobs, |(i, variant)| {
            let solved = solve_in_pool(&variant, options, &|_| {});
            (i, measured(&variant, solved, sobol_merit.as_ref()))
        });
    let mut results = results.into_iter();
    let (_, first) = results.next().expect("the spec as written");
    let as_written = first?;
    if as_written.outcome != Outcome::Solved {
        // The spec itself: `solve` says why, naming its conflicts.
        return Err(super::solve(spec, options, &|_| {})
            .err()
            .unwrap_or_else(|| {
                Error::Internal("explain: the spec solved once and not again".into())
            }));
    }
    let conds = spec.conditions();
    let mut asks_out: Vec<Ask> = Vec::new();
    for (i, r) in results {
        let i = i.expect("a condition's variant");
        let merit = r?;
        match asks_out.last_mut() {
            Some(a) if a.condition == i => a.loosened = Some(merit),
            _ => {
                let c = &conds[i];
                asks_out.push(Ask {
                    condition: i,
                    name: c.name.clone(),
                    line: c.line,
                    dims: c.dims.clone(),
                    asks: asks(c),
                    sobol_meets: sobol.as_ref().map(|net| check_condition(net, c).ok),
                    dropped: merit,
                    loosened: None,
                });
            }
        }
    }
    // Most bought by dropping it first (the dropped variant's merit, best
    // first), then in the spec's order.
    asks_out.sort_by(|a, b| {
        a.dropped
            .primary
            .total_cmp(&b.dropped.primary)
            .then(a.dropped.secondary.total_cmp(&b.dropped.secondary))
            .then(a.condition.cmp(&b.condition))
    });
    let summary = summary(&as_written, &asks_out);
    Ok(Explanation {
        as_written,
        asks: asks_out,
        summary,
    })
}

/// The closing sentence: what dropping the ask that buys most changes at
/// the final size, and which asks cost nothing measurable (dropping them
/// does not improve the merit) or are met by Sobol' anyway. Differences
/// of a few units are the search's own noise: every variant is a new
/// search.
fn summary(base: &VariantMerit, asks: &[Ask]) -> String {
    // Better than the spec as written, lexicographically (as the merit
    // compares).
    let better = |v: &VariantMerit| {
        let first = v.primary < base.primary - 1e-9;
        let tie = (v.primary - base.primary).abs() <= 1e-9 && v.secondary < base.secondary - 1e-9;
        v.outcome == Outcome::Solved && (first || tie)
    };
    let costly: Vec<&Ask> = asks.iter().filter(|a| better(&a.dropped)).collect();
    let mut out = match costly.first() {
        Some(a) => {
            let changes: Vec<String> = base
                .final_size
                .iter()
                .filter_map(|(q, &(max, sum))| {
                    let &(m2, s2) = a.dropped.final_size.get(q)?;
                    Some(format!("order {q} max {max} -> {m2}, sum {sum} -> {s2}"))
                })
                .collect();
            format!(
                "Dropping {} buys most on the merit ({} at the final size); {} of {} asks cost something",
                name_of(a),
                changes.join("; "),
                costly.len(),
                asks.len()
            )
        }
        None => "No ask costs anything measurable on the merit".to_string(),
    };
    let free: Vec<String> = asks
        .iter()
        .filter(|a| !better(&a.dropped))
        .map(name_of)
        .collect();
    if !free.is_empty() {
        out += &format!("; dropping these buys nothing: {}", free.join(", "));
    }
    let met: Vec<String> = asks
        .iter()
        .filter(|a| a.sobol_meets == Some(true))
        .map(name_of)
        .collect();
    if !met.is_empty() {
        out += &format!("; Joe–Kuo Sobol' meets {} as it is", met.join(", "));
    }
    out + "."
}

fn name_of(a: &Ask) -> String {
    match a.line {
        Some(l) => format!("`{}` (line {l})", a.name),
        None => format!("`{}`", a.name),
    }
}
