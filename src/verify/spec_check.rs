//! The checker of a spec's conditions, written from the definitions and
//! apart from the solver: the solver's own bookkeeping never grades its
//! result (STYLE.md 15). `genmat verify --spec` reports what this finds and
//! `genmat solve` calls it on every net before writing it.
//!
//! A condition on projection P with quality t, prefix sizes `from..=to`
//! and a shape filter holds at prefix size k when every allowed shape d
//! with `|d| = k - t` is independent: the rows "first `d_j` rows of each
//! `C_j`, j in P" on the first k columns are linearly independent, which is
//! the rank form of "every elementary interval of shape d holds the same
//! number of the first b^k points". The shape filters:
//! - all shapes (the (t, k, |P|)-net property);
//! - stratified: every part is `floor(K/q)` or `floor(K/q) + 1`, K = |d|,
//!   q = |P| (MatBuilder's near-cubic intervals);
//! - `max_unbalance = u`: the largest and smallest nonzero parts differ by
//!   at most u.
//!
//! The t a condition reaches at k is the least t' >= 0 whose allowed
//! shapes of size `k - t'` are all independent. A soft condition earns its
//! weight times the mean, over its prefix sizes that have shapes, of the
//! fraction of its shapes (at `k - t`) that are independent; what it does
//! not earn joins the merit's first term.

use serde::Serialize;

use crate::field::Digit;
use crate::linalg::{rank, rank2};
use crate::net::DigitalNet;
use crate::spec::{Condition, ShapeFilter, Spec};

/// What the checker found for one condition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionResult {
    /// The condition's name.
    pub name: String,
    /// Hard (required) or soft.
    pub hard: bool,
    /// Every allowed shape at every prefix size is independent.
    pub ok: bool,
    /// The largest t reached at any of its prefix sizes.
    pub t: usize,
    /// The prefix sizes where it fails (empty when `ok`).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub failed_at: Vec<usize>,
    /// Soft conditions: the weight.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Soft conditions: the weight earned (see the module docs).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub earned: Option<f64>,
    /// Soft conditions: what they add to the merit, weight − earned.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub penalty: Option<f64>,
}

/// True when `shape` is one the filter keeps.
pub fn filter_keeps(filter: ShapeFilter, shape: &[usize]) -> bool {
    match filter {
        ShapeFilter::All => true,
        ShapeFilter::Stratified => {
            let total: usize = shape.iter().sum();
            let low = total / shape.len();
            shape.iter().all(|&d| d == low || d == low + 1)
        }
        ShapeFilter::MaxUnbalance(u) => {
            let mut lo = usize::MAX;
            let mut hi = 0;
            for &d in shape.iter().filter(|&&d| d > 0) {
                lo = lo.min(d);
                hi = hi.max(d);
            }
            lo == usize::MAX || hi - lo <= u
        }
        ShapeFilter::MultipleOf(r) => shape.iter().all(|&d| d % r == 0),
    }
}

pub use crate::combin::compositions;

/// True when the rows "first `shape[j]` rows of `C_{dims[j]}`" on the first
/// `k` columns are linearly independent.
pub fn shape_independent(net: &DigitalNet, dims: &[usize], shape: &[usize], k: usize) -> bool {
    let n: usize = shape.iter().sum();
    if n > k {
        return false;
    }
    if shape
        .iter()
        .zip(dims)
        .any(|(&d, &j)| d > net.matrix(j).n_rows())
    {
        return false;
    }
    if net.field().is_binary() {
        let mask = crate::field::bits::low_bits(k);
        let rows: Vec<u64> = dims
            .iter()
            .zip(shape)
            .flat_map(|(&j, &d)| (0..d).map(move |i| net.matrix(j).row_mask(i) & mask))
            .collect();
        rank2(&rows) == n
    } else {
        let rows: Vec<Vec<Digit>> = dims
            .iter()
            .zip(shape)
            .flat_map(|(&j, &d)| (0..d).map(move |i| net.matrix(j).row_digits(i)[..k].to_vec()))
            .collect();
        rank(net.field(), &rows) == n
    }
}

/// Per prefix size: (k, t reached, shapes met at `k - t`, shapes at `k - t`).
fn per_prefix(net: &DigitalNet, c: &Condition) -> Vec<(usize, usize, usize, usize)> {
    let q = c.dims.len();
    let mut out = Vec::new();
    for k in c.from..=c.to.min(net.n_cols()) {
        // The kept shapes of `size` digits, streamed (none is stored):
        // `visit` returns false to stop.
        let each_kept = |size: usize, visit: &mut dyn FnMut(&[usize]) -> bool| {
            crate::combin::for_each_composition(size, q, &mut |d| {
                !filter_keeps(c.shapes, d) || visit(d)
            });
        };
        let (mut met, mut total) = (0, 0);
        if k > c.t {
            each_kept(k - c.t, &mut |d| {
                total += 1;
                met += shape_independent(net, &c.dims, d, k) as usize;
                true
            });
        }
        // The t reached: the least t' whose shapes all hold.
        let reached = (0..=k)
            .find(|&tp| {
                if tp == c.t && k > c.t {
                    return met == total;
                }
                let mut all = true;
                each_kept(k - tp, &mut |d| {
                    all = shape_independent(net, &c.dims, d, k);
                    all
                });
                all
            })
            .unwrap_or(k);
        out.push((k, reached, met, total));
    }
    out
}

