//! Choosing a block's orientation T column by column (docs/design.md §9).
//!
//! A block's matrices are `S_j · T` for its internal solution S and a unit
//! upper-triangular T. Column c of `S_j · T` is `S_j` times column c of T,
//! so the columns of T can be chosen in turn, each scored by the t-values
//! at prefix size c + 1 of every projection the block shares with the
//! dimensions already placed (the merit's, and each soft condition's at
//! the prefixes it asks for). A beam keeps the best few partial T by their
//! cumulative score.
//!
//! Scoring is exact and incremental. With columns `0..c` fixed, a shape's
//! rows on the first c + 1 columns are independent iff (rank on c columns
//! full) or (rank one short and `y · x != 0`, y the left null vector, x the
//! new column's entries in those rows) — docs/design.md §2. So for each
//! projection and each strength level above its strength at prefix c the
//! null vectors ("forms") are computed once per column, and a candidate
//! column costs one parity per form (base 2). Other bases score a
//! candidate by a direct rank search.
//!
//! The polish (`score_column`) uses the same forms on a complete block:
//! column c becomes column c plus a combination u of the columns before
//! it, so each form's parity is affine in u, and a run of 64 candidates
//! that differ in u's six low bits is scored with one word per form.
//!
//! Optionally T is kept in the centraliser of the block's internal
//! matrices (T S_j = S_j T, a linear condition on each new column given the
//! earlier ones): then every pair of blocks built from the same internal
//! solution is one solution times `T_a^{-1} T_b` on either side, so their
//! cross projections come in fewer, better kinds (for base-2 (0,2) pairs
//! `(T, P T)` this lowers the pairs' t-values markedly).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use crate::field::bits::{combine, low_bits};
use crate::field::{Digit, Field};
use crate::linalg::solve_affine;
use crate::net::RowMatrix;
use crate::verify::tvalue::strength_digits;

/// What the greedy needs to know.
pub(super) struct OrientProblem<'a> {
    pub field: Field,
    pub m: usize,
    /// The block's internal matrices S_j (one per block dimension).
    pub internal: &'a [RowMatrix],
    /// Global dimension of each block dimension.
    pub block: &'a [usize],
    /// Every dimension's matrix where placed (block dimensions ignored).
    pub mats: &'a [Option<RowMatrix>],
    /// Projections that touch the block and whose other dimensions are
    /// placed (global dimensions), with their order's weight.
    pub projs: Vec<(Vec<usize>, f64)>,
    /// What a t-value adds to the sums, indexed by t = 0..=m (the merit's
    /// power).
    pub t_weight: &'a [f64],
    /// Per projection, the prefix sizes whose t the greedy counts
    /// (a soft condition's `from..=to`); empty: every prefix for all.
    pub windows: Vec<(usize, usize)>,
}

/// How hard to look.
#[derive(Clone, Copy, Debug)]
pub(super) struct Effort {
    /// Partial T kept per column.
    pub beam: usize,
    /// Candidate columns scored per partial T and column (all of them
    /// when there are fewer).
    pub per_column: usize,
}

/// A partial T: its columns as row masks (binary) or digits, the block's
/// matrices so far, strengths of the projections at the current prefix.
#[derive(Clone)]
struct Partial {
    /// T's entries `t[i][c]` for columns so far (row-major m x m).
    t: Vec<Digit>,
    /// The block's matrices `S_j T` so far (columns < c), as RowMatrix.
    rows: Vec<RowMatrix>,
    /// Strength of each projection on the columns so far.
    strength: Vec<usize>,
    /// Cumulative (sum of weighted t, sum of weighted max).
    score: (f64, f64),
    /// False once the centraliser condition could not be kept.
    commuting: bool,
}

/// One projection's forms at a column: for each strength level above the
/// current one, the null vectors of its shapes that are one short of full
/// rank; `None` ends the levels (a shape two or more short: no column can
/// make that level).
struct Forms {
    start: usize,
    /// The projection's order q.
    q: usize,
    /// Per level: the forms one after another, q masks each (the mask of
    /// each dimension's rows in the null vector).
    levels: Vec<Option<Vec<u64>>>,
}

/// A candidate column of T with its score at its prefix (weighted sum,
/// weighted max) and the projections' strengths there.
type ScoredColumn = (f64, f64, Vec<Digit>, Vec<usize>);

/// What the greedy computes once per block.
struct GreedyCtx {
    /// Base 2: the columns of each S_j as row bits.
    scol: Vec<Vec<u64>>,
    /// [`OrientProblem::slots`].
    slots: (Vec<usize>, Vec<Vec<usize>>),
}

