//! The price of every ask (`genmat explain`): for each hard condition of
//! a spec, the merit of the spec as written, with that condition dropped
//! and with its t raised by one, each solved and measured by the verifier
//! (`verify::merit`), beside whether Joe–Kuo Sobol' with the same layout
//! already meets it; with a study (`genmat report`'s cases), each variant's
//! Owen-scrambled RMSE against Owen-scrambled Sobol' on its integrands.

use std::collections::BTreeMap;

use serde::Serialize;

use super::{SolveOptions, solve_in_pool};
use crate::error::{Error, Result};
use crate::eval::samplers::NetSampler;
use crate::eval::{IntegrandKind, SceneDims, Study, case_rmse, cases};
use crate::net::DigitalNet;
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
    /// With a study: per case, the Owen-scrambled RMSE against
    /// Owen-scrambled Sobol's (empty without one).
    pub errors: Vec<ErrorRatio>,
    /// With a study: the geometric mean of `errors`' ratios.
    pub error_ratio: Option<f64>,
    /// The spec as written's net stands for this variant: every variant
    /// asks less than the spec, so that net meets its hard conditions, and
    /// it was better on the variant's merit than the variant's own search
    /// (or that search found no net). Dropping or loosening an ask never
    /// shows a cost the search alone made.
    pub as_written_net: bool,
}

/// One case of the study: the geometric mean over the study's N of the
/// variant's RMSE over Owen-scrambled Sobol's, both Owen-scrambled with
/// the same replicate seeds.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ErrorRatio {
    /// The integrand's name.
    pub integrand: String,
    /// Its dimensions.
    pub dims: usize,
    /// The ratio (below 1: better than Sobol').
    pub ratio: f64,
}

/// Differences of error ratios below this fraction are called noise in
/// the summary: each variant is a new search, and 8 to 24 scrambles per N
/// leave RMSE estimates a few percent apart.
pub const ERROR_NOISE: f64 = 0.02;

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
    /// With a study: the N range measured (log2), cut to the spec's m.
    pub study_log2_n: Option<(u32, u32)>,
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

/// The study fitted to `spec`: N cut to its m (and Sobol's 32 columns),
/// the scene read where the spec names its dimensions (else where the
/// study says), every case within the spec's dimensions.
///
/// # Errors
/// [`Error::Input`] for a case that needs more dimensions than the spec
/// (or Sobol's 64) has, or an N range past the spec's m.
pub fn fit_study(spec: &Spec, study: &Study) -> Result<Study> {
    let mut s = study.clone();
    let hi = (*study.log2_n.end()).min(spec.m().min(32) as u32);
    if hi < *study.log2_n.start() {
        return Err(Error::invalid(format!(
            "the study's N starts at 2^{}, past the spec's 2^{} points",
            study.log2_n.start(),
            spec.m()
        )));
    }
    s.log2_n = *study.log2_n.start()..=hi;
    if study.integrands.contains(&IntegrandKind::Scene) {
        s.scene = match SceneDims::by_names(spec.dim_names()) {
            Ok(at) => at,
            Err(_) => study.scene,
        };
    }
    let limit = spec.n_dims().min(crate::eval::samplers::SOBOL_DIMS);
    if let Some((kind, d)) = cases(&s).into_iter().find(|&(_, d)| d > limit) {
        return Err(Error::invalid(format!(
            "the study's {} integrand needs {d} dimensions; the spec has {}",
            kind.name(),
            spec.n_dims()
        )));
    }
    Ok(s)
}

/// The RMSE of `net`, Owen-scrambled, on every case of `study`, per N.
fn study_rmse(net: &DigitalNet, study: &Study) -> Result<Vec<Vec<f64>>> {
    let sampler = NetSampler::owen("variant", net.clone());
    cases(study)
        .into_iter()
        .map(|(kind, d)| case_rmse(&sampler, kind, d, study))
        .collect()
}

/// Per case, the geometric mean over N of `rmse` over `base`, and the
/// geometric mean of those.
fn ratios(study: &Study, rmse: &[Vec<f64>], base: &[Vec<f64>]) -> (Vec<ErrorRatio>, f64) {
    let per: Vec<ErrorRatio> = cases(study)
        .into_iter()
        .zip(rmse.iter().zip(base))
        .map(|((kind, d), (r, b))| {
            let logs: Vec<f64> = r
                .iter()
                .zip(b)
                .filter(|(x, y)| **x > 0.0 && **y > 0.0)
                .map(|(x, y)| (x / y).ln())
                .collect();
            let ratio = if logs.is_empty() {
                1.0
            } else {
                (logs.iter().sum::<f64>() / logs.len() as f64).exp()
            };
            ErrorRatio {
                integrand: kind.name().to_string(),
                dims: d,
                ratio,
            }
        })
        .collect();
    let overall = (per.iter().map(|e| e.ratio.ln()).sum::<f64>() / per.len().max(1) as f64).exp();
    (per, overall)
}

