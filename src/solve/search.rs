//! The column-by-column depth-first search of one independent group.

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Instant;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::field::{Digit, Field};
use crate::linalg::AffineSystem2;
use crate::net::GenMatrix;
use crate::spec::{Condition, Spec, Structure};

/// Largest number of free bits whose solutions are all enumerated.
const EXHAUSTIVE_BITS: usize = 10;
/// Largest b^vars whose assignments are all enumerated (base > 2).
const EXHAUSTIVE_ASSIGNMENTS: u64 = 4096;
/// Candidates tried per column when not enumerating all.
const TRIES: usize = 12;
/// Base 2: candidates kept per column (best by look-ahead among all).
const TRIES_BINARY: usize = 4;
/// Candidates scored (by look-ahead) per column in a restart that keeps a few.
const SCORED: usize = 1024;
/// Candidates drawn and scored per column when soft conditions or merit
/// terms exist.
const SOFT_DRAWS: usize = 48;
/// Candidates (the ones leaving the next column most freedom) whose merit
/// at the current prefix is computed to order them.
const MERIT_SCORED: usize = 24;
/// Restarts run together: one per worker thread. The winner (the lowest
/// index that succeeds) does not depend on the batch size, since every
/// lower index has finished before a success is accepted.
fn batch_size() -> u64 {
    crate::par::threads() as u64
}

/// One rank condition: the rows of one shape, at one prefix size.
#[derive(Clone, Debug)]
struct Req {
    /// Index into the group's conditions.
    cond: usize,
    /// (local dimension, row) of every row of the shape.
    rows: Vec<(usize, usize)>,
    hard: bool,
    /// Soft: the condition's weight over its number of (prefix, shape) pairs.
    weight: f64,
}

/// One independent group, ready to search.
pub(super) struct Problem {
    field: Field,
    m: usize,
    structure: Structure,
    /// Local dimensions: searched ones first, then fixed ones the group's
    /// conditions mention.
    n_local: usize,
    /// Per local dimension: a fixed matrix (given, or the identity chosen
    /// to break symmetry by the caller).
    fixed: Vec<Option<GenMatrix>>,
    /// How many of the local dimensions are searched (the first ones).
    n_searched: usize,
    /// Rank conditions by column (prefix size k = column + 1).
    reqs: Vec<Vec<Req>>,
    /// Names and lines of the group's conditions, for messages.
    names: Vec<(String, Option<usize>)>,
    /// What each condition asks of which projection, by dimension name
    /// (`(pixel_x, pixel_y, time): t <= 1 at k = 2..16`), for messages.
    asks: Vec<String>,
    /// The merit's projections that lie in the local dimensions (local
    /// indices, order index), scored at each column to order candidates.
    scored: Vec<(Vec<usize>, usize)>,
    /// (order, weight) of the merit's orders.
    orders: Vec<(usize, f64)>,
    /// The merit's prefix range.
    merit_range: (usize, usize),
    aggregate: crate::spec::Aggregate,
    /// The merit's power (1 without a merit).
    power: f64,
}

/// The conditions lowered to rank conditions per column, over the local
/// dimensions `local`.
///
/// # Errors
/// [`Error::TimeLimit`] when `deadline` passes meanwhile; [`Error::Input`]
/// for a shape of more than 64 rows.
fn lower(
    m: usize,
    local: &[usize],
    conds: &[(usize, Condition)],
    deadline: Option<Instant>,
) -> Result<Vec<Vec<Req>>> {
    let index = |d: usize| local.iter().position(|&x| x == d).expect("local dimension");
    let mut reqs: Vec<Vec<Req>> = vec![Vec::new(); m];
    for (ci, (_, c)) in conds.iter().enumerate() {
        if ci % 256 == 255 && deadline.is_some_and(|d| Instant::now() >= d) {
            return Err(Error::TimeLimit {
                reason: format!(
                    "the time limit passed while {} of {} conditions were lowered to rank conditions",
                    ci,
                    conds.len()
                ),
                restarts: 0,
                blocking: None,
            });
        }
        for (col, shapes) in (1..=m).map(|k| c.shapes_at(k)).enumerate() {
            // A soft condition costs its weight times the fraction of its
            // shapes unmet at each prefix (the merit's soft term).
            let weight = c.weight.map_or(0.0, |w| w / shapes.len().max(1) as f64);
            for shape in shapes {
                let rows = c
                    .dims
                    .iter()
                    .zip(&shape)
                    .flat_map(|(&d, &n)| (0..n).map(move |i| (d, i)))
                    .map(|(d, i)| (index(d), i))
                    .collect();
                reqs[col].push(Req {
                    cond: ci,
                    rows,
                    hard: c.is_hard(),
                    weight,
                });
            }
        }
    }
    if reqs.iter().flatten().any(|r| r.rows.len() > 64) {
        return Err(Error::invalid("a shape has more than 64 rows"));
    }
    Ok(reqs)
}

