//! The solver (docs/design.md §2 and §9): meet every hard condition exactly,
//! then make every projection the merit scores as good as the search can.
//!
//! A solve is a plan of passes:
//! 1. **Bounds**: theorems that rule a spec out before any search, and
//!    hard conditions on given (fixed) dimensions alone, checked as they
//!    are.
//! 2. **Blocks**: dimensions linked by hard conditions form a block (soft
//!    conditions link nothing: they are merit terms). A hard condition that
//!    holds only at the final size may be reduced to a progressive one plus
//!    a reversed identity (Hammersley's construction), but only where
//!    nothing scores that dimension's prefixes — or where the condition
//!    cannot hold progressively, with a warning.
//! 3. **Internal solutions**: each block's hard conditions are solved
//!    column by column (`search`: one affine system per column in base 2,
//!    propagation in base b), its busiest dimension fixed to the identity
//!    (right-multiplying every matrix of a block by one invertible
//!    upper-triangular matrix changes none of its conditions), candidates
//!    ordered by the merit of the block's own projections at each prefix.
//! 4. **Orientations**: a block's solution times a unit upper-triangular T
//!    keeps its own conditions and changes every projection it shares with
//!    other blocks. Component by component, each block takes the (internal
//!    solution, T) that gives the best merit with the blocks placed before
//!    it; T is drawn from Sobol' direction numbers (base 2: a primitive
//!    polynomial and random initial numbers, the space Joe and Kuo and
//!    LatNet Builder search) or at random. With no given dimension, the
//!    first block keeps T = identity: one common right factor of the whole
//!    net changes nothing at all.
//! 5. **Improvement**: further passes redraw each block (new T, small
//!    changes of the current T, new internal solutions) against all the
//!    others and keep what improves the merit — a fixed number of passes,
//!    or until the time limit (the anytime mode).
//! 6. **Polish**: each orientable block's last three columns are chosen
//!    again with every other column of the net fixed (column c plus any
//!    combination of the columns before it keeps every rank condition
//!    within the block). Base 2: a beam of four partial tails, each
//!    candidate column — every combination, or 2^15 of them — screened at
//!    its own prefix by null-vector forms evaluated 64 candidates at a
//!    time; other bases: a few drawn columns within a work budget. Judged
//!    first by how far each (order, prefix) cell is above 1.1x Joe–Kuo
//!    Sobol's sum or its max + 1 (issue 8's rule), then by the excess
//!    over Sobol', then by the merit; a block's new tail is kept only when
//!    the exact merit of the whole net says it is better. The prefixes
//!    below the tail are untouched.
//! 7. **Sobol' floor** (base 2): a block whose own Joe–Kuo matrices (spec
//!    dimension d = Sobol' dimension d) meet its hard conditions has them
//!    as a candidate, and a lone dimension starts from its own; where
//!    Joe–Kuo Sobol' meets every hard condition, the result is no worse
//!    than Sobol' on the merit (Sobol' is returned if the search ends
//!    behind it).
//!
//! Every candidate is scored by the exact t-values of the projections it
//! touches (`score`); every step is reproducible from the seed alone
//! (candidate i of block j in pass p draws from a stream of (seed, p, j,
//! i); parallel evaluation keeps the lowest index among equals), except
//! where a time limit cuts the passes. The result is checked by
//! [`crate::verify::spec_check::check_spec`], which shares no code with the
//! search, before it is returned.

mod lines;
mod orient;
mod score;
mod search;

use std::time::{Duration, Instant};

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Serialize;

use lines::Lines;
use score::{Rows, Scorer, Value};

use crate::error::{Error, Result};
use crate::field::Field;
use crate::net::{DigitalNet, GenMatrix, JoeKuoEntry, JoeKuoTable};
use crate::spec::{Condition, ShapeFilter, Spec, Structure};
use crate::verify::spec_check::{SpecReport, check_spec};

/// How to search.
#[derive(Clone, Debug)]
pub struct SolveOptions {
    /// Overrides the spec's seed.
    pub seed: Option<u64>,
    /// Worker threads (default: rayon's pool). The result does not depend
    /// on it.
    pub threads: Option<usize>,
    /// Search until this much time has passed: without a net that meets
    /// the hard conditions by then, [`Error::TimeLimit`]; with one, the
    /// merit optimisation stops there and the best net found is returned
    /// (its [`Solution::cut`] says how far it got). Without a limit the
    /// optimisation runs a fixed number of passes.
    pub time_limit: Option<Duration>,
    /// Scales the candidates and passes of the merit optimisation (1 =
    /// the default; 0 keeps only the first feasible net's construction).
    pub effort: f64,
}

impl Default for SolveOptions {
    fn default() -> Self {
        SolveOptions {
            seed: None,
            threads: None,
            time_limit: None,
            effort: 1.0,
        }
    }
}

/// Which pass a solve is in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Solving a block's hard conditions and placing it.
    Construct,
    /// Redrawing blocks to improve the merit.
    Improve,
}

/// What a progress callback sees.
#[derive(Clone, Copy, Debug)]
pub struct SolveProgress {
    /// The pass.
    pub phase: Phase,
    /// Index of the block being worked on.
    pub block: usize,
    /// Number of blocks.
    pub n_blocks: usize,
    /// Improvement passes done.
    pub pass: usize,
    /// Deepest column reached by the current block's hard search (1-based).
    pub column: usize,
    /// Columns to fill.
    pub n_cols: usize,
    /// Restarts of the current block's hard search.
    pub restarts: u64,
    /// Candidates scored so far.
    pub candidates: u64,
    /// The merit of the blocks placed so far: (first term, tie-break).
    pub merit: Option<(f64, f64)>,
}

/// Search statistics.
#[derive(Clone, Debug, Default, PartialEq, Serialize)]
pub struct SolveStats {
    /// Wall time.
    pub seconds: f64,
    /// Restarts of the hard searches, over all blocks.
    pub restarts: u64,
    /// Backtracks of the hard searches.
    pub backtracks: u64,
    /// Blocks of hard-linked dimensions (free dimensions are blocks of one).
    pub blocks: usize,
    /// Candidates scored.
    pub candidates: u64,
    /// Improvement passes completed.
    pub passes: usize,
    /// Candidates that replaced a block during improvement.
    pub improvements: u64,
    /// Rounds of placement and improvement (more than one only under a
    /// time limit).
    pub rounds: usize,
}

/// Where a time limit stopped the optimisation.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Cut {
    /// Improvement passes completed before the limit.
    pub passes_done: usize,
    /// Passes the default plan has (`None`: unbounded, the anytime mode).
    pub passes_planned: Option<usize>,
    /// Candidates scored.
    pub candidates: u64,
}

/// Something about the net a user should know.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Warning {
    /// The dimensions concerned.
    pub dims: Vec<usize>,
    /// The prefix sizes concerned.
    pub prefixes: Vec<usize>,
    /// `Some(conditions)` when the hard conditions force it.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub forced_by: Option<Vec<String>>,
    /// A sentence.
    pub message: String,
}

/// A solved spec.
#[derive(Clone, Debug)]
pub struct Solution {
    /// The matrices (`rows` x `m`, one per dimension of the spec).
    pub net: DigitalNet,
    /// Every condition and the merit, as the independent checker found
    /// them.
    pub report: SpecReport,
    /// Statistics.
    pub stats: SolveStats,
    /// `Some` when the time limit stopped the optimisation.
    pub cut: Option<Cut>,
    /// Degenerate projections and what forced them.
    pub warnings: Vec<Warning>,
}

