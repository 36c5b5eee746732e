//! `genmat solve`: design matrices for a spec, verify them, write them.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

use indicatif::ProgressBar;

use genmat::formats::{Format, JsonMetadata, write_net};
use genmat::solve::{Phase, Solution, solve};
use genmat::spec::parse_spec;
use genmat::{Error, Result};

use super::common::{SearchArgs, read_text, write_output};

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
    /// Output format: json, dnet, matbuilder, latnet-explicit, joe-kuo, c or rust.
    #[arg(long = "to", value_name = "FORMAT", default_value = "json", value_parser = parse_writable)]
    to: Format,
    #[command(flatten)]
    search: SearchArgs,
    /// No progress bar and no summary: one line when the run starts and
    /// one when it ends (as off a terminal, where there is no bar).
    #[arg(long)]
    quiet: bool,
    /// Write time, statistics, every condition's result, the merit and the
    /// warnings here (only when the run succeeds).
    #[arg(long = "report-json", value_name = "PATH")]
    report_json: Option<PathBuf>,
    /// Prefix of the C and Rust symbols with --to c or rust (default genmat).
    #[arg(long, value_name = "PREFIX")]
    name: Option<String>,
    /// Independent restarts: solve with every seed A <= s < B, each as
    /// `--seed s` would, and keep the best net by the verifier's merit
    /// (lowest max, then sum; ties to the lowest seed). Every seed's merit
    /// goes to standard error and to --report-json; `genmat merge` keeps
    /// the best of several such runs' nets.
    #[arg(long = "seed-range", value_name = "A..B", value_parser = parse_seed_range, conflicts_with = "seed")]
    seed_range: Option<std::ops::Range<u64>>,
}

fn parse_seed_range(s: &str) -> std::result::Result<std::ops::Range<u64>, String> {
    let bad = || format!("{s:?}: expected A..B, seeds A <= s < B, e.g. 0..16");
    let (a, b) = s.split_once("..").ok_or_else(bad)?;
    let a: u64 = a.trim().parse().map_err(|_| bad())?;
    let b: u64 = b.trim().parse().map_err(|_| bad())?;
    if a >= b {
        return Err(format!("{s:?}: the range is empty (A..B runs A <= s < B)"));
    }
    if b - a > 1_000_000 {
        return Err(format!("{s:?}: more than a million seeds"));
    }
    Ok(a..b)
}

/// What one seed of a `--seed-range` gave.
#[derive(serde::Serialize)]
struct SeedResult {
    seed: u64,
    #[serde(skip_serializing_if = "Option::is_none")]
    primary: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    secondary: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    error: Option<String>,
    seconds: f64,
}

/// Solve with every seed of `range`: the best solution and its seed, and
/// what each seed gave. A seed that runs out of time is listed and
/// skipped; an infeasible spec is infeasible for every seed.
fn solve_seeds(
    spec: &genmat::spec::Spec,
    options: &genmat::solve::SolveOptions,
    range: std::ops::Range<u64>,
    quiet: bool,
) -> Result<(Solution, u64, Vec<SeedResult>)> {
    let mut best: Option<(Solution, u64)> = None;
    let mut seeds = Vec::new();
    let mut first_error = None;
    let total = range.end - range.start;
    for (i, seed) in range.enumerate() {
        let mut o = options.clone();
        o.seed = Some(seed);
        let start = std::time::Instant::now();
        match solve(spec, &o, &|_| {}) {
            Ok(sol) => {
                let merit = sol.report.merit.as_ref().map(|m| (m.primary, m.secondary));
                if !quiet {
                    eprintln!(
                        "genmat: seed {seed} ({}/{total}): {} in {:.2} s",
                        i + 1,
                        merit.map_or("no merit".to_string(), |(p, s)| format!(
                            "merit {p:.1} / {s:.1}"
                        )),
                        start.elapsed().as_secs_f64()
                    );
                }
                seeds.push(SeedResult {
                    seed,
                    primary: merit.map(|m| m.0),
                    secondary: merit.map(|m| m.1),
                    error: None,
                    seconds: start.elapsed().as_secs_f64(),
                });
                let better = match &best {
                    None => true,
                    Some((b, _)) => match (&sol.report.merit, &b.report.merit) {
                        (Some(x), Some(y)) => x.cmp_merit(y).is_lt(),
                        _ => false,
                    },
                };
                if better {
                    best = Some((sol, seed));
                }
            }
            Err(e @ Error::TimeLimit { .. }) => {
                if !quiet {
                    eprintln!("genmat: seed {seed} ({}/{total}): {e}", i + 1);
                }
                seeds.push(SeedResult {
                    seed,
                    primary: None,
                    secondary: None,
                    error: Some(e.to_string()),
                    seconds: start.elapsed().as_secs_f64(),
                });
                first_error.get_or_insert(e);
            }
            Err(e) => return Err(e),
        }
    }
    match best {
        Some((sol, seed)) => Ok((sol, seed, seeds)),
        None => Err(first_error.expect("a seed ran")),
    }
}

