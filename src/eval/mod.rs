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

use std::sync::atomic::{AtomicUsize, Ordering};
use std::time::Instant;

use serde::Serialize;

pub use integrands::{INTEGRANDS, Integrand, Neumaier, integrand};
pub use samplers::{SAMPLERS, Sampler, sampler};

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
    /// Mean wall time to generate and evaluate one estimate (seconds).
    pub seconds: f64,
    /// Replicates.
    pub replicates: usize,
}

/// What to run.
#[derive(Clone, Debug)]
pub struct Study {
    /// Integrand names (see [`INTEGRANDS`]).
    pub integrands: Vec<String>,
    /// Dimensions.
    pub dims: Vec<usize>,
    /// N = 2^k for k in this range.
    pub log2_n: std::ops::RangeInclusive<u32>,
    /// Independent randomizations per N.
    pub replicates: usize,
    /// Seed of the integrands' parameters and of the replicates.
    pub seed: u64,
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
    for name in &study.integrands {
        if integrand(name, 2, 0).is_none() {
            return Err(Error::invalid(format!(
                "unknown integrand `{name}`: expected one of {}",
                INTEGRANDS.join(", ")
            )));
        }
    }
    if study.replicates == 0 {
        return Err(Error::invalid("replicates must be at least 1"));
    }
    let mut tasks = Vec::new();
    for s in 0..samplers.len() {
        for name in &study.integrands {
            for &d in &study.dims {
                tasks.push((s, name.clone(), d));
            }
        }
    }
    let total = tasks.len();
    let done = AtomicUsize::new(0);
    let results: Vec<Result<Vec<Row>>> = crate::par::map_in_order(tasks, |(s, name, d)| {
        let sampler = &samplers[s];
        let f = integrand(&name, d, study.seed ^ (d as u64) << 32).expect("checked");
        let exact = f.exact();
        let mut rows = Vec::new();
        let mut buf = Vec::new();
        for k in study.log2_n.clone() {
            let n = 1usize << k;
            let mut sq = Neumaier::default();
            let start = Instant::now();
            for rep in 0..study.replicates as u64 {
                sampler.fill(
                    n,
                    d,
                    study.seed.wrapping_mul(31).wrapping_add(rep),
                    &mut buf,
                )?;
                let e = estimate(f.as_ref(), &buf) - exact;
                sq.add(e * e);
            }
            let seconds = start.elapsed().as_secs_f64() / study.replicates as f64;
            let rmse = (sq.value() / study.replicates as f64).sqrt();
            rows.push(Row {
                sampler: sampler.name(),
                integrand: name.clone(),
                dims: d,
                n,
                rmse,
                rel_rmse: if exact != 0.0 {
                    rmse / exact.abs()
                } else {
                    rmse
                },
                seconds,
                replicates: study.replicates,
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
    let mut s = String::from("sampler,integrand,dims,n,rmse,rel_rmse,seconds,replicates\n");
    for r in rows {
        s += &format!(
            "{},{},{},{},{:e},{:e},{:e},{}\n",
            r.sampler, r.integrand, r.dims, r.n, r.rmse, r.rel_rmse, r.seconds, r.replicates
        );
    }
    s
}
