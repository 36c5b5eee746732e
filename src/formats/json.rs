//! genmat's JSON: self-describing (base, m, rows, s, provenance), with
//! columns as integers in base 2 and digit rows in other bases.

use std::io::Write;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Location, Result};
use crate::field::{Digit, Field};
use crate::net::{DigitalNet, GenMatrix};

/// The value of the `format` key.
pub const FORMAT_TAG: &str = "genmat-net";

/// Provenance written with a net.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct JsonMetadata {
    /// The seed of the search that made the matrices.
    pub seed: Option<u64>,
    /// A hash of the spec the matrices were made for.
    pub spec_hash: Option<String>,
    /// Where the matrices come from (e.g. `sobol new-joe-kuo-6.21201`).
    pub source: Option<String>,
    /// Verified t-values (the verifier's summary object).
    pub verified: Option<serde_json::Value>,
    /// A one-line summary of the verified t-values, for source headers.
    #[serde(skip)]
    pub t_summary: Option<String>,
    /// The prefix of the symbols of C and Rust sources (default `genmat`).
    #[serde(skip)]
    pub symbol: Option<String>,
    /// A name per dimension (a spec's `dims`), kept in JSON as `dim_names`
    /// and in the comments of text formats as a `dims:` line.
    #[serde(skip)]
    pub dim_names: Option<Vec<String>>,
}

/// The `dims:` comment of text formats: `dims: 0 pixel_x, 1 pixel_y`.
fn names_line(names: &[String]) -> String {
    let parts: Vec<String> = names
        .iter()
        .enumerate()
        .map(|(i, n)| format!("{i} {}", n.replace([',', '\n'], " ")))
        .collect();
    format!("dims: {}", parts.join(", "))
}

/// The dimension names a file carries: JSON's `dim_names`, or a `dims:`
/// comment line (`# dims: 0 a, 1 b` in dnet and MatBuilder files, `// dims:`
/// in C and Rust). `None` when there are none or they do not parse.
pub fn dim_names_in(text: &str) -> Option<Vec<String>> {
    if text.trim_start().starts_with('{') {
        let v: serde_json::Value = serde_json::from_str(text).ok()?;
        return v
            .get("dim_names")?
            .as_array()?
            .iter()
            .map(|x| x.as_str().map(str::to_string))
            .collect();
    }
    for line in text.lines().take(64) {
        let body = line
            .trim_start()
            .trim_start_matches(['#', '/'])
            .trim_start();
        let Some(rest) = body.strip_prefix("dims: ") else {
            continue;
        };
        let mut names = Vec::new();
        for (i, part) in rest.split(", ").enumerate() {
            let (idx, name) = part.split_once(' ')?;
            if idx.parse::<usize>().ok()? != i {
                return None;
            }
            names.push(name.to_string());
        }
        return Some(names);
    }
    None
}

impl JsonMetadata {
    /// Provenance as `key: value` lines for the comment headers of text formats.
    pub fn comment_lines(&self) -> Vec<String> {
        let mut v = Vec::new();
        if let Some(s) = &self.source {
            v.push(format!("source: {s}"));
        }
        if let Some(s) = self.seed {
            v.push(format!("seed: {s}"));
        }
        if let Some(h) = &self.spec_hash {
            v.push(format!("spec hash: {h}"));
        }
        if let Some(n) = &self.dim_names {
            v.push(names_line(n));
        }
        match (&self.t_summary, &self.verified) {
            (Some(t), _) => v.push(t.clone()),
            (None, Some(t)) => v.push(format!("verified: {t}")),
            (None, None) => {}
        }
        v
    }
}

/// One matrix: columns as integers (base 2) or rows of digits.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum JsonMatrix {
    /// Column integers, row 0 the most significant of `rows` digits.
    Columns {
        /// Column `c` as an integer.
        columns: Vec<u64>,
    },
    /// `rows[k][c]` is entry `(k, c)`.
    Rows {
        /// The rows of digits.
        rows: Vec<Vec<Digit>>,
    },
}

