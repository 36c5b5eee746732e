//! `genmat verify`: exact t-values of a net, its projections and prefixes.

use std::io::IsTerminal;
use std::sync::Mutex;
use std::time::Instant;

use genmat::Result;
use genmat::verify::{Report, VerifyOptions};

use super::common::{MatrixArgs, write_output};

/// `writeln!` into a `String`, which cannot fail.
macro_rules! line {
    ($($t:tt)*) => {{
        let _ = writeln!($($t)*);
    }};
}

#[derive(clap::Args, Debug)]
#[command(
    about = "Exact t-values of a net, of its projections up to an order, and of its prefixes"
)]
pub struct Args {
    #[command(flatten)]
    source: MatrixArgs,
    /// Projections of every order up to K (default 2).
    #[arg(long = "max-order", value_name = "K", default_value_t = 2)]
    max_order: usize,
    /// Also the t-value at every prefix size k = 1..m (the first b^k points).
    #[arg(long)]
    prefixes: bool,
    /// Compute the t-value of the whole net however long it takes (it is
    /// skipped past about 2e9 shapes otherwise); a spinner shows the time.
    #[arg(long)]
    whole: bool,
    /// Count points per elementary interval instead of ranks (b^m up to 2^24).
    #[arg(long = "brute-force")]
    brute_force: bool,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Worker threads (default: all cores).
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Also check every condition of this spec (TOML or MatBuilder profile).
    #[arg(long, value_name = "SPEC")]
    spec: Option<std::path::PathBuf>,
    /// How many of the worst projections are listed (default: 10 in the
    /// table, a million in JSON; max and sum always cover every one).
    #[arg(long, value_name = "N")]
    worst: Option<usize>,
    /// Also, per order, the max and sum of t at every prefix size
    /// k = 1..m, the count of projections per t at m, and the worst t of
    /// each dimension with the dimensions before it. Pairs of base-2 nets
    /// cost no more than at m alone.
    #[arg(long)]
    profile: bool,
    /// Compute shard I of N only (I from 1), as JSON for `genmat merge`:
    /// every N-th block of 4096 projections, the whole-net t-values and
    /// the spec's checks in shard 1.
    #[arg(long, value_name = "I/N", value_parser = parse_shard)]
    shard: Option<genmat::verify::shard::Shard>,
}

fn parse_shard(text: &str) -> std::result::Result<genmat::verify::shard::Shard, String> {
    genmat::verify::shard::Shard::parse(text).map_err(|e| e.to_string())
}

pub fn run(a: Args) -> Result<()> {
    if a.shard.is_some() && !a.json {
        return Err(genmat::Error::invalid(
            "--shard writes a shard's JSON for `genmat merge`: add --json",
        ));
    }
    let sel = a.source.load(None)?;
    let net = &sel.net;
    let options = verify_options(&a);
    let worst = a.worst.unwrap_or(10);
    let first = a.shard.is_none_or(|s| s.is_first());
    let spinner = (a.whole && std::io::stderr().is_terminal()).then(|| whole_spinner(net));
    // A bar on a terminal, one order after another ("order 2 of 3"): its
    // time left is the order's under way, since the orders differ in cost
    // per projection.
    let last_order = a.max_order.min(net.n_dims());
    let bar = std::io::stderr().is_terminal().then(order_bar);
    let order_shown = Mutex::new(0usize);
    let start = Instant::now();
    // Dimensions as the user numbered them: --dims selects and renumbers
    // on load, so map back.
    let original: Vec<usize> = match &a.source.dims {
        Some(d) => d.0.clone(),
        None => (0..net.n_dims()).collect(),
    };
    let doc = genmat::verify::document(net, &options, &original, &|p| {
        if let Some(b) = &bar {
            let mut shown = order_shown.lock().expect("progress lock");
            if *shown != p.order {
                *shown = p.order;
                b.set_draw_target(indicatif::ProgressDrawTarget::stderr());
                b.reset();
                b.set_length(p.total as u64);
                b.set_message(format!("{} of {last_order}", p.order));
            }
            b.set_position(p.done as u64);
        }
    })?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    if let Some(b) = spinner {
        b.finish_and_clear();
    }
    let (checked, spec_names) = match &a.spec {
        Some(p) if first => {
            let (r, names) = check_spec(p, net, a.threads)?;
            (Some(r), Some(names))
        }
        _ => (None, None),
    };
    // Names by the user's numbering: the spec's, else the file's.
    let names = spec_names.or_else(|| sel.names.as_ref().map(|n| by_user_numbering(n, &original)));
    let text = if a.json {
        let mut v = doc;
        if let Some(c) = &checked {
            v["constraints"] = serde_json::to_value(&c.conditions).expect("constraints serialize");
            if let Some(m) = &c.merit {
                v["merit"] = serde_json::to_value(m).expect("merit serializes");
            }
        }
        serde_json::to_string_pretty(&v).expect("JSON") + "\n"
    } else {
        let internal = |e: serde_json::Error| genmat::Error::Internal(e.to_string());
        let degenerate: Vec<genmat::verify::degenerate::Degenerate> =
            serde_json::from_value(doc["degenerate"].clone()).map_err(internal)?;
        let report: Report = serde_json::from_value(doc).map_err(internal)?;
        let mut t = table(
            &report,
            &sel.source,
            worst,
            &degenerate,
            names.as_deref(),
            start.elapsed().as_secs_f64(),
        );
        if let Some(r) = &checked {
            t += &conditions_table(r);
        }
        t
    };
    write_output(None, |w| {
        w.write_all(text.as_bytes())
            .map_err(|e| genmat::Error::io("writing the report", e))
    })?;
    match &checked {
        Some(r) if !r.hard_ok() => Err(failed(r)),
        _ => Ok(()),
    }
}

