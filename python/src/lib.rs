//! `genmat._genmat`: the native half of the Python package. Each function
//! is a thin call into the genmat library; argument handling, defaults and
//! the classes users see live in the pure-Python half (`python/genmat/`).
//!
//! Every call releases the GIL while the library works, catches a Rust
//! panic (raised as `genmat.InternalError`, never a crashed interpreter)
//! and turns the library's typed errors into the exceptions of
//! `genmat.errors`, with their fields as attributes.

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;
use std::sync::Mutex;
use std::time::{Duration, Instant};

use numpy::{PyArray1, PyArray2, PyArray3, PyArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use genmat::formats::{self, Format, JsonMetadata, ReadOptions};
use genmat::points::{Order, PointValue, PointsRequest, Randomization, fill_points};
use genmat::solve::{SolveOptions, SolveProgress};
use genmat::spec::{Spec, parse_spec};
use genmat::verify::{VerifyOptions, compare::compare as compare_nets};
use genmat::{DigitalNet, Error, JoeKuoTable};

/// A net as the library holds it, with what the Python `Net` shows of it.
#[pyclass(module = "genmat._genmat", name = "RawNet", frozen)]
struct RawNet {
    net: DigitalNet,
    /// The number each dimension has in the table or file it came from
    /// (randomizations are keyed by it, as `genmat points` keys them).
    numbers: Vec<usize>,
    /// Names, when the spec or the file gave them.
    names: Option<Vec<String>>,
    /// Provenance written with the net.
    meta: JsonMetadata,
}

/// The exception of `genmat.errors` for a library error.
fn to_py(e: Error) -> PyErr {
    Python::attach(|py| match build_exception(py, e) {
        Ok(err) => err,
        Err(err) => err,
    })
}

fn build_exception(py: Python<'_>, e: Error) -> PyResult<PyErr> {
    let errors = py.import("genmat.errors")?;
    let kw = PyDict::new(py);
    let message = e.to_string();
    let class = match e {
        Error::Input(ie) => {
            kw.set_item("file", ie.location.source.clone())?;
            kw.set_item("line", ie.location.line)?;
            kw.set_item("column", ie.location.column)?;
            kw.set_item("detail", genmat::error::shown_message(&ie.message))?;
            if ie.location.source.is_some() {
                "SpecError"
            } else {
                "InputError"
            }
        }
        Error::Infeasible {
            reason,
            column,
            conditions,
        } => {
            kw.set_item("reason", reason)?;
            kw.set_item("column", column)?;
            kw.set_item("conditions", conditions)?;
            "Infeasible"
        }
        Error::TimeLimit {
            reason,
            restarts,
            blocking,
        } => {
            kw.set_item("reason", reason)?;
            kw.set_item("restarts", restarts)?;
            kw.set_item("blocking", blocking)?;
            "TimeLimit"
        }
        Error::CheckFailed(_) => "CheckFailed",
        Error::Io { .. } => "FileError",
        _ => "InternalError",
    };
    let exc = errors.getattr(class)?.call((message,), Some(&kw))?;
    Ok(PyErr::from_value(exc))
}

/// `genmat.InternalError` for a panic's payload.
fn panicked(payload: Box<dyn std::any::Any + Send>) -> PyErr {
    let what = payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".to_string());
    to_py(Error::Internal(format!(
        "genmat panicked: {what} (a bug: please report it)"
    )))
}

/// Run `f` without the GIL, a panic caught, an error raised.
fn run<T: Send>(py: Python<'_>, f: impl FnOnce() -> genmat::Result<T> + Send) -> PyResult<T> {
    match py.detach(|| catch_unwind(AssertUnwindSafe(f))) {
        Ok(Ok(v)) => Ok(v),
        Ok(Err(e)) => Err(to_py(e)),
        Err(payload) => Err(panicked(payload)),
    }
}

fn format_of(name: &str) -> PyResult<Format> {
    name.parse().map_err(to_py)
}

fn json_text<T: serde::Serialize>(v: &T) -> PyResult<String> {
    serde_json::to_string(v).map_err(|e| to_py(Error::Internal(e.to_string())))
}

/// A spec's names when they are names (not the indices a count gives).
fn named(names: &[String]) -> Option<Vec<String>> {
    let plain = names.iter().enumerate().all(|(i, n)| *n == i.to_string());
    (!plain).then(|| names.to_vec())
}

#[pymethods]
impl RawNet {
    #[getter]
    fn base(&self) -> u32 {
        self.net.base()
    }

    #[getter]
    fn m(&self) -> usize {
        self.net.n_cols()
    }

    #[getter]
    fn rows(&self) -> usize {
        self.net.n_rows()
    }

    #[getter]
    fn s(&self) -> usize {
        self.net.n_dims()
    }

    #[getter]
    fn names(&self) -> Option<Vec<String>> {
        self.names.clone()
    }

    #[getter]
    fn numbers(&self) -> Vec<usize> {
        self.numbers.clone()
    }

    /// The provenance, as the JSON format writes it.
    #[getter]
    fn meta_json(&self) -> PyResult<String> {
        json_text(&self.meta)
    }

    /// Base 2: the columns, left-aligned (bit 63 = row 0), as an (s, m)
    /// uint64 array.
    fn columns_msb<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray2<u64>>> {
        let rows: Vec<Vec<u64>> = self
            .net
            .matrices()
            .iter()
            .map(|c| {
                c.columns_msb()
                    .map(<[u64]>::to_vec)
                    .ok_or_else(|| PyValueError::new_err("columns_msb: the net is not in base 2"))
            })
            .collect::<PyResult<_>>()?;
        PyArray2::from_vec2(py, &rows).map_err(|e| PyValueError::new_err(e.to_string()))
    }

    /// The digits, as an (s, rows, m) uint32 array: `[j, k, c]` is row k,
    /// column c of dimension j's matrix.
    fn digits<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u32>>> {
        let (s, r, m) = (self.net.n_dims(), self.net.n_rows(), self.net.n_cols());
        let mut flat = Vec::with_capacity(s * r * m);
        for c in self.net.matrices() {
            for k in 0..r {
                for col in 0..m {
                    flat.push(c.get(k, col));
                }
            }
        }
        PyArray1::from_vec(py, flat).reshape([s, r, m])
    }

    /// The net on `dims` (in that order), keyed and named as before.
    fn select(&self, py: Python<'_>, dims: Vec<usize>) -> PyResult<RawNet> {
        let net = run(py, || self.net.select_dims(&dims))?;
        Ok(RawNet {
            net,
            numbers: dims.iter().map(|&d| self.numbers[d]).collect(),
            names: self
                .names
                .as_ref()
                .map(|n| dims.iter().map(|&d| n[d].clone()).collect()),
            meta: JsonMetadata {
                dim_names: None,
                ..self.meta.clone()
            },
        })
    }

    /// The first `m` columns and `rows` rows.
    fn truncated(&self, py: Python<'_>, m: usize, rows: usize) -> PyResult<RawNet> {
        let net = run(py, || self.net.with_cols(m)?.with_rows(rows))?;
        Ok(RawNet {
            net,
            numbers: self.numbers.clone(),
            names: self.names.clone(),
            meta: self.meta.clone(),
        })
    }

    /// The net in `format` (json, dnet, matbuilder, latnet-explicit, joe-kuo, c,
    /// rust), as `genmat export` writes it.
    #[pyo3(signature = (format, symbol=None))]
    fn to_string(&self, py: Python<'_>, format: &str, symbol: Option<String>) -> PyResult<String> {
        let bytes = self.encode(py, format, symbol)?;
        String::from_utf8(bytes).map_err(|e| to_py(Error::Internal(e.to_string())))
    }

    /// Write the net to `path` in `format`: to a temporary file beside it,
    /// renamed over it only once complete (never a half-written file).
    #[pyo3(signature = (path, format, symbol=None))]
    fn save(
        &self,
        py: Python<'_>,
        path: &str,
        format: &str,
        symbol: Option<String>,
    ) -> PyResult<()> {
        let bytes = self.encode(py, format, symbol)?;
        run(py, || write_atomic(Path::new(path), &bytes))
    }

    /// Fill `out`, a C-contiguous (n, len(dims)) array of float64, float32,
    /// uint32 or uint64, with points `first .. first + n` of the projection
    /// on `dims`: the values `genmat points` writes, bit for bit.
    #[allow(clippy::too_many_arguments)]
    fn fill(
        &self,
        py: Python<'_>,
        out: &Bound<'_, PyAny>,
        dims: Vec<usize>,
        first: u64,
        order: &str,
        randomize: &str,
        seed: u64,
    ) -> PyResult<()> {
        let order = match order {
            "natural" => Order::Natural,
            "gray" => Order::Gray,
            other => {
                return Err(to_py(Error::invalid(format!(
                    "order `{other}`: expected natural or gray"
                ))));
            }
        };
        let randomization: Randomization = randomize.parse().map_err(to_py)?;
        if let Some(&d) = dims.iter().find(|&&d| d >= self.net.n_dims()) {
            return Err(to_py(Error::invalid(format!(
                "dimension {d}: the net has {} (0 to {})",
                self.net.n_dims(),
                self.net.n_dims().saturating_sub(1)
            ))));
        }
        let keys: Vec<usize> = dims.iter().map(|&d| self.numbers[d]).collect();
        let req = PointsRequest {
            net: &self.net,
            dims: &dims,
            key_dims: Some(&keys),
            n: 0,
            order,
            randomization,
            seed,
            format: genmat::points::PointFormat::Text,
        };
        fn go<T: PointValue + numpy::Element>(
            py: Python<'_>,
            out: &Bound<'_, PyArray2<T>>,
            req: &PointsRequest<'_>,
            first: u64,
        ) -> PyResult<()> {
            let mut guard = out.try_readwrite().map_err(|e| {
                PyValueError::new_err(format!("out: the array cannot be written: {e}"))
            })?;
            let slice = guard
                .as_slice_mut()
                .map_err(|_| PyValueError::new_err("out: expected a C-contiguous array"))?;
            run(py, || fill_points(req, first, slice))
        }
        if let Ok(a) = out.cast::<PyArray2<f64>>() {
            go(py, a, &req, first)
        } else if let Ok(a) = out.cast::<PyArray2<f32>>() {
            go(py, a, &req, first)
        } else if let Ok(a) = out.cast::<PyArray2<u32>>() {
            go(py, a, &req, first)
        } else if let Ok(a) = out.cast::<PyArray2<u64>>() {
            go(py, a, &req, first)
        } else {
            Err(PyValueError::new_err(
                "out: expected a 2-D numpy array of float64, float32, uint32 or uint64",
            ))
        }
    }

    /// `genmat verify --json` of the net (and of `spec`, when given), as
    /// JSON text.
    #[pyo3(signature = (max_order, prefixes, worst, threads=None, spec=None, profile=false, shard=None))]
    #[allow(clippy::too_many_arguments)]
    fn verify(
        &self,
        py: Python<'_>,
        max_order: usize,
        prefixes: bool,
        worst: usize,
        threads: Option<usize>,
        spec: Option<(String, String)>,
        profile: bool,
        shard: Option<(usize, usize)>,
    ) -> PyResult<String> {
        let net = &self.net;
        let shard = match shard {
            None => None,
            Some((i, n)) => {
                Some(genmat::verify::shard::Shard::new(i.wrapping_sub(1), n).map_err(to_py)?)
            }
        };
        let value = run(py, || {
            let options = VerifyOptions {
                max_order,
                dims: None,
                prefixes,
                brute_force: false,
                threads,
                keep_worst: Some(worst.max(1)),
                max_shapes: 2e9,
                profile,
                shard,
            };
            let all: Vec<usize> = (0..net.n_dims()).collect();
            let mut v = genmat::verify::document(net, &options, &all, &|_| {})?;
            // A spec's conditions belong to the whole net: the first shard's.
            let spec = spec.filter(|_| shard.is_none_or(|s| s.is_first()));
            if let Some((text, source)) = &spec {
                let spec = parse_spec(text, source)?;
                let r = genmat::verify::spec_check::check_spec(net, &spec, threads)?;
                v["constraints"] = serde_json::to_value(&r.conditions)
                    .map_err(|e| Error::Internal(e.to_string()))?;
                v["fixed"] =
                    serde_json::to_value(&r.fixed).map_err(|e| Error::Internal(e.to_string()))?;
                v["hard_ok"] = serde_json::Value::Bool(r.hard_ok());
                if let Some(m) = &r.merit {
                    v["merit"] =
                        serde_json::to_value(m).map_err(|e| Error::Internal(e.to_string()))?;
                }
            }
            Ok(v)
        })?;
        json_text(&value)
    }
}

impl RawNet {
    fn of(net: DigitalNet, names: Option<Vec<String>>, meta: JsonMetadata) -> RawNet {
        RawNet {
            numbers: (0..net.n_dims()).collect(),
            net,
            names,
            meta,
        }
    }

    fn encode(&self, py: Python<'_>, format: &str, symbol: Option<String>) -> PyResult<Vec<u8>> {
        let format = format_of(format)?;
        if !format.is_writable() {
            return Err(to_py(Error::invalid(format!(
                "{format} is read, not written: expected json, dnet, matbuilder, latnet-explicit, joe-kuo, c or rust"
            ))));
        }
        if let Some(s) = &symbol {
            formats::check_symbol(s).map_err(to_py)?;
        }
        let source_code = matches!(format, Format::C | Format::Rust);
        let meta = JsonMetadata {
            symbol,
            dim_names: self.names.clone(),
            t_summary: if source_code {
                genmat::verify::t_summary(&self.net)
            } else {
                None
            },
            ..self.meta.clone()
        };
        run(py, || {
            let mut bytes = Vec::new();
            formats::write_net(&self.net, format, &meta, &mut bytes)?;
            Ok(bytes)
        })
    }
}

/// Write `bytes` to `path` through a temporary file in its folder.
fn write_atomic(path: &Path, bytes: &[u8]) -> genmat::Result<()> {
    use std::io::Write;
    let given = path.display().to_string();
    let bad = |what: &str, e: std::io::Error| {
        Error::input_at(
            genmat::error::Location::source(&given),
            format!("cannot {what}: {e}"),
        )
    };
    if path.is_dir() {
        return Err(Error::input_at(
            genmat::error::Location::source(&given),
            "is a directory: expected a file to write",
        ));
    }
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d.to_path_buf(),
        _ => std::path::PathBuf::from("."),
    };
    let name = path
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| "out".into());
    let tmp = dir.join(format!(".{name}.genmat-{}.tmp", std::process::id()));
    let result = (|| {
        let mut f = std::fs::File::create(&tmp).map_err(|e| bad("create it", e))?;
        f.write_all(bytes)
            .and_then(|()| f.sync_all())
            .map_err(|e| Error::io(format!("writing {given}"), e))?;
        std::fs::rename(&tmp, path).map_err(|e| bad("replace it", e))
    })();
    if result.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// Joe–Kuo Sobol' (new-joe-kuo-6.21201) on `dims`, m columns, `rows` rows.