/// The JSON document.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JsonNet {
    /// Always `"genmat-net"`.
    pub format: String,
    /// The genmat version that wrote it.
    pub version: String,
    /// b.
    pub base: u32,
    /// m: columns.
    pub m: usize,
    /// r: rows.
    pub rows: usize,
    /// s: dimensions.
    pub s: usize,
    /// The seed of the search that made the matrices.
    #[serde(default)]
    pub seed: Option<u64>,
    /// A hash of the spec the matrices were made for.
    #[serde(default)]
    pub spec_hash: Option<String>,
    /// Where the matrices come from.
    #[serde(default)]
    pub source: Option<String>,
    /// Verified t-values.
    #[serde(default)]
    pub verified: Option<serde_json::Value>,
    /// A name per dimension (from the spec), when there are names.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub dim_names: Option<Vec<String>>,
    /// One entry per dimension (checked key by key on reading: see
    /// [`JsonMatrix`]).
    pub matrices: Vec<serde_json::Value>,
}

pub(super) fn write<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    out: &mut W,
) -> Result<()> {
    let matrices: Vec<JsonMatrix> = net
        .matrices()
        .iter()
        .map(|c| {
            if net.field().is_binary() {
                JsonMatrix::Columns {
                    columns: (0..c.n_cols()).map(|k| c.column_value(k)).collect(),
                }
            } else {
                JsonMatrix::Rows {
                    rows: (0..c.n_rows()).map(|k| c.row_digits(k)).collect(),
                }
            }
        })
        .collect();
    let doc = JsonNet {
        format: FORMAT_TAG.to_string(),
        version: env!("CARGO_PKG_VERSION").to_string(),
        base: net.base(),
        m: net.n_cols(),
        rows: net.n_rows(),
        s: net.n_dims(),
        seed: meta.seed,
        spec_hash: meta.spec_hash.clone(),
        source: meta.source.clone(),
        verified: meta.verified.clone(),
        dim_names: meta.dim_names.clone(),
        matrices: matrices
            .into_iter()
            .map(|m: JsonMatrix| serde_json::to_value(m).expect("a matrix serializes"))
            .collect(),
    };
    let text = serde_json::to_string_pretty(&doc)
        .map_err(|e| Error::Internal(format!("serializing the net: {e}")))?;
    out.write_all(text.as_bytes())
        .and_then(|_| out.write_all(b"\n"))
        .map_err(|e| Error::io("writing json", e))
}

/// Why a `matrices` entry is refused: the message, and the index of the
/// offending number among the entry's numbers (for its line) when one is.
type EntryError = (String, Option<usize>);

/// One `matrices` entry: an object with exactly one key, `columns` (base 2)
/// or `rows`, each value checked on its own (serde's untagged enum said
/// only that no variant matched).
fn matrix_entry(v: &serde_json::Value) -> std::result::Result<JsonMatrix, EntryError> {
    let obj = v.as_object().ok_or_else(|| {
        (
            "expected an object {\"columns\": [...]} or {\"rows\": [[...]]}".to_string(),
            None,
        )
    })?;
    if let Some(k) = obj.keys().find(|k| *k != "columns" && *k != "rows") {
        return Err((
            format!("unknown key `{k}`: expected `columns` or `rows`"),
            None,
        ));
    }
    if obj.len() != 1 {
        return Err((
            "expected exactly one of `columns` and `rows`".to_string(),
            None,
        ));
    }
    let list = |v: &serde_json::Value,
                what: &str|
     -> std::result::Result<Vec<serde_json::Value>, EntryError> {
        v.as_array()
            .cloned()
            .ok_or_else(|| (format!("`{what}` must be a list"), None))
    };
    // The n-th number of the entry, as an integer of at most `max`.
    let number = |x: &serde_json::Value, n: usize, what: String, max: u64| {
        x.as_u64().filter(|&u| u <= max).ok_or_else(|| {
            (
                format!("{what} = {x}: expected an integer from 0 to {max}"),
                x.is_number().then_some(n),
            )
        })
    };
    if let Some(cols) = obj.get("columns") {
        let columns = list(cols, "columns")?
            .iter()
            .enumerate()
            .map(|(i, x)| number(x, i, format!("columns[{i}]"), u64::MAX))
            .collect::<std::result::Result<Vec<u64>, _>>()?;
        return Ok(JsonMatrix::Columns { columns });
    }
    let mut n = 0;
    let mut rows = Vec::new();
    for (k, row) in list(&obj["rows"], "rows")?.iter().enumerate() {
        let mut digits = Vec::new();
        for (c, x) in list(row, &format!("rows[{k}]"))?.iter().enumerate() {
            digits.push(number(x, n, format!("rows[{k}][{c}]"), u64::from(Digit::MAX))? as Digit);
            n += 1;
        }
        rows.push(digits);
    }
    Ok(JsonMatrix::Rows { rows })
}

