//! Known nets have their known t-values, by the counting oracle
//! (`verify::brute`, which uses no linear algebra).

use genmat::verify::brute::t_value;
use genmat::{DigitalNet, Field, GenMatrix, JoeKuoTable};

#[test]
fn faure_nets_in_bases_3_5_7_are_0_m_s_nets_for_s_up_to_b() {
    for (b, m) in [(3u64, 6usize), (5, 4), (7, 3)] {
        let f = Field::new(b).unwrap();
        let net = DigitalNet::faure(f, b as usize, m).unwrap();
        let all: Vec<usize> = (0..b as usize).collect();
        assert_eq!(t_value(&net, &all).unwrap(), 0, "Faure base {b}, m = {m}");
        // And every prefix (a (0, s)-sequence).
        for k in 1..m {
            let prefix = net.with_cols(k).unwrap();
            assert_eq!(
                t_value(&prefix, &all).unwrap(),
                0,
                "Faure base {b}, first {k} columns"
            );
        }
    }
}

#[test]
fn sobol_dimensions_0_and_1_are_a_0_m_2_net_at_every_m() {
    for m in 1..=12 {
        let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1], m, 32).unwrap();
        assert_eq!(t_value(&net, &[0, 1]).unwrap(), 0, "m = {m}");
    }
}

#[test]
fn hammersley_is_a_0_m_2_net_in_bases_2_and_3() {
    for (b, m) in [(2u64, 10usize), (3, 6)] {
        let net = DigitalNet::hammersley2(Field::new(b).unwrap(), m).unwrap();
        assert_eq!(t_value(&net, &[0, 1]).unwrap(), 0);
    }
}

#[test]
fn the_oracle_finds_bad_nets_bad() {
    // (x, x): only shapes with one nonzero part are fair, so t = m - 1.
    for (b, m) in [(2u64, 8usize), (3, 5)] {
        let f = Field::new(b).unwrap();
        let c = GenMatrix::identity(f, m, m).unwrap();
        let net = DigitalNet::new(vec![c.clone(), c]).unwrap();
        assert_eq!(t_value(&net, &[0, 1]).unwrap(), m - 1, "base {b}");
    }
    // A zero matrix puts every point at 0: t = m even in one dimension.
    let z = GenMatrix::zeros(Field::BINARY, 6, 6).unwrap();
    let net = DigitalNet::new(vec![z]).unwrap();
    assert_eq!(t_value(&net, &[0]).unwrap(), 6);
    // Sobol' dimensions 2 and 3 are not a (0, m, 2)-net for m >= 2 (their
    // first rows agree).
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[2, 3], 8, 32).unwrap();
    assert!(t_value(&net, &[0, 1]).unwrap() > 0);
}

#[test]
fn faure_with_b_plus_one_dimensions_is_not_a_0_m_s_net() {
    // s <= b + 1 is necessary and b + 1 is reached only with a special
    // extra dimension; the b Faure matrices plus a repeated one are not.
    let f = Field::new(3).unwrap();
    let faure = DigitalNet::faure(f, 3, 4).unwrap();
    let mut ms = faure.matrices().to_vec();
    ms.push(faure.matrix(1).clone());
    let net = DigitalNet::new(ms).unwrap();
    assert!(t_value(&net, &[0, 1, 2, 3]).unwrap() > 0);
}

/// Counted point by point (`verify::brute`, which shares no code with
/// the construction): at every even k each box of base 4
/// (a₁ + ... + a₄ = k/2 base-4 digits) holds one of the first 2^k
/// points, and each pair is a (0,2)-sequence in base 2.
#[test]
fn base4_pairs_are_fair_in_every_base_4_box() {
    use genmat::spec::ShapeFilter;
    use genmat::verify::brute::condition_by_counting_at_t;
    let m = 12;
    let net = DigitalNet::base4_pairs(m).unwrap();
    let boxes =
        condition_by_counting_at_t(&net, &[0, 1, 2, 3], 0, 1, m, ShapeFilter::MultipleOf(2))
            .unwrap();
    for p in &boxes {
        let kappa = p.k / 2;
        let want = if p.k % 2 == 0 {
            (kappa + 1) * (kappa + 2) * (kappa + 3) / 6
        } else {
            0
        };
        assert_eq!(
            (p.shapes, p.fair),
            (want, want),
            "base-4 boxes at k = {}",
            p.k
        );
    }
    for pair in [[0, 1], [2, 3]] {
        let counted = condition_by_counting_at_t(&net, &pair, 0, 1, m, ShapeFilter::All).unwrap();
        for p in &counted {
            assert_eq!(
                (p.shapes, p.fair),
                (p.k + 1, p.k + 1),
                "pair {pair:?} at k = {}",
                p.k
            );
        }
    }
    assert!(DigitalNet::base4_pairs(0).is_err() && DigitalNet::base4_pairs(65).is_err());
}