/// Bounds known from theory, checked before any search.
fn check_bounds(spec: &Spec) -> Result<()> {
    let b = spec.field().base() as usize;
    let fixed: Vec<usize> = spec.fixed().iter().map(|(d, _)| *d).collect();
    for c in spec.conditions().iter().filter(|c| c.is_hard() && c.t == 0) {
        let q = c.dims.len();
        let where_ = c.line.map_or(String::new(), |l| format!(" (line {l})"));
        if c.shapes == ShapeFilter::All && c.to >= 2 && q > b + 1 {
            return Err(Error::infeasible(
                format!(
                    "`{}`{where_} asks for a (0,{},{q})-net in base {b}, but a (0,m,s)-net with m >= 2 needs s <= b + 1 = {}",
                    c.name,
                    c.to,
                    b + 1
                ),
                vec![describe(c)],
            ));
        }
        // The shapes at k = 2 that take one digit of two dimensions (every
        // filter but multiples of 2 or more keeps them).
        let mut two_ones = vec![0; q];
        two_ones[..2.min(q)].fill(1);
        if spec.structure() == Structure::UpperTriangular
            && c.from <= 2
            && c.to >= 2
            && q > b
            && c.allows(&two_ones)
            && c.dims.iter().all(|d| !fixed.contains(d))
        {
            return Err(Error::infeasible(
                format!(
                    "`{}`{where_} asks for t = 0 at k = 2 on {q} dimensions in base {b}: with upper-triangular matrices \
                     the rows (1, a_j) of all {q} dimensions must be pairwise independent, so at most b = {b} \
                     dimensions (pigeonhole; a (0,s)-sequence needs s <= b)",
                    c.name
                ),
                vec![describe(c)],
            ));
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

/// A random unit upper-triangular m x m matrix.
fn random_triangular(field: Field, m: usize, rng: &mut ChaCha8Rng) -> Rows {
    if field.is_binary() {
        Rows::Binary(
            (0..m)
                .map(|i| {
                    let above =
                        !crate::field::bits::low_bits(i + 1) & crate::field::bits::low_bits(m);
                    (1u64 << i) | (rng.next_u64() & above)
                })
                .collect(),
        )
    } else {
        let mut d = vec![0; m * m];
        for i in 0..m {
            d[i * m + i] = 1;
            for c in i + 1..m {
                d[i * m + c] = field.reduce(rng.next_u64());
            }
        }
        Rows::Digits(d)
    }
}

/// The m x m identity.
fn identity_rows(field: Field, m: usize) -> Rows {
    if field.is_binary() {
        Rows::Binary((0..m).map(|i| 1u64 << i).collect())
    } else {
        let mut d = vec![0; m * m];
        for i in 0..m {
            d[i * m + i] = 1;
        }
        Rows::Digits(d)
    }
}

/// `a · b` for m x m matrices.
fn mul_rows(field: Field, m: usize, a: &Rows, b: &Rows) -> Rows {
    match (a, b) {
        (Rows::Binary(a), Rows::Binary(b)) => Rows::Binary(
            a.iter()
                .map(|&row| {
                    let mut out = 0u64;
                    let mut bits = row;
                    while bits != 0 {
                        let l = bits.trailing_zeros() as usize;
                        out ^= b[l];
                        bits &= bits - 1;
                    }
                    out
                })
                .collect(),
        ),
        (Rows::Digits(a), Rows::Digits(b)) => {
            let mut out = vec![0; m * m];
            for i in 0..m {
                for l in 0..m {
                    let x = a[i * m + l];
                    if x != 0 {
                        field.axpy(&mut out[i * m..(i + 1) * m], x, &b[l * m..(l + 1) * m]);
                    }
                }
            }
            Rows::Digits(out)
        }
        _ => unreachable!("one base"),
    }
}

/// The right factor a block's internal solution is multiplied by.
#[derive(Clone, Debug, PartialEq)]
enum Orientation {
    /// T = I.
    Identity,
    /// Sobol' matrix of a primitive polynomial (the one of Joe–Kuo
    /// dimension `poly`) with these initial direction numbers.
    Sobol { poly: usize, initial: Vec<u64> },
    /// Any unit upper-triangular matrix.
    Free(Rows),
}

impl Orientation {
    fn rows(&self, field: Field, m: usize) -> Rows {
        match self {
            Orientation::Identity => identity_rows(field, m),
            Orientation::Sobol { poly, initial } => {
                let base = &JoeKuoTable::embedded().entries()[poly - 1];
                let table = JoeKuoTable::from_entries(vec![JoeKuoEntry {
                    degree: base.degree,
                    coefficients: base.coefficients,
                    initial: initial.clone(),
                }]);
                let c = table
                    .matrix(1, m, m)
                    .expect("Sobol' matrices of at most 64 columns");
                Rows::of(&c, m)
            }
            Orientation::Free(r) => r.clone(),
        }
    }
}

/// A hard-linked set of dimensions and how it may be searched.
#[derive(Clone, Debug)]
struct Block {
    dims: Vec<usize>,
    /// The hard conditions whose searched dimensions are in the block.
    hard: Vec<(usize, Condition)>,
    /// Its solutions may be multiplied on the right by any unit
    /// upper-triangular T (no given matrix is involved).
    orientable: bool,
    /// Holds the net's one free right factor: T stays the identity.
    anchored: bool,
    /// Index among the orientable, unanchored blocks (for its pool of
    /// Sobol' polynomials).
    slot: usize,
}

/// One candidate for a block: its internal solution and orientation.
#[derive(Clone, Debug)]
struct Placement {
    /// Index into the block's internal solutions.
    internal: usize,
    orientation: Orientation,
}

/// Everything the passes share.
struct Plan<'a> {
    spec: &'a Spec,
    field: Field,
    m: usize,
    /// Given matrices and reductions, per dimension.
    fixed: Vec<Option<GenMatrix>>,
    blocks: Vec<Block>,
    deadline: Option<Instant>,
}

/// The hard search's statistics of one block.
#[derive(Default)]
struct InternalStats {
    restarts: u64,
    backtracks: u64,
}

impl Plan<'_> {
    /// One internal solution of block `b` from stream `stream`: matrices
    /// for its dimensions (in `dims` order).
    ///
    /// With `max_restarts` (a block that already has a solution), `None`
    /// when a search finds nothing in that many restarts.
    fn internal(
        &self,
        b: usize,
        stream: u64,
        stats: &mut InternalStats,
        max_restarts: Option<u64>,
        progress: &(dyn Fn(search::SearchProgress) + Sync),
    ) -> Result<Option<Vec<Rows>>> {
        let block = &self.blocks[b];
        let (field, m) = (self.field, self.m);
        if block.hard.is_empty() {
            // Nothing to satisfy: the identity, which its orientation turns
            // into anything (or a random triangular matrix when it has none).
            let mut rng = ChaCha8Rng::seed_from_u64(stream);
            return Ok(Some(
                block
                    .dims
                    .iter()
                    .map(|_| {
                        if block.orientable || block.anchored {
                            identity_rows(field, m)
                        } else {
                            random_triangular(field, m, &mut rng)
                        }
                    })
                    .collect(),
            ));
        }
        let mut gfixed = self.fixed.clone();
        let mut out: Vec<Option<Rows>> = vec![None; self.spec.n_dims()];
        let parts: Vec<Vec<usize>> = if block.orientable || block.anchored {
            // Symmetry breaking: the busiest dimension is the identity; the
            // rest may fall apart into parts that only met in it.
            let busiest = *block
                .dims
                .iter()
                .max_by_key(|&&d| {
                    let n = block
                        .hard
                        .iter()
                        .filter(|(_, c)| c.dims.contains(&d))
                        .count();
                    (n, std::cmp::Reverse(d))
                })
                .expect("a block has a dimension");
            let id = GenMatrix::identity(field, m, m)?;
            gfixed[busiest] = Some(id);
            out[busiest] = Some(identity_rows(field, m));
            let rest: Vec<usize> = block
                .dims
                .iter()
                .copied()
                .filter(|&d| d != busiest)
                .collect();
            components(&rest, &block.hard, &gfixed)
        } else {
            vec![block.dims.clone()]
        };
        for (pi, part) in parts.iter().enumerate() {
            let pm: Vec<(usize, Condition)> = block
                .hard
                .iter()
                .filter(|(_, c)| {
                    c.dims.iter().any(|d| part.contains(d))
                        && c.dims
                            .iter()
                            .all(|d| part.contains(d) || gfixed[*d].is_some())
                })
                .cloned()
                .collect();
            if pm.is_empty() {
                let mut rng = ChaCha8Rng::seed_from_u64(stream ^ (pi as u64) << 32);
                for &d in part {
                    out[d] = Some(random_triangular(field, m, &mut rng));
                    gfixed[d] = Some(out[d].as_ref().expect("set").to_matrix(field, m)?);
                }
                continue;
            }
            let problem = search::Problem::new(self.spec, part, &gfixed, &pm, self.deadline)?;
            let Some(got) = search::run(
                &problem,
                stream.wrapping_add((pi as u64) << 20),
                self.deadline,
                max_restarts,
                progress,
            )?
            else {
                return Ok(None);
            };
            stats.restarts += got.restarts;
            stats.backtracks += got.backtracks;
            for (local, &d) in part.iter().enumerate() {
                out[d] = Some(Rows::of(&got.matrices[local], m));
                gfixed[d] = Some(got.matrices[local].clone());
            }
        }
        Ok(Some(
            block
                .dims
                .iter()
                .map(|&d| out[d].take().expect("every dimension of the block solved"))
                .collect(),
        ))
    }

    /// The block's matrices for a placement.
    fn matrices(&self, b: usize, internal: &[Rows], o: &Orientation) -> Vec<(usize, Rows)> {
        let block = &self.blocks[b];
        let t = match o {
            Orientation::Identity => None,
            other => Some(other.rows(self.field, self.m)),
        };
        block
            .dims
            .iter()
            .zip(internal)
            .map(|(&d, s)| {
                let r = match &t {
                    None => s.clone(),
                    Some(t) => mul_rows(self.field, self.m, s, t),
                };
                (d, r)
            })
            .collect()
    }

    /// A fresh orientation for block `b`.
    fn fresh_orientation(&self, b: usize, rng: &mut ChaCha8Rng) -> Orientation {
        let block = &self.blocks[b];
        if block.anchored || !block.orientable {
            return Orientation::Identity;
        }
        let table = JoeKuoTable::embedded();
        // One of the first few primitive polynomials, more of them for
        // later blocks (low degrees keep t low: a Sobol' projection has t
        // at most the sum of its degrees less one each); the scorer rejects
        // the ones that clash with what is placed.
        if self.field.is_binary() && !rng.next_u64().is_multiple_of(8) {
            let pool = (2 * block.slot + 3).min(SOBOL_POLYS) as u64;
            let poly = 1 + (rng.next_u64() % pool) as usize;
            let deg = table.entries()[poly - 1].degree as usize;
            let initial = (0..deg.min(self.m))
                .map(|c| (rng.next_u64() & crate::field::bits::low_bits(c + 1)) | 1)
                .collect();
            Orientation::Sobol { poly, initial }
        } else {
            Orientation::Free(random_triangular(self.field, self.m, rng))
        }
    }

    /// A small change of orientation `o`.
    fn perturb(&self, o: &Orientation, rng: &mut ChaCha8Rng) -> Orientation {
        let m = self.m;
        match o {
            Orientation::Identity => Orientation::Identity,
            Orientation::Sobol { poly, initial }
                if initial.len() >= 2 && rng.next_u64().is_multiple_of(2) =>
            {
                // Flip one free bit of one initial number (odd, below 2^c).
                let mut initial = initial.clone();
                let c = 1 + (rng.next_u64() % (initial.len() as u64 - 1)) as usize;
                let bit = 1 + (rng.next_u64() % c as u64) as u32;
                initial[c] ^= 1 << bit;
                Orientation::Sobol {
                    poly: *poly,
                    initial,
                }
            }
            other => {
                let mut r = other.rows(self.field, m);
                let flips = 1 + (rng.next_u64() % 3) as usize;
                for _ in 0..flips {
                    if m < 2 {
                        break;
                    }
                    let c = 1 + (rng.next_u64() % (m as u64 - 1)) as usize;
                    let i = (rng.next_u64() % c as u64) as usize;
                    match &mut r {
                        Rows::Binary(rows) => rows[i] ^= 1 << c,
                        Rows::Digits(d) => {
                            let v = d[i * m + c];
                            d[i * m + c] = self.field.add(
                                v,
                                1 + self.field.reduce(rng.next_u64()) % (self.field.base() - 1),
                            );
                        }
                    }
                }
                Orientation::Free(r)
            }
        }
    }
}

/// Whether Joe–Kuo Sobol' can stand for dimensions below `n_dims` of
/// `spec`: base 2, upper-triangular matrices, nothing given, m <= 64.
fn sobol_fits(spec: &Spec, n_dims: usize) -> bool {
    spec.field().is_binary()
        && spec.structure() == Structure::UpperTriangular
        && spec.fixed().is_empty()
        && spec.m() <= 64
        && n_dims <= JoeKuoTable::embedded().n_dims()
}

/// Block `block`'s own Joe–Kuo Sobol' matrices (dimension d of the spec is
/// Sobol' dimension d) when they meet all its hard conditions: a spec that
/// Sobol' already satisfies then starts from Sobol', and the improvement
/// passes only keep what beats it. `None` where that does not apply
/// (see [`sobol_fits`], or a reduced dimension) or the matrices break a
/// condition, checked by the independent checker.
fn sobol_start(spec: &Spec, block: &Block) -> Result<Option<Vec<Rows>>> {
    let largest = block.dims.iter().max().map_or(0, |&d| d + 1);
    // A condition that reaches outside the block involves a reduced
    // (fixed) dimension.
    if block.hard.is_empty()
        || !sobol_fits(spec, largest)
        || block
            .hard
            .iter()
            .any(|(_, c)| c.dims.iter().any(|d| !block.dims.contains(d)))
    {
        return Ok(None);
    }
    let (net, rows) = sobol_rows(&block.dims, spec.m())?;
    Ok(meets_all(&net, block).then_some(rows))
}

/// [`DigitalNet::base4_pairs`] for a block of four dimensions whose hard
/// conditions it meets (checked by the independent checker), with the pairs
/// taken in each of the three ways four dimensions split into two: two
/// (0,2)-sequences that are one base-4 (0,4)-sequence, which the search
/// alone finds only for small m.
fn base4_start(spec: &Spec, block: &Block) -> Result<Option<Vec<Rows>>> {
    let m = spec.m();
    let d = &block.dims;
    if block.hard.is_empty()
        || d.len() != 4
        || !(block.orientable || block.anchored)
        || !spec.field().is_binary()
        || spec.structure() != Structure::UpperTriangular
        || block
            .hard
            .iter()
            .any(|(_, c)| c.dims.iter().any(|x| !d.contains(x)))
    {
        return Ok(None);
    }
    let net = DigitalNet::base4_pairs(m)?;
    // Role r of (I, P, T, P·T) goes to block position order[r].
    for order in [[0, 1, 2, 3], [0, 2, 1, 3], [0, 3, 1, 2]] {
        let mut mats = vec![net.matrix(0).clone(); 4];
        for (r, &pos) in order.iter().enumerate() {
            mats[pos] = net.matrix(r).clone();
        }
        let local = DigitalNet::new(mats)?;
        if meets_all(&local, block) {
            return Ok(Some(
                local.matrices().iter().map(|c| Rows::of(c, m)).collect(),
            ));
        }
    }
    Ok(None)
}

/// Whether `net` (the block's dimensions, in block order) meets every hard
/// condition of `block`, by the independent checker.
fn meets_all(net: &DigitalNet, block: &Block) -> bool {
    block.hard.iter().all(|(_, c)| {
        let mut local = c.clone();
        local.dims = c
            .dims
            .iter()
            .map(|d| block.dims.iter().position(|x| x == d).expect("inside"))
            .collect();
        crate::verify::spec_check::check_condition(net, &local).ok
    })
}

/// Joe–Kuo Sobol' dimensions `dims` with m columns and rows, as the
/// scorer's rows (Sobol' matrices are upper triangular: rows past m are
/// zero).
fn sobol_rows(dims: &[usize], m: usize) -> Result<(DigitalNet, Vec<Rows>)> {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), dims, m, m)?;
    let rows = net.matrices().iter().map(|c| Rows::of(c, m)).collect();
    Ok((net, rows))
}

