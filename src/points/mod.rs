//! Points of a digital net: one point by index, the whole net in natural
//! or Gray-code order, exact integer digits and floats below 1.
//!
//! Every coordinate is first produced as the exact integer
//! `floor(x · 2^64)` (a "fraction"); `u32` output is its top 32 bits and
//! floats are it truncated to the float's precision (never rounded up, so
//! never 1.0). In base 2 with r <= 64 the fraction holds every digit; in
//! other bases it is the exact floor of the rational `X / b^r`.

mod convert;
mod fast;
pub mod randomize;

pub use convert::{fraction_to_f32, fraction_to_f64, u32_to_f32};
pub use fast::GrayTable32;
pub use randomize::{Randomization, Randomizer};

use std::io::Write;

use crate::error::{Error, Result};
use crate::field::{Digit, Field};
use crate::net::DigitalNet;

/// The order in which a net's points are visited.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Order {
    /// Point `i` is the net's point of index `i` (genmat's default).
    #[default]
    Natural,
    /// Position `i` holds the point of index `g(i)`, the b-ary (modular)
    /// Gray code of `i`: one column added per step. scipy's unscrambled
    /// Sobol' uses this order.
    Gray,
}

/// How coordinates are written by [`write_points`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum PointFormat {
    /// One point per line, decimal `f64` values separated by single spaces
    /// (shortest representation that reads back to the same `f64`).
    #[default]
    Text,
    /// One point per line, the integers `floor(x · 2^32)`.
    U32,
    /// One point per line, the integers `floor(x · 2^64)`.
    U64,
    /// Raw little-endian `f32`, point after point.
    F32Le,
    /// Raw little-endian `f64`, point after point.
    F64Le,
}

/// The modular Gray code of `i` in base b: digit `k` is `i_k - i_{k+1} mod b`.
/// In base 2 it is `i ^ (i >> 1)`.
pub fn gray_code(field: Field, i: u64) -> u64 {
    let b = field.base() as u64;
    if b == 2 {
        return i ^ (i >> 1);
    }
    let (mut rest, mut out, mut place) = (i, 0u64, 1u64);
    while rest > 0 {
        let d = rest % b;
        let next = (rest / b) % b;
        out += ((d + b - next) % b) * place;
        rest /= b;
        place = place.saturating_mul(b);
    }
    out
}

/// Enumerates the points of a projection of a net, one at a time, as
/// fractions `floor(x · 2^64)` per coordinate.
#[derive(Clone, Debug)]
pub struct PointStream {
    field: Field,
    n_rows: usize,
    n_dims: usize,
    order: Order,
    next: u64,
    end: u64,
    kind: StreamKind,
}

#[derive(Clone, Debug)]
enum StreamKind {
    /// Base 2: MSB columns, `cols[c * n_dims + d]`; state = current fractions.
    Binary { cols: Vec<u64>, state: Vec<u64> },
    /// Other bases: digit columns `cols[(c * n_dims + d) * r + k]`; state =
    /// current digits `state[d * r + k]`; `scale = b^r`.
    Digits {
        cols: Vec<Digit>,
        state: Vec<Digit>,
        n_cols: usize,
        scale: u128,
    },
}

impl PointStream {
    /// The first `n` points of the projection of `net` on `dims`.
    ///
    /// # Errors
    /// When a dimension does not exist or `n` exceeds `b^m`.
    pub fn new(net: &DigitalNet, dims: &[usize], n: u64, order: Order) -> Result<Self> {
        let proj = net.select_dims(dims)?;
        if n as u128 > net.n_points() {
            return Err(Error::invalid(format!(
                "{n} points requested, but the net has only b^m = {}^{} = {} points",
                net.base(),
                net.n_cols(),
                net.n_points()
            )));
        }
        let (s, m, r) = (proj.n_dims(), proj.n_cols(), proj.n_rows());
        let kind = if net.field().is_binary() {
            let mut cols = vec![0u64; m * s];
            for (d, c) in proj.matrices().iter().enumerate() {
                for (col, &v) in c.columns_msb().expect("base 2").iter().enumerate() {
                    cols[col * s + d] = v;
                }
            }
            StreamKind::Binary {
                cols,
                state: vec![0; s],
            }
        } else {
            let mut cols = vec![0; m * s * r];
            for (d, c) in proj.matrices().iter().enumerate() {
                for col in 0..m {
                    for k in 0..r {
                        cols[(col * s + d) * r + k] = c.get(k, col);
                    }
                }
            }
            StreamKind::Digits {
                cols,
                state: vec![0; s * r],
                n_cols: m,
                scale: net.field().pow_count(r).expect("r fits"),
            }
        };
        Ok(PointStream {
            field: net.field(),
            n_rows: r,
            n_dims: s,
            order,
            next: 0,
            end: n,
            kind,
        })
    }

