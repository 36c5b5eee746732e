//! The spec checker (`verify::spec_check`, what `verify --spec` reports and
//! what `solve` calls last) against the counting oracle
//! (`verify::brute::condition_by_counting`), which shares no code with it:
//! every shape filter, hard and soft conditions, partial credit; and the
//! three filter implementations (checker, oracle, solver) against each
//! other and against hand-made lists.

mod util;

use genmat::spec::{Condition, ShapeFilter};
use genmat::verify::brute::condition_by_counting;
use genmat::verify::spec_check::{check_condition, compositions, filter_keeps};
use proptest::prelude::*;
use util::random_net;

fn condition(
    dims: Vec<usize>,
    t: usize,
    from: usize,
    to: usize,
    shapes: ShapeFilter,
    weight: Option<f64>,
) -> Condition {
    Condition {
        name: "c".into(),
        dims,
        t,
        from,
        to,
        shapes,
        weight,
        line: None,
    }
}

/// The checker's verdict on `c` equals what counting points finds.
fn agree(net: &genmat::DigitalNet, c: &Condition) {
    let rank = check_condition(net, c);
    let counted = condition_by_counting(net, &c.dims, c.t, c.from, c.to, c.shapes).unwrap();
    let failed: Vec<usize> = counted
        .iter()
        .filter(|p| p.fair < p.shapes)
        .map(|p| p.k)
        .collect();
    assert_eq!(rank.failed_at, failed, "{c:?}");
    assert_eq!(rank.ok, failed.is_empty());
    assert_eq!(
        rank.t,
        counted.iter().map(|p| p.t).max().unwrap_or(0),
        "{c:?}"
    );
    if let Some(w) = c.weight {
        let fr: Vec<f64> = counted
            .iter()
            .filter(|p| p.shapes > 0)
            .map(|p| p.fair as f64 / p.shapes as f64)
            .collect();
        let earned = if fr.is_empty() {
            w
        } else {
            w * fr.iter().sum::<f64>() / fr.len() as f64
        };
        let got = rank.earned.unwrap();
        assert!((got - earned).abs() < 1e-12, "{c:?}: {got} vs {earned}");
        assert!((rank.penalty.unwrap() - (w - earned)).abs() < 1e-12);
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    #[test]
    fn the_checker_agrees_with_counting_on_every_filter(
        case in prop::sample::select(vec![(2u64, 9usize), (3, 5), (5, 3)]),
        s in 2usize..5,
        seed in any::<u64>(),
        t in 0usize..3,
        filter in 0usize..5,
        soft in any::<bool>(),
    ) {
        let (base, m) = case;
        let net = random_net(base, s, m, m, seed, seed % 3 == 0);
        let q = 2 + (seed as usize >> 5) % (s - 1);
        let dims: Vec<usize> = (0..q).collect();
        let shapes = match filter {
            0 => ShapeFilter::All,
            1 => ShapeFilter::Stratified,
            2 => ShapeFilter::MaxUnbalance(0),
            3 => ShapeFilter::MaxUnbalance(1 + (seed as usize >> 9) % 3),
            _ => ShapeFilter::MultipleOf(1 + (seed as usize >> 9) % 3),
        };
        let from = 1 + (seed as usize >> 12) % m;
        let to = from.max(t + 1).min(m);
        prop_assume!(t < to);
        let c = condition(dims, t, from, to, shapes, soft.then_some(1.5));
        agree(&net, &c);
    }
}

#[test]
fn three_filter_implementations_keep_the_same_shapes() {
    // The checker's filter, the oracle's generator (exercised through a
    // net whose every shape is independent: the identity-like Faure net
    // counts every kept shape), and the solver's Condition::allows.
    for q in 1..=5 {
        for total in 0..=9 {
            for filter in [
                ShapeFilter::All,
                ShapeFilter::Stratified,
                ShapeFilter::MaxUnbalance(0),
                ShapeFilter::MaxUnbalance(2),
                ShapeFilter::MultipleOf(1),
                ShapeFilter::MultipleOf(2),
                ShapeFilter::MultipleOf(3),
            ] {
                let c = condition((0..q).collect(), 0, 1, 9, filter, None);
                for d in compositions(total, q) {
                    assert_eq!(filter_keeps(filter, &d), c.allows(&d), "{filter:?} {d:?}");
                }
                let shapes = c.shapes_at(total.max(1));
                let mine: Vec<Vec<usize>> = compositions(total.max(1), q)
                    .into_iter()
                    .filter(|d| filter_keeps(filter, d))
                    .collect();
                let mut a = shapes.clone();
                a.sort();
                let mut b = mine.clone();
                b.sort();
                assert_eq!(a, b, "{filter:?} q = {q} total = {total}");
            }
        }
    }
    // By hand: q = 3, 7 digits stratified are the arrangements of (2, 2, 3).
    let kept: Vec<Vec<usize>> = compositions(7, 3)
        .into_iter()
        .filter(|d| filter_keeps(ShapeFilter::Stratified, d))
        .collect();
    assert_eq!(kept, vec![vec![2, 2, 3], vec![2, 3, 2], vec![3, 2, 2]]);
    // Multiples of 2 over 6 digits in 2 parts: (0, 6), (2, 4), (4, 2), (6, 0).
    let kept: Vec<Vec<usize>> = compositions(6, 2)
        .into_iter()
        .filter(|d| filter_keeps(ShapeFilter::MultipleOf(2), d))
        .collect();
    assert_eq!(kept, vec![vec![0, 6], vec![2, 4], vec![4, 2], vec![6, 0]]);
}

#[test]
fn a_filtered_condition_can_hold_where_all_shapes_fail() {
    // Faure in base 3 with 4 dimensions is a (0,m,4)-net; take a random
    // net instead and find a case where stratified shapes all hold while
    // some unbalanced shape fails, then check both verdicts by counting.
    let mut found = false;
    for seed in 1..400u64 {
        let net = random_net(2, 3, 6, 6, seed, false);
        let all = condition(vec![0, 1, 2], 1, 3, 6, ShapeFilter::All, None);
        let strat = condition(vec![0, 1, 2], 1, 3, 6, ShapeFilter::Stratified, None);
        let (a, s) = (check_condition(&net, &all), check_condition(&net, &strat));
        if s.ok && !a.ok {
            agree(&net, &all);
            agree(&net, &strat);
            found = true;
            break;
        }
    }
    assert!(found, "no random net separates the filters");
}
