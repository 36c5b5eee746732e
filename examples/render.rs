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
//! `time, light1_u, light1_v` (the second).
//!
//!     cargo run --release --example render                  # Sobol'
//!     cargo run --release --example render -- net.json      # a designed net
//!     cargo run --release --example render -- net.json img.pgm
//!
//! A net from `genmat solve constraints/pathtracer.toml -o net.json` names
//! its dimensions, and the example finds them by name; other nets give
//! their dimensions 0..7 in that order. It prints the RMSE over pixels
//! against a reference of 4096 Owen-scrambled Sobol' samples per pixel, for
//! the net and for Sobol' at 4 to 256 samples per pixel.

use genmat::formats::{self, Loaded, ReadOptions, dim_names_in};
use genmat::points::{Net32, Owen};
use genmat::{DigitalNet, JoeKuoTable};

const W: u32 = 48;
const H: u32 = 32;
const LAYOUT: [&str; 7] = [
    "pixel_x", "pixel_y", "lens_u", "lens_v", "time", "light1_u", "light1_v",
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

/// The net of `path`, its dimensions in the scene's layout.
fn load(path: &str) -> Result<(Net32, String), String> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{path}: {e}"))?;
    let net = match formats::read_str(&text, path, None, ReadOptions::default())
        .map_err(|e| e.to_string())?
    {
        Loaded::Net(net) => net,
        Loaded::Sobol { table, n_cols, .. } => {
            DigitalNet::sobol(&table, &[0, 1, 2, 3, 4, 5, 6], n_cols.unwrap_or(16), 32)
                .map_err(|e| e.to_string())?
        }
    };
    let (dims, how) = match dim_names_in(&text) {
        Some(names) => {
            let find = |n: &str| names.iter().position(|x| x == n);
            let dims: Option<Vec<usize>> = LAYOUT.iter().map(|n| find(n)).collect();
            let dims: Vec<usize> = dims.ok_or(format!("{path} does not name all of {LAYOUT:?}"))?;
            (dims, "by name")
        }
        None => ((0..7).collect(), "dimensions 0..7"),
    };
    let table = Net32::for_scrambler::<Owen>(&net, &dims).map_err(|e| e.to_string())?;
    Ok((table, format!("{path} ({how}: {dims:?})")))
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let sobol = sobol();
    let (net, name) = match args.first() {
        Some(path) => match load(path) {
            Ok(x) => x,
            Err(e) => {
                eprintln!("error: {e}");
                std::process::exit(2);
            }
        },
        None => (sobol.clone(), "Sobol' (Joe-Kuo dims 0..7)".to_string()),
    };
    let reference = render(&sobol, 4096, 1 << 40);
    println!("net: {name}");
    println!("{:>5}  {:>12}  {:>12}", "spp", "net RMSE", "Sobol' RMSE");
    for spp in [4, 16, 64, 256] {
        if spp > 1u64 << net.n_cols() {
            break;
        }
        let e_net = rmse(&render(&net, spp, 7), &reference);
        let e_sobol = rmse(&render(&sobol, spp, 7), &reference);
        println!("{spp:>5}  {e_net:>12.5}  {e_sobol:>12.5}");
    }
    if let Some(out) = args.get(1) {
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
