//! The TOML spec language (documented key by key in `constraints/README.md`).
//!
//! ```toml
//! base = 2
//! m = 16
//! rows = 32                  # default m
//! dims = ["px", "py", "lu", "lv", "time"]   # or a count: dims = 5
//! seed = 7
//! structure = "upper-triangular"            # or "full"
//!
//! [[net]]
//! dims = ["px", "py"]        # names or indices, or "all"
//! group = "all-pairs"        # optional: "all-pairs", "all-triples", "consecutive"
//! t = 0
//! from = 1
//! to = 16
//! shapes = "all"             # "all" | "stratified" | { max_unbalance = 2 } | { multiple_of = 2 }
//! weight = 1.0               # present => soft
//!
//! [[fixed]]
//! dim = "time"
//! matrix = "identity"        # "identity" | "reversed-identity" | "sobol:N" | { file = "m.json" }
//!
//! [merit]                    # or `merit = false`; absent = the default merit
//! orders = [2, 3]
//! weights = [1.0, 1.0]
//! dims = ["px", "py", "lu", "lv"]   # default all
//! from = 1
//! to = 16
//! aggregate = "max-then-sum" # or "sum-then-max"
//! power = 1.2                # each t counts (1.2^t - 1)/0.2 in the sums (default 1.2 with sum-then-max, 1 with max-then-sum)
//! neighbours = 8             # only projections within 8 consecutive merit dims
//! all_pairs_at = 16          # ... and every other pair at k = 16 (with neighbours)
//! baseline = "sobol"         # first: nowhere worse than Joe–Kuo Sobol' (base 2); "none": not even the floor
//! groups = [["px", "py", "lu", "lv"]]   # 4-D projections scored (default: the
//!                            # conditions' groups and consecutive fours); false: none
//! group_weight = 0.5         # order 4's weight over its groups
//! repair = true              # the polish also mends prefixes above Sobol's max + 1 (slower)
//! ```

use serde::Deserialize;
use toml::Spanned;

use super::{
    Aggregate, Baseline, Condition, Construction, MeritParts, ShapeFilter, SpecParts, Structure,
    line_col, text_hash,
};
use crate::error::{Error, Location, Result};
use crate::field::Field;
use crate::formats::{self, Loaded, ReadOptions};
use crate::net::{GenMatrix, JoeKuoTable};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSpec {
    /// 2 when absent.
    base: Option<Spanned<u64>>,
    m: Spanned<u64>,
    rows: Option<Spanned<u64>>,
    dims: Spanned<RawDims>,
    #[serde(default = "default_seed")]
    seed: u64,
    structure: Option<Spanned<String>>,
    construction: Option<Spanned<String>>,
    sobol: Option<Spanned<RawSobol>>,
    #[serde(default)]
    net: Vec<Spanned<RawNet>>,
    #[serde(default)]
    fixed: Vec<Spanned<RawFixed>>,
    merit: Option<Spanned<RawMerit>>,
}

/// The `[sobol]` table of `construction = "sobol"`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawSobol {
    candidates: Option<u64>,
    joe_kuo: Option<bool>,
    start: Option<String>,
    passes: Option<u64>,
    property_a: Option<u64>,
    criterion: Option<String>,
}

/// `merit = true | false` or a `[merit]` table. Not serde's `untagged`:
/// that buffers the table and, on any error inside it, says only that no
/// variant matched — at the table's header, naming no key. Dispatching on
/// what the parser gives keeps its errors at the key.
enum RawMerit {
    Switch(bool),
    Table(Box<RawMeritTable>),
}

