//! Sobol' matrices from Joe–Kuo direction numbers.
//!
//! The table `new-joe-kuo-6.21201` (S. Joe and F. Y. Kuo, "Constructing
//! Sobol sequences with better two-dimensional projections", SIAM J. Sci.
//! Comput. 30 (2008) 2635–2654; BSD licence in `data/LICENSE-JOE-KUO.txt`)
//! is embedded and is the default table.
//!
//! A line `d s a m_1 … m_s` gives dimension `d - 1` (0-based; dimension 0
//! is the identity and has no line): the primitive polynomial of degree `s`
//! whose inner coefficients `a_1 … a_{s-1}` are the bits of `a`, most
//! significant first, and odd initial numbers `m_c < 2^c`. With
//! `v_c = m_c / 2^c` for `c <= s` and
//! `v_c = a_1 v_{c-1} ^ … ^ a_{s-1} v_{c-s+1} ^ v_{c-s} ^ (v_{c-s} >> s)`
//! after, column `c - 1` of the matrix holds the bits of `v_c`, row 0 the
//! top bit. Computed in 64-bit words, so up to 64 columns and 64 rows.

use std::sync::OnceLock;

use crate::error::{Error, Result};
use crate::field::Field;
use crate::field::bits::high_bits;
use crate::net::GenMatrix;

/// The text of `new-joe-kuo-6.21201`, embedded.
pub const JOE_KUO_6_21201: &str = include_str!("../../data/new-joe-kuo-6.21201");

/// One dimension's direction numbers.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JoeKuoEntry {
    /// Degree s of the primitive polynomial.
    pub degree: u32,
    /// Inner coefficients a_1 … a_{s-1}, most significant bit = a_1.
    pub coefficients: u64,
    /// Initial direction numbers m_1 … m_s (odd, m_c < 2^c).
    pub initial: Vec<u64>,
}

impl JoeKuoEntry {
    /// Whether `v` can be the initial direction number m_c (c from 1):
    /// odd and below 2^c.
    pub fn initial_number_fits(c: u32, v: u64) -> bool {
        v % 2 == 1 && v >> c == 0
    }

    /// Whether `initial` can be this polynomial's initial numbers: one per
    /// degree, each [fitting](Self::initial_number_fits) its place.
    pub fn initial_fits(&self, initial: &[u64]) -> bool {
        initial.len() == self.degree as usize
            && (1..)
                .zip(initial)
                .all(|(c, &v)| Self::initial_number_fits(c, v))
    }
}

/// A table of Joe–Kuo direction numbers: entry `i` is dimension `i + 1`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct JoeKuoTable {
    entries: Vec<JoeKuoEntry>,
}

fn parse_u64(tok: &str, what: &str, source: &str, line: usize) -> Result<u64> {
    tok.parse::<u64>().map_err(|_| {
        Error::at_line(
            source,
            line,
            format!("expected {what} (a non-negative integer), found `{tok}`"),
        )
    })
}

