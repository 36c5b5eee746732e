//! The oracle: t-values by counting points in every elementary interval.
//!
//! A net with b^m points has quality t iff every elementary interval of
//! volume b^(t-m) holds exactly b^t points. This module checks that for
//! every shape by direct counting — no linear algebra — so it can check
//! the rank-based code. Cost: b^m points per shape; meant for b^m up to
//! about 2^22.

use crate::error::{Error, Result};
use crate::net::DigitalNet;

/// The largest point count [`t_value`] accepts.
pub use crate::limits::MAX_BRUTE_POINTS as MAX_POINTS;

/// Per point and dimension, the integer of its first `depth` digits.
struct Leading {
    values: Vec<u64>,
    n_dims: usize,
    depth: usize,
    base: u64,
}

impl Leading {
    fn new(net: &DigitalNet, dims: &[usize], depth: usize) -> Self {
        let b = net.base() as u64;
        let n = net.n_points() as u64;
        let mut y = vec![0; net.n_rows()];
        let mut values = Vec::with_capacity(n as usize * dims.len());
        for i in 0..n {
            for &d in dims {
                // floor(x · b^depth): the first `depth` digits (zeros past r).
                net.point_digits(i, d, &mut y);
                let v = (0..depth).fold(0u64, |acc, k| {
                    acc * b + y.get(k).copied().unwrap_or(0) as u64
                });
                values.push(v);
            }
        }
        Leading {
            values,
            n_dims: dims.len(),
            depth,
            base: b,
        }
    }
}

/// True when every elementary interval of shape `shape` (digits per
/// dimension) holds the same number of points.
fn shape_is_fair(lead: &Leading, shape: &[usize], counts: &mut Vec<u64>) -> bool {
    let n_boxes: u64 = shape.iter().map(|&d| lead.base.pow(d as u32)).product();
    counts.clear();
    counts.resize(n_boxes as usize, 0);
    let n_points = lead.values.len() / lead.n_dims;
    for p in lead.values.chunks_exact(lead.n_dims) {
        let mut idx = 0u64;
        for (&v, &d) in p.iter().zip(shape) {
            idx = idx * lead.base.pow(d as u32) + v / lead.base.pow((lead.depth - d) as u32);
        }
        counts[idx as usize] += 1;
    }
    let expected = n_points as u64 / n_boxes;
    counts.iter().all(|&c| c == expected)
}

/// The least t for which every shape of `depth - t` digits is fair. The
/// property at t implies it at t + 1, so it is found by going up.
fn least_fair_t(lead: &Leading) -> usize {
    let mut counts = Vec::new();
    (0..=lead.depth)
        .find(|&t| {
            for_each_composition(lead.depth - t, lead.n_dims, &mut |shape| {
                shape_is_fair(lead, shape, &mut counts)
            })
        })
        .unwrap_or(lead.depth)
}

pub(crate) use crate::combin::for_each_composition;

/// The t-value of any point set of `b^m` points (not necessarily a digital
/// net: scrambled or rotated points too), by counting. `leading[i * s + j]`
/// is `floor(x_ij · b^m)`, the first m digits of coordinate j of point i.
///
/// # Errors
/// When the number of values is not `b^m · s`.
pub fn t_value_of_points(base: u32, m: usize, n_dims: usize, leading: Vec<u64>) -> Result<usize> {
    let n = (base as u64).pow(m as u32) as usize;
    if leading.len() != n * n_dims {
        return Err(Error::invalid(format!(
            "expected {n} points of {n_dims} coordinates, found {} values",
            leading.len()
        )));
    }
    let lead = Leading {
        values: leading,
        n_dims,
        depth: m,
        base: base as u64,
    };
    Ok(least_fair_t(&lead))
}

/// The t-value of the projection of `net` on `dims`, by counting points in
/// every elementary interval of every shape.
///
/// # Errors
/// When the net has more than [`MAX_POINTS`] points or a dimension does
/// not exist.
pub fn t_value(net: &DigitalNet, dims: &[usize]) -> Result<usize> {
    crate::dims::check_dims(dims, net.n_dims(), "the net")?;
    if net.n_points() > MAX_POINTS {
        return Err(Error::invalid(format!(
            "brute force counts every point: {} points is more than {MAX_POINTS}",
            net.n_points()
        )));
    }
    let m = net.n_cols();
    let lead = Leading::new(net, dims, m);
    Ok(least_fair_t(&lead))
}

