//! The error study: exact integrals checked numerically, convergence rates
//! that match theory, compensated sums, no NaN on stiff cases, and the
//! report and plot commands' files.

mod util;

use genmat::eval::integrands::{Gaussian, Heaviside};
use genmat::eval::{
    Integrand, Neumaier, Study, estimate, fit_slope, integrand, run_study, sampler,
};
use rand::{Rng, SeedableRng};
use util::*;

/// The midpoint rule on a g^d grid (d <= 3).
fn midpoint(f: &dyn Integrand, g: usize) -> f64 {
    let d = f.dims();
    let mut s = Neumaier::default();
    let mut x = vec![0.0; d];
    for c in 0..g.pow(d as u32) {
        let mut r = c;
        for xi in x.iter_mut() {
            *xi = ((r % g) as f64 + 0.5) / g as f64;
            r /= g;
        }
        s.add(f.eval(&x));
    }
    s.value() / g.pow(d as u32) as f64
}

#[test]
fn closed_form_integrals_agree_with_quadrature() {
    for name in ["gaussian", "genz-oscillatory", "genz-product-peak"] {
        for d in [1usize, 2] {
            let f = integrand(name, d, 7).unwrap();
            let q = midpoint(f.as_ref(), if d == 1 { 200_000 } else { 3000 });
            let e = f.exact();
            assert!(
                (q - e).abs() <= 1e-6 * e.abs().max(1e-3),
                "{name} {d}D: quadrature {q}, exact {e}"
            );
        }
    }
    // Narrow Gaussian: 1D with a fine grid.
    let f = integrand("narrow-gaussian", 1, 3).unwrap();
    let q = midpoint(f.as_ref(), 400_000);
    assert!((q - f.exact()).abs() < 1e-9, "{q} vs {}", f.exact());
    // Heaviside: the volume of a half-space in the cube, by counting cells.
    for (d, g) in [(2usize, 2000usize), (3, 200)] {
        for seed in 0..4 {
            let f = Heaviside::new(d, seed);
            let q = midpoint(&f, g);
            assert!(
                (q - f.exact()).abs() < 3.0 / g as f64,
                "{d}D seed {seed}: {q} vs {}",
                f.exact()
            );
        }
    }
}

#[test]
fn convergence_rates_match_theory() {
    let study = |sampler_name: &str, integrand_name: &str| {
        let s = vec![sampler(sampler_name).unwrap()];
        let st = Study {
            integrands: vec![integrand_name.parse().unwrap()],
            dims: vec![2],
            log2_n: 6..=14,
            replicates: 32,
            seed: 4,
            scene: Default::default(),
        };
        let rows = run_study(&s, &st, &|_| {}).unwrap();
        fit_slope(
            &rows
                .iter()
                .map(|r| (r.n as f64, r.rmse))
                .collect::<Vec<_>>(),
        )
        .unwrap()
    };
    let owen = study("sobol-owen", "gaussian");
    assert!(
        owen < -1.2,
        "Owen-scrambled Sobol' on the smooth 2D Gaussian: N^{owen}"
    );
    let random = study("random", "gaussian");
    assert!(
        (-0.62..-0.38).contains(&random),
        "random on the 2D Gaussian: N^{random}"
    );
    let step = study("sobol-owen", "heaviside");
    assert!(
        step < -0.65,
        "Owen-scrambled Sobol' on the 2D Heaviside: N^{step}"
    );
    // A solver-made or any other net enters the same study.
    let net = genmat::DigitalNet::faure(genmat::Field::new(2).unwrap(), 2, 20).unwrap();
    let s: Vec<Box<dyn genmat::eval::Sampler>> = vec![Box::new(
        genmat::eval::samplers::NetSampler::owen("faure2", net),
    )];
    let st = Study {
        integrands: vec![genmat::eval::IntegrandKind::Gaussian],
        dims: vec![2],
        log2_n: 6..=14,
        replicates: 32,
        seed: 4,
        scene: Default::default(),
    };
    let rows = run_study(&s, &st, &|_| {}).unwrap();
    assert!(
        fit_slope(
            &rows
                .iter()
                .map(|r| (r.n as f64, r.rmse))
                .collect::<Vec<_>>()
        )
        .unwrap()
            < -1.2
    );
}

