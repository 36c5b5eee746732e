//! Readers and writers of generator-matrix tables (docs/design.md §7).
//!
//! Readers take the whole text and a source name (for messages that name
//! file and line) and detect the format by content unless told.

mod cmx;
mod dnet;
mod explicit;
mod joekuo;
pub use joekuo::{entries_of as joe_kuo_entries, write_entries as write_joe_kuo};
mod json;
mod matbuilder;
mod source;

pub use json::{JsonMatrix, JsonMetadata, JsonNet, dim_names_in};
pub use source::check_symbol;

use std::fmt;
use std::io::Write;
use std::str::FromStr;

use crate::error::{Error, Result};
use crate::net::{DigitalNet, JoeKuoTable};

/// A table format genmat reads or writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Format {
    /// genmat's self-describing JSON.
    Json,
    /// LDData / QMCPy `dnet`.
    Dnet,
    /// MatBuilder's text output: one line per row, a blank line between matrices.
    MatBuilder,
    /// Joe–Kuo direction numbers (read only: they define Sobol' matrices).
    JoeKuo,
    /// LatNet Builder's `net` output (base 2, like `dnet` without the base line).
    LatNet,
    /// LatNet Builder's explicit-matrix argument `c,c,...-c,c,...` (31 rows, base 2).
    LatNetExplicit,
    /// HIntLib's `.cmx` (read only).
    Cmx,
    /// A C header with `const` tables (write only).
    C,
    /// A Rust source file with `const` tables (write only).
    Rust,
}

impl Format {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Format::Json => "json",
            Format::Dnet => "dnet",
            Format::MatBuilder => "matbuilder",
            Format::JoeKuo => "joe-kuo",
            Format::LatNet => "latnet",
            Format::LatNetExplicit => "latnet-explicit",
            Format::Cmx => "cmx",
            Format::C => "c",
            Format::Rust => "rust",
        }
    }

    /// True for formats [`read_str`] reads.
    pub fn is_readable(self) -> bool {
        !matches!(self, Format::C | Format::Rust)
    }

    /// True for formats [`write_net`] writes.
    pub fn is_writable(self) -> bool {
        !matches!(self, Format::LatNet | Format::Cmx)
    }
}

impl fmt::Display for Format {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for Format {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        Ok(match s.to_ascii_lowercase().as_str() {
            "json" => Format::Json,
            "dnet" => Format::Dnet,
            "matbuilder" => Format::MatBuilder,
            "joe-kuo" | "joekuo" | "jk" | "soboljk" => Format::JoeKuo,
            "latnet" | "net" => Format::LatNet,
            "latnet-explicit" | "explicit" => Format::LatNetExplicit,
            "cmx" | "hintlib" => Format::Cmx,
            "c" => Format::C,
            "rust" | "rs" => Format::Rust,
            other => {
                return Err(Error::invalid(format!(
                    "unknown format `{other}`: expected json, dnet, matbuilder, joe-kuo, latnet, latnet-explicit, cmx, c or rust"
                )));
            }
        })
    }
}

/// What a file held: matrices, or Sobol' direction numbers from which
/// matrices of any size can be built.
#[derive(Clone, Debug)]
pub enum Loaded {
    /// Explicit matrices.
    Net(DigitalNet),
    /// A Joe–Kuo table, and the column count a LatNet Builder `soboljk`
    /// header gave (if any).
    Sobol {
        /// The direction numbers.
        table: JoeKuoTable,
        /// The `k` of a LatNet Builder header.
        n_cols: Option<usize>,
        /// The `s` of a LatNet Builder header.
        n_dims: Option<usize>,
    },
}

impl Loaded {
    /// The matrices: a table's as they are; Sobol' direction numbers with
    /// the header's `k` columns (else 32), max(m, 32) rows and the
    /// header's `s` dimensions (else every one).
    ///
    /// # Errors
    /// When the direction numbers do not give matrices of that size.
    pub fn into_net(self) -> Result<DigitalNet> {
        match self {
            Loaded::Net(n) => Ok(n),
            Loaded::Sobol {
                table,
                n_cols,
                n_dims,
            } => {
                let m = n_cols.unwrap_or(32);
                let dims: Vec<usize> = (0..n_dims.unwrap_or(table.n_dims())).collect();
                DigitalNet::sobol(&table, &dims, m, m.clamp(32, crate::limits::MAX_ROWS))
            }
        }
    }
}

/// Options for reading.
#[derive(Clone, Copy, Debug, Default)]
pub struct ReadOptions {
    /// The base, for formats that do not record it (MatBuilder without a
    /// header). Otherwise it must agree with the file.
    pub base: Option<u32>,
}

