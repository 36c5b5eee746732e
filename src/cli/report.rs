//! `genmat report`: the error-against-run-time study, CSV and SVG plots.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

use genmat::eval::{PlannedStudy, read_study, run_study, to_csv};
use genmat::{Error, Result};
use indicatif::{ProgressBar, ProgressStyle};

use super::common::write_output;

#[derive(clap::Args, Debug)]
#[command(
    about = "Work–precision study: RMSE against N and against run time, samplers x integrands x dimensions",
    after_help = "Samplers: random, jittered, latin-hypercube, halton, hammersley, lattice, sobol, sobol-owen, \
                  padded-sobol-owen (pbrt-v4's PaddedSobolSampler: each pair of dims its own scrambled, permuted (0,2)-sequence), \
                  and every matrix file under `matrices` (each with every randomization under `randomize`: \
                  none, shift, owen, owen-exact, lms, rotation; default owen).\n\
                  Integrands: gaussian, narrow-gaussian, heaviside, genz-oscillatory, genz-product-peak, \
                  scene (a pixel, a thin lens, a moving occluder and an area light in 7 named dimensions; \
                  `scene_spec` maps them onto a spec's dimensions by name).\n\
                  Config keys (TOML, all optional): samplers, matrices, randomize, integrands, dims (1 to 64, \
                  at most the matrices' s), min_log2_n, max_log2_n (up to 24), replicates (1 to 100000), seed, scene_spec."
)]
pub struct Args {
    /// A TOML config (see below); every key optional.
    #[arg(value_name = "CONFIG")]
    config: Option<PathBuf>,
    /// Where results.csv and the plots go.
    #[arg(short = 'o', long, value_name = "DIR", default_value = "report")]
    out: PathBuf,
    /// A smaller study (N up to 2^13, 8 replicates, dims 2 and 4) that takes
    /// under 30 s on 2 cores; the default goes to 2^18 with 24 replicates.
    #[arg(long)]
    quick: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

pub fn run(a: Args) -> Result<()> {
    let PlannedStudy {
        samplers,
        study,
        notes,
    } = read_study(a.config.as_deref(), a.quick)?;
    for n in &notes {
        eprintln!("genmat: {n}");
    }
    // `-o` names a directory: an existing file there is bad input (exit
    // 2) before any work, not a failure to create it (exit 1) after.
    if a.out.exists() && !a.out.is_dir() {
        return Err(Error::input_at(
            genmat::error::Location::source(&a.out.display().to_string()),
            "-o: exists and is not a directory (the report writes a directory of files)",
        ));
    }
    std::fs::create_dir_all(&a.out)
        .map_err(|e| Error::io(format!("creating {}", a.out.display()), e))?;
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new(0);
        b.set_style(
            ProgressStyle::with_template("{bar:40} {pos}/{len} studies [{elapsed}]")
                .expect("template"),
        );
        b
    });
    let bar = Mutex::new(bar);
    let rows = run_study(&samplers, &study, &|p| {
        if let Some(b) = bar.lock().expect("progress").as_ref() {
            b.set_length(p.total as u64);
            b.set_position(p.done as u64);
        }
    });
    if let Some(b) = bar.lock().expect("progress").take() {
        b.finish_and_clear();
    }
    let rows = rows?;
    let csv = a.out.join("results.csv");
    let text = to_csv(&rows);
    write_output(Some(&csv), |w| {
        w.write_all(text.as_bytes())
            .map_err(|e| Error::io("writing results.csv", e))
    })?;
    let plots = genmat::eval::plot::report_plots(&rows, &a.out)?;
    let mut summary = format!(
        "results: {}\nplots:   {} SVG files in {}\n",
        csv.display(),
        plots.len(),
        a.out.display()
    );
    summary += &slope_table(&rows);
    write_output(None, |w| {
        w.write_all(summary.as_bytes())
            .map_err(|e| Error::io("writing the summary", e))
    })
}

/// Fitted slopes, RMSE ~ N^s, of every sampler (rows) on every integrand
/// and dimension (columns), then the relative RMSE at the largest N (what
/// a user comparing a designed net with Sobol' on a scene reads first); a
/// degenerate case (no sampler below relative RMSE 0.5) is marked and has
/// no slope.
fn slope_table(rows: &[genmat::eval::Row]) -> String {
    use std::fmt::Write as _;
    let slopes = genmat::eval::slopes(rows);
    let mut cases: Vec<(String, usize)> = slopes
        .iter()
        .map(|s| (s.integrand.clone(), s.dims))
        .collect();
    cases.sort();
    cases.dedup();
    let mut samplers: Vec<String> = Vec::new();
    for r in rows {
        if !samplers.contains(&r.sampler) {
            samplers.push(r.sampler.clone());
        }
    }
    let width = samplers.iter().map(|s| s.len()).max().unwrap_or(0).max(7) + 2;
    let table = |title: String, cell: &dyn Fn(&str, &str, usize) -> String| {
        let mut t = format!("\n{title}\n{:<width$}", "sampler");
        for (i, d) in &cases {
            let _ = write!(t, " {:>12}", format!("{}/{d}D", short(i)));
        }
        t.push('\n');
        for s in &samplers {
            let _ = write!(t, "{s:<width$}");
            for (i, d) in &cases {
                let _ = write!(t, " {:>12}", cell(s, i, *d));
            }
            t.push('\n');
        }
        t
    };
    let mut t = table(
        "slopes of RMSE against N (RMSE ~ N^s):".into(),
        &|s, i, d| {
            slopes
                .iter()
                .find(|x| x.sampler == s && x.integrand == i && x.dims == d)
                .map_or("".to_string(), |x| match (x.degenerate, x.against_n) {
                    (true, _) => "degenerate".to_string(),
                    (false, Some(v)) => format!("{v:.2}"),
                    (false, None) => "-".to_string(),
                })
        },
    );
    let n_max = rows.iter().map(|r| r.n).max().unwrap_or(0);
    t += &table(format!("relative RMSE at N = {n_max}:"), &|s, i, d| {
        rows.iter()
            .find(|r| r.sampler == s && r.integrand == i && r.dims == d && r.n == n_max)
            .map_or("".to_string(), |r| format!("{:.2e}", r.rel_rmse))
    });
    let bad = genmat::eval::degenerate_cases(rows);
    if !bad.is_empty() {
        let list: Vec<String> = bad.iter().map(|(i, d)| format!("{i} {d}D")).collect();
        let _ = writeln!(
            t,
            "degenerate (no sampler's relative RMSE below 0.5 at any N; left out of the slopes): {}",
            list.join(", ")
        );
    }
    t
}

fn short(integrand: &str) -> &str {
    match integrand {
        "narrow-gaussian" => "narrow",
        "genz-oscillatory" => "oscill",
        "genz-product-peak" => "peak",
        "heaviside" => "heavisd",
        other => other,
    }
}