#[pyfunction]
fn sobol(py: Python<'_>, dims: Vec<usize>, m: usize, rows: usize) -> PyResult<RawNet> {
    let table = JoeKuoTable::embedded();
    let net = run(py, || {
        let max = genmat::limits::MAX_COLS;
        if !(1..=max).contains(&m) {
            return Err(Error::invalid(format!(
                "m = {m}: expected 1 to {max} columns"
            )));
        }
        if rows < m || rows > genmat::limits::MAX_ROWS {
            return Err(Error::invalid(format!(
                "rows = {rows}: expected m = {m} to {} digits per coordinate",
                genmat::limits::MAX_ROWS
            )));
        }
        genmat::dims::check_dims(&dims, table.n_dims(), "the Joe–Kuo table")?;
        DigitalNet::sobol(table, &dims, m, rows)
    })?;
    Ok(RawNet {
        net,
        numbers: dims,
        names: None,
        meta: JsonMetadata {
            source: Some("sobol new-joe-kuo-6.21201".into()),
            ..JsonMetadata::default()
        },
    })
}

/// A net from base-2 columns, left-aligned (`columns[j][c]`, bit 63 = row
/// 0), with `rows` rows.
#[pyfunction]
fn from_columns_msb(py: Python<'_>, columns: Vec<Vec<u64>>, rows: usize) -> PyResult<RawNet> {
    let net = run(py, || {
        let matrices = columns
            .into_iter()
            .enumerate()
            .map(|(j, c)| {
                genmat::GenMatrix::from_columns_msb(rows, c)
                    .map_err(|e| Error::invalid(format!("dimension {j}: {}", shown(&e))))
            })
            .collect::<genmat::Result<Vec<_>>>()?;
        DigitalNet::new(matrices)
    })?;
    Ok(RawNet::of(net, None, JsonMetadata::default()))
}