/// The verifier's merit of a solve's outcome, beside Sobol's per prefix;
/// with a study, its error beside Owen-Sobol's `base`.
fn measured(
    spec: &Spec,
    result: Result<super::Solution>,
    sobol: Option<&MeritReport>,
    study: Option<(&Study, &[Vec<f64>])>,
) -> Result<VariantMerit> {
    let sol = match result {
        Ok(s) => s,
        Err(Error::Infeasible { .. }) => return Ok(unsolved(Outcome::Infeasible)),
        Err(Error::TimeLimit { .. }) => return Ok(unsolved(Outcome::TimeLimit)),
        Err(e) => return Err(e),
    };
    let errors = match study {
        Some((st, base)) => {
            let (per, all) = ratios(st, &study_rmse(&sol.net, st)?, base);
            (per, Some(all))
        }
        None => (Vec::new(), None),
    };
    measure_net(spec, &sol.net, sobol, errors)
}

/// The verifier's merit of `net` on `spec`, with its study errors given.
fn measure_net(
    spec: &Spec,
    net: &DigitalNet,
    sobol: Option<&MeritReport>,
    (errors, error_ratio): (Vec<ErrorRatio>, Option<f64>),
) -> Result<VariantMerit> {
    let report = check_spec(net, spec, None)?;
    let Some(merit) = report.merit else {
        return Ok(VariantMerit {
            outcome: Outcome::Solved,
            final_size: BTreeMap::new(),
            worst_prefix_ratio: None,
            primary: 0.0,
            secondary: 0.0,
            errors,
            error_ratio,
            as_written_net: false,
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
        errors,
        error_ratio,
        as_written_net: false,
    })
}

/// Whether `net` is above Joe–Kuo Sobol' (`sobol`, the spec's layout) in
/// some weighted cell of `spec`'s merit (an order's max or plain sum of t
/// at a scored prefix), by the verifier's excess, the one `baseline =
/// "sobol"` reports and the solver's floor judges by. `known`: Sobol's
/// report on this merit where it was computed already.
fn above_sobol(
    spec: &Spec,
    net: &DigitalNet,
    sobol: Option<&DigitalNet>,
    known: Option<&MeritReport>,
) -> Result<bool> {
    use crate::verify::merit::{excess_over, merit_report};
    let (Some(mr), Some(sobol)) = (spec.merit(), sobol) else {
        return Ok(false);
    };
    let ours = merit_report(net, mr, 0.0, None)?;
    let computed;
    let base = match known {
        Some(b) => b,
        None => {
            computed = merit_report(sobol, mr, 0.0, None)?;
            &computed
        }
    };
    Ok(excess_over(&ours, base) > 0.0)
}

/// The spec as written's net and merit, which may stand in for a variant's.
struct Written<'a> {
    spec: &'a Spec,
    /// `None` when the spec as written did not solve.
    net: Option<&'a DigitalNet>,
    merit: &'a VariantMerit,
    sobol: Option<&'a DigitalNet>,
    sobol_merit: Option<&'a MeritReport>,
}

impl Written<'_> {
    /// `variant`'s merit: its own net's (`own`), or the written net's where
    /// that meets the variant and is better ([`better_of`]). `floor_held`:
    /// the Sobol' floor held the variant's own net.
    fn against(&self, variant: &Spec, own: VariantMerit, floor_held: bool) -> Result<VariantMerit> {
        let Some(net) = self.net else {
            return Ok(own);
        };
        // Where the Sobol' floor holds the variant's own net, the written
        // net stands in only if it is nowhere worse than Sobol' in a scored
        // cell, as `solve` would judge it.
        let same_merit = variant.merit() == self.spec.merit();
        let known = self.sobol_merit.filter(|_| same_merit);
        if floor_held && above_sobol(variant, net, self.sobol, known)? {
            return Ok(own);
        }
        // The soft conditions are the spec's, so where the merit is too (its
        // groups come from the hard conditions), the written net measures on
        // the variant as on the spec.
        let written = if same_merit {
            self.merit.clone()
        } else {
            let errors = (self.merit.errors.clone(), self.merit.error_ratio);
            measure_net(variant, net, self.sobol_merit, errors)?
        };
        Ok(better_of(own, written))
    }
}