/// Restarts the search of a block that has a known construction may take
/// for each further internal solution (the construction may be the only
/// cheap one: two (0,2)-pairs that are one base-4 sequence take the search
/// seconds at m = 14 and more than 90 s at m = 16).
const EXTRA_RESTARTS: u64 = 8;

/// Under a time limit, the optimisation also stops after this many passes
/// in a row that improve nothing (a small spec has nothing left to find).
const QUIET_PASSES: usize = 25;

/// Fresh Sobol' orientations use the polynomials of Joe–Kuo dimensions
/// 2..=SOBOL_POLYS (degrees 2 to 7).
const SOBOL_POLYS: usize = 64;

/// An orientation for block `b` chosen column by column against what the
/// scorer has placed (see [`orient`]); `None` when nothing scores it.
fn greedy_orientation(
    plan: &Plan,
    scorer: &Scorer,
    b: usize,
    internal: &[Rows],
    commute: bool,
    seed: u64,
    effort: f64,
) -> Option<Orientation> {
    let block = &plan.blocks[b];
    let problem = orient::OrientProblem {
        field: plan.field,
        m: plan.m,
        internal,
        block: &block.dims,
        mats: scorer.matrices(),
        projs: scorer.touching(&block.dims),
        t_weight: scorer.t_weights(),
    };
    if problem.projs.is_empty() {
        return None;
    }
    let scale = effort.clamp(0.25, 16.0);
    let e = if plan.field.is_binary() {
        orient::Effort {
            beam: ((4.0 * scale).round() as usize).max(1),
            per_column: 256,
        }
    } else {
        orient::Effort {
            beam: (scale.round() as usize).max(1),
            per_column: 16,
        }
    };
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    problem.greedy(commute, e, &mut rng).map(Orientation::Free)
}

