//! The solver (DESIGN.md §2): fill the matrices one column at a time.
//!
//! With columns `0..c` fixed, every rank condition on a shape at prefix
//! size `k = c + 1` depends linearly on the new column: if the fixed part of
//! the shape's rows has rank `rows - 1`, its left null vector `y` gives the
//! condition `y · x != 0` on the new column's entries `x`; full rank means
//! it already holds; lower rank means the prefix is dead.
//!
//! - Base 2: `y · x = 1`, so all hard conditions of a column are one affine
//!   system over GF(2), solved by elimination; candidates are its solutions
//!   (all of them when few, random ones otherwise).
//! - Base b > 2: each condition excludes a hyperplane; candidates come from
//!   random assignment with propagation (all valid ones when few).
//! - Soft conditions order the candidates: best weighted score first.
//! - Depth-first over columns with backtracking; a budget per restart, then
//!   a restart on a new random stream `(seed, restart index)`; restarts run
//!   in parallel batches and the lowest-index success wins, so the answer
//!   depends on the seed only. A search in which every column's candidates
//!   were enumerated completely and that still fails is a proof (exit 3).
//! - Symmetry breaking: with upper-triangular matrices and nothing fixed,
//!   one dimension per independent group is fixed to the identity (right-
//!   multiplying all matrices by one invertible upper-triangular matrix
//!   changes no condition). Groups of conditions that share no dimension
//!   are solved apart. A hard net that holds only at the final size is
//!   reduced to a progressive one on one dimension fewer plus a reversed
//!   identity (Hammersley's construction, the propagation rule).
//!
//! Every result is re-checked by [`check_conditions`], which uses plain
//! rank computations, before it is returned.

mod search;

use std::time::{Duration, Instant};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::field::{Digit, Field};
use crate::linalg::{rank, rank2};
use crate::net::{DigitalNet, GenMatrix};
use crate::spec::{Condition, ShapeFilter, Spec, Structure};

/// How to search.
#[derive(Clone, Debug, Default)]
pub struct SolveOptions {
    /// Overrides the spec's seed.
    pub seed: Option<u64>,
    /// Worker threads for parallel restarts (default: rayon's pool).
    pub threads: Option<usize>,
    /// Stop after this long without a solution (exit 4).
    pub time_limit: Option<Duration>,
}

/// What a progress callback sees.
#[derive(Clone, Copy, Debug)]
pub struct SolveProgress {
    /// Index of the independent group being solved, and how many there are.
    pub group: usize,
    /// Number of groups.
    pub n_groups: usize,
    /// Restarts begun in this group.
    pub restarts: u64,
    /// Deepest column reached in this group (1-based count of columns).
    pub column: usize,
    /// Columns to fill.
    pub n_cols: usize,
    /// Backtracks so far in this group.
    pub backtracks: u64,
    /// Best soft weight earned by a prefix at the deepest column so far
    /// (the running counterpart of [`SolveStats::soft_score`]).
    pub soft: f64,
}

/// The verified outcome of one condition.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct ConditionResult {
    /// The condition's name.
    pub name: String,
    /// Hard (required) or soft.
    pub hard: bool,
    /// Every required shape at every prefix size is independent.
    pub ok: bool,
    /// The largest t at any prefix size in the condition's range, over its
    /// shapes.
    pub t: usize,
    /// Soft conditions: the weight.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Soft conditions: weight × the fraction of (prefix, shape) pairs met.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub earned: Option<f64>,
}

/// Search statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolveStats {
    /// Wall time.
    pub seconds: f64,
    /// Restarts begun, over all groups.
    pub restarts: u64,
    /// Backtracks, over all groups.
    pub backtracks: u64,
    /// Soft weight earned (see [`ConditionResult::earned`]).
    pub soft_score: f64,
    /// Soft weight available.
    pub soft_max: f64,
    /// Independent groups solved.
    pub groups: usize,
}

/// A solved spec.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The matrices (`rows` x `m`, one per dimension of the spec).
    pub net: DigitalNet,
    /// Every condition, verified.
    pub conditions: Vec<ConditionResult>,
    /// Statistics.
    pub stats: SolveStats,
}

/// Check every condition of `spec` on `net` by plain rank computations
/// (independent of the solver's incremental state).
pub fn check_conditions(net: &DigitalNet, spec: &Spec) -> Vec<ConditionResult> {
    spec.conditions()
        .iter()
        .map(|c| check_one(net, c))
        .collect()
}