/// The better of a variant's own net and the spec as written's net (which
/// meets the variant's hard conditions, a subset of the spec's or looser),
/// both on the variant's merit: smaller (primary, secondary) wins, the
/// variant's own on a tie.
fn better_of(own: VariantMerit, written: VariantMerit) -> VariantMerit {
    let key = |v: &VariantMerit| match v.outcome {
        Outcome::Solved => (v.primary, v.secondary),
        _ => (f64::INFINITY, f64::INFINITY),
    };
    let (o, w) = (key(&own), key(&written));
    if w.0.total_cmp(&o.0).then(w.1.total_cmp(&o.1)).is_lt() {
        VariantMerit {
            as_written_net: true,
            ..written
        }
    } else {
        own
    }
}

fn unsolved(outcome: Outcome) -> VariantMerit {
    VariantMerit {
        outcome,
        final_size: BTreeMap::new(),
        worst_prefix_ratio: None,
        primary: f64::INFINITY,
        secondary: f64::INFINITY,
        errors: Vec::new(),
        error_ratio: None,
        as_written_net: false,
    }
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
    explain_with_study(spec, options, None)
}

/// [`explain`], and with `study` each variant's Owen-scrambled RMSE on the
/// study's cases against Owen-scrambled Sobol's (the study fitted to the
/// spec by [`fit_study`]); rows are then sorted by what dropping an ask
/// buys in that error.
///
/// # Errors
/// As [`explain`], and [`fit_study`]'s.
pub fn explain_with_study(
    spec: &Spec,
    options: &SolveOptions,
    study: Option<&Study>,
) -> Result<Explanation> {
    options.validate()?;
    let study = study.map(|s| fit_study(spec, s)).transpose()?;
    crate::par::with_threads(options.threads, || {
        explain_in_pool(spec, options, study.as_ref())
    })?
}

fn explain_in_pool(
    spec: &Spec,
    options: &SolveOptions,
    study: Option<&Study>,
) -> Result<Explanation> {
    let base_rmse = study.map(owen_sobol_rmse).transpose()?;
    let with_base = study.zip(base_rmse.as_deref());
    // The spec as written first, at effort 0 (the first net that meets its
    // hard conditions): an infeasible spec is `solve`'s error, its
    // conflicts named as a set, before any variant runs.
    let probe = SolveOptions {
        effort: 0.0,
        ..options.clone()
    };
    super::solve_named(spec, &probe, &|_| {})?;
    let sobol = super::finish::sobol_counterpart(spec)?;
    let sobol_merit = match (&sobol, spec.merit()) {
        (Some(net), Some(mr)) => Some(crate::verify::merit::merit_report(net, mr, 0.0, None)?),
        _ => None,
    };
    let jobs = variants(spec);
    // Each variant within the explain cap (the spec as written too, so
    // that all are measured alike).
    let mut each = options.clone();
    if each.time_limit.is_none() {
        let cap = std::time::Duration::from_secs_f64(crate::limits::EXPLAIN_VARIANT_CAP_SECS);
        each.cap = Some(each.cap.map_or(cap, |c| c.min(cap)));
    }
    let solved: Vec<(Option<usize>, Spec, Result<super::Solution>)> =
        crate::par::map_in_order(jobs, |(i, variant)| {
            let solved = solve_in_pool(&variant, &each, &|_| {});
            (i, variant, solved)
        });
    let mut solved = solved.into_iter();
    let (_, _, written_sol) = solved.next().expect("the spec as written");
    let written_net = written_sol.as_ref().ok().map(|s| s.net.clone());
    let as_written = measured(spec, written_sol, sobol_merit.as_ref(), with_base)?;
    let written = Written {
        spec,
        net: written_net.as_ref(),
        merit: &as_written,
        sobol: sobol.as_ref(),
        sobol_merit: sobol_merit.as_ref(),
    };
    let results: Vec<(Option<usize>, Result<VariantMerit>)> =
        crate::par::map_in_order(solved.collect(), |(i, variant, sol)| {
            let floor_held = sol.as_ref().is_ok_and(|s| s.stats.sobol_floor);
            let merit = measured(&variant, sol, sobol_merit.as_ref(), with_base)
                .and_then(|own| written.against(&variant, own, floor_held));
            (i, merit)
        });
    if as_written.outcome != Outcome::Solved {
        // Solved at effort 0 above, so only a time limit or the cap ends
        // it here.
        return Err(Error::TimeLimit {
            reason: "the spec as written met its hard conditions at effort 0 but not within the time limit at the full effort".into(),
            restarts: 0,
            blocking: None,
        });
    }
    let mut asks_out = ask_rows(spec, results, sobol.as_ref())?;
    sort_asks(&mut asks_out, study.is_some());
    let mut summary = summary(&as_written, &asks_out);
    if study.is_some() {
        summary += &error_summary(&as_written, &asks_out);
    }
    Ok(Explanation {
        as_written,
        asks: asks_out,
        summary,
        study_log2_n: study.map(|s| (*s.log2_n.start(), *s.log2_n.end())),
    })
}

