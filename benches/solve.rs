//! Every MatBuilder profile solved (hard conditions met, soft ones
//! maximised), one criterion group each, on the machine's cores.
//!
//!     cargo bench --bench solve
//!
//! The soft score per profile is printed once before timing. Figures are
//! in BENCHMARKS.md.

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
                let earned: f64 = s.report.conditions.iter().filter_map(|c| c.earned).sum();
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

criterion_group!(solve_benches, profiles);
criterion_main!(solve_benches);