/// The byte offset of the top-level key `key` (`"key"` then a colon) in
/// `text`; `None` when it is not found.
fn key_at(text: &str, key: &str) -> Option<usize> {
    let quoted = format!("\"{key}\"");
    let mut from = 0;
    while let Some(i) = text[from..].find(&quoted) {
        let at = from + i;
        let after = text[at + quoted.len()..].trim_start();
        if after.starts_with(':') {
            return Some(at);
        }
        from = at + quoted.len();
    }
    None
}

/// The byte ranges of the `matrices` entries in `text`, in order; `None`
/// when they cannot be found (the document parsed, so rarely).
fn entry_spans(text: &str) -> Option<Vec<std::ops::Range<usize>>> {
    let key = text.find("\"matrices\"")?;
    let open = key + text[key..].find('[')?;
    let (mut depth, mut in_str, mut esc) = (0usize, false, false);
    let mut spans = Vec::new();
    let mut start: Option<usize> = None;
    for (i, ch) in text[open + 1..].char_indices() {
        let i = i + open + 1;
        if in_str {
            match (esc, ch) {
                (true, _) => esc = false,
                (false, '\\') => esc = true,
                (false, '"') => in_str = false,
                _ => {}
            }
            continue;
        }
        match ch {
            '"' => in_str = true,
            '[' | '{' => depth += 1,
            ']' | '}' if depth == 0 => {
                spans.extend(start.map(|s| s..i));
                return Some(spans);
            }
            ']' | '}' => depth -= 1,
            ',' if depth == 0 => {
                spans.extend(start.take().map(|s| s..i));
                continue;
            }
            _ => {}
        }
        if start.is_none() && !ch.is_whitespace() {
            start = Some(i);
        }
    }
    None
}

/// The byte offset of the `n`-th number in `text[span]` (outside strings).
fn nth_number(text: &str, span: std::ops::Range<usize>, n: usize) -> Option<usize> {
    let bytes = text.as_bytes();
    let (mut in_str, mut esc, mut seen) = (false, false, 0);
    let mut i = span.start;
    while i < span.end {
        let b = bytes[i];
        if in_str {
            match (esc, b) {
                (true, _) => esc = false,
                (false, b'\\') => esc = true,
                (false, b'"') => in_str = false,
                _ => {}
            }
        } else if b == b'"' {
            in_str = true;
        } else if b == b'-' || b.is_ascii_digit() {
            if seen == n {
                return Some(i);
            }
            seen += 1;
            while i < span.end && (bytes[i].is_ascii_alphanumeric() || b"+-.".contains(&bytes[i])) {
                i += 1;
            }
            continue;
        }
        i += 1;
    }
    None
}

pub(super) fn read(text: &str, source: &str) -> Result<DigitalNet> {
    let doc: JsonNet = serde_json::from_str(text).map_err(|e| {
        Error::input_at(
            Location::at(source, e.line(), e.column()),
            // serde_json's message ends with the place, which the
            // location already gives.
            format!(
                "invalid genmat JSON: {}",
                e.to_string().trim_end_matches(&format!(
                    " at line {} column {}",
                    e.line(),
                    e.column()
                ))
            ),
        )
    })?;
    let places = Places {
        text,
        source,
        spans: std::cell::OnceCell::new(),
    };
    let field = check_header(&doc, &places)?;
    let matrices = doc
        .matrices
        .iter()
        .enumerate()
        .map(|(j, raw)| matrix_of(&doc, j, raw, field, &places))
        .collect::<Result<Vec<_>>>()?;
    DigitalNet::new(matrices).map_err(|e| e.in_source(source))
}

