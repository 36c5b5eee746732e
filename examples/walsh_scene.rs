//! `default.toml`'s scene in pbrt's dimension order, designed on the Walsh
//! figure instead of t-values.
//!
//!     cargo run --release --example walsh_scene [BEAM [LAMBDA [MU [OUT]]]]      (defaults 8, 0.03, 0)
//!     ORDER=default cargo run --release --example walsh_scene ...
//!
//! pbrt-v4 draws a camera sample as the pixel (2D), then time (1D), then
//! the lens (2D) (`GetCameraSample`). In that order the dimensions are
//! pixel_x, pixel_y, time, lens_u, lens_v, light_u, light_v, bsdf_u,
//! bsdf_v, and Joe–Kuo Sobol' dimensions 0, 1, 2 already meet what
//! `default.toml` asks of pixel and time (a (0,2)-sequence, and a triple of
//! t <= 1 at every prefix); this program keeps them. Each pair after that
//! is (Y, P·Y) for a unit upper-triangular Y (P the Pascal matrix, Sobol'
//! dimension 1), a (0,2)-sequence for every Y, so every hard condition of
//! the scene holds by construction. Y is built column by column by a beam
//! search (BEAM partial Y kept, every column tried up to column 9, 512 drawn
//! at random after that). With f dimensions placed, a partial Y with k
//! columns adds, at prefix k,
//!
//! `ln W(first f, Y) / W(Sobol' 0..f) + ln W(first f, Y, P·Y) / W(Sobol' 0..f+1)
//!  + LAMBDA · max(0, Σ t(pairs of Y, P·Y with the first f) − the same for Sobol')
//!  + MU · max(0, Σ t(triples of Y or P·Y with the first f) − the same for Sobol')`
//!
//! where W is the Walsh figure of all orders (`genmat::verify::walsh`: the
//! Owen-scrambled variance of a smooth model integrand), computed here in
//! its product form `mean over points of Π (1 + ψ(x_j)) − 1` with the ψ of
//! that module, and checked against `walsh_profile` once at the end. The
//! first term of the lens block is the 4D error study's projection, that of
//! the bsdf block the 8D one. With `ORDER=default` the dimensions are in
//! `default.toml`'s order (pixel, lens, time, light, bsdf): Sobol' 0–1
//! for the pixel, the lens by the beam beside them (so the lens block's
//! term is the 4D error study's projection, pixel + lens), then time as
//! Sobol' dimension 2, not chosen against the lens (so only the 4D
//! figures of that net mean anything), then light and bsdf. It writes
//! the net (genmat JSON) to OUT, and
//! prints the W ratios and the t-values of the hard conditions, computed by
//! genmat's verifier. BENCHMARKS.md ("The scene in pbrt's order, designed
//! on the Walsh figure") compares it with the bundled net.

use std::collections::BTreeMap;

