//! LDData `dnet` and LatNet Builder `net` files: a header of single numbers
//! (`b s n r` for dnet, `s k r` for LatNet Builder, base 2), then one line
//! per dimension with the `m` column integers, row 0 the most significant
//! of `r` digits.

use std::io::{self, Write};

use super::{JsonMetadata, parse_int, relocate, strip_comment};
use crate::error::{Error, Result};
use crate::field::Field;
use crate::net::{DigitalNet, GenMatrix};

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Flavor {
    Dnet,
    LatNet,
}

/// Comment lines, then three lines with one number each.
pub(super) fn looks_like_latnet(text: &str) -> bool {
    let data: Vec<&str> = text
        .lines()
        .map(strip_comment)
        .filter(|l| !l.is_empty())
        .take(4)
        .collect();
    text.trim_start().starts_with('#')
        && data.len() == 4
        && data[..3]
            .iter()
            .all(|l| l.split_whitespace().count() == 1 && l.parse::<u64>().is_ok())
        && data[3].split_whitespace().count() > 1
}

/// The header's values with their lines, in the flavor's order: for dnet
/// b, s, n (or m), r; for LatNet's explicit files s, k, r.
fn read_header<'a>(
    lines: &mut impl Iterator<Item = (usize, &'a str)>,
    source: &str,
    flavor: Flavor,
) -> Result<Vec<(u128, usize)>> {
    let names: &[&str] = match flavor {
        Flavor::Dnet => &[
            "the base b",
            "the dimension count s",
            "the point count n = b^m (or m)",
            "the row count r",
        ],
        Flavor::LatNet => &[
            "the dimension count s",
            "the column count k",
            "the row count r",
        ],
    };
    let mut header = Vec::new();
    let mut last_line = 1;
    for what in names {
        let (line_no, l) = lines.next().ok_or_else(|| {
            Error::at_line(source, last_line, format!("the file ends before {what}"))
        })?;
        last_line = line_no;
        let toks: Vec<&str> = l.split_whitespace().collect();
        if toks.len() != 1 {
            return Err(Error::at_line(
                source,
                line_no,
                format!(
                    "expected {what} alone on the line, found {} values",
                    toks.len()
                ),
            ));
        }
        // The point count b^m reaches 2^64 at m = 64: read it wide.
        let v: u128 = toks[0].parse().map_err(|_| {
            Error::at_line(
                source,
                line_no,
                format!(
                    "expected {what} (a non-negative integer), found `{}`",
                    toks[0]
                ),
            )
        })?;
        header.push((v, line_no));
    }
    Ok(header)
}

/// The column count of a matrix line of `len` integers: the first line
/// sets it (the header's `n_or_m` must be m or b^m), later ones must
/// match it.
fn check_columns(
    n_cols: &mut Option<usize>,
    len: usize,
    field: Field,
    n_or_m: (u128, usize),
    source: &str,
    line_no: usize,
) -> Result<()> {
    match *n_cols {
        None => {
            let m = len;
            let ok = n_or_m.0 == m as u128 || field.pow_count(m).is_some_and(|p| p == n_or_m.0);
            if !ok {
                return Err(Error::at_line(
                    source,
                    n_or_m.1,
                    format!(
                        "the header gives {} but the matrix lines have m = {m} columns (expected m or b^m)",
                        n_or_m.0
                    ),
                ));
            }
            *n_cols = Some(m);
        }
        Some(m) if m != len => {
            return Err(Error::at_line(
                source,
                line_no,
                format!("expected {m} column integers (as on the first matrix line), found {len}"),
            ));
        }
        Some(_) => {}
    }
    Ok(())
}

pub(super) fn read(text: &str, source: &str, flavor: Flavor) -> Result<DigitalNet> {
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, strip_comment(l)))
        .filter(|(_, l)| !l.is_empty());
    let header = read_header(&mut lines, source, flavor)?;
    let (base, s, n_or_m, r) = match flavor {
        Flavor::Dnet => (header[0], header[1], header[2], header[3]),
        Flavor::LatNet => ((2, 1), header[0], header[1], header[2]),
    };
    let narrow = |v: (u128, usize), what: &str| -> Result<u64> {
        u64::try_from(v.0)
            .map_err(|_| Error::at_line(source, v.1, format!("{what} {} is out of range", v.0)))
    };
    let field = Field::new(narrow(base, "the base")?).map_err(|e| relocate(e, source, base.1))?;
    let n_rows = narrow(r, "the row count")?.min(usize::MAX as u64) as usize;
    let mut matrices = Vec::new();
    let mut n_cols: Option<usize> = None;
    for (line_no, l) in lines {
        if matrices.len() as u128 == s.0 {
            return Err(Error::at_line(
                source,
                line_no,
                format!(
                    "the header declares s = {} dimensions, but there are more lines",
                    s.0
                ),
            ));
        }
        let values = l
            .split_whitespace()
            .map(|t| parse_int(t, "a column integer", source, line_no))
            .collect::<Result<Vec<_>>>()?;
        check_columns(&mut n_cols, values.len(), field, n_or_m, source, line_no)?;
        let c = GenMatrix::from_column_values(field, n_rows, &values)
            .map_err(|e| relocate(e, source, line_no))?;
        matrices.push(c);
    }
    if (matrices.len() as u128) < s.0 {
        return Err(Error::at_line(
            source,
            s.1,
            format!(
                "the header declares s = {} dimensions, but only {} matrix lines follow",
                s.0,
                matrices.len()
            ),
        ));
    }
    DigitalNet::new(matrices).map_err(|e| e.in_source(source))
}

pub(super) fn write<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    out: &mut W,
) -> io::Result<()> {
    writeln!(out, "# dnet")?;
    writeln!(out, "# written by genmat {}", env!("CARGO_PKG_VERSION"))?;
    for line in meta.comment_lines() {
        writeln!(out, "# {line}")?;
    }
    writeln!(out, "{}  # b, the base", net.base())?;
    writeln!(out, "{}  # s, the number of dimensions", net.n_dims())?;
    if net.n_points() <= u64::MAX as u128 {
        writeln!(
            out,
            "{}  # n = b^m points, m = {}",
            net.n_points(),
            net.n_cols()
        )?;
    } else {
        // 2^64 does not fit the 64-bit integers readers use: write m.
        writeln!(
            out,
            "{}  # m (n = b^m = {} points)",
            net.n_cols(),
            net.n_points()
        )?;
    }
    writeln!(out, "{}  # r, digits per coordinate", net.n_rows())?;
    writeln!(
        out,
        "# the columns of C_1 .. C_s, one matrix per line, row 0 most significant"
    )?;
    for c in net.matrices() {
        let cols: Vec<String> = (0..c.n_cols())
            .map(|k| c.column_value(k).to_string())
            .collect();
        writeln!(out, "{}", cols.join(" "))?;
    }
    Ok(())
}
