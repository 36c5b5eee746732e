//! Points of a digital net: one point by index, the whole net in natural
//! or Gray-code order, exact integer digits and floats below 1.
//!
//! Every coordinate is first produced as the exact integer
//! `floor(x · 2^64)` (a "fraction"); `u32` output is its top 32 bits and
//! floats are it truncated to the float's precision (never rounded up, so
//! never 1.0). In base 2 with r <= 64 the fraction holds every digit; in
//! other bases it is the exact floor of the rational `X / b^r`.

mod convert;
mod net32;
pub mod randomize;
mod text;

pub use convert::{fraction_to_f32, fraction_to_f64, u32_to_f32};
pub use net32::{Coord, Net32};
pub use randomize::{
    DigitalShift, Lms, NoScramble, Owen, OwenExact, Randomization, Rotation, Scrambler,
    WithScrambler, dim_salt, mix64,
};

use std::io::Write;

use crate::error::{Error, Result};
use crate::field::{Digit, Field};
use crate::net::{DigitalNet, GenMatrix};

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
            (StreamKind::Binary { cols, .. }, Order::Natural) => binary_point(cols, pos, out),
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
                    Order::Natural => digit_point(f, cols, *n_cols, pos, state),
                }
                for (d, x) in out.iter_mut().enumerate() {
                    *x = digits_to_fraction(b, *scale, &state[d * r..(d + 1) * r]);
                }
            }
        }
        Some(pos)
    }
}

/// Base 2: the fractions of the point of index `i` into `out`, from the
/// MSB columns `cols[c * s + d]`.
fn binary_point(cols: &[u64], i: u64, out: &mut [u64]) {
    let s = out.len();
    out.iter_mut().for_each(|x| *x = 0);
    let mut i = i;
    while i != 0 {
        let j = i.trailing_zeros() as usize;
        for (x, c) in out.iter_mut().zip(&cols[j * s..(j + 1) * s]) {
            *x ^= c;
        }
        i &= i - 1;
    }
}

/// Base b: the digits of the point of index `i` into `state`
/// (`state[d * r + k]`), from the digit columns `cols[(c * s + d) * r + k]`.
fn digit_point(f: Field, cols: &[Digit], n_cols: usize, i: u64, state: &mut [Digit]) {
    let b = f.base() as u64;
    let sr = state.len();
    state.iter_mut().for_each(|y| *y = 0);
    let mut i = i;
    for j in 0..n_cols {
        let a = (i % b) as Digit;
        i /= b;
        if a != 0 {
            for (y, &c) in state.iter_mut().zip(&cols[j * sr..(j + 1) * sr]) {
                *y = f.mul_add(a, c, *y);
            }
        }
        if i == 0 {
            break;
        }
    }
}

impl PointStream {
    /// Start at position `first` instead of 0: the next point produced is
    /// the one at position `first` (the same as after `first` calls of
    /// [`next_into`](Self::next_into), at the cost of one point).
    ///
    /// # Errors
    /// When `first` is past the stream's end.
    pub fn skip_to(&mut self, first: u64) -> Result<()> {
        if first > self.end {
            return Err(Error::invalid(format!(
                "skip {first}: the stream has only {} points",
                self.end
            )));
        }
        self.next = first;
        // Gray order steps from the point of the position before.
        if self.order == Order::Gray && first > 0 {
            let index = gray_code(self.field, first - 1);
            match &mut self.kind {
                StreamKind::Binary { cols, state } => binary_point(cols, index, state),
                StreamKind::Digits {
                    cols,
                    state,
                    n_cols,
                    ..
                } => digit_point(self.field, cols, *n_cols, index, state),
            }
        }
        Ok(())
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

/// Points of a randomized net: [`PointStream`] followed by the
/// [`Scrambler`] a [`Randomization`] names (affine ones folded into the
/// generator matrices first), any base.
pub struct RandomizedStream {
    inner: Box<dyn StreamOf + Send>,
    n_dims: usize,
}

impl std::fmt::Debug for RandomizedStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("RandomizedStream")
            .field("n_dims", &self.n_dims)
            .finish_non_exhaustive()
    }
}

