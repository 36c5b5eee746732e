//! The right factors T a block's internal solution is multiplied by
//! (docs/design.md §2, pass 4), and the unit upper-triangular matrices
//! they are built from.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::orient;
use super::plan::Plan;
use super::score::Scorer;
use crate::field::Field;
use crate::net::RowMatrix;
use crate::net::{JoeKuoEntry, JoeKuoTable};

/// The right factor a block's internal solution is multiplied by.
#[derive(Clone, Debug, PartialEq)]
pub(super) enum Orientation {
    /// T = I.
    Identity,
    /// Sobol' matrix of a primitive polynomial (the one of Joe–Kuo
    /// dimension `poly`) with these initial direction numbers.
    Sobol { poly: usize, initial: Vec<u64> },
    /// Any unit upper-triangular matrix.
    Free(RowMatrix),
}

impl Orientation {
    fn rows(&self, field: Field, m: usize) -> RowMatrix {
        match self {
            Orientation::Identity => RowMatrix::identity(field, m),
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
                RowMatrix::of(&c, m)
            }
            Orientation::Free(r) => r.clone(),
        }
    }
}

/// Fresh Sobol' orientations use the polynomials of Joe–Kuo dimensions
/// 2..=SOBOL_POLYS (degrees 2 to 7).
const SOBOL_POLYS: usize = 64;

/// An orientation for block `b` chosen column by column against what the
/// scorer has placed (see [`orient`]), at the budget's effort (past its
/// deadline the columns left by a beam of one); `None` when nothing
/// scores it.
pub(super) fn greedy_orientation(
    plan: &Plan,
    scorer: &Scorer,
    b: usize,
    internal: &[RowMatrix],
    commute: bool,
    seed: u64,
    budget: &super::budget::Budget,
) -> Option<Orientation> {
    let (effort, deadline) = (budget.effort, budget.deadline);
    let block = &plan.blocks[b];
    let (projs, windows) = scorer.steering(&block.dims);
    let problem = orient::OrientProblem {
        field: plan.field,
        m: plan.m,
        internal,
        block: &block.dims,
        mats: scorer.matrices(),
        projs,
        t_weight: scorer.t_weights(),
        windows,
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
    problem
        .greedy(commute, e, &mut rng, deadline)
        .map(Orientation::Free)
}

impl Plan<'_> {
    /// The block's matrices for a placement.
    pub(super) fn matrices(
        &self,
        b: usize,
        internal: &[RowMatrix],
        o: &Orientation,
    ) -> Vec<(usize, RowMatrix)> {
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
                    Some(t) => s.product(self.field, self.m, t),
                };
                (d, r)
            })
            .collect()
    }

    /// A fresh orientation for block `b`.
    pub(super) fn fresh_orientation(&self, b: usize, rng: &mut ChaCha8Rng) -> Orientation {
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
            Orientation::Free(RowMatrix::random_unit_upper(
                self.field,
                self.m,
                &mut || rng.next_u64(),
            ))
        }
    }

    /// A small change of orientation `o`.
    pub(super) fn perturb(&self, o: &Orientation, rng: &mut ChaCha8Rng) -> Orientation {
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
                        RowMatrix::Binary(rows) => rows[i] ^= 1 << c,
                        RowMatrix::Digits(d) => {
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

    /// The first orientation block `b` is placed with: the identity where
    /// it cannot turn; in base 2 Joe–Kuo's own direction numbers — a lone
    /// dimension's own (so a spec Sobol' meets starts from Sobol'), else
    /// its slot's polynomial's, a good start that costs nothing; in other
    /// bases a random one from `seed`.
    pub(super) fn start_orientation(&self, b: usize, seed: u64) -> Orientation {
        let block = &self.blocks[b];
        if block.anchored || !block.orientable {
            return Orientation::Identity;
        }
        let poly = match block.dims[..] {
            [d] => d,
            _ => 1 + block.slot,
        };
        match JoeKuoTable::embedded().entries().get(poly.wrapping_sub(1)) {
            _ if poly == 0 => Orientation::Identity,
            Some(e) if self.field.is_binary() => Orientation::Sobol {
                poly,
                initial: e.initial.iter().copied().take(self.m).collect(),
            },
            _ => {
                let mut rng = ChaCha8Rng::seed_from_u64(seed);
                Orientation::Free(RowMatrix::random_unit_upper(
                    self.field,
                    self.m,
                    &mut || rng.next_u64(),
                ))
            }
        }
    }
}
