//! N (0,2)-sequence pairs as one orbit: (U^a, P·U^a) for a = 0..N.
//!
//!     cargo run --release --example pair_chain [--4d] [M [N [OUT]]]   (M 2..=16, default 16; N 2..=5, default 4)
//!
//! In base 2 every (0,2)-sequence pair of unit upper-triangular matrices
//! is (U, P·U) for one U (P the Pascal matrix, Sobol' dimension 1), so
//! a scene of N pairs (pixel, lens, light, BSDF, ...) is N matrices U_a.
//! The cross pairs and triples of blocks a and b depend only on
//! U_b·U_a^-1 (right-multiply every matrix by U_a^-1). Blocks that are the
//! powers of one U leave only N - 1 such quotients, U^1 .. U^(N-1), instead
//! of N(N-1)/2. This program builds U column by column, trying every
//! column, keeping the one whose prefix k = c + 1 is least above Joe–Kuo
//! Sobol' dimensions 0..2N (per order 2 and 3: how far the max and the sum
//! of t exceed Sobol's, then the sum of t; the first such column on ties).
//! With `--4d` the 4D projections of every two blocks join the score as
//! a third order, against the same four Sobol' dimensions.
//! Then genmat's verifier (not the search's bookkeeping) gives the t-values
//! per prefix beside Sobol's. With OUT it writes the net there as genmat
//! JSON, for `genmat compare OUT sobol`; BENCHMARKS.md ("Pair blocks as
//! one orbit") sets it beside what `genmat solve` makes of the same scene.

use std::collections::BTreeMap;
use std::time::Instant;

use genmat::linalg::rank2;
use genmat::verify::merit::{subsets, t_profile};
use genmat::{DigitalNet, GenMatrix, JoeKuoTable};

#[path = "common/rows.rs"]
mod rows;
use rows::{Rows, mul, to_matrix};

/// Every split of d rows over the projection's matrices is independent
/// on the first k columns.
fn strength_holds(mats: &[&Rows], k: usize, d: usize) -> bool {
    let mask = (1u64 << k) - 1;
    let mut parts = vec![0usize; mats.len()];
    let mut rows = Vec::with_capacity(d);
    loop {
        let used: usize = parts[..mats.len() - 1].iter().sum();
        if used <= d {
            parts[mats.len() - 1] = d - used;
            rows.clear();
            for (m, &n) in mats.iter().zip(&parts) {
                rows.extend(m.iter().take(n).map(|r| r & mask));
            }
            if rows.len() < d || rank2(&rows) < d {
                return false;
            }
        }
        // The next split of the first parts (odometer up to d each).
        let mut i = 0;
        loop {
            if i + 1 >= mats.len() {
                return true;
            }
            parts[i] += 1;
            if parts[..=i].iter().sum::<usize>() <= d {
                break;
            }
            parts[i] = 0;
            i += 1;
        }
    }
}

/// The 2N matrices (U^a, P·U^a).
fn chain(u: &Rows, p: &Rows, n: usize, m: usize) -> Vec<Rows> {
    let mut power: Rows = (0..m).map(|i| 1 << i).collect();
    let mut out = Vec::with_capacity(2 * n);
    for _ in 0..n {
        let pu = mul(p, &power);
        out.push(power.clone());
        out.push(pu);
        power = mul(&power, u);
    }
    out
}

/// Strengths of `projs` at prefix k from those at k - 1 (they never fall).
fn step(mats: &[Rows], projs: &[Vec<usize>], k: usize, prev: &[usize]) -> Vec<usize> {
    projs
        .iter()
        .zip(prev)
        .map(|(pr, &s)| {
            let ms: Vec<&Rows> = pr.iter().map(|&d| &mats[d]).collect();
            let mut s = s;
            while s < k && strength_holds(&ms, k, s + 1) {
                s += 1;
            }
            s
        })
        .collect()
}

/// [max, sum] of t per order (2, 3, and 4 for the `--4d` terms) at prefix k.
fn stats(projs: &[Vec<usize>], st: &[usize], k: usize) -> [[usize; 2]; 3] {
    let mut o = [[0; 2]; 3];
    for (pr, &s) in projs.iter().zip(st) {
        let q = pr.len() - 2;
        o[q][0] = o[q][0].max(k - s);
        o[q][1] += k - s;
    }
    o
}

/// Per prefix k = 1..=m, by the verifier: [max, sum] of t, pairs and triples.
fn verified(net: &DigitalNet, m: usize) -> Vec<[[usize; 2]; 2]> {
    let dims: Vec<usize> = (0..net.n_dims()).collect();
    let mut pr = BTreeMap::new();
    pr.insert(2, subsets(&dims, 2));
    pr.insert(3, subsets(&dims, 3));
    let p = t_profile(net, pr, 1, m, None).expect("profile");
    (1..=m)
        .map(|k| [[p.max(2, k), p.sum(2, k)], [p.max(3, k), p.sum(3, k)]])
        .collect()
}

