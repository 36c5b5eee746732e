//! Tests of the solver's parts, each against an oracle outside the part:
//! the merit evaluator against `verify::merit` (t-values computed by the
//! verifier's own code), construction and the finished net against the
//! independent spec checker.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::budget::Budget;
use super::construct::{InternalStats, construct};
use super::plan::Plan;
use super::score::Scorer;
use super::*;
use crate::Field;
use crate::net::GenMatrix;
use crate::net::RowMatrix;
use crate::spec::parse_spec;
use crate::verify::spec_check::{check_condition, check_spec};

/// Every spec the repository ships: the bundled TOML specs and
/// MatBuilder's profiles, as (name, text).
fn bundled() -> Vec<(String, String)> {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("constraints");
    let mut out = Vec::new();
    for dir in [root.clone(), root.join("matbuilder")] {
        let mut names: Vec<_> = std::fs::read_dir(&dir)
            .expect("constraints/ is in the repository")
            .map(|e| e.expect("entry").path())
            .filter(|p| {
                let ext = p.extension().and_then(|e| e.to_str());
                // The TOML twins of the profiles say the same as the .txt.
                ext == Some("toml") && dir == root || ext == Some("txt") && dir != root
            })
            .collect();
        names.sort();
        for p in names {
            let text = std::fs::read_to_string(&p).expect("readable");
            out.push((p.file_name().unwrap().to_string_lossy().into_owned(), text));
        }
    }
    assert!(
        out.len() >= 17,
        "4 bundled specs and 13 profiles, got {}",
        out.len()
    );
    out
}

/// Specs written to reach every branch of the merit: both aggregates,
/// powers, order weights, a window with far pairs, order 4, a baseline,
/// soft conditions, base 3.
const MERIT_SPECS: &[&str] = &[
    "m = 8\ndims = 6\n[merit]\norders = [2, 3, 4]\nweights = [1, 0.5, 0.25]\naggregate = \"sum-then-max\"\npower = 1.7\n",
    "m = 10\ndims = 8\n[merit]\nneighbours = 3\nall_pairs_at = 9\nfrom = 4\n",
    "m = 9\ndims = 5\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [2, 3, 4]\nt = 2\nweight = 1.5\n[merit]\nbaseline = \"sobol\"\npower = 2\n",
    "base = 3\nm = 5\ndims = 4\n[[net]]\ndims = [1, 2]\nshapes = \"stratified\"\nweight = 0.7\n[merit]\norders = [2, 3]\naggregate = \"sum-then-max\"\n",
];

/// A random unit upper-triangular m x m matrix.
fn random_triangular(field: Field, m: usize, rng: &mut ChaCha8Rng) -> GenMatrix {
    let mut c = GenMatrix::zeros(field, m, m).expect("size");
    for i in 0..m {
        c.set(i, i, 1);
        for col in i + 1..m {
            c.set(
                i,
                col,
                (rng.next_u64() % u64::from(field.base())) as crate::Digit,
            );
        }
    }
    c
}

/// The evaluator fed every matrix of `net` (with the Joe–Kuo baseline
/// where the spec names it, as `solve` sets it).
fn evaluate(spec: &Spec, net: &DigitalNet) -> Scorer {
    let m = spec.m();
    let mut scorer = Scorer::new(spec);
    if let Some(crate::spec::Baseline::Sobol) = spec.merit().and_then(|mr| mr.baseline()) {
        let dims: Vec<usize> = (0..spec.n_dims()).collect();
        let (_, rows) = construct::sobol_rows(&dims, m).expect("Sobol'");
        let rows: Vec<(usize, RowMatrix)> = rows.into_iter().enumerate().collect();
        scorer.set_baseline(&rows);
    }
    let all: Vec<(usize, RowMatrix)> = net
        .matrices()
        .iter()
        .enumerate()
        .map(|(d, c)| (d, RowMatrix::of(c, m)))
        .collect();
    scorer.commit(&all);
    scorer
}

fn close(a: f64, b: f64) -> bool {
    (a - b).abs() <= 1e-9 * (1.0 + a.abs().max(b.abs()))
}