/// Check one condition on `net` (its first `c.to` columns matter).
pub fn check_condition(net: &DigitalNet, c: &Condition) -> ConditionResult {
    let rows = per_prefix(net, c);
    let failed_at: Vec<usize> = rows.iter().filter(|r| r.2 < r.3).map(|r| r.0).collect();
    let with_shapes: Vec<f64> = rows
        .iter()
        .filter(|r| r.3 > 0)
        .map(|r| r.2 as f64 / r.3 as f64)
        .collect();
    let earned = c.weight.map(|w| {
        if with_shapes.is_empty() {
            w
        } else {
            w * with_shapes.iter().sum::<f64>() / with_shapes.len() as f64
        }
    });
    let penalty = c.weight.zip(earned).map(|(w, e)| w - e);
    ConditionResult {
        name: c.name.clone(),
        hard: c.is_hard(),
        ok: failed_at.is_empty(),
        t: rows.iter().map(|r| r.1).max().unwrap_or(0),
        failed_at,
        weight: c.weight,
        earned,
        penalty,
    }
}

/// Check every condition of `spec` on `net`, in the spec's order.
pub fn check_conditions(net: &DigitalNet, spec: &Spec) -> Vec<ConditionResult> {
    spec.conditions()
        .iter()
        .map(|c| check_condition(net, c))
        .collect()
}

/// Everything the checker says of a net under a spec.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct SpecReport {
    /// Every condition, in the spec's order.
    pub conditions: Vec<ConditionResult>,
    /// The merit (`None` when the spec says `merit = false` and has no
    /// soft condition).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub merit: Option<super::merit::MeritReport>,
    /// Every `[[fixed]]` dimension of the spec: whether the net has its
    /// matrix there.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub fixed: Vec<FixedResult>,
}

/// Whether a net keeps a spec's given matrix.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct FixedResult {
    /// The dimension.
    pub dim: usize,
    /// Its name in the spec.
    pub name: String,
    /// The net's matrix equals the given one on the spec's first m columns
    /// and on the rows both have.
    pub ok: bool,
    /// The first entry (row, column) where they differ.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_difference: Option<(usize, usize)>,
}

impl SpecReport {
    /// True when every hard condition holds and every given matrix is kept.
    pub fn hard_ok(&self) -> bool {
        self.conditions.iter().all(|c| !c.hard || c.ok) && self.fixed.iter().all(|f| f.ok)
    }

    /// The soft conditions' total penalty.
    pub fn soft_penalty(&self) -> f64 {
        self.conditions.iter().filter_map(|c| c.penalty).sum()
    }
}

/// Check `net` against `spec`: its conditions and its merit.
///
/// # Errors
/// When the net does not have the spec's base, dimensions and at least its
/// columns.
pub fn check_spec(
    net: &DigitalNet,
    spec: &Spec,
    threads: Option<usize>,
) -> crate::Result<SpecReport> {
    if spec.field() != net.field() || spec.n_dims() != net.n_dims() || spec.m() > net.n_cols() {
        return Err(crate::Error::invalid(format!(
            "the spec is base {} with {} dimensions and m = {}, the matrices are base {} with {} dimensions and m = {}",
            spec.field().base(),
            spec.n_dims(),
            spec.m(),
            net.base(),
            net.n_dims(),
            net.n_cols()
        )));
    }
    let sub = net.with_cols(spec.m())?;
    let conditions = check_conditions(&sub, spec);
    let penalty: f64 = conditions.iter().filter_map(|c| c.penalty).sum();
    let merit = match spec.merit() {
        Some(m) => Some(super::merit::merit_report(&sub, m, penalty, threads)?),
        None => None,
    };
    let fixed = spec
        .fixed()
        .iter()
        .map(|(d, given)| {
            let mine = net.matrix(*d);
            let rows = mine.n_rows().min(given.n_rows());
            let cols = spec.m().min(given.n_cols());
            let first_difference = (0..rows)
                .flat_map(|i| (0..cols).map(move |c| (i, c)))
                .find(|&(i, c)| mine.get(i, c) != given.get(i, c));
            FixedResult {
                dim: *d,
                name: spec.dim_names()[*d].clone(),
                ok: first_difference.is_none(),
                first_difference,
            }
        })
        .collect();
    Ok(SpecReport {
        conditions,
        merit,
        fixed,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_keep_what_their_definitions_say() {
        // q = 3, K = 7: stratified shapes are the arrangements of (2, 2, 3).
        let kept: Vec<Vec<usize>> = compositions(7, 3)
            .into_iter()
            .filter(|d| filter_keeps(ShapeFilter::Stratified, d))
            .collect();
        assert_eq!(kept, vec![vec![2, 2, 3], vec![2, 3, 2], vec![3, 2, 2]]);
        // K divisible by q: the cube only.
        let kept: Vec<Vec<usize>> = compositions(6, 3)
            .into_iter()
            .filter(|d| filter_keeps(ShapeFilter::Stratified, d))
            .collect();
        assert_eq!(kept, vec![vec![2, 2, 2]]);
        // Unbalance ignores zero parts.
        assert!(filter_keeps(ShapeFilter::MaxUnbalance(0), &[0, 3, 3]));
        assert!(!filter_keeps(ShapeFilter::MaxUnbalance(1), &[1, 3, 0]));
        assert!(filter_keeps(ShapeFilter::MaxUnbalance(2), &[1, 3, 0]));
        assert!(filter_keeps(ShapeFilter::MaxUnbalance(0), &[0, 0, 0]));
        // Multiples of 2: base-4 boxes; 6 digits over 3 dims are the
        // compositions of 3, doubled (10 of them), and 7 digits have none.
        let kept = |k| {
            compositions(k, 3)
                .into_iter()
                .filter(|d| filter_keeps(ShapeFilter::MultipleOf(2), d))
                .count()
        };
        assert_eq!((kept(6), kept(7)), (10, 0));
        assert!(filter_keeps(ShapeFilter::MultipleOf(2), &[0, 4, 2]));
        assert!(!filter_keeps(ShapeFilter::MultipleOf(2), &[1, 3, 2]));
    }
}
