//! The rank t-value agrees with the counting oracle, and with known facts.

mod util;

use genmat::verify::{VerifyOptions, brute, t_value, verify};
use genmat::{DigitalNet, Field, GenMatrix, JoeKuoTable};
use proptest::prelude::*;
use util::random_net;

proptest! {
    #![proptest_config(ProptestConfig::with_cases(120))]
    #[test]
    fn rank_t_equals_brute_force_t(
        case in prop::sample::select(vec![(2u64, 10usize), (3, 6), (5, 4)]),
        s in 1usize..5, r_extra in 0usize..3, r_less in 0usize..3, seed in any::<u64>(), sparse in any::<bool>(),
    ) {
        let (base, m) = case;
        let r = (m + r_extra).saturating_sub(r_less).max(1);
        let net = random_net(base, s, m, r, seed, sparse);
        let all: Vec<usize> = (0..s).collect();
        prop_assert_eq!(t_value(&net, &all).unwrap(), brute::t_value(&net, &all).unwrap());
        // A random projection, and prefixes.
        let proj: Vec<usize> = all.iter().copied().filter(|d| (seed >> d) & 1 == 1).collect();
        if !proj.is_empty() {
            prop_assert_eq!(t_value(&net, &proj).unwrap(), brute::t_value(&net, &proj).unwrap());
        }
        let k = 1 + (seed as usize >> 8) % m;
        let pre = net.with_cols(k).unwrap();
        prop_assert_eq!(t_value(&pre, &all).unwrap(), brute::t_value(&pre, &all).unwrap());
    }
}

#[test]
fn verify_report_matches_brute_force_report() {
    for (base, m, s) in [(2u64, 8usize, 5usize), (3, 5, 4), (5, 3, 4)] {
        let net = random_net(base, s, m, m, 99 + base, true);
        let opts = VerifyOptions {
            max_order: 3,
            prefixes: true,
            ..Default::default()
        };
        let rank = verify(&net, &opts, &|_| {}).unwrap();
        let brute = verify(
            &net,
            &VerifyOptions {
                brute_force: true,
                ..opts.clone()
            },
            &|_| {},
        )
        .unwrap();
        assert_eq!(rank, brute, "base {base}");
    }
}

#[test]
fn thread_count_does_not_change_results() {
    let net = DigitalNet::sobol(
        JoeKuoTable::embedded(),
        &(0..12).collect::<Vec<_>>(),
        16,
        32,
    )
    .unwrap();
    let base = VerifyOptions {
        max_order: 3,
        ..Default::default()
    };
    let one = verify(
        &net,
        &VerifyOptions {
            threads: Some(1),
            ..base.clone()
        },
        &|_| {},
    )
    .unwrap();
    let two = verify(
        &net,
        &VerifyOptions {
            threads: Some(2),
            ..base.clone()
        },
        &|_| {},
    )
    .unwrap();
    let four = verify(
        &net,
        &VerifyOptions {
            threads: Some(4),
            ..base
        },
        &|_| {},
    )
    .unwrap();
    assert_eq!(one, two);
    assert_eq!(one, four);
}

#[test]
fn projection_t_is_at_least_each_sub_projection_t() {
    let net = random_net(2, 6, 12, 12, 7, true);
    let rep = verify(
        &net,
        &VerifyOptions {
            max_order: 4,
            ..Default::default()
        },
        &|_| {},
    )
    .unwrap();
    let t_of = |d: &[usize]| rep.projections.iter().find(|p| p.dims == d).unwrap().t;
    for p in rep.projections.iter().filter(|p| p.dims.len() > 1) {
        for skip in 0..p.dims.len() {
            let sub: Vec<usize> = p
                .dims
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != skip)
                .map(|(_, &d)| d)
                .collect();
            assert!(p.t >= t_of(&sub), "{:?} t={} < sub {:?}", p.dims, p.t, sub);
        }
    }
    assert!(rep.t.unwrap() >= rep.max_t_by_order[&4]);
}

