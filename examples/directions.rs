//! Sobol' direction numbers searched for the first S dimensions
//! (`construction = "sobol"`), beside Joe–Kuo's `new-joe-kuo-6.21201` on
//! the search's criterion: per dimension j, the sum over prefix sizes
//! k = 1..m of the worst t_k of the pairs (i, j), i < j (or, with `d6`,
//! Joe and Kuo's D^(6) of those t_k), and over all pairs the sum of t_k
//! over every k. Figures in BENCHMARKS.md.
//!
//!     cargo run --release --example directions -- [S] [M] [CANDIDATES] [SEED] [joe-kuo|scratch] [PROPERTY_A] [t-sums|d1..d9]
//!
//! `joe-kuo` (the default) improves Joe–Kuo's table; `scratch` builds one
//! component by component.

use std::time::Instant;

use genmat::JoeKuoTable;
use genmat::solve::directions::{
    Criterion, DimScore, DirectionOptions, Start, search, table_scores,
};

fn main() {
    let arg = |i: usize, d: usize| -> usize {
        std::env::args()
            .nth(i)
            .map_or(d, |s| s.parse().expect("a number"))
    };
    let (dims, m, candidates, seed) = (arg(1, 1000), arg(2, 32), arg(3, 64), arg(4, 1));
    let start_from = match std::env::args().nth(5).as_deref() {
        None | Some("joe-kuo") => Start::JoeKuo,
        Some("scratch") => Start::Scratch,
        Some(other) => panic!("{other}: expected joe-kuo or scratch"),
    };
    let criterion = match std::env::args().nth(7).as_deref() {
        None | Some("t-sums") => Criterion::TSums,
        Some(d) => Criterion::of_power(
            d.strip_prefix('d')
                .and_then(|q| q.parse().ok())
                .expect("t-sums or d1..d9"),
        )
        .expect("d1..d9"),
    };
    let start = Instant::now();
    let found = search(
        &DirectionOptions {
            dims,
            m,
            candidates,
            seed: seed as u64,
            start: start_from,
            property_a: arg(6, 0),
            criterion,
            ..Default::default()
        },
        &|p| {
            if p.done % 100 == 0 {
                eprintln!(
                    "{} / {} dimensions, {:.1} s",
                    p.done,
                    p.total,
                    start.elapsed().as_secs_f64()
                );
            }
        },
    )
    .expect("search");
    let seconds = start.elapsed().as_secs_f64();
    let ours = table_scores(&found.table, dims, m, criterion).expect("scores");
    let theirs = table_scores(JoeKuoTable::embedded(), dims, m, criterion).expect("scores");
    // What the search holds each dimension to: the sum of its worst t, or
    // D^(q) (as a number).
    let key = |s: &DimScore| match criterion {
        Criterion::TSums => s.max_sum as f64,
        Criterion::D(_) => criterion.d_value(s.d),
    };
    let not_worse = ours
        .iter()
        .zip(&theirs)
        .filter(|(a, b)| key(a) <= key(b))
        .count();
    let better = ours
        .iter()
        .zip(&theirs)
        .filter(|(a, b)| key(a) < key(b))
        .count();
    let worst_gap = ours
        .iter()
        .zip(&theirs)
        .enumerate()
        .map(|(j, (a, b))| (key(a) - key(b), j + 1))
        .max_by(|x, y| x.0.total_cmp(&y.0))
        .expect("a dimension");
    let sum =
        |s: &[DimScore]| -> (f64, u64) { (s.iter().map(key).sum(), s.iter().map(|x| x.sum).sum()) };
    let (om, os) = sum(&ours);
    let (tm, ts) = sum(&theirs);
    let changed = found
        .table
        .entries()
        .iter()
        .zip(JoeKuoTable::embedded().entries())
        .filter(|(a, b)| a != b)
        .count();
    println!(
        "{dims} dimensions, prefixes 1..{m}, {candidates} candidates per dimension, seed {seed}, start {start_from:?}, criterion {criterion:?}, Property A up to {}: {seconds:.1} s, {} candidates scored, {changed} dimensions differ from Joe–Kuo's; Property A up to {} holds: {}",
        arg(6, 0),
        found.candidates,
        dims.min(1111),
        genmat::solve::directions::has_property_a(found.table.entries(), dims.min(1111))
    );
    println!(
        "  per dimension, the criterion's score (sum over k of the worst pair t, or D^(q)): no worse than Joe–Kuo in {not_worse} of {}, better in {better}; largest excess {:.1} (dimension {})",
        dims - 1,
        worst_gap.0,
        worst_gap.1
    );
    println!(
        "  totals: sum over dimensions of that: genmat {om:.0}, Joe–Kuo {tm:.0}; sum of every pair's t over every k: genmat {os}, Joe–Kuo {ts} ({:+.2}%)",
        100.0 * (os as f64 / ts as f64 - 1.0)
    );
}
