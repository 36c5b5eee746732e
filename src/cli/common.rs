//! What several subcommands share: reading a matrix source, selecting
//! dimensions and columns, and writing output atomically.

use std::fs;
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use genmat::dims::{check_dims, parse_dim_list};
use genmat::error::Location;
use genmat::formats::{self, Format, Loaded, ReadOptions};
use genmat::{DigitalNet, Error, JoeKuoTable, Result};

/// Where matrices come from: a file, or the embedded Joe–Kuo Sobol' table.
#[derive(clap::Args, Debug, Clone)]
pub struct MatrixArgs {
    /// A matrix file: json, dnet, matbuilder, latnet or Joe–Kuo direction
    /// numbers, detected by content (`-` reads standard input).
    #[arg(
        value_name = "MATRICES",
        required_unless_present = "sobol",
        conflicts_with = "sobol"
    )]
    pub matrices: Option<PathBuf>,
    /// Use Sobol' points from the embedded Joe–Kuo table new-joe-kuo-6.21201
    /// (with --dims; m = 32 columns unless --m or -n says otherwise, and
    /// max(m, 32) rows unless --rows).
    #[arg(long)]
    pub sobol: bool,
    /// The format of MATRICES, overriding detection; read: json, dnet,
    /// matbuilder, latnet, latnet-explicit, joe-kuo, cmx.
    #[arg(long, value_name = "FORMAT", value_parser = parse_format)]
    pub from: Option<Format>,
    /// The base, for MatBuilder files without a `# p=` header.
    #[arg(long, value_name = "B")]
    pub base: Option<u32>,
    /// Dimensions to keep, 0-based: `0-9,21190-21200`.
    #[arg(long, value_name = "LIST", value_parser = parse_dims)]
    pub dims: Option<DimList>,
    /// Keep the first K columns (the first b^K points).
    #[arg(long = "m", value_name = "K")]
    pub n_cols: Option<usize>,
    /// Digits per coordinate (Sobol': default max(m, 32)).
    #[arg(long = "rows", value_name = "R")]
    pub n_rows: Option<usize>,
}

fn parse_format(s: &str) -> std::result::Result<Format, String> {
    let f = s.parse::<Format>().map_err(|e| e.to_string())?;
    if matches!(f, Format::C | Format::Rust) {
        return Err(format!(
            "{f} is written, not read: expected json, dnet, matbuilder, latnet, latnet-explicit, joe-kuo or cmx"
        ));
    }
    Ok(f)
}

/// A parsed `--dims` value (a newtype, so clap takes it as one value).
#[derive(Clone, Debug)]
pub struct DimList(pub Vec<usize>);

/// The `--dims` parser, for subcommands that take a list outside
/// [`MatrixArgs`].
pub fn parse_dims_arg(s: &str) -> std::result::Result<DimList, String> {
    parse_dims(s)
}

fn parse_dims(s: &str) -> std::result::Result<DimList, String> {
    parse_dim_list(s).map(DimList).map_err(|e| e.to_string())
}

/// The text of `path` (`-` = standard input); a failure is bad input naming the file.
pub fn read_text(path: &Path) -> Result<String> {
    let name = path.display().to_string();
    let mut bytes = Vec::new();
    let res = if name == "-" {
        io::stdin().read_to_end(&mut bytes).map(|_| ())
    } else {
        fs::File::open(path).and_then(|mut f| f.read_to_end(&mut bytes).map(|_| ()))
    };
    res.map_err(|e| Error::input_at(Location::source(&name), format!("cannot read: {e}")))?;
    genmat::error::text_of(&name, bytes)
}

/// A net with the selected dimensions (in the order asked) and columns,
/// and a description of where it came from.
pub struct Selected {
    pub net: DigitalNet,
    /// The number each selected dimension has in the file or table
    /// (randomizations are keyed by it).
    pub numbers: Vec<usize>,
    pub source: String,
    /// Names of the selected dimensions, when the file carries them.
    pub names: Option<Vec<String>>,
}

