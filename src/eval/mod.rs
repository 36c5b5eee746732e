//! The error-against-run-time study: for each sampler × integrand ×
//! dimension × N = 2^k, the RMSE over independent randomizations against the
//! exact integral, and the time to generate and evaluate.
//!
//! Estimates use Neumaier's compensated summation, so they do not drift with
//! the summation order even at N = 2^24.

pub mod integrands;
#[cfg(feature = "plot")]
pub mod plot;
pub mod samplers;
mod study_file;

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use serde::Serialize;

pub use integrands::{
    INTEGRANDS, Integrand, IntegrandKind, Neumaier, SCENE_DIMS, Scene, SceneDims, dims_of,
    integrand,
};
pub use samplers::{SAMPLERS, Sampler, SamplerKind, sampler};
pub use study_file::{MAX_REPLICATES, PlannedStudy, read_study};

use crate::error::{Error, Result};

/// The mean of f over `points` (d coordinates each), compensated.
pub fn estimate(f: &dyn Integrand, points: &[f64]) -> f64 {
    let d = f.dims();
    let mut s = Neumaier::default();
    let n = points.len() / d;
    for p in points.chunks_exact(d) {
        s.add(f.eval(p));
    }
    s.value() / n as f64
}

/// One line of `results.csv`.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Row {
    /// Sampler name.
    pub sampler: String,
    /// Integrand name.
    pub integrand: String,
    /// Dimension d.
    pub dims: usize,
    /// Points per estimate.
    pub n: usize,
    /// Root mean square error over the replicates.
    pub rmse: f64,
    /// RMSE over |exact integral|.
    pub rel_rmse: f64,
    /// Time per estimate, generation plus evaluation (seconds; each the
    /// median of repeated runs, see [`time_median`]).
    pub seconds: f64,
    /// Median time to generate the points of one estimate.
    pub gen_seconds: f64,
    /// Median time to evaluate the integrand on them.
    pub eval_seconds: f64,
    /// Replicates.
    pub replicates: usize,
    /// The sampler gives the same points on every replicate
    /// ([`samplers::Sampler::deterministic`]): the RMSE is one estimate's
    /// error.
    pub deterministic: bool,
}

/// Runs of a timed step: at least this long in all, so that one run's
/// clock noise does not decide the figure.
pub const MIN_TIMED: std::time::Duration = std::time::Duration::from_millis(20);

/// The median of `times` (seconds).
pub fn median(times: &mut [f64]) -> f64 {
    if times.is_empty() {
        return 0.0;
    }
    times.sort_by(f64::total_cmp);
    let n = times.len();
    if n % 2 == 1 {
        times[n / 2]
    } else {
        (times[n / 2 - 1] + times[n / 2]) / 2.0
    }
}