/// The merit's projections of order 2 or more inside `local` (as local
/// indices), with their order's index.
fn scored_within(mr: &crate::spec::Merit, local: &[usize]) -> Vec<(Vec<usize>, usize)> {
    let index = |d: usize| local.iter().position(|&x| x == d).expect("local dimension");
    let mut scored = Vec::new();
    for (oi, &q) in mr.orders().iter().enumerate() {
        for pdims in mr.projections(q) {
            if pdims.len() >= 2 && pdims.iter().all(|d| local.contains(d)) {
                scored.push((pdims.iter().map(|&d| index(d)).collect(), oi));
            }
        }
    }
    scored
}

impl Problem {
    /// # Errors
    /// [`Error::TimeLimit`] when `deadline` passes while the conditions are
    /// lowered; [`Error::Input`] for a shape of more than 64 rows.
    pub(super) fn new(
        spec: &Spec,
        searched: &[usize],
        fixed: &[Option<GenMatrix>],
        conds: &[(usize, Condition)],
        deadline: Option<Instant>,
    ) -> Result<Self> {
        let m = spec.m();
        let mut local: Vec<usize> = searched.to_vec();
        for (_, c) in conds {
            for &d in &c.dims {
                if !local.contains(&d) {
                    local.push(d);
                }
            }
        }
        let n_searched = searched.len();
        let fixed_local: Vec<Option<GenMatrix>> = local.iter().map(|&d| fixed[d].clone()).collect();
        let reqs = lower(m, &local, conds, deadline)?;
        let (scored, orders, merit_range, aggregate) = match spec.merit() {
            Some(mr) => (
                scored_within(mr, &local),
                mr.orders()
                    .iter()
                    .copied()
                    .zip(mr.order_weights().iter().copied())
                    .collect(),
                (mr.from(), mr.to()),
                mr.aggregate(),
            ),
            None => (
                Vec::new(),
                Vec::new(),
                (1, 0),
                crate::spec::Aggregate::MaxThenSum,
            ),
        };
        Ok(Problem {
            field: spec.field(),
            m,
            structure: spec.structure(),
            n_local: local.len(),
            fixed: fixed_local,
            n_searched,
            reqs,
            names: conds
                .iter()
                .map(|(_, c)| (c.name.clone(), c.line))
                .collect(),
            asks: conds
                .iter()
                .map(|(_, c)| {
                    let dims: Vec<&str> = c
                        .dims
                        .iter()
                        .map(|&d| spec.dim_names()[d].as_str())
                        .collect();
                    format!(
                        "({}): t <= {} at k = {}..{}",
                        dims.join(", "),
                        c.t,
                        c.from.max(c.t + 1),
                        c.to
                    )
                })
                .collect(),
            scored,
            orders,
            merit_range,
            aggregate,
            power: spec.merit().map_or(1.0, |mr| mr.power()),
        })
    }

    /// The merit of the internal projections at prefix size `k` (columns
    /// `0..k` assigned in `st`): (first term, tie-break), smaller better.
    fn merit_at(&self, st: &State, k: usize) -> (f64, f64) {
        if self.scored.is_empty() || k < self.merit_range.0 || k > self.merit_range.1 {
            return (0.0, 0.0);
        }
        let mut max = vec![0usize; self.orders.len()];
        let mut sum = vec![0.0f64; self.orders.len()];
        for (dims, oi) in &self.scored {
            let r = if self.field.is_binary() {
                let rows: Vec<&[u64]> = dims.iter().map(|&j| st.rowmask[j].as_slice()).collect();
                crate::verify::tvalue::strength_binary(&rows, k, k, false)
            } else {
                let rows: Vec<&[Digit]> = dims.iter().map(|&j| st.rows_rm[j].as_slice()).collect();
                crate::verify::tvalue::strength_digits(self.field, &rows, self.m, k, k, false)
            };
            let t = k - r;
            max[*oi] = max[*oi].max(t);
            sum[*oi] += crate::spec::power_weight(self.power, t);
        }
        let (mut a, mut b) = (0.0, 0.0);
        for (oi, &(_, w)) in self.orders.iter().enumerate() {
            a += w * max[oi] as f64;
            b += w * sum[oi];
        }
        self.aggregate.terms(a, b, 0.0)
    }

    /// The entry of local dimension `j`, row `i`, column `c` when it is not
    /// a variable.
    fn constant(&self, j: usize, i: usize, c: usize) -> Option<Digit> {
        if let Some(f) = &self.fixed[j] {
            return Some(f.get(i, c));
        }
        match self.structure {
            Structure::UpperTriangular if i == c => Some(1),
            Structure::UpperTriangular if i > c => Some(0),
            _ => None,
        }
    }

    /// Variables of column `c`: (local dim, row) for each.
    fn vars(&self, c: usize) -> Vec<(usize, usize)> {
        let mut v = Vec::new();
        for j in 0..self.n_local {
            for i in 0..self.m {
                if self.constant(j, i, c).is_none() {
                    v.push((j, i));
                }
            }
        }
        v
    }
}

/// The current matrices: `cols[j][c * m + i]` = entry (i, c) of local dim j.
struct State {
    m: usize,
    cols: Vec<Vec<Digit>>,
    /// Base 2: row masks over assigned columns, `rowmask[j][i]`.
    rowmask: Vec<Vec<u64>>,
    /// Other bases: the same entries row-major, `rows_rm[j][i * m + c]`.
    rows_rm: Vec<Vec<Digit>>,
    /// Reused elimination buffer (other bases).
    scratch: std::cell::RefCell<Vec<Digit>>,
}