/// One scrambler's stream, behind the run-time choice.
trait StreamOf {
    fn next_into(&mut self, out: &mut [u64]) -> Option<u64>;
    fn skip_to(&mut self, first: u64) -> Result<()>;
}

/// [`PointStream`] of the (folded) net, then `S` per coordinate.
struct Scrambled<S: Scrambler> {
    inner: PointStream,
    keys: Vec<S::Key>,
    /// Affine `S`: the offsets `apply(0)`, base 2 and base b.
    offsets: Vec<u64>,
    digit_offsets: Vec<Vec<Digit>>,
    digits: Vec<Digit>,
}

impl<S: Scrambler> StreamOf for Scrambled<S> {
    fn skip_to(&mut self, first: u64) -> Result<()> {
        self.inner.skip_to(first)
    }

    fn next_into(&mut self, out: &mut [u64]) -> Option<u64> {
        let pos = self.inner.next_into(out)?;
        let field = self.inner.field;
        if field.is_binary() {
            if S::AFFINE {
                for (x, &e) in out.iter_mut().zip(&self.offsets) {
                    *x ^= e;
                }
            } else {
                for (x, key) in out.iter_mut().zip(&self.keys) {
                    *x = S::apply64(key, *x);
                }
            }
            return Some(pos);
        }
        let r = self.inner.n_rows;
        let b = field.base() as u64;
        let scale = field.pow_count(r).expect("r fits");
        self.digits.clear();
        self.digits
            .extend_from_slice(self.inner.current_digits().expect("base b"));
        for (d, x) in out.iter_mut().enumerate() {
            let y = &mut self.digits[d * r..(d + 1) * r];
            if S::AFFINE {
                for (v, &e) in y.iter_mut().zip(&self.digit_offsets[d]) {
                    *v = field.add(*v, e);
                }
                *x = digits_to_fraction(b, scale, y);
            } else {
                *x = S::fraction_base_b(&self.keys[d], field, y, |y| {
                    digits_to_fraction(b, scale, y)
                });
            }
        }
        Some(pos)
    }
}

struct BuildStream<'a> {
    net: &'a DigitalNet,
    dims: &'a [usize],
    key_dims: &'a [usize],
    n: u64,
    order: Order,
    seed: u64,
}

impl WithScrambler for BuildStream<'_> {
    type Output = Result<Box<dyn StreamOf + Send>>;
    fn run<S: Scrambler>(self) -> Self::Output {
        let proj = self.net.select_dims(self.dims)?;
        let (net, offsets, digit_offsets) = if S::AFFINE {
            let (folded, digit_offsets, offsets) =
                randomize::fold_affine::<S>(&proj, self.key_dims, self.seed)?;
            (folded, offsets, digit_offsets)
        } else {
            (proj, Vec::new(), Vec::new())
        };
        let all: Vec<usize> = (0..net.n_dims()).collect();
        let inner = PointStream::new(&net, &all, self.n, self.order)?;
        let keys = self
            .key_dims
            .iter()
            .map(|&d| S::key(self.seed, d))
            .collect();
        Ok(Box::new(Scrambled::<S> {
            inner,
            keys,
            offsets,
            digit_offsets,
            digits: Vec::new(),
        }))
    }
}

impl RandomizedStream {
    /// The first `n` points of the projection on `dims`, randomized by
    /// `kind` with `seed` (each dimension keyed by its number in `net`).
    ///
    /// # Errors
    /// When a dimension does not exist or `n` exceeds `b^m`.
    pub fn new(
        net: &DigitalNet,
        dims: &[usize],
        n: u64,
        order: Order,
        kind: Randomization,
        seed: u64,
    ) -> Result<Self> {
        Self::new_keyed(net, dims, dims, n, order, kind, seed)
    }

    /// Like [`new`](Self::new), dimension j keyed as `key_dims[j]` (the
    /// numbers of the dimensions in a larger net `net` was selected from).
    ///
    /// # Errors
    /// As [`new`](Self::new), and when `key_dims` and `dims` differ in
    /// length.
    pub fn new_keyed(
        net: &DigitalNet,
        dims: &[usize],
        key_dims: &[usize],
        n: u64,
        order: Order,
        kind: Randomization,
        seed: u64,
    ) -> Result<Self> {
        if key_dims.len() != dims.len() {
            return Err(Error::invalid(format!(
                "{} key dimensions for {} dimensions",
                key_dims.len(),
                dims.len()
            )));
        }
        let inner = kind.with(BuildStream {
            net,
            dims,
            key_dims,
            n,
            order,
            seed,
        })?;
        Ok(RandomizedStream {
            inner,
            n_dims: dims.len(),
        })
    }

