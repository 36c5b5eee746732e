//! HIntLib's LibSeq `.cmx` text (Pirsic's Niederreiter–Xing tables): a
//! header of `KEY value` lines (`C_MATRIX_RING_CARD` is the base,
//! `MAX_DIMENSION` the dimension count), then per `DIMENSION j` one line per
//! ROW of C_j (row 0 first) with the digits of columns 0..m-1 and
//! `END_LINE`, closed by `END_DIMENSION`; `END_C_MATRIX` at the end.

use super::{parse_int, relocate};
use crate::error::{Error, Location, Result};
use crate::field::{Digit, Field};
use crate::net::{DigitalNet, GenMatrix};

pub(super) fn read(text: &str, source: &str) -> Result<DigitalNet> {
    let mut base: Option<(u64, usize)> = None;
    let mut declared_dims: Option<(u64, usize)> = None;
    let mut blocks: Vec<(usize, Vec<Vec<Digit>>)> = Vec::new();
    let mut in_dim = false;
    let mut n_cols: Option<usize> = None;
    for (i, raw) in text.lines().enumerate() {
        let line_no = i + 1;
        let line = raw.trim();
        if line.is_empty() {
            continue;
        }
        let mut toks = line.split_whitespace();
        let key = toks.next().expect("nonempty line");
        match key {
            "C_MATRIX" | "END_C_MATRIX" | "C_MATRIX_NAME" | "C_MATRIX_RING_NAME"
            | "DIGIT_ACCURACY" => {}
            "C_MATRIX_RING_CARD" => {
                let v = toks.next().unwrap_or("");
                base = Some((
                    parse_int(v, "the ring cardinality (base)", source, line_no)?,
                    line_no,
                ));
            }
            "MAX_DIMENSION" => {
                let v = toks.next().unwrap_or("");
                declared_dims = Some((
                    parse_int(v, "the dimension count", source, line_no)?,
                    line_no,
                ));
            }
            "DIMENSION" => {
                let v = toks.next().unwrap_or("");
                let j = parse_int(v, "a dimension index", source, line_no)?;
                if j != blocks.len() as u64 {
                    return Err(Error::at_line(
                        source,
                        line_no,
                        format!("expected DIMENSION {}, found DIMENSION {j}", blocks.len()),
                    ));
                }
                blocks.push((line_no, Vec::new()));
                in_dim = true;
            }
            "END_DIMENSION" => in_dim = false,
            _ if in_dim => {
                let Some(body) = line.strip_suffix("END_LINE") else {
                    return Err(Error::at_line(
                        source,
                        line_no,
                        "expected a row of digits ending with END_LINE",
                    ));
                };
                let b = base.map_or(u64::MAX, |b| b.0);
                let digits = row_digits(body, b, &mut n_cols, source, line_no)?;
                blocks
                    .last_mut()
                    .expect("inside a DIMENSION")
                    .1
                    .push(digits);
            }
            other => {
                return Err(Error::at_line(
                    source,
                    line_no,
                    format!("unexpected `{other}` outside a DIMENSION block"),
                ));
            }
        }
    }
    assemble(base, declared_dims, &blocks, source)
}

/// One row's digits (`body`, the line without its `END_LINE`), each below
/// the base `b`, as many as on the first row (`n_cols`, set by it).
fn row_digits(
    body: &str,
    b: u64,
    n_cols: &mut Option<usize>,
    source: &str,
    line_no: usize,
) -> Result<Vec<Digit>> {
    let digits = body
        .split_whitespace()
        .map(|t| {
            let d = parse_int(t, "a digit", source, line_no)?;
            if d >= b {
                return Err(Error::at_line(
                    source,
                    line_no,
                    format!("digit {d} is not below the base {b}"),
                ));
            }
            Ok(d as Digit)
        })
        .collect::<Result<Vec<_>>>()?;
    match *n_cols {
        None => *n_cols = Some(digits.len()),
        Some(m) if m != digits.len() => {
            return Err(Error::at_line(
                source,
                line_no,
                format!(
                    "expected {m} digits (as on the first row), found {}",
                    digits.len()
                ),
            ));
        }
        Some(_) => {}
    }
    Ok(digits)
}

/// The net from the header's base and dimension count (each with its
/// line) and the DIMENSION blocks (each with its line and rows).
fn assemble(
    base: Option<(u64, usize)>,
    declared_dims: Option<(u64, usize)>,
    blocks: &[(usize, Vec<Vec<Digit>>)],
    source: &str,
) -> Result<DigitalNet> {
    let (b, b_line) = base.ok_or_else(|| {
        Error::input_at(
            Location::source(source),
            "no C_MATRIX_RING_CARD line (the base)",
        )
    })?;
    let field = Field::new(b).map_err(|e| relocate(e, source, b_line))?;
    if let Some((s, line)) = declared_dims
        && s != blocks.len() as u64
    {
        return Err(Error::at_line(
            source,
            line,
            format!(
                "MAX_DIMENSION is {s}, but {} DIMENSION blocks follow",
                blocks.len()
            ),
        ));
    }
    let mut matrices = Vec::with_capacity(blocks.len());
    for (line, rows) in blocks {
        matrices.push(GenMatrix::from_rows(field, rows).map_err(|e| relocate(e, source, *line))?);
    }
    DigitalNet::new(matrices).map_err(|e| e.in_source(source))
}