impl<'de> Deserialize<'de> for RawMerit {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> std::result::Result<Self, D::Error> {
        struct Visit;
        impl<'de> serde::de::Visitor<'de> for Visit {
            type Value = RawMerit;
            fn expecting(&self, f: &mut std::fmt::Formatter) -> std::fmt::Result {
                f.write_str("true, false or a [merit] table")
            }
            fn visit_bool<E: serde::de::Error>(self, v: bool) -> std::result::Result<RawMerit, E> {
                Ok(RawMerit::Switch(v))
            }
            fn visit_map<A: serde::de::MapAccess<'de>>(
                self,
                map: A,
            ) -> std::result::Result<RawMerit, A::Error> {
                RawMeritTable::deserialize(serde::de::value::MapAccessDeserializer::new(map))
                    .map(|t| RawMerit::Table(Box::new(t)))
            }
        }
        d.deserialize_any(Visit)
    }
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMeritTable {
    orders: Option<Vec<u64>>,
    weights: Option<Vec<f64>>,
    dims: Option<RawSelection>,
    from: Option<u64>,
    to: Option<u64>,
    aggregate: Option<String>,
    power: Option<f64>,
    neighbours: Option<u64>,
    all_pairs_at: Option<u64>,
    baseline: Option<String>,
    groups: Option<RawGroups>,
    group_weight: Option<f64>,
    repair: Option<bool>,
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "`groups`: expected true, false or a list of groups of 4 dimensions (indices or names)"
)]
enum RawGroups {
    Switch(bool),
    Lists(Vec<Vec<RawDimRef>>),
}

fn default_seed() -> u64 {
    1
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "`dims`: expected a count of dimensions (an integer >= 1) or a list of names"
)]
enum RawDims {
    Count(u64),
    Names(Vec<String>),
}

#[derive(Deserialize, Clone)]
#[serde(
    untagged,
    expecting = "expected a dimension: its 0-based index or its name"
)]
enum RawDimRef {
    Index(u64),
    Name(String),
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "`dims`: expected a list of dimensions (0-based indices or names) or a keyword such as \"all\""
)]
enum RawSelection {
    Keyword(String),
    List(Vec<RawDimRef>),
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "`shapes`: expected \"all\", \"stratified\", { max_unbalance = U } or { multiple_of = R } (integers U >= 0, R >= 1)"
)]
enum RawShapes {
    Name(String),
    Unbalance(RawUnbalance),
    Multiple(RawMultiple),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawUnbalance {
    max_unbalance: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawMultiple {
    multiple_of: u64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawNet {
    dims: RawSelection,
    group: Option<String>,
    #[serde(default)]
    t: u64,
    from: Option<u64>,
    to: Option<u64>,
    shapes: Option<RawShapes>,
    weight: Option<f64>,
    name: Option<String>,
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "`matrix`: expected \"identity\", \"reversed-identity\", \"sobol:N\" or { file = \"...\" }"
)]
enum RawMatrix {
    Name(String),
    File(RawFile),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFile {
    file: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFixed {
    dim: RawDimRef,
    matrix: RawMatrix,
}

/// The key whose value holds byte `start`: the last `key =` on its line
/// before it (`orders = [2, 2.5]`, `shapes = { max_unbalance = -1 }`);
/// `None` for a header or a key, or past a string.
fn key_before(text: &str, start: usize) -> Option<&str> {
    let head = text.get(..start)?;
    let line = &head[head.rfind('\n').map_or(0, |i| i + 1)..];
    let eq = line.rfind('=')?;
    if line[eq..].contains(['"', '\'']) {
        return None;
    }
    let key = line[..eq]
        .trim_end()
        .rsplit(|c: char| c.is_whitespace() || c == '{' || c == ',')
        .next()?;
    (!key.is_empty()
        && key
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-'))
    .then_some(key)
}

/// Parse a TOML spec into the parts [`super::Spec::new`] validates.
pub fn parse(text: &str, source: &str) -> Result<SpecParts> {
    let raw = read(text, source)?;
    let mut cx = Cx {
        text,
        source,
        dim_names: Vec::new(),
    };
    let (field, m, n_rows) = cx.sizes(&raw)?;
    cx.dim_names = cx.dim_names(&raw.dims)?;
    let structure = cx.structure(raw.structure.as_ref())?;
    let construction = cx.construction(&raw)?;
    let mut conditions = Vec::new();
    for net in &raw.net {
        cx.push_conditions(net, m, &mut conditions)?;
    }
    let mut fixed: Vec<(usize, GenMatrix, Option<usize>)> = Vec::new();
    for spanned in &raw.fixed {
        let span = spanned.span();
        let dim = cx.resolve(&spanned.get_ref().dim, span.clone())?;
        if fixed.iter().any(|(d, _, _)| *d == dim) {
            return Err(cx.at(
                span,
                format!("dimension `{}` is fixed twice", cx.dim_names[dim]),
            ));
        }
        let matrix = cx.fixed_matrix(&spanned.get_ref().matrix, span.clone(), field, m)?;
        fixed.push((dim, matrix, Some(line_col(text, span.start).0)));
    }
    let merit = match &raw.merit {
        None => Some(MeritParts::default()),
        Some(spanned) => match spanned.get_ref() {
            RawMerit::Switch(true) => Some(MeritParts::default()),
            RawMerit::Switch(false) => None,
            RawMerit::Table(t) => Some(cx.merit(t, spanned.span())?),
        },
    };
    Ok(SpecParts {
        field,
        m,
        n_rows,
        dim_names: cx.dim_names,
        seed: raw.seed,
        conditions,
        fixed,
        structure,
        construction,
        merit,
        source: source.to_string(),
        hash: text_hash(text),
    })
}

/// The TOML text as the raw tables: a syntax error or a value of the
/// wrong type at its line and column, with its key named.
fn read(text: &str, source: &str) -> Result<RawSpec> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = e.span().map(|s| line_col(text, s.start)).unwrap_or((1, 1));
        let message = e.message().trim();
        // A wrong value: name its key, which serde's message leaves out.
        let message = match e.span().and_then(|s| key_before(text, s.start)) {
            Some(key) if !message.contains(&format!("`{key}`")) => format!("`{key}`: {message}"),
            _ => message.to_string(),
        };
        Error::input_at(Location::at(source, line, column), message)
    })
}

type Span = std::ops::Range<usize>;

/// What the checks of one spec's values share: the text (for lines), the
/// file's name, and the dimension names once they are read.
struct Cx<'a> {
    text: &'a str,
    source: &'a str,
    dim_names: Vec<String>,
}

impl Cx<'_> {
    /// An input error at the line of byte `span.start`.
    fn at(&self, span: Span, msg: String) -> Error {
        Error::at_line(self.source, line_col(self.text, span.start).0, msg)
    }