    /// Coordinates per point.
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Like [`PointStream::next_into`], randomized.
    pub fn next_into(&mut self, out: &mut [u64]) -> Option<u64> {
        self.inner.next_into(out)
    }

    /// Like [`PointStream::skip_to`]: the next point is the one at
    /// position `first`.
    ///
    /// # Errors
    /// When `first` is past the stream's end.
    pub fn skip_to(&mut self, first: u64) -> Result<()> {
        self.inner.skip_to(first)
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

/// What [`write_points`] writes: the first `n` points of the projection
/// of `net` on `dims`, in `order`, randomized by `randomization` with
/// `seed` (dimension j keyed as the net's dimension `key_dims[j]`, by
/// default `dims[j]`), as `format`.
#[derive(Clone, Copy, Debug)]
pub struct PointsRequest<'a> {
    /// The net.
    pub net: &'a DigitalNet,
    /// Its dimensions to write, in this order.
    pub dims: &'a [usize],
    /// The numbers the randomization keys dimension j by (when `net` is
    /// already a selection of a larger net, the numbers in that net).
    pub key_dims: Option<&'a [usize]>,
    /// Points.
    pub n: u64,
    /// Their order.
    pub order: Order,
    /// Randomization.
    pub randomization: Randomization,
    /// Its seed.
    pub seed: u64,
    /// Output format.
    pub format: PointFormat,
}

impl PointsRequest<'_> {
    /// Whether [`write_points`] takes the base-2 fast path (the fills of
    /// [`Net32`], threaded, in large blocks): base 2, and either a format
    /// of 32 digits (`u32`, `f32le`) or no randomization of a net with at
    /// most 32 rows (so nothing below digit 32 is lost). Otherwise every
    /// coordinate keeps 64 digits through [`RandomizedStream`].
    pub fn fast(&self) -> bool {
        self.net.field().is_binary()
            && (matches!(self.format, PointFormat::U32 | PointFormat::F32Le)
                || (self.randomization == Randomization::None && self.net.n_rows() <= 32))
    }
}

/// Write the points `req` asks for to `out`, streaming: memory stays
/// O(s · m · r) plus three blocks of 2^20 coordinates, whatever n. On the
/// base-2 fast path ([`PointsRequest::fast`]) the blocks are generated on a
/// helper thread (scoped: it ends before this returns) while this thread
/// writes, and filled on rayon's global pool with the `parallel` feature
/// (not a pool the caller installed).
///
/// # Errors
/// When a dimension does not exist, `n` exceeds `b^m`, or writing fails.
pub fn write_points<W: Write + ?Sized>(req: &PointsRequest, out: &mut W) -> Result<()> {
    let key_dims = req.key_dims.unwrap_or(req.dims);
    if key_dims.len() != req.dims.len() {
        return Err(Error::invalid(format!(
            "{} key dimensions for {} dimensions",
            key_dims.len(),
            req.dims.len()
        )));
    }
    if req.n as u128 > req.net.n_points() {
        return Err(Error::invalid(format!(
            "{} points requested, but the net has only b^m = {}^{} = {} points",
            req.n,
            req.net.base(),
            req.net.n_cols(),
            req.net.n_points()
        )));
    }
    if req.fast() {
        return req.randomization.with(FastWrite { req, key_dims, out });
    }
    if req.wide() {
        return write_wide(req, out);
    }
    let mut stream = RandomizedStream::new_keyed(
        req.net,
        req.dims,
        key_dims,
        req.n,
        req.order,
        req.randomization,
        req.seed,
    )?;
    let mut point = vec![0u64; stream.n_dims()];
    let mut buf: Vec<u8> = Vec::with_capacity(1 << 17);
    let io = |e| Error::io("writing points", e);
    while stream.next_into(&mut point).is_some() {
        match req.format {
            PointFormat::Text | PointFormat::U32 | PointFormat::U64 => {
                for (d, &x) in point.iter().enumerate() {
                    if d > 0 {
                        buf.push(b' ');
                    }
                    match req.format {
                        PointFormat::Text => text::push_f64(&mut buf, fraction_to_f64(x)),
                        PointFormat::U32 => text::push_u64(&mut buf, x >> 32),
                        _ => text::push_u64(&mut buf, x),
                    }
                }
                buf.push(b'\n');
            }
            PointFormat::F32Le => {
                for &x in &point {
                    buf.extend_from_slice(&fraction_to_f32(x).to_le_bytes());
                }
            }
            PointFormat::F64Le => {
                for &x in &point {
                    buf.extend_from_slice(&fraction_to_f64(x).to_le_bytes());
                }
            }
        }
        if buf.len() >= 1 << 16 {
            out.write_all(&buf).map_err(io)?;
            buf.clear();
        }
    }
    out.write_all(&buf).map_err(io)?;
    out.flush().map_err(io)
}

