//! Every MatBuilder profile solved (hard conditions met, soft ones and the
//! default merit optimised), one criterion group each, on the machine's
//! cores; then the scene specs and the general-purpose net, with their
//! quality beside Joe–Kuo Sobol' printed once before timing.
//!
//!     cargo bench --bench solve
//!
//! Figures are in BENCHMARKS.md.

use std::hint::black_box;
use std::path::Path;
use std::time::Duration;

use criterion::{Criterion, criterion_group, criterion_main};
use genmat::solve::{SolveOptions, solve};
use genmat::spec::parse_spec;

fn profiles(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("constraints/matbuilder");
    let mut names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".txt"))
        .collect();
    names.sort();
    let mut g = c.benchmark_group("matbuilder_profiles");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(300));
    g.measurement_time(Duration::from_secs(2));
    for name in names {
        let path = dir.join(&name);
        let spec = parse_spec(&std::fs::read_to_string(&path).unwrap(), &name).unwrap();
        let opts = SolveOptions::default();
        match solve(&spec, &opts, &|_| {}) {
            Ok(s) => {
                let earned: f64 = s
                    .report
                    .conditions
                    .iter()
                    .filter_map(|c| c.earned)
                    .fold(0.0, |a, b| a + b);
                let merit = s.report.merit.as_ref().map(|m| (m.primary, m.secondary));
                eprintln!(
                    "{name}: soft earned {earned:.3}, merit {merit:?}, {} restarts, {} backtracks",
                    s.stats.restarts, s.stats.backtracks
                )
            }
            Err(e) => eprintln!("{name}: {e}"),
        }
        g.bench_function(name.trim_end_matches(".txt"), |b| {
            b.iter(|| black_box(solve(&spec, &opts, &|_| {}).is_ok()))
        });
    }
    g.finish();
}

/// The scene specs and the general-purpose net, each beside Joe–Kuo
/// Sobol' with as many dimensions (max and sum of t of pairs and triples
/// at the full size and the worst ratio over the prefixes, printed once),
/// then timed on 2 threads.
fn scenes(c: &mut Criterion) {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("constraints");
    let mut g = c.benchmark_group("merit_scenes");
    g.sample_size(10);
    g.warm_up_time(Duration::from_millis(500));
    g.measurement_time(Duration::from_secs(8));
    for name in ["default.toml", "pathtracer.toml", "general.toml"] {
        let path = dir.join(name);
        let spec = parse_spec(&std::fs::read_to_string(&path).unwrap(), name).unwrap();
        let opts = SolveOptions {
            threads: Some(2),
            ..SolveOptions::default()
        };
        let sol = solve(&spec, &opts, &|_| {}).unwrap();
        let dims: Vec<usize> = (0..spec.n_dims()).collect();
        let m = spec.m();
        let sobol =
            genmat::DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &dims, m, 32).unwrap();
        let merit = spec.merit().unwrap();
        let cmp = genmat::verify::compare::compare(
            &sol.net,
            &sobol,
            &dims,
            &[2, 3],
            merit.from(),
            m,
            Some(2),
        )
        .unwrap();
        for q in [2, 3] {
            let rows: Vec<_> = cmp.rows.iter().filter(|r| r.order == q).collect();
            let last = rows.last().unwrap();
            let worst_sum = rows
                .iter()
                .filter(|r| r.base_sum > 0)
                .map(|r| r.net_sum as f64 / r.base_sum as f64)
                .fold(0.0, f64::max);
            let worst_max = rows
                .iter()
                .map(|r| r.net_max as i64 - r.base_max as i64)
                .max()
                .unwrap();
            eprintln!(
                "{name} order {q}: at k = {m} max {} (Sobol' {}) sum {} (Sobol' {}); over k = {}..{m}: sum ratio <= {worst_sum:.3}, max - Sobol's max <= {worst_max}",
                last.net_max,
                last.base_max,
                last.net_sum,
                last.base_sum,
                merit.from()
            );
        }
        g.bench_function(name.trim_end_matches(".toml"), |b| {
            b.iter(|| black_box(solve(&spec, &opts, &|_| {}).is_ok()))
        });
    }
    g.finish();
}

criterion_group!(solve_benches, profiles, scenes);
criterion_main!(solve_benches);