/// A net over GF(`base`) from digits (`digits[j][k][c]`: row k, column c
/// of dimension j).
#[pyfunction]
fn from_digits(py: Python<'_>, digits: Vec<Vec<Vec<u32>>>, base: u64) -> PyResult<RawNet> {
    let net = run(py, || {
        let field = genmat::Field::new(base)?;
        let matrices = digits
            .iter()
            .enumerate()
            .map(|(j, rows)| {
                genmat::GenMatrix::from_rows(field, rows)
                    .map_err(|e| Error::invalid(format!("dimension {j}: {}", shown(&e))))
            })
            .collect::<genmat::Result<Vec<_>>>()?;
        DigitalNet::new(matrices)
    })?;
    Ok(RawNet::of(net, None, JsonMetadata::default()))
}

/// An error's message without its location (for one that gets another).
fn shown(e: &Error) -> String {
    match e {
        Error::Input(ie) => ie.message.clone(),
        other => other.to_string(),
    }
}

/// A matrix table from `text` (named `source` in messages), in `format`
/// or detected from the content. Sobol' direction numbers give m columns
/// (the file's, else 32) and max(m, 32) rows, every dimension.
#[pyfunction]
#[pyo3(signature = (text, source, format=None, base=None))]
fn loads(
    py: Python<'_>,
    text: String,
    source: String,
    format: Option<String>,
    base: Option<u32>,
) -> PyResult<RawNet> {
    let format = format.as_deref().map(format_of).transpose()?;
    if let Some(f) = format
        && !f.is_readable()
    {
        return Err(to_py(Error::invalid(format!(
            "{f} is written, not read: expected json, dnet, matbuilder, latnet, latnet-explicit, joe-kuo or cmx"
        ))));
    }
    let names = formats::dim_names_in(&text);
    let net = run(py, || {
        formats::read_str(&text, &source, format, ReadOptions { base })
            .map_err(|e| e.in_source(&source))?
            .into_net()
    })?;
    let names = names.filter(|n| n.len() == net.n_dims());
    let meta = JsonMetadata {
        source: Some(source),
        ..JsonMetadata::default()
    };
    Ok(RawNet::of(net, names, meta))
}