impl JoeKuoTable {
    /// The embedded `new-joe-kuo-6.21201` table (21201 dimensions), parsed
    /// once.
    pub fn embedded() -> &'static JoeKuoTable {
        static TABLE: OnceLock<JoeKuoTable> = OnceLock::new();
        TABLE.get_or_init(|| {
            JoeKuoTable::parse(JOE_KUO_6_21201, "new-joe-kuo-6.21201")
                .expect("the embedded Joe–Kuo table is valid")
        })
    }

    /// A table from entries (dimension 1 first).
    pub fn from_entries(entries: Vec<JoeKuoEntry>) -> Self {
        JoeKuoTable { entries }
    }

    /// Parse a direction-number file: an optional header line (`d s a m_i`),
    /// `#` comments, then one line `d s a m_1 … m_s` per dimension with `d`
    /// counting up from 2. LatNet Builder's `soboljk` output (comment lines,
    /// then the lines `s` and `k` with `#` comments, then the same lines)
    /// is read as well; its `s` and `k` are returned by
    /// [`parse_with_header`](Self::parse_with_header).
    pub fn parse(text: &str, source: &str) -> Result<Self> {
        Ok(Self::parse_with_header(text, source)?.0)
    }

    /// Like [`parse`](Self::parse), and also returns the numbers found on
    /// lines before the direction numbers (LatNet Builder's `s` and `k`).
    pub fn parse_with_header(text: &str, source: &str) -> Result<(Self, Vec<(u64, usize)>)> {
        let mut entries: Vec<JoeKuoEntry> = Vec::new();
        let mut header_numbers = Vec::new();
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let content = raw.split('#').next().unwrap_or("");
            let content = content.split("//").next().unwrap_or("").trim();
            if content.is_empty() {
                continue;
            }
            let toks: Vec<&str> = content.split_whitespace().collect();
            if entries.is_empty() && toks[0] == "d" {
                continue; // Joe–Kuo header `d s a m_i`
            }
            if entries.is_empty() && toks.len() == 1 {
                header_numbers.push((
                    parse_u64(toks[0], "a header number", source, line_no)?,
                    line_no,
                ));
                continue;
            }
            if toks.len() < 4 {
                return Err(Error::at_line(
                    source,
                    line_no,
                    format!(
                        "expected `d s a m_1 .. m_s` (at least 4 numbers), found {} value(s)",
                        toks.len()
                    ),
                ));
            }
            let d = parse_u64(toks[0], "the dimension d", source, line_no)?;
            let expected_d = entries.len() as u64 + 2;
            if d != expected_d {
                return Err(Error::at_line(
                    source,
                    line_no,
                    format!("expected dimension {expected_d} on this line, found {d}"),
                ));
            }
            let degree = parse_u64(toks[1], "the degree s", source, line_no)?;
            if degree == 0 || degree > 63 {
                return Err(Error::at_line(
                    source,
                    line_no,
                    format!("degree {degree} out of range: expected 1 to 63"),
                ));
            }
            let a = parse_u64(toks[2], "the coefficients a", source, line_no)?;
            if a >> (degree - 1) != 0 {
                return Err(Error::at_line(
                    source,
                    line_no,
                    format!(
                        "coefficients a = {a} do not fit the {} inner coefficients of a degree-{degree} polynomial",
                        degree - 1
                    ),
                ));
            }
            let ms = &toks[3..];
            if ms.len() != degree as usize {
                return Err(Error::at_line(
                    source,
                    line_no,
                    format!(
                        "expected {degree} initial direction numbers for degree {degree}, found {}",
                        ms.len()
                    ),
                ));
            }
            let mut initial = Vec::with_capacity(ms.len());
            for (c, tok) in ms.iter().enumerate() {
                let v = parse_u64(tok, "a direction number m_c", source, line_no)?;
                let c1 = c as u32 + 1;
                if !JoeKuoEntry::initial_number_fits(c1, v) {
                    return Err(Error::at_line(
                        source,
                        line_no,
                        format!("m_{c1} = {v} must be odd and below 2^{c1}"),
                    ));
                }
                initial.push(v);
            }
            entries.push(JoeKuoEntry {
                degree: degree as u32,
                coefficients: a,
                initial,
            });
        }
        Ok((JoeKuoTable { entries }, header_numbers))
    }

    /// The number of dimensions the table defines (its lines + 1).
    pub fn n_dims(&self) -> usize {
        self.entries.len() + 1
    }

    /// The entries, dimension 1 first.
    pub fn entries(&self) -> &[JoeKuoEntry] {
        &self.entries
    }

    /// The direction numbers `v_1 … v_{n_cols}` of dimension `dim` as
    /// 64-bit MSB columns (bit 63 = row 0).
    ///
    /// # Errors
    /// When `dim` is not below [`n_dims`](Self::n_dims) or `n_cols > 64`.
    pub fn columns_msb(&self, dim: usize, n_cols: usize) -> Result<Vec<u64>> {
        if n_cols > 64 {
            return Err(Error::invalid(format!(
                "Sobol' matrices have at most 64 columns here, not {n_cols}"
            )));
        }
        if dim == 0 {
            return Ok((0..n_cols).map(|c| 1u64 << (63 - c)).collect());
        }
        let e = self.entries.get(dim - 1).ok_or_else(|| {
            Error::invalid(format!(
                "Sobol' dimension {dim} does not exist: the table has dimensions 0 to {}",
                self.n_dims() - 1
            ))
        })?;
        let s = e.degree as usize;
        let mut v: Vec<u64> = Vec::with_capacity(n_cols);
        for c in 0..n_cols {
            // c is 0-based: v[c] is v_{c+1}.
            let x = if c < s {
                e.initial[c] << (63 - c)
            } else {
                let mut x = v[c - s] ^ (v[c - s] >> s);
                for k in 1..s {
                    if (e.coefficients >> (s - 1 - k)) & 1 == 1 {
                        x ^= v[c - k];
                    }
                }
                x
            };
            v.push(x);
        }
        Ok(v)
    }

    /// The generator matrix of dimension `dim` with `n_cols` columns and
    /// `n_rows` rows (both at most 64).
    pub fn matrix(&self, dim: usize, n_cols: usize, n_rows: usize) -> Result<GenMatrix> {
        if n_rows > 64 {
            return Err(Error::invalid(format!(
                "Sobol' matrices have at most 64 rows here, not {n_rows}"
            )));
        }
        let cols = self.columns_msb(dim, n_cols)?;
        let mask = high_bits(n_rows);
        let m = GenMatrix::from_columns_msb(n_rows, cols.into_iter().map(|c| c & mask).collect())?;
        debug_assert_eq!(m.field(), Field::BINARY);
        Ok(m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_table_has_21201_dimensions() {
        assert_eq!(JoeKuoTable::embedded().n_dims(), 21201);
    }

    #[test]
    fn second_dimension_is_pascal_mod_two() {
        // Dimension 1 (x + 1, m_1 = 1): v_c = v_{c-1} ^ (v_{c-1} >> 1), the
        // Pascal matrix mod 2, the classical partner of van der Corput.
        let c = JoeKuoTable::embedded().matrix(1, 8, 8).unwrap();
        for col in 0..8 {
            for row in 0..8 {
                let binom_odd = row <= col && (col & row) == row; // Lucas
                assert_eq!(c.get(row, col) == 1, binom_odd, "({row}, {col})");
            }
        }
    }

    #[test]
    fn bad_lines_name_their_line() {
        let text = "d s a m_i\n2 1 0 1\n3 2 1 1 4\n";
        let err = JoeKuoTable::parse(text, "t.txt").unwrap_err().to_string();
        assert!(
            err.contains("t.txt, line 3") && err.contains("odd"),
            "{err}"
        );
        let err = JoeKuoTable::parse("2 1 0 1\n5 2 1 1 1\n", "t.txt")
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("line 2") && err.contains("expected dimension 3"),
            "{err}"
        );
    }
}
