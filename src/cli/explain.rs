//! `genmat explain`: the price of every hard condition of a spec.

use std::fmt::Write as _;
use std::path::PathBuf;

use genmat::solve::{Explanation, Outcome, SolveOptions, VariantMerit, explain};
use genmat::spec::parse_spec;
use genmat::{Error, Result};

use super::common::{read_text, write_output};
use super::solve::DEFAULT_SPEC;

#[derive(clap::Args, Debug)]
#[command(
    about = "The price of every ask: each hard condition dropped and loosened (t + 1), solved and measured",
    after_help = "One row per hard condition: its line, dimensions and what it asks; whether Joe–Kuo Sobol' \
                  with the same layout already meets it; the merit at the final size (max / sum of t per order) \
                  and the worst ratio over the prefixes of the sum of t to Sobol's, for the spec without it and \
                  with its t raised by one. Rows are sorted by what dropping the condition buys. Every variant \
                  is solved with the same seed, in parallel, and measured by the verifier."
)]
pub struct Args {
    /// A TOML spec or MatBuilder profile (default: the bundled constraints/default.toml).
    #[arg(value_name = "SPEC")]
    spec: Option<PathBuf>,
    /// Search seed (default: the spec's).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Worker threads (default: all cores). The result does not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Each variant's time limit (see `solve --time-limit`); without it
    /// every variant runs the planned passes.
    #[arg(long = "time-limit", value_name = "SECS")]
    time_limit: Option<f64>,
    /// Print the explanation as JSON.
    #[arg(long)]
    json: bool,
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
    let options = SolveOptions::from_values(a.seed, a.threads, a.time_limit, 1.0)?;
    let ex = explain(&spec, &options)?;
    let out = if a.json {
        serde_json::to_string_pretty(&ex).map_err(|e| Error::Internal(e.to_string()))? + "\n"
    } else {
        table(&ex, &source)
    };
    write_output(None, |w| {
        w.write_all(out.as_bytes())
            .map_err(|e| Error::io("writing the explanation", e))
    })
}

/// A variant's cell: per order `max/sum`, then the worst prefix ratio.
fn cell(v: &VariantMerit) -> String {
    match v.outcome {
        Outcome::Infeasible => "infeasible".into(),
        Outcome::TimeLimit => "time limit".into(),
        Outcome::Solved => {
            let mut s: Vec<String> = v
                .final_size
                .iter()
                .map(|(q, (max, sum))| format!("q{q} {max}/{sum}"))
                .collect();
            if let Some(r) = v.worst_prefix_ratio {
                s.push(format!("worst {r:.2}x"));
            }
            s.join(", ")
        }
    }
}

fn table(ex: &Explanation, source: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{source}: as written {}", cell(&ex.as_written));
    let _ = writeln!(
        out,
        "| line | condition | asks | Sobol' meets it | without it | with t + 1 |\n|---|---|---|---|---|---|"
    );
    for a in &ex.asks {
        let _ = writeln!(
            out,
            "| {} | {} | {} | {} | {} | {} |",
            a.line.map_or("-".into(), |l| l.to_string()),
            a.name,
            a.asks,
            match a.sobol_meets {
                Some(true) => "yes",
                Some(false) => "no",
                None => "-",
            },
            cell(&a.dropped),
            a.loosened.as_ref().map_or("-".into(), cell),
        );
    }
    let _ = writeln!(out, "{}", ex.summary);
    out
}
