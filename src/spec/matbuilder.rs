//! MatBuilder constraint profiles, read as they are.
//!
//! Header lines `p=B` (or `b=B`), `s=S`, `m=M` (spaces allowed around `=`),
//! `#` comments, then one condition per line: any of `from K`, `to K`,
//! `weak W` in any order, then the type — `net`, `net uU`, `stratified`,
//! `propA` (stratified at k = |P|), `propAprime` or `propA'` (at k = 2|P|) —
//! then the dimensions. Every condition holds at every prefix size from
//! `from` (default 1) to `to` (default m). Anything else is an error with
//! its line.

use super::{Condition, MeritParts, ShapeFilter, SpecParts, Structure, text_hash};
use crate::error::{Error, Location, Result};
use crate::field::Field;

fn number(tok: Option<&str>, what: &str, source: &str, line: usize) -> Result<u64> {
    let tok = tok.ok_or_else(|| {
        Error::at_line(
            source,
            line,
            format!("expected {what} after it, found the end of the line"),
        )
    })?;
    tok.parse::<u64>().map_err(|_| {
        Error::at_line(
            source,
            line,
            format!("expected {what} (a non-negative integer), found `{tok}`"),
        )
    })
}

/// A condition line as read, before the header's m is known.
struct Pending {
    line: usize,
    /// The line's words, as reports name it.
    name: String,
    from: Option<u64>,
    to: Option<u64>,
    weight: Option<f64>,
    shapes: ShapeFilter,
    /// `propA` (1) or `propAprime` (2): stratified at k = this times |P|.
    prop: Option<u64>,
    dims: Vec<usize>,
}

/// The header's `p=`/`b=`, `s=` and `m=` values, each with its line.
#[derive(Default)]
struct Header {
    base: Option<(u64, usize)>,
    s: Option<(u64, usize)>,
    m: Option<(u64, usize)>,
}

impl Header {
    /// The header line `key = value` at `line`.
    fn read(&mut self, key: &str, value: &str, source: &str, line: usize) -> Result<()> {
        let key = key.trim();
        let v = number(
            Some(value.trim()),
            &format!("a value for `{key}`"),
            source,
            line,
        )?;
        let slot = match key {
            "p" | "b" => &mut self.base,
            "s" => &mut self.s,
            "m" => &mut self.m,
            other => {
                return Err(Error::at_line(
                    source,
                    line,
                    format!("unknown header key `{other}`: expected p=, b=, s= or m="),
                ));
            }
        };
        *slot = Some((v, line));
        Ok(())
    }

    /// The field, the dimension count and m, each checked (an error names
    /// its line, or the file when the line is missing).
    fn finish(self, source: &str) -> Result<(Field, usize, usize)> {
        let here = |msg: &str| Error::input_at(Location::source(source), msg.to_string());
        let at_line = |line: usize| {
            move |e: Error| match e {
                Error::Input(ie) => Error::at_line(source, line, ie.message),
                other => other,
            }
        };
        let (base, base_line) = self
            .base
            .ok_or_else(|| here("no `p=` (or `b=`) line giving the base"))?;
        let field = Field::new(base).map_err(at_line(base_line))?;
        let (s, s_line) = self
            .s
            .ok_or_else(|| here("no `s=` line giving the number of dimensions"))?;
        if s == 0 || s > crate::limits::MAX_SPEC_DIMS as u64 {
            return Err(Error::at_line(
                source,
                s_line,
                format!(
                    "s={s}: expected 1 to {} dimensions",
                    crate::limits::MAX_SPEC_DIMS
                ),
            ));
        }
        let (m, m_line) = self
            .m
            .ok_or_else(|| here("no `m=` line giving the number of columns"))?;
        crate::net::check_size(field, m as usize, m as usize).map_err(at_line(m_line))?;
        Ok((field, s as usize, m as usize))
    }
}

