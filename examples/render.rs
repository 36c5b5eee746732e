//! A renderer's inner loop on genmat's random-access sampler: every pixel
//! of a small image is estimated from its own Owen-scrambled copy of one
//! net (a per-pixel seed), four dimensions per call with
//! `sample_4d_f32_keyed` (the pixel's keys drawn once).
//!
//! The scene: a thin-lens camera looks at a checkered wall (focused in
//! front of it, so the checkers blur); a square area light beside the
//! camera lights the wall past a moving bar, which casts a soft shadow
//! (motion-blurred: the bar moves during the shutter). Seven dimensions:
//! `pixel_x, pixel_y, lens_u, lens_v` (the first group of four) and
//! `time, light_u, light_v` (the second).
//!
//!     cargo run --release --example render                  # Sobol'
//!     cargo run --release --example render -- net.json      # a designed net
//!     cargo run --release --example render -- net.json img.pgm
//!     cargo run --release --example render -- net.json --seeds 16
//!     cargo run --release --example render -- net.json --layout 0,1,2,3,4,5,6
//!
//! A net from `genmat solve constraints/pathtracer.toml -o net.json` names
//! its dimensions, and the example finds them by name (a name with digits,
//! `light1_u`, stands for the scene's `light_u`); `--layout` gives them by
//! index or name in the scene's order; other nets give their dimensions
//! 0..7 in that order. It prints the RMSE over pixels against a reference
//! of 4096 Owen-scrambled Sobol' samples per pixel, for the net and for
//! Sobol' at 4 to 256 samples per pixel, each the mean over `--seeds`
//! scrambles (8 by default), and the ratio's mean and range, beside the
//! same ratio for pbrt-v4's padded Sobol' (each 2D sample its own
//! scrambled (0,2)-sequence; `genmat report`'s `padded-sobol-owen`).

use genmat::eval::Sampler;
use genmat::eval::samplers::PaddedSobolOwen;
use genmat::formats::{self, Loaded, ReadOptions, dim_names_in};
use genmat::points::{Net32, Owen};
use genmat::{DigitalNet, JoeKuoTable};

const W: u32 = 48;
const H: u32 = 32;
const LAYOUT: [&str; 7] = [
    "pixel_x", "pixel_y", "lens_u", "lens_v", "time", "light_u", "light_v",
];

/// Radiance along one camera path: `u` holds the seven coordinates.
fn radiance(px: u32, py: u32, u: [f32; 8]) -> f32 {
    let [fx, fy, lu, lv, time, su, sv, _] = u.map(f64::from);
    // Thin lens at z = 0 (aperture 0.4), focused at z = 3; the wall at z = 5.
    let (focus, wall) = (3.0, 5.0);
    let qx = ((px as f64 + fx) / W as f64 - 0.5) * 2.0 * focus;
    let qy = ((py as f64 + fy) / H as f64 - 0.5) * 2.0 * focus * H as f64 / W as f64;
    let (ax, ay) = (0.4 * (lu - 0.5), 0.4 * (lv - 0.5));
    let s = wall / focus;
    let (x, y) = (ax + (qx - ax) * s, ay + (qy - ay) * s);
    // Checkers of side 0.7.
    let albedo = if ((x / 0.7).floor() + (y / 0.7).floor()) as i64 % 2 == 0 {
        0.8
    } else {
        0.2
    };
    // A square light of side 1 at z = 2, centred at (-2, 2).
    let (lx, ly, lz) = (-2.5 + su, 1.5 + sv, 2.0);
    // A bar at z = 4 moving right during the shutter, x in [b, b + 0.3].
    let b = -1.2 + 0.6 * time;
    let t = (wall - 4.0) / (wall - lz);
    let (hx, hy) = (x + (lx - x) * t, y + (ly - y) * t);
    if (b..b + 0.3).contains(&hx) && hy > -3.0 {
        return 0.0;
    }
    // Lambertian wall facing the camera, light facing the wall.
    let (dx, dy, dz) = (lx - x, ly - y, lz - wall);
    let d2 = dx * dx + dy * dy + dz * dz;
    let cos = -dz / d2.sqrt();
    (albedo * cos * cos / d2 * 8.0) as f32
}

