//! Test integrands on [0,1]^d with closed-form integrals, evaluated stably
//! (products of one-dimensional factors through `erf` and `atan`).

use crate::points::randomize::mix64;

/// A function on the unit cube with a known integral.
pub trait Integrand: Sync + Send {
    /// Its name in reports.
    fn name(&self) -> &'static str;
    /// The dimension d.
    fn dims(&self) -> usize;
    /// f(x), `x.len() == dims()`.
    fn eval(&self, x: &[f64]) -> f64;
    /// The exact integral over [0,1]^d.
    fn exact(&self) -> f64;
}

/// Uniform numbers in [0,1) from a seed (parameters of the integrands).
fn uniforms(seed: u64, n: usize) -> Vec<f64> {
    (0..n as u64)
        .map(|i| (mix64(seed ^ mix64(i)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
        .collect()
}

/// Π exp(-(x_i - μ_i)^2 / (2σ^2)).
pub struct Gaussian {
    name: &'static str,
    mu: Vec<f64>,
    sigma: f64,
}

impl Gaussian {
    /// Centres drawn in [0.3, 0.7]^d from `seed`.
    pub fn new(name: &'static str, dims: usize, sigma: f64, seed: u64) -> Self {
        let mu = uniforms(seed, dims)
            .into_iter()
            .map(|u| 0.3 + 0.4 * u)
            .collect();
        Gaussian { name, mu, sigma }
    }
}

impl Integrand for Gaussian {
    fn name(&self) -> &'static str {
        self.name
    }
    fn dims(&self) -> usize {
        self.mu.len()
    }
    fn eval(&self, x: &[f64]) -> f64 {
        let s2 = 2.0 * self.sigma * self.sigma;
        let q: f64 = x
            .iter()
            .zip(&self.mu)
            .map(|(&xi, &m)| (xi - m) * (xi - m) / s2)
            .sum();
        (-q).exp()
    }
    fn exact(&self) -> f64 {
        let s = self.sigma;
        let r2 = std::f64::consts::SQRT_2;
        self.mu
            .iter()
            .map(|&m| {
                s * (std::f64::consts::PI / 2.0).sqrt()
                    * (libm::erf((1.0 - m) / (s * r2)) + libm::erf(m / (s * r2)))
            })
            .product()
    }
}

/// The indicator of a half-space `w · x <= c` with a random orientation
/// (every |w_i| at least 0.2 of the largest, so the volume formula is well
/// conditioned) through a random point near the centre.
pub struct Heaviside {
    w: Vec<f64>,
    c: f64,
}

impl Heaviside {
    /// A plane from `seed`.
    pub fn new(dims: usize, seed: u64) -> Self {
        let u = uniforms(seed, 2 * dims + 1);
        let w: Vec<f64> = (0..dims)
            .map(|i| {
                let mag = 0.2 + 0.8 * u[i];
                if u[dims + i] < 0.5 { -mag } else { mag }
            })
            .collect();
        let centre = 0.4 + 0.2 * u[2 * dims];
        let c = w.iter().map(|wi| wi * centre).sum();
        Heaviside { w, c }
    }
}

impl Integrand for Heaviside {
    fn name(&self) -> &'static str {
        "heaviside"
    }
    fn dims(&self) -> usize {
        self.w.len()
    }
    fn eval(&self, x: &[f64]) -> f64 {
        let s: f64 = x.iter().zip(&self.w).map(|(a, b)| a * b).sum();
        if s <= self.c { 1.0 } else { 0.0 }
    }
    fn exact(&self) -> f64 {
        // Flip coordinates with w_i < 0 (x -> 1 - x), then
        // vol{w'·x <= c'} = Σ_S (-1)^|S| (c' - Σ_S w'_i)_+^d / (d! Π w'_i).
        let d = self.w.len();
        let wp: Vec<f64> = self.w.iter().map(|w| w.abs()).collect();
        let cp = self.c - self.w.iter().filter(|&&w| w < 0.0).sum::<f64>();
        let mut sum = Neumaier::default();
        for mask in 0u32..(1 << d) {
            let shift: f64 = (0..d).filter(|i| mask >> i & 1 == 1).map(|i| wp[i]).sum();
            let v = cp - shift;
            if v > 0.0 {
                let term = v.powi(d as i32);
                sum.add(if mask.count_ones() % 2 == 1 {
                    -term
                } else {
                    term
                });
            }
        }
        let fact: f64 = (1..=d).map(|i| i as f64).product();
        let prod: f64 = wp.iter().product();
        (sum.value() / (fact * prod)).clamp(0.0, 1.0)
    }
}

/// Genz's oscillatory function cos(2π u_1 + Σ a_i x_i).
pub struct GenzOscillatory {
    u1: f64,
    a: Vec<f64>,
}

impl GenzOscillatory {
    /// Parameters from `seed`; Σ a_i = 4.5 (Genz's difficulty 9/2).
    pub fn new(dims: usize, seed: u64) -> Self {
        let u = uniforms(seed, dims + 1);
        let raw: Vec<f64> = u[..dims].iter().map(|x| 0.1 + x).collect();
        let total: f64 = raw.iter().sum();
        GenzOscillatory {
            u1: u[dims],
            a: raw.iter().map(|x| x * 4.5 / total).collect(),
        }
    }
}

impl Integrand for GenzOscillatory {
    fn name(&self) -> &'static str {
        "genz-oscillatory"
    }
    fn dims(&self) -> usize {
        self.a.len()
    }
    fn eval(&self, x: &[f64]) -> f64 {
        let s: f64 = x.iter().zip(&self.a).map(|(a, b)| a * b).sum();
        (2.0 * std::f64::consts::PI * self.u1 + s).cos()
    }
    fn exact(&self) -> f64 {
        // Re( e^{i 2π u1} Π (e^{i a} - 1) / (i a) ), each factor
        // = (sin a + i (1 - cos a)) / a, with 1 - cos a = 2 sin^2(a/2).
        let (mut re, mut im) = (
            (2.0 * std::f64::consts::PI * self.u1).cos(),
            (2.0 * std::f64::consts::PI * self.u1).sin(),
        );
        for &a in &self.a {
            let (fr, fi) = (a.sin() / a, 2.0 * (a / 2.0).sin().powi(2) / a);
            (re, im) = (re * fr - im * fi, re * fi + im * fr);
        }
        re
    }
}