impl State {
    fn new(n_local: usize, m: usize) -> Self {
        State {
            m,
            cols: vec![vec![0; m * m]; n_local],
            rowmask: vec![vec![0; m]; n_local],
            rows_rm: vec![vec![0; m * m]; n_local],
            scratch: std::cell::RefCell::new(Vec::new()),
        }
    }

    fn assign(&mut self, c: usize, column: &[Digit], binary: bool) {
        let m = self.m;
        for j in 0..self.cols.len() {
            for i in 0..m {
                let v = column[j * m + i];
                self.cols[j][c * m + i] = v;
                if binary {
                    let bit = 1u64 << c;
                    if v == 1 {
                        self.rowmask[j][i] |= bit
                    } else {
                        self.rowmask[j][i] &= !bit
                    }
                } else {
                    self.rows_rm[j][i * m + c] = v;
                }
            }
        }
    }
}

/// What a rank condition asks of the next column.
enum Status {
    Holds,
    /// Coefficients of the null vector, one per row of the shape.
    Form(Vec<Digit>),
    Dead,
}

fn status(p: &Problem, st: &State, req: &Req, c: usize) -> Status {
    let n = req.rows.len();
    if p.field.is_binary() {
        // A shape has at most 64 rows (`lower`); no allocation per shape.
        let mask = crate::field::bits::low_bits(c);
        let mut rows = [0u64; 64];
        for (r, &(j, i)) in rows.iter_mut().zip(&req.rows) {
            *r = st.rowmask[j][i] & mask;
        }
        match crate::linalg::null_space2_summary(&rows[..n]) {
            (0, _) => Status::Holds,
            (1, Some(y)) => Status::Form((0..n).map(|q| ((y >> q) & 1) as Digit).collect()),
            _ => Status::Dead,
        }
    } else {
        // One pass of elimination on [row | e_q], pivots normalized to 1;
        // a row that reduces to zero gives the null vector (its
        // combination part), a second one means rank <= n - 2.
        let f = p.field;
        let w = c + n;
        let mut buf = std::mem::take(&mut *st.scratch.borrow_mut());
        buf.clear();
        buf.resize(n * w, 0);
        let mut pivots: Vec<usize> = Vec::with_capacity(n); // pivot column per stored row
        let mut stored = 0usize;
        let mut found: Option<Vec<Digit>> = None;
        for (q, &(j, i)) in req.rows.iter().enumerate() {
            let base = stored * w;
            for col in 0..c {
                buf[base + col] = st.cols[j][col * st.m + i];
            }
            for e in 0..n {
                buf[base + c + e] = (e == q) as Digit;
            }
            for (s_idx, &pc) in pivots.iter().enumerate() {
                let x = buf[base + pc];
                if x != 0 {
                    let factor = f.neg(x);
                    let (head, tail) = buf.split_at_mut(base);
                    let src = &head[s_idx * w..(s_idx + 1) * w];
                    f.axpy(&mut tail[..w], factor, src);
                }
            }
            match (0..c).find(|&col| buf[base + col] != 0) {
                Some(pc) => {
                    let inv = f.inv(buf[base + pc]).expect("nonzero pivot");
                    f.scale(&mut buf[base..base + w], inv);
                    pivots.push(pc);
                    stored += 1;
                }
                None => {
                    if found.is_some() {
                        *st.scratch.borrow_mut() = buf;
                        return Status::Dead;
                    }
                    found = Some(buf[base + c..base + w].to_vec());
                }
            }
        }
        *st.scratch.borrow_mut() = buf;
        match found {
            None => Status::Holds,
            Some(y) => Status::Form(y),
        }
    }
}

/// A linear form on the new column: Σ coef · var + constant.
struct LinForm {
    terms: Vec<(usize, Digit)>,
    constant: Digit,
    req: usize,
}

fn form_of(
    p: &Problem,
    req: &Req,
    y: &[Digit],
    c: usize,
    var_index: &[Vec<Option<usize>>],
) -> (Vec<(usize, Digit)>, Digit) {
    let f = p.field;
    let mut terms: Vec<(usize, Digit)> = Vec::new();
    let mut constant = 0;
    for (&(j, i), &yq) in req.rows.iter().zip(y) {
        if yq == 0 {
            continue;
        }
        match var_index[j][i] {
            Some(v) => match terms.iter_mut().find(|(x, _)| *x == v) {
                Some(t) => t.1 = f.add(t.1, yq),
                None => terms.push((v, yq)),
            },
            None => constant = f.mul_add(yq, p.constant(j, i, c).expect("constant"), constant),
        }
    }
    terms.retain(|t| t.1 != 0);
    (terms, constant)
}

fn holds(f: Field, form: &LinForm, x: &[Digit]) -> bool {
    let s = form
        .terms
        .iter()
        .fold(form.constant, |acc, &(v, a)| f.mul_add(a, x[v], acc));
    s != 0
}

/// How many candidates of a column a restart keeps.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Keep {
    /// Every one: the search is exhaustive and can prove infeasibility.
    All,
    /// The best few (a sample of the solutions is scored).
    Best(usize),
}

/// Candidates for one column, best first.
struct Node {
    cands: Vec<Vec<Digit>>,
    next: usize,
    exhaustive: bool,
}

