//! `genmat compare`: a net against a baseline, per order and prefix.

use std::path::PathBuf;

use genmat::dims::check_dims;
use genmat::formats::{self, ReadOptions};
use genmat::verify::compare::{Comparison, WalshComparison, compare};
use genmat::{DigitalNet, Error, Result};

use super::common::{DimList, read_text, write_output};

#[derive(clap::Args, Debug)]
#[command(
    about = "Compare a net with a baseline (a matrix file, or `sobol` for Joe–Kuo Sobol'): max and sum of t per order and prefix",
    after_help = "With --fail-if-worse the exit code is 5 when the net's max or sum of t is above the baseline's \
                  for any order and prefix compared."
)]
pub struct Args {
    /// The net: a matrix file in any readable format.
    #[arg(value_name = "NET")]
    net: PathBuf,
    /// The baseline: a matrix file, or `sobol` for Joe–Kuo Sobol' with as
    /// many dimensions, columns and rows as NET.
    #[arg(value_name = "BASELINE")]
    baseline: String,
    /// Projections of every order from 2 up to K (default 3).
    #[arg(long = "max-order", value_name = "K", default_value_t = 3)]
    max_order: usize,
    /// Compare at every prefix size k = 1..m (default: the full net only).
    #[arg(long)]
    prefixes: bool,
    /// Dimensions to compare, 0-based (default: all of NET's).
    #[arg(long, value_name = "LIST", value_parser = super::common::parse_dims_arg)]
    dims: Option<DimList>,
    /// Columns to use (default: NET's m).
    #[arg(long = "m", value_name = "K")]
    n_cols: Option<usize>,
    /// One JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Exit with code 5 when the net is worse on any compared max or sum.
    #[arg(long = "fail-if-worse")]
    fail_if_worse: bool,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
}

fn load(path: &std::path::Path) -> Result<DigitalNet> {
    Ok(load_named(path)?.0)
}

fn load_named(path: &std::path::Path) -> Result<(DigitalNet, Option<Vec<String>>)> {
    let name = path.display().to_string();
    let text = read_text(path)?;
    let names = formats::dim_names_in(&text);
    Ok((load_text(&text, &name)?, names))
}

fn load_text(text: &str, name: &str) -> Result<DigitalNet> {
    formats::read_str(text, name, None, ReadOptions::default())
        .map_err(|e| e.in_source(name))?
        .into_net()
}

pub fn run(a: Args) -> Result<()> {
    let (net, names) = load_named(&a.net)?;
    let m = a.n_cols.unwrap_or(net.n_cols());
    if m == 0 || m > net.n_cols() {
        return Err(Error::invalid(format!(
            "--m {m}: expected 1 to the net's {} columns",
            net.n_cols()
        )));
    }
    let baseline = if a.baseline == "sobol" {
        genmat::verify::compare::sobol_baseline(&net, m)?
    } else {
        load(std::path::Path::new(&a.baseline))?
    };
    check_same_base(&a, &net, &baseline)?;
    if m > baseline.n_cols() {
        return Err(Error::invalid(format!(
            "{}: the baseline has {} columns, fewer than the m = {m} compared",
            a.baseline,
            baseline.n_cols()
        )));
    }
    let dims: Vec<usize> = match &a.dims {
        Some(d) => d.0.clone(),
        None => (0..net.n_dims()).collect(),
    };
    check_dims(&dims, net.n_dims(), "the net")?;
    check_dims(&dims, baseline.n_dims(), "the baseline")?;
    if a.max_order < 2 {
        return Err(Error::invalid(format!(
            "--max-order {}: expected at least 2",
            a.max_order
        )));
    }
    let orders: Vec<usize> = (2..=a.max_order.min(dims.len())).collect();
    let (from, to) = if a.prefixes { (1, m) } else { (m, m) };
    let net_m = net.with_cols(m)?;
    let base_m = baseline.with_cols(m)?;
    let c = compare(&net_m, &base_m, &dims, &orders, from, to, a.threads)?;
    let far = genmat::verify::compare::far_above(&net_m, &base_m, &dims, 4, 2, m, a.threads)?;
    super::common::warn_far_above(&far, names.as_deref(), &a.baseline);
    let text = if a.json {
        let v = serde_json::json!({
            "net": a.net.display().to_string(),
            "baseline": a.baseline,
            "m": m,
            "dims": c.dims,
            "rows": c.rows,
            "net_is_worse": c.net_is_worse,
            "regressions": c.regressions,
            "walsh": c.walsh,
            "dim_names": names,
        });
        serde_json::to_string_pretty(&v).expect("JSON") + "\n"
    } else {
        table(
            &c,
            &a.net.display().to_string(),
            &a.baseline,
            m,
            names.as_deref(),
        )
    };
    write_output(None, |w| {
        w.write_all(text.as_bytes())
            .map_err(|e| Error::io("writing the comparison", e))
    })?;
    if a.fail_if_worse && c.net_is_worse {
        return Err(worse_than(&c, &a.baseline));
    }
    Ok(())
}

