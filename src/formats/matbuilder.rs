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

pub(super) fn read(text: &str, source: &str, base: Option<u32>) -> Result<DigitalNet> {
    let mut header_base: Option<(u64, usize)> = None;
    let mut header_s: Option<(u64, usize)> = None;
    let mut header_m: Option<(u64, usize)> = None;
    let mut blocks: Vec<Vec<(usize, Vec<u64>)>> = vec![Vec::new()];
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
                header_base = value(v, "a base")?;
            } else if let Some(v) = c.strip_prefix("s=") {
                header_s = value(v, "a dimension count")?;
            } else if let Some(v) = c.strip_prefix("m=") {
                header_m = value(v, "a column count")?;
            }
            continue;
        }
        if line.is_empty() {
            if !blocks.last().is_some_and(|b| b.is_empty()) {
                blocks.push(Vec::new());
            }
            continue;
        }
        let digits = line
            .split_whitespace()
            .map(|t| parse_int(t, "a digit", source, line_no))
            .collect::<Result<Vec<_>>>()?;
        blocks
            .last_mut()
            .expect("one block")
            .push((line_no, digits));
    }
    if blocks.last().is_some_and(|b| b.is_empty()) {
        blocks.pop();
    }
    if blocks.is_empty() {
        return Err(Error::input_at(
            Location::source(source),
            "no matrix found: expected lines of digits",
        ));
    }
    let max_digit = blocks
        .iter()
        .flatten()
        .flat_map(|(_, d)| d.iter().copied())
        .max()
        .unwrap_or(0);
    let base = match (base, header_base) {
        (Some(b), Some((h, line))) if b as u64 != h => {
            return Err(Error::at_line(
                source,
                line,
                format!("the header gives base {h}, but base {b} was given"),
            ));
        }
        (Some(b), _) => b as u64,
        (None, Some((h, _))) => h,
        (None, None) => (max_digit + 1..=Field::MAX_BASE as u64)
            .find(|&p| is_prime(p))
            .ok_or_else(|| {
                let msg = format!(
                    "digit {max_digit} is too large for any base genmat supports (primes up to {})",
                    Field::MAX_BASE
                );
                // At the first line that holds it.
                match blocks
                    .iter()
                    .flatten()
                    .find(|(_, d)| d.contains(&max_digit))
                {
                    Some(&(line, _)) => Error::at_line(source, line, msg),
                    None => Error::input_at(Location::source(source), msg),
                }
            })?,
    };
    if let Some((s, line)) = header_s
        && s != blocks.len() as u64
    {
        return Err(Error::at_line(
            source,
            line,
            format!(
                "the header says s={s}, but {} {} follow{}",
                blocks.len(),
                if blocks.len() == 1 {
                    "matrix"
                } else {
                    "matrices"
                },
                if blocks.len() == 1 { "s" } else { "" }
            ),
        ));
    }
    if let Some((m, line)) = header_m
        && m != blocks[0][0].1.len() as u64
    {
        return Err(Error::at_line(
            source,
            line,
            format!(
                "the header says m={m}, but the rows have {} digits",
                blocks[0][0].1.len()
            ),
        ));
    }
    let field = Field::new(base).map_err(|e| e.in_source(source))?;
    let (n_rows, n_cols) = (blocks[0].len(), blocks[0][0].1.len());
    let mut matrices = Vec::with_capacity(blocks.len());
    for (j, block) in blocks.iter().enumerate() {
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
        matrices
            .push(GenMatrix::from_rows(field, &rows).map_err(|e| relocate(e, source, block[0].0))?);
    }
    DigitalNet::new(matrices).map_err(|e| e.in_source(source))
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
