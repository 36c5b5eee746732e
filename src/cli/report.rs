//! `genmat report`: the error-against-run-time study, CSV and SVG plots.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Deserialize;

use genmat::error::Location;
use genmat::eval::samplers::NetSampler;
use genmat::eval::{INTEGRANDS, SAMPLERS, Sampler, Study, run_study, sampler, to_csv};
use genmat::formats::{Loaded, ReadOptions, read_str};
use genmat::{DigitalNet, Error, Result};

use super::common::{read_text, write_output};

#[derive(clap::Args, Debug)]
#[command(about = "RMSE against N and against run time for samplers x integrands x dimensions")]
pub struct Args {
    /// A TOML config (keys: samplers, matrices, integrands, dims, min_log2_n,
    /// max_log2_n, replicates, seed); every key optional.
    #[arg(value_name = "CONFIG")]
    config: Option<PathBuf>,
    /// Where results.csv and the plots go.
    #[arg(long, value_name = "DIR", default_value = "report")]
    out: PathBuf,
    /// A smaller study (N up to 2^15, 16 replicates) that takes well under a minute; the default goes to 2^18 with 24 replicates.
    #[arg(long)]
    quick: bool,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Config {
    samplers: Option<Vec<String>>,
    matrices: Option<Vec<String>>,
    integrands: Option<Vec<String>>,
    dims: Option<Vec<usize>>,
    min_log2_n: Option<u32>,
    max_log2_n: Option<u32>,
    replicates: Option<usize>,
    seed: Option<u64>,
}

pub fn run(a: Args) -> Result<()> {
    let (cfg, cfg_name, cfg_dir) = match &a.config {
        None => (Config::default(), String::new(), PathBuf::from(".")),
        Some(p) => {
            let name = p.display().to_string();
            let text = read_text(p)?;
            let cfg: Config = toml::from_str(&text).map_err(|e| {
                let line = e.span().map(|s| text[..s.start].matches('\n').count() + 1);
                Error::input_at(
                    Location {
                        source: Some(name.clone()),
                        line,
                        column: None,
                    },
                    e.message().trim().to_string(),
                )
            })?;
            (
                cfg,
                name,
                p.parent()
                    .map(|d| d.to_path_buf())
                    .unwrap_or_else(|| PathBuf::from(".")),
            )
        }
    };
    let at = |msg: String| {
        Error::input_at(
            Location::source(if cfg_name.is_empty() {
                "report"
            } else {
                &cfg_name
            }),
            msg,
        )
    };
    let names = cfg
        .samplers
        .clone()
        .unwrap_or_else(|| SAMPLERS.iter().map(|s| s.to_string()).collect());
    let mut samplers: Vec<Box<dyn Sampler>> = Vec::new();
    for n in &names {
        samplers.push(sampler(n).ok_or_else(|| {
            at(format!(
                "unknown sampler `{n}`: expected one of {}",
                SAMPLERS.join(", ")
            ))
        })?);
    }
    for file in cfg.matrices.clone().unwrap_or_default() {
        let path = cfg_dir.join(&file);
        let name = path.display().to_string();
        let net: DigitalNet =
            match read_str(&read_text(&path)?, &name, None, ReadOptions::default())? {
                Loaded::Net(n) => n,
                Loaded::Sobol { table, .. } => {
                    DigitalNet::sobol(&table, &(0..8).collect::<Vec<_>>(), 32, 32)?
                }
            };
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or(file.clone());
        samplers.push(Box::new(NetSampler::owen(&format!("{stem}-owen"), net)));
    }
    let integrands = cfg
        .integrands
        .clone()
        .unwrap_or_else(|| INTEGRANDS.iter().map(|s| s.to_string()).collect());
    let (lo, hi, reps) = if a.quick { (4, 15, 16) } else { (4, 18, 24) };
    let study = Study {
        integrands,
        dims: cfg.dims.clone().unwrap_or_else(|| vec![2, 4, 8]),
        log2_n: cfg.min_log2_n.unwrap_or(lo)..=cfg.max_log2_n.unwrap_or(hi),
        replicates: cfg.replicates.unwrap_or(reps),
        seed: cfg.seed.unwrap_or(1),
    };
    if study.log2_n.is_empty() || *study.log2_n.end() > 24 {
        return Err(at("expected min_log2_n <= max_log2_n <= 24".into()));
    }
    if study.dims.iter().any(|&d| d == 0 || d > 8) {
        return Err(at(
            "dims must be between 1 and 8 (the built-in Sobol' samplers have 8)".into(),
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
    // The headline: fitted slopes on the smooth 2D Gaussian.
    for s in &samplers {
        let pts: Vec<(f64, f64)> = rows
            .iter()
            .filter(|r| r.sampler == s.name() && r.integrand == "gaussian" && r.dims == 2)
            .map(|r| (r.n as f64, r.rmse))
            .collect();
        if let Some(slope) = genmat::eval::fit_slope(&pts) {
            summary += &format!("  gaussian 2D, {:<16} RMSE ~ N^{slope:.2}\n", s.name());
        }
    }
    write_output(None, |w| {
        w.write_all(summary.as_bytes())
            .map_err(|e| Error::io("writing the summary", e))
    })
}
