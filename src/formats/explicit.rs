//! LatNet Builder's explicit-matrix argument: one line, the matrices
//! separated by `-`, each a comma-separated list of its column integers
//! with 31 rows (row 0 the most significant of 31 bits), e.g.
//! `1073741824,536870912-1073741824,1610612736`. Base 2.

use std::io::{self, Write};

use crate::error::{Error, Location, Result};
use crate::field::Field;
use crate::net::{DigitalNet, GenMatrix};

/// The row count LatNet Builder's explicit matrices have.
pub const ROWS: usize = 31;

/// True for a single line of digits, commas and dashes with a comma or dash.
pub(super) fn looks_like(text: &str) -> bool {
    let t = text.trim();
    !t.is_empty()
        && !t.contains('\n')
        && t.chars()
            .all(|c| c.is_ascii_digit() || c == ',' || c == '-')
        && (t.contains(',') || t.contains('-'))
}

pub(super) fn read(text: &str, source: &str) -> Result<DigitalNet> {
    let line = text
        .lines()
        .position(|l| !l.trim().is_empty())
        .map_or(1, |i| i + 1);
    let at = |msg: String| Error::input_at(Location::line(source, line), msg);
    let mut matrices = Vec::new();
    for (j, part) in text.trim().split('-').enumerate() {
        let cols = part
            .split(',')
            .map(|t| {
                t.trim().parse::<u64>().map_err(|_| {
                    at(format!(
                        "matrix {j}: expected a column integer, found `{}`",
                        t.trim()
                    ))
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let c = GenMatrix::from_column_values(Field::BINARY, ROWS, &cols).map_err(|e| match e {
            Error::Input(ie) => at(format!("matrix {j}: {}", ie.message)),
            o => o,
        })?;
        matrices.push(c);
    }
    DigitalNet::new(matrices).map_err(|e| match e {
        Error::Input(ie) => at(ie.message),
        o => o,
    })
}

pub(super) fn write<W: Write + ?Sized>(net: &DigitalNet, out: &mut W) -> Result<()> {
    if !net.field().is_binary() {
        return Err(Error::invalid(
            "LatNet Builder's explicit matrices are base 2",
        ));
    }
    if net.n_rows() > ROWS {
        let deep = net
            .matrices()
            .iter()
            .any(|c| (0..c.n_cols()).any(|k| c.column_value(k) % (1 << (c.n_rows() - ROWS)) != 0));
        if deep {
            return Err(Error::invalid(format!(
                "LatNet Builder's explicit matrices have {ROWS} rows; these have nonzero digits in rows {ROWS}..{}",
                net.n_rows()
            )));
        }
    }
    let net31 = net.with_rows(ROWS)?;
    let parts: Vec<String> = net31
        .matrices()
        .iter()
        .map(|c| {
            (0..c.n_cols())
                .map(|k| c.column_value(k).to_string())
                .collect::<Vec<_>>()
                .join(",")
        })
        .collect();
    writeln!(out, "{}", parts.join("-")).map_err(|e: io::Error| Error::io("writing latnet", e))
}