impl MatrixArgs {
    /// Read and select. `min_cols` is the column count a point count needs
    /// (used for Sobol', whose matrices have any size).
    pub fn load(&self, min_cols: Option<usize>) -> Result<Selected> {
        let max = genmat::limits::MAX_COLS;
        if let Some(k) = self.n_cols
            && !(1..=max).contains(&k)
        {
            return Err(Error::invalid(format!(
                "--m {k}: expected 1 to {max} columns"
            )));
        }
        if let Some(r) = self.n_rows
            && !(1..=genmat::limits::MAX_ROWS).contains(&r)
        {
            return Err(Error::invalid(format!(
                "--rows {r}: expected 1 to {} digits per coordinate",
                genmat::limits::MAX_ROWS
            )));
        }
        let mut names: Option<Vec<String>> = None;
        let (loaded, source) = if self.sobol {
            if self.dims.is_none() {
                return Err(Error::invalid(
                    "--sobol needs --dims LIST (0-based, e.g. `--dims 0-3`)",
                ));
            }
            let table = JoeKuoTable::embedded().clone();
            (
                Loaded::Sobol {
                    table,
                    n_cols: None,
                    n_dims: None,
                },
                "sobol new-joe-kuo-6.21201".to_string(),
            )
        } else {
            let path = self
                .matrices
                .as_ref()
                .expect("clap requires MATRICES or --sobol");
            let name = path.display().to_string();
            let text = read_text(path)?;
            names = formats::dim_names_in(&text);
            let loaded =
                formats::read_str(&text, &name, self.from, ReadOptions { base: self.base })
                    .map_err(|e| e.in_source(&name))?;
            (loaded, name)
        };
        let net = match loaded {
            Loaded::Net(net) => self.narrowed(net)?,
            Loaded::Sobol {
                table,
                n_cols,
                n_dims,
            } => self.sobol_net(&table, min_cols, n_cols, n_dims)?,
        };
        let names = names.filter(|n| n.len() == net_dims_before(&self.dims, n.len()));
        let names = match (&names, &self.dims) {
            (Some(n), Some(d)) => Some(d.0.iter().map(|&i| n[i].clone()).collect()),
            (n, None) => n.clone(),
            (None, _) => None,
        };
        let numbers = match &self.dims {
            Some(d) => d.0.clone(),
            None => (0..net.n_dims()).collect(),
        };
        Ok(Selected {
            net,
            numbers,
            source,
            names,
        })
    }

    /// A read net with the columns, rows and dimensions asked for.
    fn narrowed(&self, net: DigitalNet) -> Result<DigitalNet> {
        let mut net = net;
        if let Some(k) = self.n_cols {
            net = net.with_cols(k)?;
        }
        if let Some(r) = self.n_rows {
            net = net.with_rows(r)?;
        }
        match &self.dims {
            Some(d) => net.select_dims(&d.0),
            None => Ok(net),
        }
    }

    /// Joe–Kuo Sobol' of the columns, rows and dimensions asked for, or
    /// the point count's (`min_cols`), or the file's.
    fn sobol_net(
        &self,
        table: &JoeKuoTable,
        min_cols: Option<usize>,
        n_cols: Option<usize>,
        n_dims: Option<usize>,
    ) -> Result<DigitalNet> {
        let max = genmat::limits::MAX_COLS;
        // One point needs no column, but a matrix has at least one.
        let m = self
            .n_cols
            .or(min_cols.map(|c| c.max(1)))
            .or(n_cols)
            .unwrap_or(32);
        if !(1..=max).contains(&m) {
            return Err(Error::invalid(format!(
                "{m} columns: Sobol' matrices here have 1 to {max}"
            )));
        }
        let r = self.n_rows.unwrap_or(m.clamp(32, genmat::limits::MAX_ROWS));
        if r < m {
            return Err(Error::invalid(format!(
                "--rows {r} is below the {m} columns: expected at least m digits"
            )));
        }
        let dims = match &self.dims {
            Some(d) => d.0.clone(),
            None => (0..n_dims.unwrap_or(table.n_dims())).collect(),
        };
        check_dims(&dims, table.n_dims(), "the Joe–Kuo table")?;
        DigitalNet::sobol(table, &dims, m, r)
    }
}

/// Temporary files being written, removed if a signal ends the process.
static IN_FLIGHT: std::sync::Mutex<Vec<PathBuf>> = std::sync::Mutex::new(Vec::new());

/// Remove the temporary files in flight and exit with 128 + the signal
/// number on SIGINT, SIGTERM and SIGHUP (a thread waits for them).
pub fn install_signal_cleanup() {
    use signal_hook::consts::{SIGHUP, SIGINT, SIGTERM};
    let Ok(mut signals) = signal_hook::iterator::Signals::new([SIGINT, SIGTERM, SIGHUP]) else {
        return;
    };
    std::thread::spawn(move || {
        if let Some(sig) = signals.forever().next() {
            if let Ok(list) = IN_FLIGHT.lock() {
                for p in list.iter() {
                    let _ = fs::remove_file(p);
                }
            }
            std::process::exit(128 + sig);
        }
    });
}

fn track(tmp: &Path, on: bool) {
    if let Ok(mut list) = IN_FLIGHT.lock() {
        if on {
            list.push(tmp.to_path_buf());
        } else {
            list.retain(|p| p != tmp);
        }
    }
}

/// Bad output path: exit 2, naming the path as the user gave it.
fn output_error(given: &str, what: &str, e: io::Error) -> Error {
    Error::input_at(Location::source(given), format!("cannot {what}: {e}"))
}