/// True when the rows "first `d_j` rows of `C_{dims[j]}`" on the first `k`
/// columns are independent.
fn shape_independent(net: &DigitalNet, dims: &[usize], shape: &[usize], k: usize) -> bool {
    let field = net.field();
    let n: usize = shape.iter().sum();
    if shape
        .iter()
        .zip(dims)
        .any(|(&d, &j)| d > net.matrix(j).n_rows())
    {
        return false;
    }
    if field.is_binary() {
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
        rank(field, &rows) == n
    }
}

fn check_one(net: &DigitalNet, c: &Condition) -> ConditionResult {
    let (mut met, mut total) = (0usize, 0usize);
    let mut worst_t = 0usize;
    for k in c.from..=c.to.min(net.n_cols()) {
        let shapes = c.shapes_at(k);
        let ok_here = shapes
            .iter()
            .filter(|s| {
                total += 1;
                let ok = shape_independent(net, &c.dims, s, k);
                met += ok as usize;
                ok
            })
            .count()
            == shapes.len();
        // The t at this k: the least t' >= t whose shapes all hold.
        let mut tk = c.t.min(k);
        if !ok_here {
            tk += 1;
            while tk < k {
                let probe = Condition {
                    t: tk,
                    from: k,
                    to: k,
                    ..c.clone()
                };
                if probe
                    .shapes_at(k)
                    .iter()
                    .all(|s| shape_independent(net, &c.dims, s, k))
                {
                    break;
                }
                tk += 1;
            }
        }
        worst_t = worst_t.max(tk);
    }
    let ok = met == total;
    let earned = c.weight.map(|w| {
        if total == 0 {
            w
        } else {
            w * met as f64 / total as f64
        }
    });
    ConditionResult {
        name: c.name.clone(),
        hard: c.is_hard(),
        ok,
        t: worst_t,
        weight: c.weight,
        earned,
    }
}

/// Bounds known from theory, checked before any search.
fn check_bounds(spec: &Spec) -> Result<()> {
    let b = spec.field().base() as usize;
    let fixed: Vec<usize> = spec.fixed().iter().map(|(d, _)| *d).collect();
    for c in spec.conditions().iter().filter(|c| c.is_hard() && c.t == 0) {
        let q = c.dims.len();
        let where_ = c.line.map_or(String::new(), |l| format!(" (line {l})"));
        if c.shapes == ShapeFilter::All && c.to >= 2 && q > b + 1 {
            return Err(Error::Infeasible(format!(
                "`{}`{where_} asks for a (0,{},{q})-net in base {b}, but a (0,m,s)-net with m >= 2 needs s <= b + 1 = {}",
                c.name,
                c.to,
                b + 1
            )));
        }
        if spec.structure() == Structure::UpperTriangular
            && c.from <= 2
            && c.to >= 2
            && q > b
            && c.dims.iter().all(|d| !fixed.contains(d))
        {
            return Err(Error::Infeasible(format!(
                "`{}`{where_} asks for t = 0 at k = 2 on {q} dimensions in base {b}: with upper-triangular matrices \
                 the rows (1, a_j) of all {q} dimensions must be pairwise independent, so at most b = {b} \
                 dimensions (pigeonhole; a (0,s)-sequence needs s <= b)",
                c.name
            )));
        }
    }
    Ok(())
}

/// Connected components of `dims` where two dimensions meet when a
/// condition names both (fixed dimensions join nothing).
fn components(
    dims: &[usize],
    conds: &[(usize, Condition)],
    fixed: &[Option<GenMatrix>],
) -> Vec<Vec<usize>> {
    let mut parts: Vec<Vec<usize>> = dims.iter().map(|&d| vec![d]).collect();
    for (_, c) in conds {
        let touched: Vec<usize> = (0..parts.len())
            .filter(|&p| {
                parts[p]
                    .iter()
                    .any(|d| c.dims.contains(d) && fixed[*d].is_none())
            })
            .collect();
        if touched.len() > 1 {
            let mut merged = Vec::new();
            for &p in touched.iter().rev() {
                merged.extend(parts.remove(p));
            }
            merged.sort_unstable();
            parts.push(merged);
        }
    }
    parts.sort();
    parts
}