impl OrientProblem<'_> {
    fn block_pos(&self, d: usize) -> Option<usize> {
        self.block.iter().position(|&x| x == d)
    }

    /// Base 2: the columns of each S_j as row bits.
    fn internal_columns(&self) -> Vec<Vec<u64>> {
        self.internal
            .iter()
            .map(|s| s.column_masks(self.m))
            .collect()
    }

    /// Slots: the block's dimensions first, then every placed dimension a
    /// projection names; and each projection as its dimensions' slots.
    fn slots(&self) -> (Vec<usize>, Vec<Vec<usize>>) {
        let mut slots: Vec<usize> = self.block.to_vec();
        for (dims, _) in &self.projs {
            for &d in dims {
                if !slots.contains(&d) {
                    slots.push(d);
                }
            }
        }
        let pslots = self
            .projs
            .iter()
            .map(|(dims, _)| {
                dims.iter()
                    .map(|d| slots.iter().position(|x| x == d).expect("slot"))
                    .collect()
            })
            .collect();
        (slots, pslots)
    }

    /// The rows of dimension `d` under partial `p`.
    fn rows_of<'a>(&'a self, p: &'a Partial, d: usize) -> &'a RowMatrix {
        match self.block_pos(d) {
            Some(j) => &p.rows[j],
            None => self.mats[d].as_ref().expect("placed"),
        }
    }

    /// Column `c` of dimension `d` as row bits (binary), given a candidate
    /// column of T (`tcol`, bit i = T[i][c]) for block dimensions.
    fn column_bits(&self, d: usize, c: usize, tcol: u64, scol: &[Vec<u64>]) -> u64 {
        match self.block_pos(d) {
            Some(j) => combine(tcol, &scol[j]),
            None => {
                let r = self.mats[d].as_ref().expect("placed").masks(self.m);
                (0..self.m).fold(0u64, |acc, i| acc | (((r[i] >> c) & 1) << i))
            }
        }
    }

    fn forms(&self, p: &Partial, dims: &[usize], c: usize, start: usize) -> Forms {
        let mask = low_bits(c);
        let held: Vec<_> = dims.iter().map(|&d| self.rows_of(p, d)).collect();
        let set = RowMatrix::gather(self.field, self.m, &held);
        let rows: Vec<Vec<u64>> = set
            .masks()
            .iter()
            .map(|r| r.iter().map(|&x| x & mask).collect())
            .collect();
        forms_of(&rows, c + 1, start)
    }

    /// Greedy over T's columns with a beam; the best complete T by its
    /// cumulative score, or `None` when the block has no dimension.
    pub(super) fn greedy(
        &self,
        commute: bool,
        effort: Effort,
        rng: &mut ChaCha8Rng,
        deadline: Option<std::time::Instant>,
    ) -> Option<RowMatrix> {
        let (field, m) = (self.field, self.m);
        if self.block.is_empty() {
            return None;
        }
        let empty_rows = || -> RowMatrix {
            if field.is_binary() {
                RowMatrix::Binary(vec![0; m])
            } else {
                RowMatrix::Digits(vec![0; m * m])
            }
        };
        let mut beam = vec![Partial {
            t: vec![0; m * m],
            rows: self.block.iter().map(|_| empty_rows()).collect(),
            strength: vec![0; self.projs.len()],
            score: (0.0, 0.0),
            commuting: commute,
        }];
        let ctx = GreedyCtx {
            scol: if field.is_binary() {
                self.internal_columns()
            } else {
                Vec::new()
            },
            slots: self.slots(),
        };
        let mut effort = effort;
        for c in 0..m {
            // Past the deadline the columns left are chosen by a beam of
            // one from a few candidates (a large effort's beam took most
            // of a second past a short time limit).
            if deadline.is_some_and(|d| std::time::Instant::now() >= d) {
                effort = Effort {
                    beam: 1,
                    per_column: effort.per_column.min(16),
                };
                beam.truncate(1);
            }
            // Candidates per partial drawn in order (reproducible), scored
            // in parallel.
            let drawn: Vec<(usize, Vec<Vec<Digit>>, bool)> = beam
                .iter()
                .enumerate()
                .map(|(i, part)| {
                    let (mut cands, commuting) =
                        self.candidate_columns(part, c, effort.per_column, rng);
                    // Equal scores keep this random order.
                    for x in (1..cands.len()).rev() {
                        let y = (rng.next_u64() % (x as u64 + 1)) as usize;
                        cands.swap(x, y);
                    }
                    (i, cands, commuting)
                })
                .collect();
            let children: Vec<Vec<Partial>> =
                crate::par::map_in_order(drawn, |(i, cands, commuting)| {
                    let part = &beam[i];
                    let scored = if field.is_binary() {
                        self.score_binary(&ctx, part, c, cands)
                    } else {
                        self.score_digits(part, c, cands)
                    };
                    self.children(part, c, scored, commuting, effort.beam.max(1) * 2)
                });
            let mut next: Vec<Partial> = children.into_iter().flatten().collect();
            next.sort_by(|x, y| {
                x.score
                    .0
                    .total_cmp(&y.score.0)
                    .then(x.score.1.total_cmp(&y.score.1))
            });
            next.dedup_by(|x, y| x.t == y.t);
            next.truncate(effort.beam.max(1));
            if next.is_empty() {
                return None;
            }
            beam = next;
        }
        let best = &beam[0];
        Some(match field.is_binary() {
            true => RowMatrix::Binary(
                (0..m)
                    .map(|i| (0..m).fold(0u64, |acc, c| acc | ((best.t[i * m + c] as u64) << c)))
                    .collect(),
            ),
            false => RowMatrix::Digits(best.t.clone()),
        })
    }

    /// Base 2: candidate columns `cands` of T for column `c` after
    /// `part`, scored through the null-vector forms (one parity each).
    fn score_binary(
        &self,
        ctx: &GreedyCtx,
        part: &Partial,
        c: usize,
        cands: Vec<Vec<Digit>>,
    ) -> Vec<ScoredColumn> {
        let (slots, pslots) = &ctx.slots;
        let forms: Vec<Forms> = self
            .projs
            .iter()
            .enumerate()
            .map(|(pi, (dims, _))| self.forms(part, dims, c, part.strength[pi]))
            .collect();
        // New columns: placed dimensions' are fixed; the block's depend on
        // the candidate.
        let mut cols: Vec<u64> = slots
            .iter()
            .map(|&d| match self.block_pos(d) {
                Some(_) => 0,
                None => self.column_bits(d, c, 0, &ctx.scol),
            })
            .collect();
        cands
            .into_iter()
            .map(|col| {
                let tcol = col
                    .iter()
                    .enumerate()
                    .fold(1u64 << c, |acc, (i, &v)| acc | ((v as u64) << i));
                for (j, sc) in ctx.scol.iter().enumerate() {
                    cols[j] = combine(tcol, sc);
                }
                let strengths: Vec<usize> = pslots
                    .iter()
                    .zip(&forms)
                    .map(|(ps, f)| eval_forms(f, |i| cols[ps[i]]))
                    .collect();
                let (a, b) = self.fold(&strengths, c + 1);
                (a, b, col, strengths)
            })
            .collect()
    }

    /// Other bases: candidate columns of T for column `c` after `part`,
    /// scored by a rank search each.
    fn score_digits(&self, part: &Partial, c: usize, cands: Vec<Vec<Digit>>) -> Vec<ScoredColumn> {
        let k = c + 1;
        cands
            .into_iter()
            .map(|col| {
                let mut trial = part.clone();
                self.assign(&mut trial, c, &col);
                let strengths: Vec<usize> = self
                    .projs
                    .iter()
                    .map(|(dims, _)| {
                        let held: Vec<_> = dims.iter().map(|&d| self.rows_of(&trial, d)).collect();
                        let set = RowMatrix::gather(self.field, self.m, &held);
                        strength_digits(self.field, &set.digits(), self.m, k, k, false)
                    })
                    .collect();
                let (a, b) = self.fold(&strengths, k);
                (a, b, col, strengths)
            })
            .collect()
    }

    /// The best `keep` of the scored columns, each as a child of `part`.
    fn children(
        &self,
        part: &Partial,
        c: usize,
        mut scored: Vec<ScoredColumn>,
        commuting: bool,
        keep: usize,
    ) -> Vec<Partial> {
        scored.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.total_cmp(&y.1)));
        scored
            .into_iter()
            .take(keep)
            .map(|(a, b, col, strengths)| {
                let mut child = part.clone();
                self.assign(&mut child, c, &col);
                child.strength = strengths;
                child.score = (part.score.0 + a, part.score.1 + b);
                child.commuting = commuting;
                child
            })
            .collect()
    }

    /// (weighted sum of t, weighted max of t) over the projections at
    /// prefix k (those whose window holds k), each t counted as the merit
    /// counts it (its power): the greedy steers by the sums first, which
    /// keeps late prefixes good, and leaves the maxima to the merit that
    /// judges complete candidates.
    fn fold(&self, strengths: &[usize], k: usize) -> (f64, f64) {
        let mut sum = 0.0;
        let mut max = 0.0f64;
        for (i, ((_, w), &r)) in self.projs.iter().zip(strengths).enumerate() {
            if self
                .windows
                .get(i)
                .is_some_and(|&(from, to)| !(from..=to).contains(&k))
            {
                continue;
            }
            let t = k - r.min(k);
            sum += w * self.t_weight[t];
            max = max.max(w * t as f64);
        }
        (sum, max)
    }

    /// Set column c of T in `p` and update the block's matrices.
    fn assign(&self, p: &mut Partial, c: usize, col: &[Digit]) {
        let (field, m) = (self.field, self.m);
        for i in 0..m {
            p.t[i * m + c] = col.get(i).copied().unwrap_or((i == c) as Digit);
        }
        // Column c of S_j T = S_j · T[:, c].
        for (j, s) in self.internal.iter().enumerate() {
            // The partial's matrices are held as its internal ones are.
            if std::mem::discriminant(s) != std::mem::discriminant(&p.rows[j]) {
                p.rows[j] = match s {
                    RowMatrix::Binary(_) => RowMatrix::Binary(p.rows[j].masks(m).into_owned()),
                    RowMatrix::Digits(_) => RowMatrix::Digits(p.rows[j].digits(m).into_owned()),
                };
            }
            match (s, &mut p.rows[j]) {
                (RowMatrix::Binary(srows), RowMatrix::Binary(out)) => {
                    for i in 0..m {
                        let mut bit = 0u64;
                        for l in 0..=c {
                            if p.t[l * m + c] == 1 {
                                bit ^= (srows[i] >> l) & 1;
                            }
                        }
                        out[i] = (out[i] & !(1 << c)) | (bit << c);
                    }
                }
                (RowMatrix::Digits(sd), RowMatrix::Digits(out)) => {
                    for i in 0..m {
                        let mut v = 0;
                        for l in 0..=c {
                            v = field.mul_add(sd[i * m + l], p.t[l * m + c], v);
                        }
                        out[i * m + c] = v;
                    }
                }
                // Made alike above.
                _ => {}
            }
        }
    }

    /// The candidate values of T's column c (entries of rows 0..c), and
    /// whether they keep T in the centraliser.
    fn candidate_columns(
        &self,
        p: &Partial,
        c: usize,
        limit: usize,
        rng: &mut ChaCha8Rng,
    ) -> (Vec<Vec<Digit>>, bool) {
        let (field, m) = (self.field, self.m);
        let b = field.base() as u64;
        if c == 0 {
            return (vec![Vec::new()], p.commuting);
        }
        // The centraliser's condition on column c, one equation per
        // (S_j, row r < c): Σ_{r<l<c} S_j[r][l] T[l][c]
        //   = Σ_{r<l<c} T[r][l] S_j[l][c].
        if p.commuting {
            let mut eq_rows: Vec<Vec<Digit>> = Vec::new();
            let mut rhs: Vec<Digit> = Vec::new();
            for s in self.internal {
                let sget = |i: usize, j: usize| -> Digit {
                    match s {
                        RowMatrix::Binary(r) => ((r[i] >> j) & 1) as Digit,
                        RowMatrix::Digits(d) => d[i * m + j],
                    }
                };
                for r in 0..c {
                    let mut row = vec![0; c];
                    for (l, x) in row.iter_mut().enumerate().take(c).skip(r + 1) {
                        *x = sget(r, l);
                    }
                    let mut v = 0;
                    for l in r + 1..c {
                        v = field.mul_add(p.t[r * m + l], sget(l, c), v);
                    }
                    if row.iter().any(|&x| x != 0) || v != 0 {
                        eq_rows.push(row);
                        rhs.push(v);
                    }
                }
            }
            if let Some(sol) = solve_affine(field, c, &eq_rows, &rhs) {
                let dim = sol.null_basis.len();
                if field.is_binary() && dim <= 12 && (1usize << dim) <= limit.max(1) * 4 {
                    // Every solution.
                    let mut out = Vec::with_capacity(1 << dim);
                    for code in 0u64..1 << dim {
                        let mut x = sol.particular.clone();
                        for (i, v) in sol.null_basis.iter().enumerate() {
                            if (code >> i) & 1 == 1 {
                                field.axpy(&mut x, 1, v);
                            }
                        }
                        out.push(x);
                    }
                    return (out, true);
                }
                let out = (0..limit.max(1)).map(|_| sol.sample(field, rng)).collect();
                return (out, true);
            }
            // The condition cannot be kept from here: free from now on.
        }
        let total = b
            .checked_pow(c as u32)
            .filter(|&n| n <= (limit.max(1) as u64) * 4);
        let out: Vec<Vec<Digit>> = match total {
            Some(n) => (0..n)
                .map(|code| {
                    let mut x = vec![0; c];
                    let mut r = code;
                    for v in x.iter_mut() {
                        *v = (r % b) as Digit;
                        r /= b;
                    }
                    x
                })
                .collect(),
            None => (0..limit.max(1))
                .map(|_| (0..c).map(|_| field.reduce(rng.next_u64())).collect())
                .collect(),
        };
        (out, false)
    }
}