/// What the flags ask of the verifier. The table lists the worst few;
/// JSON lists every projection up to a million of them, the worst million
/// past that (max and sum cover all).
fn verify_options(a: &Args) -> VerifyOptions {
    VerifyOptions {
        max_order: a.max_order,
        dims: None,
        prefixes: a.prefixes,
        brute_force: a.brute_force,
        threads: a.threads,
        keep_worst: Some(
            a.worst
                .unwrap_or(if a.json { 1_000_000 } else { 10 })
                .max(1),
        ),
        max_shapes: if a.whole { f64::INFINITY } else { 2e9 },
        profile: a.profile,
        shard: a.shard,
    }
}

/// The file's names (one per selected dimension) by the user's numbering
/// (`original[p]` is the dimension selected p-th; the others by index).
fn by_user_numbering(n: &[String], original: &[usize]) -> Vec<String> {
    let top = original.iter().copied().max().unwrap_or(0);
    let mut v: Vec<String> = (0..=top).map(|i| i.to_string()).collect();
    for (p, &o) in original.iter().enumerate() {
        v[o] = n[p].clone();
    }
    v
}

/// The spinner of `--whole`, which has no count to show.
fn whole_spinner(net: &genmat::DigitalNet) -> indicatif::ProgressBar {
    let b = super::common::spinner("{spinner} {msg} [{elapsed}]", 200);
    b.set_message(format!(
        "the t of all {} dimensions at m = {}: the search visits up to about {:.1e} shapes",
        net.n_dims(),
        net.n_cols(),
        genmat::verify::whole_net_shapes(net.n_dims(), net.n_cols())
    ));
    b
}

