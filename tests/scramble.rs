//! Scramblers and the paths that use them: each scrambler keeps its laws
//! (32- and 64-digit forms agree, affine ones are affine, nested ones
//! permute each digit by a function of the digits above it), Owen's hash
//! has the stated quality and the distribution of the exact nested uniform
//! scramble, and every path — random access, the 4-wide sampler, the fills
//! in both orders, threaded or not — equals the streaming reference bit for
//! bit.

mod util;

use genmat::points::{
    Lms, Net32, NoScramble, Order, Owen, Randomization, RandomizedStream, Scrambler, WithScrambler,
    u32_to_f32,
};
use genmat::verify::brute;
use genmat::{DigitalNet, Field, JoeKuoTable};
use util::random_net;

/// A fixed stream of 64-bit values.
fn values(seed: u64, n: usize) -> Vec<u64> {
    let mut x = seed | 1;
    (0..n)
        .map(|_| {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x
        })
        .collect()
}

const KINDS: [Randomization; 6] = [
    Randomization::None,
    Randomization::Shift,
    Randomization::Owen,
    Randomization::OwenExact,
    Randomization::Lms,
    Randomization::Rotation,
];

/// The laws of the trait, for one scrambler.
struct Laws;
impl WithScrambler for Laws {
    type Output = ();
    fn run<S: Scrambler>(self) {
        for seed in [0u64, 1, 99] {
            for dim in [0usize, 1, 7, 1000] {
                let key = S::key(seed, dim);
                for &x in &values(seed ^ dim as u64 ^ 5, 300) {
                    let hi = (x >> 32) as u32;
                    let input = if S::REVERSED_INPUT {
                        hi.reverse_bits()
                    } else {
                        hi
                    };
                    assert_eq!(
                        S::apply32(&key, input),
                        (S::apply64(&key, (hi as u64) << 32) >> 32) as u32,
                        "{}: 32 and 64 digits disagree",
                        S::NAME
                    );
                    // Every kind but rotation is nested: the top k output
                    // digits depend on the top k input digits only.
                    if S::NAME != "rotation" {
                        for k in [1u32, 5, 17, 40, 63] {
                            let keep = !(u64::MAX >> k);
                            let other = (x & keep) | (!x & !keep);
                            assert_eq!(
                                S::apply64(&key, x) & keep,
                                S::apply64(&key, other) & keep,
                                "{}: digits above {k} changed by digits below",
                                S::NAME
                            );
                            // ... and digit k is a permutation of its value.
                            let bit = 1u64 << (63 - k);
                            assert_ne!(
                                S::apply64(&key, x) & bit,
                                S::apply64(&key, x ^ bit) & bit,
                                "{}: digit {k} not a bijection",
                                S::NAME
                            );
                        }
                    }
                    if S::AFFINE {
                        let y = x.rotate_left(17) ^ 0x1234;
                        assert_eq!(
                            S::apply64(&key, x ^ y),
                            S::apply64(&key, x) ^ S::apply64(&key, y) ^ S::apply64(&key, 0),
                            "{}: not affine",
                            S::NAME
                        );
                    }
                }
                // Whole points at once, as coordinate by coordinate.
                let keys: Vec<S::Key> = (0..5).map(|d| S::key(seed, d)).collect();
                let mut xs: Vec<u32> = values(seed ^ 3, 35).iter().map(|&v| v as u32).collect();
                let want: Vec<u32> = xs
                    .iter()
                    .enumerate()
                    .map(|(i, &x)| S::apply32(&keys[i % 5], x))
                    .collect();
                S::apply32_points(&S::block(&keys), &mut xs);
                assert_eq!(xs, want, "{}: apply32_points", S::NAME);
                // The same (seed, dim) gives the same key; others differ.
                let a = S::apply64(&S::key(seed, dim), 12345 << 40);
                assert_eq!(a, S::apply64(&S::key(seed, dim), 12345 << 40));
                if S::NAME != "none" {
                    assert_ne!(a, S::apply64(&S::key(seed + 1, dim), 12345 << 40));
                    assert_ne!(a, S::apply64(&S::key(seed, dim + 1), 12345 << 40));
                }
            }
        }
        // Base b: nested (digits above k fixed by digits above k) and a
        // permutation of each digit; affine kinds affine.
        let f = Field::new(5).unwrap();
        let key = S::key(3, 2);
        let digits = |v: u64| -> Vec<u32> { (0..8).map(|k| ((v >> (3 * k)) % 5) as u32).collect() };
        for &v in &values(77, 200) {
            let y = digits(v);
            let mut a = y.clone();
            S::apply_digits(&key, f, &mut a);
            if S::NAME == "rotation" || S::NAME == "none" {
                assert_eq!(a, y);
                continue;
            }
            for k in 0..8 {
                let mut z = y.clone();
                z[k] = (z[k] + 1) % 5;
                for d in z.iter_mut().skip(k + 1) {
                    *d = (*d + 2) % 5;
                }
                let mut b = z.clone();
                S::apply_digits(&key, f, &mut b);
                assert_eq!(a[..k], b[..k], "{}: base 5 not nested at {k}", S::NAME);
                assert_ne!(a[k], b[k], "{}: base 5 digit {k} not a bijection", S::NAME);
            }
            if S::AFFINE {
                let mut zero = vec![0; 8];
                S::apply_digits(&key, f, &mut zero);
                let w = digits(v.rotate_left(9));
                let sum: Vec<u32> = y.iter().zip(&w).map(|(&p, &q)| f.add(p, q)).collect();
                let (mut ay, mut aw, mut asum) = (y.clone(), w.clone(), sum.clone());
                S::apply_digits(&key, f, &mut ay);
                S::apply_digits(&key, f, &mut aw);
                S::apply_digits(&key, f, &mut asum);
                for k in 0..8 {
                    assert_eq!(asum[k], f.sub(f.add(ay[k], aw[k]), zero[k]), "{}", S::NAME);
                }
            }
        }
    }
}