fn parse_writable(s: &str) -> std::result::Result<Format, String> {
    let f: Format = s.parse().map_err(|e: Error| e.to_string())?;
    if f.is_writable() {
        Ok(f)
    } else {
        Err(format!("{f} is read, not written"))
    }
}

/// A spec's names when they are names (not the indices a count gives).
fn named(names: &[String]) -> Option<Vec<String>> {
    let plain = names.iter().enumerate().all(|(i, n)| *n == i.to_string());
    (!plain).then(|| names.to_vec())
}

/// The verified summary that goes into the output's metadata and the report.
/// Whether a spec's text sets `rows` (a TOML key at the top level, or a
/// MatBuilder profile, which has none).
fn text_sets_rows(text: &str) -> bool {
    text.lines().any(|l| {
        let l = l.trim_start();
        l.strip_prefix("rows")
            .is_some_and(|rest| rest.trim_start().starts_with('='))
    })
}

fn summary(sol: &Solution) -> serde_json::Value {
    serde_json::json!({
        "conditions": sol.report.conditions,
        "merit": sol.report.merit,
        "warnings": sol.warnings,
    })
}

/// The text of a `SPEC` argument and the name messages give it: the file,
/// or the bundled default when none is given.
pub fn read_spec_arg(spec: Option<&std::path::Path>) -> Result<(String, String)> {
    Ok(match spec {
        Some(p) => (read_text(p)?, p.display().to_string()),
        None => (
            DEFAULT_SPEC.to_string(),
            "constraints/default.toml (bundled)".to_string(),
        ),
    })
}

pub fn run(a: Args) -> Result<()> {
    let (text, source) = read_spec_arg(a.spec.as_deref())?;
    if let Some(n) = &a.name {
        genmat::formats::check_symbol(n)?;
    }
    let spec = parse_spec(&text, &source)?;
    super::common::check_outputs(&[
        ("-o", a.out.as_deref()),
        ("--report-json", a.report_json.as_deref()),
    ])?;
    // Bounded by default: without a time limit, the planned passes within
    // a cap.
    let mut options = a.search.options()?;
    let bar_shown = !a.quiet && std::io::stderr().is_terminal();
    if !bar_shown {
        eprintln!("genmat: solving {source}: {}", plan(&spec, &options));
    }
    let bar_ref = Mutex::new(
        bar_shown.then(|| super::common::spinner("{spinner} {prefix} {msg} [{elapsed}]", 120)),
    );
    let mut seed_results = None;
    let result = if let Some(range) = a.seed_range.clone() {
        if let Some(b) = bar_ref.lock().expect("progress lock").as_ref() {
            b.set_message(format!("seeds {}..{}", range.start, range.end));
        }
        solve_seeds(&spec, &options, range, a.quiet).map(|(sol, seed, seeds)| {
            options.seed = Some(seed);
            seed_results = Some(seeds);
            sol
        })
    } else {
        solve(&spec, &options, &|p| {
            if let Some(b) = bar_ref.lock().expect("progress lock").as_ref() {
                show_progress(b, p);
            }
        })
    };
    if let Some(b) = bar_ref.lock().expect("progress lock").take() {
        b.finish_and_clear();
    }
    let sol = result?;
    write_solution(&a, &spec, &options, &source, &sol)?;
    // The side report only once the matrices are written.
    if let Some(path) = &a.report_json {
        write_report(path, &source, &sol, seed_results.as_deref(), options.seed)?;
    }
    if a.quiet {
        let cut = match &sol.cut {
            Some(c) => format!(" (cut after {} passes)", c.passes_done),
            None => String::new(),
        };
        eprintln!("genmat: solved {source} in {:.2} s{cut}", sol.stats.seconds);
    } else {
        for w in &sol.warnings {
            eprintln!("genmat: warning: {}", w.message);
        }
        let far = genmat::solve::far_above_sobol(&spec, &sol.net)?;
        super::common::warn_far_above(&far, Some(spec.dim_names()), "Joe–Kuo Sobol'");
        eprintln!("{}", summary_line(&source, &text, &sol));
    }
    Ok(())
}

