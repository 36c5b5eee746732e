//! The Walsh figure: a net's scrambled-integration variance on a model
//! integrand, per projection order and prefix size.
//!
//! t-values say whether every elementary interval of a shape holds its
//! share of points; they do not say how much the failures cost. The Walsh
//! figure weighs them. A digital net integrates the Walsh function
//! `wal_h` exactly unless `h` lies in its dual net `D* = {h : Σ_j C_jᵀ
//! η(h_j) = 0}` (η the base-b digits of h_j, digit r meeting row r of
//! `C_j`). For an integrand whose squared Walsh coefficients are
//! `|f̂(h)|² = Π_{j: h_j ≠ 0} b^(-2·level(h_j))` (level(h) = ⌊log_b h⌋ + 1,
//! the deepest row h reads), the mean squared error under a random digital
//! shift, and equally the variance under Owen scrambling (which averages
//! `|f̂|²` over each level shell, where the model is already constant), is
//!
//! `W = Σ_{h ∈ D*, h ≠ 0} Π_{j: h_j ≠ 0} b^(-2·level(h_j))`.
//!
//! Split by the support of h, `W_q` sums the projections of order q. The
//! decay b^(-2·level) is that of the squared coefficients of a function of
//! bounded variation, so W tracks the error of smooth integrands: for the
//! bundled scene nets, the geometric mean over prefixes of W's ratio to
//! Sobol's follows their RMSE ratios in the error study (BENCHMARKS.md).
//!
//! It is computed from the points, not from the dual: with
//! `ψ(x) = Σ_{h ≥ 1} b^(-2·level(h)) wal_h(x)`, which depends only on the
//! position i of the first nonzero digit of x
//! (`ψ = Σ_{l<i} (b-1) b^(-l-1) - b^(-i-1)`), the mean over the points
//! of `Π_{j∈u} ψ(x_j)` is the sum over the dual vectors supported exactly
//! on u, and the order-q sums are the elementary symmetric polynomials of
//! the ψ(x_j). The first b^k
//! points give the prefix of size k, so one pass gives every prefix. The
//! unit tests check it against an enumeration of the dual net.

use crate::dims::check_dims;
use crate::error::{Error, Result};
use crate::net::DigitalNet;
use crate::points::{Order, PointStream};

pub use crate::limits::MAX_WALSH_WORK;

/// `W_q` at each prefix size, for the orders 1..=max_order.
#[derive(Clone, Debug, PartialEq)]
pub struct WalshProfile {
    /// The first prefix size.
    pub from: usize,
    /// The last prefix size.
    pub to: usize,
    /// `values[q - 1][k - from]` = W_q at prefix size k.
    pub values: Vec<Vec<f64>>,
}

impl WalshProfile {
    /// W_q at prefix size k (orders from 1, k in `from..=to`).
    ///
    /// # Panics
    /// When q or k is outside the profile.
    pub fn at(&self, q: usize, k: usize) -> f64 {
        self.values[q - 1][k - self.from]
    }
}

/// ψ by the position (1-based) of the first nonzero digit of a coordinate
/// with `rows` digits; index `rows + 1` is the coordinate 0.
fn psi_table(b: f64, rows: usize) -> Vec<f64> {
    let mut out = vec![0.0; rows + 2];
    let mut below = 0.0; // Σ_{l < i} (b - 1) b^(-l-1)
    for (i, v) in out.iter_mut().enumerate().skip(1) {
        *v = if i <= rows {
            below - b.powi(-(i as i32) - 1)
        } else {
            below
        };
        below += (b - 1.0) * b.powi(-(i as i32) - 1);
    }
    out
}

