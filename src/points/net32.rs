//! The sampler a renderer embeds: a base-2 net's first 32 digits, for
//! random access (`sample(index, dim, seed)`, one or four dimensions at a
//! time) and for fast fills of index ranges, with any [`Scrambler`].

use super::Order;
use super::convert::u32_to_f32;
use super::randomize::{Scrambler, dim_salt, salted_hash, salted_hashes};
use crate::error::{Error, Result};
use crate::net::DigitalNet;

/// Points in a fill: from the 32-digit value `floor(x · 2^32)`.
pub trait Coord: Copy + Default + Send + Sync {
    /// The coordinate of the 32-digit value `x`.
    fn from_u32(x: u32) -> Self;
}

impl Coord for u32 {
    #[inline(always)]
    fn from_u32(x: u32) -> Self {
        x
    }
}

impl Coord for f32 {
    /// The largest `f32` not above `x · 2^-32` (so below 1.0).
    #[inline(always)]
    fn from_u32(x: u32) -> Self {
        u32_to_f32(x)
    }
}

impl Coord for u64 {
    /// `floor(x · 2^64)` of the 32-digit value: `x · 2^32`.
    #[inline(always)]
    fn from_u32(x: u32) -> Self {
        (x as u64) << 32
    }
}

impl Coord for f64 {
    /// `x · 2^-32` exactly.
    #[inline(always)]
    fn from_u32(x: u32) -> Self {
        x as f64 * f64::from_bits(0x3df0_0000_0000_0000) // 2^-32
    }
}

/// A base-2 digital net prepared for random access and fills.
///
/// **Layout.** Every coordinate has 32 digits, stored as pbrt stores its
/// Sobol' matrices: digit 0 (the b^-1 digit, row 0 of the generator matrix)
/// in bit 31 of a `u32`, so the `u32` is `floor(x · 2^32)`; a net with
/// fewer rows has zeros below them, one with more is cut to 32.
///
/// **Limits.** Index `i` of any point of the net, `0 <= i < 2^m` (m up to
/// 64, so indices are `u64`); dimension `j < n_dims()`, which is the j-th
/// of the dimensions the table was built with. Memory: 4 KiB per group of
/// four dimensions per 8 columns (a 16-dimension, m = 32 table: 64 KiB).
///
/// **Seeds.** `seed` selects the randomization; dimension j is scrambled
/// with the key [`Scrambler::key`]`(seed, d)` for `d` the net's own number
/// of that dimension, so a table of a few dimensions gives the same
/// coordinates as a table of the whole net. The same seed always gives the
/// same points; a renderer passes a per-pixel seed to decorrelate pixels.
///
/// **Cost.** `sample_u32` walks one table lookup per 8 bits of the index
/// (an index below 2^16 costs two) and then the scrambler; the fills spend
/// one XOR per coordinate and point plus the scrambler, and fold an affine
/// scrambler (shift, LMS) into the columns so they cost nothing more. A
/// renderer that draws a pixel's keys once ([`keys_4d`](Self::keys_4d))
/// and samples with [`sample_4d_f32_keyed`](Self::sample_4d_f32_keyed)
/// skips the key hash per call, the fastest way (figures in
/// BENCHMARKS.md).
#[derive(Clone, Debug)]
pub struct Net32 {
    n_dims: usize,
    n_cols: usize,
    n_bytes: usize,
    reversed: bool,
    dims: Vec<usize>,
    /// [`dim_salt`] of each key dimension, padded to whole groups of four
    /// (lane l past the last dimension salted as dimension `usize::MAX - l`),
    /// so a key drawn per call is one hash.
    salts: Vec<u64>,
    /// Byte tables, `[(group * n_bytes + byte) * 256 + v][lane]`: the XOR
    /// of the columns `8 * byte + bit` for the bits of v, of dimension
    /// `4 * group + lane` (stored orientation).
    tables: Vec<[u32; 4]>,
    /// Columns `[c * n_dims + j]` in the normal orientation.
    cols: Vec<u32>,
}