    /// An input error from a check elsewhere, moved to the line of `span`.
    fn here(&self, span: Span, e: Error) -> Error {
        match e {
            Error::Input(ie) => self.at(span, ie.message),
            o => o,
        }
    }

    /// `base`, `m` and `rows`.
    fn sizes(&self, raw: &RawSpec) -> Result<(Field, usize, usize)> {
        let field = match &raw.base {
            None => Field::BINARY,
            Some(b) => Field::new(*b.get_ref()).map_err(|e| self.here(b.span(), e))?,
        };
        let m = *raw.m.get_ref() as usize;
        crate::net::check_size(field, m, m).map_err(|e| self.here(raw.m.span(), e))?;
        let n_rows = match &raw.rows {
            None => m,
            Some(r) => {
                let rows = *r.get_ref() as usize;
                if rows < m {
                    return Err(self.at(
                        r.span(),
                        format!("rows = {rows} is below m = {m}: expected at least m"),
                    ));
                }
                crate::net::check_size(field, rows, m).map_err(|e| self.here(r.span(), e))?;
                rows
            }
        };
        Ok((field, m, n_rows))
    }

    /// The names of `dims` (a count gives "0", "1", ...): at least one, at
    /// most the limit, none twice.
    fn dim_names(&self, dims: &Spanned<RawDims>) -> Result<Vec<String>> {
        let count = match dims.get_ref() {
            RawDims::Count(n) => *n,
            RawDims::Names(v) => v.len() as u64,
        };
        if count == 0 {
            return Err(self.at(
                dims.span(),
                "`dims` is empty: expected names or a count >= 1".into(),
            ));
        }
        if count > crate::limits::MAX_SPEC_DIMS as u64 {
            return Err(self.at(
                dims.span(),
                format!(
                    "`dims` = {count}: a spec has at most {} dimensions",
                    crate::limits::MAX_SPEC_DIMS
                ),
            ));
        }
        let names: Vec<String> = match dims.get_ref() {
            RawDims::Count(n) => (0..*n as usize).map(|d| d.to_string()).collect(),
            RawDims::Names(v) => v.clone(),
        };
        let mut seen = std::collections::HashSet::with_capacity(names.len());
        if let Some(n) = names.iter().find(|n| !seen.insert(n.as_str())) {
            return Err(self.at(dims.span(), format!("dimension name `{n}` appears twice")));
        }
        Ok(names)
    }