/// The shapes of `total` digits over `parts` dimensions that `filter`
/// keeps, generated from each filter's definition: every composition for
/// all shapes and for an unbalance bound (then filtered on its nonzero
/// parts), the distinct arrangements of `floor(total/parts)` and one
/// more for stratified shapes, and r times every composition of
/// `total / r` for multiples of r.
fn filtered_shapes(
    filter: crate::spec::ShapeFilter,
    total: usize,
    parts: usize,
) -> Vec<Vec<usize>> {
    use crate::spec::ShapeFilter;
    let mut out = Vec::new();
    match filter {
        ShapeFilter::Stratified => {
            // `extra` parts of low + 1, the rest low: choose their places.
            let (low, extra) = (total / parts, total % parts);
            for mask in 0u64..1 << parts {
                if mask.count_ones() as usize == extra {
                    out.push(
                        (0..parts)
                            .map(|j| low + ((mask >> j) & 1) as usize)
                            .collect(),
                    );
                }
            }
            out.sort();
        }
        ShapeFilter::MultipleOf(r) => {
            // The compositions of total / r, each part times r.
            if total.is_multiple_of(r) {
                for_each_composition(total / r, parts, &mut |d| {
                    out.push(d.iter().map(|&x| x * r).collect());
                    true
                });
            }
        }
        ShapeFilter::All | ShapeFilter::MaxUnbalance(_) => {
            for_each_composition(total, parts, &mut |d| {
                let nz: Vec<usize> = d.iter().copied().filter(|&x| x > 0).collect();
                let keep = match filter {
                    ShapeFilter::MaxUnbalance(u) => {
                        nz.is_empty() || nz.iter().max().unwrap() - nz.iter().min().unwrap() <= u
                    }
                    _ => true,
                };
                if keep {
                    out.push(d.to_vec());
                }
                true
            });
        }
    }
    out
}

/// One prefix size of a condition, by counting points.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct CountedPrefix {
    /// The prefix size k (the first b^k points).
    pub k: usize,
    /// The least t' whose kept shapes of `k - t'` digits are all fair.
    pub t: usize,
    /// Kept shapes of `k - t` digits (t the condition's) that are fair.
    pub fair: usize,
    /// Kept shapes of `k - t` digits.
    pub shapes: usize,
}

/// A spec condition checked by counting: for each prefix size k in
/// `from..=to`, the first b^k points of `net` projected on `dims`, every
/// elementary interval of every kept shape counted. The t reached is
/// found by going up from t' = 0 (the least t' whose kept shapes are all
/// fair); [`condition_by_counting_at_t`] skips that search.
///
/// # Errors
/// When b^to exceeds [`MAX_POINTS`] or a dimension does not exist.
pub fn condition_by_counting(
    net: &DigitalNet,
    dims: &[usize],
    t: usize,
    from: usize,
    to: usize,
    filter: crate::spec::ShapeFilter,
) -> Result<Vec<CountedPrefix>> {
    counting(net, dims, t, from, to, filter, true)
}

/// Like [`condition_by_counting`] at the condition's own t only (the
/// returned `t` is then the condition's t when every shape is fair and
/// one more otherwise, a lower bound on the t reached).
///
/// # Errors
/// As [`condition_by_counting`].
pub fn condition_by_counting_at_t(
    net: &DigitalNet,
    dims: &[usize],
    t: usize,
    from: usize,
    to: usize,
    filter: crate::spec::ShapeFilter,
) -> Result<Vec<CountedPrefix>> {
    counting(net, dims, t, from, to, filter, false)
}

fn counting(
    net: &DigitalNet,
    dims: &[usize],
    t: usize,
    from: usize,
    to: usize,
    filter: crate::spec::ShapeFilter,
    reached: bool,
) -> Result<Vec<CountedPrefix>> {
    crate::dims::check_dims(dims, net.n_dims(), "the net")?;
    let mut out = Vec::new();
    for k in from..=to.min(net.n_cols()) {
        let pre = net.with_cols(k)?;
        if pre.n_points() > MAX_POINTS {
            return Err(Error::invalid(format!(
                "brute force counts every point: {} points is more than {MAX_POINTS}",
                pre.n_points()
            )));
        }
        let lead = Leading::new(&pre, dims, k);
        let mut counts = Vec::new();
        let fair_at = |size: usize, counts: &mut Vec<u64>| -> (usize, usize) {
            let shapes = filtered_shapes(filter, size, dims.len());
            let fair = shapes
                .iter()
                .filter(|d| shape_is_fair(&lead, d, counts))
                .count();
            (fair, shapes.len())
        };
        let (fair, shapes) = if k > t {
            fair_at(k - t, &mut counts)
        } else {
            (0, 0)
        };
        let reached = if reached {
            (0..=k)
                .find(|&tp| {
                    let (f, n) = fair_at(k - tp, &mut counts);
                    f == n
                })
                .unwrap_or(k)
        } else if fair == shapes {
            t.min(k)
        } else {
            t + 1
        };
        out.push(CountedPrefix {
            k,
            t: reached,
            fair,
            shapes,
        });
    }
    Ok(out)
}