/// Why a column has no candidate.
struct Failure {
    /// The column that has no solution (the next one when look-ahead
    /// rejected every candidate of this one).
    column: usize,
    blame: Vec<usize>,
    /// Whether no column can follow the ones before (the hard equations
    /// have no solution, or look-ahead rejected every solution). When
    /// look-ahead rejected a sample of the solutions, another one may
    /// still continue, so the failure proves nothing.
    proved: bool,
}

/// Per (local dim, row), the index of that entry's variable in its column.
type VarIndex = Vec<Vec<Option<usize>>>;

/// The index of each variable of column `c` by (local dim, row), and the
/// variables in order.
fn var_index(p: &Problem, c: usize) -> (Vec<(usize, usize)>, VarIndex) {
    let vars = if c < p.m { p.vars(c) } else { Vec::new() };
    let mut index = vec![vec![None; p.m]; p.n_local];
    for (v, &(j, i)) in vars.iter().enumerate() {
        index[j][i] = Some(v);
    }
    (vars, index)
}

/// The hard and soft forms that column `c` must satisfy (hard) or should
/// (soft), or the condition whose prefix is already dead.
fn column_forms(
    p: &Problem,
    st: &State,
    c: usize,
    var_index: &[Vec<Option<usize>>],
) -> std::result::Result<(Vec<LinForm>, Vec<LinForm>), Failure> {
    let dead = |req: &Req| Failure {
        column: c,
        blame: vec![req.cond],
        proved: true,
    };
    let (mut hard, mut soft) = (Vec::new(), Vec::new());
    for (ri, req) in p.reqs[c].iter().enumerate() {
        match status(p, st, req, c) {
            Status::Holds => {}
            Status::Dead if req.hard => return Err(dead(req)),
            Status::Dead => {}
            Status::Form(y) => {
                let (terms, constant) = form_of(p, req, &y, c, var_index);
                let lf = LinForm {
                    terms,
                    constant,
                    req: ri,
                };
                if lf.terms.is_empty() && lf.constant == 0 && req.hard {
                    return Err(dead(req));
                }
                if req.hard {
                    hard.push(lf)
                } else {
                    soft.push(lf)
                }
            }
        }
    }
    Ok((hard, soft))
}

/// How many solutions a column draws: few when nothing but feasibility
/// orders them.
fn draws(p: &Problem, soft: &[LinForm], merit: bool, ordered: usize) -> usize {
    if soft.is_empty() && (p.scored.is_empty() || !merit) {
        TRIES
    } else {
        ordered
    }
}

/// Base 2: the solutions of the column's affine system — all of them in a
/// random order when there are few (then `true`: exhaustive), else
/// random draws.
fn pool_binary(
    p: &Problem,
    c: usize,
    n_vars: usize,
    (hard, soft): (&[LinForm], &[LinForm]),
    rng: &mut ChaCha8Rng,
    merit: bool,
) -> std::result::Result<(Vec<Vec<Digit>>, bool), Failure> {
    let mut sys = AffineSystem2::new(n_vars);
    for lf in hard {
        // Σ a x + const = 1 over GF(2).
        sys.add_equation(lf.terms.iter().map(|t| t.0), lf.constant == 0);
    }
    let Some(sol) = sys.solve() else {
        let i = sys.first_inconsistent().unwrap_or(0);
        return Err(Failure {
            column: c,
            blame: vec![p.reqs[c][hard[i].req].cond],
            proved: true,
        });
    };
    let free = sol.free_vars().len();
    let to_digits =
        |x: &crate::linalg::Bits| -> Vec<Digit> { (0..n_vars).map(|v| x[v] as Digit).collect() };
    if free <= EXHAUSTIVE_BITS {
        let mut codes: Vec<u64> = (0..1u64 << free).collect();
        shuffle(&mut codes, rng);
        let pool = codes
            .into_iter()
            .map(|code| to_digits(&sol.from_code(code)))
            .collect();
        return Ok((pool, true));
    }
    let n = draws(p, soft, merit, SOFT_DRAWS);
    Ok(((0..n).map(|_| to_digits(&sol.sample(rng))).collect(), false))
}

/// Base b > 2: every assignment that meets the hard forms when there are
/// few (then `true`: exhaustive), else draws by propagation.
fn pool_digits(
    p: &Problem,
    c: usize,
    n_vars: usize,
    (hard, soft): (&[LinForm], &[LinForm]),
    rng: &mut ChaCha8Rng,
    merit: bool,
) -> std::result::Result<(Vec<Vec<Digit>>, bool), Failure> {
    let f = p.field;
    let b = f.base() as u64;
    let total = (0..n_vars).try_fold(1u64, |acc, _| {
        acc.checked_mul(b).filter(|&x| x <= EXHAUSTIVE_ASSIGNMENTS)
    });
    let mut pool: Vec<Vec<Digit>> = Vec::new();
    let exhaustive = total.is_some();
    if let Some(total) = total {
        let mut codes: Vec<u64> = (0..total).collect();
        shuffle(&mut codes, rng);
        for code in codes {
            let mut x = vec![0; n_vars];
            let mut r = code;
            for xv in x.iter_mut() {
                *xv = (r % b) as Digit;
                r /= b;
            }
            if hard.iter().all(|lf| holds(f, lf, &x)) {
                pool.push(x);
            }
        }
    } else {
        let n = draws(p, soft, merit, SOFT_DRAWS / 2);
        for _ in 0..n * 4 {
            if let Some(x) = propagate(f, n_vars, hard, rng) {
                pool.push(x);
                if pool.len() >= n {
                    break;
                }
            }
        }
    }
    if pool.is_empty() {
        // Every hard condition with a say in this column shares the blame.
        let mut blame: Vec<usize> = hard.iter().map(|lf| p.reqs[c][lf.req].cond).collect();
        blame.sort_unstable();
        blame.dedup();
        // A sample that found no assignment proves nothing.
        return Err(Failure {
            column: c,
            blame,
            proved: exhaustive,
        });
    }
    Ok((pool, exhaustive))
}