/// Time `run` (one estimate's step) by repeating it until at least
/// `min_total` has passed and at least `min_runs` runs were made (at most
/// `max_runs`); the median of the runs' times and the number of runs.
/// `run(i)` gets the run's index.
pub fn time_median(
    min_total: std::time::Duration,
    min_runs: usize,
    max_runs: usize,
    mut run: impl FnMut(usize),
) -> (f64, usize) {
    let mut times = Vec::new();
    let start = Instant::now();
    while times.len() < max_runs.max(1)
        && (times.len() < min_runs.max(1) || start.elapsed() < min_total)
    {
        let t = Instant::now();
        run(times.len());
        times.push(t.elapsed().as_secs_f64());
    }
    let n = times.len();
    (median(&mut times), n)
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Study {
    /// The integrands.
    pub integrands: Vec<IntegrandKind>,
    /// Dimensions.
    pub dims: Vec<usize>,
    /// N = 2^k for k in this range.
    pub log2_n: std::ops::RangeInclusive<u32>,
    /// Independent randomizations per N.
    pub replicates: usize,
    /// Seed of the integrands' parameters and of the replicates.
    pub seed: u64,
    /// Where the `scene` integrand reads its dimensions (default: the
    /// first 7, in [`SCENE_DIMS`] order); every sampler sees this layout.
    pub scene: SceneDims,
}

/// Progress: tasks (sampler × integrand × dims) done of all.
#[derive(Clone, Copy, Debug)]
pub struct StudyProgress {
    /// Done.
    pub done: usize,
    /// All.
    pub total: usize,
}

/// Run the study. Rows come sorted by sampler, integrand, dims, n.
pub fn run_study(
    samplers: &[Box<dyn Sampler>],
    study: &Study,
    progress: &(dyn Fn(StudyProgress) + Sync),
) -> Result<Vec<Row>> {
    if study.replicates == 0 {
        return Err(Error::invalid("replicates must be at least 1"));
    }
    Scene::reading(study.scene)?;
    let mut tasks = Vec::new();
    for s in 0..samplers.len() {
        for (kind, d) in cases(study) {
            tasks.push((s, kind, d));
        }
    }
    let total = tasks.len();
    let done = AtomicUsize::new(0);
    let results: Vec<Result<Vec<Row>>> = crate::par::map_in_order(tasks, |(s, kind, d)| {
        let sampler = &samplers[s];
        let f = integrand_of(kind, d, study)?;
        let exact = f.exact();
        let errors = rmse_by_n(sampler.as_ref(), f.as_ref(), study)?;
        let mut rows = Vec::new();
        let mut buf = Vec::new();
        for (k, rmse) in study.log2_n.clone().zip(errors) {
            let n = 1usize << k;
            // Timing apart from the error: generation and evaluation each
            // repeated until 20 ms have passed, the median per estimate.
            let mut failed = None;
            let (gen_seconds, _) = time_median(MIN_TIMED, 3, 1 << 16, |i| {
                if let Err(e) = sampler.fill(n, d, rep_seed(study, i as u64), &mut buf) {
                    failed = Some(e);
                }
            });
            if let Some(e) = failed {
                return Err(e);
            }
            let mut sink = 0.0;
            let (eval_seconds, _) = time_median(MIN_TIMED, 3, 1 << 16, |_| {
                sink += estimate(f.as_ref(), &buf);
            });
            std::hint::black_box(sink);
            rows.push(Row {
                sampler: sampler.name(),
                integrand: kind.name().to_string(),
                dims: d,
                n,
                rmse,
                rel_rmse: if exact != 0.0 {
                    rmse / exact.abs()
                } else {
                    rmse
                },
                seconds: gen_seconds + eval_seconds,
                gen_seconds,
                eval_seconds,
                replicates: study.replicates,
                deterministic: sampler.deterministic(),
            });
        }
        let dn = done.fetch_add(1, Ordering::Relaxed) + 1;
        progress(StudyProgress { done: dn, total });
        Ok(rows)
    });
    let mut rows = Vec::new();
    for r in results {
        rows.extend(r?);
    }
    Ok(rows)
}

/// The study's cases: each integrand in each of its dimensions (the scene
/// in its layout's).
pub fn cases(study: &Study) -> Vec<(IntegrandKind, usize)> {
    let mut out = Vec::new();
    for &kind in &study.integrands {
        match kind {
            IntegrandKind::Scene => out.push((kind, study.scene.of)),
            _ => out.extend(study.dims.iter().map(|&d| (kind, d))),
        }
    }
    out
}

/// The integrand of a case, its parameters drawn from the study's seed.
fn integrand_of(kind: IntegrandKind, d: usize, study: &Study) -> Result<Box<dyn Integrand>> {
    Ok(match kind {
        IntegrandKind::Scene => Box::new(Scene::reading(study.scene)?),
        _ => kind
            .build(d, study.seed ^ (d as u64) << 32)
            .ok_or_else(|| Error::Internal(format!("{} in {d} dimensions", kind.name())))?,
    })
}

/// The seed of replicate `rep`: the same for every sampler, so that
/// samplers built on one randomization see the same draws.
fn rep_seed(study: &Study, rep: u64) -> u64 {
    study.seed.wrapping_mul(31).wrapping_add(rep)
}

/// The RMSE of `sampler` on one case over the study's replicates, for each
/// N = 2^k of the study's range, without timing (what `genmat explain
/// --study` compares).
pub fn case_rmse(
    sampler: &dyn Sampler,
    kind: IntegrandKind,
    d: usize,
    study: &Study,
) -> Result<Vec<f64>> {
    if study.replicates == 0 {
        return Err(Error::invalid("replicates must be at least 1"));
    }
    let f = integrand_of(kind, d, study)?;
    rmse_by_n(sampler, f.as_ref(), study)
}

fn rmse_by_n(sampler: &dyn Sampler, f: &dyn Integrand, study: &Study) -> Result<Vec<f64>> {
    let exact = f.exact();
    let d = f.dims();
    let mut buf = Vec::new();
    let mut out = Vec::new();
    for k in study.log2_n.clone() {
        let mut sq = Neumaier::default();
        for rep in 0..study.replicates as u64 {
            sampler.fill(1usize << k, d, rep_seed(study, rep), &mut buf)?;
            let e = estimate(f, &buf) - exact;
            sq.add(e * e);
        }
        out.push((sq.value() / study.replicates as f64).sqrt());
    }
    Ok(out)
}

/// The relative RMSE below which a case counts as converging.
pub const CONVERGED: f64 = 0.5;

/// The (integrand, dims) cases where no sampler's relative RMSE falls
/// below [`CONVERGED`] at any N: their slopes say nothing (every sampler
/// is still missing the integrand's mass) and the study leaves them out.
pub fn degenerate_cases(rows: &[Row]) -> std::collections::BTreeSet<(String, usize)> {
    let mut all = std::collections::BTreeSet::new();
    let mut ok = std::collections::BTreeSet::new();
    for r in rows {
        all.insert((r.integrand.clone(), r.dims));
        if r.rel_rmse < CONVERGED {
            ok.insert((r.integrand.clone(), r.dims));
        }
    }
    all.difference(&ok).cloned().collect()
}

/// Fitted slopes of one sampler on one case.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Slopes {
    /// Sampler name.
    pub sampler: String,
    /// Integrand name.
    pub integrand: String,
    /// Dimension d.
    pub dims: usize,
    /// RMSE ~ N^slope.
    pub against_n: Option<f64>,
    /// RMSE ~ seconds^slope (seconds per estimate).
    pub against_time: Option<f64>,
    /// The case is degenerate (see [`degenerate_cases`]): no slope.
    pub degenerate: bool,
}