/// The condition line `content` at `line`: its keywords, its type, its
/// dimensions.
fn condition_line(content: &str, source: &str, line: usize) -> Result<Pending> {
    let mut toks = content.split_whitespace().peekable();
    let (mut from, mut to, mut weight) = (None, None, None);
    let (shapes, prop) = loop {
        let Some(tok) = toks.next() else {
            return Err(Error::at_line(
                source,
                line,
                "expected a condition type (net, stratified, propA, propAprime) before the end of the line",
            ));
        };
        match tok {
            "from" => from = Some(number(toks.next(), "a prefix size", source, line)?),
            "to" => to = Some(number(toks.next(), "a prefix size", source, line)?),
            "weak" => {
                let w = toks.next().unwrap_or("");
                let w: f64 = w.parse().map_err(|_| {
                    Error::at_line(
                        source,
                        line,
                        format!("expected a weight after `weak`, found `{w}`"),
                    )
                })?;
                weight = Some(w);
            }
            "net" => {
                let unbalance = match toks.next_if(|t| t.starts_with('u')) {
                    Some(t) => Some(t[1..].parse::<usize>().map_err(|_| {
                        Error::at_line(
                            source,
                            line,
                            format!("expected `uU` with U a whole number, found `{t}`"),
                        )
                    })?),
                    None => None,
                };
                break (
                    unbalance.map_or(ShapeFilter::All, ShapeFilter::MaxUnbalance),
                    None,
                );
            }
            "stratified" => break (ShapeFilter::Stratified, None),
            "propA" => break (ShapeFilter::Stratified, Some(1)),
            "propAprime" | "propA'" => break (ShapeFilter::Stratified, Some(2)),
            other => {
                return Err(Error::at_line(
                    source,
                    line,
                    format!(
                        "unknown keyword `{other}`: expected from, to, weak, net, stratified, propA or propAprime"
                    ),
                ));
            }
        }
    };
    let dims = toks
        .map(|t| number(Some(t), "a dimension index", source, line).map(|d| d as usize))
        .collect::<Result<Vec<_>>>()?;
    Ok(Pending {
        line,
        name: content.split_whitespace().collect::<Vec<_>>().join(" "),
        from,
        to,
        weight,
        shapes,
        prop,
        dims,
    })
}

impl Pending {
    /// The condition, at prefix sizes `from..=to` (by default 1..=m).
    fn into_condition(self, m: usize, source: &str) -> Result<Condition> {
        let mut dims = self.dims;
        dims.sort_unstable();
        if dims.windows(2).any(|w| w[0] == w[1]) {
            return Err(Error::at_line(
                source,
                self.line,
                "a dimension is named twice",
            ));
        }
        let (from, to) = match self.prop {
            Some(mult) => {
                let k = mult * dims.len() as u64;
                (k, k)
            }
            None => (self.from.unwrap_or(1), self.to.unwrap_or(m as u64)),
        };
        Ok(Condition {
            name: self.name,
            dims,
            t: 0,
            from: from as usize,
            to: to as usize,
            shapes: self.shapes,
            weight: self.weight,
            line: Some(self.line),
        })
    }
}

/// Parse a profile into the parts [`super::Spec::new`] validates. A
/// profile has the default merit (docs/design.md §9).
pub fn parse(text: &str, source: &str) -> Result<SpecParts> {
    let mut header = Header::default();
    let mut pending: Vec<Pending> = Vec::new();
    for (i, raw) in text.lines().enumerate() {
        let line = i + 1;
        let content = raw.split('#').next().unwrap_or("").trim();
        if content.is_empty() {
            continue;
        }
        match content.split_once('=') {
            Some((key, value)) if !content.starts_with("net") => {
                header.read(key, value, source, line)?;
            }
            _ => pending.push(condition_line(content, source, line)?),
        }
    }
    let (field, s, m) = header.finish(source)?;
    let conditions = pending
        .into_iter()
        .map(|p| p.into_condition(m, source))
        .collect::<Result<Vec<_>>>()?;
    Ok(SpecParts {
        field,
        m,
        n_rows: m,
        dim_names: (0..s).map(|d| d.to_string()).collect(),
        seed: 1,
        conditions,
        fixed: Vec::new(),
        structure: Structure::UpperTriangular,
        construction: Default::default(),
        merit: Some(MeritParts::default()),
        source: source.to_string(),
        hash: text_hash(text),
    })
}