/// Column `c` with these variable values, every entry filled in.
fn expand(p: &Problem, c: usize, var_index: &[Vec<Option<usize>>], x: &[Digit]) -> Vec<Digit> {
    let m = p.m;
    let mut col = vec![0; p.n_local * m];
    for j in 0..p.n_local {
        for i in 0..m {
            col[j * m + i] = match var_index[j][i] {
                Some(v) => x[v],
                None => p.constant(j, i, c).expect("constant"),
            };
        }
    }
    col
}

/// With column `c` assigned in `st`, the freedom it leaves column `c + 1`
/// (base 2: the free variables of its hard system; other bases: the hard
/// shapes already independent there), or `None` when it kills a hard
/// shape of the next prefix (the condition joins `blame`).
fn look_ahead(
    p: &Problem,
    st: &State,
    c: usize,
    next_index: &[Vec<Option<usize>>],
    n_next: usize,
    blame: &mut Vec<usize>,
) -> Option<f64> {
    let mut slack = 0.0;
    // Base 2: the next column's hard equations, to check that they are
    // consistent and to count its free variables.
    let mut next_sys = p.field.is_binary().then(|| AffineSystem2::new(n_next));
    let mut eq_conds: Vec<usize> = Vec::new();
    for req in p.reqs[c + 1].iter().filter(|r| r.hard) {
        match status(p, st, req, c + 1) {
            Status::Dead => {
                blame.push(req.cond);
                return None;
            }
            Status::Holds => slack += 1.0,
            Status::Form(y) => {
                if let Some(sys) = next_sys.as_mut() {
                    let (terms, constant) = form_of(p, req, &y, c + 1, next_index);
                    if terms.is_empty() && constant == 0 {
                        blame.push(req.cond);
                        return None;
                    }
                    sys.add_equation(terms.iter().map(|t| t.0), constant == 0);
                    eq_conds.push(req.cond);
                }
            }
        }
    }
    let Some(sys) = next_sys else {
        return Some(slack);
    };
    match sys.solve() {
        None => {
            let first = sys.first_inconsistent().unwrap_or(0);
            blame.extend(eq_conds.get(first).copied());
            None
        }
        // More freedom in the next column: a better bet.
        Some(sol) => Some(sol.free_vars().len() as f64),
    }
}

/// A scored candidate column: (soft weight lost at this prefix, freedom
/// left to the next column, the column).
type Scored = (f64, f64, Vec<Digit>);

/// Most freedom for the next column first; among the `MERIT_SCORED` with
/// the most freedom, equal freedom is ordered by the merit at this prefix
/// (internal projections and soft conditions); the rest keep their order.
fn order_candidates(
    p: &Problem,
    st: &mut State,
    c: usize,
    mut scored: Vec<Scored>,
    merit: bool,
    has_soft: bool,
) -> Vec<Scored> {
    scored.sort_by(|a, b| b.1.total_cmp(&a.1));
    let head = if merit || has_soft {
        scored.len().min(MERIT_SCORED)
    } else {
        0
    };
    let binary = p.field.is_binary();
    let mut keyed: Vec<((f64, f64), Scored)> = scored
        .drain(..head)
        .map(|cand| {
            st.assign(c, &cand.2, binary);
            let (a, b) = if merit {
                p.merit_at(st, c + 1)
            } else {
                (0.0, 0.0)
            };
            ((a + cand.0, b), cand)
        })
        .collect();
    // Freedom for the next column first (feasibility), then the merit.
    keyed.sort_by(|x, y| {
        y.1.1
            .total_cmp(&x.1.1)
            .then(x.0.0.total_cmp(&y.0.0))
            .then(x.0.1.total_cmp(&y.0.1))
    });
    keyed.into_iter().map(|(_, c)| c).chain(scored).collect()
}