/// The oracle: what the evaluator holds for `net` equals `verify`'s merit
/// (t-values by the verifier's code, folded by `verify::merit`) in every
/// (order, prefix) cell, in both terms, in the soft penalty and in the
/// excess over the baseline.
fn assert_merit_agrees(name: &str, spec: &Spec, net: &DigitalNet) {
    let report = check_spec(net, spec, None).expect("check");
    let Some(merit) = report.merit else {
        assert!(
            Scorer::new(spec).is_empty(),
            "{name}: no merit, nothing scored"
        );
        return;
    };
    let scorer = evaluate(spec, net);
    let cells = scorer.cells();
    assert_eq!(
        cells.iter().map(|c| c.0).collect::<Vec<_>>(),
        merit.by_order.keys().copied().collect::<Vec<_>>(),
        "{name}: orders"
    );
    for (q, per_k) in &cells {
        let om = &merit.by_order[q];
        assert_eq!(per_k.len(), om.max.len(), "{name}: prefixes of order {q}");
        for (ki, &(_, max, sum)) in per_k.iter().enumerate() {
            let k = merit.from + ki;
            assert_eq!(max, om.max[ki], "{name}: max t of order {q} at k = {k}");
            assert_eq!(sum, om.sum[ki], "{name}: sum of t of order {q} at k = {k}");
        }
    }
    let v = scorer.value();
    assert!(
        close(v.soft, merit.soft_penalty),
        "{name}: soft {} vs {}",
        v.soft,
        merit.soft_penalty
    );
    assert!(
        close(v.primary, merit.primary),
        "{name}: first term {} vs {}",
        v.primary,
        merit.primary
    );
    assert!(
        close(v.secondary, merit.secondary),
        "{name}: tie-break {} vs {}",
        v.secondary,
        merit.secondary
    );
    let excess = merit.baseline.as_ref().map_or(0.0, |b| b.excess);
    assert!(
        close(v.excess, excess),
        "{name}: excess {} vs {excess}",
        v.excess
    );
}

#[test]
fn the_evaluator_agrees_with_verify_on_random_nets() {
    let mut specs: Vec<(String, Spec)> = bundled()
        .into_iter()
        .map(|(n, t)| {
            let spec = parse_spec(&t, &n).expect("bundled specs parse");
            (n, spec)
        })
        .collect();
    for (i, t) in MERIT_SPECS.iter().enumerate() {
        specs.push((
            format!("merit spec {i}"),
            parse_spec(t, "test").expect("parses"),
        ));
    }
    let mut rng = ChaCha8Rng::seed_from_u64(28);
    let mut checked = 0;
    for (name, spec) in &specs {
        for _ in 0..2 {
            let mats = (0..spec.n_dims())
                .map(|_| random_triangular(spec.field(), spec.m(), &mut rng))
                .collect();
            let net = DigitalNet::new(mats).expect("net");
            assert_merit_agrees(name, spec, &net);
            checked += 1;
        }
    }
    assert_eq!(checked, 2 * specs.len());
}

#[test]
fn the_evaluator_agrees_with_verify_on_every_solved_spec() {
    let mut solved = 0;
    for (name, text) in bundled() {
        let spec = parse_spec(&text, &name).expect("parses");
        match solve(&spec, &SolveOptions::default(), &|_| {}) {
            Ok(sol) => {
                assert_merit_agrees(&name, &spec, &sol.net);
                solved += 1;
            }
            Err(crate::Error::Infeasible { .. }) => assert_eq!(name, "optimal_control.txt"),
            Err(e) => panic!("{name}: {e}"),
        }
    }
    assert_eq!(solved, 16, "every bundled spec but optimal_control solves");
}

/// The spec and its plan.
fn planned(text: &str) -> (Spec, Vec<Vec<usize>>, Vec<bool>) {
    let spec = parse_spec(text, "test").expect("parses");
    let scorer = Scorer::new(&spec);
    let mut warnings = Vec::new();
    let plan = Plan::new(&spec, &scorer, None, &mut warnings).expect("plan");
    let dims = plan.blocks.iter().map(|b| b.dims.clone()).collect();
    let anchored = plan.blocks.iter().map(|b| b.anchored).collect();
    drop(plan);
    (spec, dims, anchored)
}

#[test]
fn the_plan_splits_dimensions_by_the_hard_conditions_that_link_them() {
    let (_, blocks, anchored) = planned(
        "m = 6\ndims = 6\n[[net]]\ndims = [4, 1]\n[[net]]\ndims = [1, 3]\nt = 1\n\
         [[net]]\ndims = [0, 5]\n[[net]]\ndims = [2, 5]\nweight = 1\n",
    );
    // The soft pair links nothing; most conditions first, free dims last.
    assert_eq!(blocks, vec![vec![1, 3, 4], vec![0, 5], vec![2]]);
    assert_eq!(anchored, vec![true, false, false]);
}

