//! Point sets to compare, behind one trait. Each is randomized per
//! replicate (except unscrambled Sobol'), so an RMSE over replicates is
//! meaningful.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use crate::error::{Error, Result};
use crate::field::is_prime;
use crate::net::{DigitalNet, JoeKuoTable};
use crate::points::randomize::mix64;
use crate::points::{Order, Randomization, RandomizedStream, fraction_to_f64};

/// A point-set generator.
pub trait Sampler: Sync + Send {
    /// Its name in reports.
    fn name(&self) -> String;
    /// `n` points of `dims` coordinates, point after point, into `out`,
    /// for replicate `rep` (a seed).
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()>;
    /// True when every replicate gives the same points (no
    /// randomization): its RMSE is then one estimate's error, not a mean
    /// over random estimates, and the study's plots say so.
    fn deterministic(&self) -> bool {
        false
    }
}

fn unit(rng: &mut ChaCha8Rng) -> f64 {
    (rng.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Independent uniform points.
pub struct Random;

impl Sampler for Random {
    fn name(&self) -> String {
        "random".into()
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(mix64(rep ^ 0x7a4d));
        out.clear();
        out.extend((0..n * dims).map(|_| unit(&mut rng)));
        Ok(())
    }
}

/// Jittered (stratified) sampling: one uniform point in each cell of a
/// g^d grid, g = floor(n^(1/d)); the n - g^d points left over are uniform.
pub struct Jittered;

impl Sampler for Jittered {
    fn name(&self) -> String {
        "jittered".into()
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(mix64(rep ^ 0x1177));
        let mut g = (n as f64).powf(1.0 / dims as f64).round() as usize;
        while g.pow(dims as u32) > n {
            g -= 1;
        }
        let cells = g.pow(dims as u32);
        out.clear();
        for c in 0..cells {
            let mut rest = c;
            for _ in 0..dims {
                out.push(((rest % g) as f64 + unit(&mut rng)) / g as f64);
                rest /= g;
            }
        }
        out.extend((0..(n - cells) * dims).map(|_| unit(&mut rng)));
        Ok(())
    }
}

/// Latin hypercube: in each dimension one point per 1/n slab.
pub struct LatinHypercube;

impl Sampler for LatinHypercube {
    fn name(&self) -> String {
        "latin-hypercube".into()
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(mix64(rep ^ 0x1a7));
        out.clear();
        out.resize(n * dims, 0.0);
        for d in 0..dims {
            let perm = permutation(n, &mut rng);
            for (i, &p) in perm.iter().enumerate() {
                out[i * dims + d] = (p as f64 + unit(&mut rng)) / n as f64;
            }
        }
        Ok(())
    }
}

/// A uniform random permutation of `0..n` (Fisher–Yates, from the top).
fn permutation(n: usize, rng: &mut ChaCha8Rng) -> Vec<usize> {
    let mut p: Vec<usize> = (0..n).collect();
    for i in (1..n).rev() {
        p.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    p
}

/// `x mod 1` for `x` in [0, 2): a point after a random shift.
fn wrap_unit(x: f64) -> f64 {
    if x >= 1.0 { x - 1.0 } else { x }
}

fn primes(k: usize) -> Vec<u64> {
    (2u64..).filter(|&p| is_prime(p)).take(k).collect()
}

/// Radical inverse of `i` in base `b` with a random permutation per digit
/// position (`perms[k]`).
fn scrambled_radical_inverse(mut i: u64, b: u64, perms: &[Vec<u64>]) -> f64 {
    let mut x = 0.0;
    let mut scale = 1.0 / b as f64;
    for perm in perms {
        x += perm[(i % b) as usize] as f64 * scale;
        i /= b;
        scale /= b as f64;
    }
    x.min(1.0 - f64::EPSILON / 2.0)
}

fn digit_perms(b: u64, rng: &mut ChaCha8Rng) -> Vec<Vec<u64>> {
    let n_digits = (53.0 / (b as f64).log2()).ceil() as usize;
    (0..n_digits)
        .map(|_| {
            permutation(b as usize, rng)
                .into_iter()
                .map(|x| x as u64)
                .collect()
        })
        .collect()
}

/// Halton points (bases 2, 3, 5, ...) with random digit permutations.
pub struct Halton;

impl Sampler for Halton {
    fn name(&self) -> String {
        "halton".into()
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(mix64(rep ^ 0x4a17));
        let bases = primes(dims);
        let perms: Vec<Vec<Vec<u64>>> = bases.iter().map(|&b| digit_perms(b, &mut rng)).collect();
        out.clear();
        for i in 0..n as u64 {
            for (d, &b) in bases.iter().enumerate() {
                out.push(scrambled_radical_inverse(i, b, &perms[d]));
            }
        }
        Ok(())
    }
}

/// Hammersley points (i/n, then Halton in bases 2, 3, ...), with a random
/// Cranley–Patterson rotation.
pub struct Hammersley;

impl Sampler for Hammersley {
    fn name(&self) -> String {
        "hammersley".into()
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(mix64(rep ^ 0x4a33));
        let shift: Vec<f64> = (0..dims).map(|_| unit(&mut rng)).collect();
        let bases = primes(dims.saturating_sub(1));
        let ident: Vec<Vec<Vec<u64>>> = bases.iter().map(|&b| vec![(0..b).collect(); 40]).collect();
        out.clear();
        for i in 0..n as u64 {
            for (d, &s) in shift.iter().enumerate() {
                let x = if d == 0 {
                    i as f64 / n as f64
                } else {
                    scrambled_radical_inverse(i, bases[d - 1], &ident[d - 1])
                };
                let y = x + s;
                out.push(wrap_unit(y));
            }
        }
        Ok(())
    }
}

/// A rank-1 Korobov lattice `(i / n) (1, a, a^2, ...) mod 1` with a
/// Fibonacci-like a ≈ n / φ (odd), and a random shift.
pub struct Lattice;

impl Sampler for Lattice {
    fn name(&self) -> String {
        "lattice".into()
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        let mut rng = ChaCha8Rng::seed_from_u64(mix64(rep ^ 0x1a77));
        let shift: Vec<f64> = (0..dims).map(|_| unit(&mut rng)).collect();
        let nn = n as u64;
        let a = ((n as f64 / 1.618_033_988_749_895).round() as u64) | 1;
        let mut z = vec![1u64 % nn.max(1); dims];
        for d in 1..dims {
            z[d] = (z[d - 1] as u128 * a as u128 % nn as u128) as u64;
        }
        out.clear();
        for i in 0..nn {
            for (d, &s) in shift.iter().enumerate() {
                let x = ((i as u128 * z[d] as u128) % nn as u128) as f64 / n as f64 + s;
                out.push(wrap_unit(x));
            }
        }
        Ok(())
    }
}

/// A digital net's points (first n, natural order), randomized per
/// replicate (or not).
pub struct NetSampler {
    name: String,
    net: DigitalNet,
    kind: Randomization,
}

impl NetSampler {
    /// Joe–Kuo Sobol' (its first 64 dimensions, 32 columns, 32 rows):
    /// `owen` scrambled or not.
    pub fn sobol(owen: bool) -> Self {
        let dims: Vec<usize> = (0..SOBOL_DIMS).collect();
        NetSampler {
            name: if owen { "sobol-owen" } else { "sobol" }.into(),
            net: DigitalNet::sobol(JoeKuoTable::embedded(), &dims, 32, 32).expect("Sobol' table"),
            kind: if owen {
                Randomization::Owen
            } else {
                Randomization::None
            },
        }
    }

    /// Any net, Owen-scrambled, named `name`.
    pub fn owen(name: &str, net: DigitalNet) -> Self {
        Self::randomized(name, net, Randomization::Owen)
    }

    /// Any net with any randomization (none, shift, owen, lms, rotation),
    /// named `name`.
    pub fn randomized(name: &str, net: DigitalNet, kind: Randomization) -> Self {
        NetSampler {
            name: name.to_string(),
            net,
            kind,
        }
    }

    /// Its dimension count.
    pub fn n_dims(&self) -> usize {
        self.net.n_dims()
    }
}

/// The built-in Sobol' samplers' dimensions.
pub const SOBOL_DIMS: usize = 64;

impl Sampler for NetSampler {
    fn name(&self) -> String {
        self.name.clone()
    }
    fn deterministic(&self) -> bool {
        self.kind == Randomization::None
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        if dims > self.net.n_dims() {
            return Err(Error::invalid(format!(
                "{} has {} dimensions, {dims} asked",
                self.name,
                self.net.n_dims()
            )));
        }
        let sel: Vec<usize> = (0..dims).collect();
        let mut st = RandomizedStream::new(
            &self.net,
            &sel,
            n as u64,
            Order::Natural,
            self.kind,
            mix64(rep ^ 0x50b0),
        )?;
        let mut p = vec![0u64; dims];
        out.clear();
        while st.next_into(&mut p).is_some() {
            out.extend(p.iter().map(|&x| fraction_to_f64(x)));
        }
        Ok(())
    }
}

/// pbrt-v4's `PaddedSobolSampler` with Owen scrambling, the usual way a
/// renderer gets a (0,2)-sequence for every pair of dimensions: each
/// pair (2j, 2j + 1) is Sobol' dimensions 0 and 1, Owen-scrambled with
/// its own seeds, at a random permutation of the point indices of its
/// own (a last odd dimension is Sobol' dimension 0 alone). Every pair of
/// the n points is then a scrambled (0,m,2)-net when n = 2^m, and
/// different pairs are independent: the padding that a designed net's
/// cross-pair projections are meant to beat. The pairs are consecutive
/// output dimensions, as pbrt pairs consecutive `Get2D` calls; a
/// `scene_spec` whose 2D samples do not start at even dimensions (a 1D
/// time between pairs) is paired by its names instead
/// ([`PaddedSobolOwen::paired_by_names`]).
pub struct PaddedSobolOwen {
    /// Sobol' dimensions 0 and 1, Owen-scrambled: one pair's net.
    pair: NetSampler,
    /// The samples (one or two dimensions each), where they are not the
    /// consecutive pairs.
    groups: Option<Vec<Vec<usize>>>,
}

impl PaddedSobolOwen {
    /// Sobol' dimensions 0 and 1, 32 columns and rows.
    pub fn new() -> Self {
        let net =
            DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1], 32, 32).expect("Sobol' table");
        PaddedSobolOwen {
            pair: NetSampler::owen("sobol-0-1", net),
            groups: None,
        }
    }

    /// Paired as a renderer's spec names its samples: two dimensions
    /// whose names differ only in their last letter after `_` (`pixel_x`
    /// and `pixel_y`, `light1_u` and `light1_v`) are one 2D sample; every
    /// other dimension is a 1D sample of its own.
    pub fn paired_by_names(names: &[String]) -> Self {
        let stem = |n: &str| -> Option<String> {
            let (head, tail) = n.rsplit_once('_')?;
            (tail.len() == 1).then(|| head.to_string())
        };
        let mut groups: Vec<Vec<usize>> = Vec::new();
        let mut taken = vec![false; names.len()];
        for i in 0..names.len() {
            if taken[i] {
                continue;
            }
            taken[i] = true;
            let partner = stem(&names[i]).and_then(|st| {
                (i + 1..names.len())
                    .find(|&j| !taken[j] && stem(&names[j]).as_deref() == Some(st.as_str()))
            });
            match partner {
                Some(j) => {
                    taken[j] = true;
                    groups.push(vec![i, j]);
                }
                None => groups.push(vec![i]),
            }
        }
        PaddedSobolOwen {
            groups: Some(groups),
            ..Self::new()
        }
    }

    /// Its samples in `dims` dimensions: the named groups (cut to the
    /// dimensions below `dims`), else consecutive pairs.
    pub fn samples(&self, dims: usize) -> Vec<Vec<usize>> {
        match &self.groups {
            Some(g) => {
                let mut out: Vec<Vec<usize>> = g
                    .iter()
                    .map(|grp| {
                        grp.iter()
                            .copied()
                            .filter(|&d| d < dims)
                            .collect::<Vec<_>>()
                    })
                    .filter(|grp| !grp.is_empty())
                    .collect();
                // Dimensions past the names' count, consecutive pairs.
                let named = g.iter().flatten().count();
                out.extend(
                    (named..dims)
                        .step_by(2)
                        .map(|d| (d..(d + 2).min(dims)).collect()),
                );
                out
            }
            None => (0..dims)
                .step_by(2)
                .map(|d| (d..(d + 2).min(dims)).collect())
                .collect(),
        }
    }
}

impl Default for PaddedSobolOwen {
    fn default() -> Self {
        Self::new()
    }
}

impl Sampler for PaddedSobolOwen {
    fn name(&self) -> String {
        "padded-sobol-owen".into()
    }
    fn fill(&self, n: usize, dims: usize, rep: u64, out: &mut Vec<f64>) -> Result<()> {
        out.clear();
        out.resize(n * dims, 0.0);
        let mut pair = Vec::with_capacity(2 * n);
        for (j, group) in self.samples(dims).iter().enumerate() {
            // Each sample its own replicate of the scrambled net.
            let seed = mix64(rep ^ 0x9add_ed50 ^ mix64(j as u64 + 1));
            let width = group.len();
            self.pair.fill(n, width, seed, &mut pair)?;
            // Point i of the estimate is point perm[i] of the pair's net.
            let perm = permutation(n, &mut ChaCha8Rng::seed_from_u64(seed ^ 0x5eed));
            for (i, &from) in perm.iter().enumerate() {
                for (c, &d) in group.iter().enumerate() {
                    out[i * dims + d] = pair[from * width + c];
                }
            }
        }
        Ok(())
    }
}

/// The built-in samplers by name.
pub fn sampler(name: &str) -> Option<Box<dyn Sampler>> {
    Some(match name {
        "random" => Box::new(Random),
        "jittered" => Box::new(Jittered),
        "latin-hypercube" => Box::new(LatinHypercube),
        "halton" => Box::new(Halton),
        "hammersley" => Box::new(Hammersley),
        "lattice" => Box::new(Lattice),
        "sobol" => Box::new(NetSampler::sobol(false)),
        "sobol-owen" => Box::new(NetSampler::sobol(true)),
        "padded-sobol-owen" => Box::new(PaddedSobolOwen::new()),
        _ => return None,
    })
}

/// A built-in sampler of the error study, by the name study files use
/// ([`SAMPLERS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SamplerKind(usize);

impl SamplerKind {
    /// The name study files and reports use.
    pub fn name(self) -> &'static str {
        SAMPLERS[self.0]
    }

    /// Every built-in sampler, in [`SAMPLERS`] order.
    pub fn all() -> impl Iterator<Item = SamplerKind> {
        (0..SAMPLERS.len()).map(SamplerKind)
    }

    /// A fresh sampler of this kind.
    pub fn build(self) -> Box<dyn Sampler> {
        sampler(self.name()).expect("every listed name builds")
    }
}

impl std::str::FromStr for SamplerKind {
    type Err = crate::Error;

    fn from_str(s: &str) -> crate::Result<Self> {
        SAMPLERS
            .iter()
            .position(|&n| n == s)
            .map(SamplerKind)
            .ok_or_else(|| {
                crate::Error::invalid(format!(
                    "unknown sampler `{s}`: expected one of {}",
                    SAMPLERS.join(", ")
                ))
            })
    }
}

/// Every built-in sampler name.
pub const SAMPLERS: [&str; 9] = [
    "random",
    "jittered",
    "latin-hypercube",
    "halton",
    "hammersley",
    "lattice",
    "sobol",
    "sobol-owen",
    "padded-sobol-owen",
];
