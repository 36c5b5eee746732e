//! Test integrands on `[0,1]^d` with closed-form integrals, evaluated stably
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
    /// The exact integral over `[0,1]^d`.
    fn exact(&self) -> f64;
}

/// Uniform numbers in [0,1) from a seed (parameters of the integrands).
fn uniforms(seed: u64, n: usize) -> Vec<f64> {
    (0..n as u64)
        .map(|i| (mix64(seed ^ mix64(i)) >> 11) as f64 * (1.0 / (1u64 << 53) as f64))
        .collect()
}

/// Π exp(-(x_i - μ_i)^2 / (2σ^2)) / Z, with Z the integral of the
/// unnormalised product when `normalised` (so the integral is 1).
pub struct Gaussian {
    name: &'static str,
    mu: Vec<f64>,
    sigma: f64,
    scale: f64,
}

impl Gaussian {
    /// Centres drawn in [0.3, 0.7]^d from `seed`.
    pub fn new(name: &'static str, dims: usize, sigma: f64, seed: u64) -> Self {
        let mu = uniforms(seed, dims)
            .into_iter()
            .map(|u| 0.3 + 0.4 * u)
            .collect();
        Gaussian {
            name,
            mu,
            sigma,
            scale: 1.0,
        }
    }

    /// The narrow Gaussian of the study in d dimensions: its mass sits in a
    /// box of volume about 6.3e-4 in every d (σ = 0.01 in 2D, 0.064 in 4D,
    /// 0.16 in 8D) and it is normalised to integral 1, so it is as hard —
    /// and as well conditioned — in every dimension.
    pub fn narrow(dims: usize, seed: u64) -> Self {
        let volume = (0.01 * (2.0 * std::f64::consts::PI).sqrt()).powi(2);
        let sigma = volume.powf(1.0 / dims as f64) / (2.0 * std::f64::consts::PI).sqrt();
        Gaussian::new("narrow-gaussian", dims, sigma, seed).normalised()
    }

