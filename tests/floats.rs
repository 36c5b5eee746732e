//! Float conversion is exact truncation and stays below 1, with 32 and 64
//! rows; the u32/u64 outputs are exactly floor(x · 2^32) and floor(x · 2^64).

use genmat::points::{
    Order, PointStream, fraction_to_f32, fraction_to_f64, point_fraction, u32_to_f32,
};
use genmat::{DigitalNet, Field, GenMatrix, JoeKuoTable};
use proptest::prelude::*;

/// True when the float `v` (a real number) is above the integer `x`, exactly.
fn above(v: f64, x: u64) -> bool {
    if v >= 2f64.powi(64) {
        return true;
    }
    let whole = v.trunc() as u128;
    whole > x as u128 || (whole == x as u128 && v.fract() > 0.0)
}

/// f (as an exact multiple of 2^-64) <= x/2^64 < next float above f.
fn check_f64(x: u64) {
    let f = fraction_to_f64(x);
    assert!(f < 1.0);
    let scaled = f * 2f64.powi(64); // exact: f = kept · 2^-64
    assert!(!above(scaled, x), "{x}: {f} above");
    let up = f64::from_bits(f.to_bits() + 1) * 2f64.powi(64);
    assert!(above(up, x), "{x}: {f} not the largest below");
}

fn check_f32(x: u64) {
    let f = fraction_to_f32(x);
    assert!(f < 1.0);
    let scaled = f as f64 * 2f64.powi(64);
    assert!(!above(scaled, x), "{x}: {f} above");
    let up = f32::from_bits(f.to_bits() + 1) as f64 * 2f64.powi(64);
    assert!(above(up, x), "{x}: {f} not the largest below");
}

proptest! {
    #[test]
    fn f64_and_f32_truncate_exactly(x in any::<u64>(), shift in 0u32..64) {
        check_f64(x >> shift);
        check_f32(x >> shift);
    }

    #[test]
    fn u32_fast_conversion_agrees(x in any::<u32>()) {
        prop_assert_eq!(u32_to_f32(x), fraction_to_f32((x as u64) << 32));
    }
}

#[test]
fn edge_values() {
    for x in [
        0,
        1,
        2,
        (1 << 53) - 1,
        1 << 53,
        (1 << 53) + 1,
        u64::MAX,
        u64::MAX - 1,
        1 << 63,
        (1 << 63) - 1,
    ] {
        check_f64(x);
        check_f32(x);
    }
    // The u64 nearest below 1 must not round to 1.0.
    assert!(fraction_to_f64(u64::MAX) < 1.0);
    assert!(fraction_to_f32(u64::MAX) < 1.0);
}

#[test]
fn sobol_points_with_32_and_64_rows_convert_exactly() {
    for rows in [32usize, 64] {
        let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 7, 100], 40, rows).unwrap();
        let dims = [0, 1, 2, 3];
        let mut s = PointStream::new(&net, &dims, 1 << 12, Order::Natural).unwrap();
        let mut p = [0u64; 4];
        while let Some(i) = s.next_into(&mut p) {
            for (d, &x) in p.iter().enumerate() {
                // Digits by the definition, summed exactly.
                let mut y = vec![0; rows];
                net.point_digits(i, d, &mut y);
                let exact = y.iter().fold(0u128, |a, &b| (a << 1) | b as u128) << (64 - rows);
                assert_eq!(x as u128, exact, "rows {rows}, point {i}, dim {d}");
                check_f64(x);
                check_f32(x);
            }
        }
    }
    // With 64 rows, high indices have digits below bit 32: the exact
    // fraction differs from the 32-bit one there.
    let c = GenMatrix::identity(Field::BINARY, 64, 64).unwrap();
    let net = DigitalNet::new(vec![c]).unwrap();
    let x = point_fraction(&net, 1 << 40, 0);
    assert_eq!(x, 1 << (63 - 40));
    assert_eq!(fraction_to_f64(x), 2f64.powi(-41));
}

#[test]
fn base_3_fractions_are_floors_of_the_rational() {
    let f = Field::new(3).unwrap();
    let net = DigitalNet::faure(f, 3, 7).unwrap();
    let mut s = PointStream::new(&net, &[0, 1, 2], 3u64.pow(7), Order::Natural).unwrap();
    let mut p = [0u64; 3];
    while let Some(i) = s.next_into(&mut p) {
        for (d, &x) in p.iter().enumerate() {
            let mut y = vec![0; 7];
            net.point_digits(i, d, &mut y);
            let num = y.iter().fold(0u128, |a, &b| a * 3 + b as u128);
            // floor(num / 3^7 · 2^64)
            assert_eq!(x as u128, (num << 64) / 3u128.pow(7));
            check_f64(x);
        }
    }
}