/// Where writing to `path` really goes: a symlink is followed to its
/// target (which may not exist yet), never replaced.
fn resolve(path: &Path) -> PathBuf {
    let mut p = path.to_path_buf();
    for _ in 0..40 {
        match fs::symlink_metadata(&p) {
            Ok(md) if md.file_type().is_symlink() => match fs::read_link(&p) {
                Ok(target) if target.is_absolute() => p = target,
                Ok(target) => {
                    p = p
                        .parent()
                        .map_or_else(|| target.clone(), |dir| dir.join(&target));
                }
                Err(_) => return p,
            },
            _ => return p,
        }
    }
    p
}

/// Remove `.NAME.genmat-PID.tmp` files beside `target` left by runs that
/// were killed (their PID no longer runs; Linux's /proc tells).
fn remove_stale_temps(dir: &Path, file_name: &str) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let prefix = format!(".{file_name}.genmat-");
    let Ok(entries) = fs::read_dir(dir) else {
        return;
    };
    for e in entries.flatten() {
        let name = e.file_name().to_string_lossy().into_owned();
        let Some(pid) = name
            .strip_prefix(&prefix)
            .and_then(|r| r.strip_suffix(".tmp"))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        if pid != std::process::id() && !Path::new(&format!("/proc/{pid}")).exists() {
            let _ = fs::remove_file(e.path());
        }
    }
}

/// The names list must cover every dimension a `--dims` selection names.
fn net_dims_before(dims: &Option<DimList>, n: usize) -> usize {
    match dims {
        Some(d) if d.0.iter().any(|&i| i >= n) => usize::MAX,
        _ => n,
    }
}

/// `3 (lens_u)` when dimension 3 has a name, `3` otherwise.
pub fn label(d: usize, names: Option<&[String]>) -> String {
    match names.and_then(|n| n.get(d)) {
        Some(n) if *n != d.to_string() => format!("{d} ({n})"),
        _ => d.to_string(),
    }
}

/// Check a command's output paths before any work, so that a bad one
/// fails (exit 2) before another is written: two flags naming one file,
/// a directory, or a file in a directory that does not exist.
pub fn check_outputs(outputs: &[(&str, Option<&Path>)]) -> Result<()> {
    let given: Vec<(&str, &Path)> = outputs
        .iter()
        .filter_map(|(f, p)| p.map(|p| (*f, p)))
        .collect();
    for (i, (flag, path)) in given.iter().enumerate() {
        let target = resolve(path);
        let name = path.display().to_string();
        if let Some((other, _)) = given[..i].iter().find(|(_, q)| {
            resolve(q) == target && fs::metadata(&target).map_or(true, |m| m.is_file())
        }) {
            return Err(Error::input_at(
                Location::source(&name),
                format!("{other} and {flag} name one file: each output needs its own"),
            ));
        }
        if fs::metadata(&target).is_ok_and(|m| m.is_dir()) {
            return Err(Error::input_at(
                Location::source(&name),
                format!("{flag}: is a directory: expected a file to write"),
            ));
        }
        let dir = target
            .parent()
            .filter(|p| !p.as_os_str().is_empty())
            .unwrap_or(Path::new("."));
        if !fs::metadata(dir).is_ok_and(|m| m.is_dir()) {
            return Err(Error::input_at(
                Location::source(&name),
                format!("{flag}: the directory {} does not exist", dir.display()),
            ));
        }
    }
    Ok(())
}

/// Run `write` into the output: standard output when `path` is `None`.
/// A regular file (or a new one) gets a temporary file beside it, renamed
/// over it only on success, so nothing is left at the path when anything
/// fails or a signal stops the run; a device or FIFO is written directly;
/// a symlink is followed, never replaced.
pub fn write_output(
    path: Option<&Path>,
    write: impl FnOnce(&mut dyn Write) -> Result<()>,
) -> Result<()> {
    let Some(path) = path else {
        let stdout = io::stdout();
        let mut w = BufWriter::with_capacity(1 << 16, stdout.lock());
        write(&mut w)?;
        return w
            .flush()
            .map_err(|e| Error::io("writing standard output", e));
    };
    let given = path.display().to_string();
    let target = resolve(path);
    match fs::metadata(&target) {
        Ok(md) if md.is_dir() => {
            return Err(Error::input_at(
                Location::source(&given),
                "is a directory: expected a file to write",
            ));
        }
        Ok(md) if !md.is_file() => {
            // A device, FIFO or socket: write straight into it.
            let f = fs::OpenOptions::new()
                .write(true)
                .open(&target)
                .map_err(|e| output_error(&given, "open it for writing", e))?;
            let mut w = BufWriter::with_capacity(1 << 16, f);
            write(&mut w)?;
            return w
                .flush()
                .map_err(|e| Error::io(format!("writing {given}"), e));
        }
        _ => {}
    }
    let dir = target
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let file_name = target
        .file_name()
        .map(|f| f.to_string_lossy().into_owned())
        .unwrap_or_default();
    let tmp = dir.join(format!(".{file_name}.genmat-{}.tmp", std::process::id()));
    track(&tmp, true);
    let result = (|| {
        let f =
            fs::File::create(&tmp).map_err(|e| output_error(&given, "create a file there", e))?;
        let mut w = BufWriter::with_capacity(1 << 16, f);
        write(&mut w)?;
        let f = w
            .into_inner()
            .map_err(|e| Error::io(format!("writing {given}"), e.into_error()))?;
        f.sync_all()
            .map_err(|e| Error::io(format!("writing {given}"), e))?;
        // Keep the permissions of a file being replaced.
        if let Ok(md) = fs::metadata(&target) {
            let _ = fs::set_permissions(&tmp, md.permissions());
        }
        fs::rename(&tmp, &target).map_err(|e| output_error(&given, "replace it", e))
    })();
    if result.is_err() {
        let _ = fs::remove_file(&tmp);
    }
    track(&tmp, false);
    if result.is_ok() {
        remove_stale_temps(&dir, &file_name);
    }
    result
}