/// The salts of key dimensions `dims`, padded to whole groups of four (see
/// [`Net32::keys_4d`]).
fn salts(dims: &[usize]) -> Vec<u64> {
    let padded = dims.len().div_ceil(4) * 4;
    (0..padded)
        .map(|j| dim_salt(dims.get(j).copied().unwrap_or(usize::MAX - j % 4)))
        .collect()
}

impl Net32 {
    /// The table of dimensions `dims` of `net` (their order), digits in the
    /// normal orientation: the fastest for [`NoScramble`](super::NoScramble),
    /// shifts, LMS and rotation.
    ///
    /// # Errors
    /// When the base is not 2 or a dimension does not exist.
    pub fn new(net: &DigitalNet, dims: &[usize]) -> Result<Self> {
        Self::build(net, dims, false)
    }

    /// Like [`new`](Self::new), laid out for scrambler `S`: for
    /// [`Owen`](super::Owen) the columns are stored digit-reversed, which
    /// saves one bit reversal per coordinate. Any scrambler still works on
    /// any table.
    ///
    /// # Errors
    /// As [`new`](Self::new).
    pub fn for_scrambler<S: Scrambler>(net: &DigitalNet, dims: &[usize]) -> Result<Self> {
        Self::build(net, dims, S::REVERSED_INPUT)
    }

    fn build(net: &DigitalNet, dims: &[usize], reversed: bool) -> Result<Self> {
        if !net.field().is_binary() {
            return Err(Error::invalid(format!(
                "random access and fast fills are for base 2; this net is in base {}",
                net.base()
            )));
        }
        let proj = net.select_dims(dims)?;
        let (s, m) = (proj.n_dims(), proj.n_cols());
        let mut cols = vec![0u32; s * m];
        for (j, c) in proj.matrices().iter().enumerate() {
            for (col, &v) in c.columns_msb().expect("base 2").iter().enumerate() {
                cols[col * s + j] = (v >> 32) as u32;
            }
        }
        let n_bytes = m.div_ceil(8);
        let groups = s.div_ceil(4);
        let mut tables = vec![[0u32; 4]; groups * n_bytes * 256];
        for j in 0..s {
            let (g, lane) = (j / 4, j % 4);
            for byte in 0..n_bytes {
                let t = &mut tables[(g * n_bytes + byte) * 256..(g * n_bytes + byte + 1) * 256];
                for v in 1..256usize {
                    // v = low bit + the rest, already computed.
                    let bit = v.trailing_zeros() as usize;
                    let col = 8 * byte + bit;
                    let c = if col < m { cols[col * s + j] } else { 0 };
                    let c = if reversed { c.reverse_bits() } else { c };
                    t[v][lane] = t[v & (v - 1)][lane] ^ c;
                }
            }
        }
        Ok(Net32 {
            n_dims: s,
            n_cols: m,
            n_bytes,
            reversed,
            dims: dims.to_vec(),
            salts: salts(dims),
            tables,
            cols,
        })
    }

    /// The same table with dimension j keyed as `numbers[j]` (when the net
    /// it was built from is a selection of a larger one: the numbers there).
    ///
    /// # Errors
    /// When `numbers` is not one number per dimension.
    pub fn keyed_as(mut self, numbers: &[usize]) -> Result<Self> {
        if numbers.len() != self.n_dims {
            return Err(Error::invalid(format!(
                "{} key dimensions for {} dimensions",
                numbers.len(),
                self.n_dims
            )));
        }
        self.dims = numbers.to_vec();
        self.salts = salts(numbers);
        Ok(self)
    }

    /// Dimensions.
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    /// Columns m: the table holds `2^m` points.
    pub fn n_cols(&self) -> usize {
        self.n_cols
    }

    /// The net's number of each dimension (what keys are drawn for).
    pub fn dims(&self) -> &[usize] {
        &self.dims
    }

    #[inline(always)]
    fn check_index(&self, index: u64) {
        assert!(
            self.n_cols >= 64 || index >> self.n_cols == 0,
            "index {index} is not below 2^{}",
            self.n_cols
        );
    }

    #[inline(always)]
    fn check_group(&self, group: usize) {
        assert!(
            4 * group < self.n_dims,
            "group {group} of {} dimensions",
            self.n_dims
        );
    }

