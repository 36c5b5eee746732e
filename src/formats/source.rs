//! C and Rust sources with the matrices as `const` tables, ready to paste
//! into a renderer.
//!
//! Base 2 uses pbrt's layout: one integer per column with **row 0 in the
//! top bit** — `uint32_t`/`u32` with row 0 in bit 31 when r <= 32 (so
//! `v * 0x1p-32f` is the coordinate, as in pbrt's `SobolSample`), else
//! `uint64_t`/`u64` with row 0 in bit 63 (scale 2^-64). The point with
//! index i has, in dimension j, the XOR of the columns `c` whose bit c of i
//! is set; the scale factor is written in the file. Other bases: digit
//! arrays `[dim][row][col]`, digit d of row k weighing b^-(k+1).
//!
//! Symbols carry a prefix (`--name`, default `genmat`); the C file has an
//! include guard; both start with a provenance comment (genmat version,
//! source, spec hash, seed, verified t-values).

use std::io::{self, Write};

use super::JsonMetadata;
use crate::error::{Error, Result};
use crate::net::DigitalNet;

/// Check a symbol prefix: a C and Rust identifier start.
///
/// # Errors
/// When `name` is empty or not `[A-Za-z_][A-Za-z0-9_]*`.
pub fn check_symbol(name: &str) -> Result<()> {
    let ok = name
        .chars()
        .next()
        .is_some_and(|c| c.is_ascii_alphabetic() || c == '_')
        && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
        && name.len() <= 64;
    if ok {
        Ok(())
    } else {
        Err(Error::invalid(format!(
            "symbol name `{name}`: expected a C identifier ([A-Za-z_][A-Za-z0-9_]*, at most 64 characters)"
        )))
    }
}

fn prefix(meta: &JsonMetadata) -> (String, String) {
    let p = meta.symbol.clone().unwrap_or_else(|| "genmat".to_string());
    (p.to_lowercase(), p.to_uppercase())
}

/// Bits per stored column and the scale that turns one into a coordinate.
fn layout(net: &DigitalNet) -> (u32, &'static str, &'static str, &'static str) {
    if net.n_rows() <= 32 {
        (32, "uint32_t", "u32", "0x1p-32")
    } else {
        (64, "uint64_t", "u64", "0x1p-64")
    }
}

fn header<W: Write + ?Sized>(net: &DigitalNet, meta: &JsonMetadata, out: &mut W) -> io::Result<()> {
    writeln!(
        out,
        "// Generator matrices written by genmat {}.",
        env!("CARGO_PKG_VERSION")
    )?;
    writeln!(
        out,
        "// base {}, s = {} dimensions, m = {} columns (b^m points), r = {} rows.",
        net.base(),
        net.n_dims(),
        net.n_cols(),
        net.n_rows()
    )?;
    if net.field().is_binary() {
        let (bits, _, _, scale) = layout(net);
        writeln!(
            out,
            "// Column c multiplies bit c of the point index (least significant first). Each column is"
        )?;
        writeln!(
            out,
            "// a {bits}-bit integer with row 0 (the 1/2 digit) in bit {}: point i, dimension j is the XOR",
            bits - 1
        )?;
        writeln!(
            out,
            "// of the columns c whose bit c of i is set, and that integer times {scale} is the coordinate."
        )?;
    } else {
        writeln!(
            out,
            "// Entry [j][k][c]: row k (digit weighing b^-(k+1)), column c (index digit c, least significant first)."
        )?;
    }
    for line in meta.comment_lines() {
        writeln!(out, "// {line}")?;
    }
    Ok(())
}

/// Column integers in pbrt's layout, one row of the table per dimension.
fn column_rows(net: &DigitalNet) -> Vec<String> {
    let (bits, ..) = layout(net);
    let shift = bits as usize - net.n_rows();
    net.matrices()
        .iter()
        .map(|c| {
            let cols: Vec<String> = (0..c.n_cols())
                .map(|k| format!("0x{:x}", (c.column_value(k) as u128) << shift))
                .collect();
            cols.join(", ")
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
            rows.join(", ")
        })
        .collect()
}

pub(super) fn write_c<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    out: &mut W,
) -> io::Result<()> {
    let (_, up) = prefix(meta);
    header(net, meta, out)?;
    writeln!(out, "#ifndef {up}_MATRICES_H")?;
    writeln!(out, "#define {up}_MATRICES_H")?;
    writeln!(out, "#include <stdint.h>")?;
    writeln!(out, "#define {up}_BASE {}", net.base())?;
    writeln!(out, "#define {up}_N_DIMS {}", net.n_dims())?;
    writeln!(out, "#define {up}_N_COLS {}", net.n_cols())?;
    writeln!(out, "#define {up}_N_ROWS {}", net.n_rows())?;
    if net.field().is_binary() {
        let (_, ty, _, scale) = layout(net);
        writeln!(out, "#define {up}_SCALE {scale}")?;
        writeln!(
            out,
            "static const {ty} {up}_MATRICES[{up}_N_DIMS][{up}_N_COLS] = {{"
        )?;
        for line in column_rows(net) {
            writeln!(out, "    {{{line}}},")?;
        }
    } else {
        writeln!(
            out,
            "static const uint16_t {up}_MATRICES[{up}_N_DIMS][{up}_N_ROWS][{up}_N_COLS] = {{"
        )?;
        for line in digit_rows(net, "{", "}") {
            writeln!(out, "    {{{line}}},")?;
        }
    }
    writeln!(out, "}};")?;
    writeln!(out, "#endif /* {up}_MATRICES_H */")
}

pub(super) fn write_rust<W: Write + ?Sized>(
    net: &DigitalNet,
    meta: &JsonMetadata,
    out: &mut W,
) -> io::Result<()> {
    let (_, up) = prefix(meta);
    header(net, meta, out)?;
    writeln!(out, "pub const {up}_BASE: u32 = {};", net.base())?;
    writeln!(out, "pub const {up}_N_DIMS: usize = {};", net.n_dims())?;
    writeln!(out, "pub const {up}_N_COLS: usize = {};", net.n_cols())?;
    writeln!(out, "pub const {up}_N_ROWS: usize = {};", net.n_rows())?;
    if net.field().is_binary() {
        let (bits, _, ty, _) = layout(net);
        let fty = if bits == 32 { "f32" } else { "f64" };
        writeln!(
            out,
            "/// Multiply a column XOR by this to get the coordinate (2^-{bits})."
        )?;
        writeln!(
            out,
            "pub const {up}_SCALE: {fty} = 1.0 / {}.0;",
            1u128 << bits
        )?;
        writeln!(
            out,
            "pub const {up}_MATRICES: [[{ty}; {up}_N_COLS]; {up}_N_DIMS] = ["
        )?;
        for line in column_rows(net) {
            writeln!(out, "    [{line}],")?;
        }
    } else {
        writeln!(
            out,
            "pub const {up}_MATRICES: [[[u16; {up}_N_COLS]; {up}_N_ROWS]; {up}_N_DIMS] = ["
        )?;
        for line in digit_rows(net, "[", "]") {
            writeln!(out, "    [{line}],")?;
        }
    }
    writeln!(out, "];")
}