/// Genz's product peak Π 1 / (a_i^-2 + (x_i - u_i)^2).
pub struct GenzProductPeak {
    a: Vec<f64>,
    u: Vec<f64>,
}

impl GenzProductPeak {
    /// Parameters from `seed` (a_i in [5, 10]).
    pub fn new(dims: usize, seed: u64) -> Self {
        let r = uniforms(seed, 2 * dims);
        GenzProductPeak {
            a: r[..dims].iter().map(|x| 5.0 + 5.0 * x).collect(),
            u: r[dims..].to_vec(),
        }
    }
}

impl Integrand for GenzProductPeak {
    fn name(&self) -> &'static str {
        "genz-product-peak"
    }
    fn dims(&self) -> usize {
        self.a.len()
    }
    fn eval(&self, x: &[f64]) -> f64 {
        x.iter()
            .zip(self.a.iter().zip(&self.u))
            .map(|(&xi, (&a, &u))| 1.0 / (1.0 / (a * a) + (xi - u) * (xi - u)))
            .product()
    }
    fn exact(&self) -> f64 {
        self.a
            .iter()
            .zip(&self.u)
            .map(|(&a, &u)| a * ((a * (1.0 - u)).atan() + (a * u).atan()))
            .product()
    }
}

/// The integrands by name: `gaussian` (σ = 0.25), `narrow-gaussian`
/// (σ = 0.01), `heaviside`, `genz-oscillatory`, `genz-product-peak`.
pub fn integrand(name: &str, dims: usize, seed: u64) -> Option<Box<dyn Integrand>> {
    Some(match name {
        "gaussian" => Box::new(Gaussian::new("gaussian", dims, 0.25, seed)),
        "narrow-gaussian" => Box::new(Gaussian::new("narrow-gaussian", dims, 0.01, seed)),
        "heaviside" => Box::new(Heaviside::new(dims, seed)),
        "genz-oscillatory" => Box::new(GenzOscillatory::new(dims, seed)),
        "genz-product-peak" => Box::new(GenzProductPeak::new(dims, seed)),
        _ => return None,
    })
}

/// Every integrand name.
pub const INTEGRANDS: [&str; 5] = [
    "gaussian",
    "narrow-gaussian",
    "heaviside",
    "genz-oscillatory",
    "genz-product-peak",
];

/// Neumaier's compensated sum: the error does not grow with the count.
#[derive(Clone, Copy, Debug, Default)]
pub struct Neumaier {
    sum: f64,
    comp: f64,
}

impl Neumaier {
    /// Add one term.
    #[inline]
    pub fn add(&mut self, x: f64) {
        let t = self.sum + x;
        if self.sum.abs() >= x.abs() {
            self.comp += (self.sum - t) + x;
        } else {
            self.comp += (x - t) + self.sum;
        }
        self.sum = t;
    }

    /// The sum.
    pub fn value(&self) -> f64 {
        self.sum + self.comp
    }
}