fn main() {
    let all: Vec<String> = std::env::args().skip(1).collect();
    let four = all.iter().any(|a| a == "--4d");
    let args: Vec<&String> = all.iter().filter(|a| *a != "--4d").collect();
    let arg = |i: usize, default: usize| {
        args.get(i)
            .map_or(default, |a| a.parse().expect("an integer"))
    };
    let (m, n) = (arg(0, 16), arg(1, 4));
    assert!((2..=16).contains(&m), "M from 2 to 16");
    assert!((2..=5).contains(&n), "N from 2 to 5");
    let s = 2 * n;
    let jk = JoeKuoTable::embedded();
    let as_rows = |g: &GenMatrix| -> Rows { (0..m).map(|i| g.row_mask(i)).collect() };
    let sobol: Vec<Rows> = (0..s)
        .map(|d| as_rows(&jk.matrix(d, m, m).expect("embedded")))
        .collect();
    let p = sobol[1].clone();
    let dims: Vec<usize> = (0..s).collect();
    let mut projs: Vec<Vec<usize>> = subsets(&dims, 2)
        .into_iter()
        .chain(subsets(&dims, 3))
        .collect();
    if four {
        for a in 0..n {
            for b in a + 1..n {
                projs.push(vec![2 * a, 2 * a + 1, 2 * b, 2 * b + 1]);
            }
        }
    }

    let mut sob_st = vec![0; projs.len()];
    let mut sob_stats = Vec::new();
    for k in 1..=m {
        sob_st = step(&sobol, &projs, k, &sob_st);
        sob_stats.push(stats(&projs, &sob_st, k));
    }

    let start = Instant::now();
    let mut u: Rows = vec![0; m];
    let mut st = vec![0; projs.len()];
    for c in 0..m {
        let k = c + 1;
        let want = sob_stats[c];
        let mut best: Option<((usize, usize), Rows, Vec<usize>)> = None;
        for code in 0u64..1 << c {
            let mut v = u.clone();
            for (i, row) in v.iter_mut().enumerate().take(c) {
                *row |= (code >> i & 1) << c;
            }
            v[c] |= 1 << c;
            let mats = chain(&v, &p, n, m);
            let next = step(&mats, &projs, k, &st);
            let got = stats(&projs, &next, k);
            let excess: usize = (0..3)
                .map(|q| {
                    got[q][0].saturating_sub(want[q][0]) + got[q][1].saturating_sub(want[q][1])
                })
                .sum();
            let key = (excess, got.iter().map(|o| o[1]).sum::<usize>());
            if best.as_ref().is_none_or(|b| key < b.0) {
                best = Some((key, v, next));
            }
        }
        (_, u, st) = best.expect("at least one column");
    }
    let secs = start.elapsed().as_secs_f64();

    let mats = chain(&u, &p, n, m);
    let net = DigitalNet::new(mats.iter().map(|r| to_matrix(r, m)).collect()).expect("net");
    let sob = DigitalNet::new(sobol.iter().map(|r| to_matrix(r, m)).collect()).expect("net");
    let (ours, theirs) = (verified(&net, m), verified(&sob, m));
    let id: Rows = (0..m).map(|i| 1 << i).collect();
    let mut power = u.clone();
    let mut order = 1;
    while power != id {
        power = mul(&power, &u);
        order += 1;
    }
    println!("{n} pairs (U^a, P U^a), m = {m}: U found in {secs:.1} s, U has order {order}");
    println!(
        "per prefix k, by the verifier: pairs max/sum, triples max/sum (Sobol' dims 0..{s} in brackets)"
    );
    let mut within = true;
    for k in 1..=m {
        let (a, b) = (ours[k - 1], theirs[k - 1]);
        println!(
            "k = {k:2}: {}/{} ({}/{}), {}/{} ({}/{})",
            a[0][0], a[0][1], b[0][0], b[0][1], a[1][0], a[1][1], b[1][0], b[1][1]
        );
        within &= (0..2).all(|q| a[q][0] <= b[q][0] + 1 && a[q][1] as f64 <= 1.1 * b[q][1] as f64);
    }
    let pairs_zero = (0..n).all(|a| {
        let mut pr = BTreeMap::new();
        pr.insert(2, vec![vec![2 * a, 2 * a + 1]]);
        let tp = t_profile(&net, pr, 1, m, Some(1)).expect("profile");
        (1..=m).all(|k| tp.max(2, k) == 0)
    });
    println!(
        "every pair (2a, 2a + 1) is a (0,2)-sequence at every prefix (verifier): {pairs_zero}"
    );
    println!("every prefix within Sobol's max + 1 and 1.1 x its sum: {within}");
    if let Some(out) = args.get(2) {
        let meta = genmat::formats::JsonMetadata {
            source: Some(format!(
                "examples/pair_chain{} {m} {n}",
                if four { " --4d" } else { "" }
            )),
            ..Default::default()
        };
        let mut file = std::fs::File::create(out).unwrap_or_else(|e| panic!("{out}: {e}"));
        genmat::formats::write_net(&net, genmat::formats::Format::Json, &meta, &mut file)
            .expect("writing the net");
        println!("wrote {out}");
    }
}
