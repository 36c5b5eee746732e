//! `genmat report`: the error-against-run-time study, CSV and SVG plots.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::sync::Mutex;

use indicatif::{ProgressBar, ProgressStyle};
use serde::Deserialize;
use toml::Spanned;

use genmat::error::Location;
use genmat::eval::samplers::NetSampler;
use genmat::eval::{
    INTEGRANDS, SAMPLERS, SCENE_DIMS, Sampler, SceneDims, Study, run_study, sampler, to_csv,
};
use genmat::formats::{Loaded, ReadOptions, read_str};
use genmat::points::Randomization;
use genmat::{DigitalNet, Error, Result};

use super::common::{read_text, write_output};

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

/// The most replicates a study takes: at 2^24 points each, 100,000 of
/// them are days of work, so more is taken for a typo.
const MAX_REPLICATES: usize = 100_000;

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct Config {
    samplers: Option<Spanned<Vec<String>>>,
    matrices: Option<Spanned<Vec<String>>>,
    randomize: Option<Spanned<Vec<String>>>,
    integrands: Option<Spanned<Vec<String>>>,
    dims: Option<Spanned<Vec<usize>>>,
    min_log2_n: Option<Spanned<u32>>,
    max_log2_n: Option<Spanned<u32>>,
    replicates: Option<Spanned<usize>>,
    seed: Option<u64>,
    scene_spec: Option<Spanned<String>>,
}

/// A key's value, without its place.
fn value<T: Clone>(x: &Option<Spanned<T>>) -> Option<T> {
    x.as_ref().map(|v| v.get_ref().clone())
}

/// Where a key's value stands in the study file, when it is there.
fn span<T>(x: &Option<Spanned<T>>) -> Option<std::ops::Range<usize>> {
    x.as_ref().map(|v| v.span())
}