#[test]
fn every_scrambler_keeps_the_laws_of_the_trait() {
    for kind in KINDS {
        kind.with(Laws);
    }
}

/// Top 32 digits of the streaming reference's points.
fn stream32(
    net: &DigitalNet,
    dims: &[usize],
    n: u64,
    order: Order,
    kind: Randomization,
    seed: u64,
) -> Vec<u32> {
    let mut st = RandomizedStream::new(net, dims, n, order, kind, seed).unwrap();
    let mut p = vec![0u64; dims.len()];
    let mut out = Vec::new();
    while st.next_into(&mut p).is_some() {
        out.extend(p.iter().map(|&x| (x >> 32) as u32));
    }
    out
}

/// Every fast path against the stream, for one scrambler.
struct Paths<'a> {
    net: &'a DigitalNet,
    dims: &'a [usize],
    kind: Randomization,
}

impl WithScrambler for Paths<'_> {
    type Output = ();
    fn run<S: Scrambler>(self) {
        let (net, dims) = (self.net, self.dims);
        let s = dims.len();
        let n = 1u64 << net.n_cols();
        let seed = 42;
        for table in [
            Net32::new(net, dims).unwrap(),
            Net32::for_scrambler::<S>(net, dims).unwrap(),
            Net32::for_scrambler::<Owen>(net, dims).unwrap(),
        ] {
            for order in [Order::Natural, Order::Gray] {
                let want = stream32(net, dims, n, order, self.kind, seed);
                let mut got = vec![0u32; want.len()];
                table.fill::<S, u32>(order, 0, seed, &mut got).unwrap();
                assert_eq!(got, want, "{}: fill, {order:?}", S::NAME);
                let mut portable = vec![0u32; want.len()];
                table
                    .fill_portable::<S, u32>(order, 0, seed, &mut portable)
                    .unwrap();
                assert_eq!(portable, want, "{}: portable kernel, {order:?}", S::NAME);
                let mut par = vec![0u32; want.len()];
                table.par_fill::<S, u32>(order, 0, seed, &mut par).unwrap();
                assert_eq!(par, want, "{}: par_fill, {order:?}", S::NAME);
                // A range that starts inside the net.
                let first = 37u64;
                let mut part = vec![0u32; (n as usize - 37) * s];
                table.fill::<S, u32>(order, first, seed, &mut part).unwrap();
                assert_eq!(
                    part[..],
                    want[37 * s..],
                    "{}: fill from 37, {order:?}",
                    S::NAME
                );
                let mut f = vec![0f32; want.len()];
                table.fill::<S, f32>(order, 0, seed, &mut f).unwrap();
                let mut fp = vec![0f32; want.len()];
                table
                    .fill_portable::<S, f32>(order, 0, seed, &mut fp)
                    .unwrap();
                assert_eq!(f, fp);
                let mut d = vec![0f64; want.len()];
                table.fill::<S, f64>(order, 0, seed, &mut d).unwrap();
                for ((&w, &x), &y) in want.iter().zip(&f).zip(&d) {
                    assert_eq!(x.to_bits(), u32_to_f32(w).to_bits(), "{}: f32", S::NAME);
                    assert_eq!(y, w as f64 / 4294967296.0, "{}: f64", S::NAME);
                    assert!(x < 1.0 && y < 1.0);
                }
            }
            // Random access and the 4-wide sampler, by index.
            let want = stream32(net, dims, n, Order::Natural, self.kind, seed);
            for i in 0..n {
                for j in 0..s {
                    let w = want[i as usize * s + j];
                    assert_eq!(table.sample_u32::<S>(i, j, seed), w, "{}: sample", S::NAME);
                    assert_eq!(
                        table.sample_f32::<S>(i, j, seed).to_bits(),
                        u32_to_f32(w).to_bits()
                    );
                    let key = table.key::<S>(seed, j);
                    assert_eq!(table.sample_u32_keyed::<S>(i, j, &key), w);
                }
                for g in 0..s.div_ceil(4) {
                    let four = table.sample_4d_u32::<S>(i, g, seed);
                    let f4 = table.sample_4d_f32::<S>(i, g, seed);
                    let keys = table.keys_4d::<S>(seed, g);
                    assert_eq!(table.sample_4d_u32_keyed::<S>(i, g, &keys), four);
                    let fk = table.sample_4d_f32_keyed::<S>(i, g, &keys);
                    assert_eq!(fk.map(f32::to_bits), f4.map(f32::to_bits));
                    for l in 0..4.min(s - 4 * g) {
                        assert_eq!(four[l], want[i as usize * s + 4 * g + l], "{}: 4d", S::NAME);
                        assert_eq!(f4[l].to_bits(), u32_to_f32(four[l]).to_bits());
                    }
                }
            }
        }
    }
}