impl OrientProblem<'_> {
    /// Base 2, every column set: the strength at prefix c + 1 of each of
    /// `projs` when column c of the block's matrices `internal` (= S_j,
    /// complete) becomes column c plus the columns `u` names (bit l =
    /// column l < c), for every `u` of `cands`; `key` folds each
    /// candidate's strengths. `starts` are the strengths at prefix c,
    /// which no such change alters. Parallel over chunks, in order.
    pub(super) fn score_column<K: Send>(
        &self,
        c: usize,
        starts: &[usize],
        cands: &[u64],
        key: &(dyn Fn(&[usize]) -> K + Sync),
    ) -> Vec<K> {
        debug_assert!(self.field.is_binary());
        let part = Partial {
            t: Vec::new(),
            rows: self.internal.to_vec(),
            strength: starts.to_vec(),
            score: (0.0, 0.0),
            commuting: false,
        };
        let forms: Vec<Forms> = self
            .projs
            .iter()
            .zip(starts)
            .map(|((dims, _), &st)| self.forms(&part, dims, c, st))
            .collect();
        let scol = self.internal_columns();
        let (slots, pslots) = self.slots();
        let fixed_cols: Vec<u64> = slots
            .iter()
            .map(|&d| match self.block_pos(d) {
                Some(_) => 0,
                None => self.column_bits(d, c, 0, &scol),
            })
            .collect();
        let affine = affine_forms(c, &forms, &pslots, &scol, &fixed_cols);
        // Bit j of SLICE[x]: the parity of x & j (j < 64).
        let slice: [u64; 64] = std::array::from_fn(|x| {
            (0..64u64).fold(0, |w, j| w | (u64::from(odd(x as u64 & j)) << j))
        });
        let chunks: Vec<&[u64]> = cands.chunks(1024).collect();
        crate::par::map_in_order(chunks, |chunk| {
            let mut strengths = vec![0usize; forms.len()];
            let mut out: Vec<K> = Vec::with_capacity(chunk.len());
            let mut levels_ok: Vec<Vec<u64>> = affine.iter().map(|l| vec![0; l.len()]).collect();
            let mut block = vec![0usize; 64 * forms.len()];
            for group in chunk.chunks(64) {
                let base = group[0] & low_bits(c);
                // 64 candidates that differ in their six low bits only,
                // in order: one word per form (bit j: candidate j passes).
                let sliced = c >= 6
                    && group.len() == 64
                    && base & 63 == 0
                    && group
                        .iter()
                        .enumerate()
                        .all(|(j, &u)| u & low_bits(c) == base | j as u64);
                if !sliced {
                    for &u in group {
                        strengths_of_one(&forms, &affine, u & low_bits(c), &mut strengths);
                        out.push(key(&strengths));
                    }
                    continue;
                }
                sliced_levels(&affine, base, &slice, &mut levels_ok);
                // Candidate j's strengths at block[j * P..][..P]: each
                // projection's start, plus one per level whose word has
                // bit j (the words are nested: a level's passes pass
                // every level below it).
                let n = forms.len();
                for row in block.chunks_exact_mut(n.max(1)) {
                    for (st, f) in row.iter_mut().zip(&forms) {
                        *st = f.start;
                    }
                }
                for (p, ok) in levels_ok.iter().enumerate() {
                    for &word in ok.iter().take_while(|&&w| w != 0) {
                        let mut w = word;
                        while w != 0 {
                            block[w.trailing_zeros() as usize * n + p] += 1;
                            w &= w - 1;
                        }
                    }
                }
                for j in 0..64 {
                    out.push(key(&block[j * n..(j + 1) * n]));
                }
            }
            out
        })
        .into_iter()
        .flatten()
        .collect()
    }
}