/// What the run will do, for its start line off a terminal.
fn plan(spec: &genmat::spec::Spec, options: &genmat::solve::SolveOptions) -> String {
    match (spec.construction(), options.time_limit) {
        (
            genmat::spec::Construction::Sobol {
                candidates,
                criterion,
                ..
            },
            _,
        ) => format!(
            "Sobol' direction numbers for {} dimensions, {candidates} candidates each, scored on {}",
            spec.n_dims(),
            if criterion == 0 {
                "the pairs' t sums".to_string()
            } else {
                format!("Joe and Kuo's D^({criterion})")
            }
        ),
        (_, Some(t)) => format!("the merit optimised until {} s", t.as_secs_f64()),
        (_, None) => format!(
            "{} improvement passes at effort {} (capped at {} s)",
            genmat::solve::planned_passes(options.effort),
            options.effort,
            genmat::limits::DEFAULT_CAP_SECS
        ),
    }
}

/// The bar's prefix (phase, pass, block) and message (candidates, merit,
/// column) for one progress report.
fn show_progress(b: &ProgressBar, p: &genmat::solve::SolveProgress) {
    match p.phase {
        Phase::Construct => b.set_prefix(format!("block {}/{}", p.block + 1, p.n_blocks)),
        Phase::Improve => b.set_prefix(format!(
            "improving, pass {} block {}/{}",
            p.pass + 1,
            p.block + 1,
            p.n_blocks
        )),
    }
    let merit = p
        .merit
        .map_or(String::new(), |(a, b)| format!(" merit {a:.1} / {b:.1}"));
    let column = if p.column > 0 {
        format!(" column {}/{} restarts {}", p.column, p.n_cols, p.restarts)
    } else {
        String::new()
    };
    b.set_message(format!("{} candidates{merit}{column}", p.candidates));
}

/// The net (or, for searched direction numbers in `--to joe-kuo`, the
/// whole table) to `-o` or standard output, with its metadata.
fn write_solution(
    a: &Args,
    spec: &genmat::spec::Spec,
    options: &genmat::solve::SolveOptions,
    source: &str,
    sol: &Solution,
) -> Result<()> {
    let source_code = matches!(a.to, Format::C | Format::Rust);
    let meta = JsonMetadata {
        seed: Some(options.seed.unwrap_or(spec.seed())),
        spec_hash: Some(spec.hash().to_string()),
        source: Some(format!("genmat solve {source}")),
        verified: Some(summary(sol)),
        t_summary: if source_code {
            genmat::verify::t_summary(&sol.net)
        } else {
            None
        },
        symbol: a.name.clone(),
        dim_names: named(spec.dim_names()),
    };
    write_output(a.out.as_deref(), |w| match (&sol.directions, a.to) {
        // Searched direction numbers: the whole table, which extends the
        // net past m.
        (Some(t), Format::JoeKuo) => genmat::formats::write_joe_kuo(
            t.entries(),
            &format!(
                "{} dimensions (dimension 1, the identity, has no line), searched on prefixes 1..{} by genmat solve",
                t.n_dims(),
                sol.net.n_cols()
            ),
            &meta,
            w,
        ),
        _ => write_net(&sol.net, a.to, &meta, w),
    })
}

