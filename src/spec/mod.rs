//! Constraint specs: what a user asks of a set of generator matrices.
//!
//! Two stages (DESIGN.md §6): a raw serde layer that reads the TOML as
//! typed, with `deny_unknown_fields` and line numbers ([`toml_spec`]), or a
//! MatBuilder profile ([`matbuilder`]); then a validated [`Spec`] whose
//! [`Condition`]s expand into rank conditions, one per prefix size and shape.

pub mod matbuilder;
pub mod toml_spec;

use crate::error::{Error, Location, Result};
use crate::field::Field;
use crate::net::GenMatrix;

/// Which elementary-interval shapes a condition requires.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ShapeFilter {
    /// Every shape (the (t, k, s)-net property).
    All,
    /// Near-cubic shapes only: every part is `floor(K/q)` or one more
    /// (MatBuilder's `stratified`).
    Stratified,
    /// Shapes whose nonzero parts differ by at most this much
    /// (MatBuilder's `net uU`).
    MaxUnbalance(usize),
}

/// The generator-matrix structure the solver searches.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Structure {
    /// Upper triangular with unit diagonal (Sobol'-like), the default:
    /// every prefix's matrices are nonsingular.
    UpperTriangular,
    /// Every entry free.
    Full,
}

/// One requirement on a projection: at every prefix size `k` in
/// `from..=to`, every allowed shape of `k - t` rows is independent.
#[derive(Clone, Debug, PartialEq)]
pub struct Condition {
    /// A readable name, e.g. `net 0 1` (MatBuilder style) or the spec's `name`.
    pub name: String,
    /// Dimensions (0-based, distinct, sorted).
    pub dims: Vec<usize>,
    /// Quality parameter t.
    pub t: usize,
    /// First prefix size (columns) where it holds.
    pub from: usize,
    /// Last prefix size where it holds.
    pub to: usize,
    /// Which shapes.
    pub shapes: ShapeFilter,
    /// `Some(w)` for a soft condition: maximised with weight `w`.
    pub weight: Option<f64>,
    /// Where it was written.
    pub line: Option<usize>,
}

impl Condition {
    /// True for a hard (required) condition.
    pub fn is_hard(&self) -> bool {
        self.weight.is_none()
    }

    /// True when `shape` (parts per dimension, summing to `k - t`) is one
    /// this condition requires.
    pub fn allows(&self, shape: &[usize]) -> bool {
        match self.shapes {
            ShapeFilter::All => true,
            ShapeFilter::Stratified => {
                let total: usize = shape.iter().sum();
                let lo = total / shape.len();
                shape.iter().all(|&d| d == lo || d == lo + 1)
            }
            ShapeFilter::MaxUnbalance(u) => {
                let nz = shape.iter().filter(|&&d| d > 0);
                match (nz.clone().min(), nz.max()) {
                    (Some(lo), Some(hi)) => hi - lo <= u,
                    _ => true,
                }
            }
        }
    }

    /// Every required shape at prefix size `k` (empty outside `from..=to`
    /// or when `t >= k`).
    pub fn shapes_at(&self, k: usize) -> Vec<Vec<usize>> {
        if k < self.from || k > self.to || self.t >= k {
            return Vec::new();
        }
        let total = k - self.t;
        let mut out = Vec::new();
        crate::verify::brute::for_each_composition(total, self.dims.len(), &mut |d| {
            if self.allows(d) {
                out.push(d.to_vec());
            }
            true
        });
        out
    }
}

/// A validated spec.
#[derive(Clone, Debug)]
pub struct Spec {
    /// GF(b).
    pub field: Field,
    /// Columns m.
    pub m: usize,
    /// Rows r (at least m).
    pub n_rows: usize,
    /// Dimension names (or their indices as text).
    pub dim_names: Vec<String>,
    /// The search seed.
    pub seed: u64,
    /// Conditions, in the order written.
    pub conditions: Vec<Condition>,
    /// Dimensions given, not searched: (dimension, m x m matrix).
    pub fixed: Vec<(usize, GenMatrix)>,
    /// The structure to search.
    pub structure: Structure,
    /// The spec's source name.
    pub source: String,
    /// A hash of the spec's text (FNV-1a, 64 bits, hex).
    pub hash: String,
}

impl Spec {
    /// The number of dimensions s.
    pub fn n_dims(&self) -> usize {
        self.dim_names.len()
    }

    /// Check the conditions against each other and the sizes; called by
    /// both readers.
    fn validate(&self) -> Result<()> {
        for c in &self.conditions {
            let at = |msg: String| match c.line {
                Some(l) => Error::at_line(&self.source, l, msg),
                None => Error::input_at(Location::source(&self.source), msg),
            };
            if c.dims.is_empty() {
                return Err(at(format!("`{}` names no dimension", c.name)));
            }
            if let Some(&d) = c.dims.iter().find(|&&d| d >= self.n_dims()) {
                return Err(at(format!(
                    "`{}`: dimension {d} does not exist (the spec has {} dimensions, 0 to {})",
                    c.name,
                    self.n_dims(),
                    self.n_dims() - 1
                )));
            }
            if c.from == 0 || c.from > c.to || c.to > self.m {
                return Err(at(format!(
                    "`{}`: from = {} and to = {} must satisfy 1 <= from <= to <= m = {}",
                    c.name, c.from, c.to, self.m
                )));
            }
            if c.t >= c.to {
                return Err(at(format!(
                    "`{}`: t = {} is not below every prefix size (to = {}): the condition says nothing",
                    c.name, c.t, c.to
                )));
            }
            if let Some(w) = c.weight
                && !(w.is_finite() && w > 0.0)
            {
                return Err(at(format!(
                    "`{}`: weight {w} must be a positive number",
                    c.name
                )));
            }
        }
        Ok(())
    }
}

/// FNV-1a of a text, as 16 hex digits.
pub fn text_hash(text: &str) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in text.as_bytes() {
        h ^= *b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    format!("{h:016x}")
}

/// True when the text is a MatBuilder profile rather than TOML: a line
/// (comments aside) whose first word is a MatBuilder keyword and that holds
/// no `=` (TOML's `from = 3` is not one).
pub fn looks_like_matbuilder(text: &str) -> bool {
    text.lines().any(|l| {
        let l = l.split('#').next().unwrap_or("");
        let w = l.split_whitespace().next().unwrap_or("");
        !l.contains('=')
            && matches!(
                w,
                "net" | "stratified" | "propA" | "propAprime" | "propA'" | "from" | "to" | "weak"
            )
    })
}

/// Read a spec, TOML or MatBuilder profile (detected by content).
pub fn parse_spec(text: &str, source: &str) -> Result<Spec> {
    let spec = if looks_like_matbuilder(text) {
        matbuilder::parse(text, source)?
    } else {
        toml_spec::parse(text, source)?
    };
    spec.validate()?;
    Ok(spec)
}

/// 1-based line and column of a byte offset.
pub(crate) fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let col = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, col)
}