/// A form's parity as an affine function of the change u of a column:
/// odd(a & u) xor b; the candidate passes the form when it is 1.
type AffineForm = (u64, bool);

/// Whether `x` has an odd number of set bits (a GF(2) dot product is
/// `odd(a & b)`).
fn odd(x: u64) -> bool {
    crate::field::bits::parity(x) == 1
}

/// The strength a candidate column gives: levels above the start whose
/// forms all evaluate to 1. `col(i)` is the new column (row bits) of the
/// projection's i-th dimension.
#[inline]
fn eval_forms(f: &Forms, col: impl Fn(usize) -> u64) -> usize {
    let mut rho = f.start;
    let q = f.q;
    for level in &f.levels {
        match level {
            None => return rho,
            Some(forms) => {
                let ok = forms.chunks_exact(q).all(|y| {
                    let mut par = 0u32;
                    for (i, &yi) in y.iter().enumerate() {
                        par ^= (yi & col(i)).count_ones();
                    }
                    par & 1 == 1
                });
                if !ok {
                    return rho;
                }
                rho += 1;
            }
        }
    }
    rho
}

/// The forms of a projection whose dimensions' rows (masked to the first
/// `k - 1` columns) are `rows`, from strength `start + 1` up to `k`: per
/// level sigma, every composition of sigma into the projection's parts,
/// in lexicographic order, and the null vector of its rows where there is
/// exactly one.
fn forms_of(rows: &[Vec<u64>], k: usize, start: usize) -> Forms {
    let q = rows.len();
    let width = 128usize.checked_div(q).unwrap_or(0);
    let mut levels = Vec::new();
    let mut sigma = start + 1;
    // One walk for every level: its eliminations are kilobytes to clear.
    let mut walk = Walk {
        rows,
        width,
        elim: Elim::new(),
        coords: Elim128::new(),
        forms: Vec::new(),
    };
    while sigma <= k && sigma <= 64 {
        let level = if sigma <= width {
            walk.elim.present = 0;
            walk.forms.clear();
            walk.level(0, sigma, None)
                .then(|| std::mem::take(&mut walk.forms))
        } else {
            level_direct(rows, sigma)
        };
        let dead = level.is_none();
        levels.push(level);
        if dead {
            break;
        }
        sigma += 1;
    }
    Forms { start, q, levels }
}