/// Slopes of every sampler on every case, degenerate cases flagged and
/// left without slopes.
pub fn slopes(rows: &[Row]) -> Vec<Slopes> {
    let bad = degenerate_cases(rows);
    let mut keys: Vec<(String, String, usize)> = rows
        .iter()
        .map(|r| (r.integrand.clone(), r.sampler.clone(), r.dims))
        .collect();
    keys.sort();
    keys.dedup();
    keys.into_iter()
        .map(|(integrand, sampler, dims)| {
            let degenerate = bad.contains(&(integrand.clone(), dims));
            let of = |x: &dyn Fn(&Row) -> f64| -> Option<f64> {
                if degenerate {
                    return None;
                }
                let pts: Vec<(f64, f64)> = rows
                    .iter()
                    .filter(|r| r.sampler == sampler && r.integrand == integrand && r.dims == dims)
                    .map(|r| (x(r), r.rmse))
                    .collect();
                fit_slope(&pts)
            };
            Slopes {
                against_n: of(&|r| r.n as f64),
                against_time: of(&|r| r.seconds),
                sampler,
                integrand,
                dims,
                degenerate,
            }
        })
        .collect()
}

/// The least-squares slope of log(y) against log(x) over the points with
/// y > 0 (the convergence rate: RMSE ~ N^slope). `None` with fewer than 2.
pub fn fit_slope(points: &[(f64, f64)]) -> Option<f64> {
    let pts: Vec<(f64, f64)> = points
        .iter()
        .filter(|p| p.0 > 0.0 && p.1 > 0.0)
        .map(|p| (p.0.ln(), p.1.ln()))
        .collect();
    if pts.len() < 2 {
        return None;
    }
    let n = pts.len() as f64;
    let mx = pts.iter().map(|p| p.0).sum::<f64>() / n;
    let my = pts.iter().map(|p| p.1).sum::<f64>() / n;
    let sxy: f64 = pts.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
    let sxx: f64 = pts.iter().map(|p| (p.0 - mx) * (p.0 - mx)).sum();
    (sxx > 0.0).then(|| sxy / sxx)
}

/// Rows as CSV text with a header line.
pub fn to_csv(rows: &[Row]) -> String {
    let mut s = String::from(
        "sampler,integrand,dims,n,rmse,rel_rmse,seconds,gen_seconds,eval_seconds,replicates\n",
    );
    for r in rows {
        s += &format!(
            "{},{},{},{},{:e},{:e},{:e},{:e},{:e},{}\n",
            r.sampler,
            r.integrand,
            r.dims,
            r.n,
            r.rmse,
            r.rel_rmse,
            r.seconds,
            r.gen_seconds,
            r.eval_seconds,
            r.replicates
        );
    }
    s
}