/// Other bases: candidates the polish scores exactly per (block, column),
/// at effort 1 (every one when a column has no more, else draws).
const POLISH_DRAWS: usize = 256;
/// Other bases: the work budget of one (block, column) of the polish, in
/// the units of [`Scorer::cost_estimate`] (about 1 ns each here).
const POLISH_BUDGET: f64 = 1.5e6;
/// The polish revisits this many last columns.
const POLISH_COLUMNS: usize = 3;
/// Sweeps of the polish at most (a further one only while a cell is above
/// the rule).
const POLISH_SWEEPS: usize = 2;
/// Base 2: candidate columns screened per partial tail and column, at
/// effort 1 (every one when the column has no more).
const SCREEN_DRAWS: usize = 1 << 15;
/// Base 2: partial tails kept per column (the beam).
const TAIL_BEAM: usize = 4;
/// Base 2: the polish's work budget, in candidates times the projections
/// each is screened on.
const POLISH_UNITS: f64 = 4e8;

/// Matrix `r` with `u` (one digit per column `0..c`) times those columns
/// added to column `c`: `r` times a unit upper-triangular matrix that is
/// the identity but in column `c`, which keeps the span of every leading
/// set of columns, so every rank condition within a block.
fn add_columns(field: Field, m: usize, r: &Rows, c: usize, u: &[crate::field::Digit]) -> Rows {
    match r {
        Rows::Binary(rows) => {
            let mask = u
                .iter()
                .enumerate()
                .fold(0u64, |a, (j, &x)| a | (u64::from(x & 1) << j));
            Rows::Binary(add_columns2(rows, c, mask))
        }
        Rows::Digits(d) => {
            let mut d = d.clone();
            for i in 0..m {
                let mut v = d[i * m + c];
                for (j, &x) in u.iter().enumerate() {
                    v = field.mul_add(x, d[i * m + j], v);
                }
                d[i * m + c] = v;
            }
            Rows::Digits(d)
        }
    }
}

/// [`add_columns`] in base 2, `u` as a mask of the columns below `c`.
fn add_columns2(rows: &[u64], c: usize, u: u64) -> Vec<u64> {
    rows.iter()
        .map(|&row| row ^ (u64::from((row & u).count_ones() & 1) << c))
        .collect()
}

/// The polish (step 6): each orientable block's last `POLISH_COLUMNS`
/// columns chosen again with every other column of the net fixed, through
/// [`add_columns`] (so no hard condition can break), judged first by how
/// far each (order, prefix) cell is above the issue-8 rule against Joe–Kuo
/// Sobol' where Sobol' exists, then by the excess over Sobol', then by the
/// merit (see [`Value::polish_cmp`]). A block's new columns replace its
/// old ones only when the whole net's exact merit says so. `false` when
/// the deadline cut it.
fn polish(
    plan: &Plan,
    scorer: &mut Scorer,
    sobol: Option<&score::BaselineCells>,
    seed: u64,
    effort: f64,
    stats: &mut SolveStats,
) -> bool {
    // Judged against Joe–Kuo Sobol' where it exists (the gate of `genmat
    // compare`), whether or not the spec names it as its baseline.
    let mut own = scorer.clone();
    if let Some(cells) = sobol
        && !own.has_baseline()
    {
        own.set_baseline_cells(cells);
    }
    let mut done = true;
    let c0 = plan.m.saturating_sub(POLISH_COLUMNS).max(1);
    // Base 2: the screen's draws per column within `POLISH_UNITS`
    // (candidates times the projections each is screened on, summed over
    // blocks, columns and the beam), the same for every block; with fewer
    // than 1024 nothing is polished.
    let width = ((TAIL_BEAM as f64 * effort).round() as usize).max(1) as f64;
    let draws = (SCREEN_DRAWS as f64 * effort).round().max(64.0);
    let projections: f64 = plan
        .blocks
        .iter()
        .filter(|bl| bl.orientable)
        .map(|bl| own.scored_at(&bl.dims, plan.m).len() as f64)
        .sum();
    let units = projections * width * (plan.m - c0) as f64 * draws;
    let scale = (POLISH_UNITS * effort / units.max(1.0)).min(1.0);
    let limit = (draws * scale) as u64 / 64 * 64;
    'sweeps: for sweep in 0..POLISH_SWEEPS {
        let seed = stream(seed, usize::MAX - 2, sweep, 0);
        let mut improved = false;
        for (bi, block) in plan.blocks.iter().enumerate() {
            if !block.orientable || (plan.field.is_binary() && limit < 1024) {
                continue;
            }
            if plan.deadline.is_some_and(|d| Instant::now() >= d) {
                done = false;
                break 'sweeps;
            }
            let cur: Vec<(usize, Rows)> = block
                .dims
                .iter()
                .map(|&d| (d, own.matrix(d).expect("placed").clone()))
                .collect();
            let lines = Lines::new(plan.field, plan.m, own.matrices(), &block.dims);
            let before = |a: &(usize, Value), b: &(usize, Value)| {
                a.0.cmp(&b.0).then(a.1.polish_cmp(&b.1)).is_lt()
            };
            let mut now = (lines.clashes(cur.iter().map(|(_, r)| r)), own.value());
            let tails: Vec<(usize, Vec<Vec<Rows>>)> = if plan.field.is_binary() {
                vec![(
                    c0,
                    tail_beam(plan, &own, bi, &cur, c0, seed, effort, limit, stats),
                )]
            } else {
                // One column at a time, each scored exactly.
                (c0..plan.m)
                    .map(|c| (c, column_draws(plan, &own, bi, c, seed, effort)))
                    .collect()
            };
            for (c, cands) in tails {
                stats.candidates += cands.len() as u64;
                let scored = crate::par::map_in_order(cands, |rows| {
                    let mats: Vec<(usize, Rows)> = block.dims.iter().copied().zip(rows).collect();
                    let refs: Vec<(usize, &Rows)> = mats.iter().map(|(d, r)| (*d, r)).collect();
                    let v = own.evaluate_from(&refs, c + 1);
                    let clashes = lines.clashes(mats.iter().map(|(_, r)| r));
                    (mats, (clashes, v))
                });
                let mut best: Option<Scored> = None;
                for (mats, v) in scored {
                    if best.as_ref().is_none_or(|(_, bv)| before(&v, bv)) {
                        best = Some((mats, v));
                    }
                }
                if let Some((mats, v)) = best
                    && before(&v, &now)
                {
                    own.commit(&mats);
                    now = v;
                    stats.improvements += 1;
                    improved = true;
                }
            }
        }
        // Again while a cell is above the rule and the sweep found something.
        if !improved || own.first_over_rule().is_none() {
            break;
        }
    }
    let changed: Vec<(usize, Rows)> = plan
        .blocks
        .iter()
        .filter(|bl| bl.orientable)
        .flat_map(|bl| bl.dims.iter())
        .filter_map(|&d| {
            let r = own.matrix(d).expect("placed");
            (scorer.matrix(d) != Some(r)).then(|| (d, r.clone()))
        })
        .collect();
    if !changed.is_empty() {
        scorer.commit(&changed);
    }
    done
}