/// Warn, on standard error, of the projections of order <= 4 that are
/// more than 2 above the baseline's t at some prefix (at most five named,
/// then the count), by dimension names where the net has them.
pub fn warn_far_above(
    far: &[genmat::verify::compare::Regression],
    names: Option<&[String]>,
    baseline: &str,
) {
    let name = |d: usize| {
        names
            .and_then(|n| n.get(d))
            .cloned()
            .unwrap_or_else(|| d.to_string())
    };
    for r in far.iter().take(5) {
        let dims: Vec<String> = r.dims.iter().map(|&d| name(d)).collect();
        eprintln!(
            "genmat: warning: projection ({}) has t = {} at k = {} where {baseline} has {}: more than 2 above",
            dims.join(", "),
            r.net_t,
            r.k,
            r.base_t
        );
    }
    if far.len() > 5 {
        eprintln!(
            "genmat: warning: and {} more projections of order <= 4 more than 2 above {baseline}",
            far.len() - 5
        );
    }
}

/// The search flags `solve` and `explain` share.
#[derive(clap::Args, Debug)]
pub struct SearchArgs {
    /// Search seed (default: the spec's).
    #[arg(long, value_name = "N")]
    seed: Option<u64>,
    /// Worker threads (default: all cores; more than the cores, or 4, are
    /// not started: they add no speed). The result does not depend on it.
    #[arg(long, value_name = "N")]
    threads: Option<usize>,
    /// Optimise the merit until this many seconds have passed, then take
    /// the best net found; a spec no net meets by then is exit 4. Without
    /// it, a fixed number of passes runs (2 at effort 1) and the result
    /// depends on the seed only, within a cap of 600 s past which the run
    /// ends as at a time limit.
    #[arg(long = "time-limit", value_name = "SECS")]
    time_limit: Option<f64>,
    /// Scale the merit optimisation's candidates and passes (default 1;
    /// 0 stops at the first net that meets the hard conditions).
    #[arg(long, value_name = "X", default_value_t = 1.0)]
    effort: f64,
}

impl SearchArgs {
    /// The solver's options: validated by the library, the message naming
    /// the flag; without a time limit, capped at the documented default.
    pub fn options(&self) -> Result<genmat::solve::SolveOptions> {
        let mut options = genmat::solve::SolveOptions::from_values(
            self.seed,
            self.threads,
            self.time_limit,
            self.effort,
        )
        .map_err(|e| match e {
            Error::Input(i) => {
                // "effort 5000: ..." reads "--effort 5000: ..." here.
                let named = [("time limit", "--time-limit"), ("effort", "--effort")]
                    .iter()
                    .find(|(w, _)| i.message.starts_with(*w))
                    .map_or(i.message.clone(), |(w, f)| i.message.replacen(w, f, 1));
                Error::invalid(named)
            }
            other => other,
        })?;
        if options.time_limit.is_none() {
            options.cap = Some(std::time::Duration::from_secs_f64(
                genmat::limits::DEFAULT_CAP_SECS,
            ));
        }
        Ok(options)
    }
}

/// A spinner drawn on standard error with `template`, redrawn every
/// `tick_ms` milliseconds (for work with no count to show).
pub fn spinner(template: &str, tick_ms: u64) -> indicatif::ProgressBar {
    let b = indicatif::ProgressBar::new_spinner();
    b.set_style(indicatif::ProgressStyle::with_template(template).expect("valid template"));
    b.enable_steady_tick(std::time::Duration::from_millis(tick_ms));
    b
}
