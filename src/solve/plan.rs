//! The plan of a solve (docs/design.md §2, passes 1 and 2): theorems that
//! rule a spec out, the given matrices, the final-size reduction, and the
//! blocks of hard-linked dimensions.

use std::time::Instant;

use super::Warning;
use super::score::Scorer;
use crate::error::{Error, Result};
use crate::field::Field;
use crate::net::{DigitalNet, GenMatrix};
use crate::spec::{Condition, ShapeFilter, Spec, Structure};

/// Bounds known from theory, checked before any search.
pub(super) fn check_bounds(spec: &Spec) -> Result<()> {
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

/// A hard-linked set of dimensions and how it may be searched.
#[derive(Clone, Debug)]
pub(super) struct Block {
    pub dims: Vec<usize>,
    /// The hard conditions whose searched dimensions are in the block.
    pub hard: Vec<(usize, Condition)>,
    /// Its solutions may be multiplied on the right by any unit
    /// upper-triangular T (no given matrix is involved).
    pub orientable: bool,
    /// Holds the net's one free right factor: T stays the identity.
    pub anchored: bool,
    /// Index among the orientable, unanchored blocks (for its pool of
    /// Sobol' polynomials).
    pub slot: usize,
}

/// Everything the passes share.
pub(super) struct Plan<'a> {
    pub spec: &'a Spec,
    pub field: Field,
    pub m: usize,
    /// Given matrices and reductions, per dimension.
    pub fixed: Vec<Option<GenMatrix>>,
    pub blocks: Vec<Block>,
    pub deadline: Option<Instant>,
}

/// A condition as messages name it: its name and line.
pub(super) fn describe(c: &Condition) -> String {
    describe_named(&c.name, c.line)
}

/// A condition's name and line as messages give them.
pub(super) fn describe_named(name: &str, line: Option<usize>) -> String {
    match line {
        Some(l) => format!("`{name}` (line {l})"),
        None => format!("`{name}`"),
    }
}

impl<'a> Plan<'a> {
    /// The merit's groups of four ([`crate::spec::Merit::groups`]), for
    /// the clash count of [`super::lines`]; empty without.
    pub(super) fn groups(&self) -> &[Vec<usize>] {
        self.spec
            .merit()
            .and_then(crate::spec::Merit::groups)
            .unwrap_or(&[])
    }

    /// The clash counter of block `b` against what `mats` has placed.
    pub(super) fn lines(
        &self,
        mats: &[Option<crate::net::RowMatrix>],
        b: usize,
    ) -> super::lines::Lines {
        super::lines::Lines::new(
            self.field,
            self.m,
            mats,
            &self.blocks[b].dims,
            self.groups(),
        )
    }

    /// The plan of `spec`: its given matrices, the final-size reduction
    /// (with its warnings) and its blocks, most constrained first.
    ///
    /// # Errors
    /// [`Error::Infeasible`] when given matrices break a hard condition on
    /// them alone.
    pub(super) fn new(
        spec: &'a Spec,
        scorer: &Scorer,
        deadline: Option<Instant>,
        warnings: &mut Vec<Warning>,
    ) -> Result<Plan<'a>> {
        let mut fixed = given(spec)?;
        let conds = reduce(spec, scorer, &mut fixed, warnings)?;
        let blocks = blocks(spec, &fixed, &conds);
        Ok(Plan {
            spec,
            field: spec.field(),
            m: spec.m(),
            fixed,
            blocks,
            deadline,
        })
    }
}

/// The spec's given matrices per dimension, once the hard conditions on
/// them alone are checked as they are.
fn given(spec: &Spec) -> Result<Vec<Option<GenMatrix>>> {
    let (s, m, field) = (spec.n_dims(), spec.m(), spec.field());
    let mut fixed: Vec<Option<GenMatrix>> = vec![None; s];
    for (d, mat) in spec.fixed() {
        fixed[*d] = Some(mat.clone());
    }
    if spec.fixed().is_empty() {
        return Ok(fixed);
    }
    let partial: Vec<GenMatrix> = (0..s)
        .map(|d| match &fixed[d] {
            Some(f) => Ok(f.clone()),
            None => GenMatrix::identity(field, m, m),
        })
        .collect::<Result<_>>()?;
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
    Ok(fixed)
}

/// The hard conditions left to search (with their index in the spec),
/// after the final-size reduction: a dimension of a final-size-only
/// condition that no other condition names becomes the reversed identity,
/// where nothing scores its prefixes or where the condition cannot hold
/// progressively (then with a warning).
fn reduce(
    spec: &Spec,
    scorer: &Scorer,
    fixed: &mut [Option<GenMatrix>],
    warnings: &mut Vec<Warning>,
) -> Result<Vec<(usize, Condition)>> {
    let (m, field) = (spec.m(), spec.field());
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
        let Some(d) = unscored.or(lonely.first().copied().filter(|_| needed)) else {
            continue;
        };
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
    conds.retain(|(_, c)| c.dims.iter().any(|&d| fixed[d].is_none()));
    Ok(conds)
}

/// The root of `x` in a union-find forest, with path halving.
fn root(parent: &mut [usize], x: usize) -> usize {
    let mut r = x;
    while parent[r] != r {
        r = parent[r];
    }
    parent[x] = r;
    r
}

/// The searched dimensions split by the hard conditions that link them,
/// most constrained first, free dimensions last in order; the first
/// orientable block holds the net's one free right factor where nothing
/// is given.
fn blocks(spec: &Spec, fixed: &[Option<GenMatrix>], conds: &[(usize, Condition)]) -> Vec<Block> {
    let s = spec.n_dims();
    let mut parent: Vec<usize> = (0..s).collect();
    for (_, c) in conds {
        let free: Vec<usize> = c
            .dims
            .iter()
            .copied()
            .filter(|&d| fixed[d].is_none())
            .collect();
        for w in free.windows(2) {
            let (a, b) = (root(&mut parent, w[0]), root(&mut parent, w[1]));
            parent[a] = b;
        }
    }
    let mut members: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for d in (0..s).filter(|&d| fixed[d].is_none()) {
        let r = root(&mut parent, d);
        members.entry(r).or_default().push(d);
    }
    let triangular = spec.structure() == Structure::UpperTriangular;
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
                orientable: triangular && !touches_fixed,
                anchored: false,
                slot: 0,
                dims,
                hard,
            }
        })
        .collect();
    blocks.sort_by_key(|bl| {
        (
            std::cmp::Reverse(bl.hard.len()),
            std::cmp::Reverse(bl.dims.len()),
            bl.dims[0],
        )
    });
    let global_symmetry =
        spec.fixed().is_empty() && triangular && fixed.iter().all(Option::is_none);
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
    blocks
}
