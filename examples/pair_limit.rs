//! What two (0,2)-sequence pairs can reach, by exhaustion.
//!
//!     cargo run --release --example pair_limit [M]      (M = 4..=7, default 6)
//!
//! In base 2 with unit upper-triangular matrices, the only partner of the
//! identity that makes a (0,2)-sequence is the Pascal matrix P (checked
//! here column by column), so a block of two such pairs is, after one
//! common right factor, (I, P, T, P·T) for a unit upper-triangular T. This
//! program tries every T with m = M columns and reports how close the four
//! triples can come to Joe–Kuo Sobol' dimensions 0–3 — issue 8's scene
//! target (sum of t no worse at the full size, within 1.1x at every
//! prefix) — and how close their Walsh figure (orders 2 to 4, the
//! Owen-scrambled variance of a smooth model integrand; genmat::verify::walsh)
//! can come to Sobol's. BENCHMARKS.md ("Merit search") quotes its output.

use std::collections::BTreeMap;

use genmat::verify::merit::{subsets, t_profile};
use genmat::verify::walsh::walsh_profile;
use genmat::{DigitalNet, Field, GenMatrix, JoeKuoTable};

fn sobol(d: usize, m: usize) -> GenMatrix {
    JoeKuoTable::embedded().matrix(d, m, m).expect("embedded")
}

fn triple_sums(net: &DigitalNet, m: usize) -> Vec<usize> {
    let dims: Vec<usize> = (0..net.n_dims()).collect();
    let mut pr = BTreeMap::new();
    pr.insert(3, subsets(&dims, 3));
    let p = t_profile(net, pr, 1, m, Some(1)).expect("profile");
    (1..=m).map(|k| p.sum(3, k)).collect()
}

/// The Walsh figure of orders 2..=4 over all four dims, k = 1..=m.
fn walsh(net: &DigitalNet, m: usize) -> Vec<f64> {
    let w = walsh_profile(net, &[0, 1, 2, 3], 4, 1, m)
        .expect("profile")
        .expect("small");
    (1..=m).map(|k| (2..=4).map(|q| w.at(q, k)).sum()).collect()
}

fn main() {
    let m: usize = std::env::args()
        .nth(1)
        .map_or(6, |a| a.parse().expect("M: an integer"));
    assert!((4..=7).contains(&m), "M from 4 to 7 (2^21 matrices at 7)");
    let (id, p) = (sobol(0, m), sobol(1, m));

    // The (0,2)-partners of I among unit upper-triangular matrices.
    let pair = |x: &GenMatrix| {
        let net = DigitalNet::new(vec![id.clone(), x.clone()]).expect("net");
        let mut pr = BTreeMap::new();
        pr.insert(2, vec![vec![0, 1]]);
        let tp = t_profile(&net, pr, 1, m, Some(1)).expect("profile");
        (1..=m).all(|k| tp.max(2, k) == 0)
    };
    let free = m * (m - 1) / 2;
    let matrix = |code: u64| {
        let mut t = GenMatrix::identity(Field::BINARY, m, m).expect("size");
        let mut b = 0;
        for c in 1..m {
            for i in 0..c {
                t.set(i, c, ((code >> b) & 1) as _);
                b += 1;
            }
        }
        t
    };
    if m <= 6 {
        let partners: Vec<u64> = (0..1u64 << free).filter(|&c| pair(&matrix(c))).collect();
        println!(
            "m = {m}: {} unit upper-triangular partner(s) of I make a (0,2)-sequence; P is one: {}",
            partners.len(),
            partners.iter().any(|&c| matrix(c) == p)
        );
    }

    let sob = DigitalNet::new((0..4).map(|d| sobol(d, m)).collect()).expect("net");
    let target = triple_sums(&sob, m);
    println!("Sobol' dims 0-3, sum of t over the 4 triples, k = 1..{m}: {target:?}");
    let w_target = walsh(&sob, m);
    let (mut w_dominated, mut w_best_worst, mut w_best_mean) = (0u64, f64::INFINITY, f64::INFINITY);
    let (mut full_ok, mut met, mut best_full) = (0u64, 0u64, usize::MAX);
    let mut best: (f64, Vec<usize>) = (f64::INFINITY, Vec::new());
    for code in 0..1u64 << free {
        let t = matrix(code);
        let net = DigitalNet::new(vec![
            id.clone(),
            p.clone(),
            t.clone(),
            p.mul_right(&t).expect("m x m"),
        ])
        .expect("net");
        let r: Vec<f64> = walsh(&net, m)
            .iter()
            .zip(&w_target)
            .map(|(a, b)| a / b)
            .collect();
        let worst = r.iter().copied().fold(0.0, f64::max);
        if worst <= 1.0 + 1e-12 {
            w_dominated += 1;
        }
        w_best_worst = w_best_worst.min(worst);
        w_best_mean = w_best_mean.min((r.iter().map(|v| v.ln()).sum::<f64>() / m as f64).exp());
        let s = triple_sums(&net, m);
        best_full = best_full.min(s[m - 1]);
        if s[m - 1] <= target[m - 1] {
            full_ok += 1;
            let ratio = s
                .iter()
                .zip(&target)
                .filter(|(_, b)| **b > 0)
                .map(|(a, b)| *a as f64 / *b as f64)
                .fold(0.0, f64::max);
            if ratio <= 1.1 {
                met += 1;
            }
            if ratio < best.0 {
                best = (ratio, s);
            }
        }
    }
    println!(
        "(I, P, T, PT) over all 2^{free} T: best full-size sum {best_full}; {full_ok} T no worse than Sobol' at k = {m}, \
         {met} of them within 1.1x at every prefix; the best of those reaches {:.3}x ({:?})",
        best.0, best.1
    );
    println!(
        "Walsh figure, orders 2-4, against Sobol' dims 0-3: {w_dominated} T no worse at every prefix; \
         the smallest worst ratio over k = 1..{m} is {w_best_worst:.3}, the smallest geometric mean {w_best_mean:.3}"
    );
}