impl PointsRequest<'_> {
    /// Whether the 64-digit values come from 32-digit fills
    /// ([`fill_points`]' wide path): base 2, at most 32 rows, a
    /// randomization, off the fast path.
    fn wide(&self) -> bool {
        self.net.field().is_binary()
            && self.net.n_rows() <= 32
            && self.randomization != Randomization::None
            && !self.fast()
    }
}

/// [`write_points`] by [`fill_points`] in blocks of 2^16 points: the same
/// values as the stream, filled in parallel.
fn write_wide<W: Write + ?Sized>(req: &PointsRequest, out: &mut W) -> Result<()> {
    let s = req.dims.len().max(1);
    let per_block = ((1usize << 20) / s).max(1) as u64;
    let io = |e| Error::io("writing points", e);
    let mut bytes: Vec<u8> = Vec::new();
    let mut floats: Vec<f64> = Vec::new();
    let mut words: Vec<u64> = Vec::new();
    let mut first = 0u64;
    while first < req.n {
        let count = per_block.min(req.n - first) as usize;
        bytes.clear();
        if req.format == PointFormat::U64 {
            words.resize(count * s, 0);
            fill_points(req, first, &mut words)?;
            for point in words.chunks_exact(s) {
                for (d, &x) in point.iter().enumerate() {
                    if d > 0 {
                        bytes.push(b' ');
                    }
                    text::push_u64(&mut bytes, x);
                }
                bytes.push(b'\n');
            }
        } else {
            floats.resize(count * s, 0.0);
            fill_points(req, first, &mut floats)?;
            if req.format == PointFormat::F64Le {
                for &x in &floats {
                    bytes.extend_from_slice(&x.to_le_bytes());
                }
            } else {
                for point in floats.chunks_exact(s) {
                    for (d, &x) in point.iter().enumerate() {
                        if d > 0 {
                            bytes.push(b' ');
                        }
                        text::push_f64(&mut bytes, x);
                    }
                    bytes.push(b'\n');
                }
            }
        }
        out.write_all(&bytes).map_err(io)?;
        first += count as u64;
    }
    out.flush().map_err(io)
}

/// The base-2 fast path of [`write_points`].
struct FastWrite<'a, 'b, W: Write + ?Sized> {
    req: &'a PointsRequest<'a>,
    key_dims: &'a [usize],
    out: &'b mut W,
}

