//! Two (0,2)-sequence pairs that together make a base-4 (0,4)-sequence.
//!
//!     cargo run --release --example base4_pairs [M [DIR]]      (M even, 2..=20, default 16)
//!
//! Ahmed, Pharr, Ostromoukhov and Huang ("SZ Sequences: Binary-Based
//! (0,2^q)-Sequences", arXiv:2505.20434, 2025) show that two binary
//! (0,2)-sequences can be joined into a 4-dimensional sequence that is a
//! (0,4)-sequence in base 4: every base-4 elementary box of volume 4^-κ
//! holds one of the first 4^κ points. In genmat's terms (as in
//! `pair_limit`) two such pairs are (I, P, T, P·T) for one unit
//! upper-triangular T. This program finds every T for which the
//! 4-dimensional net is base-4 (0,4) at each even prefix k = 2κ: every
//! composition κ = d_1 + ... + d_4 takes the first 2·d_j rows of each
//! matrix, and these k rows must be independent on the first k columns.
//! It adds column c of T only if the next even prefix can still hold (at
//! odd k the same rows with one column fewer must keep rank k), so the
//! search keeps only a handful of T at every column. With DIR it writes the
//! four matrices there (`i.txt`, `p.txt`, `t.txt`, `pt.txt`, MatBuilder
//! text with 32 rows) for a spec's `[[fixed]]` dimensions, T being the
//! first T kept (T1), and every T kept as `t1.txt`, `pt1.txt`, `t2.txt`,
//! ... (`benches/peers/base4_time.sh` and `time_family.py` read them all).
//!
//! A base-4 (0,4)-net of 4^κ points is, in base 2, a net whose pairs have
//! t <= 1 and triples t <= 2 (a base-2 box of volume 2^-(2κ-t) is a union
//! of base-4 boxes of volume 4^-κ when at most two of its exponents are
//! odd). At even k that ties Sobol' dimensions 0–3 on the four triples
//! (whose t are 1, 2, 2, 3 at k = 16); odd k carry no such bound. The T
//! found include the closed form that `DigitalNet::base4_pairs` builds
//! (checked and printed). The program prints the t-values of the result,
//! computed by genmat's verifier, beside Sobol's: BENCHMARKS.md ("What two
//! (0,2)-pairs can reach") quotes its output.

use std::collections::BTreeMap;
use std::fmt::Write as _;

use genmat::linalg::rank2;
use genmat::verify::merit::{subsets, t_profile};
use genmat::{DigitalNet, GenMatrix, JoeKuoTable};

#[path = "common/rows.rs"]
mod rows;
use rows::{Rows, mul, to_matrix};

/// The base-4 condition at prefix k (see the module text).
fn holds(mats: &[&Rows; 4], k: usize) -> bool {
    let kappa = k.div_ceil(2);
    let mask = (1u64 << k) - 1;
    let mut rows = Vec::with_capacity(k + 1);
    for d0 in 0..=kappa {
        for d1 in 0..=kappa - d0 {
            for d2 in 0..=kappa - d0 - d1 {
                let d = [d0, d1, d2, kappa - d0 - d1 - d2];
                rows.clear();
                for (m, &dj) in mats.iter().zip(&d) {
                    rows.extend(m.iter().take(2 * dj).map(|r| r & mask));
                }
                if rank2(&rows) < k {
                    return false;
                }
            }
        }
    }
    true
}

/// Per prefix k = 1..=m: (sum of t over the pairs, over the triples, the
/// t of all four dimensions), by the verifier.
fn profile(net: &DigitalNet, m: usize) -> Vec<(usize, usize, usize)> {
    let dims: Vec<usize> = (0..4).collect();
    let mut pr = BTreeMap::new();
    for q in 2..=4 {
        pr.insert(q, subsets(&dims, q));
    }
    let p = t_profile(net, pr, 1, m, Some(1)).expect("profile");
    (1..=m)
        .map(|k| (p.sum(2, k), p.sum(3, k), p.max(4, k)))
        .collect()
}

fn show(name: &str, prof: &[(usize, usize, usize)]) {
    let cells: Vec<String> = prof
        .iter()
        .map(|(a, b, c)| format!("{a}/{b}/{c}"))
        .collect();
    println!("{name:>9}: {}", cells.join(" "));
}