#[test]
fn every_path_equals_the_streaming_reference_bit_for_bit() {
    // Sobol' (32 rows), a selection out of order (keys follow the net's
    // dimension numbers), 6 dimensions (a partial group of four).
    let sobol =
        DigitalNet::sobol(JoeKuoTable::embedded(), &(0..12).collect::<Vec<_>>(), 9, 32).unwrap();
    let dims = [0usize, 1, 5, 2, 11, 7];
    // A random net with 48 rows: the fast paths keep the top 32 digits.
    let deep = random_net(2, 5, 8, 48, 3, false);
    let deep_dims = [0usize, 1, 2, 3, 4];
    // A net with fewer rows than 32 and m = 17 > 16 (three index bytes).
    let short = random_net(2, 3, 17, 20, 9, false);
    for kind in KINDS {
        kind.with(Paths {
            net: &sobol,
            dims: &dims,
            kind,
        });
        if kind != Randomization::Rotation {
            // Rotation's 32-digit form rotates the 32-digit value: equal to
            // the stream's top digits only for nets of at most 32 rows.
            kind.with(Paths {
                net: &deep,
                dims: &deep_dims,
                kind,
            });
        }
        let mut st =
            RandomizedStream::new(&short, &[0, 1, 2], 1 << 17, Order::Gray, kind, 5).unwrap();
        struct Short<'a>(&'a DigitalNet, &'a mut RandomizedStream);
        impl WithScrambler for Short<'_> {
            type Output = ();
            fn run<S: Scrambler>(self) {
                let t = Net32::for_scrambler::<S>(self.0, &[0, 1, 2]).unwrap();
                let mut buf = vec![0u32; 3 << 17];
                t.par_fill::<S, u32>(Order::Gray, 0, 5, &mut buf).unwrap();
                let mut p = [0u64; 3];
                for (pos, chunk) in buf.chunks_exact(3).enumerate() {
                    self.1.next_into(&mut p).unwrap();
                    let want: Vec<u32> = p.iter().map(|&x| (x >> 32) as u32).collect();
                    assert_eq!(chunk, &want[..], "{}: position {pos}", S::NAME);
                    let g = pos as u64 ^ (pos as u64 >> 1);
                    assert_eq!(t.sample_u32::<S>(g, 2, 5), want[2]);
                }
            }
        }
        kind.with(Short(&short, &mut st));
    }
}