/// `--report-json`: time, statistics, the cut, each seed's merit with
/// `--seed-range`, and the verified summary.
fn write_report(
    path: &std::path::Path,
    source: &str,
    sol: &Solution,
    seeds: Option<&[SeedResult]>,
    seed: Option<u64>,
) -> Result<()> {
    let mut report = serde_json::json!({
        "spec": source,
        "seconds": sol.stats.seconds,
        "stats": sol.stats,
        "cut": sol.cut,
    });
    if let Some(seeds) = seeds {
        report["seed"] = serde_json::json!(seed);
        report["seeds"] = serde_json::json!(seeds);
    }
    if let (Some(obj), serde_json::Value::Object(more)) = (report.as_object_mut(), summary(sol)) {
        obj.extend(more);
    }
    write_output(Some(path), |w| {
        serde_json::to_writer_pretty(&mut *w, &report)
            .map_err(|e| Error::io("writing the report", e.into()))?;
        w.write_all(b"\n")
            .map_err(|e| Error::io("writing the report", e))
    })
}

/// The closing line: the hard conditions, the net's shape, the soft
/// conditions' earnings, the merit per order, the baseline's excess and
/// the cut.
fn summary_line(source: &str, text: &str, sol: &Solution) -> String {
    let secs = sol.stats.seconds;
    let hard = sol.report.conditions.iter().filter(|c| c.hard).count();
    let soft: Vec<_> = sol.report.conditions.iter().filter(|c| !c.hard).collect();
    let mut line = match hard {
        0 => format!("genmat: solved {source} in {secs:.2} s: no hard condition"),
        1 => format!("genmat: solved {source} in {secs:.2} s: the hard condition is met"),
        n => format!("genmat: solved {source} in {secs:.2} s: all {n} hard conditions met"),
    };
    // The net's shape, rows included: `rows` defaults to m, which a
    // renderer loading 32-bit coordinates should know.
    line += &format!(
        " (base {}, m = {}, {} rows{})",
        sol.net.field().base(),
        sol.net.n_cols(),
        sol.net.n_rows(),
        if text_sets_rows(text) {
            ""
        } else {
            ": the default, m; set `rows` for more digits"
        }
    );
    if !soft.is_empty() {
        let earned: f64 = soft.iter().filter_map(|c| c.earned).sum();
        let weight: f64 = soft.iter().filter_map(|c| c.weight).sum();
        line += &format!(", soft conditions earned {earned:.3} of weight {weight:.3}");
    }
    if let Some(m) = &sol.report.merit {
        let parts: Vec<String> = m
            .by_order
            .iter()
            .map(|(q, o)| {
                format!(
                    "order {q}: max t {} / sum {} at k = {}",
                    o.max.last().copied().unwrap_or(0),
                    o.sum.last().copied().unwrap_or(0),
                    m.to
                )
            })
            .collect();
        line += &format!(
            "; merit {:.1} / {:.1} ({})",
            m.primary,
            m.secondary,
            parts.join(", ")
        );
        if let Some(b) = &m.baseline {
            line += &format!("; {} above {} (0 = nowhere worse)", b.excess, b.name);
        }
    }
    if let Some(c) = &sol.cut {
        line += &format!(
            "; the time limit stopped the optimisation after {} improvement pass{} ({} candidates)",
            c.passes_done,
            if c.passes_done == 1 { "" } else { "es" },
            c.candidates
        );
    }
    line
}