/// Parse a spec (TOML or a MatBuilder profile): its errors as `SpecError`.
fn spec_of(py: Python<'_>, text: &str, source: &str) -> PyResult<Spec> {
    run(py, || parse_spec(text, source))
}

/// Progress from the solver's worker threads, handed to a Python callable
/// at most every 100 ms; an exception it raises is kept and raised when
/// the solve returns.
struct Reporter {
    callback: Option<Py<PyAny>>,
    last: Mutex<Option<Instant>>,
    raised: Mutex<Option<PyErr>>,
}

impl Reporter {
    fn report(&self, p: &SolveProgress) {
        let Some(cb) = &self.callback else { return };
        {
            let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
            if last.is_some_and(|t| t.elapsed() < Duration::from_millis(100)) {
                return;
            }
            *last = Some(Instant::now());
        }
        if self.raised.lock().map(|r| r.is_some()).unwrap_or(true) {
            return;
        }
        Python::attach(|py| {
            let result = (|| -> PyResult<()> {
                py.check_signals()?;
                let d = PyDict::new(py);
                d.set_item(
                    "phase",
                    match p.phase {
                        genmat::solve::Phase::Construct => "construct",
                        genmat::solve::Phase::Improve => "improve",
                    },
                )?;
                d.set_item("block", p.block)?;
                d.set_item("n_blocks", p.n_blocks)?;
                d.set_item("pass", p.pass)?;
                d.set_item("column", p.column)?;
                d.set_item("n_cols", p.n_cols)?;
                d.set_item("restarts", p.restarts)?;
                d.set_item("candidates", p.candidates)?;
                d.set_item("merit", p.merit)?;
                d.set_item("passes_planned", p.passes_planned)?;
                cb.call1(py, (d,))?;
                Ok(())
            })();
            if let Err(e) = result
                && let Ok(mut r) = self.raised.lock()
            {
                *r = Some(e);
            }
        });
    }
}