/// A block's matrices with the pairs they put on a few lines and their
/// merit.
type Scored = (Vec<(usize, Rows)>, (usize, Value));

/// Other bases: block `bi`'s matrices with column `c` changed by
/// [`add_columns`], for every combination when there are few, else
/// `POLISH_DRAWS` drawn ones, fewer within `POLISH_BUDGET`, none when
/// fewer than 8 would fit.
fn column_draws(
    plan: &Plan,
    scorer: &Scorer,
    bi: usize,
    c: usize,
    seed: u64,
    effort: f64,
) -> Vec<Vec<Rows>> {
    let (field, m) = (plan.field, plan.m);
    let b = u64::from(field.base());
    // Within a work budget (estimated rank-search units, deterministic):
    // a block whose every evaluation is costly is left as it is.
    let per = scorer.cost_estimate(&plan.blocks[bi].dims).max(1.0);
    let draws = ((POLISH_DRAWS as f64 * effort).round() as usize)
        .min((POLISH_BUDGET * effort / per) as usize);
    if draws < 8 {
        return Vec::new();
    }
    let us: Vec<Vec<crate::field::Digit>> = match b.checked_pow(c as u32) {
        Some(space) if space <= draws as u64 => (1..space)
            .map(|mut x| {
                (0..c)
                    .map(|_| {
                        let dgt = (x % b) as crate::field::Digit;
                        x /= b;
                        dgt
                    })
                    .collect()
            })
            .collect(),
        _ => {
            let mut rng = ChaCha8Rng::seed_from_u64(stream(seed, usize::MAX, bi, c));
            (0..draws)
                .map(|_| (0..c).map(|_| field.reduce(rng.next_u64())).collect())
                .collect()
        }
    };
    let dims = &plan.blocks[bi].dims;
    us.iter()
        .map(|u| {
            dims.iter()
                .map(|&d| add_columns(field, m, scorer.matrix(d).expect("placed"), c, u))
                .collect()
        })
        .collect()
}

/// Base 2: block `bi`'s columns `c0..m` chosen again, one column at a
/// time with a beam of `TAIL_BEAM` partial tails. Each candidate column c
/// (every combination of the columns below it, or `SCREEN_DRAWS` of them)
/// is screened at prefix c + 1 alone through the greedy's null-vector
/// forms (one parity per form, no rank search) by [`score::Screen`], and
/// the tails are ranked by their screens summed over their columns
/// (`limit`: the draws per column where there are more). The final beam
/// is returned for the exact score.
#[allow(clippy::too_many_arguments)]
fn tail_beam(
    plan: &Plan,
    scorer: &Scorer,
    bi: usize,
    cur: &[(usize, Rows)],
    c0: usize,
    seed: u64,
    effort: f64,
    limit: u64,
    stats: &mut SolveStats,
) -> Vec<Vec<Rows>> {
    let m = plan.m;
    let block = &plan.blocks[bi];
    let width = ((TAIL_BEAM as f64 * effort).round() as usize).max(1);
    let masks = |r: &Rows| -> Vec<u64> {
        match r {
            Rows::Binary(x) => x.clone(),
            Rows::Digits(_) => unreachable!("binary"),
        }
    };
    // (the block's rows, summed screen).
    let mut beam: Vec<(Vec<Vec<u64>>, [f64; 4])> =
        vec![(cur.iter().map(|(_, r)| masks(r)).collect(), [0.0; 4])];
    for c in c0..m {
        let k = c + 1;
        let scored = scorer.scored_at(&block.dims, k);
        if scored.is_empty() {
            continue;
        }
        let ids: Vec<usize> = scored.iter().map(|x| x.0).collect();
        let projs: Vec<(Vec<usize>, f64)> =
            scored.iter().map(|(_, d, w)| (d.clone(), *w)).collect();
        let mut children: Vec<(Vec<Vec<u64>>, [f64; 4])> = Vec::new();
        for (pi, (rows, key)) in beam.iter().enumerate() {
            let internal: Vec<Rows> = rows.iter().map(|r| Rows::Binary(r.clone())).collect();
            // Strengths at prefix c, which column c does not change.
            let starts: Vec<usize> = scored
                .iter()
                .map(|(id, dims, _)| {
                    let unchanged = c == c0;
                    match scorer.strength_of(*id, c) {
                        Some(st) if unchanged => st,
                        _ => {
                            let rs: Vec<&[u64]> = dims
                                .iter()
                                .map(|d| match block.dims.iter().position(|x| x == d) {
                                    Some(j) => rows[j].as_slice(),
                                    None => match scorer.matrix(*d).expect("placed") {
                                        Rows::Binary(r) => r.as_slice(),
                                        Rows::Digits(_) => unreachable!("binary"),
                                    },
                                })
                                .collect();
                            crate::verify::tvalue::strength_binary(&rs, c, c, false)
                        }
                    }
                })
                .collect();
            let problem = orient::OrientProblem {
                field: plan.field,
                m,
                internal: &internal,
                block: &block.dims,
                mats: scorer.matrices(),
                projs: projs.clone(),
                t_weight: scorer.t_weights(),
            };
            let cands: Vec<u64> = if c < 63 && (1u64 << c) <= limit {
                (0..1u64 << c).collect()
            } else {
                // Runs of 64 that share all but the six low bits (scored 64
                // at a time), the first one holding the column as it is.
                let mut rng = ChaCha8Rng::seed_from_u64(stream(seed, usize::MAX - 1 - pi, bi, c));
                let high = crate::field::bits::low_bits(c) & !63;
                (0..limit.div_ceil(64))
                    .flat_map(|r| {
                        let base = if r == 0 { 0 } else { rng.next_u64() & high };
                        (0..64).map(move |j| base | j)
                    })
                    .collect()
            };
            stats.candidates += cands.len() as u64;
            let screen = scorer.screen_at(k, &ids);
            let keys = problem.score_column(c, &starts, &cands, &|st| screen.key(st));
            // The best `width` (the lowest index among equals).
            let mut order: Vec<usize> = (0..cands.len()).collect();
            let by = |a: &usize, b: &usize| cmp_keys(&keys[*a], &keys[*b]).then(a.cmp(b));
            if order.len() > width {
                order.select_nth_unstable_by(width, by);
                order.truncate(width);
            }
            order.sort_by(by);
            for &i in order.iter() {
                let mut sum = *key;
                for (x, y) in sum.iter_mut().zip(&keys[i]) {
                    *x += y;
                }
                children.push((
                    rows.iter().map(|r| add_columns2(r, c, cands[i])).collect(),
                    sum,
                ));
            }
        }
        children.sort_by(|a, b| cmp_keys(&a.1, &b.1));
        children.dedup_by(|a, b| a.0 == b.0);
        children.truncate(width);
        beam = children;
    }
    beam.into_iter()
        .map(|(rows, _)| rows.into_iter().map(Rows::Binary).collect())
        .collect()
}

/// Lexicographic order of screen keys.
fn cmp_keys(a: &[f64; 4], b: &[f64; 4]) -> std::cmp::Ordering {
    a.iter()
        .zip(b)
        .map(|(x, y)| x.total_cmp(y))
        .find(|o| o.is_ne())
        .unwrap_or(std::cmp::Ordering::Equal)
}

/// The stream of candidate `i` of block `b` in pass `pass`.
fn stream(seed: u64, pass: usize, b: usize, i: usize) -> u64 {
    let mut x = seed ^ 0x9e37_79b9_7f4a_7c15;
    for v in [pass as u64, b as u64, i as u64] {
        x = (x ^ v).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        x ^= x >> 31;
    }
    x
}

/// Solve `spec`. `progress` is called from worker threads now and then.
///
/// # Errors
/// [`Error::Infeasible`] when a theorem or an exhaustive search shows no
/// solution exists (with the searched structure) or given matrices break a
/// hard condition; [`Error::TimeLimit`] when the time limit ends the
/// search before every hard condition is met; [`Error::Input`] for a bad
/// thread count; [`Error::Internal`] if the result fails the independent
/// check (a bug).
pub fn solve(
    spec: &Spec,
    options: &SolveOptions,
    progress: &(dyn Fn(&SolveProgress) + Sync),
) -> Result<Solution> {
    crate::par::with_threads(options.threads, || solve_in_pool(spec, options, progress))?
}