#[test]
fn a_selection_of_dimensions_is_scrambled_as_in_the_whole_net() {
    let net =
        DigitalNet::sobol(JoeKuoTable::embedded(), &(0..8).collect::<Vec<_>>(), 10, 32).unwrap();
    let all = Net32::new(&net, &(0..8).collect::<Vec<_>>()).unwrap();
    let some = Net32::new(&net, &[6, 3]).unwrap();
    for i in [0u64, 1, 500, 1023] {
        assert_eq!(
            some.sample_u32::<Owen>(i, 0, 9),
            all.sample_u32::<Owen>(i, 6, 9)
        );
        assert_eq!(
            some.sample_u32::<Lms>(i, 1, 9),
            all.sample_u32::<Lms>(i, 3, 9)
        );
    }
}

#[test]
fn fills_refuse_bad_buffers_and_ranges_with_errors() {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 2], 4, 32).unwrap();
    let t = Net32::new(&net, &[0, 1, 2]).unwrap();
    let mut odd = vec![0u32; 7];
    let e = t
        .fill::<Owen, u32>(Order::Gray, 0, 0, &mut odd)
        .unwrap_err();
    assert!(e.to_string().contains("3-dimensional"), "{e}");
    let mut too_many = vec![0u32; 3 * 17];
    let e = t
        .fill::<Owen, u32>(Order::Natural, 0, 0, &mut too_many)
        .unwrap_err();
    assert!(e.to_string().contains("2^4 points"), "{e}");
    let mut late = vec![0u32; 3 * 2];
    assert!(
        t.fill::<NoScramble, u32>(Order::Natural, 15, 0, &mut late)
            .is_err()
    );
    assert!(
        t.fill::<NoScramble, u32>(Order::Natural, 14, 0, &mut late)
            .is_ok()
    );
    let base3 = DigitalNet::faure(Field::new(3).unwrap(), 2, 4).unwrap();
    let e = Net32::new(&base3, &[0, 1]).unwrap_err();
    assert!(e.to_string().contains("base 3"), "{e}");
}

#[test]
#[should_panic(expected = "not below 2^4")]
fn random_access_past_the_net_panics_as_documented() {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0], 4, 32).unwrap();
    Net32::new(&net, &[0]).unwrap().sample_u32::<Owen>(16, 0, 0);
}

#[test]
#[should_panic(expected = "dimension 1 of 1")]
fn random_access_to_a_missing_dimension_panics_as_documented() {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0], 4, 32).unwrap();
    Net32::new(&net, &[0]).unwrap().sample_u32::<Owen>(3, 1, 0);
}