/// Solve a spec. Returns the net and a JSON report (conditions, merit,
/// warnings, statistics, the cut).
#[pyfunction]
#[pyo3(signature = (text, source, seed=None, threads=None, time_limit=None, effort=1.0, progress=None))]
#[allow(clippy::too_many_arguments)]
fn solve(
    py: Python<'_>,
    text: String,
    source: String,
    seed: Option<u64>,
    threads: Option<usize>,
    time_limit: Option<f64>,
    effort: f64,
    progress: Option<Py<PyAny>>,
) -> PyResult<(RawNet, String)> {
    let spec = spec_of(py, &text, &source)?;
    let mut options =
        SolveOptions::from_values(seed, threads, time_limit, effort).map_err(to_py)?;
    if options.time_limit.is_none() {
        options.cap = Some(Duration::from_secs_f64(genmat::limits::DEFAULT_CAP_SECS));
    }
    let reporter = Reporter {
        callback: progress,
        last: Mutex::new(None),
        raised: Mutex::new(None),
    };
    let sol = run(py, || {
        genmat::solve::solve(&spec, &options, &|p| reporter.report(p))
    });
    if let Some(e) = reporter.raised.lock().ok().and_then(|mut r| r.take()) {
        return Err(e);
    }
    let sol = sol?;
    solved(py, &spec, &source, options.seed.unwrap_or(spec.seed()), sol)
}

