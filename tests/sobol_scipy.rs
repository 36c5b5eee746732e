//! Unscrambled Sobol' equals scipy bit for bit (fixtures made by
//! tests/fixtures/make_scipy_sobol.py), in Gray-code order, through every
//! path that produces points: the streaming generator, the 32-bit fast
//! path, the natural-order generator permuted by the Gray code, and the CLI.

mod util;

use genmat::points::{Net32, NoScramble, Order, PointStream, gray_code};
use genmat::{DigitalNet, Field, JoeKuoTable};
use util::*;

fn cols_for(n: usize) -> usize {
    (usize::BITS - (n - 1).leading_zeros()) as usize
}

fn check_fixture(name: &str) {
    let fx = read_int_fixture(name);
    let m = cols_for(fx.n);
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &fx.dims, m, 32).unwrap();
    let all: Vec<usize> = (0..fx.dims.len()).collect();

    let mut stream = PointStream::new(&net, &all, fx.n as u64, Order::Gray).unwrap();
    let mut p = vec![0u64; all.len()];
    for (i, want) in fx.rows.iter().enumerate() {
        stream.next_into(&mut p).unwrap();
        let got: Vec<u64> = p.iter().map(|x| x >> 32).collect();
        assert_eq!(&got, want, "{name}: point {i} (gray order)");
    }
    assert!(stream.next_into(&mut p).is_none());

    // The fast path, on the power-of-two prefix it supports.
    let table = Net32::new(&net, &all).unwrap();
    let mut buf = vec![0u32; fx.n * all.len()];
    table
        .fill_u32::<NoScramble>(Order::Gray, 0, 0, &mut buf)
        .unwrap();
    for (i, want) in fx.rows.iter().enumerate() {
        let got: Vec<u64> = buf[i * all.len()..(i + 1) * all.len()]
            .iter()
            .map(|&x| x as u64)
            .collect();
        assert_eq!(&got, want, "{name}: point {i} (Net32 Gray fill)");
        // Random access to the same point: index gray(i).
        let g = gray_code(Field::BINARY, i as u64);
        let one: Vec<u64> = (0..all.len())
            .map(|d| table.sample_u32::<NoScramble>(g, d, 0) as u64)
            .collect();
        assert_eq!(&one, want, "{name}: point {i} (Net32 random access)");
    }

    // Natural order: position i of the Gray order is index gray(i).
    let mut natural = PointStream::new(&net, &all, 1 << m, Order::Natural).unwrap();
    let mut by_index = Vec::new();
    while natural.next_into(&mut p).is_some() {
        by_index.push(p.iter().map(|x| x >> 32).collect::<Vec<u64>>());
    }
    for (i, want) in fx.rows.iter().enumerate() {
        let g = gray_code(Field::BINARY, i as u64) as usize;
        assert_eq!(&by_index[g], want, "{name}: position {i} = index {g}");
    }
}

#[test]
fn sobol_first_16_dimensions_match_scipy() {
    check_fixture("scipy_sobol_d16_n4096.txt");
}

#[test]
fn sobol_dimensions_past_1000_and_the_last_ones_match_scipy() {
    check_fixture("scipy_sobol_high_dims_n256.txt");
}

#[test]
fn sobol_40_dimensions_with_a_point_count_not_a_power_of_two_match_scipy() {
    check_fixture("scipy_sobol_d40_n1000.txt");
}

#[test]
fn cli_points_u32_gray_matches_scipy_on_the_last_dimensions() {
    let fx = read_int_fixture("scipy_sobol_high_dims_n256.txt");
    let out = genmat(&[
        "points",
        "--sobol",
        "-n",
        "256",
        "--dims",
        "0-3,1000-1011,21190-21200",
        "--order",
        "gray",
        "--format",
        "u32",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let got: Vec<Vec<u64>> = stdout(&out)
        .lines()
        .map(|l| l.split(' ').map(|t| t.parse().unwrap()).collect())
        .collect();
    assert_eq!(got, fx.rows);
}

#[test]
fn the_embedded_joe_kuo_table_is_the_published_file() {
    // SHA-256 of new-joe-kuo-6.21201 as published on Kuo's Sobol' page
    // (identical to scipy 1.17's and LatNet Builder's copies).
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("data/new-joe-kuo-6.21201");
    assert_eq!(
        sha256_hex(&path),
        "93649c810951fc77ee501a97ac9d840b29066cb9bb5a70efcad7e5cee6732861"
    );
    // And the parsed file is the table the library embeds.
    let text = std::fs::read_to_string(&path).unwrap();
    let table = JoeKuoTable::parse(&text, "new-joe-kuo-6.21201").unwrap();
    assert_eq!(&table, JoeKuoTable::embedded());
    assert_eq!(table.n_dims(), 21201);
}