    /// The unscrambled coordinate in the stored orientation.
    #[inline(always)]
    fn raw(&self, index: u64, dim: usize) -> u32 {
        let mut t = (dim / 4) * self.n_bytes * 256;
        let lane = dim % 4;
        let mut y = 0;
        let mut i = index;
        while i != 0 {
            y ^= self.tables[t + (i & 255) as usize][lane];
            i >>= 8;
            t += 256;
        }
        y
    }

    /// Four unscrambled coordinates in the stored orientation.
    #[inline(always)]
    fn raw4(&self, index: u64, group: usize) -> [u32; 4] {
        let mut t = group * self.n_bytes * 256;
        let mut y = [0u32; 4];
        let mut i = index;
        while i != 0 {
            let e = &self.tables[t + (i & 255) as usize];
            for l in 0..4 {
                y[l] ^= e[l];
            }
            i >>= 8;
            t += 256;
        }
        y
    }

    /// The key of dimension `dim` (of this table) under `seed`: what the
    /// `_keyed` samplers take, to draw it once for many samples.
    ///
    /// # Panics
    /// When `dim >= n_dims()`.
    #[inline]
    pub fn key<S: Scrambler>(&self, seed: u64, dim: usize) -> S::Key {
        assert!(dim < self.n_dims, "dimension {dim} of {}", self.n_dims);
        S::key_of_hash(salted_hash(seed, self.salts[dim]))
    }

    /// Coordinate `dim` of point `index`, scrambled by `S` with `seed`, as
    /// the 32-digit integer `floor(x · 2^32)`. No allocation.
    ///
    /// # Panics
    /// When `dim >= n_dims()` or `index >= 2^m`.
    #[inline]
    pub fn sample_u32<S: Scrambler>(&self, index: u64, dim: usize, seed: u64) -> u32 {
        self.sample_u32_keyed::<S>(index, dim, &self.key::<S>(seed, dim))
    }

    /// [`sample_u32`](Self::sample_u32) with the key drawn beforehand by
    /// [`key`](Self::key).
    ///
    /// # Panics
    /// When `dim >= n_dims()` or `index >= 2^m`.
    #[inline]
    pub fn sample_u32_keyed<S: Scrambler>(&self, index: u64, dim: usize, key: &S::Key) -> u32 {
        assert!(dim < self.n_dims, "dimension {dim} of {}", self.n_dims);
        self.check_index(index);
        let y = self.raw(index, dim);
        if S::REVERSED_INPUT == self.reversed {
            S::apply32(key, y)
        } else {
            S::apply32(key, y.reverse_bits())
        }
    }

    /// [`sample_u32`](Self::sample_u32) as an `f32` in `[0, 1)`: the
    /// largest `f32` not above the 32-digit value.
    ///
    /// # Panics
    /// As [`sample_u32`](Self::sample_u32).
    #[inline]
    pub fn sample_f32<S: Scrambler>(&self, index: u64, dim: usize, seed: u64) -> f32 {
        u32_to_f32(self.sample_u32::<S>(index, dim, seed))
    }

    /// Dimensions `4 * group .. 4 * group + 4` of point `index` at once (a
    /// renderer's pixel, lens or light sample), scrambled by `S` with
    /// `seed`. Lanes past the last dimension hold a scrambled zero.
    ///
    /// # Panics
    /// When `4 * group >= n_dims()` or `index >= 2^m`.
    #[inline]
    pub fn sample_4d_u32<S: Scrambler>(&self, index: u64, group: usize, seed: u64) -> [u32; 4] {
        S::apply32_x4_salted(seed, self.salts4(group), self.input4::<S>(index, group))
    }

    /// The keys of dimensions `4 * group .. 4 * group + 4` under `seed`:
    /// what the `_4d_keyed` samplers take, to draw them once per pixel
    /// rather than once per sample.
    ///
    /// # Panics
    /// When `4 * group >= n_dims()`.
    #[inline(always)]
    pub fn keys_4d<S: Scrambler>(&self, seed: u64, group: usize) -> [S::Key; 4] {
        salted_hashes(seed, self.salts4(group)).map(S::key_of_hash)
    }