/// A solve's net with its provenance, and its report as JSON text.
fn solved(
    py: Python<'_>,
    spec: &Spec,
    source: &str,
    seed: u64,
    sol: genmat::solve::Solution,
) -> PyResult<(RawNet, String)> {
    let summary = serde_json::json!({
        "conditions": sol.report.conditions,
        "merit": sol.report.merit,
        "warnings": sol.warnings,
    });
    let far = run(py, || genmat::solve::far_above_sobol(spec, &sol.net))?;
    let report = serde_json::json!({
        "spec": source,
        "seconds": sol.stats.seconds,
        "stats": sol.stats,
        "cut": sol.cut,
        "conditions": sol.report.conditions,
        "merit": sol.report.merit,
        "warnings": sol.warnings,
        "far_above_sobol": far,
    });
    let meta = JsonMetadata {
        seed: Some(seed),
        spec_hash: Some(spec.hash().to_string()),
        source: Some(format!("genmat solve {source}")),
        verified: Some(summary),
        ..JsonMetadata::default()
    };
    let names = named(spec.dim_names());
    Ok((RawNet::of(sol.net, names, meta), json_text(&report)?))
}

/// The improving direction-number search (`construction = "sobol"`,
/// `start = "joe-kuo"`) in steps, for `genmat.dist.directions`: the
/// state stays here, the candidates' strengths come from anywhere
/// ([`direction_strengths`]).
#[pyclass(module = "genmat._genmat", name = "DirectionImprover", frozen)]
struct DirectionImprover {
    state: Mutex<Option<genmat::solve::directions::Improver>>,
    spec: Spec,
    source: String,
    seed: u64,
    start: Instant,
    /// When the driver stops starting dimensions (`time_limit`).
    deadline: Option<Instant>,
}

impl DirectionImprover {
    fn with<T>(
        &self,
        f: impl FnOnce(&mut genmat::solve::directions::Improver) -> genmat::Result<T>,
    ) -> PyResult<T> {
        let mut guard = self
            .state
            .lock()
            .map_err(|_| to_py(Error::Internal("a poisoned lock".into())))?;
        let state = guard
            .as_mut()
            .ok_or_else(|| to_py(Error::invalid("the search is finished")))?;
        f(state).map_err(to_py)
    }
}

/// A judge as Python gets it: (old t, t without the pair, bounds, the
/// criterion's power).
type JudgeParts<'py> = (
    Bound<'py, pyo3::types::PyBytes>,
    Bound<'py, pyo3::types::PyBytes>,
    Vec<u64>,
    u32,
);

#[pymethods]
impl DirectionImprover {
    #[new]
    #[pyo3(signature = (text, source, seed=None, threads=None, time_limit=None))]
    fn new(
        py: Python<'_>,
        text: String,
        source: String,
        seed: Option<u64>,
        threads: Option<usize>,
        time_limit: Option<f64>,
    ) -> PyResult<Self> {
        use genmat::solve::directions::{Improver, Start, check_fits, options_of};
        let start = Instant::now();
        // `solve`'s check of a time limit, and its message.
        let limit = genmat::solve::SolveOptions::from_values(None, threads, time_limit, 1.0)
            .map_err(to_py)?
            .time_limit;
        let spec = spec_of(py, &text, &source)?;
        let Some(how) = options_of(&spec) else {
            return Err(to_py(Error::invalid(format!(
                "{source}: genmat.dist.directions needs construction = \"sobol\""
            ))));
        };
        if how.start != Start::JoeKuo {
            return Err(to_py(Error::invalid(format!(
                "{source}: genmat.dist.directions improves Joe–Kuo's table (start = \"joe-kuo\"); start = \"scratch\" runs with genmat.solve"
            ))));
        }
        check_fits(&spec).map_err(to_py)?;
        let seed = seed.unwrap_or(spec.seed());
        let options = genmat::solve::directions::DirectionOptions { seed, ..how };
        let state = run(py, || {
            genmat::with_threads(threads, || Improver::new(&options))?
        })?;
        Ok(DirectionImprover {
            state: Mutex::new(state),
            spec,
            source,
            seed,
            start,
            deadline: limit.map(|l| start + l),
        })
    }

    /// Whether the time limit given to the constructor has passed (never
    /// without one).
    fn expired(&self) -> bool {
        self.deadline.is_some_and(|d| Instant::now() >= d)
    }

    /// Dimensions s (the identity included).
    fn n_dims(&self) -> PyResult<usize> {
        self.with(|s| Ok(s.n_dims()))
    }

    /// The prefix sizes scored.
    fn m(&self) -> PyResult<usize> {
        self.with(|s| Ok(s.m()))
    }