impl<W: Write + ?Sized> WithScrambler for FastWrite<'_, '_, W> {
    type Output = Result<()>;
    fn run<S: Scrambler>(self) -> Result<()> {
        let req = self.req;
        let table = Net32::for_scrambler::<S>(req.net, req.dims)?.keyed_as(self.key_dims)?;
        let s = req.dims.len().max(1);
        // Blocks of about 2^20 coordinates (4 MiB of f32), filled on the
        // worker threads by a helper thread while this one writes the block
        // before: generation and the write overlap. Three buffers go round
        // between the two threads, so nothing is allocated per block.
        let per_block = ((1usize << 20) / s).max(1) as u64;
        let io = |e| Error::io("writing points", e);
        let (full_tx, full_rx) = std::sync::mpsc::sync_channel::<Result<Vec<u8>>>(2);
        let (empty_tx, empty_rx) = std::sync::mpsc::sync_channel::<Vec<u8>>(3);
        for _ in 0..3 {
            let _ = empty_tx.send(Vec::new());
        }
        std::thread::scope(|scope| {
            // Owned here, so that leaving early (a write error) closes the
            // channels and the helper thread stops instead of waiting.
            let (empty_tx, full_rx) = (empty_tx, full_rx);
            let table = &table;
            scope.spawn(move || {
                let mut scratch = Scratch::default();
                let mut first = 0u64;
                while first < req.n {
                    let Ok(mut bytes) = empty_rx.recv() else {
                        return; // the writer stopped
                    };
                    let count = per_block.min(req.n - first) as usize;
                    let made =
                        encode_block::<S>(table, req, first, count, &mut scratch, &mut bytes);
                    let failed = made.is_err();
                    if full_tx.send(made.map(|()| bytes)).is_err() || failed {
                        return;
                    }
                    first += count as u64;
                }
            });
            for block in full_rx {
                let bytes = block?;
                self.out.write_all(&bytes).map_err(io)?;
                // The generator may have finished: a closed channel is fine.
                let _ = empty_tx.send(bytes);
            }
            self.out.flush().map_err(io)
        })
    }
}

/// Buffers a block's fill reuses.
#[derive(Default)]
struct Scratch {
    words: Vec<u32>,
    floats: Vec<f32>,
}

/// The bytes of points `first .. first + count` in `req.format`.
fn encode_block<S: Scrambler>(
    table: &Net32,
    req: &PointsRequest<'_>,
    first: u64,
    count: usize,
    scratch: &mut Scratch,
    bytes: &mut Vec<u8>,
) -> Result<()> {
    let s = req.dims.len().max(1);
    bytes.clear();
    match req.format {
        PointFormat::F32Le => {
            let floats = &mut scratch.floats;
            floats.resize(count * s, 0.0);
            table.par_fill::<S, f32>(req.order, first, req.seed, floats)?;
            // Sized first, then a plain loop the compiler turns into a copy
            // on little-endian machines.
            bytes.resize(floats.len() * 4, 0);
            for (b, x) in bytes.chunks_exact_mut(4).zip(floats.iter()) {
                b.copy_from_slice(&x.to_le_bytes());
            }
        }
        format => {
            let words = &mut scratch.words;
            words.resize(count * s, 0);
            table.par_fill::<S, u32>(req.order, first, req.seed, words)?;
            for point in words.chunks_exact(s) {
                for (d, &x) in point.iter().enumerate() {
                    if d > 0 && format != PointFormat::F64Le {
                        bytes.push(b' ');
                    }
                    match format {
                        PointFormat::U32 => text::push_u64(bytes, x as u64),
                        PointFormat::U64 => text::push_u64(bytes, (x as u64) << 32),
                        PointFormat::Text => text::push_f64(bytes, Coord::from_u32(x)),
                        _ => bytes.extend_from_slice(&f64::from_u32(x).to_le_bytes()),
                    }
                }
                if format != PointFormat::F64Le {
                    bytes.push(b'\n');
                }
            }
        }
    }
    Ok(())
}

/// A coordinate type [`fill_points`] writes, with the [`PointFormat`] of
/// [`write_points`] whose values it holds bit for bit.
pub trait PointValue: Coord {
    /// The format of the same values.
    const FORMAT: PointFormat;
    /// The value of the fraction `floor(x · 2^64)`.
    fn from_fraction(x: u64) -> Self;
    /// [`from_fraction`](Self::from_fraction) of `hi · 2^32 + lo`.
    #[inline(always)]
    fn from_halves(hi: u32, lo: u32) -> Self {
        Self::from_fraction((hi as u64) << 32 | lo as u64)
    }
    /// The values as `f64`, when they are (for kernels written for them).
    #[doc(hidden)]
    fn as_f64(_values: &mut [Self]) -> Option<&mut [f64]> {
        None
    }
}