/// Guess the format of a table from its content.
pub fn detect(text: &str) -> Format {
    let trimmed = text.trim_start();
    if trimmed.starts_with('{') {
        return Format::Json;
    }
    let first = trimmed.lines().next().unwrap_or("");
    if explicit::looks_like(text) {
        return Format::LatNetExplicit;
    }
    if first.trim() == "C_MATRIX" {
        return Format::Cmx;
    }
    if first.starts_with('#') && first.to_ascii_lowercase().contains("dnet") {
        return Format::Dnet;
    }
    // MatBuilder's --header (and genmat's matbuilder writer) gives the base
    // as `# p=B`; that settles it before the Joe–Kuo guess.
    let matbuilder_header = text.lines().any(|l| {
        let c = l.trim().trim_start_matches('#').trim();
        l.trim_start().starts_with('#') && (c.starts_with("p=") || c.starts_with("b="))
    });
    if matbuilder_header {
        return Format::MatBuilder;
    }
    if text.contains("JK format") || joekuo::looks_like(text) {
        return Format::JoeKuo;
    }
    if text.contains("Parameters for a digital net") || dnet::looks_like_latnet(text) {
        return Format::LatNet;
    }
    Format::MatBuilder
}

/// What a text that is not a matrix table looks like, when it is one of
/// the other kinds of file genmat reads or writes: a spec, a MatBuilder
/// profile, a C or Rust source; with the (1-based) line that shows it.
/// `None` for anything else.
pub fn not_a_table(text: &str) -> Option<(usize, &'static str)> {
    let lines: Vec<(usize, &str)> = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim()))
        .filter(|(_, l)| !l.is_empty() && !l.starts_with('#') && !l.starts_with("//"))
        .take(40)
        .collect();
    let first = |p: &dyn Fn(&str) -> bool| lines.iter().find(|(_, l)| p(l)).map(|&(n, _)| n);
    // `#include` lines read as comments above, so the header genmat's C
    // export includes is looked for in the text itself.
    let include = text
        .lines()
        .position(|l| l.contains("#include <stdint.h>"))
        .map(|i| i + 1);
    let c_source = match (include, first(&|l| l.starts_with("static const"))) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    };
    if let Some(n) = c_source {
        return Some((
            n,
            "this is C source (genmat export --to c writes it), not a matrix table: read the JSON or dnet file it came from",
        ));
    }
    if let Some(n) = first(&|l| l.starts_with("pub const ")) {
        return Some((
            n,
            "this is Rust source (genmat export --to rust writes it), not a matrix table: read the JSON or dnet file it came from",
        ));
    }
    let table = first(&|l| {
        l.starts_with("[[net]]") || l.starts_with("[merit]") || l.starts_with("[[fixed]]")
    });
    let dims = first(&|l| l.starts_with("dims =") || l.starts_with("dims="));
    let m = first(&|l| l.starts_with("m =") || l.starts_with("m="));
    if let Some(n) = table.or(dims.zip(m).map(|(a, b)| a.min(b))) {
        return Some((
            n,
            "this is a TOML spec (for genmat solve, or verify --spec), not a matrix table",
        ));
    }
    if !text.lines().any(|l| l.trim().starts_with("# p="))
        && let Some(i) = text.lines().position(matbuilder_line)
    {
        return Some((
            i + 1,
            "this is a MatBuilder profile (a spec for genmat solve, or verify --spec), not a matrix table",
        ));
    }
    None
}

/// The (1-based) line where a matrix table written by genmat, or in a
/// format it reads, states its base: JSON's `"base"`, MatBuilder's
/// `# p=`, dnet's `# b` line. `None` when no line does.
pub fn base_line(text: &str) -> Option<usize> {
    text.lines()
        .position(|l| {
            let l = l.trim();
            l.starts_with("\"base\"") || l.starts_with("# p=") || l.ends_with("# b, the base")
        })
        .map(|i| i + 1)
}

