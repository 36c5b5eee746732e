//! The Rust side of the Python package's benchmark (python/bench.py):
//! the best wall time of `fill_points` over a few runs, for Joe–Kuo
//! Sobol' (m = 32, 32 rows) on the first `dims` dimensions, into one
//! buffer whose pages are mapped, as `Net.points(..., out=)` fills a
//! preallocated numpy array.
//!
//! `cargo run --release --example fill_time -- DIMS LOG2_N RANDOMIZE DTYPE [RUNS]`
//! with DTYPE f64, f32, u32 or u64; prints the seconds.

use genmat::points::{Order, PointFormat, PointValue, PointsRequest, fill_points};
use genmat::{DigitalNet, JoeKuoTable};

fn best<T: PointValue>(req: &PointsRequest, len: usize, runs: usize) -> f64 {
    // One buffer, written once before the runs (its pages mapped), as the
    // Python side fills a preallocated array (`out=`).
    let mut out = vec![T::default(); len];
    fill_points(req, 0, &mut out).expect("fits");
    let mut best = f64::INFINITY;
    for _ in 0..runs {
        let start = std::time::Instant::now();
        fill_points(req, 0, &mut out).expect("fits");
        std::hint::black_box(&out);
        best = best.min(start.elapsed().as_secs_f64());
    }
    best
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 4 {
        eprintln!("usage: fill_time DIMS LOG2_N RANDOMIZE DTYPE [RUNS]");
        std::process::exit(2);
    }
    let s: usize = args[0].parse().expect("DIMS");
    let k: u32 = args[1].parse().expect("LOG2_N");
    let randomization = args[2].parse().expect("RANDOMIZE");
    let runs: usize = args.get(4).map_or(5, |r| r.parse().expect("RUNS"));
    let dims: Vec<usize> = (0..s).collect();
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &dims, 32, 32).expect("Sobol'");
    let n = 1u64 << k;
    let req = PointsRequest {
        net: &net,
        dims: &dims,
        key_dims: None,
        n,
        order: Order::Natural,
        randomization,
        seed: 1,
        format: PointFormat::Text,
    };
    let len = n as usize * s;
    let secs = match args[3].as_str() {
        "f64" => best::<f64>(&req, len, runs),
        "f32" => best::<f32>(&req, len, runs),
        "u32" => best::<u32>(&req, len, runs),
        "u64" => best::<u64>(&req, len, runs),
        other => {
            eprintln!("DTYPE {other}: expected f64, f32, u32 or u64");
            std::process::exit(2);
        }
    };
    println!("{secs:.6}");
}