impl PointValue for f64 {
    const FORMAT: PointFormat = PointFormat::F64Le;
    #[inline(always)]
    fn from_fraction(x: u64) -> Self {
        fraction_to_f64(x)
    }
    /// Branch-free and exact: `hi` has `b` significant bits, so the top 53
    /// of the fraction are `hi` and the top `53 - 32 - ...` of `lo`: its
    /// low `max(0, b - 21)` bits are dropped, and the sum of the two exact
    /// parts has at most 53 significant bits (so the addition is exact).
    #[inline(always)]
    fn from_halves(hi: u32, lo: u32) -> Self {
        let b = 32 - hi.leading_zeros();
        let kept = lo & (u32::MAX << b.saturating_sub(21));
        hi as f64 * f64::from_bits(0x3df0_0000_0000_0000) // 2^-32
            + kept as f64 * f64::from_bits(0x3bf0_0000_0000_0000) // 2^-64
    }
    fn as_f64(values: &mut [f64]) -> Option<&mut [f64]> {
        Some(values)
    }
}

impl PointValue for f32 {
    const FORMAT: PointFormat = PointFormat::F32Le;
    #[inline(always)]
    fn from_fraction(x: u64) -> Self {
        fraction_to_f32(x)
    }
}

impl PointValue for u32 {
    const FORMAT: PointFormat = PointFormat::U32;
    #[inline(always)]
    fn from_fraction(x: u64) -> Self {
        (x >> 32) as u32
    }
}

impl PointValue for u64 {
    const FORMAT: PointFormat = PointFormat::U64;
    #[inline(always)]
    fn from_fraction(x: u64) -> Self {
        x
    }
}

/// Points per part of a [`fill_points`] off the fast path: each part
/// builds its own stream, started at its first position.
const FILL_PART: u64 = 1 << 14;

/// Write the points at positions `first ..` of what `req` asks for into
/// `out`, point after point (`out.len()` a multiple of the dimensions;
/// `req.n` is not used, the length of `out` says how many): the values
/// [`write_points`] writes in `T`'s format ([`PointValue::FORMAT`];
/// `req.format` is not used), bit for bit — on the same fast path when
/// [`PointsRequest::fast`] holds for that format, and through
/// [`RandomizedStream`] otherwise. Parts of `out` are filled on rayon's
/// current pool with the `parallel` feature.
///
/// # Errors
/// When a dimension does not exist, the key dimensions differ in number
/// from the dimensions, `out` is not a whole number of points, or the
/// positions pass `b^m`.
pub fn fill_points<T: PointValue>(req: &PointsRequest, first: u64, out: &mut [T]) -> Result<()> {
    let req = PointsRequest {
        format: T::FORMAT,
        ..*req
    };
    let key_dims = req.key_dims.unwrap_or(req.dims);
    let s = req.dims.len();
    if key_dims.len() != s {
        return Err(Error::invalid(format!(
            "{} key dimensions for {s} dimensions",
            key_dims.len()
        )));
    }
    if s == 0 || !out.len().is_multiple_of(s) {
        return Err(Error::invalid(format!(
            "a buffer of {} values is not a whole number of {s}-dimensional points",
            out.len()
        )));
    }
    let n = (out.len() / s) as u64;
    if first as u128 + n as u128 > req.net.n_points() {
        return Err(Error::invalid(format!(
            "points {first} to {} requested, but the net has only b^m = {}^{} = {} points",
            first as u128 + n as u128,
            req.net.base(),
            req.net.n_cols(),
            req.net.n_points()
        )));
    }
    if req.fast() {
        return req.randomization.with(FastFill {
            req: &req,
            key_dims,
            first,
            out,
        });
    }
    let out = match req.randomization.with(WideFill {
        req: &req,
        key_dims,
        first,
        out,
    }) {
        Wide::Done(result) => return result,
        Wide::NotHere(out) => out,
    };
    let part = |(p, chunk): (usize, &mut [T])| -> Result<()> {
        let start = first + p as u64 * FILL_PART;
        let count = (chunk.len() / s) as u64;
        let mut stream = RandomizedStream::new_keyed(
            req.net,
            req.dims,
            key_dims,
            start + count,
            req.order,
            req.randomization,
            req.seed,
        )?;
        stream.skip_to(start)?;
        let mut point = vec![0u64; s];
        for values in chunk.chunks_exact_mut(s) {
            stream.next_into(&mut point);
            for (v, &x) in values.iter_mut().zip(&point) {
                *v = T::from_fraction(x);
            }
        }
        Ok(())
    };
    let part_len = FILL_PART as usize * s;
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        out.par_chunks_mut(part_len).enumerate().try_for_each(part)
    }
    #[cfg(not(feature = "parallel"))]
    out.chunks_mut(part_len).enumerate().try_for_each(part)
}