    /// The number of coordinates per point.
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Points left to produce.
    pub fn remaining(&self) -> u64 {
        self.end - self.next
    }

    /// Write the next point's fractions into `out` (length `n_dims`) and
    /// return its position, or `None` when all points were produced.
    pub fn next_into(&mut self, out: &mut [u64]) -> Option<u64> {
        if self.next >= self.end {
            return None;
        }
        let pos = self.next;
        self.next += 1;
        let s = self.n_dims;
        match (&mut self.kind, self.order) {
            (StreamKind::Binary { cols, state }, Order::Gray) => {
                if pos > 0 {
                    let j = pos.trailing_zeros() as usize;
                    for (x, c) in state.iter_mut().zip(&cols[j * s..(j + 1) * s]) {
                        *x ^= c;
                    }
                }
                out.copy_from_slice(state);
            }
            (StreamKind::Binary { cols, .. }, Order::Natural) => {
                out.iter_mut().for_each(|x| *x = 0);
                let mut i = pos;
                while i != 0 {
                    let j = i.trailing_zeros() as usize;
                    for (x, c) in out.iter_mut().zip(&cols[j * s..(j + 1) * s]) {
                        *x ^= c;
                    }
                    i &= i - 1;
                }
            }
            (
                StreamKind::Digits {
                    cols,
                    state,
                    n_cols,
                    scale,
                },
                order,
            ) => {
                let f = self.field;
                let r = self.n_rows;
                let b = f.base() as u64;
                match order {
                    Order::Gray => {
                        if pos > 0 {
                            // The digit of the Gray code that changes is the
                            // count of trailing (b-1) digits of pos - 1.
                            let mut j = 0;
                            let mut p = pos - 1;
                            while p % b == b - 1 {
                                p /= b;
                                j += 1;
                            }
                            let col = &cols[j * s * r..(j + 1) * s * r];
                            for (y, &c) in state.iter_mut().zip(col) {
                                *y = f.add(*y, c);
                            }
                        }
                    }
                    Order::Natural => {
                        state.iter_mut().for_each(|y| *y = 0);
                        let mut i = pos;
                        for j in 0..*n_cols {
                            let a = (i % b) as Digit;
                            i /= b;
                            if a != 0 {
                                let col = &cols[j * s * r..(j + 1) * s * r];
                                for (y, &c) in state.iter_mut().zip(col) {
                                    *y = f.mul_add(a, c, *y);
                                }
                            }
                            if i == 0 {
                                break;
                            }
                        }
                    }
                }
                for (d, x) in out.iter_mut().enumerate() {
                    *x = digits_to_fraction(b, *scale, &state[d * r..(d + 1) * r]);
                }
            }
        }
        Some(pos)
    }
}

/// `floor(x · 2^64)` for the digits `y` (most significant first) in base
/// `b`, with `scale = b^len(y)`.
#[inline]
fn digits_to_fraction(b: u64, scale: u128, y: &[Digit]) -> u64 {
    let value = y.iter().fold(0u128, |acc, &d| acc * b as u128 + d as u128);
    ((value << 64) / scale) as u64
}

impl PointStream {
    /// Base b > 2: the digits of the point last produced, dimension after
    /// dimension (r each). `None` in base 2.
    pub fn current_digits(&self) -> Option<&[Digit]> {
        match &self.kind {
            StreamKind::Digits { state, .. } => Some(state),
            StreamKind::Binary { .. } => None,
        }
    }
}

/// Points of a randomized net: [`PointStream`] followed by a
/// [`Randomizer`] (and, for LMS, of the linearly scrambled net).
#[derive(Clone, Debug)]
pub struct RandomizedStream {
    inner: PointStream,
    rnd: Randomizer,
    digits: Vec<Digit>,
}