/// The image estimated with `spp` samples per pixel.
fn render(table: &Net32, spp: u64, salt: u64) -> Vec<f32> {
    let mut image = Vec::with_capacity((W * H) as usize);
    for py in 0..H {
        for px in 0..W {
            let seed = ((py * W + px) as u64) << 8 ^ salt;
            // The scramble of this pixel, drawn once for its samples.
            let (first, second) = (
                table.keys_4d::<Owen>(seed, 0),
                table.keys_4d::<Owen>(seed, 1),
            );
            let mut sum = 0.0;
            for i in 0..spp {
                let [a, b, c, d] = table.sample_4d_f32_keyed::<Owen>(i, 0, &first);
                let [e, f, g, h] = table.sample_4d_f32_keyed::<Owen>(i, 1, &second);
                sum += radiance(px, py, [a, b, c, d, e, f, g, h]);
            }
            image.push(sum / spp as f32);
        }
    }
    image
}

/// The image with pbrt-v4's padded Sobol' (`genmat report`'s
/// `padded-sobol-owen`): every 2D sample its own Owen-scrambled Sobol'
/// (0,2)-sequence at its own permutation of the sample indices, per
/// pixel. Filled in 8 dimensions so that time is a 1D sample of its own
/// (dimension 4; 5 unused) and the light pair is dimensions 6 and 7, as
/// pbrt consumes them.
fn render_padded(spp: u64, salt: u64) -> Vec<f32> {
    let padded = PaddedSobolOwen::new();
    let mut image = Vec::with_capacity((W * H) as usize);
    let mut pts = Vec::new();
    for py in 0..H {
        for px in 0..W {
            let seed = ((py * W + px) as u64) << 8 ^ salt;
            padded
                .fill(spp as usize, 8, seed, &mut pts)
                .expect("padded Sobol'");
            let mut sum = 0.0;
            for p in pts.chunks_exact(8) {
                let u = [0, 1, 2, 3, 4, 6, 7, 5].map(|d| p[d] as f32);
                sum += radiance(px, py, u);
            }
            image.push(sum / spp as f32);
        }
    }
    image
}

fn rmse(a: &[f32], b: &[f32]) -> f64 {
    let e: f64 = a
        .iter()
        .zip(b)
        .map(|(x, y)| (x - y) as f64)
        .map(|d| d * d)
        .sum();
    (e / a.len() as f64).sqrt()
}

fn sobol() -> Net32 {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 2, 3, 4, 5, 6], 16, 32)
        .expect("16 columns");
    Net32::for_scrambler::<Owen>(&net, &[0, 1, 2, 3, 4, 5, 6]).expect("base 2")
}

/// The net's dimension the scene's `want` reads: the one of that name,
/// else the one that is `want` with its digits left out (`light1_u` for
/// `light_u`, the first bounce's light), else none.
fn find(names: &[String], want: &str) -> Option<usize> {
    let bare = |n: &str| {
        n.chars()
            .filter(|c| !c.is_ascii_digit())
            .collect::<String>()
    };
    names
        .iter()
        .position(|n| n == want)
        .or_else(|| names.iter().position(|n| bare(n) == want))
}

/// The net of `path`, its dimensions in the scene's layout: `layout` (the
/// net's dimensions by index or name, in the scene's order), else the
/// names the file gives, else 0..7.
fn load(path: &str, layout: Option<&str>) -> Result<(Net32, String), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let net = match formats::read_str(&text, path, None, ReadOptions::default())
        .map_err(|e| e.to_string())?
    {
        Loaded::Net(net) => net,
        Loaded::Sobol { table, n_cols, .. } => {
            let dims: Vec<usize> = (0..table.n_dims().min(64)).collect();
            DigitalNet::sobol(&table, &dims, n_cols.unwrap_or(16), 32).map_err(|e| e.to_string())?
        }
    };
    let names = dim_names_in(&text).unwrap_or_default();
    let (dims, how): (Vec<usize>, &str) = match layout {
        Some(l) => {
            let dims: Result<Vec<usize>, String> = l
                .split(',')
                .map(|x| x.trim())
                .map(|x| {
                    x.parse::<usize>()
                        .ok()
                        .or_else(|| names.iter().position(|n| n == x))
                        .ok_or(format!(
                            "--layout: `{x}` is neither an index nor a name of {path}"
                        ))
                })
                .collect();
            (dims?, "--layout")
        }
        None if !names.is_empty() => {
            let dims: Option<Vec<usize>> = LAYOUT.iter().map(|n| find(&names, n)).collect();
            let dims = dims.ok_or(format!(
                "{path} names {names:?}, not all of {LAYOUT:?} (give --layout)"
            ))?;
            (dims, "by name")
        }
        None => ((0..7).collect(), "dimensions 0..7"),
    };
    if dims.len() != LAYOUT.len() {
        return Err(format!(
            "--layout gives {} dimensions, the scene reads {}",
            dims.len(),
            LAYOUT.len()
        ));
    }
    let table = Net32::for_scrambler::<Owen>(&net, &dims).map_err(|e| e.to_string())?;
    Ok((table, format!("{path} ({how}: {dims:?})")))
}