pub fn run(a: Args) -> Result<()> {
    let (cfg, cfg_name, cfg_dir, text) = match &a.config {
        None => (
            Config::default(),
            String::new(),
            PathBuf::from("."),
            String::new(),
        ),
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
                text,
            )
        }
    };
    // The line a key's value starts on, when the study file gave it.
    let line = |span: Option<std::ops::Range<usize>>| {
        span.map(|s| text[..s.start].matches('\n').count() + 1)
    };
    let at_line = |line: Option<usize>, msg: String| {
        Error::input_at(
            Location {
                source: Some(if cfg_name.is_empty() {
                    "report".to_string()
                } else {
                    cfg_name.clone()
                }),
                line,
                column: None,
            },
            msg,
        )
    };
    let at = |msg: String| at_line(None, msg);
    let names =
        value(&cfg.samplers).unwrap_or_else(|| SAMPLERS.iter().map(|s| s.to_string()).collect());
    let samplers_line = line(span(&cfg.samplers));
    let mut samplers: Vec<Box<dyn Sampler>> = Vec::new();
    for n in &names {
        samplers.push(sampler(n).ok_or_else(|| {
            at_line(
                samplers_line,
                format!(
                    "unknown sampler `{n}`: expected one of {}",
                    SAMPLERS.join(", ")
                ),
            )
        })?);
    }
    // The scene's dimensions by the spec's names, the same layout for
    // every sampler (as in the renderer the spec describes).
    let scene = match &cfg.scene_spec {
        None => SceneDims::default(),
        Some(f) => {
            let path = cfg_dir.join(f.get_ref());
            let spec = genmat::spec::parse_spec(&read_text(&path)?, &path.display().to_string())?;
            let names = spec.dim_names();
            let find = |want: &str| -> Option<usize> {
                names.iter().position(|n| n == want).or_else(|| {
                    // light_u also matches light1_u, the first of several lights.
                    let (stem, axis) = want.rsplit_once('_')?;
                    names
                        .iter()
                        .position(|n| n.starts_with(stem) && n.ends_with(&format!("_{axis}")))
                })
            };
            let mut scene = SceneDims {
                at: [0; 7],
                of: spec.n_dims(),
            };
            for (slot, want) in scene.at.iter_mut().zip(SCENE_DIMS) {
                *slot = find(want).ok_or_else(|| {
                    at_line(
                        line(Some(f.span())),
                        format!(
                            "scene_spec {}: no dimension named `{want}` (the scene reads {})",
                            path.display(),
                            SCENE_DIMS.join(", ")
                        ),
                    )
                })?;
            }
            scene
        }
    };
    let randomize_line = line(span(&cfg.randomize));
    // Checked here, whether or not there are matrix files to use them on.
    let randomizations = value(&cfg.randomize)
        .unwrap_or_else(|| vec!["owen".into()])
        .into_iter()
        .map(|r| {
            let kind: Randomization = r
                .parse()
                .map_err(|e: Error| at_line(randomize_line, e.to_string()))?;
            Ok((r, kind))
        })
        .collect::<Result<Vec<_>>>()?;
    let files = value(&cfg.matrices).unwrap_or_default();
    if !files.is_empty() && randomizations.is_empty() {
        return Err(at_line(
            randomize_line,
            "`randomize` is empty: each file under `matrices` needs at least one (\"none\" for the plain net)".into(),
        ));
    }
    let mut min_s = genmat::eval::samplers::SOBOL_DIMS;
    for file in files {
        let path = cfg_dir.join(&file);
        let name = path.display().to_string();
        let net: DigitalNet =
            match read_str(&read_text(&path)?, &name, None, ReadOptions::default())? {
                Loaded::Net(n) => n,
                Loaded::Sobol { table, .. } => DigitalNet::sobol(
                    &table,
                    &(0..table.n_dims().min(64)).collect::<Vec<_>>(),
                    32,
                    32,
                )?,
            };
        min_s = min_s.min(net.n_dims());
        let stem = path
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or(file.clone());
        for (r, kind) in &randomizations {
            samplers.push(Box::new(NetSampler::randomized(
                &format!("{stem}-{r}"),
                net.clone(),
                *kind,
            )));
        }
    }
    if samplers.is_empty() {
        return Err(at_line(
            samplers_line,
            "the study has no sampler: `samplers` is empty and no `matrices` are given".into(),
        ));
    }
    let integrands = value(&cfg.integrands)
        .unwrap_or_else(|| INTEGRANDS.iter().map(|s| s.to_string()).collect());
    for i in &integrands {
        if !INTEGRANDS.contains(&i.as_str()) {
            return Err(at_line(
                line(span(&cfg.integrands)),
                format!(
                    "unknown integrand `{i}`: expected one of {}",
                    INTEGRANDS.join(", ")
                ),
            ));
        }
    }
    let (lo, hi, reps, dims) = if a.quick {
        (4, 13, 8, vec![2, 4])
    } else {
        (4, 18, 24, vec![2, 4, 8])
    };
    let study = Study {
        integrands,
        dims: value(&cfg.dims).unwrap_or(dims),
        log2_n: value(&cfg.min_log2_n).unwrap_or(lo)..=value(&cfg.max_log2_n).unwrap_or(hi),
        replicates: value(&cfg.replicates).unwrap_or(reps),
        seed: cfg.seed.unwrap_or(1),
        scene,
    };
    if study.log2_n.is_empty() || *study.log2_n.end() > 24 {
        return Err(at_line(
            line(span(&cfg.max_log2_n).or(span(&cfg.min_log2_n))),
            "expected min_log2_n <= max_log2_n <= 24".into(),
        ));
    }
    let needs = study.dims.iter().copied().max().unwrap_or(0).max(
        if study.integrands.iter().any(|i| i == "scene") {
            scene.of
        } else {
            0
        },
    );
    if study.dims.iter().any(|&d| d == 0 || d > 64) {
        return Err(at_line(
            line(span(&cfg.dims)),
            "dims must be between 1 and 64".into(),
        ));
    }
    if needs > min_s {
        return Err(at(format!(
            "the study needs {needs} dimensions (dims, or the scene's: 7, or scene_spec's count); a matrix file has only {min_s}"
        )));
    }
    if !(1..=MAX_REPLICATES).contains(&study.replicates) {
        return Err(at_line(
            line(span(&cfg.replicates)),
            format!(
                "replicates = {}: expected 1 to {MAX_REPLICATES}",
                study.replicates
            ),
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