    /// The salts of group `group`'s four lanes, the group checked.
    #[inline(always)]
    fn salts4(&self, group: usize) -> &[u64; 4] {
        self.check_group(group);
        self.salts[4 * group..4 * group + 4]
            .try_into()
            .expect("four lanes")
    }

    /// [`sample_4d_u32`](Self::sample_4d_u32) with the keys drawn
    /// beforehand by [`keys_4d`](Self::keys_4d) for the same `group`.
    ///
    /// # Panics
    /// When `4 * group >= n_dims()` or `index >= 2^m`.
    #[inline]
    pub fn sample_4d_u32_keyed<S: Scrambler>(
        &self,
        index: u64,
        group: usize,
        keys: &[S::Key; 4],
    ) -> [u32; 4] {
        S::apply32_x4(keys, self.input4::<S>(index, group))
    }

    /// The four unscrambled values of a group as `S` takes them, index and
    /// group checked.
    #[inline(always)]
    fn input4<S: Scrambler>(&self, index: u64, group: usize) -> [u32; 4] {
        self.check_group(group);
        self.check_index(index);
        let y = self.raw4(index, group);
        if S::REVERSED_INPUT == self.reversed {
            y
        } else {
            y.map(u32::reverse_bits)
        }
    }

    /// [`sample_4d_u32_keyed`](Self::sample_4d_u32_keyed) as `f32` values
    /// in `[0, 1)`.
    ///
    /// # Panics
    /// As [`sample_4d_u32_keyed`](Self::sample_4d_u32_keyed).
    #[inline]
    pub fn sample_4d_f32_keyed<S: Scrambler>(
        &self,
        index: u64,
        group: usize,
        keys: &[S::Key; 4],
    ) -> [f32; 4] {
        S::apply32_x4_f32(keys, self.input4::<S>(index, group))
    }

    /// [`sample_4d_u32`](Self::sample_4d_u32) as `f32` values in `[0, 1)`.
    ///
    /// # Panics
    /// As [`sample_4d_u32`](Self::sample_4d_u32).
    #[inline]
    pub fn sample_4d_f32<S: Scrambler>(&self, index: u64, group: usize, seed: u64) -> [f32; 4] {
        S::apply32_x4_f32_salted(seed, self.salts4(group), self.input4::<S>(index, group))
    }

    /// Fill `out` with the points at positions `first .. first + n` of
    /// `order` (n = `out.len() / n_dims()`), point after point, scrambled
    /// by `S` with `seed`: `u32`, `f32` or `f64` coordinates
    /// ([`Coord`]). In Gray-code order position p holds the point of index
    /// `p ^ (p >> 1)`.
    ///
    /// An `out` of 8 MiB or more is written on x86-64 with non-temporal
    /// stores (it is not left in the caches: read it back in order, or
    /// fill it in smaller parts when it is used at once).
    ///
    /// # Errors
    /// When `out.len()` is not a multiple of `n_dims()` or the positions
    /// pass `2^m`.
    pub fn fill<S: Scrambler, T: Coord>(
        &self,
        order: Order,
        first: u64,
        seed: u64,
        out: &mut [T],
    ) -> Result<()> {
        self.check_fill(first, out.len())?;
        let prep = self.prepare::<S>(order, seed);
        self.fill_range::<S, T>(&prep, first, out, Kernel::Auto);
        Ok(())
    }

    /// [`fill`](Self::fill) on the worker threads of the current rayon pool
    /// (with the `parallel` feature; otherwise the same as `fill`), over
    /// blocks of 2^14 points; the output is the same.
    ///
    /// # Errors
    /// As [`fill`](Self::fill).
    pub fn par_fill<S: Scrambler, T: Coord>(
        &self,
        order: Order,
        first: u64,
        seed: u64,
        out: &mut [T],
    ) -> Result<()> {
        self.check_fill(first, out.len())?;
        let prep = self.prepare::<S>(order, seed);
        let block = (1usize << 14) * self.n_dims;
        let run = |(b, chunk): (usize, &mut [T])| {
            let start = first + (b * (1 << 14)) as u64;
            self.fill_range::<S, T>(&prep, start, chunk, Kernel::Auto);
        };
        #[cfg(feature = "parallel")]
        {
            use rayon::prelude::*;
            out.par_chunks_mut(block).enumerate().for_each(run);
        }
        #[cfg(not(feature = "parallel"))]
        out.chunks_mut(block).enumerate().for_each(run);
        Ok(())
    }