/// A random unit upper-triangular m x m matrix, for dimensions no condition names.
fn random_triangular(field: Field, m: usize, seed: u64) -> Result<GenMatrix> {
    let mut c = GenMatrix::identity(field, m, m)?;
    let mut x = seed ^ 0x9e37_79b9_7f4a_7c15;
    for col in 0..m {
        for row in 0..col {
            x = x
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            c.set(row, col, field.reduce(x >> 33));
        }
    }
    Ok(c)
}

/// Solve `spec`. `progress` is called from worker threads now and then.
///
/// # Errors
/// [`Error::Infeasible`] when a theorem or an exhaustive search shows no
/// solution exists (with the searched structure); [`Error::TimeLimit`] when
/// the time limit ends the search; [`Error::Input`] for a bad thread count.
pub fn solve(
    spec: &Spec,
    options: &SolveOptions,
    progress: &(dyn Fn(&SolveProgress) + Sync),
) -> Result<Solution> {
    let start = Instant::now();
    check_bounds(spec)?;
    let seed = options.seed.unwrap_or(spec.seed());
    let (s, m) = (spec.n_dims(), spec.m());
    let field = spec.field();

    // Fixed dimensions, then the final-size reduction.
    let mut fixed: Vec<Option<GenMatrix>> = vec![None; s];
    for (d, mat) in spec.fixed() {
        fixed[*d] = Some(mat.clone());
    }
    let mut conds: Vec<(usize, Condition)> =
        spec.conditions().iter().cloned().enumerate().collect();
    for i in 0..conds.len() {
        let c = &conds[i].1;
        if !(c.is_hard()
            && c.from == m
            && c.to == m
            && c.shapes == ShapeFilter::All
            && c.dims.len() >= 2)
        {
            continue;
        }
        let lonely = c.dims.iter().copied().find(|&d| {
            fixed[d].is_none()
                && conds
                    .iter()
                    .enumerate()
                    .all(|(j, (_, o))| j == i || !o.dims.contains(&d))
        });
        if let Some(d) = lonely {
            fixed[d] = Some(GenMatrix::reversed_identity(field, m, m)?);
            let c = &mut conds[i].1;
            c.dims.retain(|&x| x != d);
            c.from = 1;
        }
    }

    // Independent groups: union-find over dimensions through conditions
    // (soft ones too, so that their weight is maximised during the search).
    let mut parent: Vec<usize> = (0..s).collect();
    fn find(p: &mut [usize], x: usize) -> usize {
        let mut r = x;
        while p[r] != r {
            r = p[r];
        }
        p[x] = r;
        r
    }
    for (_, c) in &conds {
        let free: Vec<usize> = c
            .dims
            .iter()
            .copied()
            .filter(|&d| fixed[d].is_none())
            .collect();
        for w in free.windows(2) {
            let (a, b) = (find(&mut parent, w[0]), find(&mut parent, w[1]));
            parent[a] = b;
        }
    }
    let mut group_of_root = vec![usize::MAX; s];
    let mut groups: Vec<Vec<usize>> = Vec::new();
    for (_, c) in &conds {
        if let Some(&d) = c.dims.iter().find(|&&d| fixed[d].is_none()) {
            let root = find(&mut parent, d);
            if group_of_root[root] == usize::MAX {
                group_of_root[root] = groups.len();
                groups.push(Vec::new());
            }
        }
    }
    let mut group_of = vec![usize::MAX; s];
    for d in 0..s {
        let root = find(&mut parent, d);
        if fixed[d].is_none() && group_of_root[root] != usize::MAX {
            group_of[d] = group_of_root[root];
            groups[group_of[d]].push(d);
        }
    }
    // The group a condition belongs to, if one.
    let home = |c: &Condition| -> Option<usize> {
        let mut gs = c
            .dims
            .iter()
            .filter(|&&d| fixed[d].is_none())
            .map(|&d| group_of[d]);
        let first = gs.next()?;
        (first != usize::MAX && gs.all(|g| g == first)).then_some(first)
    };
    let n_groups = groups.len();
    let mut matrices: Vec<Option<GenMatrix>> = fixed.clone();
    let mut stats = SolveStats {
        groups: n_groups,
        ..SolveStats::default()
    };
    for (g, dims) in groups.iter().enumerate() {
        let members: Vec<(usize, Condition)> = conds
            .iter()
            .filter(|(_, c)| home(c) == Some(g))
            .cloned()
            .collect();
        // Symmetry breaking: with triangular matrices and nothing fixed in
        // the group, its busiest dimension may be the identity; the rest
        // may then fall apart into groups that only met in it.
        let touches_fixed = members
            .iter()
            .any(|(_, c)| c.dims.iter().any(|&d| fixed[d].is_some()));
        let broke = spec.structure() == Structure::UpperTriangular && !touches_fixed;
        let mut gfixed = fixed.clone();
        let parts: Vec<Vec<usize>> = if broke {
            let busiest = *dims
                .iter()
                .max_by_key(|&&d| {
                    let hard = members
                        .iter()
                        .filter(|(_, c)| c.is_hard() && c.dims.contains(&d))
                        .count();
                    (hard, std::cmp::Reverse(d))
                })
                .expect("a group has a dimension");
            let id = GenMatrix::identity(field, m, m)?;
            gfixed[busiest] = Some(id.clone());
            matrices[busiest] = Some(id);
            let rest: Vec<usize> = dims.iter().copied().filter(|&d| d != busiest).collect();
            let hard: Vec<(usize, Condition)> = members
                .iter()
                .filter(|(_, c)| c.is_hard())
                .cloned()
                .collect();
            if hard.is_empty() {
                vec![rest]
            } else {
                components(&rest, &hard, &gfixed)
            }
        } else {
            vec![dims.clone()]
        };
        // Parts are solved in turn; a solved part is fixed for the next, so
        // a soft condition across parts is maximised by the last part it
        // touches.
        for (pi, part) in parts.iter().enumerate() {
            let pm: Vec<(usize, Condition)> = members
                .iter()
                .filter(|(_, c)| {
                    c.dims.iter().any(|d| part.contains(d))
                        && c.dims
                            .iter()
                            .all(|d| part.contains(d) || gfixed[*d].is_some())
                })
                .cloned()
                .collect();
            let problem = search::Problem::new(spec, part, &gfixed, &pm)?;
            let limit = options.time_limit.map(|t| start + t);
            let stream = seed
                .wrapping_add((g as u64) << 40)
                .wrapping_add((pi as u64) << 20);
            let out = search::run(&problem, stream, options.threads, limit, &|p| {
                progress(&SolveProgress {
                    group: g,
                    n_groups,
                    ..*p
                })
            })?;
            stats.restarts += out.restarts;
            stats.backtracks += out.backtracks;
            for (local, &d) in part.iter().enumerate() {
                matrices[d] = Some(out.matrices[local].clone());
                gfixed[d] = Some(out.matrices[local].clone());
            }
        }
        // Undo the symmetry breaking with a random T: C_j · T keeps every
        // condition and keeps separate groups from being copies of each other.
        if broke {
            let t = random_triangular(field, m, seed ^ 0x5851_f42d_4c95_7f2d ^ g as u64)?;
            for &d in dims {
                let c = matrices[d].take().expect("solved");
                matrices[d] = Some(c.mul_right(&t)?);
            }
        }
    }
    for (d, slot) in matrices.iter_mut().enumerate() {
        if slot.is_none() {
            *slot = Some(random_triangular(
                field,
                m,
                seed ^ (d as u64).wrapping_mul(0x2545_f491_4f6c_dd1d),
            )?);
        }
    }
    let full = matrices
        .into_iter()
        .map(|c| c.expect("every dimension set").with_rows(spec.n_rows()))
        .collect::<Result<Vec<_>>>()?;
    let net = DigitalNet::new(full)?;
    let conditions = check_conditions(&net, spec);
    if let Some(bad) = conditions.iter().find(|c| c.hard && !c.ok) {
        return Err(Error::Internal(format!(
            "the solver's matrices fail `{}` on re-checking; please report this spec",
            bad.name
        )));
    }
    stats.soft_score = conditions
        .iter()
        .filter_map(|c| c.earned)
        .fold(0.0, |a, b| a + b);
    stats.soft_max = conditions
        .iter()
        .filter_map(|c| c.weight)
        .fold(0.0, |a, b| a + b);
    stats.seconds = start.elapsed().as_secs_f64();
    Ok(Solution {
        net,
        conditions,
        stats,
    })
}