    /// Passes over the dimensions.
    fn passes(&self) -> PyResult<usize> {
        self.with(|s| Ok(s.passes()))
    }

    /// The initial numbers of dimensions 1..s as they stand.
    fn initials(&self) -> PyResult<Vec<Vec<u64>>> {
        self.with(|s| Ok(s.initials()))
    }

    /// The candidates of dimension j.
    fn candidates(&self, j: usize) -> PyResult<Vec<Vec<u64>>> {
        self.with(|s| {
            s.check_dimension(j)?;
            Ok(s.candidates(j))
        })
    }

    /// What a worker needs to judge dimension j's candidates: (old t,
    /// t without the pair, bounds, the criterion's power: 0 for the t
    /// sums, q for D^(q)) as (bytes, bytes, list, int).
    fn judge_of<'py>(&self, py: Python<'py>, j: usize) -> PyResult<JudgeParts<'py>> {
        let judge = self.with(|s| {
            s.check_dimension(j)?;
            Ok(s.judge_of(j))
        })?;
        Ok((
            pyo3::types::PyBytes::new(py, &judge.old),
            pyo3::types::PyBytes::new(py, &judge.without),
            judge.bound,
            judge.criterion.power(),
        ))
    }

    /// Keep the best of dimension j's candidates by their judgements
    /// (change of the total, or None); its index, or None when none
    /// improves.
    fn choose(
        &self,
        py: Python<'_>,
        j: usize,
        deltas: Vec<Option<i64>>,
    ) -> PyResult<Option<usize>> {
        py.detach(|| self.with(|s| s.choose_by_deltas(j, &deltas)))
    }

    /// The net and report `genmat.solve` gives: the table checked by the
    /// independent checker.
    fn finish(&self, py: Python<'_>) -> PyResult<(RawNet, String)> {
        let state = self
            .state
            .lock()
            .map_err(|_| to_py(Error::Internal("a poisoned lock".into())))?
            .take()
            .ok_or_else(|| to_py(Error::invalid("the search is finished")))?;
        let sol = run(py, || {
            genmat::solve::directions::solution_of(&self.spec, state.finish(), self.start)
        })?;
        solved(py, &self.spec, &self.source, self.seed, sol)
    }
}

/// A worker's share of one dimension of [`DirectionImprover`]: each
/// candidate judged against the table given by its initial numbers, with
/// the judge `judge_of` gave: its change of the total t, or None.
#[pyfunction]
#[pyo3(signature = (initials, m, j, old, without, bound, candidates, threads=None, criterion=0))]
#[allow(clippy::too_many_arguments)]
fn judge_directions(
    py: Python<'_>,
    initials: Vec<Vec<u64>>,
    m: usize,
    j: usize,
    old: Vec<u8>,
    without: Vec<u8>,
    bound: Vec<u64>,
    candidates: Vec<Vec<u64>>,
    threads: Option<usize>,
    criterion: u32,
) -> PyResult<Vec<Option<i64>>> {
    use genmat::solve::directions::{Criterion, Judge, judge_candidates, table_with_initials};
    let judge = Judge {
        j,
        m,
        old,
        without,
        bound,
        criterion: Criterion::of_power(criterion).map_err(to_py)?,
    };
    run(py, || {
        let table = table_with_initials(&initials)?;
        genmat::with_threads(threads, || judge_candidates(&table, &judge, &candidates))?
    })
}

/// `genmat merge`: the JSON texts of every shard of one sharded verify,
/// merged into the unsharded run's JSON text.
#[pyfunction]
fn merge(py: Python<'_>, shards: Vec<String>) -> PyResult<String> {
    let docs = run(py, || {
        shards
            .iter()
            .enumerate()
            .map(|(i, text)| {
                let name = format!("shard {}", i + 1);
                serde_json::from_str(text)
                    .map(|v| (name.clone(), v))
                    .map_err(|e| Error::invalid(format!("{name}: not JSON: {e}")))
            })
            .collect::<genmat::Result<Vec<_>>>()
    })?;
    let merged = run(py, || genmat::verify::shard::merge(docs))?;
    json_text(&merged)
}