    /// [`fill`](Self::fill) of `u32` values.
    ///
    /// # Errors
    /// As [`fill`](Self::fill).
    pub fn fill_u32<S: Scrambler>(
        &self,
        order: Order,
        first: u64,
        seed: u64,
        out: &mut [u32],
    ) -> Result<()> {
        self.fill::<S, u32>(order, first, seed, out)
    }

    /// [`fill`](Self::fill) of `f32` values in `[0, 1)`.
    ///
    /// # Errors
    /// As [`fill`](Self::fill).
    pub fn fill_f32<S: Scrambler>(
        &self,
        order: Order,
        first: u64,
        seed: u64,
        out: &mut [f32],
    ) -> Result<()> {
        self.fill::<S, f32>(order, first, seed, out)
    }

    /// [`fill`](Self::fill) of `f64` values in `[0, 1)` (32 digits each).
    ///
    /// # Errors
    /// As [`fill`](Self::fill).
    pub fn fill_f64<S: Scrambler>(
        &self,
        order: Order,
        first: u64,
        seed: u64,
        out: &mut [f64],
    ) -> Result<()> {
        self.fill::<S, f64>(order, first, seed, out)
    }

    fn check_fill(&self, first: u64, len: usize) -> Result<()> {
        if self.n_dims == 0 || !len.is_multiple_of(self.n_dims) {
            return Err(Error::invalid(format!(
                "a buffer of {len} values is not a whole number of {}-dimensional points",
                self.n_dims
            )));
        }
        let n = (len / self.n_dims) as u128;
        if first as u128 + n > 1u128 << self.n_cols {
            return Err(Error::invalid(format!(
                "points {first} to {} requested, but the net has 2^{} points",
                first as u128 + n,
                self.n_cols
            )));
        }
        Ok(())
    }

    /// The per-step change of the state, `[k * n_dims + j]`, where step
    /// k = trailing zeros of the position (and a last row of zeros): Gray
    /// order changes column k,
    /// natural order columns 0..=k. Affine scramblers are folded in (the
    /// state is then the scrambled value); others leave the state in the
    /// stored orientation.
    fn deltas<S: Scrambler>(&self, order: Order, keys: &[S::Key]) -> Vec<u32> {
        let s = self.n_dims;
        // One more row, of zeros: the step to the first position.
        let mut d = vec![0u32; (self.n_cols + 1) * s];
        for k in 0..self.n_cols {
            for j in 0..s {
                let c = self.cols[k * s + j];
                let c = if S::AFFINE {
                    S::apply32(&keys[j], c) ^ S::apply32(&keys[j], 0)
                } else if self.reversed {
                    c.reverse_bits()
                } else {
                    c
                };
                d[k * s + j] = match order {
                    Order::Gray => c,
                    Order::Natural if k > 0 => d[(k - 1) * s + j] ^ c,
                    Order::Natural => c,
                };
            }
        }
        d
    }

    /// [`fill`](Self::fill) with the portable kernel only (no run-time
    /// choice of vector instructions): for tests that both kernels agree.
    #[doc(hidden)]
    pub fn fill_portable<S: Scrambler, T: Coord>(
        &self,
        order: Order,
        first: u64,
        seed: u64,
        out: &mut [T],
    ) -> Result<()> {
        self.check_fill(first, out.len())?;
        let prep = self.prepare::<S>(order, seed);
        self.fill_range::<S, T>(&prep, first, out, Kernel::Portable);
        Ok(())
    }

    /// What every block of a fill shares.
    fn prepare<S: Scrambler>(&self, order: Order, seed: u64) -> Prepared<S> {
        let keys: Vec<S::Key> = (0..self.n_dims).map(|j| self.key::<S>(seed, j)).collect();
        let deltas = self.deltas::<S>(order, &keys);
        Prepared {
            order,
            block: S::block(&keys),
            keys,
            deltas,
        }
    }