/// Both nets in one base, or the error at the net's line that states
/// its base (where a line does).
fn check_same_base(a: &Args, net: &DigitalNet, baseline: &DigitalNet) -> Result<()> {
    if net.base() != baseline.base() {
        let why = format!(
            "base {}, and {} base {}: t-values compare only in one base",
            net.base(),
            if a.baseline == "sobol" {
                "Joe–Kuo Sobol' is"
            } else {
                a.baseline.as_str()
            },
            baseline.base()
        );
        // The net's file, at the line that states its base where one does.
        let source = a.net.display().to_string();
        return Err(
            match std::fs::read_to_string(&a.net)
                .ok()
                .and_then(|t| formats::base_line(&t))
            {
                Some(line) => Error::at_line(&source, line, why),
                None => Error::invalid(format!("{source} is {why}")),
            },
        );
    }
    Ok(())
}

/// `--fail-if-worse`'s error: the first five cells where the net is
/// worse than `baseline`.
fn worse_than(c: &Comparison, baseline: &str) -> Error {
    let worst: Vec<String> = c
        .rows
        .iter()
        .filter(|r| r.net_is_worse())
        .take(5)
        .map(|r| {
            format!(
                "order {} at k = {}: max {} vs {}, sum {} vs {}",
                r.order, r.k, r.net_max, r.base_max, r.net_sum, r.base_sum
            )
        })
        .collect();
    Error::CheckFailed(format!(
        "the net is worse than {} ({}{})",
        baseline,
        worst.join("; "),
        if c.rows.iter().filter(|r| r.net_is_worse()).count() > 5 {
            "; ..."
        } else {
            ""
        }
    ))
}

fn table(c: &Comparison, net: &str, base: &str, m: usize, names: Option<&[String]>) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    let _ = writeln!(
        s,
        "net: {net}\nbaseline: {base}\n{} dimensions, m = {m}\n",
        c.dims.len()
    );
    let _ = writeln!(
        s,
        "{:>5} {:>3} {:>6}  {:>9} {:>9}  {:>9} {:>9}  {:>6} {:>6} {:>6}",
        "order",
        "k",
        "count",
        "net max",
        "base max",
        "net sum",
        "base sum",
        "better",
        "equal",
        "worse"
    );
    for r in &c.rows {
        let _ = writeln!(
            s,
            "{:>5} {:>3} {:>6}  {:>9} {:>9}  {:>9} {:>9}  {:>6} {:>6} {:>6}{}",
            r.order,
            r.k,
            r.count,
            r.net_max,
            r.base_max,
            r.net_sum,
            r.base_sum,
            r.better,
            r.equal,
            r.worse,
            if r.net_is_worse() { "  worse" } else { "" }
        );
    }
    if !c.regressions.is_empty() {
        let _ = writeln!(s, "\nlargest regressions at k = {}:", c.regressions[0].k);
        for r in &c.regressions {
            let d: Vec<String> = r
                .dims
                .iter()
                .map(|&d| super::common::label(d, names))
                .collect();
            let _ = writeln!(s, "  t {} vs {}  {}", r.net_t, r.base_t, d.join(", "));
        }
    }
    match &c.walsh {
        Some(w) => walsh_table(&mut s, w),
        None if !c.rows.is_empty() => {
            let _ = writeln!(
                s,
                "\nWalsh figure: not computed (points times dimensions above 2^30)"
            );
        }
        None => {}
    }
    let _ = writeln!(
        s,
        "\n{}",
        if c.net_is_worse {
            "the net is worse than the baseline on at least one max or sum"
        } else {
            "the net is no worse than the baseline on every max and sum"
        }
    );
    s
}

/// The Walsh figure's rows and geometric means, under [`table`]'s t rows.
fn walsh_table(s: &mut String, w: &WalshComparison) {
    use std::fmt::Write as _;
    let _ = writeln!(
        s,
        "\nWalsh figure (Owen-scrambled variance of a smooth model integrand; lower is better):"
    );
    let _ = writeln!(
        s,
        "{:>5} {:>3}  {:>10} {:>10}  {:>6}",
        "order", "k", "net", "base", "ratio"
    );
    for r in &w.rows {
        let _ = writeln!(
            s,
            "{:>5} {:>3}  {:>10.3e} {:>10.3e}  {:>6}",
            r.order,
            r.k,
            r.net,
            r.base,
            if r.base > 0.0 {
                format!("{:.2}", r.net / r.base)
            } else {
                "-".into()
            }
        );
    }
    let g: Vec<String> = w
        .geomean
        .iter()
        .map(|(q, v)| format!("order {q} {v:.2}"))
        .collect();
    let _ = writeln!(
        s,
        "geometric mean of the ratio over k = 1..{}: {}",
        w.rows.last().map_or(0, |r| r.k),
        g.join(", ")
    );
}