/// The command line: `[NET] [IMAGE] [--layout L] [--seeds N]`.
struct Args {
    net: Option<String>,
    image: Option<String>,
    layout: Option<String>,
    seeds: u64,
}

fn args() -> Result<Args, String> {
    let mut a = Args {
        net: None,
        image: None,
        layout: None,
        seeds: 8,
    };
    let mut it = std::env::args().skip(1);
    while let Some(x) = it.next() {
        match x.as_str() {
            "--layout" => a.layout = Some(it.next().ok_or("--layout needs a value")?),
            "--seeds" => {
                let v = it.next().ok_or("--seeds needs a value")?;
                a.seeds = v
                    .parse()
                    .ok()
                    .filter(|&n| (1..=1000).contains(&n))
                    .ok_or(format!("--seeds: expected 1 to 1000, got `{v}`"))?;
            }
            _ if x.starts_with("--") => return Err(format!("unknown option {x}")),
            _ if a.net.is_none() => a.net = Some(x),
            _ if a.image.is_none() => a.image = Some(x),
            _ => return Err(format!("unexpected argument `{x}`")),
        }
    }
    Ok(a)
}

/// Mean, min and max of `xs`.
fn spread(xs: &[f64]) -> (f64, f64, f64) {
    let mean = xs.iter().sum::<f64>() / xs.len() as f64;
    let lo = xs.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = xs.iter().copied().fold(0.0, f64::max);
    (mean, lo, hi)
}

fn main() {
    let fail = |e: String| -> ! {
        eprintln!("error: {e}");
        std::process::exit(2);
    };
    let a = args().unwrap_or_else(|e| fail(e));
    let sobol = sobol();
    let (net, name) = match &a.net {
        Some(path) => load(path, a.layout.as_deref()).unwrap_or_else(|e| fail(e)),
        None => (sobol.clone(), "Sobol' (Joe-Kuo dims 0..7)".to_string()),
    };
    let reference = render(&sobol, 4096, 1 << 40);
    println!("net: {name}");
    println!(
        "RMSE over pixels, Owen-scrambled per pixel, {} seeds: mean (min-max)",
        a.seeds
    );
    println!(
        "{:>5}  {:>12}  {:>12}  {:>22}  {:>22}",
        "spp", "net RMSE", "Sobol' RMSE", "net / Sobol'", "padded / Sobol'"
    );
    for spp in [4, 16, 64, 256] {
        if spp > 1u64 << net.n_cols() {
            break;
        }
        let (mut e_net, mut e_sobol, mut ratio, mut padded) =
            (Vec::new(), Vec::new(), Vec::new(), Vec::new());
        for seed in 0..a.seeds {
            let salt = 7 + (seed << 20);
            let e = rmse(&render(&sobol, spp, salt), &reference);
            e_net.push(rmse(&render(&net, spp, salt), &reference));
            ratio.push(e_net[e_net.len() - 1] / e);
            padded.push(rmse(&render_padded(spp, salt), &reference) / e);
            e_sobol.push(e);
        }
        let (r, lo, hi) = spread(&ratio);
        let (p, plo, phi) = spread(&padded);
        println!(
            "{spp:>5}  {:>12.5}  {:>12.5}  {r:>8.3} ({lo:.3}-{hi:.3})  {p:>8.3} ({plo:.3}-{phi:.3})",
            spread(&e_net).0,
            spread(&e_sobol).0
        );
    }
    if let Some(out) = &a.image {
        let image = render(&net, 16, 7);
        let mut pgm = format!("P2\n{W} {H}\n255\n").into_bytes();
        for v in image {
            pgm.extend(format!("{}\n", (v.clamp(0.0, 1.0) * 255.0) as u8).bytes());
        }
        if let Err(e) = std::fs::write(out, pgm) {
            eprintln!("error: {out}: {e}");
            std::process::exit(1);
        }
        println!("16 spp image written to {out}");
    }
}
