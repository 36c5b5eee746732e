//! Field and linear-algebra laws, against a naive Gaussian elimination
//! written here with plain `%` arithmetic (no genmat code), in bases 2, 3,
//! 5 and 7.

use genmat::Field;
use genmat::linalg::{
    AffineSystem2, Echelon, Echelon2, left_null_vector, left_null_vector2, rank, rank2,
    solve_affine,
};
use proptest::prelude::*;
use rand::SeedableRng;

/// Textbook rank mod p.
fn naive_rank(p: u64, rows: &[Vec<u64>]) -> usize {
    let mut a: Vec<Vec<u64>> = rows.to_vec();
    let n_cols = a.first().map_or(0, |r| r.len());
    let mut rank = 0;
    for c in 0..n_cols {
        let Some(piv) = (rank..a.len()).find(|&i| !a[i][c].is_multiple_of(p)) else {
            continue;
        };
        a.swap(rank, piv);
        // inverse by brute force: p is small
        let inv = (1..p).find(|x| x * a[rank][c] % p == 1).unwrap();
        for v in a[rank].iter_mut() {
            *v = *v * inv % p;
        }
        for i in 0..a.len() {
            if i != rank && a[i][c] != 0 {
                let f = a[i][c];
                let pivot_row = a[rank].clone();
                for (x, &y) in a[i].iter_mut().zip(&pivot_row) {
                    *x = (*x + p * p - f * y % p) % p;
                }
            }
        }
        rank += 1;
    }
    rank
}

fn matrix(p: u64, max_rows: usize, max_cols: usize) -> impl Strategy<Value = Vec<Vec<u64>>> {
    (1..=max_rows, 1..=max_cols).prop_flat_map(move |(r, c)| {
        // Bias towards dependent rows: small digits and repeated rows.
        prop::collection::vec(prop::collection::vec(0..p, c), r)
    })
}

fn to_mask(row: &[u64]) -> u64 {
    row.iter().enumerate().fold(0, |m, (i, &b)| m | (b << i))
}