/// Read a table from `text`. `source` names it in messages; `format` (or
/// [`detect`]) says how.
pub fn read_str(
    text: &str,
    source: &str,
    format: Option<Format>,
    options: ReadOptions,
) -> Result<Loaded> {
    if format.is_none()
        && let Some((line, why)) = not_a_table(text)
    {
        return Err(Error::at_line(source, line, why));
    }
    let format = format.unwrap_or_else(|| detect(text));
    let loaded = match format {
        Format::Json => Loaded::Net(json::read(text, source)?),
        Format::Dnet => Loaded::Net(dnet::read(text, source, dnet::Flavor::Dnet)?),
        Format::LatNet => Loaded::Net(dnet::read(text, source, dnet::Flavor::LatNet)?),
        Format::LatNetExplicit => Loaded::Net(explicit::read(text, source)?),
        Format::MatBuilder => Loaded::Net(matbuilder::read(text, source, options.base)?),
        Format::Cmx => Loaded::Net(cmx::read(text, source)?),
        Format::JoeKuo => {
            let (table, header) = JoeKuoTable::parse_with_header(text, source)?;
            if table.entries().is_empty() && !text.trim().is_empty() && header.is_empty() {
                return Err(Error::at_line(source, 1, "no direction numbers found"));
            }
            // LatNet Builder's `soboljk` header: s, then k (2^k points);
            // dimension 0 is implicit, so s is one more than the lines.
            let n_dims = match header.first() {
                Some(&(s, line)) if s != table.n_dims() as u64 => {
                    return Err(Error::at_line(
                        source,
                        line,
                        format!(
                            "the header declares s = {s} dimensions, but the direction numbers give {} (dimension 0 and one per line)",
                            table.n_dims()
                        ),
                    ));
                }
                Some(&(s, _)) => Some(s as usize),
                None => None,
            };
            let n_cols = match header.get(1) {
                Some(&(k, line)) if k == 0 || k > crate::net::MAX_COLS as u64 => {
                    return Err(Error::at_line(
                        source,
                        line,
                        format!(
                            "the header declares k = {k} columns: expected 1 to {}",
                            crate::net::MAX_COLS
                        ),
                    ));
                }
                Some(&(k, _)) => Some(k as usize),
                None => None,
            };
            Loaded::Sobol {
                table,
                n_dims,
                n_cols,
            }
        }
        Format::C | Format::Rust => {
            return Err(Error::invalid(format!(
                "the {format} format is written, not read"
            )));
        }
    };
    if let (Loaded::Net(net), Some(b)) = (&loaded, options.base)
        && net.base() != b
    {
        return Err(Error::input_at(
            crate::error::Location::source(source),
            format!("the file is in base {}, but base {b} was given", net.base()),
        ));
    }
    Ok(loaded)
}

/// Write `net` in `format`. `meta` fills JSON's provenance fields and the
/// comment headers of the other formats.
pub fn write_net<W: Write + ?Sized>(
    net: &DigitalNet,
    format: Format,
    meta: &JsonMetadata,
    out: &mut W,
) -> Result<()> {
    let io = |e| Error::io(format!("writing {format}"), e);
    match format {
        Format::Json => json::write(net, meta, out),
        Format::Dnet => dnet::write(net, meta, out).map_err(io),
        Format::MatBuilder => matbuilder::write(net, meta, out).map_err(io),
        Format::C => source::write_c(net, meta, out).map_err(io),
        Format::Rust => source::write_rust(net, meta, out).map_err(io),
        Format::LatNetExplicit => explicit::write(net, out),
        Format::JoeKuo => joekuo::write(net, meta, out),
        Format::LatNet | Format::Cmx => Err(Error::invalid(format!(
            "writing the {format} format is not supported"
        ))),
    }
}

/// Split a line at the first `#` (comment) and trim it.
fn strip_comment(line: &str) -> &str {
    line.split('#').next().unwrap_or("").trim()
}

/// Parse one whitespace-separated token as an unsigned integer.
fn parse_int(tok: &str, what: &str, source: &str, line: usize) -> Result<u64> {
    tok.parse::<u64>().map_err(|_| {
        let shown: String = tok.chars().take(40).collect();
        Error::at_line(
            source,
            line,
            format!("expected {what} (a non-negative integer), found `{shown}`"),
        )
    })
}

/// Give a location-less input error the file and line.
fn relocate(e: Error, source: &str, line: usize) -> Error {
    match e {
        Error::Input(mut ie) if ie.location.source.is_none() => {
            ie.location = crate::error::Location::line(source, line);
            Error::Input(ie)
        }
        other => other,
    }
}

/// True when the text is a MatBuilder profile rather than TOML: a line
/// (comments aside) whose first word is a MatBuilder keyword and that holds
/// no `=` (TOML's `from = 3` is not one).
pub fn looks_like_matbuilder(text: &str) -> bool {
    text.lines().any(matbuilder_line)
}

/// Whether one line (comments aside) starts with a MatBuilder keyword and
/// holds no `=`.
fn matbuilder_line(l: &str) -> bool {
    let l = l.split('#').next().unwrap_or("");
    let w = l.split_whitespace().next().unwrap_or("");
    !l.contains('=')
        && matches!(
            w,
            "net" | "stratified" | "propA" | "propAprime" | "propA'" | "from" | "to" | "weak"
        )
}