#[test]
fn scrambled_fills_keep_every_projection_t_counted_on_the_points() {
    let net = random_net(2, 4, 9, 32, 5, true);
    let dims = [0usize, 1, 2, 3];
    let lead = |v: &[u32]| -> Vec<u64> { v.iter().map(|&x| (x >> (32 - 9)) as u64).collect() };
    let t_of = |pts: &[u64], sel: &[usize]| -> usize {
        let sub: Vec<u64> = pts
            .chunks_exact(4)
            .flat_map(|p| sel.iter().map(|&d| p[d]).collect::<Vec<_>>())
            .collect();
        brute::t_value_of_points(2, 9, sel.len(), sub).unwrap()
    };
    let t = Net32::new(&net, &dims).unwrap();
    let mut plain = vec![0u32; 4 << 9];
    t.fill::<NoScramble, u32>(Order::Natural, 0, 0, &mut plain)
        .unwrap();
    let plain = lead(&plain);
    struct Check<'a>(
        &'a Net32,
        &'a [u64],
        &'a dyn Fn(&[u64], &[usize]) -> usize,
        &'a dyn Fn(&[u32]) -> Vec<u64>,
    );
    impl WithScrambler for Check<'_> {
        type Output = ();
        fn run<S: Scrambler>(self) {
            for seed in [1u64, 2, 3] {
                let mut buf = vec![0u32; 4 << 9];
                self.0
                    .fill::<S, u32>(Order::Gray, 0, seed, &mut buf)
                    .unwrap();
                let pts = (self.3)(&buf);
                for mask in 1u32..16 {
                    let sel: Vec<usize> = (0..4).filter(|d| mask >> d & 1 == 1).collect();
                    assert_eq!(
                        (self.2)(&pts, &sel),
                        (self.2)(self.1, &sel),
                        "{} {sel:?}",
                        S::NAME
                    );
                }
            }
        }
    }
    for kind in [
        Randomization::Shift,
        Randomization::Owen,
        Randomization::OwenExact,
        Randomization::Lms,
    ] {
        kind.with(Check(&t, &plain, &t_of, &lead));
    }
}

/// The flip Owen's hash applies to digit k after the prefix `prefix` (k
/// digits, most significant first), for a key.
fn flip(key: u64, prefix: u64, k: u32) -> u32 {
    let x = if k == 0 {
        0
    } else {
        (prefix << (32 - k)) as u32
    };
    let out = Owen::apply32(&key, x.reverse_bits());
    (out >> (31 - k)) & 1
}

#[test]
fn owen_hash_flips_are_fair_and_independent_per_prefix_and_dimension() {
    const SEEDS: u64 = 4096;
    let keys: Vec<u64> = (0..SEEDS).map(|s| Owen::key(s, 0)).collect();
    let other_dim: Vec<u64> = (0..SEEDS).map(|s| Owen::key(s, 1)).collect();
    let mut worst: f64 = 0.0;
    for k in 0..12u32 {
        let prefixes = 1u64 << k;
        let sample: Vec<u64> = if prefixes <= 256 {
            (0..prefixes).collect()
        } else {
            values(k as u64, 256).iter().map(|v| v % prefixes).collect()
        };
        for &p in &sample {
            let ones: u64 = keys.iter().map(|&key| flip(key, p, k) as u64).sum();
            let freq = ones as f64 / SEEDS as f64;
            worst = worst.max((freq - 0.5).abs());
            assert!(
                (freq - 0.5).abs() < 0.04,
                "digit {k}, prefix {p}: flip frequency {freq}"
            );
            // Another prefix of the same length, and another dimension.
            let q = (p + 1 + (values(p ^ 99, 1)[0] % prefixes.max(2))) % prefixes;
            if q != p {
                let agree = keys
                    .iter()
                    .filter(|&&key| flip(key, p, k) == flip(key, q, k))
                    .count();
                let a = agree as f64 / SEEDS as f64;
                assert!(
                    (a - 0.5).abs() < 0.04,
                    "digit {k}, prefixes {p}, {q}: agree {a}"
                );
            }
            let agree = keys
                .iter()
                .zip(&other_dim)
                .filter(|&(&a, &b)| flip(a, p, k) == flip(b, p, k))
                .count();
            let a = agree as f64 / SEEDS as f64;
            assert!(
                (a - 0.5).abs() < 0.04,
                "digit {k}, prefix {p}: dims agree {a}"
            );
        }
    }
    assert!(worst > 0.0);
}

/// Mean and variance over seeds of the estimate of f with the first 64
/// points of 2-D Sobol' scrambled by S.
struct Spread(fn(f64, f64) -> f64);
impl WithScrambler for Spread {
    type Output = (f64, f64);
    fn run<S: Scrambler>(self) -> (f64, f64) {
        let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1], 6, 32).unwrap();
        let t = Net32::new(&net, &[0, 1]).unwrap();
        let mut buf = vec![0f64; 128];
        let est: Vec<f64> = (0..6000u64)
            .map(|seed| {
                t.fill::<S, f64>(Order::Natural, 0, seed, &mut buf).unwrap();
                buf.chunks_exact(2)
                    .map(|p| (self.0)(p[0], p[1]))
                    .sum::<f64>()
                    / 64.0
            })
            .collect();
        let mean = est.iter().sum::<f64>() / est.len() as f64;
        let var = est.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (est.len() - 1) as f64;
        (mean, var)
    }
}

