//! `genmat explain`: the price of every hard condition of a spec.

use std::fmt::Write as _;
use std::path::PathBuf;

use genmat::eval::read_study;
use genmat::solve::{Explanation, Outcome, VariantMerit, explain_with_study};
use genmat::spec::parse_spec;
use genmat::{Error, Result};

use super::common::{SearchArgs, write_output};
use super::solve::read_spec_arg;

#[derive(clap::Args, Debug)]
#[command(
    about = "The price of every ask: each hard condition dropped and loosened (t + 1), solved and measured",
    after_help = "One row per hard condition: its line, dimensions and what it asks; whether Joe–Kuo Sobol' \
                  with the same layout already meets it; the merit at the final size (max / sum of t per order) \
                  and the worst ratio over the prefixes of the sum of t to Sobol's, for the spec without it and \
                  with its t raised by one. Rows are sorted by what dropping the condition buys. Every variant \
                  is solved with the same seed, in parallel, and measured by the verifier.\n\n\
                  With --study (a `genmat report` study file; its integrands, dims, N range, replicates, seed \
                  and scene_spec are used, its samplers and matrices are not), each variant's net is also \
                  Owen-scrambled and its RMSE on every case of the study divided by Owen-scrambled Sobol's \
                  (same replicate seeds), the geometric mean over N (cut to the spec's 2^m) and over the \
                  cases is printed (`err 0.97x`), and rows are sorted by that error first. The scene integrand \
                  reads the spec's own dimensions by name (pixel_x ... light_u, light1_u for light_u). \
                  `--study default` is the built-in study (with --quick: N up to 2^13, 8 replicates, dims 2 \
                  and 4)."
)]
pub struct Args {
    /// A TOML spec or MatBuilder profile (default: the bundled constraints/default.toml).
    #[arg(value_name = "SPEC")]
    spec: Option<PathBuf>,
    #[command(flatten)]
    search: SearchArgs,
    /// Also measure each variant's integration error against Owen-scrambled
    /// Sobol' on this study file's integrands (`default`: the built-in study).
    #[arg(long, value_name = "STUDY.toml")]
    study: Option<PathBuf>,
    /// The smaller default study sizes (as `report --quick`), for --study.
    #[arg(long, requires = "study")]
    quick: bool,
    /// Print the explanation as JSON.
    #[arg(long)]
    json: bool,
}

pub fn run(a: Args) -> Result<()> {
    let (text, source) = read_spec_arg(a.spec.as_deref())?;
    let spec = parse_spec(&text, &source)?;
    let options = a.search.options()?;
    let study = match &a.study {
        None => None,
        Some(p) if p.as_os_str() == "default" => Some(read_study(None, a.quick)?.study),
        Some(p) => Some(read_study(Some(p), a.quick)?.study),
    };
    let ex = explain_with_study(&spec, &options, study.as_ref())?;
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
            if let Some(r) = v.error_ratio {
                s.push(format!("err {r:.3}x"));
            }
            let s = s.join(", ");
            if v.as_written_net {
                // Footnoted under the table.
                format!("{s} *")
            } else {
                s
            }
        }
    }
}

fn table(ex: &Explanation, source: &str) -> String {
    let mut out = String::new();
    let _ = writeln!(out, "{source}: as written {}", cell(&ex.as_written));
    if let (Some((lo, hi)), Some(first)) = (ex.study_log2_n, ex.asks.first()) {
        let cases: Vec<String> = first
            .dropped
            .errors
            .iter()
            .map(|e| format!("{} {}D", e.integrand, e.dims))
            .collect();
        let _ = writeln!(
            out,
            "err: RMSE / Owen-scrambled Sobol's, geometric mean over N = 2^{lo}..2^{hi} and {}",
            if cases.is_empty() {
                "the study's cases".to_string()
            } else {
                cases.join(", ")
            }
        );
    }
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
    let starred = ex
        .asks
        .iter()
        .flat_map(|a| std::iter::once(&a.dropped).chain(&a.loosened))
        .any(|v| v.as_written_net);
    if starred {
        let _ = writeln!(
            out,
            "* the net as written: it meets the variant's asks and was better on its merit than the variant's own search"
        );
    }
    let _ = writeln!(out, "{}", ex.summary);
    out
}