fn solve_in_pool(
    spec: &Spec,
    options: &SolveOptions,
    progress: &(dyn Fn(&SolveProgress) + Sync),
) -> Result<Solution> {
    let start = Instant::now();
    check_bounds(spec)?;
    let seed = options.seed.unwrap_or(spec.seed());
    let (s, m, field) = (spec.n_dims(), spec.m(), spec.field());
    let deadline = options.time_limit.map(|t| start + t);
    let mut scorer = Scorer::new(spec);
    // Every dimension's own Joe–Kuo matrix, for the baseline and the floor.
    // (The spec's validation keeps a baseline to base 2 and Joe–Kuo's
    // range.)
    let baseline = spec.merit().and_then(|mr| mr.baseline());
    let own_sobol: Option<Vec<(usize, Rows)>> = if sobol_fits(spec, s) || baseline.is_some() {
        let (_, rows) = sobol_rows(&(0..s).collect::<Vec<_>>(), m)?;
        Some(rows.into_iter().enumerate().collect())
    } else {
        None
    };
    if let (Some(crate::spec::Baseline::Sobol), Some(rows)) = (baseline, &own_sobol) {
        scorer.set_baseline(rows);
    }

    // Given matrices, then hard conditions on them alone.
    let mut fixed: Vec<Option<GenMatrix>> = vec![None; s];
    for (d, mat) in spec.fixed() {
        fixed[*d] = Some(mat.clone());
    }
    if !spec.fixed().is_empty() {
        let partial: Vec<GenMatrix> = (0..s)
            .map(|d| {
                fixed[d]
                    .clone()
                    .unwrap_or(GenMatrix::identity(field, m, m).expect("size"))
            })
            .collect();
        let net = DigitalNet::new(partial)?;
        for c in spec
            .conditions()
            .iter()
            .filter(|c| c.is_hard() && c.dims.iter().all(|&d| fixed[d].is_some()))
        {
            let r = crate::verify::spec_check::check_condition(&net, c);
            if !r.ok {
                return Err(Error::infeasible(
                    format!(
                        "`{}`{} involves given matrices only, and they break it at prefix size{} {}",
                        c.name,
                        c.line.map_or(String::new(), |l| format!(" (line {l})")),
                        if r.failed_at.len() > 1 { "s" } else { "" },
                        r.failed_at
                            .iter()
                            .map(|k| k.to_string())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                    vec![describe(c)],
                ));
            }
        }
    }

    // The final-size reduction, where nothing scores the dimension's
    // prefixes or where the condition cannot hold progressively.
    let mut warnings: Vec<Warning> = Vec::new();
    let mut conds: Vec<(usize, Condition)> = spec
        .conditions()
        .iter()
        .cloned()
        .enumerate()
        .filter(|(_, c)| c.is_hard() && c.dims.iter().any(|&d| fixed[d].is_none()))
        .collect();
    let b = field.base() as usize;
    for i in 0..conds.len() {
        let c = &conds[i].1;
        if !(c.from == m && c.to == m && c.shapes == ShapeFilter::All && c.dims.len() >= 2) {
            continue;
        }
        let lonely: Vec<usize> = c
            .dims
            .iter()
            .copied()
            .filter(|&d| {
                fixed[d].is_none()
                    && conds
                        .iter()
                        .enumerate()
                        .all(|(j, (_, o))| j == i || !o.dims.contains(&d))
            })
            .collect();
        let unscored = lonely
            .iter()
            .copied()
            .find(|&d| scorer.first_prefix_of(d).is_none_or(|k| k >= m));
        let needed = c.t == 0 && c.dims.len() > b;
        let pick = unscored.or(if needed {
            lonely.first().copied()
        } else {
            None
        });
        if let Some(d) = pick {
            fixed[d] = Some(GenMatrix::reversed_identity(field, m, m)?);
            if unscored.is_none() {
                warnings.push(Warning {
                    dims: vec![d],
                    prefixes: (1..m).collect(),
                    forced_by: Some(vec![describe(c)]),
                    message: format!(
                        "dimension {} ({}) is the reversed identity (Hammersley's i/b^m): `{}` asks for a \
                         (0,{m},{})-net at the final size only, which needs it; every prefix k < {m} of it is degenerate",
                        d,
                        spec.dim_names()[d],
                        c.name,
                        c.dims.len()
                    ),
                });
            }
            let c = &mut conds[i].1;
            c.dims.retain(|&x| x != d);
            c.from = 1;
        }
    }
    conds.retain(|(_, c)| c.dims.iter().any(|&d| fixed[d].is_none()));

    // Blocks: union-find over the searched dimensions through hard
    // conditions.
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
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for d in (0..s).filter(|&d| fixed[d].is_none()) {
        let r = find(&mut parent, d);
        members.entry(r).or_default().push(d);
    }
    let global_symmetry = spec.fixed().is_empty()
        && spec.structure() == Structure::UpperTriangular
        && fixed.iter().all(|f| f.is_none());
    let mut blocks: Vec<Block> = members
        .into_values()
        .map(|dims| {
            let hard: Vec<(usize, Condition)> = conds
                .iter()
                .filter(|(_, c)| c.dims.iter().any(|d| dims.contains(d)))
                .cloned()
                .collect();
            let touches_fixed = hard
                .iter()
                .any(|(_, c)| c.dims.iter().any(|&d| fixed[d].is_some()));
            Block {
                orientable: spec.structure() == Structure::UpperTriangular && !touches_fixed,
                anchored: false,
                slot: 0,
                dims,
                hard,
            }
        })
        .collect();
    // Most constrained first; free dimensions last, in order.
    blocks.sort_by_key(|bl| {
        (
            std::cmp::Reverse(bl.hard.len()),
            std::cmp::Reverse(bl.dims.len()),
            bl.dims[0],
        )
    });
    if global_symmetry && let Some(first) = blocks.iter_mut().find(|bl| bl.orientable) {
        first.anchored = true;
    }
    for (slot, bl) in blocks
        .iter_mut()
        .filter(|bl| bl.orientable && !bl.anchored)
        .enumerate()
    {
        bl.slot = slot;
    }
    let n_blocks = blocks.len();
    let plan = Plan {
        spec,
        field,
        m,
        fixed: fixed.clone(),
        blocks,
        deadline,
    };
    for (d, f) in fixed.iter().enumerate() {
        if let Some(f) = f {
            scorer.commit(&[(d, Rows::of(f, m))]);
        }
    }

    // Budgets (deterministic; a time limit only cuts them).
    let effort = options.effort.max(0.0);
    let scale = |n: f64| ((n * effort).round() as usize).max(1);
    let optimise = !scorer.is_empty() && effort > 0.0;
    let n_orient_max = if optimise { scale(32.0) } else { 1 };
    // Candidates per block within a work budget (deterministic: counted
    // in estimated rank-search units, not seconds), at least a few.
    let budget = 1.5e7 * effort.max(0.05);
    let n_orient_for = |scorer: &Scorer, b: &Block| -> usize {
        let per = scorer.cost_estimate(&b.dims).max(1.0);
        ((budget / per) as usize).clamp(4.min(n_orient_max), n_orient_max)
    };
    let n_internal = if optimise { scale(3.0).min(8) } else { 1 };
    let planned_passes = if optimise { Some(scale(2.0)) } else { Some(0) };
    let mut stats = SolveStats {
        blocks: n_blocks,
        ..SolveStats::default()
    };
    let mut internals: Vec<Vec<Vec<Rows>>> = vec![Vec::new(); n_blocks];
    // Where a block's own Joe–Kuo matrices meet its hard conditions.
    let mut sobol_internal: Vec<Option<usize>> = vec![None; n_blocks];
    // Blocks that start from `base4_start` (internal solution 0): their
    // searches are capped.
    let mut capped: Vec<bool> = vec![false; n_blocks];
    let report = |phase: Phase, block: usize, pass: usize, cands: u64, value: Option<Value>| {
        progress(&SolveProgress {
            phase,
            block,
            n_blocks,
            pass,
            column: 0,
            n_cols: m,
            restarts: 0,
            candidates: cands,
            merit: value.map(|v| (v.primary, v.secondary)),
        })
    };

    // Internal solutions: each block's hard conditions.
    for (bi, block) in plan.blocks.iter().enumerate() {
        let has_freedom = !block.hard.is_empty();
        let wanted = if has_freedom { n_internal } else { 1 };
        let mut ist = InternalStats::default();
        let sp = |p: search::SearchProgress| {
            progress(&SolveProgress {
                phase: Phase::Construct,
                block: bi,
                n_blocks,
                pass: 0,
                column: p.column,
                n_cols: m,
                restarts: p.restarts,
                candidates: 0,
                merit: None,
            })
        };
        // A known construction that meets the block's conditions comes
        // first: the search then only adds to it, within a few restarts.
        if let Some(sol) = base4_start(spec, block)? {
            internals[bi].push(sol);
            capped[bi] = true;
        }
        for i in 0..wanted {
            // Later internal solutions are extras: a time limit skips them,
            // and so does a block whose first solution took many restarts
            // (a hard one: its search is the cost, not the choice).
            if i > 0
                && (deadline.is_some_and(|d| Instant::now() >= d)
                    || ist.restarts > 2 * i as u64
                    || ist.backtracks > 64 * i as u64)
            {
                break;
            }
            let cap = capped[bi].then_some(EXTRA_RESTARTS);
            // Kept even when equal to an earlier one: equal solutions from
            // different streams tell that the hard conditions leave no choice.
            match plan.internal(bi, stream(seed, 0, bi, i), &mut ist, cap, &sp) {
                Ok(Some(sol)) => internals[bi].push(sol),
                Ok(None) => break,
                // An extra cut by the time limit: the block has a solution.
                Err(Error::TimeLimit { .. }) if !internals[bi].is_empty() => break,
                Err(e) => return Err(e),
            }
        }
        stats.restarts += ist.restarts;
        stats.backtracks += ist.backtracks;
        if let Some(sol) = sobol_start(spec, &plan.blocks[bi])? {
            sobol_internal[bi] = Some(internals[bi].len());
            internals[bi].push(sol);
        }
    }

    // Rounds of placement and improvement. Without a time limit one round
    // (the result depends on the seed only); with one, a round that stops
    // improving is followed by a fresh one from another stream while time
    // remains, and the best net of all rounds is kept.
    let base = scorer.clone();
    // Joe–Kuo Sobol's cells, which the polish measures against (a spec
    // baseline has set them already).
    let sobol_cells = match (&own_sobol, optimise) {
        (Some(rows), true) if !base.has_baseline() => Some(base.baseline_of(rows)),
        _ => None,
    };
    let mut best_round: Option<(Scorer, (usize, Value))> = None;
    let mut cut: Option<Cut> = None;
    let mut round = 0usize;
    let mut total_passes = 0usize;
    loop {
        let rseed = if round == 0 {
            seed
        } else {
            stream(seed, usize::MAX - round, 0, 0)
        };
        let mut scorer = base.clone();
        let mut current: Vec<Option<Placement>> = vec![None; n_blocks];
        // Placement, block by block.
        for bi in 0..n_blocks {
            let block = &plan.blocks[bi];
            let mut cands: Vec<Placement> = Vec::new();
            for internal in 0..internals[bi].len() {
                cands.push(Placement {
                    internal,
                    orientation: if block.anchored || !block.orientable {
                        Orientation::Identity
                    } else {
                        // Joe–Kuo's own direction numbers: a lone
                        // dimension's own (so a spec Sobol' meets starts
                        // from Sobol'), else the slot's polynomial's. A
                        // good start that costs nothing.
                        let poly = match block.dims[..] {
                            [d] => d,
                            _ => 1 + block.slot,
                        };
                        match JoeKuoTable::embedded().entries().get(poly.wrapping_sub(1)) {
                            _ if poly == 0 => Orientation::Identity,
                            Some(e) if field.is_binary() => Orientation::Sobol {
                                poly,
                                initial: e.initial.iter().copied().take(m).collect(),
                            },
                            _ => Orientation::Free(random_triangular(
                                field,
                                m,
                                &mut ChaCha8Rng::seed_from_u64(stream(rseed, 0, bi, 1 << 20)),
                            )),
                        }
                    },
                });
                if block.orientable && !block.anchored && optimise && internal == 0 {
                    for commute in [true, false] {
                        if commute && block.dims.len() < 2 {
                            continue;
                        }
                        let g = stream(rseed, 0, bi, (1 << 22) + commute as usize);
                        if let Some(o) = greedy_orientation(
                            &plan,
                            &scorer,
                            bi,
                            &internals[bi][0],
                            commute,
                            g,
                            effort,
                        ) {
                            cands.push(Placement {
                                internal,
                                orientation: o,
                            });
                        }
                    }
                }
                let n_orient = n_orient_for(&scorer, block);
                if block.orientable && !block.anchored && optimise {
                    for j in 1..n_orient {
                        let mut rng =
                            ChaCha8Rng::seed_from_u64(stream(rseed, 0, bi, (internal << 16) + j));
                        cands.push(Placement {
                            internal,
                            orientation: plan.fresh_orientation(bi, &mut rng),
                        });
                    }
                }
            }
            if let Some(internal) = sobol_internal[bi] {
                cands.push(Placement {
                    internal,
                    orientation: Orientation::Identity,
                });
            }
            let lines = Lines::new(field, m, scorer.matrices(), &block.dims);
            let (best, value) = best_of(&plan, &scorer, &lines, bi, &internals[bi], cands);
            stats.candidates += value.1;
            let (best, _) = best.expect("at least one candidate");
            scorer.commit(&plan.matrices(bi, &internals[bi][best.internal], &best.orientation));
            current[bi] = Some(best);
            report(
                Phase::Construct,
                bi,
                0,
                stats.candidates,
                Some(scorer.value()),
            );
        }

        // Improvement passes.
        let mut quiet_passes = 0;
        let mut pass = 0;
        'passes: loop {
            if !optimise {
                break;
            }
            if deadline.is_none() && planned_passes.is_some_and(|p| pass >= p) {
                break;
            }
            if deadline.is_some() && quiet_passes >= QUIET_PASSES {
                break;
            }
            let mut improved = false;
            for bi in 0..n_blocks {
                if deadline.is_some_and(|d| Instant::now() >= d) {
                    cut = Some(Cut {
                        passes_done: total_passes + pass,
                        passes_planned: None,
                        candidates: stats.candidates,
                    });
                    break 'passes;
                }
                let block = &plan.blocks[bi];
                let cur = current[bi].clone().expect("placed");
                let mut cands: Vec<Placement> = Vec::new();
                // New internal solutions with the current orientation
                // (where the first ones came cheaply).
                // Known constructions are not searched solutions.
                let searched = internals[bi].len()
                    - usize::from(capped[bi])
                    - usize::from(sobol_internal[bi].is_some());
                if !block.hard.is_empty() && searched >= 2 && internals[bi].len() < 16 {
                    let mut ist = InternalStats::default();
                    let extra = stream(rseed, pass + 1, bi, 1 << 24);
                    let cap = capped[bi].then_some(EXTRA_RESTARTS);
                    if let Ok(Some(sol)) = plan.internal(bi, extra, &mut ist, cap, &|_| {}) {
                        stats.restarts += ist.restarts;
                        stats.backtracks += ist.backtracks;
                        if !internals[bi].contains(&sol) {
                            internals[bi].push(sol);
                            cands.push(Placement {
                                internal: internals[bi].len() - 1,
                                orientation: cur.orientation.clone(),
                            });
                        }
                    }
                }
                if block.orientable && !block.anchored {
                    // The column-by-column greedy again, with all other
                    // blocks now placed, for blocks of several dimensions (a
                    // single dimension does better with Sobol' direction
                    // numbers, whose recurrence keeps late prefixes good).
                    if block.dims.len() >= 2 {
                        let commute = pass % 2 == 0;
                        let g = stream(rseed, pass + 1, bi, 1 << 22);
                        if let Some(o) = greedy_orientation(
                            &plan,
                            &scorer,
                            bi,
                            &internals[bi][cur.internal],
                            commute,
                            g,
                            effort,
                        ) {
                            cands.push(Placement {
                                internal: cur.internal,
                                orientation: o,
                            });
                        }
                    }
                    for j in 0..n_orient_for(&scorer, block) {
                        let mut rng = ChaCha8Rng::seed_from_u64(stream(rseed, pass + 1, bi, j));
                        let orientation = if j % 2 == 0 {
                            plan.perturb(&cur.orientation, &mut rng)
                        } else {
                            plan.fresh_orientation(bi, &mut rng)
                        };
                        cands.push(Placement {
                            internal: cur.internal,
                            orientation,
                        });
                    }
                }
                if cands.is_empty() {
                    continue;
                }
                let now = scorer.value();
                let lines = Lines::new(field, m, scorer.matrices(), &block.dims);
                let now_clashes =
                    lines.clashes(block.dims.iter().filter_map(|&d| scorer.matrix(d)));
                let (best, (value, n)) = best_of(&plan, &scorer, &lines, bi, &internals[bi], cands);
                stats.candidates += n;
                if let Some((best, clashes)) = best
                    && ranks_before(&(clashes, value), &(now_clashes, now))
                {
                    scorer.commit(&plan.matrices(
                        bi,
                        &internals[bi][best.internal],
                        &best.orientation,
                    ));
                    current[bi] = Some(best);
                    stats.improvements += 1;
                    improved = true;
                }
                report(
                    Phase::Improve,
                    bi,
                    pass,
                    stats.candidates,
                    Some(scorer.value()),
                );
            }
            pass += 1;
            quiet_passes = if improved { 0 } else { quiet_passes + 1 };
        }
        total_passes += pass;
        if optimise
            && cut.is_none()
            && !polish(
                &plan,
                &mut scorer,
                sobol_cells.as_ref(),
                rseed,
                effort,
                &mut stats,
            )
        {
            cut = Some(Cut {
                passes_done: total_passes,
                passes_planned: None,
                candidates: stats.candidates,
            });
        }
        let this_round = (all_clashes(&plan, &scorer), scorer.value());
        if best_round
            .as_ref()
            .is_none_or(|(_, b)| ranks_before(&this_round, b))
        {
            best_round = Some((scorer, this_round));
        }
        round += 1;
        if !optimise || cut.is_some() || deadline.is_none_or(|d| Instant::now() >= d) {
            break;
        }
    }
    stats.passes = total_passes;
    stats.rounds = round;
    let (mut scorer, best) = best_round.expect("one round ran");
    // The floor: where Joe–Kuo Sobol' itself meets every hard condition
    // (every block with conditions has its Sobol' start, and no dimension
    // was reduced), the result is no worse than Sobol' on the merit.
    let sobol_meets = sobol_fits(spec, s)
        && fixed.iter().all(Option::is_none)
        && plan
            .blocks
            .iter()
            .zip(&sobol_internal)
            .all(|(b, si)| b.hard.is_empty() || si.is_some());
    if optimise
        && sobol_meets
        && let Some(rows) = &own_sobol
    {
        let mut sobol = base.clone();
        sobol.commit(rows);
        let value = (all_clashes(&plan, &sobol), sobol.value());
        if ranks_before(&value, &best) {
            scorer = sobol;
        }
    }

    // Assemble, check independently, warn.
    let mut mats: Vec<GenMatrix> = Vec::with_capacity(s);
    for (d, f) in fixed.iter().enumerate() {
        let c = match (f, scorer.matrix(d)) {
            (Some(f), _) => f.clone(),
            (None, Some(r)) => r.to_matrix(field, m)?,
            (None, None) => unreachable!("every dimension is in a block"),
        };
        mats.push(c.with_rows(spec.n_rows())?);
    }
    let net = DigitalNet::new(mats)?;
    let report = check_spec(&net, spec, None)?;
    if let Some(bad) = report.conditions.iter().find(|c| c.hard && !c.ok) {
        return Err(Error::Internal(format!(
            "the solver's matrices fail `{}` at prefix sizes {:?} on the independent check; please report this spec",
            bad.name, bad.failed_at
        )));
    }
    warnings.extend(degeneracy_warnings(&net, spec, &plan, &internals));
    stats.seconds = start.elapsed().as_secs_f64();
    Ok(Solution {
        net,
        report,
        stats,
        cut,
        warnings,
    })
}

