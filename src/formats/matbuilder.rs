//! MatBuilder's text output: for each dimension, one line per row with `m`
//! digits separated by spaces, and a blank line between matrices. It holds
//! no base: genmat writes `# ` header lines as MatBuilder's `--header`
//! option does (`# p=3`, `# s=…`, `# m=…`), reads them back, and otherwise
//! takes the base from the caller or infers the smallest prime above the
//! largest digit.

use std::io::{self, Write};

use super::{JsonMetadata, parse_int, relocate};
use crate::error::{Error, Location, Result};
use crate::field::{Digit, Field, is_prime};
use crate::net::{DigitalNet, GenMatrix};

/// A MatBuilder text as lines: the `# p=`, `# s=` and `# m=` header values
/// with their lines, and the matrices as runs of digit rows between blank
/// lines (each row with its line).
struct Scanned {
    base: Option<(u64, usize)>,
    s: Option<(u64, usize)>,
    m: Option<(u64, usize)>,
    blocks: Vec<Vec<(usize, Vec<u64>)>>,
}

fn scan(text: &str, source: &str) -> Result<Scanned> {
    let mut out = Scanned {
        base: None,
        s: None,
        m: None,
        blocks: vec![Vec::new()],
    };
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if let Some(comment) = line.strip_prefix('#') {
            // `# p=3` or `# b=3` from a --header profile.
            // `# s=…` and `# m=…` (which genmat writes) are checked against
            // the matrices that follow.
            let c = comment.trim();
            let value = |v: &str, what: &str| -> Result<Option<(u64, usize)>> {
                Ok(Some((parse_int(v.trim(), what, source, line_no)?, line_no)))
            };
            if let Some(v) = c.strip_prefix("p=").or_else(|| c.strip_prefix("b=")) {
                out.base = value(v, "a base")?;
            } else if let Some(v) = c.strip_prefix("s=") {
                out.s = value(v, "a dimension count")?;
            } else if let Some(v) = c.strip_prefix("m=") {
                out.m = value(v, "a column count")?;
            }
            continue;
        }
        if line.is_empty() {
            if !out.blocks.last().is_some_and(|b| b.is_empty()) {
                out.blocks.push(Vec::new());
            }
            continue;
        }
        let digits = line
            .split_whitespace()
            .map(|t| parse_int(t, "a digit", source, line_no))
            .collect::<Result<Vec<_>>>()?;
        out.blocks
            .last_mut()
            .expect("one block")
            .push((line_no, digits));
    }
    if out.blocks.last().is_some_and(|b| b.is_empty()) {
        out.blocks.pop();
    }
    if out.blocks.is_empty() {
        return Err(Error::input_at(
            Location::source(source),
            "no matrix found: expected lines of digits",
        ));
    }
    Ok(out)
}

impl Scanned {
    /// The base: the caller's, which the header must agree with, else the
    /// header's, else the smallest prime above the largest digit.
    fn base(&self, given: Option<u32>, source: &str) -> Result<u64> {
        let max_digit = self
            .blocks
            .iter()
            .flatten()
            .flat_map(|(_, d)| d.iter().copied())
            .max()
            .unwrap_or(0);
        match (given, self.base) {
            (Some(b), Some((h, line))) if b as u64 != h => Err(Error::at_line(
                source,
                line,
                format!("the header gives base {h}, but base {b} was given"),
            )),
            (Some(b), _) => Ok(b as u64),
            (None, Some((h, _))) => Ok(h),
            (None, None) => (max_digit + 1..=Field::MAX_BASE as u64)
                .find(|&p| is_prime(p))
                .ok_or_else(|| {
                    let msg = format!(
                        "digit {max_digit} is too large for any base genmat supports (primes up to {})",
                        Field::MAX_BASE
                    );
                    // At the first line that holds it.
                    match self
                        .blocks
                        .iter()
                        .flatten()
                        .find(|(_, d)| d.contains(&max_digit))
                    {
                        Some(&(line, _)) => Error::at_line(source, line, msg),
                        None => Error::input_at(Location::source(source), msg),
                    }
                }),
        }
    }

    /// The header's `s=` and `m=`, where given, against the matrices.
    fn check_header(&self, source: &str) -> Result<()> {
        let count = self.blocks.len();
        if let Some((s, line)) = self.s
            && s != count as u64
        {
            let (noun, verb) = if count == 1 {
                ("matrix", "follows")
            } else {
                ("matrices", "follow")
            };
            return Err(Error::at_line(
                source,
                line,
                format!("the header says s={s}, but {count} {noun} {verb}"),
            ));
        }
        let cols = self.blocks[0][0].1.len();
        if let Some((m, line)) = self.m
            && m != cols as u64
        {
            return Err(Error::at_line(
                source,
                line,
                format!("the header says m={m}, but the rows have {cols} digits"),
            ));
        }
        Ok(())
    }

    /// The matrices over `field`, each as many rows of as many digits as
    /// the first, every digit below the base.
    fn matrices(&self, field: Field, source: &str) -> Result<Vec<GenMatrix>> {
        let base = u64::from(field.base());
        let (n_rows, n_cols) = (self.blocks[0].len(), self.blocks[0][0].1.len());
        let mut matrices = Vec::with_capacity(self.blocks.len());
        for (j, block) in self.blocks.iter().enumerate() {
            if block.len() != n_rows {
                return Err(Error::at_line(
                    source,
                    block[0].0,
                    format!("matrix {j} has {} rows, matrix 0 has {n_rows}", block.len()),
                ));
            }
            let mut rows: Vec<Vec<Digit>> = Vec::with_capacity(n_rows);
            for (line_no, digits) in block {
                if digits.len() != n_cols {
                    return Err(Error::at_line(
                        source,
                        *line_no,
                        format!(
                            "expected {n_cols} digits (as on the first row), found {}",
                            digits.len()
                        ),
                    ));
                }
                if let Some(&d) = digits.iter().find(|&&d| d >= base) {
                    return Err(Error::at_line(
                        source,
                        *line_no,
                        format!("digit {d} is not below the base {base}"),
                    ));
                }
                rows.push(digits.iter().map(|&d| d as Digit).collect());
            }
            matrices.push(
                GenMatrix::from_rows(field, &rows).map_err(|e| relocate(e, source, block[0].0))?,
            );
        }
        Ok(matrices)
    }
}

pub(super) fn read(text: &str, source: &str, base: Option<u32>) -> Result<DigitalNet> {
    let scanned = scan(text, source)?;
    let base = scanned.base(base, source)?;
    scanned.check_header(source)?;
    let field = Field::new(base).map_err(|e| e.in_source(source))?;
    DigitalNet::new(scanned.matrices(field, source)?).map_err(|e| e.in_source(source))
}

pub(super) fn write<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    out: &mut W,
) -> io::Result<()> {
    writeln!(out, "# written by genmat {}", env!("CARGO_PKG_VERSION"))?;
    for line in meta.comment_lines() {
        writeln!(out, "# {line}")?;
    }
    writeln!(out, "# p={}", net.base())?;
    writeln!(out, "# s={}", net.n_dims())?;
    writeln!(out, "# m={}", net.n_cols())?;
    for (j, c) in net.matrices().iter().enumerate() {
        if j > 0 {
            writeln!(out)?;
        }
        for k in 0..c.n_rows() {
            let row: Vec<String> = c.row_digits(k).iter().map(|d| d.to_string()).collect();
            writeln!(out, "{}", row.join(" "))?;
        }
    }
    Ok(())
}
