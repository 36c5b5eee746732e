//! How close to Joe–Kuo Sobol' dims 0–3 a pixel pair and a lens pair can
//! come on the Walsh figure when both pairs are (0,2)-sequences.
//!
//!     cargo run --release --example lens_anneal -- NET [STEPS [SEED [OUT]]]   (defaults 30000, 1)
//!
//! NET's first four dimensions are taken as pixel_x, pixel_y, lens_u,
//! lens_v (base 2, `genmat solve` output of a spec whose (0,1) and (2,3)
//! are (0,2)-sequences). In base 2 every upper-triangular (0,2)-sequence
//! pair is (C, P·C) with P the Pascal matrix (`examples/pair_limit`), so
//! after one common right factor only the lens block's C is free, and
//! every C is reached from any other by right-multiplying the lens block
//! with unit upper-triangular matrices, one column addition at a time:
//! column c of both lens matrices plus their column i < c. That move keeps
//! the lens pair (0,2) and the pixel pair as it is.
//!
//! Simulated annealing over those moves (one or two per step; temperature
//! from 0.3 down to 0.001) minimises, with W_q the geometric mean over the
//! prefixes k = 1..m of the Walsh figure of order q on dims 0–3 divided by
//! Sobol's (`genmat::verify::walsh::walsh_profile`),
//!
//! `10 · ln max(W_2, W_3, W_4) + ln W_2 + ln W_3 + ln W_4`,
//!
//! the worst order first. It prints the start and the best W_2 / W_3 / W_4
//! and writes the best four dimensions (genmat JSON) to OUT. BENCHMARKS.md
//! ("What the scene's hard conditions cost") has the runs.

use genmat::formats::{self, Loaded, ReadOptions};
use genmat::verify::walsh::walsh_profile;
use genmat::{DigitalNet, GenMatrix, JoeKuoTable};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// W_2, W_3, W_4 of `net` against `base` (per order, per prefix).
fn ratios(net: &DigitalNet, base: &[Vec<f64>]) -> [f64; 3] {
    let m = net.n_cols();
    let p = walsh_profile(net, &[0, 1, 2, 3], 4, 1, m)
        .expect("dims 0-3")
        .expect("2^m x 4 within the work cap")
        .values;
    let mut g = [0.0; 3];
    for q in 2..=4 {
        let logs: f64 = p[q - 1]
            .iter()
            .zip(&base[q - 1])
            .map(|(x, y)| (x / y).ln())
            .sum();
        g[q - 2] = (logs / m as f64).exp();
    }
    g
}

fn objective(g: &[f64; 3]) -> f64 {
    let worst = g.iter().copied().fold(0.0f64, f64::max);
    10.0 * worst.ln() + g.iter().map(|x| x.ln()).sum::<f64>()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = args
        .first()
        .expect("usage: lens_anneal NET [STEPS [SEED [OUT]]]");
    let steps: usize = args.get(1).map_or(30_000, |s| s.parse().expect("STEPS"));
    let seed: u64 = args.get(2).map_or(1, |s| s.parse().expect("SEED"));
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let net = match formats::read_str(&text, path, None, ReadOptions::default()).expect("a net") {
        Loaded::Net(n) => n,
        Loaded::Sobol { .. } => panic!("{path}: direction numbers, not a designed net"),
    };
    assert!(
        net.field().is_binary() && net.n_dims() >= 4,
        "{path}: base 2 and at least 4 dims"
    );
    let (m, rows) = (net.n_cols(), net.n_rows());
    let sobol = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 2, 3], m, rows).expect("Sobol'");
    let base = walsh_profile(&sobol, &[0, 1, 2, 3], 4, 1, m)
        .expect("dims 0-3")
        .expect("within the work cap")
        .values;
    let cols = |d: usize| -> Vec<u64> { net.matrix(d).columns_msb().expect("binary").to_vec() };
    let pixel = [cols(0), cols(1)];
    let build = |lens: &[Vec<u64>; 2]| -> DigitalNet {
        let mats = pixel
            .iter()
            .chain(lens)
            .map(|c| GenMatrix::from_columns_msb(rows, c.clone()).expect("columns"))
            .collect();
        DigitalNet::new(mats).expect("four matrices")
    };
    let mut lens = [cols(2), cols(3)];
    let mut now = ratios(&build(&lens), &base);
    let mut now_f = objective(&now);
    println!(
        "start W2 / W3 / W4 = {:.3} / {:.3} / {:.3}",
        now[0], now[1], now[2]
    );
    let mut best = (now_f, now, lens.clone());
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    for step in 0..steps {
        let temp = 0.3 * (1.0 - step as f64 / steps as f64) + 1e-3;
        let mut next = lens.clone();
        for _ in 0..1 + rng.next_u32() % 2 {
            let c = 1 + rng.next_u32() as usize % (m - 1);
            let i = rng.next_u32() as usize % c;
            for l in next.iter_mut() {
                l[c] ^= l[i];
            }
        }
        let g = ratios(&build(&next), &base);
        let f = objective(&g);
        let u = (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        if f <= now_f || u < ((now_f - f) / temp).exp() {
            (lens, now, now_f) = (next, g, f);
            if now_f < best.0 {
                best = (now_f, now, lens.clone());
            }
        }
    }
    let g = best.1;
    println!(
        "best  W2 / W3 / W4 = {:.3} / {:.3} / {:.3} ({steps} steps, seed {seed})",
        g[0], g[1], g[2]
    );
    if let Some(out) = args.get(3) {
        let meta = formats::JsonMetadata {
            source: Some(format!("examples/lens_anneal {path} {steps} {seed}")),
            ..Default::default()
        };
        let mut file = std::fs::File::create(out).unwrap_or_else(|e| panic!("{out}: {e}"));
        formats::write_net(&build(&best.2), formats::Format::Json, &meta, &mut file)
            .expect("writing the net");
        println!("wrote {out}");
    }
}