    /// The fill of positions `first ..` into `out` (checked by the caller).
    fn fill_range<S: Scrambler, T: Coord>(
        &self,
        prep: &Prepared<S>,
        first: u64,
        out: &mut [T],
        kernel: Kernel,
    ) {
        let s = self.n_dims;
        if out.is_empty() {
            return;
        }
        let index = match prep.order {
            Order::Gray => first ^ (first >> 1),
            Order::Natural => first,
        };
        let mut state: Vec<u32> = (0..s)
            .map(|j| {
                let y = self.raw(index, j);
                if S::AFFINE {
                    let normal = if self.reversed { y.reverse_bits() } else { y };
                    S::apply32(&prep.keys[j], normal)
                } else {
                    y
                }
            })
            .collect();
        let flip = !S::AFFINE && S::REVERSED_INPUT != self.reversed;
        let job = Job { prep, first, flip };
        #[cfg(target_arch = "x86_64")]
        if kernel == Kernel::Auto && std::is_x86_feature_detected!("avx2") {
            // SAFETY: the CPU has AVX2 (checked just above), all the
            // function needs; it is the portable kernel compiled for it.
            unsafe { job.run_avx2(&mut state, out) };
            return;
        }
        let _ = kernel;
        job.run(&mut state, out);
    }
}

/// `state ^= delta`, then `out = state` converted, eight lanes at a time:
/// fixed-width loops the compiler turns into vector code for any number of
/// dims (and, unlike a plain copy, does not turn into a call to `memcpy`
/// per point).
#[inline(always)]
fn step_into<T: Coord>(state: &mut [u32], delta: &[u32], out: &mut [T]) {
    let mut s8 = state.chunks_exact_mut(8);
    let mut d8 = delta.chunks_exact(8);
    let mut o8 = out.chunks_exact_mut(8);
    for ((a, b), o) in (&mut s8).zip(&mut d8).zip(&mut o8) {
        // Loaded into a local first, so that the stores cannot alias the
        // loads and the eight lanes go as one vector.
        let v: [u32; 8] = std::array::from_fn(|l| a[l] ^ b[l]);
        a.copy_from_slice(&v);
        for l in 0..8 {
            o[l] = T::from_u32(v[l]);
        }
    }
    let rest = s8.into_remainder().iter_mut().zip(d8.remainder());
    for ((a, b), o) in rest.zip(o8.into_remainder()) {
        *a ^= *b;
        *o = T::from_u32(*a);
    }
}

/// `out = xs` converted, eight lanes at a time (no call to `memcpy` per
/// point).
#[inline(always)]
fn convert_into<T: Coord>(out: &mut [T], xs: &[u32]) {
    let mut o8 = out.chunks_exact_mut(8);
    let mut x8 = xs.chunks_exact(8);
    for (o, x) in (&mut o8).zip(&mut x8) {
        // Into a local first (as in step_into): the eight lanes go as one
        // vector.
        let v: [T; 8] = std::array::from_fn(|l| T::from_u32(x[l]));
        o.copy_from_slice(&v);
    }
    for (o, &x) in o8.into_remainder().iter_mut().zip(x8.remainder()) {
        *o = T::from_u32(x);
    }
}

/// Outputs of at least this many bytes are written with non-temporal
/// stores: they go past the caches (no read of each line before it is
/// written), which a buffer this large would leave anyway.
pub(crate) const STREAM_BYTES: usize = 8 << 20;

fn streams<T>(out: &[T]) -> bool {
    cfg!(target_arch = "x86_64") && std::mem::size_of_val(out) >= STREAM_BYTES
}

/// Whether a streamed fill can write its points straight from the walk
/// ([`step_stream`]): `out` 16-byte aligned and the dimensions a multiple
/// of four, so that every four lanes of every point start on 16 bytes.
/// Otherwise the points go through a block in cache and [`stream_copy`]
/// (measured: 5.1–5.7 ms for 64 MiB of u32, against 3.1–3.5 ms for the
/// stores alone).
fn streams_direct<T>(out: &[T], n_dims: usize) -> bool {
    cfg!(target_arch = "x86_64")
        && (out.as_ptr() as usize).is_multiple_of(16)
        && n_dims.is_multiple_of(4)
}