/// Candidates for column `c`, best first: the solutions of its hard forms
/// (all of them, or draws), those that leave the next column no solution
/// dropped. `merit`: order them by the merit at this prefix too (the
/// first descent of a restart; backtracking is about feasibility).
fn candidates(
    p: &Problem,
    st: &mut State,
    c: usize,
    rng: &mut ChaCha8Rng,
    keep: Keep,
    merit: bool,
) -> std::result::Result<Node, Failure> {
    let m = p.m;
    let (vars, index) = var_index(p, c);
    let (hard, soft) = column_forms(p, st, c, &index)?;
    let forms = (hard.as_slice(), soft.as_slice());
    let (mut pool, exhaustive) = if p.field.is_binary() {
        pool_binary(p, c, vars.len(), forms, rng, merit)?
    } else {
        pool_digits(p, c, vars.len(), forms, rng, merit)?
    };
    let (next_vars, next_index) = var_index(p, c + 1);
    let binary = p.field.is_binary();
    // A restart that keeps a few candidates scores a random sample of them.
    if keep != Keep::All {
        pool.truncate(SCORED);
    }
    let mut scored: Vec<Scored> = Vec::with_capacity(pool.len());
    // Conditions that rejected candidates in the look-ahead, for the
    // message when every candidate is rejected.
    let mut ahead_blame: Vec<usize> = Vec::new();
    for x in pool {
        let soft_lost: f64 = soft
            .iter()
            .filter(|lf| !holds(p.field, lf, &x))
            .map(|lf| p.reqs[c][lf.req].weight)
            .sum();
        let col = expand(p, c, &index, &x);
        let mut slack = 0.0;
        if c + 1 < m {
            st.assign(c, &col, binary);
            match look_ahead(p, st, c, &next_index, next_vars.len(), &mut ahead_blame) {
                Some(x) => slack = x,
                None => continue,
            }
        }
        scored.push((soft_lost, slack, col));
    }
    let mut scored = order_candidates(p, st, c, scored, merit, !soft.is_empty());
    // Only a search that keeps every candidate can prove anything.
    let exhaustive = exhaustive && keep == Keep::All;
    if scored.is_empty() && c + 1 < m {
        ahead_blame.sort_unstable();
        ahead_blame.dedup();
        return Err(Failure {
            column: c + 1,
            blame: ahead_blame,
            proved: exhaustive,
        });
    }
    if let Keep::Best(n) = keep {
        scored.truncate(n);
    }
    Ok(Node {
        cands: scored.into_iter().map(|t| t.2).collect(),
        next: 0,
        exhaustive,
    })
}

/// Random assignment with propagation: variables in random order; when a
/// form has one unassigned variable left, the value that would zero it is
/// forbidden. A conflict (every value forbidden) backs up to the previous
/// variable, within a small step budget.
fn propagate(
    f: Field,
    n_vars: usize,
    hard: &[LinForm],
    rng: &mut ChaCha8Rng,
) -> Option<Vec<Digit>> {
    let mut order: Vec<usize> = (0..n_vars).collect();
    shuffle(&mut order, rng);
    let mut pos_of = vec![0usize; n_vars];
    for (p, &v) in order.iter().enumerate() {
        pos_of[v] = p;
    }
    // Each form is checked at its last variable in the order.
    let mut closing: Vec<Vec<usize>> = vec![Vec::new(); n_vars];
    for (k, lf) in hard.iter().enumerate() {
        if let Some(&(v, _)) = lf.terms.iter().max_by_key(|t| pos_of[t.0]) {
            closing[pos_of[v]].push(k);
        } else if lf.constant == 0 {
            return None;
        }
    }
    let b = f.base();
    let mut x: Vec<Digit> = vec![0; n_vars];
    // Per position: the values still to try, in random order.
    let mut todo: Vec<Vec<Digit>> = Vec::with_capacity(n_vars);
    let mut steps = 0usize;
    let allowed = |x: &[Digit], p: usize, rng: &mut ChaCha8Rng| -> Vec<Digit> {
        let v = order[p];
        let mut forbidden: Vec<Digit> = Vec::new();
        for &k in &closing[p] {
            let lf = &hard[k];
            let rest = lf
                .terms
                .iter()
                .filter(|t| t.0 != v)
                .fold(lf.constant, |acc, &(u, a)| f.mul_add(a, x[u], acc));
            let a = lf.terms.iter().find(|t| t.0 == v).expect("term").1;
            forbidden.push(f.mul(f.neg(rest), f.inv(a).expect("nonzero coefficient")));
        }
        let mut vals: Vec<Digit> = (0..b).filter(|d| !forbidden.contains(d)).collect();
        shuffle(&mut vals, rng);
        vals
    };
    todo.push(allowed(&x, 0, rng));
    loop {
        let p = todo.len() - 1;
        match todo[p].pop() {
            Some(val) => {
                x[order[p]] = val;
                if p + 1 == n_vars {
                    return Some(x);
                }
                let next = allowed(&x, p + 1, rng);
                todo.push(next);
            }
            None => {
                todo.pop();
                steps += 1;
                if todo.is_empty() || steps > 64 {
                    return None;
                }
            }
        }
    }
}

fn shuffle<T>(v: &mut [T], rng: &mut ChaCha8Rng) {
    for i in (1..v.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        v.swap(i, j);
    }
}

enum Outcome {
    Found(Vec<Vec<Digit>>),
    /// Every candidate of every column was enumerated: no solution.
    Proved {
        column: usize,
        blame: Vec<usize>,
    },
    Budget,
}

struct RunStats {
    backtracks: u64,
    /// Candidates assigned, the unit of the restart's budget and cap.
    nodes: u64,
    deepest: usize,
    blame_counts: Vec<u64>,
    deepest_blame: (usize, Vec<usize>),
}