    /// The same function divided by its integral, so the integral is 1 and
    /// relative errors stay meaningful in high dimension (the unnormalised
    /// σ = 0.25 Gaussian integrates to 0.014 in 8D, 2e-4 in 16D).
    pub fn normalised(mut self) -> Self {
        self.scale = 1.0 / self.exact();
        self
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
        self.scale * (-q).exp()
    }
    fn exact(&self) -> f64 {
        let s = self.sigma;
        let r2 = std::f64::consts::SQRT_2;
        self.scale
            * self
                .mu
                .iter()
                .map(|&m| {
                    s * (std::f64::consts::PI / 2.0).sqrt()
                        * (libm::erf((1.0 - m) / (s * r2)) + libm::erf(m / (s * r2)))
                })
                .product::<f64>()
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

impl Heaviside {
    /// The half-space `w · x <= c`.
    pub fn with_plane(w: Vec<f64>, c: f64) -> Self {
        Heaviside { w, c }
    }

    /// Its volume in the unit cube (the closed form of [`Integrand::exact`]).
    pub fn volume(&self) -> f64 {
        self.exact()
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
    /// Parameters from `seed`; Σ a_i = 4.5 (Genz's difficulty 9/2). The
    /// phase u_1 is set so that the integral is |Π F_i| cos(0.5) (F_i the
    /// factors of the closed form), of order 1 in every dimension: a random
    /// phase can put it near 0 and make relative errors meaningless.
    pub fn new(dims: usize, seed: u64) -> Self {
        let u = uniforms(seed, dims + 1);
        let raw: Vec<f64> = u[..dims].iter().map(|x| 0.1 + x).collect();
        let total: f64 = raw.iter().sum();
        let a: Vec<f64> = raw.iter().map(|x| x * 4.5 / total).collect();
        // arg Π F_i, F_i = (sin a + i (1 - cos a)) / a.
        let arg: f64 = a
            .iter()
            .map(|&ai| (2.0 * (ai / 2.0).sin().powi(2)).atan2(ai.sin()))
            .sum();
        let u1 = (0.5 - arg) / (2.0 * std::f64::consts::PI);
        GenzOscillatory { u1, a }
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

/// The dimensions of [`Scene`], in the order it reads a point.
pub const SCENE_DIMS: [&str; 7] = [
    "pixel_x", "pixel_y", "lens_u", "lens_v", "time", "light_u", "light_v",
];

/// A path tracer's direct lighting of one pixel, in 7 dimensions named by
/// [`SCENE_DIMS`], with a closed-form value.
///
/// A receiver seen through a pixel (a box filter over `pixel_x`,
/// `pixel_y`) and a thin lens (`lens_u`, `lens_v`) is lit by a square
/// area light sampled at (`light_u`, `light_v`); an occluder's edge casts a
/// soft shadow: the light sample is visible iff
/// `0.9 light_u + 0.6 pixel_x + 0.5 lens_u + 0.4 time <= 1.05` — the edge
/// moves across the pixel, with defocus and with the occluder's motion
/// over the shutter (`time`). Shading varies smoothly across the pixel, the
/// lens and the light: `(1 + 0.5 cos 2π(pixel_y - 0.3)) (1 + 0.5 cos
/// 2π(lens_v - 0.6)) (1 + 0.5 sin 2π light_v)`, each factor of mean 1. The
/// pixel's value is the visible fraction of the light: the volume of that
/// half-space in the unit 4-cube, exactly ([`Heaviside`]'s formula).
pub struct Scene {
    visibility: Heaviside,
    at: SceneDims,
}

/// Where [`Scene`] finds its dimensions in a point: `at[i]` is the index
/// of [`SCENE_DIMS`]`[i]` among `of` dimensions (the rest unused), as a
/// renderer's spec lays them out.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SceneDims {
    /// Index of each of [`SCENE_DIMS`] in the point.
    pub at: [usize; 7],
    /// Dimensions of the point.
    pub of: usize,
}

impl Default for SceneDims {
    fn default() -> Self {
        SceneDims {
            at: [0, 1, 2, 3, 4, 5, 6],
            of: 7,
        }
    }
}

impl SceneDims {
    /// The scene's dimensions found by name among `names` (a spec's, the
    /// renderer's layout): each of [`SCENE_DIMS`] by its own name, else the
    /// first name with its stem and axis (`light1_u` for `light_u`, the
    /// first of several lights).
    ///
    /// # Errors
    /// The first scene dimension with no such name.
    pub fn by_names(names: &[String]) -> std::result::Result<SceneDims, &'static str> {
        let find = |want: &str| -> Option<usize> {
            names.iter().position(|n| n == want).or_else(|| {
                let (stem, axis) = want.rsplit_once('_')?;
                names
                    .iter()
                    .position(|n| n.starts_with(stem) && n.ends_with(&format!("_{axis}")))
            })
        };
        let mut scene = SceneDims {
            at: [0; 7],
            of: names.len(),
        };
        for (slot, want) in scene.at.iter_mut().zip(SCENE_DIMS) {
            *slot = find(want).ok_or(want)?;
        }
        Ok(scene)
    }
}

impl Default for Scene {
    fn default() -> Self {
        Scene {
            visibility: Heaviside::with_plane(vec![0.6, 0.5, 0.4, 0.9], 1.05),
            at: SceneDims::default(),
        }
    }
}

impl Scene {
    /// The scene reading its dimensions where `at` says (every sampler of a
    /// study then sees the same layout, as in the renderer). An index out
    /// of range or used twice is an error.
    pub fn reading(at: SceneDims) -> crate::Result<Self> {
        if let Some(i) = (0..7).find(|&i| at.at[i] >= at.of || at.at[..i].contains(&at.at[i])) {
            return Err(crate::Error::invalid(format!(
                "scene dimension {} at index {} of {}: out of range or used twice",
                SCENE_DIMS[i], at.at[i], at.of
            )));
        }
        Ok(Scene {
            at,
            ..Scene::default()
        })
    }
}

impl Integrand for Scene {
    fn name(&self) -> &'static str {
        "scene"
    }
    fn dims(&self) -> usize {
        self.at.of
    }
    fn eval(&self, p: &[f64]) -> f64 {
        use std::f64::consts::PI;
        let x = self.at.at.map(|i| p[i]);
        let visible = self.visibility.eval(&[x[0], x[2], x[4], x[5]]);
        if visible == 0.0 {
            return 0.0;
        }
        (1.0 + 0.5 * (2.0 * PI * (x[1] - 0.3)).cos())
            * (1.0 + 0.5 * (2.0 * PI * (x[3] - 0.6)).cos())
            * (1.0 + 0.5 * (2.0 * PI * x[6]).sin())
    }
    fn exact(&self) -> f64 {
        self.visibility.volume()
    }
}

/// A built-in integrand of the error study, by the name study files use
/// ([`IntegrandKind::name`], [`INTEGRANDS`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum IntegrandKind {
    /// `gaussian`: σ = 0.25, normalised.
    Gaussian,
    /// `narrow-gaussian`: normalised, its width growing with d.
    NarrowGaussian,
    /// `heaviside`.
    Heaviside,
    /// `genz-oscillatory`.
    GenzOscillatory,
    /// `genz-product-peak`.
    GenzProductPeak,
    /// `scene`: 7 dimensions only ([`Scene`]).
    Scene,
}

impl IntegrandKind {
    /// Every kind, in [`INTEGRANDS`] order.
    pub const ALL: [IntegrandKind; 6] = [
        IntegrandKind::Gaussian,
        IntegrandKind::NarrowGaussian,
        IntegrandKind::Heaviside,
        IntegrandKind::GenzOscillatory,
        IntegrandKind::GenzProductPeak,
        IntegrandKind::Scene,
    ];