/// An echelon basis over GF(2) of rows `$row` (`$n` bits) with each row's
/// combination of the rows pushed (bit `j * width + i`: row i of part j);
/// pushes are undone by restoring `present`.
macro_rules! echelon {
    ($(#[$doc:meta])* $name:ident, $row:ty, $n:expr) => {
        $(#[$doc])*
        struct $name {
            present: $row,
            slot: [($row, u128); $n],
        }

        impl $name {
            fn new() -> Self {
                $name {
                    present: 0,
                    slot: [(0, 0); $n],
                }
            }

            /// Push `row` (combination `comb`); the combination of the
            /// pushed rows that sums to zero when it is dependent on them.
            #[inline]
            fn push(&mut self, mut row: $row, mut comb: u128) -> Option<u128> {
                while row != 0 {
                    let p = row.trailing_zeros();
                    if self.present >> p & 1 == 0 {
                        self.present |= 1 << p;
                        self.slot[p as usize] = (row, comb);
                        return None;
                    }
                    let (r, c) = self.slot[p as usize];
                    row ^= r;
                    comb ^= c;
                }
                Some(comb)
            }
        }
    };
}

echelon!(
    /// The walk's basis: rows of up to 64 columns.
    Elim,
    u64,
    64
);

impl Elim {
    /// `row` (combination `comb`) with every pivot's bit cleared: the one
    /// member of its class modulo the pushed rows that is zero on every
    /// pivot, linear in `row`, and the combination that makes it.
    #[inline]
    fn reduce_fully(&self, mut row: u64, mut comb: u128) -> (u64, u128) {
        loop {
            let hit = row & self.present;
            if hit == 0 {
                return (row, comb);
            }
            let (r, c) = self.slot[hit.trailing_zeros() as usize];
            row ^= r;
            comb ^= c;
        }
    }
}

/// One level's walk over the compositions, the elimination shared by
/// every composition with the same leading parts.
struct Walk<'a> {
    rows: &'a [Vec<u64>],
    width: usize,
    elim: Elim,
    /// [`Walk::pair`]'s coordinates.
    coords: Elim128,
    forms: Vec<u64>,
}

impl Walk<'_> {
    /// Part `j` onwards share `left` rows, the parts before it pushed with
    /// null vector `null` (at most one); `false` when some composition
    /// has two or more (the level is dead).
    fn level(&mut self, j: usize, left: usize, null: Option<u128>) -> bool {
        let q = self.rows.len();
        if j + 2 == q && left >= PAIR_FROM {
            return self.pair(j, left, null);
        }
        let saved = self.elim.present;
        let mut null = null;
        let last = j + 1 == q;
        // The last part takes every row left; an earlier one takes
        // 0..=left, each count's compositions walked before its next row.
        for i in 0..=left {
            if !last && !self.level(j + 1, left - i, null) {
                self.elim.present = saved;
                return false;
            }
            if i == left {
                break;
            }
            let row = self.rows[j].get(i).copied().unwrap_or(0);
            if let Some(y) = self.elim.push(row, 1u128 << (j * self.width + i)) {
                if null.is_some() {
                    self.elim.present = saved;
                    return false;
                }
                null = Some(y);
            }
        }
        if last && let Some(y) = null {
            let part = low_bits(self.width.min(64));
            self.forms
                .extend((0..q).map(|jj| (y >> (jj * self.width)) as u64 & part));
        }
        self.elim.present = saved;
        true
    }
}

/// The last two parts' share of a level from this many rows on is walked
/// by [`Walk::pair`]; below it the nested walk is cheaper.
const PAIR_FROM: usize = 3;