/// The base-2 fast path of [`fill_points`].
struct FastFill<'a, T> {
    req: &'a PointsRequest<'a>,
    key_dims: &'a [usize],
    first: u64,
    out: &'a mut [T],
}

impl<T: PointValue> WithScrambler for FastFill<'_, T> {
    type Output = Result<()>;
    fn run<S: Scrambler>(self) -> Result<()> {
        let req = self.req;
        Net32::for_scrambler::<S>(req.net, req.dims)?
            .keyed_as(self.key_dims)?
            .par_fill::<S, T>(req.order, self.first, req.seed, self.out)
    }
}

/// Whether [`WideFill`] filled the buffer, or hands it back.
enum Wide<'a, T> {
    Done(Result<()>),
    NotHere(&'a mut [T]),
}

/// The 64-digit values of a base-2 net of at most 32 rows under a
/// randomization: from the fast fill's 32-digit values (digits 32..63 of
/// such a net are 0), the scrambler's 64-digit form per coordinate, or
/// for an affine one the two halves of the folded net ([`Halves`]) —
/// what [`RandomizedStream`] computes, from the same fractions, at the
/// speed of the fast path.
struct WideFill<'a, T> {
    req: &'a PointsRequest<'a>,
    key_dims: &'a [usize],
    first: u64,
    out: &'a mut [T],
}

impl<'a, T: PointValue> WithScrambler for WideFill<'a, T> {
    type Output = Wide<'a, T>;
    fn run<S: Scrambler>(self) -> Wide<'a, T> {
        let req = self.req;
        if !req.net.field().is_binary() || req.net.n_rows() > 32 {
            return Wide::NotHere(self.out);
        }
        Wide::Done(wide_fill::<S, T>(req, self.key_dims, self.first, self.out))
    }
}

fn wide_fill<S: Scrambler, T: PointValue>(
    req: &PointsRequest,
    key_dims: &[usize],
    first: u64,
    out: &mut [T],
) -> Result<()> {
    let s = req.dims.len();
    // Parts of 2^12 points: the unscrambled values of one stay in the
    // cache until they are scrambled; each thread reuses its scratch.
    const PART: u64 = 1 << 12;
    let part_len = PART as usize * s;
    let fill = Halves::<S>::new(req, key_dims)?;
    let part = |plain: &mut (Vec<u32>, Vec<u32>), (p, chunk): (usize, &mut [T])| {
        fill.part(req.order, first + p as u64 * PART, plain, chunk)
    };
    thread_local! {
        static PLAIN: std::cell::RefCell<(Vec<u32>, Vec<u32>)> =
            const { std::cell::RefCell::new((Vec::new(), Vec::new())) };
    }
    let run = |c: (usize, &mut [T])| PLAIN.with_borrow_mut(|plain| part(plain, c));
    #[cfg(feature = "parallel")]
    {
        use rayon::prelude::*;
        out.par_chunks_mut(part_len).enumerate().try_for_each(run)
    }
    #[cfg(not(feature = "parallel"))]
    out.chunks_mut(part_len).enumerate().try_for_each(run)
}

/// How [`wide_fill`] makes the 64 digits of each coordinate from 32-digit
/// fast fills.
enum Halves<S: Scrambler> {
    /// A scrambler that is not affine: the net's own 32 digits, then the
    /// scrambler's 64-digit form of each (Owen by its vector kernel).
    Scrambled {
        table: Net32,
        keys: Vec<S::Key>,
        owen: Option<Vec<u64>>,
    },
    /// An affine one (shift, LMS): its matrix spreads the 32 digits of a
    /// column over 64, so the folded net ([`randomize::fold_affine`]) is
    /// two 32-row nets, digits 0..32 and 32..64 of its columns; a fast
    /// fill of each gives the two halves of every value, and the offset
    /// `apply(0)` goes into both.
    Affine {
        hi: Net32,
        lo: Net32,
        offsets: Vec<(u32, u32)>,
    },
}