#[test]
fn the_plan_reduces_an_unscored_final_size_net_to_hammersley() {
    // A (0,6,3)-net at the final size only, with no merit: one dimension
    // becomes the reversed identity and the rest a progressive pair.
    let spec = parse_spec(
        "m = 6\ndims = 3\nmerit = false\n[[net]]\ndims = [0, 1, 2]\nfrom = 6\n",
        "test",
    )
    .expect("parses");
    let scorer = Scorer::new(&spec);
    let mut warnings = Vec::new();
    let plan = Plan::new(&spec, &scorer, None, &mut warnings).expect("plan");
    let reduced: Vec<usize> = (0..3).filter(|&d| plan.fixed[d].is_some()).collect();
    assert_eq!(reduced.len(), 1);
    assert_eq!(
        plan.fixed[reduced[0]].as_ref(),
        Some(&GenMatrix::reversed_identity(spec.field(), 6, 6).expect("size"))
    );
    assert!(warnings.is_empty(), "nothing scores it: no warning");
    assert_eq!(
        plan.blocks[0].hard[0].1.from, 1,
        "the rest holds progressively"
    );
}

#[test]
fn the_budget_scales_with_the_effort_and_stops_at_zero() {
    let spec = parse_spec("m = 8\ndims = 4\n", "test").expect("parses");
    let scorer = Scorer::new(&spec);
    let at = |effort: f64| {
        let o = SolveOptions {
            effort,
            ..SolveOptions::default()
        };
        Budget::new(&o, std::time::Instant::now(), &scorer, Duration::ZERO)
    };
    assert!(!at(0.0).optimise);
    assert_eq!(at(0.0).planned_passes(), 0);
    assert_eq!(at(0.0).n_internal(), 1);
    assert_eq!(at(1.0).planned_passes(), 2);
    assert_eq!(at(1.0).n_internal(), 3);
    assert_eq!(at(4.0).n_internal(), 8, "at most 8 internal solutions");
    let (_, blocks, _) = planned("m = 8\ndims = 4\n");
    assert_eq!(blocks.len(), 4);
    let mut warnings = Vec::new();
    let plan = Plan::new(&spec, &scorer, None, &mut warnings).expect("plan");
    let n = at(1.0).n_orient_for(&scorer, &plan.blocks[0]);
    assert!((4..=32).contains(&n), "{n} orientations");
    assert_eq!(at(0.0).n_orient_for(&scorer, &plan.blocks[0]), 1);
    let no_merit = parse_spec("m = 8\ndims = 4\nmerit = false\n", "test").expect("parses");
    let o = SolveOptions::default();
    assert!(
        !Budget::new(
            &o,
            std::time::Instant::now(),
            &Scorer::new(&no_merit),
            Duration::ZERO
        )
        .optimise
    );
}

/// A spec planned and constructed, for the parts after construction.
struct Constructed<'a> {
    spec: &'a Spec,
    scorer: &'a Scorer,
    plan: &'a Plan<'a>,
    budget: Budget,
    report: &'a Reporter<'a>,
    internals: Vec<super::construct::Internals>,
    stats: SolveStats,
}