use genmat::verify::merit::t_profile;
use genmat::verify::tvalue::strength_binary;
use genmat::verify::walsh::walsh_profile;
use genmat::{DigitalNet, GenMatrix, JoeKuoTable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

const M: usize = 16;
const N: usize = 1 << M;
const ROWS: usize = 32;
/// Columns tried in full up to this one; later ones are sampled.
const FULL_UP_TO: usize = 9;
const SAMPLED: usize = 512;

/// 1 + ψ(x) in base 2 for a 32-digit coordinate (row 0 in the top bit):
/// ψ = 1/2 − 3·2^-(i+1), i the position of the first nonzero digit, and
/// 1/2 for x = 0 (genmat::verify::walsh's ψ with b = 2).
fn one_plus_psi(x: u32) -> f64 {
    if x == 0 {
        1.5
    } else {
        1.5 - 3.0 * 0.5f64.powi(x.leading_zeros() as i32 + 2)
    }
}

/// Per point n < 2^M, Π over `cols` of 1 + ψ (Gray-code order: every prefix
/// of 2^k points is the net's first 2^k points as a set).
fn factors(cols: &[&[u32]]) -> Vec<f64> {
    let mut x = vec![0u32; cols.len()];
    let mut out = vec![0.0; N];
    for (n, o) in out.iter_mut().enumerate() {
        if n > 0 {
            let c = n.trailing_zeros() as usize;
            for (xj, cj) in x.iter_mut().zip(cols) {
                *xj ^= cj[c];
            }
        }
        *o = x.iter().map(|&v| one_plus_psi(v)).product();
    }
    out
}

/// W at prefix k of the dims behind `base` plus `u` (and `v`): (with u, with u and v).
fn walsh_with(base: &[f64], u: &[u32], v: &[u32], k: usize) -> (f64, f64) {
    let (mut x, mut y) = (0u32, 0u32);
    let (mut a, mut b) = (0.0, 0.0);
    for (n, &f) in base.iter().enumerate().take(1 << k) {
        if n > 0 {
            let c = n.trailing_zeros() as usize;
            x ^= u[c];
            y ^= v[c];
        }
        let fu = f * one_plus_psi(x);
        a += fu;
        b += fu * one_plus_psi(y);
    }
    let n = (1usize << k) as f64;
    (a / n - 1.0, b / n - 1.0)
}

/// Row masks (bit c = entry (i, c)) of the first k rows and columns, as
/// the verifier's `strength_binary` reads them.
fn rows_of(cols: &[u32], k: usize) -> Vec<u64> {
    (0..k)
        .map(|i| (0..k).fold(0u64, |m, c| m | u64::from(cols[c] >> (31 - i) & 1) << c))
        .collect()
}

/// t of a projection (its matrices' row masks) at prefix k, by genmat's
/// verifier.
fn t_of(rows: &[&[u64]], k: usize) -> usize {
    k - strength_binary(rows, k, k, false)
}

/// Column of `base · a`, `a` given as row bits (bit i = row i).
fn apply(base: &[u32], a: u32) -> u32 {
    (0..M)
        .filter(|&i| a >> i & 1 == 1)
        .fold(0, |v, i| v ^ base[i])
}

fn to_net(cols: &[Vec<u32>]) -> DigitalNet {
    DigitalNet::new(
        cols.iter()
            .map(|c| {
                let msb = c.iter().map(|&v| u64::from(v) << 32).collect();
                GenMatrix::from_columns_msb(ROWS, msb).expect("columns")
            })
            .collect(),
    )
    .expect("net")
}

fn main() {
    let arg = |i: usize| std::env::args().nth(i);
    let beam: usize = arg(1).map_or(8, |a| a.parse().expect("BEAM: an integer"));
    let lambda: f64 = arg(2).map_or(0.03, |a| a.parse().expect("LAMBDA: a number"));
    let mu: f64 = arg(3).map_or(0.0, |a| a.parse().expect("MU: a number"));
    let jk = JoeKuoTable::embedded();
    let sob: Vec<Vec<u32>> = (0..9)
        .map(|d| {
            let c = jk.columns_msb(d, M).expect("embedded");
            c.into_iter().map(|v| (v >> 32) as u32).collect()
        })
        .collect();
    let (id, p) = (sob[0].clone(), sob[1].clone());
    let default_order = std::env::var("ORDER").is_ok_and(|v| v == "default");
    let mut dims: Vec<Vec<u32>> = sob[..if default_order { 2 } else { 3 }].to_vec();
    let mut rng = ChaCha8Rng::seed_from_u64(1);

    for name in ["lens", "light", "bsdf"] {
        if default_order && name == "light" {
            dims.push(sob[2].clone());
        }
        let f = dims.len();
        let refs: Vec<&[u32]> = dims.iter().map(|c| &c[..]).collect();
        let base = factors(&refs);
        let sob_refs: Vec<&[u32]> = sob[..f].iter().map(|c| &c[..]).collect();
        let sob_base = factors(&sob_refs);
        let sob_w: Vec<(f64, f64)> = (0..=M)
            .map(|k| walsh_with(&sob_base, &sob[f], &sob[f + 1], k))
            .collect();
        let rows: Vec<Vec<u64>> = dims.iter().map(|c| rows_of(c, M)).collect();
        let sob_rows: Vec<Vec<u64>> = sob[..f + 2].iter().map(|c| rows_of(c, M)).collect();
        // The t sums of the new pairs' pairs (t2) and, with MU, triples (t3)
        // with the first f dims, whose rows are `old`.
        let pairs_of_earlier: Vec<(usize, usize)> = (0..f)
            .flat_map(|a| (a + 1..f).map(move |b| (a, b)))
            .collect();
        let sums = |old: &[Vec<u64>], u: &[u64], v: &[u64], k: usize| -> (usize, usize) {
            let t2 = old
                .iter()
                .map(|d| t_of(&[d, u], k) + t_of(&[d, v], k))
                .sum();
            if mu == 0.0 {
                return (t2, 0);
            }
            let t3 = pairs_of_earlier
                .iter()
                .map(|&(a, b)| t_of(&[&old[a], &old[b], u], k) + t_of(&[&old[a], &old[b], v], k))
                .sum::<usize>()
                + old.iter().map(|d| t_of(&[d, u, v], k)).sum::<usize>();
            (t2, t3)
        };
        let sob_t: Vec<(usize, usize)> = (0..=M)
            .map(|k| sums(&sob_rows[..f], &sob_rows[f], &sob_rows[f + 1], k))
            .collect();
        let mut level: Vec<(f64, Vec<u32>)> = vec![(0.0, vec![1])];
        for c in 1..M {
            let k = c + 1;
            let mut next = Vec::new();
            for (score, y) in &level {
                let n = if c <= FULL_UP_TO { 1 << c } else { SAMPLED };
                for j in 0..n {
                    let low = if c <= FULL_UP_TO {
                        j as u32
                    } else {
                        rng.next_u32() & ((1 << c) - 1)
                    };
                    let mut y2 = y.clone();
                    y2.push(low | 1 << c);
                    let u: Vec<u32> = y2.iter().map(|&a| apply(&id, a)).collect();
                    let v: Vec<u32> = y2.iter().map(|&a| apply(&p, a)).collect();
                    let (wu, wuv) = walsh_with(&base, &u, &v, k);
                    let (ur, vr) = (rows_of(&u, k), rows_of(&v, k));
                    let (t2, t3) = sums(&rows, &ur, &vr, k);
                    let s = (wu / sob_w[k].0).ln()
                        + (wuv / sob_w[k].1).ln()
                        + lambda * t2.saturating_sub(sob_t[k].0) as f64
                        + mu * t3.saturating_sub(sob_t[k].1) as f64;
                    next.push((score + s, y2));
                }
            }
            next.sort_by(|a, b| a.0.total_cmp(&b.0));
            next.truncate(beam);
            level = next;
        }
        let y = &level[0].1;
        let u: Vec<u32> = y.iter().map(|&a| apply(&id, a)).collect();
        let v: Vec<u32> = y.iter().map(|&a| apply(&p, a)).collect();
        let ratios: Vec<String> = (1..=M)
            .map(|k| {
                let w = walsh_with(&base, &u, &v, k);
                format!("{:.2}", w.1 / sob_w[k].1)
            })
            .collect();
        println!(
            "{name} (dims {f}, {}): W ratio of dims 0..={} to Sobol's, k = 1..={M}: {}",
            f + 1,
            f + 1,
            ratios.join(" ")
        );
        dims.push(u);
        dims.push(v);
    }

    let net = to_net(&dims);
    // The product form against the library's Walsh figure, summed over orders.
    let all: Vec<usize> = (0..9).collect();
    let lib = walsh_profile(&net, &all, 9, M, M)
        .expect("profile")
        .expect("small enough");
    let lib_w: f64 = (1..=9).map(|q| lib.at(q, M)).sum();
    let refs: Vec<&[u32]> = dims.iter().map(|c| &c[..]).collect();
    let mine = factors(&refs).iter().sum::<f64>() / N as f64 - 1.0;
    assert!(
        (mine - lib_w).abs() <= 1e-6 * lib_w,
        "product form {mine} vs walsh_profile {lib_w}"
    );
    // The hard conditions, by the verifier.
    let mut pr = BTreeMap::new();
    let (lens, time) = if default_order { (2, 4) } else { (3, 2) };
    pr.insert(
        2,
        vec![vec![0, 1], vec![lens, lens + 1], vec![5, 6], vec![7, 8]],
    );
    pr.insert(3, vec![vec![0, 1, time]]);
    let tp = t_profile(&net, pr, 1, M, Some(1)).expect("profile");
    let worst = |q: usize| (1..=M).map(|k| tp.max(q, k)).max().unwrap_or(0);
    println!(
        "hard conditions over every prefix: the four pairs t <= {}, (pixel_x, pixel_y, time) t <= {}",
        worst(2),
        worst(3)
    );
    if let Some(out) = arg(4) {
        let mut file = std::fs::File::create(&out).unwrap_or_else(|e| panic!("{out}: {e}"));
        genmat::formats::write_net(
            &net,
            genmat::formats::Format::Json,
            &Default::default(),
            &mut file,
        )
        .expect("write");
        println!(
            "wrote {out} (dimensions in {})",
            if default_order {
                "default.toml's order: pixel_x pixel_y lens_u lens_v time light_u light_v bsdf_u bsdf_v"
            } else {
                "pbrt's order: pixel_x pixel_y time lens_u lens_v light_u light_v bsdf_u bsdf_v"
            }
        );
    }
}