/// Owen-scrambled Sobol's RMSE on each of the study's cases: what every
/// variant's error is divided by.
fn owen_sobol_rmse(study: &Study) -> Result<Vec<Vec<f64>>> {
    let sobol = NetSampler::sobol(true);
    crate::par::map_in_order(cases(study), |(kind, d)| case_rmse(&sobol, kind, d, study))
        .into_iter()
        .collect()
}

/// One row per hard condition from its variants' merits (dropped, then
/// loosened where it has one), in the spec's order.
fn ask_rows(
    spec: &Spec,
    results: Vec<(Option<usize>, Result<VariantMerit>)>,
    sobol: Option<&DigitalNet>,
) -> Result<Vec<Ask>> {
    let conds = spec.conditions();
    let mut rows: Vec<Ask> = Vec::new();
    for (i, r) in results {
        let i = i.expect("a condition's variant");
        let merit = r?;
        match rows.last_mut() {
            Some(a) if a.condition == i => a.loosened = Some(merit),
            _ => {
                let c = &conds[i];
                rows.push(Ask {
                    condition: i,
                    name: c.name.clone(),
                    line: c.line,
                    dims: c.dims.clone(),
                    asks: asks(c),
                    sobol_meets: sobol.map(|net| check_condition(net, c).ok),
                    dropped: merit,
                    loosened: None,
                });
            }
        }
    }
    Ok(rows)
}

/// Most bought by dropping it first: with a study (`by_error`) by the
/// error, then by the merit (the dropped variant's, best first), then in
/// the spec's order.
fn sort_asks(asks: &mut [Ask], by_error: bool) {
    let err = |v: &VariantMerit| v.error_ratio.unwrap_or(f64::INFINITY);
    asks.sort_by(|a, b| {
        let first = if by_error {
            err(&a.dropped).total_cmp(&err(&b.dropped))
        } else {
            std::cmp::Ordering::Equal
        };
        first
            .then(a.dropped.primary.total_cmp(&b.dropped.primary))
            .then(a.dropped.secondary.total_cmp(&b.dropped.secondary))
            .then(a.condition.cmp(&b.condition))
    });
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
    let most = costly.iter().min_by(|a, b| {
        (a.dropped.primary.total_cmp(&b.dropped.primary))
            .then(a.dropped.secondary.total_cmp(&b.dropped.secondary))
    });
    let mut out = match most {
        Some(a) => {
            let changes: Vec<String> = base
                .final_size
                .iter()
                .filter_map(|(q, &(max, sum))| {
                    let &(m2, s2) = a.dropped.final_size.get(q)?;
                    Some(format!("order {q} max {max} -> {m2}, sum {sum} -> {s2}"))
                })
                .collect();
            // The merit is over every prefix: the final size alone may not
            // show what was bought.
            format!(
                "Dropping {} buys most on the merit ({:.1} / {:.1} -> {:.1} / {:.1} over every prefix; {} at the final size); {} of {} asks cost something",
                name_of(a),
                base.primary,
                base.secondary,
                a.dropped.primary,
                a.dropped.secondary,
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

/// The study's sentence: the error as written against Owen-Sobol', the
/// asks whose dropping lowers it by more than [`ERROR_NOISE`] (they cost
/// in the error) and those whose dropping raises it (they pay).
fn error_summary(base: &VariantMerit, asks: &[Ask]) -> String {
    let Some(b) = base.error_ratio else {
        return String::new();
    };
    let with = |a: &Ask| {
        let r = a.dropped.error_ratio?;
        Some(format!("{} {r:.3}x", name_of(a)))
    };
    let cost: Vec<String> = asks
        .iter()
        .filter(|a| {
            a.dropped
                .error_ratio
                .is_some_and(|r| r < b * (1.0 - ERROR_NOISE))
        })
        .filter_map(with)
        .collect();
    let pay: Vec<String> = asks
        .iter()
        .filter(|a| {
            a.dropped
                .error_ratio
                .is_some_and(|r| r > b * (1.0 + ERROR_NOISE))
        })
        .filter_map(with)
        .collect();
    let mut out = format!(
        " In the study's error (RMSE over Owen-scrambled Sobol's, geometric mean over N and cases) the spec as written is {b:.3}x"
    );
    out += &if cost.is_empty() {
        "; no ask costs more than the noise".to_string()
    } else {
        format!("; these cost (the error without them): {}", cost.join(", "))
    };
    out += &if pay.is_empty() {
        "; none pays more than the noise.".to_string()
    } else {
        format!("; these pay (the error without them): {}.", pay.join(", "))
    };
    out
}

fn name_of(a: &Ask) -> String {
    super::plan::describe_named(&a.name, a.line)
}
