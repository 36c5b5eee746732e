//! C and Rust sources with the matrices as `const` tables, ready to paste
//! into a renderer: base 2 as column integers (`uint32_t`/`u32` when r <= 32,
//! else 64-bit; row 0 most significant), other bases as digit arrays
//! `[dim][row][col]`.

use std::io::{self, Write};

use super::JsonMetadata;
use crate::net::DigitalNet;

fn header<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    comment: &str,
    out: &mut W,
) -> io::Result<()> {
    writeln!(
        out,
        "{comment} Generator matrices written by genmat {}.",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(
        out,
        "{comment} base {}, s = {} dimensions, m = {} columns (b^m points), r = {} rows.",
        net.base(),
        net.n_dims(),
        net.n_cols(),
        net.n_rows()
    )?;
    writeln!(
        out,
        "{comment} Column c multiplies index digit c (least significant first); row 0 is the b^-1 digit."
    )?;
    for line in meta.comment_lines() {
        writeln!(out, "{comment} {line}")?;
    }
    Ok(())
}

fn column_rows(net: &DigitalNet) -> Vec<String> {
    net.matrices()
        .iter()
        .map(|c| {
            let cols: Vec<String> = (0..c.n_cols())
                .map(|k| format!("0x{:x}", c.column_value(k)))
                .collect();
            format!("    {{{}}},", cols.join(", "))
        })
        .collect()
}

fn digit_rows(net: &DigitalNet, open: &str, close: &str) -> Vec<String> {
    net.matrices()
        .iter()
        .map(|c| {
            let rows: Vec<String> = (0..c.n_rows())
                .map(|k| {
                    let d: Vec<String> = c.row_digits(k).iter().map(|d| d.to_string()).collect();
                    format!("{open}{}{close}", d.join(", "))
                })
                .collect();
            format!("    {open}{}{close},", rows.join(", "))
        })
        .collect()
}

pub(super) fn write_c<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    out: &mut W,
) -> io::Result<()> {
    header(net, meta, "//", out)?;
    writeln!(out, "#include <stdint.h>")?;
    writeln!(out, "#define GENMAT_BASE {}", net.base())?;
    writeln!(out, "#define GENMAT_N_DIMS {}", net.n_dims())?;
    writeln!(out, "#define GENMAT_N_COLS {}", net.n_cols())?;
    writeln!(out, "#define GENMAT_N_ROWS {}", net.n_rows())?;
    if net.field().is_binary() {
        let ty = if net.n_rows() <= 32 {
            "uint32_t"
        } else {
            "uint64_t"
        };
        writeln!(
            out,
            "static const {ty} genmat_matrices[GENMAT_N_DIMS][GENMAT_N_COLS] = {{"
        )?;
        for line in column_rows(net) {
            writeln!(out, "{line}")?;
        }
    } else {
        writeln!(
            out,
            "static const uint16_t genmat_matrices[GENMAT_N_DIMS][GENMAT_N_ROWS][GENMAT_N_COLS] = {{"
        )?;
        for line in digit_rows(net, "{", "}") {
            writeln!(out, "{line}")?;
        }
    }
    writeln!(out, "}};")
}

pub(super) fn write_rust<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    out: &mut W,
) -> io::Result<()> {
    header(net, meta, "//", out)?;
    writeln!(out, "pub const BASE: u32 = {};", net.base())?;
    writeln!(out, "pub const N_DIMS: usize = {};", net.n_dims())?;
    writeln!(out, "pub const N_COLS: usize = {};", net.n_cols())?;
    writeln!(out, "pub const N_ROWS: usize = {};", net.n_rows())?;
    if net.field().is_binary() {
        let ty = if net.n_rows() <= 32 { "u32" } else { "u64" };
        writeln!(out, "pub const MATRICES: [[{ty}; N_COLS]; N_DIMS] = [")?;
        for line in column_rows(net) {
            writeln!(out, "{}", line.replace('{', "[").replace('}', "]"))?;
        }
    } else {
        writeln!(
            out,
            "pub const MATRICES: [[[u16; N_COLS]; N_ROWS]; N_DIMS] = ["
        )?;
        for line in digit_rows(net, "[", "]") {
            writeln!(out, "{line}")?;
        }
    }
    writeln!(out, "];")
}
