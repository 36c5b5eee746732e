//! Binary matrices as row masks, shared by the examples that search them:
//! bit c of `rows[i]` is the entry (i, c).

use genmat::{Field, GenMatrix};

/// A square binary matrix as row masks.
pub type Rows = Vec<u64>;

/// `a · b` for square matrices as row masks.
pub fn mul(a: &[u64], b: &[u64]) -> Rows {
    a.iter()
        .map(|&r| {
            (0..b.len())
                .filter(|&l| r >> l & 1 == 1)
                .fold(0, |acc, l| acc ^ b[l])
        })
        .collect()
}

/// The m x m generator matrix of `rows`.
pub fn to_matrix(rows: &[u64], m: usize) -> GenMatrix {
    let mut g = GenMatrix::identity(Field::BINARY, m, m).expect("size");
    for (i, &r) in rows.iter().enumerate() {
        for c in 0..m {
            g.set(i, c, (r >> c & 1) as _);
        }
    }
    g
}