    /// The name study files and reports use.
    pub fn name(self) -> &'static str {
        INTEGRANDS[Self::ALL.iter().position(|&k| k == self).expect("listed")]
    }

    /// The integrand in `dims` dimensions (`None` for `scene` outside 7).
    pub fn build(self, dims: usize, seed: u64) -> Option<Box<dyn Integrand>> {
        integrand(self.name(), dims, seed)
    }
}

impl std::str::FromStr for IntegrandKind {
    type Err = crate::Error;

    fn from_str(s: &str) -> crate::Result<Self> {
        Self::ALL
            .iter()
            .copied()
            .find(|k| k.name() == s)
            .ok_or_else(|| {
                crate::Error::invalid(format!(
                    "unknown integrand `{s}`: expected one of {}",
                    INTEGRANDS.join(", ")
                ))
            })
    }
}

/// The integrands by name: `gaussian` (σ = 0.25, normalised), `narrow-gaussian`
/// (normalised, its width growing with d: [`Gaussian::narrow`]),
/// `heaviside`, `genz-oscillatory`, `genz-product-peak`, and `scene`
/// (7 dimensions only: [`Scene`]).
pub fn integrand(name: &str, dims: usize, seed: u64) -> Option<Box<dyn Integrand>> {
    Some(match name {
        "gaussian" => Box::new(Gaussian::new("gaussian", dims, 0.25, seed).normalised()),
        "narrow-gaussian" => Box::new(Gaussian::narrow(dims, seed)),
        "scene" if dims == 7 => Box::new(Scene::default()),
        "scene" => return None,
        "heaviside" => Box::new(Heaviside::new(dims, seed)),
        "genz-oscillatory" => Box::new(GenzOscillatory::new(dims, seed)),
        "genz-product-peak" => Box::new(GenzProductPeak::new(dims, seed)),
        _ => return None,
    })
}

/// Every integrand name (`scene` has 7 dimensions, whatever the study's
/// `dims`).
pub const INTEGRANDS: [&str; 6] = [
    "gaussian",
    "narrow-gaussian",
    "heaviside",
    "genz-oscillatory",
    "genz-product-peak",
    "scene",
];

/// The dimensions `name` is studied in, given the study's `dims`.
pub fn dims_of(name: &str, dims: &[usize]) -> Vec<usize> {
    if name == "scene" {
        vec![7]
    } else {
        dims.to_vec()
    }
}

pub use crate::numeric::Neumaier;