#[test]
fn compensated_sums_do_not_depend_on_order_at_2_pow_24() {
    let f = Gaussian::new("narrow-gaussian", 2, 0.01, 5);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(1);
    let n = 1usize << 24;
    let mut values: Vec<f64> = (0..n)
        .map(|_| {
            let x = [
                (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64,
                (rng.next_u64() >> 11) as f64 / (1u64 << 53) as f64,
            ];
            f.eval(&x)
        })
        .collect();
    let sum = |v: &[f64]| {
        let mut s = Neumaier::default();
        v.iter().for_each(|&x| s.add(x));
        s.value()
    };
    let a = sum(&values);
    for i in (1..n).rev() {
        values.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
    }
    let b = sum(&values);
    assert!(((a - b) / a).abs() < 1e-12, "{a} vs {b}");
    // Largest first, the worst order for a naive sum, agrees too.
    values.sort_by(|x, y| y.partial_cmp(x).unwrap());
    assert!(((a - sum(&values)) / a).abs() < 1e-12);
}

#[test]
fn compensated_sums_are_exact_where_a_naive_sum_loses_everything() {
    // 2^53, then 2^24 ones, then -2^53: the sum is exactly 2^24, but a
    // naive sum loses every one (the spacing of doubles at 2^53 is 2).
    let big = 2f64.powi(53);
    let mut values = vec![big];
    values.extend(std::iter::repeat_n(1.0, 1 << 24));
    values.push(-big);
    let naive: f64 = values.iter().fold(0.0, |a, b| a + b);
    assert_eq!(naive, 0.0, "the oracle case must defeat a naive sum");
    let sum = |v: &[f64]| {
        let mut s = Neumaier::default();
        v.iter().for_each(|&x| s.add(x));
        s.value()
    };
    assert_eq!(sum(&values), (1u64 << 24) as f64);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
    for _ in 0..2 {
        for i in (1..values.len()).rev() {
            values.swap(i, (rng.next_u64() % (i as u64 + 1)) as usize);
        }
        assert_eq!(sum(&values), (1u64 << 24) as f64);
    }
}

#[test]
fn stiff_cases_give_no_nan_or_infinity() {
    let mut pts = Vec::new();
    sampler("sobol-owen")
        .unwrap()
        .fill(1 << 12, 8, 3, &mut pts)
        .unwrap();
    for sigma in [1e-2, 1e-3, 1e-4] {
        let f = Gaussian::new("g", 8, sigma, 2);
        let e = f.exact();
        assert!(e.is_finite() && e > 0.0, "sigma {sigma}: {e}");
        assert!(estimate(&f, &pts).is_finite());
    }
    for name in genmat::eval::INTEGRANDS {
        let d = genmat::eval::dims_of(name, &[8])[0];
        let f = integrand(name, d, 9).unwrap();
        if d != 8 {
            continue;
        }
        assert!(f.exact().is_finite(), "{name}");
        assert!(estimate(f.as_ref(), &pts).is_finite(), "{name}");
    }
    let h = Heaviside::new(8, 1);
    assert!((0.0..=1.0).contains(&h.exact()));
}

#[test]
fn timing_repeats_until_twenty_milliseconds_and_takes_the_median() {
    use genmat::eval::{MIN_TIMED, median, time_median};
    // A step that takes at least 1 ms: repeated past the minimum of 3
    // until 20 ms are spent, so at most 20 times (a sleep never ends early).
    let (t, runs) = time_median(MIN_TIMED, 3, 10_000, |_| {
        std::thread::sleep(std::time::Duration::from_millis(1))
    });
    assert!((4..=20).contains(&runs), "{runs} runs");
    assert!((0.0009..0.01).contains(&t), "{t}");
    // A slow step: the minimum number of runs, then stop.
    let (_, runs) = time_median(MIN_TIMED, 3, 10_000, |_| {
        std::thread::sleep(std::time::Duration::from_millis(25))
    });
    assert_eq!(runs, 3);
    // The median ignores one outlier, the mean would not.
    let mut seen = 0;
    let (t, _) = time_median(std::time::Duration::ZERO, 5, 5, |i| {
        seen += 1;
        let ms = if i == 2 { 60 } else { 2 };
        std::thread::sleep(std::time::Duration::from_millis(ms));
    });
    assert_eq!(seen, 5);
    assert!(t < 0.02, "median {t} was pulled by the outlier");
    assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
    assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
}

#[test]
fn a_case_no_sampler_converges_on_is_flagged_and_has_no_slope() {
    use genmat::eval::{Row, degenerate_cases, slopes};
    let row = |sampler: &str, integrand: &str, n: usize, rel: f64| Row {
        sampler: sampler.into(),
        integrand: integrand.into(),
        dims: 8,
        n,
        rmse: rel,
        rel_rmse: rel,
        seconds: n as f64 * 1e-6,
        gen_seconds: n as f64 * 5e-7,
        eval_seconds: n as f64 * 5e-7,
        replicates: 4,
        deterministic: false,
    };
    let mut rows = Vec::new();
    for n in [16, 64, 256, 1024] {
        // Every sampler stuck at the integrand's size: degenerate.
        rows.push(row("a", "flat", n, 1.0));
        rows.push(row("b", "flat", n, 0.9));
        // One sampler converging: not degenerate.
        rows.push(row("a", "fine", n, 1.0));
        rows.push(row("b", "fine", n, 8.0 / n as f64));
    }
    let bad = degenerate_cases(&rows);
    assert!(bad.contains(&("flat".to_string(), 8)));
    assert!(!bad.contains(&("fine".to_string(), 8)));
    let s = slopes(&rows);
    for x in &s {
        assert_eq!(x.degenerate, x.integrand == "flat", "{x:?}");
        assert_eq!(x.against_n.is_none(), x.integrand == "flat", "{x:?}");
    }
    let b = s
        .iter()
        .find(|x| x.sampler == "b" && x.integrand == "fine")
        .unwrap();
    assert!((b.against_n.unwrap() + 1.0).abs() < 1e-9);
}

#[test]
fn every_integrand_is_of_order_one_in_every_dimension_offered() {
    // Relative errors mean something only when the integral is not tiny:
    // the narrow Gaussian is normalised and widens with d, the
    // oscillatory function's phase keeps its integral near its modulus.
    for name in genmat::eval::INTEGRANDS {
        for d in genmat::eval::dims_of(name, &[2, 4, 8, 16]) {
            let f = integrand(name, d, 1 + d as u64).unwrap();
            let e = f.exact().abs();
            let bound = if name == "genz-product-peak" {
                f64::INFINITY
            } else {
                1.5
            };
            assert!(e > 0.05 && e < bound, "{name} {d}D: integral {e}");
        }
    }
    // The scene against an independent estimate: 2^20 Owen-scrambled
    // Sobol' points (a different code path from the closed form).
    let f = integrand("scene", 7, 0).unwrap();
    let mut pts = Vec::new();
    genmat::eval::sampler("sobol-owen")
        .unwrap()
        .fill(1 << 20, 7, 11, &mut pts)
        .unwrap();
    let est = estimate(f.as_ref(), &pts);
    assert!((est - f.exact()).abs() < 2e-3, "{est} vs {}", f.exact());
}

#[test]
fn report_writes_csv_and_plots_and_takes_matrix_files() {
    let dir = tempfile::tempdir().unwrap();
    let m = dir.path().join("mine.json");
    let out = genmat(&[
        "export",
        "--sobol",
        "--dims",
        "0-7",
        "--m",
        "16",
        "--to",
        "json",
        "-o",
        m.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let cfg = dir.path().join("study.toml");
    std::fs::write(
        &cfg,
        "samplers = [\"random\", \"jittered\", \"halton\", \"sobol\", \"sobol-owen\"]\nmatrices = [\"mine.json\"]\n\
         integrands = [\"gaussian\", \"heaviside\"]\ndims = [2, 4]\nmin_log2_n = 4\nmax_log2_n = 9\nreplicates = 4\n",
    )
    .unwrap();
    let rep = dir.path().join("rep");
    let out = genmat(&[
        "report",
        cfg.to_str().unwrap(),
        "--out",
        rep.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("results.csv"));
    let csv = std::fs::read_to_string(rep.join("results.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "sampler,integrand,dims,n,rmse,rel_rmse,seconds,gen_seconds,eval_seconds,replicates"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // Generation plus evaluation is the time per estimate.
    for r in &rows {
        let (t, g, e): (f64, f64, f64) = (
            r[6].parse().unwrap(),
            r[7].parse().unwrap(),
            r[8].parse().unwrap(),
        );
        assert!((t - (g + e)).abs() <= 1e-12 * t.max(1e-30) + 1e-15, "{r:?}");
    }
    assert_eq!(rows.len(), 6 * 2 * 2 * 6);
    for name in [
        "random",
        "jittered",
        "halton",
        "sobol",
        "sobol-owen",
        "mine-owen",
    ] {
        assert!(rows.iter().any(|r| r[0] == name), "{name}");
    }
    assert!(
        rows.iter()
            .all(|r| r[4].parse::<f64>().unwrap().is_finite())
    );
    for f in [
        "gaussian_d2_n.svg",
        "gaussian_d2_time.svg",
        "heaviside_d4_n.svg",
    ] {
        let svg = std::fs::read_to_string(rep.join(f)).unwrap();
        assert!(
            svg.contains("<svg") && svg.matches("<polyline").count() >= 6 && svg.contains("slope"),
            "{f}"
        );
    }
    // Bad config: exit 2 with the line.
    std::fs::write(&cfg, "samplers = [\"random\"]\ncolour = 1\n").unwrap();
    let out = genmat(&[
        "report",
        cfg.to_str().unwrap(),
        "--out",
        rep.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("line 2"), "{}", stderr(&out));
    // Bad values: exit 2 with the line of the key that holds them.
    for (text, line, words) in [
        (
            "seed = 1\nsamplers = [\"sobol\", \"nope\"]\n",
            2,
            "unknown sampler `nope`",
        ),
        ("integrands = [\"gausian\"]\n", 1, "unknown integrand"),
        ("dims = [2]\n\ndims2 = 1\n", 3, "unknown field"),
        ("samplers = [\"random\"]\ndims = [0]\n", 2, "dims must be"),
        ("samplers = [\"random\"]\nreplicates = 0\n", 2, "replicates"),
        (
            "min_log2_n = 9\nmax_log2_n = 5\n",
            2,
            "min_log2_n <= max_log2_n",
        ),
        (
            "matrices = [\"mine.json\"]\nrandomize = [\"owen\", \"nope\"]\n",
            2,
            "unknown randomization",
        ),
        // Checked with no matrix file too, not ignored.
        (
            "samplers = [\"random\"]\nrandomize = [\"nope\"]\n",
            2,
            "unknown randomization",
        ),
        (
            "matrices = [\"mine.json\"]\nrandomize = []\n",
            2,
            "`randomize` is empty",
        ),
        ("seed = 2\nsamplers = []\n", 2, "no sampler"),
        (
            "samplers = [\"random\"]\nreplicates = 100000000\n",
            2,
            "expected 1 to 100000",
        ),
    ] {
        std::fs::write(&cfg, text).unwrap();
        let out = genmat(&[
            "report",
            cfg.to_str().unwrap(),
            "--out",
            rep.to_str().unwrap(),
        ]);
        assert_bad_input(&out, text, "study.toml", Some(line), words);
    }
}

/// The text of every `<text>` element of an SVG.
fn svg_texts(svg: &str) -> Vec<String> {
    svg.split("<text")
        .skip(1)
        .filter_map(|t| {
            let body = t.split_once('>')?.1;
            Some(body.split("</text>").next()?.trim().to_string())
        })
        .collect()
}

/// A projection plot draws at most 2^12 points unless --m asks for more,
/// and its title says it is cut: the circles drawn are counted.
#[test]
fn a_projection_plot_draws_at_most_4096_points_by_default() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("n.json");
    let out = genmat(&[
        "export",
        "--sobol",
        "--dims",
        "0-1",
        "--m",
        "14",
        "--to",
        "json",
        "-o",
        net.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    for (extra, points, title) in [
        (
            None,
            4096,
            "2^12 = 4096 points (the first of 2^14; --m for more)",
        ),
        (Some("14"), 16384, "2^14 = 16384 points, t = 0"),
    ] {
        let mut args = vec!["plot", net.to_str().unwrap(), "--dims", "0,1"];
        if let Some(m) = extra {
            args.extend(["--m", m]);
        }
        let out = genmat(&args);
        assert!(out.status.success(), "{}", stderr(&out));
        let svg = String::from_utf8(out.stdout).unwrap();
        assert_eq!(svg.matches("<circle").count(), points, "{args:?}");
        assert!(
            svg_texts(&svg).iter().any(|t| t.contains(title)),
            "{args:?}"
        );
    }
}

#[test]
fn the_heatmap_names_the_real_dimensions_and_has_a_colour_scale() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("h.svg");
    let out = genmat(&[
        "plot",
        "--sobol",
        "--dims",
        "3,8,10,18",
        "--m",
        "12",
        "--t-heatmap",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(&p).unwrap();
    let texts = svg_texts(&svg);
    for d in ["3", "8", "10", "18"] {
        assert!(
            texts.iter().filter(|t| *t == d).count() >= 2,
            "tick {d} on both axes: {texts:?}"
        );
    }
    assert!(
        texts.iter().any(|t| t.contains("diagonal")),
        "the diagonal is explained"
    );
    assert!(texts.iter().any(|t| t == "dimension i") && texts.iter().any(|t| t == "dimension j"));
    assert!(
        texts.iter().any(|t| t.starts_with("t = ")),
        "colour bar labels"
    );
    // Names from a spec label the ticks.
    let dir2 = tempfile::tempdir().unwrap();
    let m = dir2.path().join("d.json");
    assert!(
        genmat(&["solve", "--quiet", "-o", m.to_str().unwrap()])
            .status
            .success()
    );
    let out = genmat(&[
        "plot",
        m.to_str().unwrap(),
        "--t-heatmap",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let texts = svg_texts(&std::fs::read_to_string(&p).unwrap());
    assert!(texts.iter().any(|t| t == "4 (time)"), "{texts:?}");
    // Under the x axis: the number at the tick, the name below it.
    for name in ["pixel_x", "lens_v", "time", "bsdf_v"] {
        assert!(texts.iter().any(|t| t == name), "x name {name}: {texts:?}");
    }
    // 64 and 256 dimensions draw; cell values only where they fit.
    for (dims, values) in [("0-63", false), ("0-255", false), ("0-15", true)] {
        let out = genmat(&[
            "plot",
            "--sobol",
            "--dims",
            dims,
            "--m",
            "10",
            "--t-heatmap",
            "-o",
            p.to_str().unwrap(),
        ]);
        assert!(out.status.success(), "{dims}: {}", stderr(&out));
        let svg = std::fs::read_to_string(&p).unwrap();
        let white_text = svg.matches("fill=\"#FFFFFF\"").count();
        assert_eq!(white_text > 100, values, "{dims}");
    }
}

#[test]
fn the_projection_plot_names_its_dimensions_and_gives_t() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.svg");
    let out = genmat(&[
        "plot",
        "--sobol",
        "--dims",
        "3,8",
        "--m",
        "8",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let texts = svg_texts(&std::fs::read_to_string(&p).unwrap());
    let title = texts
        .iter()
        .find(|t| t.starts_with("dims "))
        .expect("a title");
    assert!(title.starts_with("dims 3 x 8:"), "{title}");
    let t = genmat::verify::t_value(
        &genmat::DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &[3, 8], 8, 32).unwrap(),
        &[0, 1],
    )
    .unwrap();
    assert!(title.ends_with(&format!("t = {t}")), "{title}");
    assert!(
        texts.iter().any(|t| t == "dimension 3") && texts.iter().any(|t| t == "dimension 8"),
        "{texts:?}"
    );
    assert!(
        texts
            .iter()
            .any(|t| t.starts_with("grid: elementary intervals of shape (4, 4)"))
    );
    // PNG is refused, never SVG under a .png name.
    let png = dir.path().join("p.png");
    let out = genmat(&[
        "plot",
        "--sobol",
        "--dims",
        "3,8",
        "--m",
        "8",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
    assert!(stderr(&out).contains("SVG"), "{}", stderr(&out));
    assert!(!png.exists());
}

#[test]
fn plot_draws_every_point_and_the_grid_of_the_shape() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("p.svg");
    for (args, points, lines) in [
        (
            vec!["--sobol", "--dims", "0,1", "--m", "8", "--shape", "3,5"],
            256,
            7 + 31,
        ),
        (vec!["--sobol", "--dims", "3,9", "--m", "6"], 64, 7 + 7),
    ] {
        let mut a = vec!["plot"];
        a.extend(args.iter());
        a.extend(["-o", p.to_str().unwrap()]);
        let out = genmat(&a);
        assert!(out.status.success(), "{}", stderr(&out));
        let svg = std::fs::read_to_string(&p).unwrap();
        assert_eq!(svg.matches("<circle").count(), points);
        let grid = genmat::eval::plot::GRID_COLOUR;
        let colour = format!("#{:02X}{:02X}{:02X}", grid.0, grid.1, grid.2);
        assert_eq!(svg.matches(&colour).count(), lines);
    }
    // Base 3 through a file.
    let f = dir.path().join("faure.json");
    let net = genmat::DigitalNet::faure(genmat::Field::new(3).unwrap(), 3, 4).unwrap();
    let mut buf = Vec::new();
    genmat::formats::write_net(
        &net,
        genmat::formats::Format::Json,
        &Default::default(),
        &mut buf,
    )
    .unwrap();
    std::fs::write(&f, buf).unwrap();
    let out = genmat(&[
        "plot",
        f.to_str().unwrap(),
        "--dims",
        "1,2",
        "--shape",
        "1,3",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(&p).unwrap();
    assert_eq!(svg.matches("<circle").count(), 81);
    assert_eq!(svg.matches("#C81E1E").count(), 2 + 26);
    // The heatmap: one cell per pair, the t-values written.
    let out = genmat(&[
        "plot",
        "--sobol",
        "--dims",
        "0-5",
        "--m",
        "10",
        "--t-heatmap",
        "-o",
        p.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let svg = std::fs::read_to_string(&p).unwrap();
    // 36 cells, the background, and one colour-bar swatch per t value with
    // its label.
    let swatches = svg_texts(&svg)
        .iter()
        .filter(|t| t.starts_with("t = "))
        .count();
    assert!(swatches >= 2, "no colour bar");
    assert_eq!(svg.matches("<rect").count(), 36 + 1 + swatches);
    // Three dimensions for a projection plot: exit 2.
    let out = genmat(&["plot", "--sobol", "--dims", "0-2", "--m", "4"]);
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn the_scene_reads_the_dimensions_a_spec_gives_it_for_every_sampler() {
    use genmat::eval::samplers::NetSampler;
    use genmat::eval::{Scene, SceneDims};
    use genmat::points::Randomization;
    // The same point laid out two ways gives the same value.
    let layout = SceneDims {
        at: [9, 0, 4, 2, 7, 1, 5],
        of: 10,
    };
    let scene = Scene::reading(layout).unwrap();
    let plain = Scene::default();
    for k in 0..200u64 {
        let x: Vec<f64> = (0..7)
            .map(|i| ((k * 7 + i) as f64 * 0.618_034) % 1.0)
            .collect();
        let mut p = vec![0.5; 10];
        for (i, &at) in layout.at.iter().enumerate() {
            p[at] = x[i];
        }
        assert_eq!(scene.eval(&p), plain.eval(&x));
    }
    assert_eq!(scene.dims(), 10);
    // A layout out of range or with a repeat is an error naming the slot.
    let bad = Scene::reading(SceneDims {
        at: [0, 1, 2, 3, 4, 5, 5],
        of: 7,
    });
    assert!(bad.err().unwrap().to_string().contains("light_v"));
    assert!(
        Scene::reading(SceneDims {
            at: [0, 1, 2, 3, 4, 5, 7],
            of: 7
        })
        .is_err()
    );
    // A study with that layout on a net gives the errors of the plain scene
    // on the net's selected dimensions (no randomization: exact equality).
    let net = genmat::DigitalNet::sobol(
        genmat::JoeKuoTable::embedded(),
        &(0..10).collect::<Vec<_>>(),
        12,
        32,
    )
    .unwrap();
    let picked = net.select_dims(&layout.at).unwrap();
    let run = |net: genmat::DigitalNet, scene: SceneDims| {
        let s: Vec<Box<dyn genmat::eval::Sampler>> = vec![Box::new(NetSampler::randomized(
            "n",
            net,
            Randomization::None,
        ))];
        let st = Study {
            integrands: vec![genmat::eval::IntegrandKind::Scene],
            dims: vec![2],
            log2_n: 4..=10,
            replicates: 1,
            seed: 4,
            scene,
        };
        run_study(&s, &st, &|_| {}).unwrap()
    };
    let a = run(net, layout);
    let b = run(picked, SceneDims::default());
    assert_eq!(a.len(), b.len());
    for (a, b) in a.iter().zip(&b) {
        assert_eq!((a.dims, b.dims), (10, 7));
        assert_eq!(a.rmse, b.rmse, "N = {}", a.n);
    }
}

#[test]
fn report_runs_a_net_against_sobol_on_the_scene_of_a_spec() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("net.json");
    let out = genmat(&[
        "export",
        "--sobol",
        "--dims",
        "0-12",
        "--m",
        "10",
        "--to",
        "json",
        "-o",
        net.to_str().unwrap(),
    ]);
    assert!(out.status.success());
    let spec = concat!(env!("CARGO_MANIFEST_DIR"), "/constraints/pathtracer.toml");
    let cfg = dir.path().join("scene.toml");
    std::fs::write(
        &cfg,
        format!(
            "samplers = [\"sobol\", \"sobol-owen\"]\nmatrices = [\"net.json\"]\n\
             randomize = [\"none\"]\nintegrands = [\"scene\"]\nmax_log2_n = 10\n\
             replicates = 2\nscene_spec = {spec:?}\n"
        ),
    )
    .unwrap();
    let res = dir.path().join("res");
    let out = genmat(&["report", cfg.to_str().unwrap(), "-o", res.to_str().unwrap()]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(stdout.contains("relative RMSE at N = 1024"), "{stdout}");
    let csv = std::fs::read_to_string(res.join("results.csv")).unwrap();
    // The spec has 13 dimensions; the scene reads 7 of them by name, and the
    // unrandomized net is the same Sobol' points as `sobol`.
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 3 * 7);
    assert!(rows.iter().all(|r| r.split(',').nth(2) == Some("13")));
    let rmse = |s: &str| -> Vec<String> {
        rows.iter()
            .filter(|r| r.starts_with(&format!("{s},")))
            .map(|r| r.split(',').nth(4).unwrap().to_string())
            .collect()
    };
    assert_eq!(rmse("sobol"), rmse("net-none"));
    // A spec without one of the scene's names is refused, naming it.
    let lacking = dir.path().join("lacking.toml");
    std::fs::write(
        &lacking,
        "base = 2\nm = 4\ndims = [\"pixel_x\", \"pixel_y\", \"lens_u\", \"lens_v\", \"light_u\", \"light_v\", \"x\"]\n",
    )
    .unwrap();
    std::fs::write(
        &cfg,
        format!(
            "integrands = [\"scene\"]\nscene_spec = {:?}\n",
            lacking.to_str().unwrap()
        ),
    )
    .unwrap();
    let out = genmat(&["report", cfg.to_str().unwrap(), "-o", res.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("no dimension named `time`"), "{err}");
}

/// How many of `pts` (rows of `dims` coordinates) fall in each box of `a`
/// x `b` dyadic strips of dims `x` and `y`, counted directly.
fn box_counts(pts: &[f64], dims: usize, x: usize, y: usize, a: u32, b: u32) -> Vec<usize> {
    let mut c = vec![0usize; 1 << (a + b)];
    for p in pts.chunks_exact(dims) {
        let i = (p[x] * f64::from(1u32 << a)) as usize;
        let j = (p[y] * f64::from(1u32 << b)) as usize;
        c[(i << b) | j] += 1;
    }
    c
}

/// With a scene spec, the padded sampler pairs the 2D samples by the
/// spec's names: a 1D time between the lens and the light leaves the
/// light pair at dimensions 5 and 6 one (0,m,2)-net, counted box by box,
/// and the report says the pairing.
#[test]
fn padded_sobol_pairs_by_the_scene_specs_names() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("scene.toml"),
        "m = 10\ndims = [\"pixel_x\", \"pixel_y\", \"lens_u\", \"lens_v\", \"time\", \"light1_u\", \"light1_v\"]\n",
    )
    .unwrap();
    let study = dir.path().join("study.toml");
    std::fs::write(
        &study,
        "samplers = [\"padded-sobol-owen\"]\nintegrands = [\"scene\"]\nscene_spec = \"scene.toml\"\n",
    )
    .unwrap();
    let planned = genmat::eval::read_study(Some(&study), true).unwrap();
    assert_eq!(
        planned.notes,
        vec![
            "padded-sobol-owen samples by the scene spec's names: (pixel_x, pixel_y) (lens_u, lens_v) (time) (light1_u, light1_v)"
                .to_string()
        ]
    );
    let m = 9u32;
    let mut pts = Vec::new();
    planned.samplers[0].fill(1 << m, 7, 3, &mut pts).unwrap();
    for (x, y) in [(0, 1), (2, 3), (5, 6)] {
        for a in 0..=m {
            let c = box_counts(&pts, 7, x, y, a, m - a);
            assert!(
                c.iter().all(|&n| n == 1),
                "dims {x}, {y}, shape {a} x {}",
                m - a
            );
        }
    }
    assert!(box_counts(&pts, 7, 4, 4, m, 0).iter().all(|&n| n == 1));
    // Positionally, (4, 5) would be the pair and (5, 6) two samples.
    let positional = sampler("padded-sobol-owen").unwrap();
    positional.fill(1 << m, 7, 3, &mut pts).unwrap();
    assert!(box_counts(&pts, 7, 5, 6, 4, 5).iter().any(|&n| n != 1));
    let out = genmat(&[
        "report",
        study.to_str().unwrap(),
        "--quick",
        "-o",
        dir.path().join("r").to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("(time) (light1_u, light1_v)"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn padded_sobol_gives_every_pair_its_own_scrambled_0_2_net() {
    // 2^9 points in 5 dimensions: pairs (0, 1) and (2, 3) each a
    // (0,9,2)-net, counted box by box for every shape; dimension 4 alone
    // one point per 1/2^9 strip.
    let (m, dims) = (9u32, 5);
    let s = sampler("padded-sobol-owen").unwrap();
    let mut pts = Vec::new();
    s.fill(1 << m, dims, 7, &mut pts).unwrap();
    assert!(pts.iter().all(|x| (0.0..1.0).contains(x)));
    for (x, y) in [(0, 1), (2, 3)] {
        for a in 0..=m {
            let c = box_counts(&pts, dims, x, y, a, m - a);
            assert!(
                c.iter().all(|&n| n == 1),
                "dims {x}, {y}, shape {a} x {}",
                m - a
            );
        }
    }
    let c = box_counts(&pts, dims, 4, 4, m, 0);
    assert!(c.iter().all(|&n| n == 1));
    // Different pairs are independent: without a permutation of their own
    // dims 0 and 2 would be two scrambles of one van der Corput sequence,
    // their first digits equal or opposite in every point, so two
    // quadrants would be empty. Independent, each holds about n / 4
    // (binomial: 128 +- 11).
    let c = box_counts(&pts, dims, 0, 2, 1, 1);
    assert!(c.iter().all(|&n| (96..=160).contains(&n)), "{c:?}");
    // Replicates differ.
    let mut other = Vec::new();
    s.fill(1 << m, dims, 8, &mut other).unwrap();
    assert_ne!(pts, other);
}

/// A sampler that says it is deterministic gives the same points on every
/// replicate and every other built-in one does not (each filled twice and
/// compared, so the flag is checked against what the sampler does); the
/// study's plots mark the deterministic curves.
#[test]
fn deterministic_samplers_are_the_ones_that_repeat_and_plots_mark_them() {
    use genmat::eval::{Row, SAMPLERS, plot::report_plots, sampler};
    let mut marked = 0;
    for name in SAMPLERS {
        let s = sampler(name).unwrap();
        let (mut a, mut b) = (Vec::new(), Vec::new());
        s.fill(64, 4, 1, &mut a).unwrap();
        s.fill(64, 4, 2, &mut b).unwrap();
        assert_eq!(s.deterministic(), a == b, "{name}");
        marked += usize::from(s.deterministic());
    }
    assert_eq!(marked, 1, "only unscrambled Sobol' repeats");
    let row = |sampler: &str, n: usize, deterministic: bool| Row {
        sampler: sampler.into(),
        integrand: "gaussian".into(),
        dims: 4,
        n,
        rmse: 1.0 / n as f64,
        rel_rmse: 1.0 / n as f64,
        seconds: n as f64 * 1e-6,
        gen_seconds: n as f64 * 5e-7,
        eval_seconds: n as f64 * 5e-7,
        replicates: 4,
        deterministic,
    };
    let rows: Vec<Row> = [16, 64, 256]
        .into_iter()
        .flat_map(|n| [row("sobol", n, true), row("sobol-owen", n, false)])
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let written = report_plots(&rows, dir.path()).unwrap();
    assert_eq!(written.len(), 2);
    for p in written {
        let svg = std::fs::read_to_string(&p).unwrap();
        assert!(
            svg.contains("sobol (deterministic: one estimate"),
            "{}",
            p.display()
        );
        assert!(
            !svg.contains("sobol-owen (deterministic"),
            "{}",
            p.display()
        );
    }
}

/// The projection plot marks the boxes that hold the wrong number of
/// points, red for fewer and blue for more, and says how many: checked
/// against a count of `genmat points`' output per box. Sobol' dims 3 and 9
/// at 2^6 points have t = 1: shape (1, 5) puts 0 or 2 points in every box,
/// shape (3, 3) one in each.
#[test]
fn the_projection_plot_marks_the_boxes_with_the_wrong_count() {
    let out = genmat(&["points", "--sobol", "--dims", "3,9", "-n", "64"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let pts: Vec<(f64, f64)> = stdout(&out)
        .lines()
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect();
    let dir = tempfile::tempdir().unwrap();
    for (d1, d2) in [(1u32, 5u32), (3, 3)] {
        let (nx, ny) = (1usize << d1, 1usize << d2);
        let mut count = vec![0; nx * ny];
        for &(x, y) in &pts {
            count[(y * ny as f64) as usize * nx + (x * nx as f64) as usize] += 1;
        }
        let fewer = count.iter().filter(|&&c| c < 1).count();
        let more = count.iter().filter(|&&c| c > 1).count();
        let p = dir.path().join(format!("p{d1}.svg"));
        let shape = format!("{d1},{d2}");
        let o = genmat(&[
            "plot",
            "--sobol",
            "--dims",
            "3,9",
            "--m",
            "6",
            "--shape",
            &shape,
            "-o",
            p.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        let svg = std::fs::read_to_string(&p).unwrap();
        // plotters writes a fill as #RRGGBB with an opacity.
        let red = svg.matches("fill=\"#FF0000\"").count();
        let blue = svg.matches("fill=\"#0000FF\"").count();
        assert_eq!((red, blue), (fewer, more), "shape ({d1}, {d2})");
        let caption = svg_texts(&svg)
            .into_iter()
            .find(|t| t.starts_with("grid:"))
            .unwrap();
        if fewer + more == 0 {
            assert!(
                caption.contains("every box holds exactly that"),
                "{caption}"
            );
        } else {
            assert!(
                caption.contains(&format!(
                    "{} boxes do not (red: fewer, blue: more)",
                    fewer + more
                )),
                "{caption}"
            );
        }
    }
}
