//! The two enumerations every part of genmat walks: compositions (the
//! shapes of an elementary interval: k digits shared among q dimensions)
//! and sorted subsets (the projections of an order). One implementation
//! each, in lexicographic order, as an in-place step and as a stream;
//! nothing else in the crate writes them again.

/// Step `d` to the next composition of the same total into the same
/// number of parts, in lexicographic order; `false` after the last. The
/// first is `(0, .., 0, total)`.
pub fn next_composition(d: &mut [usize]) -> bool {
    let q = d.len();
    if q < 2 {
        return false;
    }
    // The rightmost part that has something to its right grows by one,
    // taking it from everything after it, which restarts at (0, .., rest).
    let i = if d[q - 1] > 0 {
        q - 2
    } else {
        match (0..q - 1).rev().find(|&j| d[j] > 0) {
            Some(j) if j > 0 => j - 1,
            _ => return false,
        }
    };
    let tail: usize = d[i + 1..].iter().sum();
    d[i] += 1;
    for x in d[i + 1..].iter_mut() {
        *x = 0;
    }
    d[q - 1] = tail - 1;
    true
}

/// Call `f` on every composition of `total` into `parts` non-negative
/// parts, in lexicographic order, until it returns `false`; `false` when
/// it was stopped. None is stored.
pub fn for_each_composition(
    total: usize,
    parts: usize,
    f: &mut dyn FnMut(&[usize]) -> bool,
) -> bool {
    if parts == 0 {
        return total != 0 || f(&[]);
    }
    let mut d = vec![0usize; parts];
    d[parts - 1] = total;
    loop {
        if !f(&d) {
            return false;
        }
        if !next_composition(&mut d) {
            return true;
        }
    }
}

/// Every composition of `total` into `parts` parts, in lexicographic order.
pub fn compositions(total: usize, parts: usize) -> Vec<Vec<usize>> {
    let mut out = Vec::new();
    for_each_composition(total, parts, &mut |d| {
        out.push(d.to_vec());
        true
    });
    out
}

/// Step `c` (sorted, distinct, below `n`) to the next `c.len()`-subset of
/// `0..n` in lexicographic order; `false` after the last.
pub fn next_combination(c: &mut [usize], n: usize) -> bool {
    let k = c.len();
    let Some(i) = (0..k).rev().find(|&i| c[i] < n - k + i) else {
        return false;
    };
    c[i] += 1;
    for j in i + 1..k {
        c[j] = c[j - 1] + 1;
    }
    true
}

/// Every `q`-subset of `dims` (in `dims` order), lexicographic by position;
/// none for q = 0 or q > `dims.len()`.
pub fn subsets(dims: &[usize], q: usize) -> Vec<Vec<usize>> {
    let n = dims.len();
    if q == 0 || q > n {
        return Vec::new();
    }
    let mut idx: Vec<usize> = (0..q).collect();
    let mut out = Vec::new();
    loop {
        out.push(idx.iter().map(|&i| dims[i]).collect());
        if !next_combination(&mut idx, n) {
            return out;
        }
    }
}

/// C(n, k) as a float (it may pass any integer type: C(21201, 4) is
/// 8.4e15), by the product formula.
pub fn binomial_f64(n: usize, k: usize) -> f64 {
    if k > n {
        return 0.0;
    }
    let k = k.min(n - k);
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// C(n, k) by Pascal's rule, apart from the code under test.
    fn binomial(n: usize, k: usize) -> usize {
        let mut row = vec![1usize];
        for _ in 0..n {
            let mut next = vec![1usize; row.len() + 1];
            for i in 1..row.len() {
                next[i] = row[i - 1] + row[i];
            }
            row = next;
        }
        row.get(k).copied().unwrap_or(0)
    }

    #[test]
    fn the_float_binomial_is_pascals() {
        for n in 0..40 {
            for k in 0..=n + 1 {
                let want = binomial(n, k) as f64;
                assert!(
                    (binomial_f64(n, k) - want).abs() <= 1e-9 * want.max(1.0),
                    "C({n}, {k})"
                );
            }
        }
    }

    #[test]
    fn compositions_are_all_there_once_in_order() {
        for (n, q) in [(0, 1), (3, 1), (4, 2), (5, 3), (6, 4), (0, 3), (7, 5)] {
            let c = compositions(n, q);
            assert_eq!(c.len(), binomial(n + q - 1, q - 1), "n = {n}, q = {q}");
            assert!(
                c.iter()
                    .all(|d| d.len() == q && d.iter().sum::<usize>() == n)
            );
            // Strictly increasing, so sorted and without repeats.
            assert!(c.windows(2).all(|w| w[0] < w[1]), "n = {n}, q = {q}");
        }
        assert_eq!(compositions(0, 0), vec![Vec::<usize>::new()]);
        assert!(compositions(2, 0).is_empty());
        // By hand.
        assert_eq!(compositions(2, 2), vec![vec![0, 2], vec![1, 1], vec![2, 0]]);
    }

    #[test]
    fn a_stream_of_compositions_stops_when_told() {
        let mut seen = 0;
        assert!(!for_each_composition(6, 3, &mut |_| {
            seen += 1;
            seen < 5
        }));
        assert_eq!(seen, 5);
    }

    #[test]
    fn subsets_are_all_there_once_in_order() {
        let dims = [3, 5, 8, 13, 21, 34, 55, 89, 144];
        for q in 0..=10 {
            let s = subsets(&dims, q);
            let expected = if q == 0 { 0 } else { binomial(9, q) };
            assert_eq!(s.len(), expected, "q = {q}");
            assert!(s.windows(2).all(|w| w[0] < w[1]));
            assert!(
                s.iter()
                    .all(|x| x.len() == q && x.windows(2).all(|w| w[0] < w[1]))
            );
        }
        assert_eq!(
            subsets(&[1, 2, 3], 2),
            vec![vec![1, 2], vec![1, 3], vec![2, 3]]
        );
        let mut c = vec![0, 1];
        let mut n = 1;
        while next_combination(&mut c, 6) {
            n += 1;
        }
        assert_eq!(n, 15);
    }
}