impl Walk<'_> {
    /// The last two parts, b = part `j` and c = part `j + 1`, share `left`
    /// rows over the rows already pushed (E, with null vector `null`):
    /// every split (i b's, left - i c's), i ascending, in a number of
    /// eliminations linear in `left` where the nested walk takes a
    /// quadratic one.
    ///
    /// With c_0..c_{left-1} pushed on E, a b's full reduction gives its
    /// coordinates: a remainder modulo E + C and its combination of the
    /// independent c's, which the pushes in order make a basis adapted to
    /// the chain C_0 ⊂ C_1 ⊂ ... (C_l: the first l c's). Put the remainder
    /// in the low word and c_l's coordinate at bit 64 + (left - 1 - l) of
    /// x. Then b_0..b_{i-1} modulo E + C_{left-i} are the x's masked to
    /// their low 64 + i bits, and an elimination of the x's by lowest bit
    /// gives that rank for every i at once: the slots whose pivot is
    /// below the mask's top. A split's nullity is E's, plus the c's own
    /// dependencies among the first left - i, plus i less that rank; where
    /// it is one, the one dependency's combination is the form.
    fn pair(&mut self, j: usize, left: usize, null: Option<u128>) -> bool {
        let saved = self.elim.present;
        let w = self.width;
        let row = |p: usize, i: usize| self.rows[p].get(i).copied().unwrap_or(0);
        let c_at = (j + 1) * w;
        // The c's own dependency (index, combination): split 0 takes every
        // c, so a second one, or one beside E's, kills the level.
        let mut c_dep: Option<(usize, u128)> = None;
        for l in 0..left {
            if let Some(y) = self.elim.push(row(j + 1, l), 1u128 << (c_at + l)) {
                if null.is_some() || c_dep.is_some() {
                    self.elim.present = saved;
                    return false;
                }
                c_dep = Some((l, y));
            }
        }
        let x_elim = &mut self.coords;
        x_elim.present = 0;
        let mut x_deps: Option<u128> = None;
        let part = low_bits(w.min(64));
        let q = self.rows.len();
        for i in 0..=left {
            let l = left - i;
            let mut found = null.map(|y| (1usize, y)).unwrap_or((0, 0));
            let mut add = |y: u128| {
                found = (found.0 + 1, y);
            };
            if let Some((_, y)) = c_dep.filter(|&(at, _)| at < l) {
                add(y);
            }
            if let Some(y) = x_deps {
                add(y);
            }
            let killed = x_elim.present.checked_shr(64 + i as u32).unwrap_or(0);
            if killed != 0 {
                if killed & (killed - 1) != 0 {
                    self.elim.present = saved;
                    return false;
                }
                add(x_elim.slot[64 + i + killed.trailing_zeros() as usize].1);
            }
            match found {
                (0, _) => {}
                (1, y) => self
                    .forms
                    .extend((0..q).map(|jj| (y >> (jj * w)) as u64 & part)),
                _ => {
                    self.elim.present = saved;
                    return false;
                }
            }
            if i == left {
                break;
            }
            // b_i's coordinates, then its push among the x's.
            let (rem, comb) = self.elim.reduce_fully(row(j, i), 1u128 << (j * w + i));
            let c_bits = (comb >> c_at) as u64 & low_bits(left);
            let x = rem as u128 | ((c_bits.reverse_bits() >> (64 - left)) as u128) << 64;
            if let Some(y) = x_elim.push(x, comb) {
                if x_deps.is_some() {
                    self.elim.present = saved;
                    return false;
                }
                x_deps = Some(y);
            }
        }
        self.elim.present = saved;
        true
    }
}

echelon!(
    /// [`Walk::pair`]'s coordinates: 128-bit rows.
    Elim128,
    u128,
    128
);

/// One level by a separate elimination per composition (orders too
/// large for [`Walk`]'s combinations): `None` when the level is dead.
fn level_direct(rows: &[Vec<u64>], sigma: usize) -> Option<Vec<u64>> {
    let q = rows.len();
    let mut forms = Vec::new();
    let mut shape = vec![0usize; q];
    shape[q - 1] = sigma;
    let mut shape_rows: Vec<u64> = Vec::with_capacity(64);
    loop {
        shape_rows.clear();
        for (j, &dj) in shape.iter().enumerate() {
            shape_rows.extend((0..dj).map(|i| rows[j].get(i).copied().unwrap_or(0)));
        }
        match crate::linalg::null_space2_summary(&shape_rows) {
            (0, _) => {}
            (1, Some(y)) => {
                let mut off = 0;
                for &dj in &shape {
                    forms.push((y >> off) & low_bits(dj));
                    off += dj;
                }
            }
            _ => return None,
        }
        if !crate::combin::next_composition(&mut shape) {
            return Some(forms);
        }
    }
}

/// The same strengths by a direct rank search (the slow twin of
/// [`OrientProblem::greedy`]'s forms, for tests).
/// Per projection and strength level, each form's parity as an affine
/// function of u (the combination of the block's columns below `c` added
/// to column c): bit l of `a` is the parity the form gives column l of the
/// block's matrices, `b` that of column c and of the fixed dimensions'
/// columns. `None` for a level that is dead whatever u is.
fn affine_forms(
    c: usize,
    forms: &[Forms],
    pslots: &[Vec<usize>],
    scol: &[Vec<u64>],
    fixed_cols: &[u64],
) -> Vec<Vec<Option<Vec<AffineForm>>>> {
    let affine_of = |y: &[u64], ps: &[usize]| -> AffineForm {
        let (mut a, mut b) = (0u64, false);
        for (i, &yi) in y.iter().enumerate() {
            match scol.get(ps[i]) {
                Some(sc) => {
                    for (l, &col) in sc.iter().enumerate().take(c) {
                        a ^= u64::from(odd(yi & col)) << l;
                    }
                    b ^= odd(yi & sc[c]);
                }
                None => b ^= odd(yi & fixed_cols[ps[i]]),
            }
        }
        (a, b)
    };
    forms
        .iter()
        .zip(pslots)
        .map(|(f, ps)| {
            f.levels
                .iter()
                .map(|level| {
                    level
                        .as_ref()
                        .map(|ys| ys.chunks_exact(f.q).map(|y| affine_of(y, ps)).collect())
                })
                .collect()
        })
        .collect()
}