#[test]
fn known_nets_have_known_t() {
    for (b, m) in [(3u64, 8usize), (5, 6), (7, 5), (11, 4)] {
        let net = DigitalNet::faure(Field::new(b).unwrap(), b as usize, m).unwrap();
        let rep = verify(
            &net,
            &VerifyOptions {
                prefixes: true,
                ..Default::default()
            },
            &|_| {},
        )
        .unwrap();
        assert_eq!(rep.t, Some(0), "Faure base {b}");
        assert!(rep.prefixes.unwrap().iter().all(|p| p.t == Some(0)));
    }
    for m in 1..=32 {
        let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1], m, 32).unwrap();
        assert_eq!(t_value(&net, &[0, 1]).unwrap(), 0, "Sobol' 0,1 at m = {m}");
    }
    // One-dimensional projections are computed: a singular leading block
    // gives t > 0 in one dimension.
    let mut c = GenMatrix::identity(Field::BINARY, 6, 6).unwrap();
    c.set(2, 2, 0);
    let net = DigitalNet::new(vec![c]).unwrap();
    assert_eq!(t_value(&net, &[0]).unwrap(), 4);
}

#[test]
fn joe_kuo_pairs_at_small_m_agree_with_the_oracle() {
    let dims: Vec<usize> = (0..24).collect();
    for m in [6usize, 10, 14] {
        let net = DigitalNet::sobol(JoeKuoTable::embedded(), &dims, m, 32).unwrap();
        let rep = verify(&net, &VerifyOptions::default(), &|_| {}).unwrap();
        for p in rep
            .projections
            .iter()
            .filter(|p| p.dims.len() == 2)
            .step_by(7)
        {
            assert_eq!(
                p.t,
                brute::t_value(&net, &p.dims).unwrap(),
                "m = {m}, {:?}",
                p.dims
            );
        }
    }
}

#[test]
fn a_digital_shift_does_not_change_any_t() {
    // Shifting digits by a constant vector maps elementary intervals onto
    // elementary intervals: count with the oracle on shifted points.
    use genmat::points::{Order, PointStream};
    let f = Field::new(3).unwrap();
    let net = random_net(3, 3, 5, 5, 3, true);
    let shift = [1u64, 2, 0, 1, 1];
    let n = 3u64.pow(5);
    let mut s = PointStream::new(&net, &[0, 1, 2], n, Order::Natural).unwrap();
    let mut p = [0u64; 3];
    // Shifted points as a net of the same t: rebuild digits and count.
    let mut pts: Vec<[u64; 3]> = Vec::new();
    while let Some(i) = s.next_into(&mut p) {
        let mut q = [0u64; 3];
        for (d, qd) in q.iter_mut().enumerate() {
            let mut y = vec![0; 5];
            net.point_digits(i, d, &mut y);
            *qd = y
                .iter()
                .zip(shift)
                .fold(0, |a, (&yk, sk)| a * 3 + f.add(yk, sk as u32) as u64);
        }
        pts.push(q);
    }
    // t by counting on the shifted digits.
    let t_shifted = (0..=5)
        .find(|&t| {
            let mut fair = true;
            let rho = 5 - t;
            for d0 in 0..=rho {
                for d1 in 0..=rho - d0 {
                    let d2 = rho - d0 - d1;
                    let mut counts = std::collections::HashMap::new();
                    for q in &pts {
                        let key = (
                            q[0] / 3u64.pow(5 - d0 as u32),
                            q[1] / 3u64.pow(5 - d1 as u32),
                            q[2] / 3u64.pow(5 - d2 as u32),
                        );
                        *counts.entry(key).or_insert(0u64) += 1;
                    }
                    let boxes = 3u64.pow(rho as u32);
                    fair &=
                        counts.len() as u64 == boxes && counts.values().all(|&c| c == n / boxes);
                }
            }
            fair
        })
        .unwrap();
    assert_eq!(t_shifted, t_value(&net, &[0, 1, 2]).unwrap());
}