    /// A dimension by index or name (a name that is a number in range is
    /// that index).
    fn resolve(&self, r: &RawDimRef, span: Span) -> Result<usize> {
        let names = &self.dim_names;
        match r {
            RawDimRef::Index(i) if (*i as usize) < names.len() => Ok(*i as usize),
            RawDimRef::Index(i) => Err(self.at(
                span,
                format!(
                    "dimension {i} does not exist: the spec has {} (0 to {})",
                    names.len(),
                    names.len() - 1
                ),
            )),
            RawDimRef::Name(n) => names
                .iter()
                .position(|x| x == n)
                .or_else(|| n.parse::<usize>().ok().filter(|&i| i < names.len()))
                .ok_or_else(|| {
                    self.at(
                        span,
                        format!(
                            "unknown dimension `{n}`: expected one of {}",
                            names.join(", ")
                        ),
                    )
                }),
        }
    }

    /// Dimensions listed at `span`, each resolved.
    fn resolve_all(&self, list: &[RawDimRef], span: &Span) -> Result<Vec<usize>> {
        list.iter().map(|r| self.resolve(r, span.clone())).collect()
    }

    fn structure(&self, s: Option<&Spanned<String>>) -> Result<Structure> {
        let Some(s) = s else {
            return Ok(Structure::UpperTriangular);
        };
        match s.get_ref().as_str() {
            "upper-triangular" => Ok(Structure::UpperTriangular),
            "full" => Ok(Structure::Full),
            other => Err(self.at(
                s.span(),
                format!("unknown structure `{other}`: expected \"upper-triangular\" or \"full\""),
            )),
        }
    }

    /// `construction`, with its `[sobol]` table.
    fn construction(&self, raw: &RawSpec) -> Result<Construction> {
        let Some(c) = &raw.construction else {
            if let Some(t) = &raw.sobol {
                return Err(self.at(
                    t.span(),
                    "a [sobol] table needs construction = \"sobol\"".to_string(),
                ));
            }
            return Ok(Construction::Columns);
        };
        match c.get_ref().as_str() {
            "columns" => Ok(Construction::Columns),
            "sobol" => self.sobol(raw, c.span()),
            other => Err(self.at(
                c.span(),
                format!("unknown construction `{other}`: expected \"columns\" or \"sobol\""),
            )),
        }
    }