/// The strength of each projection for one candidate u: levels pass while
/// every form's parity is nonzero.
fn strengths_of_one(
    forms: &[Forms],
    affine: &[Vec<Option<Vec<AffineForm>>>],
    u: u64,
    strengths: &mut [usize],
) {
    for ((st, f), levels) in strengths.iter_mut().zip(forms).zip(affine) {
        let mut rho = f.start;
        for level in levels {
            match level {
                Some(fs) if fs.iter().all(|&(a, b)| odd(a & u) != b) => rho += 1,
                _ => break,
            }
        }
        *st = rho;
    }
}

/// For 64 candidates `base | j` (j < 64), per projection and level, the
/// word whose bit j says candidate j passes that level and every level
/// below it (`slice[x]`: bit j is the parity of x & j).
fn sliced_levels(
    affine: &[Vec<Option<Vec<AffineForm>>>],
    base: u64,
    slice: &[u64; 64],
    levels_ok: &mut [Vec<u64>],
) {
    for (ok, levels) in levels_ok.iter_mut().zip(affine) {
        let mut acc = !0u64;
        ok.iter_mut().for_each(|w| *w = 0);
        for (slot, level) in ok.iter_mut().zip(levels) {
            let Some(fs) = level else { break };
            for &(a, b) in fs {
                let flip = if odd(a & base) != b { !0 } else { 0 };
                acc &= slice[(a & 63) as usize] ^ flip;
                if acc == 0 {
                    break;
                }
            }
            *slot = acc;
            if acc == 0 {
                break;
            }
        }
    }
}