/// Score every candidate for block `b` (in parallel, in order) and return
/// the best (lowest index among equals) with the pairs it puts on a few
/// lines (fewest first, then the merit), its value and the count.
fn best_of(
    plan: &Plan,
    scorer: &Scorer,
    lines: &Lines,
    b: usize,
    internals: &[Vec<Rows>],
    cands: Vec<Placement>,
) -> (Option<(Placement, usize)>, (Value, u64)) {
    let n = cands.len() as u64;
    let values: Vec<(Placement, (usize, Value))> = crate::par::map_in_order(cands, |c| {
        let mats = plan.matrices(b, &internals[c.internal], &c.orientation);
        let refs: Vec<(usize, &Rows)> = mats.iter().map(|(d, r)| (*d, r)).collect();
        let v = scorer.evaluate(&refs);
        (c, (lines.clashes(mats.iter().map(|(_, r)| r)), v))
    });
    let mut best: Option<(Placement, (usize, Value))> = None;
    for (c, v) in values {
        if best.as_ref().is_none_or(|(_, bv)| ranks_before(&v, bv)) {
            best = Some((c, v));
        }
    }
    match best {
        Some((c, (clashes, v))) => (Some((c, clashes)), (v, n)),
        None => (
            None,
            (
                Value {
                    excess: f64::INFINITY,
                    over_rule: f64::INFINITY,
                    primary: f64::INFINITY,
                    secondary: f64::INFINITY,
                    t_primary: f64::INFINITY,
                    soft: f64::INFINITY,
                },
                n,
            ),
        ),
    }
}