    /// `construction = "sobol"`: its `[sobol]` table's keys, in range, and
    /// none of the keys it takes no part of.
    fn sobol(&self, raw: &RawSpec, construction: Span) -> Result<Construction> {
        let t = raw.sobol.as_ref().map(|t| t.get_ref());
        let span = raw.sobol.as_ref().map_or(construction, |t| t.span());
        let candidates = t.and_then(|t| t.candidates).unwrap_or(64);
        if candidates == 0 || candidates > 1 << 20 {
            return Err(self.at(
                span,
                format!("[sobol] candidates = {candidates}: expected 1 to 1048576"),
            ));
        }
        let bad = if let Some(net) = raw.net.first() {
            Some(("[[net]] conditions", net.span()))
        } else if let Some(fixed) = raw.fixed.first() {
            Some(("[[fixed]] matrices", fixed.span()))
        } else {
            raw.base
                .as_ref()
                .filter(|b| *b.get_ref() != 2)
                .map(|b| ("a base other than 2", b.span()))
        };
        if let Some((what, span)) = bad {
            return Err(self.at(
                span,
                format!(
                    "construction = \"sobol\" searches direction numbers on its own criterion and takes no {what}"
                ),
            ));
        }
        let improve = match t.and_then(|t| t.start.as_deref()) {
            None | Some("joe-kuo") => true,
            Some("scratch") => false,
            Some(other) => {
                return Err(self.at(
                    span,
                    format!("[sobol] start = {other:?}: expected \"joe-kuo\" or \"scratch\""),
                ));
            }
        };
        let passes = t.and_then(|t| t.passes).unwrap_or(1);
        if passes == 0 || passes > 100 {
            return Err(self.at(
                span,
                format!("[sobol] passes = {passes}: expected 1 to 100"),
            ));
        }
        let property_a = t.and_then(|t| t.property_a).unwrap_or(0);
        if property_a > 21201 {
            return Err(self.at(
                span,
                format!("[sobol] property_a = {property_a}: expected 0 to 21201 dimensions"),
            ));
        }
        let criterion = match t.and_then(|t| t.criterion.as_deref()) {
            None | Some("t-sums") => 0,
            Some(d)
                if d.strip_prefix('d')
                    .is_some_and(|q| q.len() == 1 && (b'1'..=b'9').contains(&q.as_bytes()[0])) =>
            {
                u32::from(d.as_bytes()[1] - b'0')
            }
            Some(other) => {
                return Err(self.at(
                    span,
                    format!(
                        "[sobol] criterion = {other:?}: expected \"t-sums\" or \"d1\" to \"d9\" (Joe and Kuo's D^(q); new-joe-kuo-6.21201 was searched on \"d6\")"
                    ),
                ));
            }
        };
        Ok(Construction::Sobol {
            candidates: candidates as usize,
            joe_kuo: t.and_then(|t| t.joe_kuo).unwrap_or(true),
            improve,
            passes: passes as usize,
            property_a: property_a as usize,
            criterion,
        })
    }

    /// One `[[net]]` table's conditions, one per projection of its group,
    /// appended to `out` (whose length counts against the limit).
    fn push_conditions(
        &self,
        spanned: &Spanned<RawNet>,
        m: usize,
        out: &mut Vec<Condition>,
    ) -> Result<()> {
        let span = spanned.span();
        let line = line_col(self.text, span.start).0;
        let n = spanned.get_ref();
        let listed = self.net_dims(n, &span)?;
        let group = match (&n.dims, &n.group) {
            (_, Some(g)) => Some(g.as_str()),
            (RawSelection::Keyword(k), None) if k != "all" => Some(k.as_str()),
            _ => None,
        };
        let mut sorted = listed.clone();
        sorted.sort_unstable();
        if sorted.windows(2).any(|w| w[0] == w[1]) {
            return Err(self.at(span, "a dimension is named twice in `dims`".into()));
        }
        // The count before the expansion allocates anything.
        let l = listed.len() as u128;
        let count = match group {
            Some("all-pairs") => l * l.saturating_sub(1) / 2,
            Some("all-triples") => l * l.saturating_sub(1) * l.saturating_sub(2) / 6,
            _ => 1,
        };
        if count + out.len() as u128 > super::MAX_CONDITIONS as u128 {
            return Err(self.at(
                span,
                format!(
                    "this [[net]] names {count} projections; a spec has at most {} conditions",
                    super::MAX_CONDITIONS
                ),
            ));
        }
        let sets: Vec<Vec<usize>> = match group {
            None => vec![listed],
            Some("all-pairs") => crate::combin::subsets(&listed, 2),
            Some("all-triples") => crate::combin::subsets(&listed, 3),
            Some("consecutive") => listed.windows(2).map(|w| w.to_vec()).collect(),
            Some(other) => {
                return Err(self.at(
                    span,
                    format!(
                        "unknown group `{other}`: expected \"all-pairs\", \"all-triples\" or \"consecutive\""
                    ),
                ));
            }
        };
        if sets.is_empty() || sets.iter().any(|s| s.is_empty()) {
            return Err(self.at(
                span,
                "the condition names no projection (an empty `dims` or too few for the group)"
                    .into(),
            ));
        }
        let shapes = self.shapes(n.shapes.as_ref(), &span)?;
        for mut dims in sets {
            dims.sort_unstable();
            let label = dims
                .iter()
                .map(|&d| self.dim_names[d].as_str())
                .collect::<Vec<_>>()
                .join(" ");
            let name = match &n.name {
                Some(x) if group.is_none() => x.clone(),
                Some(x) => format!("{x} [{label}]"),
                None if n.weight.is_some() => format!("weak net {label}"),
                None => format!("net {label}"),
            };
            out.push(Condition {
                name,
                dims,
                t: n.t as usize,
                from: n.from.unwrap_or(1) as usize,
                to: n.to.unwrap_or(m as u64) as usize,
                shapes,
                weight: n.weight,
                line: Some(line),
            });
        }
        Ok(())
    }