impl RandomizedStream {
    /// The first `n` points of the projection on `dims`, randomized by
    /// `kind` with `seed`.
    pub fn new(
        net: &DigitalNet,
        dims: &[usize],
        n: u64,
        order: Order,
        kind: Randomization,
        seed: u64,
    ) -> Result<Self> {
        let proj = net.select_dims(dims)?;
        let proj = if kind == Randomization::Lms {
            randomize::linear_scramble(&proj, seed)?
        } else {
            proj
        };
        let all: Vec<usize> = (0..proj.n_dims()).collect();
        let inner = PointStream::new(&proj, &all, n, order)?;
        let rnd = Randomizer::new(kind, proj.field(), proj.n_rows(), proj.n_dims(), seed);
        Ok(RandomizedStream {
            inner,
            rnd,
            digits: Vec::new(),
        })
    }

    /// Coordinates per point.
    pub fn n_dims(&self) -> usize {
        self.inner.n_dims()
    }

    /// Like [`PointStream::next_into`], randomized.
    pub fn next_into(&mut self, out: &mut [u64]) -> Option<u64> {
        let pos = self.inner.next_into(out)?;
        let field = self.inner.field;
        if field.is_binary() {
            for (d, x) in out.iter_mut().enumerate() {
                *x = self.rnd.apply_fraction(d, *x);
            }
        } else {
            let r = self.inner.n_rows;
            let b = field.base() as u64;
            let scale = field.pow_count(r).expect("r fits");
            self.digits.clear();
            self.digits
                .extend_from_slice(self.inner.current_digits().expect("base b"));
            for (d, x) in out.iter_mut().enumerate() {
                let y = &mut self.digits[d * r..(d + 1) * r];
                self.rnd.apply_digits(d, y);
                *x = digits_to_fraction(b, scale, y);
                if self.rnd.kind() == Randomization::Rotation {
                    *x = self.rnd.apply_fraction(d, *x);
                }
            }
        }
        Some(pos)
    }
}

/// The fraction `floor(x · 2^64)` of coordinate `dim` of point `index`
/// (natural order), by the definition: digits, then their value.
pub fn point_fraction(net: &DigitalNet, index: u64, dim: usize) -> u64 {
    let mut y = vec![0; net.n_rows()];
    net.point_digits(index, dim, &mut y);
    let b = net.base() as u128;
    let value = y.iter().fold(0u128, |acc, &d| acc * b + d as u128);
    let scale = net.field().pow_count(net.n_rows()).expect("r fits");
    ((value << 64) / scale) as u64
}

/// Write the first `n` points of the projection on `dims` to `out`,
/// streaming (memory is O(s · m · r), not O(n)).
pub fn write_points<W: Write + ?Sized>(
    net: &DigitalNet,
    dims: &[usize],
    n: u64,
    order: Order,
    format: PointFormat,
    out: &mut W,
) -> Result<()> {
    write_randomized_points(net, dims, n, order, Randomization::None, 0, format, out)
}

/// [`write_points`] of the net randomized by `kind` with `seed`.
#[allow(clippy::too_many_arguments)] // the whole request, as the CLI states it
pub fn write_randomized_points<W: Write + ?Sized>(
    net: &DigitalNet,
    dims: &[usize],
    n: u64,
    order: Order,
    kind: Randomization,
    seed: u64,
    format: PointFormat,
    out: &mut W,
) -> Result<()> {
    let mut stream = RandomizedStream::new(net, dims, n, order, kind, seed)?;
    let mut point = vec![0u64; stream.n_dims()];
    let io = |e| Error::io("writing points", e);
    let mut line = String::new();
    while stream.next_into(&mut point).is_some() {
        match format {
            PointFormat::Text | PointFormat::U32 | PointFormat::U64 => {
                use std::fmt::Write as _;
                line.clear();
                for (d, &x) in point.iter().enumerate() {
                    if d > 0 {
                        line.push(' ');
                    }
                    let _ = match format {
                        PointFormat::Text => write!(line, "{}", fraction_to_f64(x)),
                        PointFormat::U32 => write!(line, "{}", x >> 32),
                        _ => write!(line, "{x}"),
                    };
                }
                line.push('\n');
                out.write_all(line.as_bytes()).map_err(io)?;
            }
            PointFormat::F32Le => {
                for &x in &point {
                    out.write_all(&fraction_to_f32(x).to_le_bytes())
                        .map_err(io)?;
                }
            }
            PointFormat::F64Le => {
                for &x in &point {
                    out.write_all(&fraction_to_f64(x).to_le_bytes())
                        .map_err(io)?;
                }
            }
        }
    }
    out.flush().map_err(io)
}