/// The per-order bar, hidden until the first order reports.
fn order_bar() -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::hidden();
    b.set_style(
        indicatif::ProgressStyle::with_template(
            "order {msg} [{bar:30}] {human_pos}/{human_len} projections, {elapsed} elapsed, {eta} left",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    b
}

/// `--spec`: each of its conditions on the net, and its dimension names.
/// A spec that does not fit the net is an input error naming the file.
fn check_spec(
    path: &std::path::Path,
    net: &genmat::DigitalNet,
    threads: Option<usize>,
) -> Result<(genmat::verify::spec_check::SpecReport, Vec<String>)> {
    let name = path.display().to_string();
    let spec = genmat::spec::parse_spec(&super::common::read_text(path)?, &name)?;
    let r = genmat::verify::spec_check::check_spec(net, &spec, threads).map_err(|e| match e {
        genmat::Error::Input(ie) => genmat::Error::invalid(format!("{name}: {}", ie.message)),
        other => other,
    })?;
    Ok((r, spec.dim_names().to_vec()))
}

/// Exit 5's error: every hard condition and fixed matrix of the spec
/// that the net fails.
fn failed(r: &genmat::verify::spec_check::SpecReport) -> genmat::Error {
    let failed: Vec<String> = r
        .conditions
        .iter()
        .filter(|c| c.hard && !c.ok)
        .map(|c| c.name.clone())
        .chain(r.fixed.iter().filter(|f| !f.ok).map(|f| {
            let (i, c) = f.first_difference.unwrap_or((0, 0));
            format!(
                "fixed dimension {} ({}) differs from the given matrix (first at row {i}, column {c})",
                f.dim, f.name
            )
        }))
        .collect();
    genmat::Error::CheckFailed(format!(
        "{} hard check{} of the spec fail{}: {}",
        failed.len(),
        if failed.len() == 1 { "" } else { "s" },
        if failed.len() == 1 { "s" } else { "" },
        failed.join(", ")
    ))
}

/// The conditions and merit of a spec, as a table.
fn conditions_table(r: &genmat::verify::spec_check::SpecReport) -> String {
    use std::fmt::Write as _;
    let mut t = String::new();
    for f in &r.fixed {
        let status = if f.ok { "ok  " } else { "FAIL" };
        line!(
            t,
            "{status} fixed dimension {} ({}) keeps the given matrix",
            f.dim,
            f.name
        );
    }
    line!(t, "\nconditions of the spec:");
    for c in &r.conditions {
        let kind = if c.hard { "hard" } else { "soft" };
        // A soft condition is asked "as well as can be": short of it is
        // not a failure (the exit code is 0), so it does not read as one.
        let status = match (c.ok, c.hard) {
            (true, _) => "ok",
            (false, true) => "FAIL",
            (false, false) => "short",
        };
        let detail = match (c.weight, c.earned) {
            (Some(w), Some(e)) => format!("worst t {}, earned {e:.3} of weight {w:.3}", c.t),
            _ if c.ok => format!("worst t {}", c.t),
            _ => format!("worst t {}, fails at k = {:?}", c.t, c.failed_at),
        };
        line!(t, "  {status:<5} {kind}  {:<32} {detail}", c.name);
    }
    if let Some(m) = &r.merit {
        line!(
            t,
            "\nmerit ({}, prefixes {}..{}{}): {:.1} / {:.1}",
            if m.power == 1.0 {
                m.aggregate.to_string()
            } else {
                format!("{}, power {}", m.aggregate, m.power)
            },
            m.from,
            m.to,
            m.all_pairs_at
                .map_or(String::new(), |k| format!(", every pair at k = {k}")),
            m.primary,
            m.secondary
        );
        if let Some(b) = &m.baseline {
            line!(
                t,
                "  above {} (max and sum of t per order and prefix, summed; 0 = nowhere worse): {}",
                b.name,
                b.excess
            );
        }
        for (q, o) in &m.by_order {
            line!(
                t,
                "  order {q} ({} projections, weight {}): max t by k {:?}",
                o.count,
                o.weight,
                o.max
            );
            line!(t, "  {:>w$}sum t by k {:?}", "", o.sum, w = 0);
        }
        if m.soft_penalty > 0.0 {
            line!(t, "  soft conditions add {:.3}", m.soft_penalty);
        }
    }
    t
}

fn table(
    r: &Report,
    source: &str,
    worst: usize,
    degenerate: &[genmat::verify::degenerate::Degenerate],
    names: Option<&[String]>,
    seconds: f64,
) -> String {
    use std::fmt::Write as _;
    let mut s = String::new();
    line!(
        s,
        "{source}: base {}, m = {} ({}^{} points), s = {} dimensions",
        r.base,
        r.m,
        r.base,
        r.m,
        r.s
    );
    match r.t {
        Some(t) => line!(s, "t of the whole net: {t}"),
        None => line!(s, "t of the whole net: not computed"),
    }
    let mut sorted: Vec<_> = r.projections.iter().filter(|p| p.dims.len() > 1).collect();
    sorted.sort_by(|a, b| b.t.cmp(&a.t).then(a.dims.cmp(&b.dims)));
    if !sorted.is_empty() && worst > 0 {
        line!(s, "\nworst projections:");
        line!(s, "{:>4}  dims", "t");
        for p in sorted.iter().take(worst) {
            let d: Vec<String> = p.dims.iter().map(|d| d.to_string()).collect();
            let named: Vec<String> = p
                .dims
                .iter()
                .filter_map(|&d| names.and_then(|n| n.get(d)).cloned())
                .collect();
            if named.len() == p.dims.len()
                && named.iter().zip(&p.dims).any(|(n, d)| *n != d.to_string())
            {
                line!(s, "{:>4}  {}  ({})", p.t, d.join(","), named.join(" x "));
            } else {
                line!(s, "{:>4}  {}", p.t, d.join(","));
            }
        }
    }
    line!(
        s,
        "\n{:>5}  {:>9}  {:>5}  {:>7}",
        "order",
        "count",
        "max t",
        "sum t"
    );
    for (order, max) in &r.max_t_by_order {
        let count = r.count_by_order[order];
        line!(
            s,
            "{order:>5}  {count:>9}  {max:>5}  {:>7}",
            r.sum_t_by_order[order]
        );
    }
    if let Some(pre) = &r.prefixes {
        line!(s, "\nprefixes (first b^k points):");
        let cells: Vec<String> = pre
            .iter()
            .map(|p| {
                format!(
                    "k={}:{}",
                    p.m,
                    p.t.map_or("-".to_string(), |t| t.to_string())
                )
            })
            .collect();
        line!(s, "  {}", cells.join(" "));
    }
    for n in &r.notes {
        line!(s, "note: {n}");
    }
    for d in degenerate.iter().take(20) {
        line!(
            s,
            "warning: {}",
            genmat::verify::degenerate::describe(d, r.base as usize, None)
        );
    }
    if degenerate.len() > 20 {
        line!(
            s,
            "warning: ... and {} more degenerate pairs (--json lists them all)",
            degenerate.len() - 20
        );
    }
    line!(s, "\n({seconds:.3} s)");
    s
}