#[test]
fn owen_hash_has_the_distribution_of_the_exact_nested_uniform_scramble() {
    // A smooth and a discontinuous integrand over [0,1]^2 with integrals
    // 1/4 and 0.3^2 ... (0.7 * 0.6 below).
    let smooth: fn(f64, f64) -> f64 = |x, y| x * y + (6.0 * x).sin() * y;
    let step: fn(f64, f64) -> f64 = |x, y| if x < 0.7 && y < 0.6 { 1.0 } else { 0.0 };
    let exact = [0.25 + (1.0 - 6f64.cos()) / 12.0, 0.42];
    for (f, want) in [smooth, step].into_iter().zip(exact) {
        let (m_hash, v_hash) = Randomization::Owen.with(Spread(f));
        let (m_exact, v_exact) = Randomization::OwenExact.with(Spread(f));
        // Both unbiased ...
        for (m, v) in [(m_hash, v_hash), (m_exact, v_exact)] {
            assert!(
                (m - want).abs() < 5.0 * (v / 6000.0).sqrt(),
                "mean {m} vs {want}"
            );
        }
        // ... with the same variance (F ratio of 6000 samples: ±0.2 is ~5σ).
        let ratio = v_hash / v_exact;
        assert!(
            (0.8..1.25).contains(&ratio),
            "variance ratio {ratio}: {v_hash} vs {v_exact}"
        );
        // And far below the unscrambled-shift variance of random points.
        assert!(v_hash < 1e-3);
    }
}

/// `genmat points`' fast path (fills in blocks on a helper thread, the
/// write overlapped) gives the bytes of the 64-digit stream, across block
/// boundaries, for every randomization; a writer that fails stops it.
#[test]
fn the_block_writer_equals_the_stream_and_stops_on_a_failed_write() {
    use genmat::points::{PointFormat, PointsRequest, fraction_to_f32, write_points};
    let dims: Vec<usize> = (0..12).collect();
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &dims, 18, 32).unwrap();
    // 2^20 / 12 points a block: three blocks.
    let n = (1u64 << 17) + 40_000;
    for kind in KINDS {
        for order in [Order::Gray, Order::Natural] {
            for format in [PointFormat::F32Le, PointFormat::U32] {
                let req = PointsRequest {
                    net: &net,
                    dims: &dims,
                    key_dims: None,
                    n,
                    order,
                    randomization: kind,
                    seed: 11,
                    format,
                };
                assert!(req.fast());
                let mut got = Vec::new();
                write_points(&req, &mut got).unwrap();
                let mut st = RandomizedStream::new(&net, &dims, n, order, kind, 11).unwrap();
                let mut p = vec![0u64; dims.len()];
                let mut want = Vec::new();
                while st.next_into(&mut p).is_some() {
                    for (d, &x) in p.iter().enumerate() {
                        match format {
                            // The fast path keeps 32 digits (the f32 of
                            // a value below 2^-8 can hold more).
                            PointFormat::F32Le => want
                                .extend_from_slice(&fraction_to_f32(x >> 32 << 32).to_le_bytes()),
                            _ => {
                                if d > 0 {
                                    want.push(b' ');
                                }
                                want.extend_from_slice((x >> 32).to_string().as_bytes());
                            }
                        }
                    }
                    if format == PointFormat::U32 {
                        want.push(b'\n');
                    }
                }
                assert!(got == want, "{kind:?} {order:?} {format:?}");
            }
        }
    }
    struct Fails(usize);
    impl std::io::Write for Fails {
        fn write(&mut self, b: &[u8]) -> std::io::Result<usize> {
            if self.0 < b.len() {
                return Err(std::io::Error::other("disk full"));
            }
            self.0 -= b.len();
            Ok(b.len())
        }
        fn flush(&mut self) -> std::io::Result<()> {
            Ok(())
        }
    }
    let req = PointsRequest {
        net: &net,
        dims: &dims,
        key_dims: None,
        n: 1 << 18,
        order: Order::Gray,
        randomization: Randomization::Owen,
        seed: 1,
        format: PointFormat::F32Le,
    };
    let err = write_points(&req, &mut Fails(5 << 20)).unwrap_err();
    assert!(err.to_string().contains("disk full"), "{err}");
}