/// [`step_into`] with the point written by non-temporal stores, four
/// lanes at a time.
///
/// # Panics
/// When `out` is not 16-byte aligned or the lanes are not a multiple of
/// four ([`streams_direct`] says when they are).
#[inline(always)]
fn step_stream<T: Coord>(state: &mut [u32], delta: &[u32], out: &mut [T]) {
    assert!((out.as_ptr() as usize).is_multiple_of(16) && out.len().is_multiple_of(4));
    let lanes = state.chunks_exact_mut(4).zip(delta.chunks_exact(4));
    for ((a, b), o) in lanes.zip(out.chunks_exact_mut(4)) {
        let v: [u32; 4] = std::array::from_fn(|l| a[l] ^ b[l]);
        a.copy_from_slice(&v);
        let c: [T; 4] = v.map(T::from_u32);
        #[cfg(target_arch = "x86_64")]
        // SAFETY: `o` and `c` hold the n bytes of four T (n = 16 or 32, a
        // multiple of 16); `o` starts 16-byte aligned (out is aligned,
        // asserted above, and o starts a multiple of four T into it); T
        // is Copy, so its bytes may be copied as they are.
        unsafe {
            stream_aligned(
                o.as_mut_ptr().cast(),
                c.as_ptr().cast(),
                std::mem::size_of::<[T; 4]>(),
            )
        };
        #[cfg(not(target_arch = "x86_64"))]
        o.copy_from_slice(&c);
    }
}

/// `dst = src`, the 16-byte-aligned middle with non-temporal stores
/// (x86-64; a plain copy elsewhere). [`stream_fence`] orders them before
/// any later store.
#[inline(always)]
fn stream_copy<T: Copy>(dst: &mut [T], src: &[T]) {
    assert_eq!(dst.len(), src.len());
    #[cfg(target_arch = "x86_64")]
    {
        let n = std::mem::size_of_val(dst);
        let d = dst.as_mut_ptr().cast::<u8>();
        let s = src.as_ptr().cast::<u8>();
        let head = ((d as usize).wrapping_neg() & 15).min(n);
        // SAFETY: both slices hold n bytes and do not overlap (one is
        // borrowed mutably); every access below is within 0..n; SSE2 is
        // part of x86-64; T is Copy, so its bytes may be copied as they are.
        unsafe {
            std::ptr::copy_nonoverlapping(s, d, head);
            let middle = (n - head) & !15;
            stream_aligned(d.add(head), s.add(head), middle);
            let i = head + middle;
            std::ptr::copy_nonoverlapping(s.add(i), d.add(i), n - i);
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    dst.copy_from_slice(src);
}

/// Copy `n` bytes (a multiple of 16) from `s` to `d` with non-temporal
/// 16-byte stores.
///
/// # Safety
/// `d` must be 16-byte aligned, both must hold `n` bytes, and they must
/// not overlap.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn stream_aligned(d: *mut u8, s: *const u8, n: usize) {
    use std::arch::x86_64::{__m128i, _mm_loadu_si128, _mm_stream_si128};
    for i in (0..n).step_by(16) {
        // SAFETY: i + 16 <= n, within both (the caller's guarantee); d + i
        // is 16-byte aligned; SSE2 is part of x86-64.
        unsafe {
            let v = _mm_loadu_si128(s.add(i).cast::<__m128i>());
            _mm_stream_si128(d.add(i).cast::<__m128i>(), v);
        }
    }
}

/// Order the non-temporal stores of [`stream_copy`] before later stores.
#[inline(always)]
fn stream_fence() {
    #[cfg(target_arch = "x86_64")]
    // SAFETY: SSE is part of x86-64.
    unsafe {
        std::arch::x86_64::_mm_sfence()
    };
}

/// Which fill kernel.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Kernel {
    /// The vector instructions the CPU has (x86-64: AVX2 when present).
    Auto,
    /// Plain code for the build target.
    Portable,
}