#[cfg(test)]
pub(super) fn direct_strength(rows: &[&[u64]], k: usize) -> usize {
    crate::verify::tvalue::strength_binary(rows, k, k, false)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    /// Forms at column c give the same strength as a rank search at k.
    #[test]
    fn forms_agree_with_a_rank_search() {
        let m = 10;
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        for _ in 0..40 {
            let tri = |rng: &mut ChaCha8Rng| -> Vec<u64> {
                (0..m)
                    .map(|i| (1u64 << i) | (rng.next_u64() & !low_bits(i + 1) & low_bits(m)))
                    .collect()
            };
            let mats: Vec<Option<RowMatrix>> = (0..3)
                .map(|_| Some(RowMatrix::Binary(tri(&mut rng))))
                .collect();
            let internal = [RowMatrix::Binary((0..m).map(|i| 1u64 << i).collect())];
            let t_weight: Vec<f64> = (0..=m).map(|t| t as f64).collect();
            let p = OrientProblem {
                field: Field::BINARY,
                m,
                internal: &internal,
                block: &[9],
                mats: &mats,
                projs: Vec::new(),
                t_weight: &t_weight,
                windows: Vec::new(),
            };
            let part = Partial {
                t: vec![0; m * m],
                rows: vec![RowMatrix::Binary(vec![0; m])],
                strength: Vec::new(),
                score: (0.0, 0.0),
                commuting: false,
            };
            for c in 1..m {
                let dims = [0usize, 1, 2];
                let held: Vec<_> = dims
                    .iter()
                    .map(|&d| mats[d].as_ref().unwrap().masks(m))
                    .collect();
                let rows: Vec<&[u64]> = held.iter().map(|x| x.as_ref()).collect();
                let start = direct_strength(&rows, c);
                let f = p.forms(&part, &dims, c, start);
                let cols: Vec<u64> = dims.iter().map(|&d| p.column_bits(d, c, 0, &[])).collect();
                assert_eq!(
                    eval_forms(&f, |i| cols[i]),
                    direct_strength(&rows, c + 1),
                    "c = {c}"
                );
            }
        }
    }

    /// What [`forms_of`] should give: each level from `start + 1` to k by a
    /// separate elimination per composition, up to the first dead one.
    fn direct_levels(rows: &[Vec<u64>], k: usize, start: usize) -> Vec<Option<Vec<u64>>> {
        let mut want = Vec::new();
        for sigma in start + 1..=k.min(64) {
            let level = level_direct(rows, sigma);
            let end = level.is_none();
            want.push(level);
            if end {
                break;
            }
        }
        want
    }

    /// The shared-elimination walk gives every level what a separate
    /// elimination per composition gives, dead levels included, on rows
    /// of low rank (many dependent shapes) and of full rank.
    #[test]
    fn the_walk_finds_what_each_composition_s_elimination_finds() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let mut dead = 0;
        for trial in 0..400 {
            let q = 1 + trial % 4;
            let c = 3 + (rng.next_u64() % 14) as usize;
            // A few rows drawn from a small span, the rest anything.
            let span: Vec<u64> = (0..2 + trial % 5)
                .map(|_| rng.next_u64() & low_bits(c))
                .collect();
            let rows: Vec<Vec<u64>> = (0..q)
                .map(|_| {
                    (0..c + 1)
                        .map(|_| match rng.next_u64() % 3 {
                            0 => rng.next_u64() & low_bits(c),
                            _ => span
                                .iter()
                                .filter(|_| rng.next_u64() & 1 == 1)
                                .fold(0, |a, &x| a ^ x),
                        })
                        .collect()
                })
                .collect();
            let start = (rng.next_u64() % (c as u64 + 1)) as usize;
            let f = forms_of(&rows, c + 1, start);
            let want = direct_levels(&rows, c + 1, start);
            dead += usize::from(matches!(want.last(), Some(None)));
            assert_eq!(
                f.levels, want,
                "trial {trial}, q = {q}, c = {c}, start {start}"
            );
        }
        assert!(dead > 100, "only {dead} trials reached a dead level");
    }

    /// The pair walk ([`Walk::pair`]) over long levels, on rows of low
    /// rank, with dimensions that have fewer rows than a part asks for
    /// (zero rows) and levels up to the 64 rows a pair can hold: the same
    /// forms, in the same order, as a separate elimination per
    /// composition, and the same dead levels.
    #[test]
    fn the_pair_walk_agrees_on_long_levels_and_missing_rows() {
        let mut rng = ChaCha8Rng::seed_from_u64(29);
        let (mut dead, mut live, mut long) = (0, 0, 0);
        for trial in 0..300 {
            let q = 2 + trial % 2;
            let c = match trial % 5 {
                0 => 63,
                _ => 8 + (rng.next_u64() % 30) as usize,
            };
            let span: Vec<u64> = (0..3 + trial % 9)
                .map(|_| rng.next_u64() & low_bits(c))
                .collect();
            let rows: Vec<Vec<u64>> = (0..q)
                .map(|_| {
                    let n = match rng.next_u64() % 3 {
                        0 => (rng.next_u64() % (c as u64 + 1)) as usize,
                        _ => c + 1,
                    };
                    (0..n)
                        .map(|_| match rng.next_u64() % 4 {
                            0 => span
                                .iter()
                                .filter(|_| rng.next_u64() & 1 == 1)
                                .fold(0, |a, &x| a ^ x),
                            _ => rng.next_u64() & low_bits(c),
                        })
                        .collect()
                })
                .collect();
            let top = (c + 1).min(128 / q);
            let start = top.saturating_sub(1 + (rng.next_u64() % 6) as usize);
            let f = forms_of(&rows, c + 1, start);
            let want = direct_levels(&rows, c + 1, start);
            dead += usize::from(matches!(want.last(), Some(None)));
            live += want
                .iter()
                .filter(|l| l.as_ref().is_some_and(|v| !v.is_empty()))
                .count();
            long += usize::from(start + 1 >= 60);
            assert_eq!(
                f.levels, want,
                "trial {trial}: q = {q}, c = {c}, start = {start}"
            );
        }
        assert!(
            dead > 30 && live > 30 && long > 10,
            "dead {dead}, live {live}, long {long}"
        );
    }

    /// `score_column` gives, for every candidate change of column c of a
    /// two-dimension block, the strengths a rank search finds on the
    /// changed matrices, for pairs and triples with a placed dimension.
    #[test]
    fn score_column_agrees_with_a_rank_search() {
        let m = 9;
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let tri = |rng: &mut ChaCha8Rng| -> Vec<u64> {
            (0..m)
                .map(|i| (1u64 << i) | (rng.next_u64() & !low_bits(i + 1) & low_bits(m)))
                .collect()
        };
        for _ in 0..12 {
            let all: Vec<Vec<u64>> = (0..4).map(|_| tri(&mut rng)).collect();
            // Dimensions 1 and 3 are the block; 0 and 2 are placed.
            let mats: Vec<Option<RowMatrix>> = all
                .iter()
                .map(|r| Some(RowMatrix::Binary(r.clone())))
                .collect();
            let internal = [
                RowMatrix::Binary(all[1].clone()),
                RowMatrix::Binary(all[3].clone()),
            ];
            let t_weight: Vec<f64> = (0..=m).map(|t| t as f64).collect();
            let projs: Vec<(Vec<usize>, f64)> = [
                vec![0, 1],
                vec![1, 3],
                vec![2, 3],
                vec![0, 1, 2],
                vec![1, 2, 3],
            ]
            .into_iter()
            .map(|d| (d, 1.0))
            .collect();
            let p = OrientProblem {
                field: Field::BINARY,
                m,
                internal: &internal,
                block: &[1, 3],
                mats: &mats,
                projs: projs.clone(),
                windows: Vec::new(),
                t_weight: &t_weight,
            };
            for c in 1..m {
                let starts: Vec<usize> = projs
                    .iter()
                    .map(|(dims, _)| {
                        let rows: Vec<&[u64]> = dims.iter().map(|&d| all[d].as_slice()).collect();
                        direct_strength(&rows, c)
                    })
                    .collect();
                // Drawn ones, and (c >= 6) a run of 64 that differ in their
                // six low bits only, which is scored 64 at a time.
                let mut cands: Vec<u64> = Vec::new();
                if c >= 6 {
                    let base = rng.next_u64() & low_bits(c) & !63;
                    cands.extend((0..64).map(|j| base | j));
                }
                cands.extend((0..40).map(|_| rng.next_u64() & low_bits(c)));
                let got = p.score_column(c, &starts, &cands, &|st| st.to_vec());
                for (u, st) in cands.iter().zip(&got) {
                    // Column c plus the columns u names, by rows.
                    let changed: Vec<Vec<u64>> = all
                        .iter()
                        .enumerate()
                        .map(|(d, r)| {
                            if d == 1 || d == 3 {
                                r.iter()
                                    .map(|&row| row ^ (u64::from((row & u).count_ones() & 1) << c))
                                    .collect()
                            } else {
                                r.clone()
                            }
                        })
                        .collect();
                    for ((dims, _), &s) in projs.iter().zip(st) {
                        let rows: Vec<&[u64]> =
                            dims.iter().map(|&d| changed[d].as_slice()).collect();
                        assert_eq!(
                            s,
                            direct_strength(&rows, c + 1),
                            "c = {c}, u = {u:#b}, dims {dims:?}"
                        );
                    }
                }
            }
        }
    }
}