impl<S: Scrambler> Halves<S> {
    fn new(req: &PointsRequest, key_dims: &[usize]) -> Result<Self> {
        if !S::AFFINE {
            // Owen's keys, for its vectorized kernel.
            let is_owen = std::any::TypeId::of::<S>() == std::any::TypeId::of::<Owen>();
            return Ok(Halves::Scrambled {
                table: Net32::new(req.net, req.dims)?,
                keys: key_dims.iter().map(|&d| S::key(req.seed, d)).collect(),
                owen: is_owen.then(|| key_dims.iter().map(|&d| Owen::key(req.seed, d)).collect()),
            });
        }
        let proj = req.net.select_dims(req.dims)?;
        let (folded, _, offsets) = randomize::fold_affine::<S>(&proj, key_dims, req.seed)?;
        let half = |digits: fn(u64) -> u64| -> Result<DigitalNet> {
            let mats = folded
                .matrices()
                .iter()
                .map(|c| {
                    let cols = c.columns_msb().expect("base 2").iter().map(|&v| digits(v));
                    GenMatrix::from_columns_msb(32, cols.collect())
                })
                .collect::<Result<Vec<_>>>()?;
            DigitalNet::new(mats)
        };
        let all: Vec<usize> = (0..req.dims.len()).collect();
        Ok(Halves::Affine {
            hi: Net32::new(&half(|v| v & 0xffff_ffff_0000_0000)?, &all)?,
            lo: Net32::new(&half(|v| v << 32)?, &all)?,
            offsets: offsets
                .iter()
                .map(|&z| ((z >> 32) as u32, z as u32))
                .collect(),
        })
    }

    /// The values of the points from `start` on into `chunk`, with
    /// `plain` as scratch.
    fn part<T: PointValue>(
        &self,
        order: Order,
        start: u64,
        plain: &mut (Vec<u32>, Vec<u32>),
        chunk: &mut [T],
    ) -> Result<()> {
        let (a, b) = plain;
        a.resize(chunk.len(), 0);
        match self {
            Halves::Scrambled { table, keys, owen } => {
                table.fill::<NoScramble, u32>(order, start, 0, a)?;
                if let Some(keys) = owen {
                    randomize::owen_wide(keys, a, chunk);
                    return Ok(());
                }
                let s = keys.len();
                for (values, xs) in chunk.chunks_exact_mut(s).zip(a.chunks_exact(s)) {
                    for ((v, &x), key) in values.iter_mut().zip(xs).zip(keys) {
                        *v = T::from_fraction(S::apply64(key, (x as u64) << 32));
                    }
                }
            }
            Halves::Affine { hi, lo, offsets } => {
                b.resize(chunk.len(), 0);
                hi.fill::<NoScramble, u32>(order, start, 0, a)?;
                lo.fill::<NoScramble, u32>(order, start, 0, b)?;
                let s = offsets.len();
                for ((values, h), l) in chunk
                    .chunks_exact_mut(s)
                    .zip(a.chunks_exact(s))
                    .zip(b.chunks_exact(s))
                {
                    for (((v, &h), &l), &(oh, ol)) in values.iter_mut().zip(h).zip(l).zip(offsets) {
                        *v = T::from_halves(h ^ oh, l ^ ol);
                    }
                }
            }
        }
        Ok(())
    }
}

/// [`write_points`] with no randomization and keys by `dims`.
///
/// # Errors
/// As [`write_points`].
pub fn write_plain_points<W: Write + ?Sized>(
    net: &DigitalNet,
    dims: &[usize],
    n: u64,
    order: Order,
    format: PointFormat,
    out: &mut W,
) -> Result<()> {
    write_points(
        &PointsRequest {
            net,
            dims,
            key_dims: None,
            n,
            order,
            randomization: Randomization::None,
            seed: 0,
            format,
        },
        out,
    )
}