/// Where in the text an error is: at a byte offset (its line and
/// column), or at the file where there is none; the entries of
/// `matrices` found only when an error needs them.
struct Places<'a> {
    text: &'a str,
    source: &'a str,
    spans: std::cell::OnceCell<Option<Vec<std::ops::Range<usize>>>>,
}

impl Places<'_> {
    fn at_offset(&self, offset: Option<usize>, msg: String) -> Error {
        match offset {
            Some(o) => Error::input_at(Location::at_offset(self.source, self.text, o), msg),
            None => Error::input_at(Location::source(self.source), msg),
        }
    }

    /// The text of entry j of `matrices`.
    fn entry_span(&self, j: usize) -> Option<std::ops::Range<usize>> {
        self.spans
            .get_or_init(|| entry_spans(self.text))
            .as_ref()
            .and_then(|v| v.get(j).cloned())
    }

    fn entry_start(&self, j: usize) -> Option<usize> {
        self.entry_span(j).map(|sp| sp.start)
    }
}

/// The format tag, the base (its field), and `s` against `dim_names` and
/// `matrices`.
fn check_header(doc: &JsonNet, places: &Places) -> Result<Field> {
    let text = places.text;
    if doc.format != FORMAT_TAG {
        return Err(places.at_offset(
            key_at(text, "format"),
            format!("`format` is `{}`, expected `{FORMAT_TAG}`", doc.format),
        ));
    }
    let field = Field::new(doc.base as u64).map_err(|e| match e {
        Error::Input(ie) => places.at_offset(key_at(text, "base"), ie.message),
        other => other,
    })?;
    if let Some(n) = &doc.dim_names
        && n.len() != doc.s
    {
        return Err(places.at_offset(
            key_at(text, "dim_names"),
            format!("`s` is {} but `dim_names` has {} entries", doc.s, n.len()),
        ));
    }
    if doc.matrices.len() != doc.s {
        // At the first entry past `s`, or at `s` when there are fewer.
        let offset = if doc.matrices.len() > doc.s {
            places.entry_start(doc.s)
        } else {
            key_at(text, "s")
        };
        return Err(places.at_offset(
            offset,
            format!(
                "`s` is {} but `matrices` has {} entries",
                doc.s,
                doc.matrices.len()
            ),
        ));
    }
    Ok(field)
}

/// Entry j of `matrices`, in columns or rows, of the document's shape.
fn matrix_of(
    doc: &JsonNet,
    j: usize,
    raw: &serde_json::Value,
    field: Field,
    places: &Places,
) -> Result<GenMatrix> {
    let at = |e: Error| match e {
        Error::Input(ie) => places.at_offset(
            places.entry_start(j),
            format!("matrices[{j}]: {}", ie.message),
        ),
        other => other,
    };
    let m = matrix_entry(raw).map_err(|(msg, n)| {
        let msg = format!("matrices[{j}]: {msg}");
        let offset = match (places.entry_span(j), n) {
            (Some(sp), Some(n)) => nth_number(places.text, sp, n),
            (sp, _) => sp.map(|sp| sp.start),
        };
        places.at_offset(offset, msg)
    })?;
    match &m {
        JsonMatrix::Columns { columns } => {
            if columns.len() != doc.m {
                return Err(places.at_offset(
                    places.entry_start(j),
                    format!(
                        "matrices[{j}] has {} columns, `m` is {}",
                        columns.len(),
                        doc.m
                    ),
                ));
            }
            GenMatrix::from_column_values(field, doc.rows, columns).map_err(at)
        }
        JsonMatrix::Rows { rows } => {
            if rows.len() != doc.rows || rows.iter().any(|r| r.len() != doc.m) {
                return Err(places.at_offset(
                    places.entry_start(j),
                    format!(
                        "matrices[{j}] must have `rows` = {} rows of `m` = {} digits",
                        doc.rows, doc.m
                    ),
                ));
            }
            GenMatrix::from_rows(field, rows).map_err(at)
        }
    }
}