/// Pairs on a few lines from
/// [`min_prefix`](crate::verify::degenerate::min_prefix) on (see
/// [`lines`]) between a block's dimension and one outside the block,
/// counted from each block's side (for comparing placements).
fn all_clashes(plan: &Plan, scorer: &Scorer) -> usize {
    plan.blocks
        .iter()
        .map(|bl| {
            Lines::new(plan.field, plan.m, scorer.matrices(), &bl.dims)
                .clashes(bl.dims.iter().filter_map(|&d| scorer.matrix(d)))
        })
        .sum()
}

/// Whether `(pairs on a few lines, merit)` `a` ranks before `b`: fewer
/// such pairs first, then the better merit.
fn ranks_before(a: &(usize, Value), b: &(usize, Value)) -> bool {
    a.0.cmp(&b.0).then(a.1.cmp(&b.1)).is_lt()
}

fn describe(c: &Condition) -> String {
    match c.line {
        Some(l) => format!("`{}` (line {l})", c.name),
        None => format!("`{}`", c.name),
    }
}

fn degeneracy_warnings(
    net: &DigitalNet,
    spec: &Spec,
    plan: &Plan,
    internals: &[Vec<Vec<Rows>>],
) -> Vec<Warning> {
    let dims: Vec<usize> = (0..net.n_dims()).collect();
    crate::verify::degenerate::pairs(net, &dims)
        .into_iter()
        .map(|d| {
            let p = d.dims;
            // Forced: both in one block whose internal solutions were all
            // alike there (searches from different streams found the same
            // matrices up to the common right factor), so the hard
            // conditions leave no choice.
            let forced_by = plan.blocks.iter().enumerate().find_map(|(bi, bl)| {
                let (ia, ib) = (
                    bl.dims.iter().position(|&x| x == p[0])?,
                    bl.dims.iter().position(|&x| x == p[1])?,
                );
                let sols = &internals[bi];
                let alike = sols.len() >= 2
                    && sols
                        .iter()
                        .all(|x| x[ia] == sols[0][ia] && x[ib] == sols[0][ib]);
                alike.then(|| {
                    bl.hard
                        .iter()
                        .filter(|(_, c)| c.dims.contains(&p[0]) || c.dims.contains(&p[1]))
                        .map(|(_, c)| describe(c))
                        .collect::<Vec<_>>()
                })
            });
            let mut message = crate::verify::degenerate::describe(&d, Some(spec.dim_names()));
            if let Some(f) = &forced_by {
                message += &format!("; forced by the hard conditions {}", f.join(", "));
            }
            Warning {
                dims: p.to_vec(),
                prefixes: d.prefixes,
                forced_by,
                message,
            }
        })
        .collect()
}
