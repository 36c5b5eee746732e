//! Degenerate pairs: projections on two dimensions whose first b^k points
//! lie on a few lines — t_k >= k - 1, every elementary interval but the
//! coarsest empty — at a prefix size large enough to matter, and pairs
//! whose matrices share their leading columns (then t_k = k - 1 for every
//! k up to the shared count). docs/design.md §9 lists how specs cause them.

use serde::Serialize;

use super::merit::{subsets, t_profile};
use crate::net::DigitalNet;

/// A degenerate pair.
#[derive(Clone, Debug, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Degenerate {
    /// The two dimensions.
    pub dims: [usize; 2],
    /// The prefix sizes k (at least [`min_prefix`]) where t_k >= k - 1.
    pub prefixes: Vec<usize>,
    /// How many leading columns the two matrices share.
    pub shared_columns: usize,
}

/// The smallest prefix size a degeneracy is reported at: 6, or m/2 when
/// larger (small prefixes of many dimensions are crowded by pigeonhole:
/// Joe–Kuo Sobol' has pairs with t_k = k - 1 up to k = 6 past its 36th
/// dimension, none at k >= 8 in its first 200).
pub fn min_prefix(m: usize) -> usize {
    6.max(m.div_ceil(2))
}

/// Every pair of `dims` that is degenerate at some prefix size from
/// [`min_prefix`] to m. Pairs of every dimension up to 64 of them; past
/// that, pairs less than 32 apart in `dims` (the cost stays linear).
pub fn pairs(net: &DigitalNet, dims: &[usize]) -> Vec<Degenerate> {
    pairs_until(net, dims, None).found
}

/// What [`pairs_until`] found and how far it got.
#[derive(Clone, Debug, PartialEq)]
pub struct Checked {
    /// The degenerate pairs among those checked, in [`pairs`]' order.
    pub found: Vec<Degenerate>,
    /// Pairs checked.
    pub checked: usize,
    /// Pairs [`pairs`] checks.
    pub total: usize,
}

/// Pairs checked between two looks at the deadline.
const PAIRS_PER_LOOK: usize = 8192;

/// [`pairs`], stopped at `deadline` (looked at after every 8192 pairs,
/// the first 8192 checked whatever the time): the pairs found among the
/// first `checked`.
pub fn pairs_until(
    net: &DigitalNet,
    dims: &[usize],
    deadline: Option<std::time::Instant>,
) -> Checked {
    pairs_of_shard(net, dims, deadline, super::shard::Shard::WHOLE)
}

/// [`pairs_until`] over a shard's consecutive part of the list (the
/// shards' lists, one after another, are the whole run's).
pub fn pairs_of_shard(
    net: &DigitalNet,
    dims: &[usize],
    deadline: Option<std::time::Instant>,
    shard: super::shard::Shard,
) -> Checked {
    let m = net.n_cols();
    let from = min_prefix(m);
    if from > m || dims.len() < 2 {
        return Checked {
            found: Vec::new(),
            checked: 0,
            total: 0,
        };
    }
    let list: Vec<Vec<usize>> = if dims.len() <= 64 {
        subsets(dims, 2)
    } else {
        (0..dims.len())
            .flat_map(|i| (i + 1..dims.len().min(i + 32)).map(move |j| (i, j)))
            .map(|(i, j)| vec![dims[i], dims[j]])
            .collect()
    };
    let list = &list[shard.range(list.len())];
    let mut out = Checked {
        found: Vec::new(),
        checked: 0,
        total: list.len(),
    };
    for (ci, chunk) in list.chunks(PAIRS_PER_LOOK).enumerate() {
        // The first chunk always (a few hundredths of a second).
        if ci > 0 && deadline.is_some_and(|d| std::time::Instant::now() >= d) {
            break;
        }
        let projections = [(2, chunk.to_vec())].into_iter().collect();
        let Ok(profile) = t_profile(net, projections, from, m, None) else {
            break;
        };
        for (i, p) in chunk.iter().enumerate() {
            let bad: Vec<usize> = (from..=m)
                .filter(|&k| profile.at(2, k)[i] + 1 >= k)
                .collect();
            if bad.is_empty() {
                continue;
            }
            let (a, b) = (net.matrix(p[0]), net.matrix(p[1]));
            let shared = (0..m)
                .take_while(|&c| a.column_digits(c) == b.column_digits(c))
                .count();
            out.found.push(Degenerate {
                dims: [p[0], p[1]],
                prefixes: bad,
                shared_columns: shared,
            });
        }
        out.checked += chunk.len();
    }
    out
}

/// `k = 7`, `every k from 6 to 12`, or `k = 6, 8, 9`.
pub fn describe_prefixes(ks: &[usize]) -> String {
    match (ks.first(), ks.last()) {
        (Some(a), Some(b)) if a == b => format!("k = {a}"),
        (Some(a), Some(b)) if b - a + 1 == ks.len() => format!("every k from {a} to {b}"),
        _ => format!(
            "k = {}",
            ks.iter()
                .map(|k| k.to_string())
                .collect::<Vec<_>>()
                .join(", ")
        ),
    }
}

/// One line for a user, for a net in base `base`.
pub fn describe(d: &Degenerate, base: usize, names: Option<&[String]>) -> String {
    let label = |j: usize| match names {
        Some(n) if j < n.len() && n[j] != j.to_string() => format!("{j} ({})", n[j]),
        _ => j.to_string(),
    };
    let mut s = format!(
        "pair ({}, {}) has t >= k - 1 at {}: its first {base}^k points lie on a few lines",
        label(d.dims[0]),
        label(d.dims[1]),
        describe_prefixes(&d.prefixes)
    );
    if d.shared_columns > 0 {
        s += &format!(
            "; the two matrices share their first {} column{}",
            d.shared_columns,
            if d.shared_columns > 1 { "s" } else { "" }
        );
    }
    s
}