/// The Walsh figure of `net` on `dims` for orders 1..=`max_order` (at most
/// the number of dims) at prefix sizes `from..=to`; `None` when
/// b^to × |dims| exceeds [`MAX_WALSH_WORK`].
///
/// # Errors
/// When a dimension does not exist, or the prefix range is empty or
/// exceeds the net's columns.
pub fn walsh_profile(
    net: &DigitalNet,
    dims: &[usize],
    max_order: usize,
    from: usize,
    to: usize,
) -> Result<Option<WalshProfile>> {
    check_dims(dims, net.n_dims(), "the net")?;
    if from == 0 || from > to || to > net.n_cols() {
        return Err(Error::invalid(format!(
            "prefix sizes {from}..={to} are outside 1..={}",
            net.n_cols()
        )));
    }
    let q_max = max_order.min(dims.len());
    let field = net.field();
    let b = field.base() as u128;
    let n_points = b.checked_pow(to as u32).unwrap_or(u128::MAX);
    if n_points.saturating_mul(dims.len() as u128) > MAX_WALSH_WORK {
        return Ok(None);
    }
    let n_points = n_points as usize;
    let rows = net.n_rows();
    let psi = psi_table(b as f64, rows);
    let s = dims.len();
    // The first b^k points in Gray-code order are the first b^k in any
    // order, so one walk of [`PointStream`] (one column added per step)
    // gives every prefix.
    let mut stream = PointStream::new(net, dims, n_points as u64, Order::Gray)?;
    let mut frac = vec![0u64; s];
    let mut pos = vec![0usize; s];
    // e[q] = elementary symmetric polynomial of degree q of the ψ's.
    let mut e = vec![0.0f64; q_max + 1];
    let mut sums = vec![crate::numeric::Neumaier::default(); q_max + 1];
    let mut values = vec![Vec::with_capacity(to - from + 1); q_max];
    let mut next_prefix = 1usize; // b^k for the next k to record
    let mut k = 0usize;
    for n in 0..n_points {
        stream.next_into(&mut frac);
        // Each coordinate's first nonzero digit (1-based; rows + 1 for 0).
        match stream.current_digits() {
            None => {
                for (o, &x) in pos.iter_mut().zip(&frac) {
                    *o = if x == 0 {
                        rows + 1
                    } else {
                        x.leading_zeros() as usize + 1
                    };
                }
            }
            Some(digits) => {
                for (o, y) in pos.iter_mut().zip(digits.chunks_exact(rows)) {
                    *o = y.iter().position(|&v| v != 0).map_or(rows + 1, |r| r + 1);
                }
            }
        }
        e.iter_mut().for_each(|v| *v = 0.0);
        e[0] = 1.0;
        for &p in &pos {
            let a = psi[p];
            for q in (1..=q_max).rev() {
                e[q] += a * e[q - 1];
            }
        }
        for q in 1..=q_max {
            sums[q].add(e[q]);
        }
        if n + 1 == next_prefix {
            if k >= from {
                for q in 1..=q_max {
                    values[q - 1].push(sums[q].value() / (n + 1) as f64);
                }
            }
            k += 1;
            next_prefix *= b as usize;
        }
    }
    Ok(Some(WalshProfile { from, to, values }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::field::{Digit, Field};
    use crate::net::{GenMatrix, JoeKuoTable};

    /// W_q by enumerating every h with h_j < b^rows and testing the dual
    /// condition on the first k columns directly.
    fn by_the_dual(net: &DigitalNet, dims: &[usize], q: usize, k: usize) -> f64 {
        let field = net.field();
        let b = field.base() as usize;
        let rows = net.n_rows();
        let per = b.pow(rows as u32);
        let mut total = 0.0;
        let mut h = vec![0usize; dims.len()];
        loop {
            let support = h.iter().filter(|&&v| v != 0).count();
            if support == q {
                let dual = (0..k).all(|c| {
                    let mut acc: Digit = 0;
                    for (&d, &hj) in dims.iter().zip(&h) {
                        let mut v = hj;
                        for r in 0..rows {
                            let eta = (v % b) as Digit;
                            v /= b;
                            acc = field.mul_add(eta, net.matrix(d).get(r, c), acc);
                        }
                    }
                    acc == 0
                });
                if dual {
                    total += h
                        .iter()
                        .filter(|&&v| v != 0)
                        .map(|&v| {
                            let mut level = 0;
                            let mut w = v;
                            while w > 0 {
                                w /= b;
                                level += 1;
                            }
                            (b as f64).powi(-2 * level)
                        })
                        .product::<f64>();
                }
            }
            let mut i = 0;
            loop {
                if i == h.len() {
                    return total;
                }
                h[i] += 1;
                if h[i] < per {
                    break;
                }
                h[i] = 0;
                i += 1;
            }
        }
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-12 + 1e-9 * b.abs()
    }

    #[test]
    fn one_dimension_has_its_closed_form() {
        // The identity's dual at prefix k: the multiples of b^k, of which
        // (b - 1) b^(L-1-k) have level L, so W_1 = Σ_{L=k+1}^{rows}
        // (b - 1) b^(L-1-k) · b^(-2L).
        for base in [2u64, 3, 5] {
            let f = Field::new(base).unwrap();
            let rows = 6;
            let net = DigitalNet::new(vec![GenMatrix::identity(f, rows, 4).unwrap()]).unwrap();
            let p = walsh_profile(&net, &[0], 1, 1, 4).unwrap().unwrap();
            let bf = base as f64;
            for k in 1..=4 {
                let want: f64 = ((k + 1)..=rows)
                    .map(|l| (bf - 1.0) * bf.powi(l as i32 - 1 - k as i32 - 2 * l as i32))
                    .sum();
                assert!(
                    close(p.at(1, k), want),
                    "b={base} k={k}: {} vs {want}",
                    p.at(1, k)
                );
            }
        }
    }

    #[test]
    fn the_points_agree_with_the_dual_net() {
        // Base 2: Sobol' dims 0-2 and a non-triangular net; base 3: a
        // random net. Small enough to enumerate every h.
        let sobol = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 2], 5, 5).unwrap();
        let mut rng = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = |b: u64| {
            rng ^= rng << 13;
            rng ^= rng >> 7;
            rng ^= rng << 17;
            (rng % b) as Digit
        };
        let random =
            |b: u64, rows: usize, cols: usize, s: usize, next: &mut dyn FnMut(u64) -> Digit| {
                let f = Field::new(b).unwrap();
                let ms = (0..s)
                    .map(|_| {
                        let r: Vec<Vec<Digit>> = (0..rows)
                            .map(|_| (0..cols).map(|_| next(b)).collect())
                            .collect();
                        GenMatrix::from_rows(f, &r).unwrap()
                    })
                    .collect();
                DigitalNet::new(ms).unwrap()
            };
        let r2 = random(2, 5, 5, 3, &mut next);
        let r3 = random(3, 3, 3, 3, &mut next);
        for net in [&sobol, &r2, &r3] {
            let m = net.n_cols();
            let p = walsh_profile(net, &[0, 1, 2], 3, 1, m).unwrap().unwrap();
            for q in 1..=3 {
                for k in 1..=m {
                    let want = by_the_dual(net, &[0, 1, 2], q, k);
                    assert!(
                        close(p.at(q, k), want),
                        "base {} q={q} k={k}: points {} vs dual {want}",
                        net.base(),
                        p.at(q, k)
                    );
                }
            }
        }
    }

    #[test]
    fn too_many_points_is_none_and_bad_ranges_are_errors() {
        let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1], 32, 32).unwrap();
        assert_eq!(walsh_profile(&net, &[0, 1], 2, 1, 32).unwrap(), None);
        assert!(walsh_profile(&net, &[0, 5], 2, 1, 4).is_err());
        assert!(walsh_profile(&net, &[0, 1], 2, 0, 4).is_err());
        assert!(walsh_profile(&net, &[0, 1], 2, 5, 4).is_err());
        assert!(walsh_profile(&net, &[0, 1], 2, 1, 33).is_err());
    }
}