/// Fills of many megabytes go out with non-temporal stores (past
/// `STREAM_BYTES`, 8 MiB): the same values as the stream, for every
/// scrambler, into an aligned buffer (four dimensions: the unscrambled,
/// shifted and LMS points go straight from the walk) and into one that
/// starts 4 bytes in (through a block in cache).
#[test]
fn fills_of_many_megabytes_equal_the_stream() {
    let m = 20;
    let dims = [0usize, 1, 2, 3];
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &dims, m, 32).unwrap();
    let n = 1u64 << m;
    struct Big<'a> {
        net: &'a DigitalNet,
        want: Vec<u32>,
    }
    impl WithScrambler for Big<'_> {
        type Output = ();
        fn run<S: Scrambler>(self) {
            let t = Net32::for_scrambler::<S>(self.net, &[0, 1, 2, 3]).unwrap();
            let len = self.want.len();
            assert!(len * 4 >= 8 << 20, "big enough to stream");
            let mut buf = vec![0u32; len + 1];
            for off in [0usize, 1] {
                let out = &mut buf[off..off + len];
                t.fill::<S, u32>(Order::Gray, 0, 9, out).unwrap();
                assert!(out == &self.want[..], "{}: u32, offset {off}", S::NAME);
            }
            let mut f = vec![0f32; len + 1];
            for off in [0usize, 1] {
                t.fill::<S, f32>(Order::Gray, 0, 9, &mut f[off..off + len])
                    .unwrap();
                for (x, &w) in f[off..off + len].iter().zip(&self.want) {
                    assert_eq!(
                        x.to_bits(),
                        u32_to_f32(w).to_bits(),
                        "{}: f32, offset {off}",
                        S::NAME
                    );
                }
            }
            let mut d = vec![0f64; len];
            t.fill::<S, f64>(Order::Gray, 0, 9, &mut d).unwrap();
            for (&y, &w) in d.iter().zip(&self.want) {
                assert_eq!(y, w as f64 / 4294967296.0, "{}: f64", S::NAME);
            }
        }
    }
    for kind in KINDS {
        let want = stream32(&net, &dims, n, Order::Gray, kind, 9);
        kind.with(Big { net: &net, want });
    }
}

/// What `write_points` writes in `format`, as values of `T`.
fn written<T: genmat::points::PointValue + std::str::FromStr + PartialEq>(
    req: &genmat::points::PointsRequest,
    from_le: fn(&[u8]) -> T,
) -> Vec<T>
where
    T::Err: std::fmt::Debug,
{
    use genmat::points::{PointFormat, PointsRequest, write_points};
    let req = PointsRequest {
        format: T::FORMAT,
        ..*req
    };
    let mut bytes = Vec::new();
    write_points(&req, &mut bytes).unwrap();
    let written: Vec<T> = match T::FORMAT {
        PointFormat::F64Le => bytes.chunks_exact(8).map(from_le).collect(),
        PointFormat::F32Le => bytes.chunks_exact(4).map(from_le).collect(),
        _ => std::str::from_utf8(&bytes)
            .unwrap()
            .split_ascii_whitespace()
            .map(|w| w.parse().unwrap())
            .collect(),
    };
    if req.fast() {
        // 32 digits, checked against the stream by
        // the_block_writer_equals_the_stream_and_stops_on_a_failed_write.
        return written;
    }
    // Every other path keeps 64 digits: the stream, by definition, and
    // what `genmat points` writes must be it.
    let mut stream = RandomizedStream::new_keyed(
        req.net,
        req.dims,
        req.key_dims.unwrap_or(req.dims),
        req.n,
        req.order,
        req.randomization,
        req.seed,
    )
    .unwrap();
    let mut p = vec![0u64; req.dims.len()];
    let mut want = Vec::new();
    while stream.next_into(&mut p).is_some() {
        want.extend(p.iter().map(|&x| T::from_fraction(x)));
    }
    assert!(
        written == want,
        "write_points {:?} {:?} {:?}",
        req.randomization,
        req.order,
        T::FORMAT
    );
    want
}