/// Parse `text`, plan it, construct its internal solutions from `seed`
/// with the default options, and hand all of it to `body`.
fn with_construction(text: &str, seed: u64, body: impl FnOnce(Constructed<'_>)) {
    let spec = parse_spec(text, "test").expect("parses");
    let scorer = Scorer::new(&spec);
    let mut warnings = Vec::new();
    let plan = Plan::new(&spec, &scorer, None, &mut warnings).expect("plan");
    let budget = Budget::new(
        &SolveOptions::default(),
        std::time::Instant::now(),
        &scorer,
        Duration::ZERO,
    );
    let mut stats = SolveStats::default();
    let report = Reporter {
        progress: &|_| {},
        n_blocks: plan.blocks.len(),
        n_cols: plan.m,
        passes_planned: None,
    };
    let internals = construct(&plan, &budget, seed, &mut stats, &report).expect("solvable");
    body(Constructed {
        spec: &spec,
        scorer: &scorer,
        plan: &plan,
        budget,
        report: &report,
        internals,
        stats,
    });
}

#[test]
fn constructed_solutions_meet_their_blocks_hard_conditions() {
    let specs = [
        "m = 10\ndims = 5\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [1, 2, 3]\nt = 2\n[[net]]\ndims = [3, 4]\nfrom = 4\n",
        "base = 3\nm = 6\ndims = 4\n[[net]]\ndims = [0, 1, 2]\n[[net]]\ndims = [2, 3]\nshapes = \"stratified\"\n",
        "m = 8\ndims = 4\nstructure = \"full\"\n[[net]]\ndims = \"all-pairs\"\nt = 1\nfrom = 8\n",
    ];
    for text in specs {
        with_construction(text, 7, |c| {
            let Constructed {
                plan, internals, ..
            } = c;
            for (block, own) in plan.blocks.iter().zip(&internals) {
                assert!(!own.sols.is_empty());
                for sol in &own.sols {
                    let mats: Vec<GenMatrix> = sol
                        .iter()
                        .map(|r| r.to_matrix(plan.field, plan.m).expect("matrix"))
                        .collect();
                    let net = DigitalNet::new(mats).expect("net");
                    for (_, c) in &block.hard {
                        let mut local = c.clone();
                        local.dims = c
                            .dims
                            .iter()
                            .map(|d| block.dims.iter().position(|x| x == d).expect("in block"))
                            .collect();
                        let r = check_condition(&net, &local);
                        assert!(r.ok, "{text}: `{}` fails at {:?}", c.name, r.failed_at);
                    }
                }
            }
            // A second search from another stream also meets them.
            let mut ist = InternalStats::default();
            let again = plan
                .internal(0, 99, &mut ist, None, &|_| {})
                .expect("search");
            assert!(again.is_some());
        });
    }
}

#[test]
fn where_sobol_meets_every_condition_the_net_is_no_worse_than_sobol() {
    // Joe–Kuo dimensions 0 and 1 are a (0,2)-sequence, so Sobol' meets
    // this spec.
    let text = "m = 10\ndims = 4\n[[net]]\ndims = [0, 1]\n";
    let spec = parse_spec(text, "test").expect("parses");
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).expect("solves");
    let sobol =
        DigitalNet::sobol(crate::JoeKuoTable::embedded(), &[0, 1, 2, 3], 10, 10).expect("Sobol'");
    let mine = sol.report.merit.expect("merit");
    let theirs = check_spec(&sobol, &spec, None)
        .expect("check")
        .merit
        .expect("merit");
    assert!(check_spec(&sobol, &spec, None).expect("check").hard_ok());
    assert!(
        mine.cmp_merit(&theirs).is_le(),
        "{mine:?} worse than Sobol' {theirs:?}"
    );
}

#[test]
fn every_purpose_has_its_own_stream() {
    use super::budget::{Purpose, stream};
    let mut purposes = Vec::new();
    for a in 0..4 {
        purposes.push(Purpose::Round(a));
        purposes.push(Purpose::Start { block: a });
        purposes.push(Purpose::Sweep(a));
        for b in 0..4 {
            // Internal solutions come from the spec's seed (a level of
            // their own), so they are checked apart below.
            purposes.push(Purpose::Extra { pass: a, block: b });
            purposes.push(Purpose::PolishColumn {
                block: a,
                column: b,
            });
            for c in 0..3 {
                purposes.push(Purpose::Greedy {
                    pass: a,
                    block: b,
                    variant: c,
                });
                let c = c + 1; // a tail's column is at least 1
                purposes.push(Purpose::PolishTail {
                    tail: a,
                    block: b,
                    column: c,
                });
                for d in 0..3 {
                    // The placement's orientations name their internal
                    // solution; the passes' do not.
                    let c = if a == 0 { c } else { 0 };
                    purposes.push(Purpose::Orientation {
                        pass: a,
                        block: b,
                        internal: c,
                        index: d,
                    });
                }
            }
        }
    }
    purposes.sort_by_key(|p| format!("{p:?}"));
    purposes.dedup();
    for seed in [0, 1, 28, u64::MAX] {
        let mut streams: Vec<u64> = purposes.iter().map(|&p| stream(seed, p)).collect();
        streams.sort_unstable();
        streams.dedup();
        assert_eq!(streams.len(), purposes.len(), "seed {seed}");
    }
    // Internal solutions: distinct among themselves and from every round.
    let mut internal: Vec<u64> = (0..8)
        .flat_map(|a| (0..8).map(move |b| stream(3, Purpose::Internal { block: a, index: b })))
        .chain((0..8).map(|r| stream(3, Purpose::Round(r))))
        .collect();
    internal.sort_unstable();
    internal.dedup();
    assert_eq!(internal.len(), 72);
    // The collision the old tags had: round 2's seed was the first polish
    // sweep's.
    assert_ne!(stream(5, Purpose::Round(2)), stream(5, Purpose::Sweep(0)));
    assert_ne!(stream(5, Purpose::Round(1)), stream(6, Purpose::Round(1)));
}