    /// A `[[net]]`'s `dims`: a list, `"all"`, or a group's keyword
    /// standing for all dimensions.
    fn net_dims(&self, n: &RawNet, span: &Span) -> Result<Vec<usize>> {
        match &n.dims {
            RawSelection::List(v) => self.resolve_all(v, span),
            RawSelection::Keyword(k) => match k.as_str() {
                "all" => Ok((0..self.dim_names.len()).collect()),
                "all-pairs" | "consecutive" | "all-triples" if n.group.is_none() => {
                    Ok((0..self.dim_names.len()).collect())
                }
                other => Err(self.at(
                    span.clone(),
                    format!(
                        "`dims = \"{other}\"`: expected a list of dimensions, \"all\", \"all-pairs\", \"all-triples\" or \"consecutive\""
                    ),
                )),
            },
        }
    }

    fn shapes(&self, shapes: Option<&RawShapes>, span: &Span) -> Result<ShapeFilter> {
        Ok(match shapes {
            None => ShapeFilter::All,
            Some(RawShapes::Name(s)) if s == "all" => ShapeFilter::All,
            Some(RawShapes::Name(s)) if s == "stratified" => ShapeFilter::Stratified,
            Some(RawShapes::Name(s)) => {
                return Err(self.at(
                    span.clone(),
                    format!(
                        "unknown shapes `{s}`: expected \"all\", \"stratified\", {{ max_unbalance = U }} or {{ multiple_of = R }}"
                    ),
                ));
            }
            Some(RawShapes::Unbalance(u)) => ShapeFilter::MaxUnbalance(u.max_unbalance as usize),
            Some(RawShapes::Multiple(r)) if (1..=64).contains(&r.multiple_of) => {
                ShapeFilter::MultipleOf(r.multiple_of as usize)
            }
            Some(RawShapes::Multiple(r)) => {
                return Err(self.at(
                    span.clone(),
                    format!(
                        "shapes {{ multiple_of = {} }}: expected an integer from 1 to 64 (the digits of one base-b^r digit)",
                        r.multiple_of
                    ),
                ));
            }
        })
    }

    /// A `[[fixed]]` table's matrix, m x m.
    fn fixed_matrix(
        &self,
        matrix: &RawMatrix,
        span: Span,
        field: Field,
        m: usize,
    ) -> Result<GenMatrix> {
        match matrix {
            RawMatrix::Name(n) if n == "identity" => GenMatrix::identity(field, m, m),
            RawMatrix::Name(n) if n == "reversed-identity" => {
                GenMatrix::reversed_identity(field, m, m)
            }
            RawMatrix::Name(n) if n.starts_with("sobol:") => {
                if !field.is_binary() {
                    return Err(self.at(span, "`sobol:N` matrices are base 2".into()));
                }
                let j: usize = n[6..].parse().map_err(|_| {
                    self.at(
                        span.clone(),
                        format!("`{n}`: expected sobol:N with N a dimension index"),
                    )
                })?;
                JoeKuoTable::embedded()
                    .matrix(j, m, m)
                    .map_err(|e| self.at(span, e.to_string()))
            }
            RawMatrix::Name(n) => Err(self.at(
                span,
                format!(
                    "unknown matrix `{n}`: expected \"identity\", \"reversed-identity\", \"sobol:N\" or {{ file = \"...\" }}"
                ),
            )),
            RawMatrix::File(RawFile { file }) => self.matrix_file(file, span, field, m),
        }
    }

