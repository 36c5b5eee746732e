//! Randomizations: shift, Owen and LMS keep every projection's t-value
//! (counted on the randomized points, which are not a digital net for
//! Owen); rotation does not in general; points stay in [0, 1); the same
//! seed gives the same points.

mod util;

use genmat::points::{Order, Randomization, RandomizedStream, fraction_to_f64};
use genmat::verify::{VerifyOptions, brute, verify};
use genmat::{DigitalNet, Field, JoeKuoTable};
use util::*;

/// floor(x · b^m) of every coordinate of the randomized net's b^m points.
fn leading(net: &DigitalNet, kind: Randomization, seed: u64) -> Vec<u64> {
    let (b, m, s) = (net.base() as u128, net.n_cols(), net.n_dims());
    let n = net.n_points() as u64;
    let dims: Vec<usize> = (0..s).collect();
    let mut st = RandomizedStream::new(net, &dims, n, Order::Natural, kind, seed).unwrap();
    let mut p = vec![0u64; s];
    let scale = b.pow(m as u32);
    let mut out = Vec::with_capacity(n as usize * s);
    while st.next_into(&mut p).is_some() {
        for &x in &p {
            assert!(fraction_to_f64(x) < 1.0);
            out.push(if b == 2 {
                x >> (64 - m)
            } else {
                // x = X / b^r exactly (r = m here); the fraction is its floor
                // times 2^64, so X is the nearest integer.
                ((x as u128 * scale + (1u128 << 63)) >> 64) as u64
            });
        }
    }
    out
}

fn projections_t(net: &DigitalNet, lead: &[u64]) -> Vec<usize> {
    let s = net.n_dims();
    let mut ts = Vec::new();
    for mask in 1u32..(1 << s) {
        let dims: Vec<usize> = (0..s).filter(|d| mask >> d & 1 == 1).collect();
        let sub: Vec<u64> = lead
            .chunks_exact(s)
            .flat_map(|p| dims.iter().map(|&d| p[d]).collect::<Vec<_>>())
            .collect();
        ts.push(brute::t_value_of_points(net.base(), net.n_cols(), dims.len(), sub).unwrap());
    }
    ts
}

fn nets() -> Vec<DigitalNet> {
    vec![
        DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 2, 3], 10, 10).unwrap(),
        DigitalNet::faure(Field::new(3).unwrap(), 3, 6).unwrap(),
        random_net(5, 3, 4, 4, 11, true),
        random_net(2, 4, 9, 9, 5, true),
    ]
}

#[test]
fn shift_owen_and_lms_keep_every_projection_t() {
    for net in nets() {
        let want = projections_t(&net, &leading(&net, Randomization::None, 0));
        // The counting oracle agrees with the rank verifier on the net itself.
        let rep = verify(
            &net,
            &VerifyOptions {
                max_order: net.n_dims(),
                ..Default::default()
            },
            &|_| {},
        )
        .unwrap();
        assert_eq!(want.iter().max(), rep.t.as_ref());
        for kind in [
            Randomization::Shift,
            Randomization::Owen,
            Randomization::Lms,
        ] {
            for seed in [1u64, 2, 77] {
                let got = projections_t(&net, &leading(&net, kind, seed));
                assert_eq!(got, want, "base {}, {kind:?}, seed {seed}", net.base());
            }
        }
    }
}

#[test]
fn rotation_does_not_keep_t_in_general() {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1], 8, 8).unwrap();
    let base_t = projections_t(&net, &leading(&net, Randomization::None, 0));
    let worse = (1..20u64)
        .find(|&seed| projections_t(&net, &leading(&net, Randomization::Rotation, seed)) != base_t);
    assert!(worse.is_some(), "some rotation breaks the (0,8,2)-net");
    let t = projections_t(
        &net,
        &leading(&net, Randomization::Rotation, worse.unwrap()),
    );
    assert!(t[2] > 0);
}

#[test]
fn randomized_points_are_reproducible_and_differ_by_seed() {
    for kind in [
        Randomization::Shift,
        Randomization::Owen,
        Randomization::Lms,
        Randomization::Rotation,
    ] {
        for net in nets() {
            let a = leading(&net, kind, 5);
            assert_eq!(a, leading(&net, kind, 5), "{kind:?}");
            assert_ne!(a, leading(&net, kind, 6), "{kind:?}");
        }
    }
    let run = |seed: &str| {
        stdout(&genmat(&[
            "points",
            "--sobol",
            "-n",
            "64",
            "--dims",
            "0-5",
            "--randomize",
            "owen",
            "--seed",
            seed,
        ]))
    };
    assert_eq!(run("9"), run("9"));
    assert_ne!(run("9"), run("10"));
    for line in run("9").lines() {
        for v in line.split(' ') {
            let x: f64 = v.parse().unwrap();
            assert!((0.0..1.0).contains(&x));
        }
    }
}

#[test]
fn owen_scrambling_is_uniform_in_each_digit() {
    // Over many seeds, the first digit of point 0 is 0 half the time.
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0], 4, 32).unwrap();
    let mut ones = 0;
    for seed in 0..2000u64 {
        let mut st =
            RandomizedStream::new(&net, &[0], 1, Order::Natural, Randomization::Owen, seed)
                .unwrap();
        let mut p = [0u64];
        st.next_into(&mut p);
        ones += (p[0] >> 63) as usize;
    }
    assert!((900..1100).contains(&ones), "{ones} of 2000");
}
