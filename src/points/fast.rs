//! The base-2 Gray-code fast path: 32-bit columns laid out dimension-minor,
//! one XOR per coordinate per point, written straight into a buffer.

use super::convert::u32_to_f32;
use crate::error::{Error, Result};
use crate::net::DigitalNet;

/// Base-2 columns truncated to their top 32 bits (rows 0..32), laid out
/// `cols[c * n_dims + d]`, for filling buffers in Gray-code order.
///
/// Each `u32` written is `floor(x · 2^32)` exactly; each `f32` is the
/// largest `f32` not above that integer times `2^-32` (so the exact
/// truncated digit expansion when r <= 32, and below 1.0 always).
#[derive(Clone, Debug)]
pub struct GrayTable32 {
    n_dims: usize,
    n_cols: usize,
    cols: Vec<u32>,
}

impl GrayTable32 {
    /// The table of the projection of `net` on `dims`.
    ///
    /// # Errors
    /// When the base is not 2 or a dimension does not exist.
    pub fn new(net: &DigitalNet, dims: &[usize]) -> Result<Self> {
        if !net.field().is_binary() {
            return Err(Error::invalid("the 32-bit Gray-code path is for base 2"));
        }
        let proj = net.select_dims(dims)?;
        let (s, m) = (proj.n_dims(), proj.n_cols());
        let mut cols = vec![0u32; s * m];
        for (d, c) in proj.matrices().iter().enumerate() {
            for (col, &v) in c.columns_msb().expect("base 2").iter().enumerate() {
                cols[col * s + d] = (v >> 32) as u32;
            }
        }
        Ok(GrayTable32 {
            n_dims: s,
            n_cols: m,
            cols,
        })
    }

    /// Coordinates per point.
    pub fn n_dims(&self) -> usize {
        self.n_dims
    }

    fn check_len(&self, len: usize) -> usize {
        assert!(
            self.n_dims > 0 && len % self.n_dims == 0,
            "buffer length must be a multiple of n_dims"
        );
        let n = len / self.n_dims;
        assert!(
            self.n_cols >= 64 || (n as u64) <= 1u64 << self.n_cols,
            "more points than the net has"
        );
        n
    }

    /// Fill `out` with the first `out.len() / n_dims` points in Gray-code
    /// order, point after point.
    ///
    /// # Panics
    /// When `out.len()` is not a multiple of `n_dims` or asks for more than
    /// `2^m` points.
    pub fn fill_u32(&self, out: &mut [u32]) {
        let n = self.check_len(out.len());
        let s = self.n_dims;
        if n == 0 {
            return;
        }
        out[..s].fill(0);
        for i in 1..n {
            let j = i.trailing_zeros() as usize;
            let col = &self.cols[j * s..(j + 1) * s];
            let (done, rest) = out.split_at_mut(i * s);
            let prev = &done[(i - 1) * s..];
            for ((o, &p), &c) in rest[..s].iter_mut().zip(prev).zip(col) {
                *o = p ^ c;
            }
        }
    }

    /// Like [`fill_u32`](Self::fill_u32), as `f32` values in `[0, 1)`.
    ///
    /// # Panics
    /// As [`fill_u32`](Self::fill_u32).
    pub fn fill_f32(&self, out: &mut [f32]) {
        let n = self.check_len(out.len());
        let s = self.n_dims;
        let mut state = vec![0u32; s];
        for (i, point) in out.chunks_exact_mut(s).enumerate().take(n) {
            if i > 0 {
                let j = i.trailing_zeros() as usize;
                for (x, &c) in state.iter_mut().zip(&self.cols[j * s..(j + 1) * s]) {
                    *x ^= c;
                }
            }
            for (o, &x) in point.iter_mut().zip(&state) {
                *o = u32_to_f32(x);
            }
        }
    }
}
