//! Construction (docs/design.md §2, pass 3): each block's internal
//! solutions — matrices that meet its hard conditions — from the column
//! search, and the known constructions that join them.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::budget::{Budget, Purpose, stream};
use super::plan::{Block, Plan};
use super::search;
use super::{Reporter, SolveStats};
use crate::error::{Error, Result};
use crate::net::RowMatrix;
use crate::net::{DigitalNet, GenMatrix, JoeKuoTable};
use crate::spec::{Condition, Spec, Structure};

/// Connected components of `dims` where two dimensions meet when a
/// condition names both (fixed dimensions join nothing).
fn components(
    dims: &[usize],
    conds: &[(usize, Condition)],
    fixed: &[Option<GenMatrix>],
) -> Vec<Vec<usize>> {
    components_by(dims, conds, &|d| fixed[d].is_some())
}

/// [`components`] with the fixed dimensions given by a predicate.
fn components_by(
    dims: &[usize],
    conds: &[(usize, Condition)],
    fixed: &dyn Fn(usize) -> bool,
) -> Vec<Vec<usize>> {
    let mut parts: Vec<Vec<usize>> = dims.iter().map(|&d| vec![d]).collect();
    for (_, c) in conds {
        let touched: Vec<usize> = (0..parts.len())
            .filter(|&p| parts[p].iter().any(|d| c.dims.contains(d) && !fixed(*d)))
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

/// Restarts given to a block's conditions asked from k = 1 before the
/// conditions as written are searched ([`Plan::stronger_from_k1`]).
const STRONGER_RESTARTS: u64 = 8;
/// Mixed into the stream of that attempt, so the search as written draws
/// what it drew before.
const STRONGER_STREAM: u64 = 0x5f3a_9c1d_0000_0000;

/// Blocks of at most this many dimensions choose the dimension they fix
/// to the identity by the parts it leaves (below); larger ones take the
/// busiest.
const PIVOT_SEARCH_MAX_DIMS: usize = 64;

/// The dimension of `block` fixed to the identity: the one whose removal
/// leaves the smallest largest part to search (the search's cost grows
/// with a part's size much faster than with the number of parts), then
/// the busiest (most hard conditions), then the lowest. Any dimension is
/// a valid choice (docs/design.md §2, symmetry); the busiest alone chose
/// dimension 6 of MatBuilder's rendering profile without `net 4 0 1`,
/// leaving one part of five dimensions that no search finished in 60 s,
/// where dimension 4 leaves parts of two and three.
fn pivot(block: &Block, fixed: &[Option<GenMatrix>]) -> usize {
    let busy = |d: usize| {
        block
            .hard
            .iter()
            .filter(|(_, c)| c.dims.contains(&d))
            .count()
    };
    let largest_part = |d: usize| {
        if block.dims.len() > PIVOT_SEARCH_MAX_DIMS {
            return 0;
        }
        let rest: Vec<usize> = block.dims.iter().copied().filter(|&e| e != d).collect();
        components_by(&rest, &block.hard, &|e| e == d || fixed[e].is_some())
            .iter()
            .map(Vec::len)
            .max()
            .unwrap_or(0)
    };
    *block
        .dims
        .iter()
        .min_by_key(|&&d| (largest_part(d), std::cmp::Reverse(busy(d)), d))
        .expect("a block has a dimension")
}

/// The hard search's statistics of one block.
#[derive(Default)]
pub(super) struct InternalStats {
    pub restarts: u64,
    pub backtracks: u64,
    pub nodes: u64,
}

impl Plan<'_> {
    /// One internal solution of block `b` from stream `stream`: matrices
    /// for its dimensions (in `dims` order).
    ///
    /// With a cap (a block that has a solution of another kind), `None`
    /// when a search reaches it.
    pub(super) fn internal(
        &self,
        b: usize,
        stream: u64,
        stats: &mut InternalStats,
        cap: Option<search::Cap>,
        progress: &(dyn Fn(search::SearchProgress) + Sync),
    ) -> Result<Option<Vec<RowMatrix>>> {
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
                            RowMatrix::identity(field, m)
                        } else {
                            RowMatrix::random_unit_upper(field, m, &mut || rng.next_u64())
                        }
                    })
                    .collect(),
            ));
        }
        let mut gfixed = self.fixed.clone();
        let mut out: Vec<Option<RowMatrix>> = vec![None; self.spec.n_dims()];
        let parts = self.parts(block, &mut gfixed, &mut out)?;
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
                    out[d] = Some(RowMatrix::random_unit_upper(field, m, &mut || {
                        rng.next_u64()
                    }));
                    gfixed[d] = Some(out[d].as_ref().expect("set").to_matrix(field, m)?);
                }
                continue;
            }
            let part_stream = stream.wrapping_add((pi as u64) << 20);
            let got = match self.stronger_from_k1(part, &gfixed, &pm, part_stream, cap, progress)? {
                Some(got) => got,
                None => {
                    let problem =
                        search::Problem::new(self.spec, part, &gfixed, &pm, self.deadline)?;
                    let Some(got) =
                        search::run(&problem, part_stream, self.deadline, cap, progress)?
                    else {
                        return Ok(None);
                    };
                    got
                }
            };
            stats.restarts += got.restarts;
            stats.backtracks += got.backtracks;
            stats.nodes += got.nodes;
            for (local, &d) in part.iter().enumerate() {
                out[d] = Some(RowMatrix::of(&got.matrices[local], m));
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

    /// A solution of `pm` with every hard condition that starts past k = 1
    /// asked from k = 1 on: a stronger problem, so its solutions are
    /// solutions, and one the column search can steer from the first
    /// column. Asked only from k = 10, a t <= 1 triple beside a
    /// (0,2)-pair leaves nine columns free, and the search almost never
    /// finds ones that the tenth can complete (no solution in 120 s);
    /// from k = 1 it takes a few milliseconds. `None` when no condition
    /// starts late, or when the stronger problem finds nothing within
    /// [`STRONGER_RESTARTS`] restarts (fewer, and each within its nodes,
    /// under the caller's `cap`) or is infeasible (then the problem as
    /// written is searched, as before; a proof of the stronger problem
    /// proves nothing of it).
    fn stronger_from_k1(
        &self,
        part: &[usize],
        gfixed: &[Option<GenMatrix>],
        pm: &[(usize, Condition)],
        part_stream: u64,
        cap: Option<search::Cap>,
        progress: &(dyn Fn(search::SearchProgress) + Sync),
    ) -> Result<Option<search::RunOutput>> {
        if !pm.iter().any(|(_, c)| c.from > 1) {
            return Ok(None);
        }
        let stronger: Vec<(usize, Condition)> = pm
            .iter()
            .map(|(i, c)| {
                let mut c = c.clone();
                c.from = 1;
                (*i, c)
            })
            .collect();
        let problem = search::Problem::new(self.spec, part, gfixed, &stronger, self.deadline)?;
        match search::run(
            &problem,
            part_stream ^ STRONGER_STREAM,
            self.deadline,
            Some(search::Cap {
                restarts: cap.map_or(STRONGER_RESTARTS, |c| c.restarts.min(STRONGER_RESTARTS)),
                nodes: cap.and_then(|c| c.nodes),
            }),
            progress,
        ) {
            Ok(got) => Ok(got),
            Err(Error::Infeasible { .. } | Error::TimeLimit { .. }) => Ok(None),
            Err(e) => Err(e),
        }
    }

    /// The parts of block `block` searched one after another. Where the
    /// block may turn (symmetry breaking), one dimension ([`pivot`]) becomes
    /// the identity (set in `gfixed` and `out`) and the rest may fall apart
    /// into parts that only met in it.
    fn parts(
        &self,
        block: &Block,
        gfixed: &mut [Option<GenMatrix>],
        out: &mut [Option<RowMatrix>],
    ) -> Result<Vec<Vec<usize>>> {
        if !(block.orientable || block.anchored) {
            return Ok(vec![block.dims.clone()]);
        }
        let pivot = pivot(block, gfixed);
        gfixed[pivot] = Some(GenMatrix::identity(self.field, self.m, self.m)?);
        out[pivot] = Some(RowMatrix::identity(self.field, self.m));
        let rest: Vec<usize> = block.dims.iter().copied().filter(|&d| d != pivot).collect();
        Ok(components(&rest, &block.hard, gfixed))
    }
}