fn main() {
    let m: usize = std::env::args()
        .nth(1)
        .map_or(16, |a| a.parse().expect("M: an integer"));
    assert!(
        (2..=20).contains(&m) && m.is_multiple_of(2),
        "M even, from 2 to 20 (the last prefix is a base-4 one)"
    );
    let jk = JoeKuoTable::embedded();
    let sobol = |d: usize| jk.matrix(d, m, m).expect("embedded");
    let as_rows = |g: &GenMatrix| -> Rows { (0..m).map(|i| g.row_mask(i)).collect() };
    let id: Rows = (0..m).map(|i| 1 << i).collect();
    let p = as_rows(&sobol(1));

    let mut level: Vec<Rows> = vec![id.clone()];
    let mut counts = Vec::new();
    for c in 1..m {
        let mut next = Vec::new();
        for t in &level {
            for code in 0u64..1 << c {
                let mut t2 = t.clone();
                for (i, row) in t2.iter_mut().enumerate().take(c) {
                    *row |= (code >> i & 1) << c;
                }
                let pt = mul(&p, &t2);
                if holds(&[&id, &p, &t2, &pt], c + 1) {
                    next.push(t2);
                }
            }
        }
        counts.push(next.len());
        level = next;
        if level.is_empty() {
            break;
        }
    }
    println!("T kept after each column 2..={m}: {counts:?}");
    let Some(t) = level.first() else {
        println!("no T makes (I, P, T, PT) a base-4 (0,4)-sequence to k = {m}");
        return;
    };
    // The library's closed form (the binary image of the base-4 Faure
    // matrix of ω) should be one of the T found.
    let known = as_rows(DigitalNet::base4_pairs(m).expect("m <= 64").matrix(2));
    println!(
        "DigitalNet::base4_pairs's T is one of them: {}",
        match level.iter().position(|t| *t == known) {
            Some(j) => format!("true (T{})", j + 1),
            None => "false".into(),
        }
    );

    let net = DigitalNet::new(vec![
        to_matrix(&id, m),
        to_matrix(&p, m),
        to_matrix(t, m),
        to_matrix(&mul(&p, t), m),
    ])
    .expect("net");
    let sob = DigitalNet::new((0..4).map(sobol).collect()).expect("net");
    let (ours, theirs) = (profile(&net, m), profile(&sob, m));
    println!("per prefix k = 1..={m}: pairs sum / triples sum / 4D t");
    show("(I,P,T,PT)", &ours);
    show("Sobol' 0-3", &theirs);
    let pairs_zero = {
        let mut pr = BTreeMap::new();
        pr.insert(2, vec![vec![0, 1], vec![2, 3]]);
        let tp = t_profile(&net, pr, 1, m, Some(1)).expect("profile");
        (1..=m).all(|k| tp.max(2, k) == 0)
    };
    println!("dims (0,1) and (2,3) are (0,2)-sequences at every prefix (verifier): {pairs_zero}");
    let worse = |pick: fn(&(usize, usize, usize)) -> usize, even: bool| {
        ours.iter()
            .zip(&theirs)
            .enumerate()
            .filter(|(k, _)| (k + 1) % 2 == usize::from(!even))
            .filter(|(_, (a, b))| pick(a) > pick(b))
            .count()
    };
    if let Some(dir) = std::env::args().nth(2) {
        let dir = std::path::Path::new(&dir);
        let mut files = vec![
            ("i".to_string(), id.clone()),
            ("p".into(), p.clone()),
            ("t".into(), t.clone()),
            ("pt".into(), mul(&p, t)),
        ];
        for (j, tj) in level.iter().enumerate() {
            files.push((format!("t{}", j + 1), tj.clone()));
            files.push((format!("pt{}", j + 1), mul(&p, tj)));
        }
        for (name, rows) in &files {
            let mut text = String::from("# p=2\n");
            for i in 0..32 {
                let r = rows.get(i).copied().unwrap_or(0);
                let digits: Vec<String> = (0..m).map(|c| (r >> c & 1).to_string()).collect();
                writeln!(text, "{}", digits.join(" ")).expect("a String");
            }
            let path = dir.join(format!("{name}.txt"));
            std::fs::write(&path, text).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        }
        println!(
            "wrote i.txt, p.txt, t.txt, pt.txt (T1) and t1.txt, pt1.txt .. t{n}.txt, pt{n}.txt (every T) in {}",
            dir.display(),
            n = level.len()
        );
    }
    println!(
        "prefixes where the triples sum is above Sobol's: {} of the even k, {} of the odd k",
        worse(|x| x.1, true),
        worse(|x| x.1, false)
    );
}
