//! `genmat solve`: design matrices for a spec, verify them, write them.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;
use std::time::Duration;

use indicatif::{ProgressBar, ProgressStyle};

use genmat::formats::{Format, JsonMetadata, write_net};
use genmat::solve::{SolveOptions, solve};
use genmat::spec::parse_spec;
use genmat::{Error, Result};

use super::common::{read_text, write_output};

/// The spec `genmat solve` solves when given none.
pub const DEFAULT_SPEC: &str = include_str!("../../constraints/default.toml");

#[derive(clap::Args, Debug)]
#[command(about = "Design generator matrices for a TOML spec or a MatBuilder profile")]
pub struct Args {
    /// A TOML spec or a MatBuilder profile (default: the bundled constraints/default.toml).
    #[arg(value_name = "SPEC")]
    spec: Option<PathBuf>,
    /// Output file (default: standard output). Written only on success.
    #[arg(short = 'o', value_name = "OUT")]
    out: Option<PathBuf>,
    /// Output format: json, dnet, matbuilder, c or rust.
    #[arg(long = "to", value_name = "FORMAT", default_value = "json", value_parser = parse_writable)]
    to: Format,
    /// Search seed (default: the spec's).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Give up after this many seconds (exit 4).
    #[arg(long = "time-limit", value_name = "SECS")]
    time_limit: Option<f64>,
    /// No progress bar.
    #[arg(long)]
    quiet: bool,
    /// Write time, restarts, backtracks, soft score and every condition's result here.
    #[arg(long = "report-json", value_name = "PATH")]
    report_json: Option<PathBuf>,
}

fn parse_writable(s: &str) -> std::result::Result<Format, String> {
    let f: Format = s.parse().map_err(|e: Error| e.to_string())?;
    if f.is_writable() {
        Ok(f)
    } else {
        Err(format!("{f} is read, not written"))
    }
}

pub fn run(a: Args) -> Result<()> {
    let (text, source) = match &a.spec {
        Some(p) => (read_text(p)?, p.display().to_string()),
        None => (
            DEFAULT_SPEC.to_string(),
            "constraints/default.toml (bundled)".to_string(),
        ),
    };
    let spec = parse_spec(&text, &source)?;
    if let Some(t) = a.time_limit
        && !(t.is_finite() && t > 0.0)
    {
        return Err(Error::invalid(format!(
            "--time-limit {t}: expected a positive number of seconds"
        )));
    }
    let options = SolveOptions {
        seed: a.seed,
        threads: a.threads,
        time_limit: a.time_limit.map(Duration::from_secs_f64),
    };
    let bar = (!a.quiet && std::io::stderr().is_terminal()).then(|| {
        let b = ProgressBar::new(spec.m() as u64);
        b.set_style(
            ProgressStyle::with_template(
                "{spinner} group {prefix} column {pos}/{len} {msg} [{elapsed}]",
            )
            .expect("valid template"),
        );
        b.enable_steady_tick(Duration::from_millis(120));
        b
    });
    let bar_ref = Mutex::new(bar);
    let result = solve(&spec, &options, &|p| {
        if let Some(b) = bar_ref.lock().expect("progress lock").as_ref() {
            b.set_prefix(format!("{}/{}", p.group + 1, p.n_groups));
            b.set_position(p.column as u64);
            b.set_message(format!(
                "restarts {} backtracks {}",
                p.restarts, p.backtracks
            ));
        }
    });
    if let Some(b) = bar_ref.lock().expect("progress lock").take() {
        b.finish_and_clear();
    }
    let sol = result?;
    let verified = serde_json::json!({
        "conditions": sol.conditions,
        "soft_score": sol.stats.soft_score,
        "soft_max": sol.stats.soft_max,
    });
    let meta = JsonMetadata {
        seed: Some(a.seed.unwrap_or(spec.seed())),
        spec_hash: Some(spec.hash().to_string()),
        source: Some(format!("genmat solve {source}")),
        verified: Some(verified),
    };
    if let Some(path) = &a.report_json {
        let report = serde_json::json!({
            "spec": source,
            "seconds": sol.stats.seconds,
            "restarts": sol.stats.restarts,
            "backtracks": sol.stats.backtracks,
            "groups": sol.stats.groups,
            "soft_score": sol.stats.soft_score,
            "soft_max": sol.stats.soft_max,
            "conditions": sol.conditions,
        });
        write_output(Some(path), |w| {
            w.write_all(report.to_string().as_bytes())
                .and_then(|_| w.write_all(b"\n"))
                .map_err(|e| Error::io("writing the report", e))
        })?;
    }
    write_output(a.out.as_deref(), |w| write_net(&sol.net, a.to, &meta, w))?;
    if !a.quiet {
        let hard = sol.conditions.iter().filter(|c| c.hard).count();
        eprintln!(
            "genmat: solved {source}: {hard} hard conditions met, soft score {:.3} of {:.3}, {:.3} s, {} restarts, {} backtracks",
            sol.stats.soft_score,
            sol.stats.soft_max,
            sol.stats.seconds,
            sol.stats.restarts,
            sol.stats.backtracks
        );
    }
    Ok(())
}