/// `genmat explain` as JSON text.
#[pyfunction]
#[pyo3(signature = (text, source, seed=None, threads=None, time_limit=None, effort=1.0, study=None, quick=false))]
#[allow(clippy::too_many_arguments)]
fn explain(
    py: Python<'_>,
    text: String,
    source: String,
    seed: Option<u64>,
    threads: Option<usize>,
    time_limit: Option<f64>,
    effort: f64,
    study: Option<String>,
    quick: bool,
) -> PyResult<String> {
    let spec = spec_of(py, &text, &source)?;
    let mut options =
        SolveOptions::from_values(seed, threads, time_limit, effort).map_err(to_py)?;
    if options.time_limit.is_none() {
        options.cap = Some(Duration::from_secs_f64(genmat::limits::DEFAULT_CAP_SECS));
    }
    let ex = run(py, || {
        let study = match study.as_deref() {
            None => None,
            Some("default") => Some(genmat::eval::read_study(None, quick)?.study),
            Some(p) => Some(genmat::eval::read_study(Some(Path::new(p)), quick)?.study),
        };
        genmat::solve::explain_with_study(&spec, &options, study.as_ref())
    })?;
    json_text(&ex)
}

/// `genmat compare` of two nets as JSON text; `baseline` None is Joe–Kuo
/// Sobol' with the net's dimension count, columns and rows (at most 64).
#[pyfunction]
#[pyo3(signature = (net, baseline, max_order, prefixes, threads=None))]
fn compare(
    py: Python<'_>,
    net: &RawNet,
    baseline: Option<&RawNet>,
    max_order: usize,
    prefixes: bool,
    threads: Option<usize>,
) -> PyResult<String> {
    let value = run(py, || {
        let net = &net.net;
        let m = net.n_cols();
        let base = match baseline {
            Some(b) => b.net.clone(),
            None => genmat::verify::compare::sobol_baseline(net, m)?,
        };
        if net.base() != base.base() {
            return Err(Error::invalid(format!(
                "the net is base {} and the baseline base {}: t-values compare only in one base",
                net.base(),
                base.base()
            )));
        }
        if m > base.n_cols() {
            return Err(Error::invalid(format!(
                "the baseline has {} columns, fewer than the net's m = {m}",
                base.n_cols()
            )));
        }
        if max_order < 2 {
            return Err(Error::invalid(format!(
                "max_order = {max_order}: expected at least 2"
            )));
        }
        let dims: Vec<usize> = (0..net.n_dims()).collect();
        genmat::dims::check_dims(&dims, base.n_dims(), "the baseline")?;
        let orders: Vec<usize> = (2..=max_order.min(dims.len())).collect();
        let (from, to) = if prefixes { (1, m) } else { (m, m) };
        let base_m = base.with_cols(m)?;
        let c = compare_nets(net, &base_m, &dims, &orders, from, to, threads)?;
        let far = genmat::verify::compare::far_above(net, &base_m, &dims, 4, 2, m, threads)?;
        Ok(serde_json::json!({
            "m": m,
            "dims": c.dims,
            "rows": c.rows,
            "net_is_worse": c.net_is_worse,
            "regressions": c.regressions,
            "walsh": c.walsh,
            "far_above": far,
        }))
    })?;
    json_text(&value)
}

/// Check a spec without solving it: its dimension names, base and m.
#[pyfunction]
fn check_spec(py: Python<'_>, text: String, source: String) -> PyResult<Py<PyAny>> {
    let spec = spec_of(py, &text, &source)?;
    let d = PyDict::new(py);
    d.set_item("base", spec.field().base())?;
    d.set_item("m", spec.m())?;
    d.set_item("dims", PyList::new(py, spec.dim_names())?)?;
    Ok(d.into_any().unbind())
}

/// Panic on purpose: the test that a panic is an exception.
#[pyfunction]
fn _panic_for_test(py: Python<'_>) -> PyResult<()> {
    run(py, || -> genmat::Result<()> {
        panic!("a deliberate panic")
    })
}

/// The number of worker threads the library's pool has.
#[pyfunction]
fn threads() -> usize {
    rayon::current_num_threads()
}

#[pymodule]
fn _genmat(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<RawNet>()?;
    m.add_class::<DirectionImprover>()?;
    m.add_function(wrap_pyfunction!(judge_directions, m)?)?;
    m.add_function(wrap_pyfunction!(sobol, m)?)?;
    m.add_function(wrap_pyfunction!(merge, m)?)?;
    m.add_function(wrap_pyfunction!(loads, m)?)?;
    m.add_function(wrap_pyfunction!(from_columns_msb, m)?)?;
    m.add_function(wrap_pyfunction!(from_digits, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(explain, m)?)?;
    m.add_function(wrap_pyfunction!(compare, m)?)?;
    m.add_function(wrap_pyfunction!(check_spec, m)?)?;
    m.add_function(wrap_pyfunction!(_panic_for_test, m)?)?;
    m.add_function(wrap_pyfunction!(threads, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