/// `fill_points` (the Python package's `Net.points`) holds the values
/// `write_points` writes (`genmat points`), and off the 32-digit fast path
/// both hold the 64-digit stream's, bit for bit, for every
/// randomization, order and value type, on the fast path and off it, in
/// bases 2, 3 and 5, started anywhere: its points from `first` are the
/// written stream's from `first`, across the parts it fills in parallel.
#[test]
fn a_fill_from_any_start_holds_the_written_points() {
    use genmat::points::{PointFormat, PointValue, PointsRequest, fill_points};
    fn check<T: PointValue + std::str::FromStr + PartialEq + std::fmt::Debug>(
        req: &PointsRequest,
        from_le: fn(&[u8]) -> T,
        firsts: &[u64],
    ) where
        T::Err: std::fmt::Debug,
    {
        let all = written::<T>(req, from_le);
        let s = req.dims.len();
        for &first in firsts {
            let mut got = vec![T::default(); all.len() - first as usize * s];
            fill_points(req, first, &mut got).unwrap();
            let want = &all[first as usize * s..];
            let bad = got.iter().zip(want).position(|(a, b)| a != b);
            assert!(
                bad.is_none(),
                "{:?} {:?} {:?} from {first}: first difference at value {bad:?}, fast {}",
                req.randomization,
                req.order,
                T::FORMAT,
                PointsRequest {
                    format: T::FORMAT,
                    ..*req
                }
                .fast()
            );
        }
    }
    let sobol =
        |rows| DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 3, 6, 9], 12, rows).unwrap();
    let nets = [
        sobol(32),
        sobol(64),
        DigitalNet::faure(Field::new(3).unwrap(), 3, 7).unwrap(),
        util::random_net(5, 3, 5, 6, 3, true),
    ];
    for net in &nets {
        // Keyed as dimensions 2, 4 and 7 of a larger net.
        let dims = [0usize, 2, 1];
        let keys = [2usize, 4, 7];
        let n = (net.n_points() as u64).min(3000);
        for kind in KINDS {
            for order in [Order::Natural, Order::Gray] {
                let req = PointsRequest {
                    net,
                    dims: &dims,
                    key_dims: Some(&keys),
                    n,
                    order,
                    randomization: kind,
                    seed: 5,
                    format: PointFormat::Text,
                };
                let firsts = [0, 1, 26, n / 2 + 3];
                check::<f64>(&req, |b| f64::from_le_bytes(b.try_into().unwrap()), &firsts);
                check::<f32>(&req, |b| f32::from_le_bytes(b.try_into().unwrap()), &firsts);
                check::<u32>(&req, |_| unreachable!(), &firsts);
                check::<u64>(&req, |_| unreachable!(), &firsts);
            }
        }
    }
    // Off the fast path (64 rows), over three parts of 2^14 points.
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1], 16, 64).unwrap();
    for order in [Order::Natural, Order::Gray] {
        let req = PointsRequest {
            net: &net,
            dims: &[1, 0],
            key_dims: None,
            n: 40_000,
            order,
            randomization: Randomization::Owen,
            seed: 9,
            format: PointFormat::Text,
        };
        check::<f64>(
            &req,
            |b| f64::from_le_bytes(b.try_into().unwrap()),
            &[0, 1234],
        );
    }
    // Bad buffers and ranges are errors, not panics.
    let req = PointsRequest {
        net: &nets[0],
        dims: &[0, 1],
        key_dims: None,
        n: 1,
        order: Order::Natural,
        randomization: Randomization::None,
        seed: 0,
        format: PointFormat::Text,
    };
    assert!(fill_points(&req, 0, &mut [0f64; 3]).is_err());
    assert!(fill_points(&req, 4095, &mut [0f64; 4]).is_err());
    assert!(fill_points(&req, 4094, &mut [0f64; 4]).is_ok());
}