    /// `{ file = "..." }`: a net file beside the spec, its first matrix.
    fn matrix_file(&self, file: &str, span: Span, field: Field, m: usize) -> Result<GenMatrix> {
        let path = std::path::Path::new(self.source)
            .parent()
            .unwrap_or(std::path::Path::new("."))
            .join(file);
        let text = std::fs::read_to_string(&path).map_err(|e| {
            self.at(
                span.clone(),
                format!("cannot read matrix file {}: {e}", path.display()),
            )
        })?;
        let name = path.display().to_string();
        let net = match formats::read_str(&text, &name, None, ReadOptions::default())? {
            Loaded::Net(n) => n,
            Loaded::Sobol { table, .. } => crate::net::DigitalNet::sobol(&table, &[0], m, m)?,
        };
        if net.base() != field.base() || net.n_cols() < m {
            return Err(self.at(
                span,
                format!(
                    "matrix file {name} is base {} with {} columns; the spec needs base {} and at least m = {m}",
                    net.base(),
                    net.n_cols(),
                    field.base()
                ),
            ));
        }
        net.matrix(0).with_cols(m)?.with_rows(m)
    }

    /// A `[merit]` table (at `span`).
    fn merit(&self, t: &RawMeritTable, span: Span) -> Result<MeritParts> {
        let line = line_col(self.text, span.start).0;
        let dims = match &t.dims {
            None => None,
            Some(RawSelection::Keyword(k)) if k == "all" => None,
            Some(RawSelection::Keyword(k)) => {
                return Err(self.at(
                    span,
                    format!("[merit] dims = \"{k}\": expected a list of dimensions or \"all\""),
                ));
            }
            Some(RawSelection::List(v)) => Some(self.resolve_all(v, &span)?),
        };
        let aggregate = match t.aggregate.as_deref() {
            None => None,
            Some("max-then-sum") => Some(Aggregate::MaxThenSum),
            Some("sum-then-max") => Some(Aggregate::SumThenMax),
            Some(other) => {
                return Err(self.at(
                    span,
                    format!(
                        "[merit] aggregate = \"{other}\": expected \"max-then-sum\" or \"sum-then-max\""
                    ),
                ));
            }
        };
        let baseline = match t.baseline.as_deref() {
            None => None,
            Some("sobol") => Some(Baseline::Sobol),
            Some("none") => Some(Baseline::None),
            Some(other) => {
                return Err(self.at(
                    span,
                    format!("[merit] baseline = \"{other}\": expected \"sobol\" or \"none\""),
                ));
            }
        };
        let small = |v: Option<u64>, what: &str| -> Result<Option<usize>> {
            match v {
                Some(x) if x > 1 << 20 => Err(self.at(
                    span.clone(),
                    format!("[merit] {what} = {x} is out of range"),
                )),
                other => Ok(other.map(|x| x as usize)),
            }
        };
        let groups = match &t.groups {
            None | Some(RawGroups::Switch(true)) => super::GroupAsk::Default,
            Some(RawGroups::Switch(false)) => super::GroupAsk::Off,
            Some(RawGroups::Lists(v)) => super::GroupAsk::These(
                v.iter()
                    .map(|g| self.resolve_all(g, &span))
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        let orders = match &t.orders {
            None => None,
            Some(v) => Some(
                v.iter()
                    .map(|&q| small(Some(q), "orders").map(|x| x.unwrap_or(0)))
                    .collect::<Result<Vec<_>>>()?,
            ),
        };
        Ok(MeritParts {
            orders,
            weights: t.weights.clone(),
            dims,
            from: small(t.from, "from")?,
            to: small(t.to, "to")?,
            aggregate,
            power: t.power,
            neighbours: small(t.neighbours, "neighbours")?,
            all_pairs_at: small(t.all_pairs_at, "all_pairs_at")?,
            baseline,
            groups,
            group_weight: t.group_weight,
            repair: t.repair,
            line: Some(line),
        })
    }
}
