//! # genmat — generator matrices of digital nets
//!
//! genmat designs, verifies and exports the generator matrices behind
//! Sobol'-like quasi-Monte Carlo point sets. This crate is the library; the
//! `genmat` binary (feature `cli`) is a thin shell over it. The library
//! never prints and never exits: errors are typed ([`Error`]) and progress
//! reaches callers through callbacks.
//!
//! ## Limits
//! Every size is checked before it is used ([`limits`]):
//! - Bases: primes from 2 to 65521 ([`field::Field::MAX_BASE`]).
//! - Columns m: at most 64, and b^m <= 2^64 (indices are `u64`).
//! - Rows r: b^r <= 2^64 (64 in base 2, 40 in base 3, 8 in base 251), so a
//!   coordinate's digits fit a `u64` exactly.
//! - Sobol': the embedded Joe–Kuo table has 21201 dimensions.
//! - Specs: at most 21201 dimensions and 100,000 conditions; hard
//!   conditions within 2 GiB of lowered rank conditions, soft ones within
//!   1e8 shapes counted per scoring ([`limits::MAX_LOWERED_BYTES`],
//!   [`limits::MAX_SOFT_SHAPES`]: limits that follow memory and time).
//! - Threads: 1 to 1024; time limits: at most a week.
//!
//! ## Glossary
//! The papers' letters, used in docs; public APIs spell them out.
//!
//! | symbol | API name | meaning |
//! |---|---|---|
//! | b | `base` | the prime base; arithmetic is GF(b) |
//! | m | `n_cols` | columns of each matrix; the net has b^m points |
//! | r | `n_rows` | rows: output digits per coordinate |
//! | s | `n_dims` | dimensions (one matrix each) |
//! | j, `dim` | `dim` | a dimension index, 0-based (an index, never a count) |
//! | C_j | [`GenMatrix`] | the generator matrix of dimension j |
//! | t | `t` | quality: every elementary interval of volume b^(t-m) holds b^t points |
//! | k | `k` | a prefix size: the first b^k points, the first k columns |
//! | d = (d_j) | `shape` | an elementary interval's digits per dimension |
//!
//! **Convention**: row 0 of a matrix is the most significant output digit
//! (the b^-1 digit); column 0 multiplies the least significant digit of the
//! point index (see [`GenMatrix`]). Base-2 columns stored as `u64` are
//! left-aligned (`_msb`: bit 63 = row 0).
//!
//! ## Modules
//! - [`field`]: GF(b) and base-2 bit packing.
//! - [`linalg`]: echelon bases with push/pop, null vectors, affine systems.
//! - [`net`]: [`GenMatrix`], [`DigitalNet`], Faure, Hammersley, Sobol' (Joe–Kuo).
//! - [`points`]: points in natural and Gray-code order, exact conversions.
//! - [`formats`]: readers and writers of matrix tables.
//! - [`verify`]: t-values; [`verify::brute`] is the counting oracle.
//! - [`combin`]: compositions and subsets, the enumerations every part walks.
//! - [`dims`]: dimension lists (`0-9,21190-21200`).
//! - [`spec`]: the TOML spec language and MatBuilder profiles, validated.
//! - [`solve`]: the search under hard conditions with a figure of merit.
//! - [`limits`]: the sizes every reader checks.
//! - [`numeric`]: compensated summation.

pub mod combin;
pub mod dims;
pub mod error;
pub mod eval;
pub mod field;
pub mod formats;
pub mod limits;
pub mod linalg;
pub mod net;
pub mod numeric;
mod par;
pub mod points;
pub mod solve;
pub mod spec;
pub mod verify;

pub use error::{Error, Result};

/// Run `f` on a rayon pool of `threads` workers (`None`: the global pool),
/// as the library's own entry points do; for callers that drive the
/// library's parallel steps themselves (the Python package's tasks).
///
/// # Errors
/// A thread count outside 1..=[`limits::MAX_THREADS`].
pub fn with_threads<R: Send>(threads: Option<usize>, f: impl FnOnce() -> R + Send) -> Result<R> {
    par::with_threads(threads, f)
}

/// The README's Rust examples, compiled and run by `cargo test`.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;
pub use field::{Digit, Field};
pub use net::{DigitalNet, GenMatrix, JoeKuoTable};