/// Exploration and polish, each against the verifier: what they say they
/// found (the evaluator's value) is what `verify::merit` measures on the
/// matrices they leave, every hard condition still holds (the independent
/// checker), and the polish never leaves the net worse by its own order.
#[test]
fn exploration_and_polish_leave_what_the_verifier_measures() {
    use super::explore::{Ctx, explore};
    for text in [
        "m = 10\ndims = 5\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [2, 3, 4]\nt = 1\n",
        "base = 3\nm = 6\ndims = 4\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [2, 3]\nweight = 1\n",
    ] {
        with_construction(text, 3, |c| {
            let Constructed {
                spec,
                scorer,
                plan,
                budget,
                report,
                mut internals,
                mut stats,
            } = c;
            let ctx = Ctx {
                plan,
                budget,
                report,
            };
            let found = explore(&ctx, scorer, &mut internals, None, 3, &mut stats);
            let net_of = |s: &Scorer| {
                let mats = (0..spec.n_dims())
                    .map(|d| {
                        s.matrix(d)
                            .expect("every dimension placed")
                            .to_matrix(spec.field(), spec.m())
                            .unwrap()
                    })
                    .collect();
                DigitalNet::new(mats).unwrap()
            };
            let net = net_of(&found.scorer);
            assert!(check_spec(&net, spec, None).unwrap().hard_ok(), "{text}");
            assert_merit_agrees(text, spec, &net);
            let merit = check_spec(&net, spec, None).unwrap().merit.unwrap();
            assert!(
                (found.value.1.primary - merit.primary).abs() < 1e-9,
                "{text}"
            );
            // The polish again on the result: hard conditions hold and the
            // merit, by the verifier, is no worse in the polish's order.
            let mut again = found.scorer.clone();
            let before = again.value();
            super::polish::polish(plan, &mut again, None, 11, 1.0, &mut stats);
            let polished = net_of(&again);
            assert!(
                check_spec(&polished, spec, None).unwrap().hard_ok(),
                "{text}"
            );
            assert_merit_agrees(text, spec, &polished);
            assert!(again.value().polish_cmp(&before).is_le(), "{text}");
            assert!(stats.candidates > 0 && stats.rounds == 1);
        });
    }
}

/// The greedy orientation steers by soft conditions (docs/design.md §9):
/// a lens pair placed against a pixel pair, with the cross pairs
/// (pixel_x, lens_u) and (pixel_y, lens_v) asked soft at k <= 5, comes
/// out of the greedy with those pairs better there (t-values counted
/// point by point) than from the same greedy without the asks. When only
/// whole candidates saw soft conditions the two greedy results were the
/// same matrices.
#[test]
fn the_greedy_orientation_steers_by_soft_conditions() {
    use super::orientation::{Orientation, greedy_orientation};
    let body = "m = 10\nrows = 10\ndims = 4\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [2, 3]\n";
    let asks = "[[net]]\ndims = [0, 2]\nto = 5\nweight = 10\n\
                [[net]]\ndims = [1, 3]\nto = 5\nweight = 10\n";
    let without = parse_spec(body, "without").expect("parses");
    let early = |net: &DigitalNet, dims: &[usize]| -> usize {
        (1..=5)
            .map(|k| crate::verify::brute::t_value(&net.with_cols(k).unwrap(), dims).unwrap())
            .sum()
    };
    let (mut with_sum, mut without_sum) = (0, 0);
    for seed in 1..=4u64 {
        with_construction(&format!("{body}{asks}"), seed, |c| {
            let (field, m) = (c.spec.field(), c.spec.m());
            let block_of = |d: usize| c.plan.blocks.iter().position(|b| b.dims.contains(&d));
            let (pb, lb) = (block_of(0).unwrap(), block_of(2).unwrap());
            let placed = c
                .plan
                .matrices(pb, &c.internals[pb].sols[0], &Orientation::Identity);
            for (mut scorer, sum) in [
                (c.scorer.clone(), &mut with_sum),
                (Scorer::new(&without), &mut without_sum),
            ] {
                scorer.commit(&placed);
                let lens = &c.internals[lb].sols[0];
                let o = greedy_orientation(c.plan, &scorer, lb, lens, false, seed, &c.budget)
                    .expect("the lens block is scored");
                let mut all = placed.clone();
                all.extend(c.plan.matrices(lb, lens, &o));
                all.sort_by_key(|x| x.0);
                let mats = all
                    .iter()
                    .map(|(_, r)| r.to_matrix(field, m).unwrap())
                    .collect();
                let net = DigitalNet::new(mats).unwrap();
                *sum += early(&net, &[0, 2]) + early(&net, &[1, 3]);
            }
        });
    }
    assert!(
        with_sum < without_sum,
        "the cross pairs' t summed over k = 1..5 and seeds 1-4: {with_sum} with the soft asks, \
         {without_sum} without"
    );
}