#[allow(clippy::too_many_arguments)] // one restart's whole context, passed once
fn one_restart(
    p: &Problem,
    rng: &mut ChaCha8Rng,
    tries: Keep,
    (budget, max_nodes): (u64, u64),
    deadline: Option<Instant>,
    cancelled: &dyn Fn() -> bool,
    stats: &mut RunStats,
    progress: &dyn Fn(usize, u64),
) -> Outcome {
    let m = p.m;
    let mut st = State::new(p.n_local, m);
    let mut stack: Vec<Node> = Vec::new();
    let mut all_exhaustive = true;
    loop {
        let c = stack.len();
        if c == m {
            return Outcome::Found(st.cols);
        }
        // The merit orders candidates on the first descent only.
        match candidates(p, &mut st, c, rng, tries, stats.nodes <= m as u64) {
            Ok(node) => {
                all_exhaustive &= node.exhaustive;
                stack.push(node);
            }
            Err(fail) => {
                all_exhaustive &= fail.proved;
                for &b in &fail.blame {
                    stats.blame_counts[b] += 1;
                }
                if fail.column >= stats.deepest_blame.0 {
                    stats.deepest_blame = (fail.column, fail.blame.clone());
                }
                stack.push(Node {
                    cands: Vec::new(),
                    next: 0,
                    exhaustive: fail.proved,
                });
            }
        }
        if c + 1 > stats.deepest {
            stats.deepest = c + 1;
        }
        // Advance to the next untried candidate, backing up as needed.
        loop {
            if stack.is_empty() {
                return if all_exhaustive {
                    let (column, blame) = stats.deepest_blame.clone();
                    Outcome::Proved { column, blame }
                } else {
                    Outcome::Budget
                };
            }
            let depth = stack.len() - 1;
            let top = stack.last_mut().expect("nonempty");
            if top.next < top.cands.len() {
                let cand = std::mem::take(&mut top.cands[top.next]);
                top.next += 1;
                st.assign(depth, &cand, p.field.is_binary());
                stats.nodes += 1;
                // Nodes cost far more than a progress call (the caller
                // limits its own redraws).
                progress(stats.deepest, stats.backtracks);
                if cancelled()
                    || stats.nodes >= max_nodes
                    || deadline.is_some_and(|d| Instant::now() >= d)
                {
                    return Outcome::Budget;
                }
                break;
            }
            stack.pop();
            stats.backtracks += 1;
            // A proof may take longer than a random restart, but not forever.
            if (stats.nodes >= budget && !all_exhaustive)
                || stats.nodes >= budget.saturating_mul(64)
            {
                return Outcome::Budget;
            }
        }
    }
}

/// What [`run`] found.
pub(super) struct RunOutput {
    pub matrices: Vec<GenMatrix>,
    pub restarts: u64,
    pub backtracks: u64,
    pub nodes: u64,
}

/// Search with restarts until a solution, a proof, or the deadline.
/// Where one block's search is.
#[derive(Clone, Copy, Debug)]
pub(super) struct SearchProgress {
    pub restarts: u64,
    pub column: usize,
}

/// Where a search may give up before a solution or a proof, for a
/// caller that has another way: `None` from [`run`] once `restarts`
/// restarts found nothing, and (with `nodes`) each restart given up
/// after that many nodes. Both count work, not time, so the outcome
/// depends on the seed alone.
#[derive(Clone, Copy, Debug)]
pub(super) struct Cap {
    pub restarts: u64,
    pub nodes: Option<u64>,
}

impl Cap {
    /// At most `restarts` restarts of the usual size.
    pub(super) fn restarts(restarts: u64) -> Self {
        Cap {
            restarts,
            nodes: None,
        }
    }
}

/// Search with restarts until a solution, a proof, or the deadline, on the
/// current thread pool. With a [`Cap`], `None` once it is reached
/// (restarts are judged in index order, so this does not depend on the
/// thread count).
pub(super) fn run(
    p: &Problem,
    seed: u64,
    deadline: Option<Instant>,
    cap: Option<Cap>,
    progress: &(dyn Fn(SearchProgress) + Sync),
) -> Result<Option<RunOutput>> {
    let mut backtracks = 0u64;
    let mut nodes = 0u64;
    let mut blame_total = vec![0u64; p.names.len()];
    let mut first = 0u64;
    loop {
        // No restart past the cap runs: it could not be used.
        let size = cap.map_or(batch_size(), |c| batch_size().min(c.restarts - first));
        let max_nodes = cap.and_then(|c| c.nodes).unwrap_or(u64::MAX);
        let results = restarts(p, seed, first..first + size, deadline, max_nodes, progress);
        for (i, (out, stats)) in results.into_iter().enumerate() {
            backtracks += stats.backtracks;
            nodes += stats.nodes;
            for (t, b) in blame_total.iter_mut().zip(&stats.blame_counts) {
                *t += b;
            }
            match out {
                Outcome::Found(cols) => {
                    return Ok(Some(RunOutput {
                        matrices: found_matrices(p, &cols)?,
                        restarts: first + i as u64 + 1,
                        backtracks,
                        nodes,
                    }));
                }
                Outcome::Proved { column, blame } => return Err(proof(p, column, &blame)),
                Outcome::Budget => {}
            }
        }
        first += size;
        // The cap before the deadline: a capped caller has another way,
        // so a search the time limit cut gives way to it too.
        if cap.is_some_and(|c| first >= c.restarts) {
            return Ok(None);
        }
        if deadline.is_some_and(|d| Instant::now() >= d) {
            return Err(out_of_time(p, first, &blame_total));
        }
    }
}

