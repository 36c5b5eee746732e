//! `genmat points`: write the points of a net.

use std::path::PathBuf;

use clap::ValueEnum;

use genmat::points::{Order, PointFormat, PointsRequest, Randomization, write_points};
use genmat::{Error, Result};

use super::common::{MatrixArgs, write_output};

#[derive(clap::Args, Debug)]
#[command(about = "Write the first N points of a net, streaming")]
pub struct Args {
    #[command(flatten)]
    source: MatrixArgs,
    /// Number of points (the net property holds at powers of the base).
    #[arg(short = 'n', value_name = "N")]
    n: u64,
    /// Point order: natural (index i) or gray (scipy's order).
    #[arg(long, value_enum, default_value_t = OrderArg::Natural)]
    order: OrderArg,
    /// Output: text (decimal floats, one point per line), u32 / u64 (the
    /// integers floor(x·2^32) / floor(x·2^64) as decimal text, base 2),
    /// f32le / f64le (raw little-endian floats, point after point). In base
    /// 2, u32 and f32le carry 32 digits and take the fast threaded path;
    /// randomized text, u64 and f64le keep 64 digits.
    #[arg(long, value_enum, default_value_t = FormatArg::Text)]
    format: FormatArg,
    /// Randomization: none, shift (digital shift), owen (nested uniform
    /// scrambling; hash based in base 2), owen-exact (one drawn permutation
    /// per digit prefix), lms (linear matrix scrambling + shift), rotation
    /// (Cranley–Patterson). Each dimension is keyed by its number in the
    /// file (or table), so `--dims 2,3` gives the same coordinates as
    /// dimensions 2 and 3 of `--dims 0-3`.
    #[arg(long, value_name = "KIND", default_value = "none", value_parser = parse_randomization)]
    randomize: Randomization,
    /// Seed of the randomization.
    #[arg(long, value_name = "S", default_value_t = 0)]
    seed: u64,
    /// Output file (default: standard output). Written only on success.
    #[arg(short = 'o', value_name = "OUT")]
    out: Option<PathBuf>,
}

fn parse_randomization(s: &str) -> std::result::Result<Randomization, String> {
    s.parse().map_err(|e: Error| e.to_string())
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum OrderArg {
    Natural,
    Gray,
}

#[derive(Clone, Copy, Debug, ValueEnum)]
enum FormatArg {
    Text,
    U32,
    U64,
    F32le,
    F64le,
}

/// The least k with b^k >= n.
fn cols_for(base: u32, n: u64) -> usize {
    let (mut k, mut p) = (0usize, 1u128);
    while p < n as u128 {
        p *= base as u128;
        k += 1;
    }
    k
}

pub fn run(a: Args) -> Result<()> {
    if a.n == 0 {
        return Err(Error::invalid("-n must be at least 1"));
    }
    let sel = a.source.load(Some(cols_for(2, a.n)))?;
    let net = &sel.net;
    let b = net.base() as u128;
    let mut p = 1u128;
    while p < a.n as u128 {
        p *= b;
    }
    let note = (p != a.n as u128).then(|| {
        format!(
            "genmat: note: {} is not a power of the base {}; the net property holds for the first b^k points",
            a.n,
            net.base()
        )
    });
    let order = match a.order {
        OrderArg::Natural => Order::Natural,
        OrderArg::Gray => Order::Gray,
    };
    let format = match a.format {
        FormatArg::Text => PointFormat::Text,
        FormatArg::U32 => PointFormat::U32,
        FormatArg::U64 => PointFormat::U64,
        FormatArg::F32le => PointFormat::F32Le,
        FormatArg::F64le => PointFormat::F64Le,
    };
    let dims: Vec<usize> = (0..net.n_dims()).collect();
    // Check the size before any output exists.
    genmat::points::PointStream::new(net, &dims, a.n, order)?;
    let req = PointsRequest {
        net,
        dims: &dims,
        key_dims: Some(&sel.numbers),
        n: a.n,
        order,
        randomization: a.randomize,
        seed: a.seed,
        format,
    };
    write_output(a.out.as_deref(), |w| write_points(&req, w))?;
    // Said once the points are out, not before an error.
    if let Some(n) = note {
        eprintln!("{n}");
    }
    Ok(())
}