fn bases() -> impl Strategy<Value = u64> {
    prop::sample::select(vec![2u64, 3, 5, 7])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn field_laws(p in prop::sample::select(vec![2u64, 3, 5, 7, 251, 65521]), a in any::<u64>(), b in any::<u64>(), c in any::<u64>()) {
        let f = Field::new(p).unwrap();
        let (a, b, c) = (f.reduce(a), f.reduce(b), f.reduce(c));
        prop_assert_eq!(f.add(a, b), ((a as u64 + b as u64) % p) as u32);
        prop_assert_eq!(f.mul(a, b), ((a as u64 * b as u64) % p) as u32);
        prop_assert_eq!(f.mul(a, f.add(b, c)), f.add(f.mul(a, b), f.mul(a, c)));
        prop_assert_eq!(f.sub(f.add(a, b), b), a);
        if a != 0 {
            prop_assert_eq!(f.mul(a, f.inv(a).unwrap()), 1);
        }
    }

    #[test]
    fn echelon_rank_matches_naive(p in bases(), rows in (bases()).prop_flat_map(|_| matrix(7, 10, 9))) {
        let rows: Vec<Vec<u64>> = rows.iter().map(|r| r.iter().map(|&x| x % p).collect()).collect();
        let f = Field::new(p).unwrap();
        let digits: Vec<Vec<u32>> = rows.iter().map(|r| r.iter().map(|&x| x as u32).collect()).collect();
        let want = naive_rank(p, &rows);
        prop_assert_eq!(rank(f, &digits), want);
        if p == 2 {
            let masks: Vec<u64> = rows.iter().map(|r| to_mask(r)).collect();
            prop_assert_eq!(rank2(&masks), want);
        }
    }

    #[test]
    fn push_pop_is_undo(p in bases(), rows in matrix(7, 12, 8), pops in 0usize..12) {
        let f = Field::new(p).unwrap();
        let digits: Vec<Vec<u32>> = rows.iter().map(|r| r.iter().map(|&x| (x % p) as u32).collect()).collect();
        let mut e = Echelon::new(f, digits[0].len());
        let mut e2 = Echelon2::new();
        let mut pushed = Vec::new();
        for r in &digits {
            if e.push(r) {
                pushed.push(r.clone());
            }
            if p == 2 {
                e2.push(to_mask(&r.iter().map(|&x| x as u64).collect::<Vec<_>>()));
            }
        }
        prop_assert_eq!(e.rank(), pushed.len());
        prop_assert_eq!(e.rank(), naive_rank(p, &digits.iter().map(|r| r.iter().map(|&x| x as u64).collect()).collect::<Vec<_>>()));
        let k = pops.min(pushed.len());
        for _ in 0..k {
            e.pop();
            if p == 2 { e2.pop(); }
        }
        pushed.truncate(pushed.len() - k);
        // After popping, membership is that of the remaining rows' span.
        for r in &digits {
            let mut with = pushed.clone();
            with.push(r.clone());
            let in_span = rank(f, &with) == pushed.len();
            prop_assert_eq!(e.contains(r), in_span);
            if p == 2 {
                let m = to_mask(&r.iter().map(|&x| x as u64).collect::<Vec<_>>());
                prop_assert_eq!(e2.reduce(m) == 0, in_span);
            }
        }
    }

    #[test]
    fn left_null_vectors_annihilate(p in bases(), rows in matrix(7, 9, 6)) {
        let f = Field::new(p).unwrap();
        let digits: Vec<Vec<u32>> = rows.iter().map(|r| r.iter().map(|&x| (x % p) as u32).collect()).collect();
        let dependent = rank(f, &digits) < digits.len();
        match left_null_vector(f, &digits) {
            None => prop_assert!(!dependent),
            Some(y) => {
                prop_assert!(dependent);
                prop_assert!(y.iter().any(|&v| v != 0));
                for c in 0..digits[0].len() {
                    let s = digits.iter().zip(&y).fold(0u32, |acc, (r, &yi)| f.add(acc, f.mul(yi, r[c])));
                    prop_assert_eq!(s, 0);
                }
            }
        }
        if p == 2 {
            let masks: Vec<u64> = digits.iter().map(|r| to_mask(&r.iter().map(|&x| x as u64).collect::<Vec<_>>())).collect();
            match left_null_vector2(&masks) {
                None => prop_assert!(!dependent),
                Some(y) => {
                    prop_assert!(dependent && y != 0);
                    let s = masks.iter().enumerate().filter(|(i, _)| y >> i & 1 == 1).fold(0, |a, (_, r)| a ^ r);
                    prop_assert_eq!(s, 0);
                }
            }
        }
    }

    #[test]
    fn affine_solutions_solve_and_exist_iff_consistent(
        p in bases(), rows in matrix(7, 8, 10), rhs in prop::collection::vec(0u64..7, 8), seed in any::<u64>(),
    ) {
        let f = Field::new(p).unwrap();
        let n = rows[0].len();
        let a: Vec<Vec<u32>> = rows.iter().map(|r| r.iter().map(|&x| (x % p) as u32).collect()).collect();
        let c: Vec<u32> = rhs.iter().take(a.len()).map(|&x| (x % p) as u32).collect();
        let aug: Vec<Vec<u64>> = a.iter().zip(&c).map(|(r, &ci)| r.iter().map(|&x| x as u64).chain([ci as u64]).collect()).collect();
        let plain: Vec<Vec<u64>> = a.iter().map(|r| r.iter().map(|&x| x as u64).collect()).collect();
        let consistent = naive_rank(p, &aug) == naive_rank(p, &plain);
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        let check = |x: &[u32]| a.iter().zip(&c).all(|(r, &ci)| f.dot(r, x) == ci);
        match solve_affine(f, n, &a, &c) {
            None => prop_assert!(!consistent),
            Some(sol) => {
                prop_assert!(consistent);
                prop_assert!(check(&sol.particular));
                prop_assert!(check(&sol.sample(f, &mut rng)));
                prop_assert_eq!(sol.null_basis.len(), n - naive_rank(p, &plain));
            }
        }
        if p == 2 {
            let mut sys = AffineSystem2::new(n);
            for (r, &ci) in a.iter().zip(&c) {
                sys.add_equation(r.iter().enumerate().filter(|(_, x)| **x == 1).map(|(i, _)| i), ci == 1);
            }
            match sys.solve() {
                None => prop_assert!(!consistent),
                Some(sol) => {
                    prop_assert!(consistent);
                    prop_assert_eq!(sol.free_vars().len(), n - naive_rank(p, &plain));
                    for x in [sol.particular(), sol.sample(&mut rng)] {
                        let xs: Vec<u32> = (0..n).map(|i| x[i] as u32).collect();
                        prop_assert!(check(&xs));
                    }
                }
            }
        }
    }
}

#[test]
fn affine2_handles_more_than_64_variables() {
    // x_i + x_{i+1} = 1 for i < 99: alternating solutions only.
    let mut sys = AffineSystem2::new(100);
    for i in 0..99 {
        sys.add_equation([i, i + 1], true);
    }
    let sol = sys.solve().unwrap();
    assert_eq!(sol.free_vars().len(), 1);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    for _ in 0..4 {
        let x = sol.sample(&mut rng);
        for i in 0..99 {
            assert_ne!(x[i], x[i + 1]);
        }
    }
    sys.add_equation([0, 2], true); // contradicts x_0 = x_2
    assert!(sys.solve().is_none());
}