/// Keys, their vector layout and the state changes of one fill.
struct Prepared<S: Scrambler> {
    order: Order,
    keys: Vec<S::Key>,
    block: S::Block,
    deltas: Vec<u32>,
}

/// One range of a fill.
struct Job<'a, S: Scrambler> {
    prep: &'a Prepared<S>,
    first: u64,
    /// Reverse the state's digits before scrambling (table and scrambler
    /// orientations differ).
    flip: bool,
}

impl<S: Scrambler> Job<'_, S> {
    /// Affine scramblers (folded into the state): one pass. Others: blocks
    /// of about 4096 values, states made by XOR, then scrambled, then
    /// converted, each a simple loop over a block that stays in cache. An
    /// output of [`STREAM_BYTES`] or more is made block by block in cache
    /// and streamed out (affine scramblers too). Kept as separate loops:
    /// one loop for both kinds measured 1.2–1.7x slower (one run).
    #[inline(always)]
    fn run<T: Coord>(&self, state: &mut [u32], out: &mut [T]) {
        if S::AFFINE && !streams(out) {
            // The state is the scrambled point: one pass, straight out.
            self.walk(state, self.first, out);
            return;
        }
        if S::AFFINE && streams_direct(out, state.len()) {
            // Straight from the walk with non-temporal stores.
            self.walk_with(state, self.first, out, step_stream);
            stream_fence();
            return;
        }
        if S::AFFINE {
            // The same into a block in cache, then streamed out.
            let s = state.len();
            let per_block = (4096 / s).max(1);
            let mut block = vec![T::default(); per_block * s];
            for (b, chunk) in out.chunks_mut(per_block * s).enumerate() {
                let values = &mut block[..chunk.len()];
                self.walk(state, self.first + (b * per_block) as u64, values);
                stream_copy(chunk, values);
            }
            stream_fence();
            return;
        }
        let s = state.len();
        let per_block = (4096 / s).max(1);
        let mut scratch = vec![0u32; per_block * s];
        let stream = streams(out);
        let mut converted: Vec<T> = if stream {
            vec![T::default(); per_block * s]
        } else {
            Vec::new()
        };
        for (b, chunk) in out.chunks_mut(per_block * s).enumerate() {
            let values = &mut scratch[..chunk.len()];
            self.walk(state, self.first + (b * per_block) as u64, values);
            if self.flip {
                for x in values.iter_mut() {
                    *x = x.reverse_bits();
                }
            }
            S::apply32_points(&self.prep.block, values);
            if stream {
                let c = &mut converted[..chunk.len()];
                convert_into(c, values);
                stream_copy(chunk, c);
            } else {
                convert_into(chunk, values);
            }
        }
        if stream {
            stream_fence();
        }
    }

    /// The states of positions `from ..` into `out`, point after point,
    /// stepping `state` along.
    #[inline(always)]
    fn walk<T: Coord>(&self, state: &mut [u32], from: u64, out: &mut [T]) {
        self.walk_with(state, from, out, step_into)
    }

    /// [`walk`](Self::walk) with `step` writing each point.
    #[inline(always)]
    fn walk_with<T: Coord>(
        &self,
        state: &mut [u32],
        from: u64,
        out: &mut [T],
        step: impl Fn(&mut [u32], &[u32], &mut [T]),
    ) {
        let s = state.len();
        let deltas = &self.prep.deltas;
        let zero_row = deltas.len() / s - 1;
        for (pos, p) in (from..).zip(out.chunks_exact_mut(s)) {
            // The fill's first position keeps the state (the zero row).
            let k = if pos == self.first {
                zero_row
            } else {
                pos.trailing_zeros() as usize
            };
            step(state, &deltas[k * s..(k + 1) * s], p);
        }
    }

    /// [`run`](Self::run) compiled with AVX2.
    ///
    /// # Safety
    /// The CPU must support AVX2.
    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2")]
    unsafe fn run_avx2<T: Coord>(&self, state: &mut [u32], out: &mut [T]) {
        self.run(state, out)
    }
}