/// Whether Joe–Kuo Sobol' can stand for dimensions below `n_dims` of
/// `spec`: base 2, upper-triangular matrices, nothing given, m <= 64.
pub(super) fn sobol_fits(spec: &Spec, n_dims: usize) -> bool {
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
fn sobol_start(spec: &Spec, block: &Block) -> Result<Option<Vec<RowMatrix>>> {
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
fn base4_start(spec: &Spec, block: &Block) -> Result<Option<Vec<RowMatrix>>> {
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
                local
                    .matrices()
                    .iter()
                    .map(|c| RowMatrix::of(c, m))
                    .collect(),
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
pub(super) fn sobol_rows(dims: &[usize], m: usize) -> Result<(DigitalNet, Vec<RowMatrix>)> {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), dims, m, m)?;
    let rows = net.matrices().iter().map(|c| RowMatrix::of(c, m)).collect();
    Ok((net, rows))
}

/// Restarts the search of a block that has a known construction may take
/// for each further internal solution (the construction may be the only
/// cheap one: two (0,2)-pairs that are one base-4 sequence take the search
/// seconds at m = 14 and more than 90 s at m = 16).
pub(super) const EXTRA_RESTARTS: u64 = 8;

/// A block's further searches may visit this many times the nodes of its
/// first (see [`Internals::cap`]).
const EXTRA_NODES_FACTOR: u64 = 4;

/// The nodes per column a block's first search may visit when Joe–Kuo
/// Sobol' meets the block (see [`construct`]).
const FIRST_NODES_PER_COLUMN: u64 = 8;

/// A block's internal solutions: matrices for its dimensions (in block
/// order) that meet its hard conditions.
#[derive(Clone, Debug, Default)]
pub(super) struct Internals {
    /// The solutions; a placement names one by index.
    pub sols: Vec<Vec<RowMatrix>>,
    /// Which one is the block's own Joe–Kuo matrices, where they meet its
    /// conditions.
    pub sobol: Option<usize>,
    /// Solution 0 is a known construction ([`base4_start`]): further
    /// searches are capped at [`EXTRA_RESTARTS`].
    pub capped: bool,
    /// The nodes the block's first search visited, once it has found its
    /// solution: what its further searches are capped by.
    pub first_nodes: Option<u64>,
}

impl Internals {
    /// How many of the solutions came from the search.
    pub(super) fn searched(&self) -> usize {
        self.sols.len() - usize::from(self.capped) - usize::from(self.sobol.is_some())
    }

    /// The cap of the block's next search (`m` columns): none for the
    /// first; after a known construction, [`EXTRA_RESTARTS`] restarts;
    /// after a first search, one restart of at most
    /// [`EXTRA_NODES_FACTOR`] times its nodes (at least `m`). Further
    /// solutions are optional, and a search's cost is heavy-tailed: a
    /// t <= 1 triple at m = 16 found its first solution in 18 nodes and a
    /// later one in 545 (9 ms a node).
    pub(super) fn cap(&self, m: usize) -> Option<search::Cap> {
        if self.capped {
            return Some(search::Cap::restarts(EXTRA_RESTARTS));
        }
        self.first_nodes.map(|n| search::Cap {
            restarts: 1,
            nodes: Some(EXTRA_NODES_FACTOR * n.max(m as u64)),
        })
    }
}

/// Every block's internal solutions: a known construction first where one
/// meets the block's conditions, then up to `budget.n_internal()` searched
/// ones (fewer under a time limit, or for a block whose first search was
/// hard), then its own Joe–Kuo matrices where they meet its conditions.
///
/// # Errors
/// [`crate::Error::Infeasible`] or [`crate::Error::TimeLimit`] from a
/// block's first search.
pub(super) fn construct(
    plan: &Plan,
    budget: &Budget,
    seed: u64,
    stats: &mut SolveStats,
    progress: &Reporter,
) -> Result<Vec<Internals>> {
    let mut all = Vec::with_capacity(plan.blocks.len());
    for (bi, block) in plan.blocks.iter().enumerate() {
        let mut own = Internals::default();
        if let Some(sol) = base4_start(plan.spec, block)? {
            own.sols.push(sol);
            own.capped = true;
        }
        let wanted = if block.hard.is_empty() {
            1
        } else {
            budget.n_internal()
        };
        let mut ist = InternalStats::default();
        let sp = |p: search::SearchProgress| progress.searching(bi, p);
        let sobol = sobol_start(plan.spec, block)?;
        for i in 0..wanted {
            // Later solutions are extras: a time limit skips them, and so
            // does a block whose first solution took many restarts (a hard
            // one: its search is the cost, not the choice).
            if i > 0
                && (budget.expired()
                    || ist.restarts > 2 * i as u64
                    || ist.backtracks > 64 * i as u64)
            {
                break;
            }
            // Kept even when equal to an earlier one: equal solutions from
            // different streams tell that the hard conditions leave no choice.
            let purpose = Purpose::Internal {
                block: bi,
                index: i,
            };
            // Where Joe–Kuo's own matrices meet the block, its first search
            // gives way to them after a few nodes a column: a search that
            // backtracks that much is a hard one (a t <= 1 triple at m = 32
            // took 119 s and 2297 backtracks), and Sobol' is a solution.
            let cap = match (&sobol, i) {
                (Some(_), 0) if !own.capped => Some(search::Cap {
                    restarts: 1,
                    nodes: Some(FIRST_NODES_PER_COLUMN * plan.m as u64),
                }),
                _ => own.cap(plan.m),
            };
            match plan.internal(bi, stream(seed, purpose), &mut ist, cap, &sp) {
                Ok(Some(sol)) => {
                    own.sols.push(sol);
                    if i == 0 && !own.capped {
                        own.first_nodes = Some(ist.nodes);
                    }
                }
                Ok(None) => break,
                // An extra cut by the time limit: the block has a solution.
                Err(Error::TimeLimit { .. }) if !own.sols.is_empty() => break,
                Err(e) => return Err(e),
            }
        }
        stats.restarts += ist.restarts;
        stats.backtracks += ist.backtracks;
        if let Some(sol) = sobol {
            own.sobol = Some(own.sols.len());
            own.sols.push(sol);
        }
        all.push(own);
    }
    Ok(all)
}