/// Restarts `range` of one batch, in parallel, in order. A restart gives
/// up once a lower-index one has succeeded: it could not win, and the
/// winner does not depend on timing.
fn restarts(
    p: &Problem,
    seed: u64,
    range: std::ops::Range<u64>,
    deadline: Option<Instant>,
    max_nodes: u64,
    progress: &(dyn Fn(SearchProgress) + Sync),
) -> Vec<(Outcome, RunStats)> {
    let won = AtomicU64::new(u64::MAX);
    crate::par::map_in_order(range.collect(), |restart| {
        // The stream of restart i depends on (seed, i) only.
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ restart.wrapping_mul(0x9e37_79b9_7f4a_7c15));
        let mut stats = RunStats {
            backtracks: 0,
            nodes: 0,
            deepest: 0,
            blame_counts: vec![0; p.names.len()],
            deepest_blame: (0, Vec::new()),
        };
        // A budget that grows with the restart index, so long searches
        // (and proofs) get their chance.
        let budget = 400 * (1 + restart / 8) * p.m as u64;
        // Every fourth restart (3, 7, ...) keeps every candidate (and can prove
        // infeasibility); the others try a few, best first.
        let tries = match (restart % 4 == 3, p.field.is_binary()) {
            (true, _) => Keep::All,
            (false, true) => Keep::Best(TRIES_BINARY),
            (false, false) => Keep::Best(TRIES),
        };
        let cancelled = || won.load(Ordering::Relaxed) < restart;
        let out = one_restart(
            p,
            &mut rng,
            tries,
            (budget, max_nodes),
            deadline,
            &cancelled,
            &mut stats,
            &|col, _| {
                progress(SearchProgress {
                    restarts: restart + 1,
                    column: col,
                })
            },
        );
        if matches!(out, Outcome::Found(_)) {
            won.fetch_min(restart, Ordering::Relaxed);
        }
        (out, stats)
    })
}

/// The searched dimensions' matrices of a found solution.
fn found_matrices(p: &Problem, cols: &[Vec<Digit>]) -> Result<Vec<GenMatrix>> {
    cols.iter()
        .take(p.n_searched)
        .enumerate()
        .map(|(j, entries)| match &p.fixed[j] {
            Some(f) => Ok(f.clone()),
            None => matrix_of(p.field, p.m, entries),
        })
        .collect()
}

/// The error for an exhaustive search that found no column `column`.
fn proof(p: &Problem, column: usize, blame: &[usize]) -> Error {
    let names: Vec<String> = blame.iter().map(|&b| describe(&p.names[b])).collect();
    let structure = match p.structure {
        Structure::UpperTriangular => "upper-triangular ",
        Structure::Full => "",
    };
    Error::Infeasible {
        reason: format!(
            "no {structure}solution: an exhaustive search over the first {} columns finds no column {} \
             (prefix size k = {}) satisfying {}",
            column,
            column,
            column + 1,
            if names.is_empty() {
                "the conditions".to_string()
            } else {
                names.join(" + ")
            }
        ),
        column: Some(column),
        conditions: names,
    }
}

/// The error for a deadline reached after `restarts` restarts, naming the
/// conditions that blocked most by line and projection (a group line's
/// conditions share the line, so the projection says which one).
fn out_of_time(p: &Problem, restarts: u64, blame_total: &[u64]) -> Error {
    let mut ranked: Vec<(usize, u64)> = blame_total
        .iter()
        .copied()
        .enumerate()
        .filter(|&(_, b)| b > 0)
        .collect();
    ranked.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
    let worst = ranked.first().copied();
    let one = |&(i, b): &(usize, u64)| {
        format!(
            "`{}`, projection {} ({b} dead ends)",
            describe(&p.names[i]),
            p.asks[i]
        )
    };
    let what = match ranked.len() {
        0 => "no condition blocked".to_string(),
        1 => format!("{} blocked", one(&ranked[0])),
        _ => format!(
            "{} blocked most; then {}",
            one(&ranked[0]),
            ranked[1..ranked.len().min(3)]
                .iter()
                .map(one)
                .collect::<Vec<_>>()
                .join(", ")
        ),
    };
    Error::TimeLimit {
        reason: format!("no solution after {restarts} restarts; {what}"),
        restarts,
        blocking: worst.map(|(i, _)| describe(&p.names[i])),
    }
}

fn describe(name: &(String, Option<usize>)) -> String {
    match name.1 {
        Some(l) => format!("{} (line {l})", name.0),
        None => name.0.clone(),
    }
}

fn matrix_of(field: Field, m: usize, entries: &[Digit]) -> Result<GenMatrix> {
    let mut c = GenMatrix::zeros(field, m, m)?;
    for col in 0..m {
        for row in 0..m {
            c.set(row, col, entries[col * m + row]);
        }
    }
    Ok(c)
}
