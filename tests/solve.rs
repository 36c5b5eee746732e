//! `genmat solve`: bundled specs solve and verify, results are checked by
//! oracles that share no code with the solver, impossible requests are
//! named as impossible, bad specs are exit 2 with a line.

mod util;

use std::path::Path;

use genmat::solve::{SolveOptions, solve};
use genmat::spec::parse_spec;
use genmat::verify::brute;
use genmat::{DigitalNet, Error};
use util::*;

/// The net `solve` gives `spec` on `threads` threads (default options).
fn net_on_threads(spec: &genmat::spec::Spec, threads: usize) -> DigitalNet {
    let options = SolveOptions {
        threads: Some(threads),
        ..Default::default()
    };
    solve(spec, &options, &|_| {}).unwrap().net
}

fn spec_path(rel: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("constraints")
        .join(rel)
        .to_str()
        .unwrap()
        .to_string()
}

fn solve_file(rel: &str) -> Result<genmat::solve::Solution, Error> {
    let path = spec_path(rel);
    let spec = parse_spec(&std::fs::read_to_string(&path).unwrap(), &path)?;
    solve(&spec, &SolveOptions::default(), &|_| {})
}

/// Every condition, hard and soft, every shape filter, checked at every
/// prefix size by oracles that share no code with the solver or the spec
/// checker: counting points per elementary interval up to 2^16 points
/// (and about 1e8 point-shape visits), and past that the rank criterion
/// written out in this file ([`rank_fair`]).
/// Hard conditions must hold; soft ones must have earned what the solver's
/// report says (which the independent checker computed). No prefix is
/// skipped.
fn brute_check(
    net: &DigitalNet,
    spec: &genmat::spec::Spec,
    report: &genmat::verify::spec_check::SpecReport,
) {
    for (c, r) in spec.conditions().iter().zip(&report.conditions) {
        let b = net.base() as u128;
        // Counting costs (points x shapes); keep each check under ~1e8.
        let shapes = c.shape_count_bound();
        let to = (c.from..=c.to)
            .take_while(|&k| b.pow(k as u32) <= 1 << 16)
            .take_while(|&k| b.pow(k as u32) as f64 * shapes <= 1e8)
            .last();
        // (k, fair shapes, shapes) at every prefix reached.
        let mut per_k: Vec<(usize, usize, usize)> = match to {
            Some(to) => brute::condition_by_counting_at_t(net, &c.dims, c.t, c.from, to, c.shapes)
                .unwrap()
                .iter()
                .map(|p| (p.k, p.fair, p.shapes))
                .collect(),
            None => Vec::new(),
        };
        let first_uncounted = to.map_or(c.from, |t| t + 1);
        assert_eq!(
            per_k.len(),
            first_uncounted - c.from,
            "{}: every prefix counted",
            c.name
        );
        for k in first_uncounted..=c.to {
            let (fair, total) = rank_fair(net, &c.dims, k, c.t, &|d| c.allows(d));
            per_k.push((k, fair, total));
        }
        if c.is_hard() {
            for &(k, fair, total) in &per_k {
                assert_eq!(
                    fair, total,
                    "{}: {fair} of {total} shapes fair at k = {k}",
                    c.name
                );
            }
        } else if per_k.len() == c.to + 1 - c.from {
            let fr: Vec<f64> = per_k
                .iter()
                .filter(|p| p.2 > 0)
                .map(|p| p.1 as f64 / p.2 as f64)
                .collect();
            let w = c.weight.unwrap();
            let earned = if fr.is_empty() {
                w
            } else {
                w * fr.iter().sum::<f64>() / fr.len() as f64
            };
            assert!(
                (earned - r.earned.unwrap()).abs() < 1e-9,
                "{}: counted {earned}, reported {:?}",
                c.name,
                r.earned
            );
        }
    }
}

/// The rank criterion from its definition at prefix size k for quality
/// t: of the shapes of k − t digits over `dims` that `keep` keeps,
/// how many are
/// fair — the first d_j rows of each C_j on the first k columns linearly
/// independent over GF(b) (Gaussian elimination written here, sharing no
/// code with genmat) — and how many there are.
fn rank_fair(
    net: &DigitalNet,
    dims: &[usize],
    k: usize,
    t: usize,
    keep: &dyn Fn(&[usize]) -> bool,
) -> (usize, usize) {
    fn shapes(left: usize, parts: usize, cur: &mut Vec<usize>, out: &mut Vec<Vec<usize>>) {
        if parts == 1 {
            cur.push(left);
            out.push(cur.clone());
            cur.pop();
            return;
        }
        for d in 0..=left {
            cur.push(d);
            shapes(left - d, parts - 1, cur, out);
            cur.pop();
        }
    }
    let mut all = Vec::new();
    shapes(k - t.min(k), dims.len(), &mut Vec::new(), &mut all);
    let kept: Vec<&Vec<usize>> = all.iter().filter(|d| keep(d)).collect();
    let b = u64::from(net.base());
    let fair = kept
        .iter()
        .filter(|shape| {
            let mut rows: Vec<Vec<u64>> = Vec::new();
            for (&dim, &d) in dims.iter().zip(shape.iter()) {
                let c = net.matrix(dim);
                if d > c.n_rows() {
                    return false;
                }
                rows.extend((0..d).map(|i| (0..k).map(|col| u64::from(c.get(i, col))).collect()));
            }
            independent(rows, b)
        })
        .count();
    (fair, kept.len())
}

/// Whether rows of digits are linearly independent over GF(b), b prime:
/// elimination row by row, each row reduced by the pivots before it.
fn independent(rows: Vec<Vec<u64>>, b: u64) -> bool {
    let inverse = |x: u64| (1..b).find(|y| x * y % b == 1).expect("b is prime");
    // (pivot column, row scaled to 1 there).
    let mut pivots: Vec<(usize, Vec<u64>)> = Vec::new();
    for mut r in rows {
        for (p, row) in &pivots {
            let f = r[*p];
            if f != 0 {
                for (x, y) in r.iter_mut().zip(row) {
                    *x = (*x + (b - f) * y) % b;
                }
            }
        }
        let Some(p) = r.iter().position(|&x| x != 0) else {
            return false;
        };
        let inv = inverse(r[p]);
        r.iter_mut().for_each(|x| *x = *x * inv % b);
        pivots.push((p, r));
    }
    true
}

/// Limits follow cost, not counts: a soft condition is counted as a
/// stream, so nine dimensions over every prefix of m = 16 (about 2.0e6
/// compositions, refused by a count before) solve, and the time limit
/// holds; a hard condition is refused for the memory its rank conditions
/// would take, a soft one for the time its counting would take.
#[test]
fn a_nine_dimension_soft_condition_is_not_refused_by_a_count() {
    let text =
        "m = 16\ndims = 9\n[[net]]\ndims = \"all\"\nshapes = { max_unbalance = 2 }\nweight = 1\n";
    let spec = parse_spec(text, "soft9.toml").unwrap();
    let opts = SolveOptions {
        time_limit: Some(std::time::Duration::from_secs(1)),
        ..SolveOptions::default()
    };
    let sol = solve(&spec, &opts, &|_| {}).unwrap();
    let earned = sol.report.conditions[0].earned.unwrap();
    assert!(earned > 0.0 && earned <= 1.0, "{earned}");
    brute_check(&sol.net, &spec, &sol.report);
    for (text, words) in [
        (
            "m = 24\ndims = 12\n[[net]]\ndims = \"all\"\nt = 3\n",
            "GiB of rank conditions",
        ),
        (
            "m = 24\ndims = 12\n[[net]]\ndims = \"all\"\nt = 3\nweight = 1\n",
            "soft shapes",
        ),
    ] {
        let e = parse_spec(text, "big.toml").unwrap_err().to_string();
        assert!(e.contains("line 3") && e.contains(words), "{e}");
    }
}

#[test]
fn the_rank_oracle_tells_fair_shapes_from_unfair_ones() {
    // Sobol' dimensions 0 and 1 are a (0,2)-sequence: every shape of every
    // prefix is fair; a dimension paired with itself keeps only the shapes
    // that take all digits from one side.
    let sobol = DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &[0, 1], 24, 24).unwrap();
    for k in [1, 7, 24] {
        assert_eq!(rank_fair(&sobol, &[0, 1], k, 0, &|_| true), (k + 1, k + 1));
        assert_eq!(rank_fair(&sobol, &[0, 0], k, 0, &|_| true), (2, k + 1));
        // At t = k - 1 only k - (k - 1) = 1 digit: both one-digit shapes fair.
        assert_eq!(rank_fair(&sobol, &[0, 0], k, k - 1, &|_| true), (2, 2));
    }
    // Faure in base 5 with 5 dimensions is a (0,m,5)-net at every prefix.
    let faure = DigitalNet::faure(genmat::Field::new(5).unwrap(), 5, 6).unwrap();
    assert_eq!(
        rank_fair(&faure, &[0, 1, 2, 3, 4], 6, 0, &|_| true),
        (210, 210)
    );
    // The same dimension twice repeats its row 0: the shape (1, 2) is unfair.
    assert_eq!(rank_fair(&faure, &[1, 1], 3, 0, &|d| d[0] == 1), (0, 1));
}

#[test]
fn every_bundled_spec_solves_and_verifies() {
    let mut files: Vec<String> = vec![
        "default.toml".into(),
        "pathtracer.toml".into(),
        "base3_texture.toml".into(),
    ];
    for entry in std::fs::read_dir(spec_path("matbuilder")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        if (name.ends_with(".txt") || name.ends_with(".toml"))
            && !name.starts_with("optimal_control")
        {
            files.push(format!("matbuilder/{name}"));
        }
    }
    assert_eq!(files.len(), 3 + 24);
    for f in &files {
        let sol = solve_file(f).unwrap_or_else(|e| panic!("{f}: {e}"));
        let path = spec_path(f);
        let spec = parse_spec(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
        let soft: Vec<_> = sol.report.conditions.iter().filter(|c| !c.hard).collect();
        if !soft.is_empty() {
            assert!(
                soft.iter().any(|c| c.earned.unwrap() > 0.0),
                "{f}: soft conditions earned nothing"
            );
        }
        brute_check(&sol.net, &spec, &sol.report);
    }
}

#[test]
fn twins_say_what_their_profiles_say() {
    for entry in std::fs::read_dir(spec_path("matbuilder")).unwrap() {
        let name = entry.unwrap().file_name().to_string_lossy().into_owned();
        let Some(stem) = name.strip_suffix(".txt") else {
            continue;
        };
        let read = |ext: &str| {
            let p = spec_path(&format!("matbuilder/{stem}.{ext}"));
            parse_spec(&std::fs::read_to_string(&p).unwrap(), &p).unwrap()
        };
        let (a, b) = (read("txt"), read("toml"));
        assert_eq!(
            (a.field(), a.m(), a.n_dims()),
            (b.field(), b.m(), b.n_dims()),
            "{stem}"
        );
        assert_eq!(a.conditions().len(), b.conditions().len(), "{stem}");
        for (x, y) in a.conditions().iter().zip(b.conditions()) {
            assert_eq!(
                (&x.name, &x.dims, x.t, x.from, x.to, x.shapes, x.weight),
                (&y.name, &y.dims, y.t, y.from, y.to, y.shapes, y.weight),
                "{stem}"
            );
        }
    }
}

#[test]
fn the_shipped_profiles_are_matbuilder_s_own_files() {
    // SHA-256 of the 13 profiles in MatBuilder's `profiles/` folder.
    let published = [
        (
            "cascaded",
            "7124aad449089abd5bfe1363fe20d5c46f2d43d196fe5306f83364f1b392e7dd",
        ),
        (
            "generic_OA",
            "49515ea1a8dc75f156c15d986d52f71e2509fda73ec77800192c81bc2c38d558",
        ),
        (
            "generic_mixed",
            "7b310df547ab393f6500c212c0dc19a473a6ffce0d597493715e9ecaaf20ff50",
        ),
        (
            "generic_net",
            "4253ebd801c85a2e01ef5549c834b7a222d07a99e2707d138350dcc64d9a07fd",
        ),
        (
            "generic_netFullu6",
            "6bec73c0e8cc85b147fd3e676c2f84ad8296c06fd5ee31a532cce6b875e25cd8",
        ),
        (
            "generic_projLDS",
            "a84fc29329f4a8d1af15958b85cc83cd2546cf5bf680205d07268e12edef6f20",
        ),
        (
            "optimal_control",
            "2afc00a57b4d4024fdbbf953b3eeb14b4e7c14ce69ef95375f820e6fed21654a",
        ),
        (
            "rendering",
            "a1fc2ede0dfa6fcd4364e0415eebf6a3fb49665160ddee975a49c27a8c8c1522",
        ),
        (
            "rendering_u",
            "7cdf1842d9ca27cbac9a7692a10096d5eecdef63b4fd3ec9c6f3a7c7ff43c2df",
        ),
        (
            "texture",
            "dfa9e3ab8ba4fc781bf992dda7ac02cce9890e3ff990f01072afb4f7c35e91a2",
        ),
        (
            "texture4d",
            "7123417d92e78a883dd52f097e548010d5bb6a42859e04f2927b2a339e7ea6d1",
        ),
        (
            "textureCasc",
            "af54af7c0d051d18be132073382ed30184379936d2bd7920eaae6a8f11960209",
        ),
        (
            "textureEnglish",
            "2163bc568c00f068e15fe3c0a0211272543a03d7070ac2895629a24211fd6370",
        ),
    ];
    let shipped: Vec<String> = std::fs::read_dir(spec_path("matbuilder"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".txt"))
        .collect();
    assert_eq!(shipped.len(), published.len(), "{shipped:?}");
    for (name, sum) in published {
        let path = spec_path(&format!("matbuilder/{name}.txt"));
        assert_eq!(sha256_hex(Path::new(&path)), sum, "{name}");
    }
}

#[test]
fn random_small_specs_are_checked_by_the_counting_oracle() {
    let mut x = 0x1234_5678_9abc_def1u64;
    let mut next = |n: u64| {
        x ^= x << 13;
        x ^= x >> 7;
        x ^= x << 17;
        x % n
    };
    for case in 0..24 {
        let (base, m) = [(2u64, 10u64), (3, 6), (5, 4)][case % 3];
        let s = 2 + next(4) as usize;
        let mut text = format!("base = {base}\nm = {m}\ndims = {s}\nseed = {case}\n");
        for _ in 0..1 + next(3) {
            let q = 2 + next(2.min(s as u64 - 1)) as usize;
            let mut dims: Vec<usize> = (0..s).collect();
            for i in (1..dims.len()).rev() {
                dims.swap(i, next(i as u64 + 1) as usize);
            }
            dims.truncate(q);
            // t = 0 pairs; triples get t = 1 in base 2 (a (0,3) triple needs b >= 3).
            let t = if q == 3 && base == 2 { 1 } else { 0 };
            text += &format!(
                "[[net]]\ndims = {dims:?}\nt = {t}\nfrom = {}\n",
                1 + next(2)
            );
        }
        let spec = parse_spec(&text, "random").unwrap();
        let sol = solve(&spec, &SolveOptions::default(), &|_| {})
            .unwrap_or_else(|e| panic!("{text}\n{e}"));
        brute_check(&sol.net, &spec, &sol.report);
    }
}

#[test]
fn a_final_size_net_with_b_plus_one_dimensions_solves_by_propagation() {
    // (0, 10, 3)-net in base 2 at the final size only: s = b + 1.
    let text = "base = 2\nm = 10\ndims = 3\n[[net]]\ndims = [0, 1, 2]\nfrom = 10\n";
    let spec = parse_spec(text, "hammersley").unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    assert_eq!(brute::t_value(&sol.net, &[0, 1, 2]).unwrap(), 0);
}

#[test]
fn fixed_dimensions_are_kept() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("f.toml");
    std::fs::write(
        &p,
        "base = 2\nm = 12\ndims = [\"a\", \"b\", \"c\"]\n[[fixed]]\ndim = \"a\"\nmatrix = \"sobol:1\"\n\
         [[fixed]]\ndim = \"c\"\nmatrix = \"identity\"\n[[net]]\ndims = [\"a\", \"b\"]\n[[net]]\ndims = [\"a\", \"c\"]\n",
    )
    .unwrap();
    let spec = parse_spec(&std::fs::read_to_string(&p).unwrap(), p.to_str().unwrap()).unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    let sobol = genmat::JoeKuoTable::embedded().matrix(1, 12, 12).unwrap();
    assert_eq!(sol.net.matrix(0), &sobol);
    assert_eq!(
        sol.net.matrix(2),
        &genmat::GenMatrix::identity(genmat::Field::BINARY, 12, 12).unwrap()
    );
    brute_check(&sol.net, &spec, &sol.report);
    // b in a (0,2) pair with both Pascal (sobol:1) and the identity: its
    // first row (1, x) must differ from (1, 1) and (1, 0) — impossible, and
    // the exhaustive search says so.
    let text = std::fs::read_to_string(&p)
        .unwrap()
        .replace("dims = [\"a\", \"c\"]", "dims = [\"b\", \"c\"]");
    let spec = parse_spec(&text, "pigeon").unwrap();
    match solve(&spec, &SolveOptions::default(), &|_| {}) {
        Err(Error::Infeasible {
            reason,
            column,
            conditions,
        }) => {
            assert!(reason.contains("column 1"), "{reason}");
            assert_eq!(column, Some(1));
            assert!(!conditions.is_empty());
        }
        other => panic!("expected a proof, got {:?}", other.map(|s| s.stats)),
    }
}

#[test]
fn impossible_requests_are_exit_3_naming_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let cases: Vec<(String, &str)> = vec![
        (
            spec_path("matbuilder/optimal_control.txt"),
            "from 3 to 5 stratified 0 1 2 3",
        ),
        (spec_path("matbuilder/optimal_control.toml"), "column 2"),
        (
            "base = 2\nm = 8\ndims = 3\n[[net]]\ndims = [0, 1, 2]\n".into(),
            "pigeonhole",
        ),
        (
            "base = 3\nm = 6\ndims = 5\n[[net]]\ndims = \"all\"\nfrom = 6\n".into(),
            "needs s <= b + 1",
        ),
    ];
    for (i, (spec, words)) in cases.iter().enumerate() {
        let path = if spec.contains('\n') {
            let p = dir.path().join(format!("s{i}.toml"));
            std::fs::write(&p, spec).unwrap();
            p.to_str().unwrap().to_string()
        } else {
            spec.clone()
        };
        let out_path = dir.path().join("out.json");
        let start = std::time::Instant::now();
        let out = genmat(&["solve", &path, "-o", out_path.to_str().unwrap(), "--quiet"]);
        assert_eq!(out.status.code(), Some(3), "{path}: {}", stderr(&out));
        assert!(stderr(&out).contains(words), "{path}: {}", stderr(&out));
        assert!(start.elapsed().as_secs() < 10, "{path}: slow proof");
        assert!(!out_path.exists());
    }
}

#[test]
fn a_time_limit_is_exit_4_naming_what_blocked() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("hard.toml");
    // A t = 1 triple in base 2 with no (0,2) pair to guide it, at m = 24,
    // over dimensions whose own Joe–Kuo matrices do not meet it (t = 4),
    // so that Sobol' cannot stand in for the block (Sobol's 0, 1, 2 do:
    // a_hard_block_that_sobol_meets_takes_sobol).
    std::fs::write(
        &p,
        "base = 2\nm = 24\ndims = 5\n[[net]]\ndims = [2, 3, 4]\nt = 1\n",
    )
    .unwrap();
    let out_path = dir.path().join("out.json");
    let out = genmat(&[
        "solve",
        p.to_str().unwrap(),
        "--time-limit",
        "1",
        "-o",
        out_path.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    let err = stderr(&out);
    assert!(
        err.contains("time limit reached") && err.contains("restarts"),
        "{err}"
    );
    assert!(
        err.contains("`net 2 3 4 (line 4)`, projection (2, 3, 4): t <= 1 at k = 2..24 (")
            && err.contains(" dead ends) blocked"),
        "{err}"
    );
    assert!(!out_path.exists());
}

/// A group line's conditions share its line and name: exit 4 names the
/// ones that blocked most by their projection (dimension names) too.
#[test]
fn a_time_limit_names_the_blocking_projection_of_a_group() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("triples.toml");
    let names = ["a", "b", "c", "d", "e", "f", "g", "h"];
    std::fs::write(
        &p,
        format!(
            "m = 12\ndims = {names:?}\n[[net]]\nname = \"triples\"\ndims = \"all-triples\"\nt = 2\n"
        ),
    )
    .unwrap();
    let out = genmat(&[
        "solve",
        p.to_str().unwrap(),
        "--time-limit",
        "1",
        "-o",
        "/dev/null",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    let err = stderr(&out);
    let at = err.find("`triples [").unwrap_or_else(|| panic!("{err}"));
    let key = "(line 3)`, projection (";
    let rest = &err[at + err[at..].find(key).unwrap_or_else(|| panic!("{err}")) + key.len()..];
    let dims: Vec<&str> = rest[..rest.find(')').unwrap()].split(", ").collect();
    assert_eq!(dims.len(), 3, "{err}");
    assert!(dims.iter().all(|d| names.contains(d)), "{err}");
    assert!(
        rest.contains("t <= 2 at k = 3..12") && err.contains("blocked most"),
        "{err}"
    );
}

#[test]
fn malformed_specs_are_exit_2_with_a_line() {
    let cases = [
        (
            "base = 2\nm = 8\ndims = 2\ncolour = 3\n",
            4,
            "unknown field",
        ),
        // The merit's size is checked before it is built: 66 million
        // projections ran past 12 GB.
        (
            "m = 16\ndims = 200\n[merit]\norders = [2, 3, 4]\n",
            3,
            "score 6.602e7 projections (about 13.2 GB); at most 2e6 are scored",
        ),
        (
            "base = 2\nm = 8\ndims = [\"x\", \"y\"]\n[[net]]\ndims = [\"x\", \"z\"]\n",
            4,
            "unknown dimension `z`",
        ),
        // The merit's groups of four.
        (
            "m = 8\ndims = 5\n[merit]\ngroups = [[0, 1, 2]]\n",
            3,
            "a group has 3 distinct dimensions: expected 4",
        ),
        (
            "m = 8\ndims = 5\n[merit]\norders = [2, 4]\ngroups = [[0, 1, 2, 3]]\n",
            3,
            "with 4 among the orders every 4-D projection is scored already",
        ),
        (
            "m = 8\ndims = 5\n[merit]\ngroups = false\ngroup_weight = 2\n",
            3,
            "group_weight weighs the groups, and this merit scores none",
        ),
        (
            "m = 8\ndims = 5\n[merit]\ngroups = [[0, 1, 2, 7]]\n",
            3,
            "dimension 7 does not exist",
        ),
        // Inside [merit] an error is at its key, with what the key takes
        // (it was at the table's header for all of them: "`merit`:
        // expected true, false or a [merit] table").
        (
            "m = 8\ndims = 5\n[merit]\ngroups = 3\n",
            4,
            "`groups`: expected true, false or a list of groups of 4 dimensions",
        ),
        (
            "m = 8\ndims = 5\n[merit]\nfoo = 1\n",
            4,
            "unknown field `foo`, expected one of `orders`",
        ),
        (
            "m = 8\ndims = 5\n[merit]\norders = [2]\npower = \"x\"\n",
            5,
            "`power`: invalid type: string \"x\", expected f64",
        ),
        (
            "m = 8\ndims = 5\n[merit]\norders = [2, 2.5]\n",
            4,
            "`orders`: invalid type: floating point `2.5`, expected u64",
        ),
        (
            "m = 8\ndims = 5\n[merit]\nfrom = -1\n",
            4,
            "`from`: invalid value: integer `-1`, expected u64",
        ),
        (
            "m = 8\ndims = 5\nmerit = 3\n",
            3,
            "`merit`: invalid type: integer `3`, expected true, false or a [merit] table",
        ),
        (
            "base = 2\nm = 8\ndims = 2\n[[net]]\ndims = [0, 1]\nt = 8\n",
            4,
            "t = 8 is not below",
        ),
        (
            "base = 2\nm = 8\ndims = 2\n[[net]]\ndims = [0, 1]\nfrom = 5\nto = 3\n",
            4,
            "from = 5 and to = 3",
        ),
        (
            "base = 2\nm = 8\ndims = 2\n[[net]]\ndims = [0, 1]\nshapes = \"round\"\n",
            4,
            "unknown shapes",
        ),
        (
            "base = 2\nm = 8\ndims = 2\n[[net]]\ndims = []\n",
            4,
            "names no",
        ),
        // Values of the wrong kind for a key that takes several kinds name
        // what it takes, not serde's "did not match any variant".
        (
            "base = 2\nm = 8\ndims = -3\n",
            3,
            "expected a count of dimensions",
        ),
        (
            "base = 2\nm = 8\ndims = 2\n[[net]]\ndims = [0, 1]\nshapes = { max_unbalance = -1 }\n",
            6,
            "`shapes`: expected",
        ),
        (
            "base = 2\nm = 8\ndims = 2\n[[net]]\ndims = [0, 1.5]\n",
            5,
            "`dims`: expected a list of dimensions",
        ),
        (
            "base = 2\nm = 8\ndims = 2\nmerit = 3\n",
            4,
            "`merit`: invalid type: integer `3`, expected true, false",
        ),
        (
            "base = 2\nm = 8\ndims = 2\n[[fixed]]\ndim = 0\nmatrix = 7\n",
            6,
            "`matrix`: expected",
        ),
        ("base = 4\nm = 8\ndims = 2\n", 1, "not a prime"),
        ("m = 8\ndims = 2\nbase = 65536\n", 3, "out of range"),
        ("base = 2\nm = 80\ndims = 2\n", 2, "out of range"),
        (
            "p=3\ns=4\nm=6\nnet 0 1\nstrat 1 2\n",
            5,
            "unknown keyword `strat`",
        ),
        (
            "p=3\ns=4\nm=6\nnet 0 1\nnet 2 7\n",
            5,
            "dimension 7 does not exist",
        ),
        ("p=3\ns=4\nm= 6\nfrom 9 net 0 1\n", 4, "to <= m"),
        ("p=3\ns=4\nm=6\nweak x net 0 1\n", 4, "weight"),
        ("s=4\np=4\nm=6\nnet 0 1\n", 2, "not a prime"),
    ];
    let dir = tempfile::tempdir().unwrap();
    for (i, (text, line, words)) in cases.iter().enumerate() {
        let p = dir.path().join(format!("bad{i}.toml"));
        std::fs::write(&p, text).unwrap();
        let out_path = dir.path().join("out.json");
        let out = genmat(&[
            "solve",
            p.to_str().unwrap(),
            "-o",
            out_path.to_str().unwrap(),
        ]);
        let line = (*line > 0).then_some(*line);
        assert_bad_input(
            &out,
            &format!("case {i}"),
            &format!("bad{i}.toml"),
            line,
            words,
        );
        assert!(!out_path.exists());
    }
}

#[test]
fn the_same_seed_gives_the_same_matrices_on_any_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    for spec in [
        "matbuilder/cascaded.txt",
        "pathtracer.toml",
        "matbuilder/rendering.txt",
    ] {
        let mut outs = Vec::new();
        for threads in ["1", "2", "3"] {
            let p = dir.path().join(format!("o{threads}.json"));
            let out = genmat(&[
                "solve",
                &spec_path(spec),
                "--threads",
                threads,
                "-o",
                p.to_str().unwrap(),
                "--quiet",
            ]);
            assert!(out.status.success(), "{spec}: {}", stderr(&out));
            outs.push(std::fs::read_to_string(&p).unwrap());
        }
        assert_eq!(outs[0], outs[1], "{spec}");
        assert_eq!(outs[0], outs[2], "{spec}");
        // Another seed gives other matrices.
        let p = dir.path().join("other.json");
        let out = genmat(&[
            "solve",
            &spec_path(spec),
            "--seed",
            "99",
            "-o",
            p.to_str().unwrap(),
            "--quiet",
        ]);
        assert!(out.status.success());
        assert_ne!(std::fs::read_to_string(&p).unwrap(), outs[0], "{spec}");
    }
}

#[test]
fn solve_output_verifies_with_the_spec_and_reports() {
    let dir = tempfile::tempdir().unwrap();
    let out_path = dir.path().join("m.json");
    let report = dir.path().join("r.json");
    let spec = spec_path("matbuilder/rendering_u.txt");
    let out = genmat(&[
        "solve",
        &spec,
        "-o",
        out_path.to_str().unwrap(),
        "--report-json",
        report.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&report).unwrap()).unwrap();
    for key in ["seconds", "stats", "conditions", "merit", "warnings"] {
        assert!(r.get(key).is_some(), "report lacks {key}");
    }
    let m: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out_path).unwrap()).unwrap();
    assert_eq!(
        (m["base"].as_u64(), m["m"].as_u64(), m["s"].as_u64()),
        (Some(3), Some(8), Some(8))
    );
    assert!(m["spec_hash"].is_string() && m["seed"].is_u64());
    let v = genmat(&[
        "verify",
        out_path.to_str().unwrap(),
        "--spec",
        &spec,
        "--json",
    ]);
    assert!(v.status.success(), "{}", stderr(&v));
    let v: serde_json::Value = serde_json::from_str(&stdout(&v)).unwrap();
    let cs = v["constraints"].as_array().unwrap();
    assert_eq!(cs.len(), 14);
    assert!(
        cs.iter()
            .filter(|c| c["hard"] == true)
            .all(|c| c["ok"] == true && c["t"] == 0)
    );
    let soft: Vec<_> = cs.iter().filter(|c| c["hard"] == false).collect();
    assert!(
        soft.iter()
            .all(|c| c["weight"].is_number() && c["earned"].is_number())
    );
    assert_eq!(r["conditions"].as_array().unwrap().len(), 14);
}

#[test]
fn solve_with_no_argument_solves_the_bundled_default() {
    let out = genmat(&["solve", "--quiet"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let m: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(m["s"], 9);
    assert_eq!(m["rows"], 32);
}

#[test]
fn a_t1_triple_in_base_2_solves_without_a_guiding_pair() {
    // docs/design.md §2: most valid prefixes of a t = 1 triple are dead ends
    // found late; the look-ahead on the next column's freedom finds one.
    let spec = parse_spec(
        "base = 2\nm = 14\ndims = 3\n[[net]]\ndims = [0, 1, 2]\nt = 1\n",
        "triple",
    )
    .unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    brute_check(&sol.net, &spec, &sol.report);
}

/// The merit a solve reports, recomputed from t-values found by counting
/// points (no rank code): per order and prefix, the largest and the summed
/// t of every scored projection.
#[test]
fn the_reported_merit_is_what_counting_finds() {
    use genmat::spec::Aggregate::{MaxThenSum, SumThenMax};
    // (spec, the aggregate and power its merit must have: max-then-sum
    // with power 1 by default, sum-then-max with power 1.2 unless it says
    // otherwise).
    for (text, aggregate, rho) in [
        (
            "base = 2\nm = 8\ndims = 5\nseed = 3\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [1, 2, 3]\nt = 1\nweight = 2.0\n",
            MaxThenSum,
            1.0,
        ),
        (
            "base = 2\nm = 8\ndims = 5\nseed = 3\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [1, 2, 3]\nt = 1\nweight = 2.0\n[merit]\naggregate = \"sum-then-max\"\n",
            SumThenMax,
            1.2,
        ),
        (
            "base = 3\nm = 5\ndims = 4\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [2, 3]\n",
            MaxThenSum,
            1.0,
        ),
        (
            "base = 2\nm = 9\ndims = 6\n[merit]\norders = [2]\nfrom = 4\naggregate = \"sum-then-max\"\npower = 1\n",
            SumThenMax,
            1.0,
        ),
        (
            "base = 2\nm = 9\ndims = 6\n[merit]\nfrom = 3\naggregate = \"sum-then-max\"\npower = 1.5\n",
            SumThenMax,
            1.5,
        ),
        (
            "base = 2\nm = 9\ndims = 6\n[merit]\nfrom = 9\n",
            MaxThenSum,
            1.0,
        ),
        (
            "base = 2\nm = 9\ndims = 6\nseed = 2\n[merit]\nfrom = 5\npower = 3\n",
            MaxThenSum,
            3.0,
        ),
        (
            "base = 2\nm = 9\ndims = 7\nseed = 4\n[merit]\norders = [2]\nneighbours = 2\nall_pairs_at = 8\n",
            MaxThenSum,
            1.0,
        ),
    ] {
        let spec = parse_spec(text, "merit").unwrap();
        let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
        let merit = spec.merit().unwrap();
        assert_eq!(
            (merit.aggregate(), merit.power()),
            (aggregate, rho),
            "{text}"
        );
        // The sums count each t as (rho^t - 1)/(rho - 1), t at rho = 1.
        let weigh = |t: usize| -> f64 {
            if rho == 1.0 {
                t as f64
            } else {
                (0..t).map(|i| rho.powi(i as i32)).sum()
            }
        };
        let report = sol.report.merit.as_ref().unwrap();
        let (mut maxes, mut sums) = (0.0, 0.0);
        for (i, &q) in merit.orders().iter().enumerate() {
            let w = merit.order_weights()[i];
            let got = &report.by_order[&q];
            let mut order_max = 0;
            for (ki, k) in (merit.from()..=merit.to()).enumerate() {
                let pre = sol.net.with_cols(k).unwrap();
                // The pairs outside the window count at all_pairs_at only.
                let mut scored = merit.projections(q);
                if q == 2 && merit.all_pairs_at() == Some(k) {
                    scored.extend(merit.far_pairs());
                }
                let ts: Vec<usize> = scored
                    .iter()
                    .map(|p| brute::t_value(&pre, p).unwrap())
                    .collect();
                let (mx, sm) = (*ts.iter().max().unwrap(), ts.iter().sum::<usize>());
                assert_eq!(
                    (got.max[ki], got.sum[ki]),
                    (mx, sm),
                    "{text}: order {q}, k = {k}"
                );
                order_max = order_max.max(mx);
                sums += w * ts.iter().map(|&t| weigh(t)).sum::<f64>();
            }
            maxes += w * order_max as f64;
        }
        // Soft conditions: weight minus what counting says they earned.
        let mut pen = 0.0;
        for c in spec.conditions().iter().filter(|c| !c.is_hard()) {
            let counted =
                brute::condition_by_counting_at_t(&sol.net, &c.dims, c.t, c.from, c.to, c.shapes)
                    .unwrap();
            let fr: Vec<f64> = counted
                .iter()
                .filter(|p| p.shapes > 0)
                .map(|p| p.fair as f64 / p.shapes as f64)
                .collect();
            pen += c.weight.unwrap() * (1.0 - fr.iter().sum::<f64>() / fr.len() as f64);
        }
        let (primary, secondary) = match merit.aggregate() {
            MaxThenSum => (maxes + pen, sums),
            SumThenMax => (sums + pen, maxes),
        };
        assert!(
            (report.primary - primary).abs() < 1e-6 * primary.abs().max(1.0),
            "{text}: {} vs {primary}",
            report.primary
        );
        assert!((report.secondary - secondary).abs() < 1e-6, "{text}");
    }
}

#[test]
fn a_spec_that_sobol_meets_is_solved_no_worse_than_sobol_on_its_merit() {
    // Joe–Kuo Sobol' meets these hard conditions (its dims 0 and 1 are a
    // (0,2)-sequence, dims 0-2 a (1,3)-sequence), so the solver must return
    // a net at least as good on the spec's merit. The oracle is the
    // verifier's merit of Sobol' itself, not the search's bookkeeping.
    // Before the Sobol' floor, these seeds gave 12 / 4150 and 12 / 4270
    // against Sobol's 11 / 4265.
    for (text, seed) in [
        (
            "base = 2\nm = 16\nrows = 32\ndims = 9\n[[net]]\ndims = [0, 1]\n",
            1,
        ),
        (
            "base = 2\nm = 16\nrows = 32\ndims = 9\n[[net]]\ndims = [0, 1, 2]\nt = 1\n",
            2,
        ),
    ] {
        let spec = parse_spec(text, "floor").unwrap();
        let dims: Vec<usize> = (0..9).collect();
        let sobol = DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &dims, 16, 32).unwrap();
        let base = genmat::verify::spec_check::check_spec(&sobol, &spec, None).unwrap();
        assert!(base.hard_ok(), "{text}");
        let options = SolveOptions {
            seed: Some(seed),
            ..SolveOptions::default()
        };
        let sol = solve(&spec, &options, &|_| {}).unwrap();
        let (got, floor) = (sol.report.merit.unwrap(), base.merit.unwrap());
        assert!(
            (got.primary, got.secondary) <= (floor.primary, floor.secondary),
            "{text} seed {seed}: {} / {} against Sobol's {} / {}",
            got.primary,
            got.secondary,
            floor.primary,
            floor.secondary
        );
    }
}

#[test]
fn a_time_limit_leaves_the_sobol_floor_polished() {
    // The floor's polish runs before the search, so a time limit the
    // search fills does not leave Sobol' unpolished: the net is nowhere
    // worse than Joe–Kuo Sobol' at any prefix and better in the triples'
    // sum at the full size, by the verifier's t-values. When the polish
    // ran after the search, `--time-limit` left Sobol' itself (equal
    // sums, and this test failed).
    let text = "base = 2\nm = 16\nrows = 32\ndims = 9\n[[net]]\ndims = [0, 1]\n";
    let spec = parse_spec(text, "timed").unwrap();
    let options = SolveOptions {
        time_limit: Some(std::time::Duration::from_secs(5)),
        ..SolveOptions::default()
    };
    let sol = solve(&spec, &options, &|_| {}).unwrap();
    let dims: Vec<usize> = (0..9).collect();
    let sobol = DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &dims, 16, 32).unwrap();
    let c =
        genmat::verify::compare::compare(&sol.net, &sobol, &dims, &[2, 3], 1, 16, None).unwrap();
    for r in &c.rows {
        assert!(r.net_max <= r.base_max && r.net_sum <= r.base_sum, "{r:?}");
    }
    let full = c.rows.iter().find(|r| r.order == 3 && r.k == 16).unwrap();
    assert!(full.net_sum < full.base_sum, "{full:?}");
}

#[test]
fn a_sobol_baseline_makes_the_net_nowhere_worse_than_sobol() {
    // Sobol' meets the pixel pair, so with `baseline = "sobol"` and with
    // the default merit (the Sobol' floor) the net must pass `compare
    // --fail-if-worse` (the verifier's t-values at every prefix, no code
    // shared with the search). `baseline = "none"` leaves it to the merit,
    // which sums over the prefixes and gives a net worse at some (exit 5):
    // the floor is what makes the difference.
    let dir = tempfile::tempdir().unwrap();
    let spec = "base = 2\nm = 16\nrows = 32\ndims = 9\n[[net]]\ndims = [0, 1]\n";
    for (merit, want) in [
        ("[merit]\nbaseline = \"sobol\"\n", 0),
        ("", 0),
        ("[merit]\nbaseline = \"none\"\n", 5),
    ] {
        let path = dir.path().join("s.toml");
        std::fs::write(&path, format!("{spec}{merit}")).unwrap();
        let out = dir.path().join("n.json");
        let o = genmat(&["solve", path.to_str().unwrap(), "-o", out.to_str().unwrap()]);
        assert!(o.status.success(), "{}", stderr(&o));
        // The summary line says how far above Sobol' the net is.
        let named = merit.contains("sobol");
        assert_eq!(
            stderr(&o).contains("; 0 above sobol (0 = nowhere worse)"),
            named,
            "{}",
            stderr(&o)
        );
        let json: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
        let reported = &json["verified"]["merit"]["baseline"];
        let c = genmat(&[
            "compare",
            out.to_str().unwrap(),
            "sobol",
            "--prefixes",
            "--fail-if-worse",
        ]);
        assert_eq!(c.status.code(), Some(want), "{merit}: {}", stderr(&c));
        if named {
            assert_eq!(reported["name"], "sobol");
            assert_eq!(reported["excess"], 0.0);
        } else {
            assert!(reported.is_null());
        }
    }
    // The verifier reports the excess of a net that is worse somewhere.
    let path = dir.path().join("b.toml");
    std::fs::write(&path, format!("{spec}[merit]\nbaseline = \"sobol\"\n")).unwrap();
    let v = genmat(&[
        "verify",
        dir.path().join("n.json").to_str().unwrap(),
        "--spec",
        path.to_str().unwrap(),
    ]);
    let text = stdout(&v);
    let line = text
        .lines()
        .find(|l| l.contains("above sobol"))
        .unwrap_or_else(|| panic!("{text}"));
    let excess: f64 = line.rsplit(' ').next().unwrap().parse().unwrap();
    assert!(excess > 0.0, "{line}");
}

#[test]
fn the_general_purpose_spec_beats_joe_kuo_sobol_at_its_size() {
    // The regression gate: the bundled general-purpose net is no worse than
    // Joe–Kuo Sobol' on the max and the sum of t of pairs and triples.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g.json");
    let o = genmat(&[
        "solve",
        &spec_path("general.toml"),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let c = genmat(&[
        "compare",
        out.to_str().unwrap(),
        "sobol",
        "--fail-if-worse",
        "--json",
    ]);
    assert_eq!(c.status.code(), Some(0), "{}{}", stdout(&c), stderr(&c));
    let v: serde_json::Value = serde_json::from_str(&stdout(&c)).unwrap();
    assert_eq!(v["net_is_worse"], false);
    assert_eq!(v["rows"].as_array().unwrap().len(), 2);
}

#[test]
fn the_scene_specs_stay_near_joe_kuo_sobol_at_every_prefix() {
    // Issue 8's per-prefix rule for the two scenes, as the bundled specs
    // (their own seeds) reach it: for pairs and triples at every prefix
    // size, the max of t at most Joe–Kuo Sobol's + 1 and the sum at most
    // 1.1 x Sobol's. Counted by `compare` (the verifier's t-values), not
    // by the search. A regression gate: other seeds may miss it. Of
    // `default.toml`'s seeds 1–64 only 15 and 50 keep the rule and render
    // at or below Owen-Sobol' (BENCHMARKS.md, "The per-prefix rule against
    // the render at 64 spp"); the file pins 15, so both orders keep it.
    // `pathtracer.toml` asks for the same cross pairs and two soft 4-D
    // groups of its shadow (seed 7: 0.96x at 16 and 64 spp, 0.85x on the
    // scene); its triples reached Sobol's + 2 at 2^12 and 2^15 in the
    // second bounce's dimensions until the polish's repair (design §2,
    // step 6), and keep + 1 with it.
    for (f, pair_sum, triple_max, triple_sum) in [
        ("default.toml", 110, 1, 110),
        ("pathtracer.toml", 110, 1, 110),
    ] {
        let sol = solve_file(f).unwrap();
        let dims: Vec<usize> = (0..sol.net.n_dims()).collect();
        let m = sol.net.n_cols();
        let sobol = DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &dims, m, 32).unwrap();
        let c =
            genmat::verify::compare::compare(&sol.net, &sobol, &dims, &[2, 3], 1, m, None).unwrap();
        assert_eq!(c.rows.len(), 2 * m, "{f}: every order and prefix compared");
        for r in &c.rows {
            let (plus, percent) = if r.order == 3 {
                (triple_max, triple_sum)
            } else {
                (1, pair_sum)
            };
            assert!(r.net_max <= r.base_max + plus, "{f}: {r:?}");
            assert!(100 * r.net_sum <= percent * r.base_sum, "{f}: {r:?}");
        }
    }
}

#[test]
fn the_merit_search_gives_the_same_net_on_any_thread_count() {
    for f in ["general.toml", "default.toml", "matbuilder/rendering_u.txt"] {
        let path = spec_path(f);
        let spec = parse_spec(&std::fs::read_to_string(&path).unwrap(), &path).unwrap();
        let nets: Vec<DigitalNet> = [1, 2, 3]
            .iter()
            .map(|&t| net_on_threads(&spec, t))
            .collect();
        assert_eq!(nets[0], nets[1], "{f}");
        assert_eq!(nets[0], nets[2], "{f}");
    }
}

/// Threads past the machine's add nothing: `--threads 1024` on a spec
/// that solves at once met a 0.05 s limit with exit 4 "no solution after
/// 1024 restarts" (one batch of restarts per thread, on 2 cores); the pool
/// now stops at the machine's parallelism (at least 4), and the net is the
/// one any thread count gives.
#[test]
fn a_thousand_threads_do_not_multiply_the_restarts() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("fast.toml");
    let text = "m = 12\ndims = 4\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [2, 3]\n[[net]]\ndims = [0, 1, 2]\nt = 1\n";
    std::fs::write(&p, text).unwrap();
    let out = genmat(&[
        "solve",
        p.to_str().unwrap(),
        "--threads",
        "1024",
        "--time-limit",
        "0.1",
        "-o",
        "/dev/null",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let spec = parse_spec(text, "fast.toml").unwrap();
    assert_eq!(net_on_threads(&spec, 1024), net_on_threads(&spec, 2));
}

#[test]
fn a_time_limit_ends_the_optimisation_with_the_best_net_so_far() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("g.json");
    let rep = dir.path().join("r.json");
    let start = std::time::Instant::now();
    let o = genmat(&[
        "solve",
        &spec_path("general.toml"),
        "--time-limit",
        "1.5",
        "-o",
        out.to_str().unwrap(),
        "--report-json",
        rep.to_str().unwrap(),
    ]);
    let took = start.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(took < 4.0, "took {took} s");
    assert!(
        stderr(&o).contains("the time limit stopped the optimisation"),
        "{}",
        stderr(&o)
    );
    let r: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&rep).unwrap()).unwrap();
    assert!(r["cut"]["passes_done"].is_u64(), "{r}");
    // The net written is a complete, verified one.
    let v = genmat(&[
        "verify",
        out.to_str().unwrap(),
        "--spec",
        &spec_path("general.toml"),
    ]);
    assert_eq!(v.status.code(), Some(0), "{}", stderr(&v));
}

/// Pairs the merit does not score (here dimensions more than 3 apart) are
/// kept off a few lines too: no pair of the solved net has t >= k - 1 at
/// k0 = 7, the smallest prefix the warnings look at (by counting points),
/// hence at none above it. Where pigeonhole forbids it — 40 dimensions
/// whose first rows have 2^5 possible starts at k0 = 6 — at least
/// 40 - 32 pairs are on a few lines, and the solver names them.
#[test]
fn pairs_outside_the_merit_are_kept_off_a_few_lines() {
    let text = "base = 2\nm = 14\ndims = 30\n[merit]\norders = [2]\nneighbours = 3\n";
    let spec = parse_spec(text, "far").unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    assert!(sol.warnings.is_empty(), "{:?}", sol.warnings);
    let pre = sol.net.with_cols(7).unwrap();
    for a in 0..30 {
        for b in a + 1..30 {
            let t = brute::t_value(&pre, &[a, b]).unwrap();
            assert!(t < 6, "pair ({a}, {b}): t = {t} at k = 7");
        }
    }
    let crowded = "base = 2\nm = 12\ndims = 40\n[merit]\norders = [2]\nneighbours = 2\n";
    let spec = parse_spec(crowded, "crowded").unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    let pre = sol.net.with_cols(6).unwrap();
    let counted = (0..40)
        .flat_map(|a| (a + 1..40).map(move |b| (a, b)))
        .filter(|&(a, b)| brute::t_value(&pre, &[a, b]).unwrap() >= 5)
        .count();
    assert!(counted >= 8, "{counted}");
    assert_eq!(sol.warnings.len(), counted);
}

#[test]
fn hard_conditions_that_force_a_degenerate_pair_are_named() {
    // Base 2: chained (0,2)-sequences (0,1) and (1,2) make dims 0 and 2
    // the same matrix (each is the Pascal partner of dim 1).
    let text = "base = 2\nm = 12\ndims = [\"a\", \"b\", \"c\"]\n[[net]]\ndims = [\"a\", \"b\"]\n[[net]]\ndims = [\"b\", \"c\"]\n";
    let spec = parse_spec(text, "chain").unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    let w = sol
        .warnings
        .iter()
        .find(|w| w.dims == vec![0, 2])
        .expect("a warning on (0, 2)");
    let forced = w.forced_by.as_ref().expect("forced");
    assert_eq!(forced.len(), 2, "{forced:?}");
    assert!(
        w.message.contains("share their first 12 columns"),
        "{}",
        w.message
    );
    assert_eq!(w.prefixes, (6..=12).collect::<Vec<_>>());
    // A spec that forces nothing of the kind gets no warning.
    let ok = parse_spec("base = 2\nm = 12\ndims = 3\n[[net]]\ndims = [0, 1]\n", "ok").unwrap();
    assert!(
        solve(&ok, &SolveOptions::default(), &|_| {})
            .unwrap()
            .warnings
            .is_empty()
    );
    // The CLI says it on stderr.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("chain.toml");
    std::fs::write(&p, text).unwrap();
    let o = genmat(&[
        "solve",
        p.to_str().unwrap(),
        "-o",
        dir.path().join("o.json").to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("forced by the hard conditions `net a b` (line 4), `net b c` (line 6)"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn compare_exit_codes() {
    let dir = tempfile::tempdir().unwrap();
    let sobol = dir.path().join("sobol.json");
    export_sobol_json(&sobol, "0-9", "20");
    let designed = dir.path().join("g.json");
    let o = genmat(&[
        "solve",
        &spec_path("general.toml"),
        "-o",
        designed.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success());
    // Sobol' against itself: equal everywhere, never worse.
    let same = genmat(&[
        "compare",
        sobol.to_str().unwrap(),
        "sobol",
        "--fail-if-worse",
        "--prefixes",
    ]);
    assert_eq!(same.status.code(), Some(0), "{}", stderr(&same));
    assert!(stdout(&same).contains("no worse"));
    // Sobol' against the designed net: worse, exit 5 with --fail-if-worse only.
    let worse = genmat(&[
        "compare",
        sobol.to_str().unwrap(),
        designed.to_str().unwrap(),
        "--fail-if-worse",
    ]);
    assert_eq!(worse.status.code(), Some(5), "{}", stderr(&worse));
    assert!(stderr(&worse).contains("worse than"), "{}", stderr(&worse));
    let plain = genmat(&[
        "compare",
        sobol.to_str().unwrap(),
        designed.to_str().unwrap(),
    ]);
    assert_eq!(plain.status.code(), Some(0));
    // Bad input: exit 2, naming the file.
    let bad = genmat(&["compare", sobol.to_str().unwrap(), "/nonexistent/m.json"]);
    assert_eq!(bad.status.code(), Some(2), "{}", stderr(&bad));
    assert!(stderr(&bad).contains("/nonexistent/m.json"));
    let o = genmat(&[
        "compare",
        sobol.to_str().unwrap(),
        "sobol",
        "--dims",
        "0-30",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
}

#[test]
fn compare_reports_the_walsh_figure() {
    let dir = tempfile::tempdir().unwrap();
    let export = |m: &str, name: &str| {
        let path = dir.path().join(name);
        export_sobol_json(&path, "0-5", m);
        path
    };
    let sobol = export("12", "s12.json");
    let o = genmat(&[
        "compare",
        sobol.to_str().unwrap(),
        "sobol",
        "--json",
        "--prefixes",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    let w = &v["walsh"];
    // Orders 2 and 3 at k = 1..12; Sobol' against itself is equal.
    assert_eq!(w["rows"].as_array().unwrap().len(), 24);
    for g in w["geomean"].as_array().unwrap() {
        assert_eq!(g[1].as_f64(), Some(1.0), "{g}");
    }
    // The figure shrinks with the prefix: more points, fewer dual vectors.
    let net: Vec<f64> = w["rows"].as_array().unwrap()[..12]
        .iter()
        .map(|r| r["net"].as_f64().unwrap())
        .collect();
    assert!(net.windows(2).all(|p| p[1] < p[0]), "{net:?}");
    let text = genmat(&["compare", sobol.to_str().unwrap(), "sobol"]);
    assert!(
        stdout(&text)
            .contains("geometric mean of the ratio over k = 1..12: order 2 1.00, order 3 1.00"),
        "{}",
        stdout(&text)
    );
    // 2^28 points over 6 dimensions is past the cap: said, not computed.
    let big = export("28", "s28.json");
    let o = genmat(&[
        "compare",
        big.to_str().unwrap(),
        "sobol",
        "--max-order",
        "2",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stdout(&o).contains("Walsh figure: not computed"),
        "{}",
        stdout(&o)
    );
}

/// A window's projections are every combination of the scored dimensions
/// whose first and last are less than `neighbours` apart, in
/// lexicographic order: the filter over all combinations, written here.
#[test]
fn a_window_scores_the_combinations_it_spans() {
    // (dims, window, orders, scored dims: every one, or every other)
    for (n, w, orders, every_other) in [
        (9, 3, "[2, 3]", false),
        (12, 2, "[2]", false),
        (10, 4, "[2, 3, 4]", true),
        (7, 20, "[3]", false),
        (15, 3, "[2, 3]", true),
    ] {
        let scored: Vec<usize> = (0..n).filter(|d| !every_other || d % 2 == 0).collect();
        let names: Vec<String> = (0..n).map(|d| format!("\"d{d}\"")).collect();
        let picked: Vec<String> = scored.iter().map(|&d| names[d].clone()).collect();
        let text = format!(
            "base = 2\nm = 8\ndims = [{}]\n[merit]\norders = {orders}\nneighbours = {w}\ndims = [{}]\n",
            names.join(", "),
            picked.join(", ")
        );
        let spec = parse_spec(&text, "window").unwrap();
        let merit = spec.merit().unwrap();
        for &q in merit.orders() {
            let mut want: Vec<Vec<usize>> = Vec::new();
            let mut idx: Vec<usize> = (0..q).collect();
            while q <= scored.len() {
                if idx[q - 1] - idx[0] < w {
                    want.push(idx.iter().map(|&i| scored[i]).collect());
                }
                if !genmat::combin::next_combination(&mut idx, scored.len()) {
                    break;
                }
            }
            assert!(!want.is_empty());
            assert_eq!(merit.projections(q), want, "n = {n}, w = {w}, q = {q}");
        }
    }
}

#[test]
fn all_pairs_at_scores_what_the_window_leaves_out() {
    // Past 64 dimensions the default window comes with every other pair
    // at the last prefix.
    let spec = parse_spec("base = 2\nm = 10\ndims = 70\n", "wide").unwrap();
    let merit = spec.merit().unwrap();
    assert_eq!(
        (merit.neighbours(), merit.all_pairs_at()),
        (Some(16), Some(10))
    );
    let window = merit.projections(2).len();
    assert_eq!(window + merit.far_pairs().len(), 70 * 69 / 2);
    assert!(
        merit
            .far_pairs()
            .iter()
            .all(|p| p[1] - p[0] >= 16 && !merit.projections(2).contains(p))
    );
    // An explicit window has none unless asked for.
    let spec = parse_spec(
        "base = 2\nm = 10\ndims = 70\n[merit]\nneighbours = 4\n",
        "narrow",
    )
    .unwrap();
    assert_eq!(spec.merit().unwrap().all_pairs_at(), None);
    merit_errors(
        "base = 2\nm = 10\ndims = 8\n",
        &[
            ("all_pairs_at = 8\n", "without neighbours every pair"),
            (
                "neighbours = 2\nall_pairs_at = 11\n",
                "all_pairs_at = 11: expected a prefix from 1 to 10",
            ),
            (
                "neighbours = 2\nfrom = 5\nall_pairs_at = 4\n",
                "expected a prefix from 5 to 10",
            ),
            (
                "orders = [3]\nneighbours = 2\nall_pairs_at = 8\n",
                "2 is not among the orders",
            ),
        ],
    );
}

/// Each `[merit]` table (written on line 4, after the three lines of
/// `head`) is an error naming the file, the line and saying `what`.
#[test]
fn the_repair_is_asked_for_and_changes_nothing_else_in_the_merit() {
    let head = "base = 2\nm = 10\ndims = 6\n[[net]]\ndims = [0, 1]\n";
    let plain = parse_spec(head, "plain").unwrap();
    let asked = parse_spec(&format!("{head}[merit]\nrepair = true\n"), "asked").unwrap();
    let (p, a) = (plain.merit().unwrap(), asked.merit().unwrap());
    assert!(!p.repair() && a.repair());
    assert_eq!(
        (p.orders(), p.from(), p.to()),
        (a.orders(), a.from(), a.to())
    );
    for q in p.orders() {
        assert_eq!(p.projections(*q), a.projections(*q));
    }
    assert_eq!(p.groups(), a.groups());
    let err = parse_spec(&format!("{head}[merit]\nrepair = \"yes\"\n"), "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("bad.toml, line 7") && err.contains("expected a boolean"),
        "{err}"
    );
}

fn merit_errors(head: &str, cases: &[(&str, &str)]) {
    assert_eq!(head.lines().count(), 3);
    for (tail, what) in cases {
        let text = format!("{head}[merit]\n{tail}");
        let err = parse_spec(&text, "m.toml").unwrap_err().to_string();
        assert!(err.contains(what), "{tail}: {err}");
        assert!(err.contains("m.toml, line 4"), "{tail}: {err}");
    }
}

#[test]
fn a_merit_baseline_is_checked_where_it_is_written() {
    merit_errors(
        "base = 2\nm = 9\ndims = 3\n",
        &[(
            "baseline = \"halton\"\n",
            "baseline = \"halton\": expected \"sobol\"",
        )],
    );
    merit_errors(
        "base = 3\nm = 5\ndims = 3\n",
        &[(
            "baseline = \"sobol\"\n",
            "Sobol' is a base-2 net; this spec is in base 3",
        )],
    );
}

#[test]
fn merit_power_is_checked_where_it_is_written() {
    merit_errors(
        "base = 2\nm = 9\ndims = 3\n",
        &[
            (
                "aggregate = \"max-then-sum\"\npower = 0.9\n",
                "power = 0.9: expected a number from 1 to 4",
            ),
            ("from = 9\npower = inf\n", "power = inf: expected a number"),
            // Shown with an exponent, not as 309 digits.
            ("power = 1e308\n", "power = 1e308: expected a number"),
            (
                "aggregate = \"sum-then-max\"\npower = 0.5\n",
                "power = 0.5: expected a number from 1 to 4",
            ),
            (
                "aggregate = \"sum-then-max\"\npower = 5\n",
                "power = 5: expected a number from 1 to 4",
            ),
            (
                "power = 4.5\n",
                "power = 4.5: expected a number from 1 to 4",
            ),
        ],
    );
}

/// `shapes = { multiple_of = 2 }`: two (0,2)-sequence pairs that are
/// together a (0,4)-sequence in base 4 (the SZ construction of Ahmed,
/// Pharr, Ostromoukhov and Huang, 2025), solved and then counted point by
/// point: at every even k = 2κ each of the C(κ+3, 3) base-4 box shapes of
/// volume 4^-κ holds one point per box, no shape is asked at odd k, and
/// the two pairs hold at every k. At m = 14 the search used to prove this
/// spec impossible, wrongly (`examples/base4_pairs` builds such a net to
/// m = 16): when look-ahead rejected every candidate of a sampled column,
/// the restart still counted as exhaustive. The solver now starts from
/// `DigitalNet::base4_pairs` here, and the capped search that adds to it
/// still reports that false proof (so this test fails) if the fix is undone.
#[test]
fn two_pairs_that_are_one_base_4_sequence_solve_and_count_fair() {
    let text = "base = 2\nm = 14\ndims = 4\nseed = 3\n\
                [[net]]\ndims = [0, 1]\n[[net]]\ndims = [2, 3]\n\
                [[net]]\ndims = [0, 1, 2, 3]\nshapes = { multiple_of = 2 }\n";
    let spec = parse_spec(text, "base4.toml").unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    // Every condition fair at every k, by counting (the pairs and the
    // base-4 shapes alike).
    brute_check(&sol.net, &spec, &sol.report);
    let base4 = &spec.conditions()[2];
    let counted =
        brute::condition_by_counting_at_t(&sol.net, &[0, 1, 2, 3], 0, 1, 14, base4.shapes).unwrap();
    for p in &counted {
        let kappa = p.k / 2;
        let want = if p.k % 2 == 0 {
            (kappa + 1) * (kappa + 2) * (kappa + 3) / 6
        } else {
            0
        };
        assert_eq!(p.shapes, want, "shapes at k = {}", p.k);
    }
    // Without the condition the same two pairs are not one: the count
    // above is the condition's work.
    let plain = parse_spec(&text[..text.rfind("[[net]]").unwrap()], "pairs.toml").unwrap();
    let sol = solve(&plain, &SolveOptions::default(), &|_| {}).unwrap();
    let counted =
        brute::condition_by_counting_at_t(&sol.net, &[0, 1, 2, 3], 0, 1, 14, base4.shapes).unwrap();
    assert!(
        counted.iter().any(|p| p.fair < p.shapes),
        "two pairs solved without the condition came out base-4 (0,4) by chance"
    );
    let bad = parse_spec(
        "base = 2\nm = 9\ndims = 4\n[[net]]\ndims = [0, 1]\nshapes = { multiple_of = 0 }\n",
        "bad.toml",
    )
    .unwrap_err()
    .to_string();
    assert!(
        bad.contains("line 4") && bad.contains("multiple_of = 0") && bad.contains("from 1 to 64"),
        "{bad}"
    );
}

/// Past m = 14 the search alone does not find two (0,2)-pairs that are one
/// base-4 sequence (none in 90 s at m = 16); the solver starts from
/// `DigitalNet::base4_pairs` where that meets a 4-dimension block's
/// conditions, with the pairs split any way. Checked here at m = 32 by the
/// verifier (ranks, code apart from the solver), and at m = 18 by counting
/// (to 2^16 points).
/// The time limit (the merit optimisation runs to it) turns a lost start
/// into a failure (exit 4) instead of a hang.
#[test]
fn two_pairs_that_are_one_base_4_sequence_solve_at_any_m() {
    let opts = SolveOptions {
        time_limit: Some(std::time::Duration::from_secs(2)),
        ..SolveOptions::default()
    };
    for (m, pairs) in [
        (32, "[0, 1]\n[[net]]\ndims = [2, 3]"),
        (18, "[0, 3]\n[[net]]\ndims = [2, 1]"),
    ] {
        let text = format!(
            "base = 2\nm = {m}\ndims = 4\n[[net]]\ndims = {pairs}\n\
             [[net]]\ndims = [0, 1, 2, 3]\nshapes = {{ multiple_of = 2 }}\n"
        );
        let spec = parse_spec(&text, "base4.toml").unwrap();
        let sol = solve(&spec, &opts, &|_| {}).unwrap();
        // Past counting (m = 32) the rank criterion itself, written here
        // from the definition with its own elimination: every pair is a
        // (0,2)-sequence, and the four dimensions are a (0,4)-sequence in
        // base 4 at every even k (every side a multiple of 2 digits).
        let (p, q): (Vec<usize>, Vec<usize>) = match m {
            32 => (vec![0, 1], vec![2, 3]),
            _ => (vec![0, 3], vec![2, 1]),
        };
        for k in 1..=m {
            assert!(
                rank_fair(&sol.net, &p, k, 0, &|_| true) == (k + 1, k + 1),
                "m = {m}: {p:?} at k = {k}"
            );
            assert!(
                rank_fair(&sol.net, &q, k, 0, &|_| true) == (k + 1, k + 1),
                "m = {m}: {q:?} at k = {k}"
            );
            if k % 2 == 0 {
                assert!(
                    {
                        let (fair, all) = rank_fair(&sol.net, &[0, 1, 2, 3], k, 0, &|d| {
                            d.iter().all(|x| x % 2 == 0)
                        });
                        fair == all && all > 0
                    },
                    "m = {m}: base 4 at k = {k}"
                );
            }
        }
        if m == 18 {
            brute_check(&sol.net, &spec, &sol.report);
            // With the start found, a solve without a time limit ends, and
            // the capped search behind it gives one net on any thread count.
            let nets: Vec<DigitalNet> = [1, 3]
                .iter()
                .map(|&t| {
                    let o = SolveOptions {
                        threads: Some(t),
                        ..SolveOptions::default()
                    };
                    solve(&spec, &o, &|_| {}).unwrap().net
                })
                .collect();
            assert_eq!(nets[0], nets[1]);
        }
    }
}

/// Conflicts are named as a set: three (0,2)-pairs over three dimensions
/// cannot hold together in base 2 (any two can), wherever their lines
/// stand; an unrelated pair is left out of the set; each member is needed
/// (drop one and the rest solve, checked by counting points); a proof over
/// upper-triangular matrices says when full ones solve.
#[test]
fn an_infeasible_spec_names_a_minimal_conflicting_set() {
    let lines = [
        "[[net]]\ndims = [\"a\", \"b\"]\n",
        "[[net]]\ndims = [\"b\", \"c\"]\n",
        "[[net]]\ndims = [\"a\", \"c\"]\n",
        "[[net]]\ndims = [\"c\", \"d\"]\n",
    ];
    let head = "m = 8\ndims = [\"a\", \"b\", \"c\", \"d\"]\n";
    let mut sets = Vec::new();
    for order in [[0, 1, 2, 3], [3, 2, 1, 0], [2, 3, 0, 1], [1, 3, 2, 0]] {
        let text: String = head.to_string() + &order.iter().map(|&i| lines[i]).collect::<String>();
        let spec = parse_spec(&text, "conflict.toml").unwrap();
        let Err(Error::Infeasible {
            reason, conditions, ..
        }) = solve(&spec, &SolveOptions::default(), &|_| {})
        else {
            panic!("{text}: not infeasible");
        };
        assert!(reason.contains("each is needed"), "{reason}");
        let mut names: Vec<String> = conditions
            .iter()
            .map(|c| c.split(" (line").next().unwrap().to_string())
            .collect();
        names.sort();
        sets.push(names);
    }
    assert!(sets.iter().all(|s| *s == sets[0]), "{sets:?}");
    assert_eq!(sets[0], ["`net a b`", "`net a c`", "`net b c`"]);
    // Every member is needed: without it the rest (and the unrelated pair)
    // solve, checked by the counting oracle.
    for drop in 0..3 {
        let text: String = head.to_string()
            + &(0..4)
                .filter(|&i| i != drop)
                .map(|i| lines[i])
                .collect::<String>();
        let spec = parse_spec(&text, "rest.toml").unwrap();
        let sol = solve(&spec, &SolveOptions::default(), &|_| {})
            .unwrap_or_else(|e| panic!("{text}: {e}"));
        brute_check(&sol.net, &spec, &sol.report);
    }
    // Five dimensions, every pair t <= 1: no upper-triangular solution,
    // and the message says full matrices solve; they do.
    let text = "m = 10\ndims = 5\n[[net]]\ndims = \"all-pairs\"\nt = 1\n";
    let spec = parse_spec(text, "five.toml").unwrap();
    let Err(Error::Infeasible {
        reason, conditions, ..
    }) = solve(&spec, &SolveOptions::default(), &|_| {})
    else {
        panic!("five pairs: not infeasible");
    };
    assert_eq!(conditions.len(), 10, "{reason}");
    assert!(
        reason.contains("`structure = \"full\"` these conditions solve"),
        "{reason}"
    );
    let full = parse_spec(&format!("structure = \"full\"\n{text}"), "full.toml").unwrap();
    let sol = solve(&full, &SolveOptions::default(), &|_| {}).unwrap();
    brute_check(&sol.net, &full, &sol.report);
}

/// Bounded by default: a cap cuts a run without a time limit as a time
/// limit would (the best net so far, its cut saying how far it got), but
/// does not switch it to the anytime mode: with room to spare the same net
/// as without a cap. Off a terminal `--quiet` says one line when it
/// starts (the passes it plans and the cap) and one when it ends.
#[test]
fn a_run_without_a_time_limit_is_capped_and_says_so() {
    let spec = parse_spec(
        &std::fs::read_to_string(spec_path("pathtracer.toml")).unwrap(),
        "pathtracer.toml",
    )
    .unwrap();
    let capped = |secs: f64| SolveOptions {
        cap: Some(std::time::Duration::from_secs_f64(secs)),
        ..SolveOptions::default()
    };
    // pathtracer takes about 5 s here: a 1.5 s cap cuts its passes (on a
    // machine slow enough to be still constructing, it is exit 4).
    match solve(&spec, &capped(1.5), &|_| {}) {
        Ok(sol) => {
            let cut = sol.cut.as_ref().expect("cut by the cap");
            assert_eq!(cut.passes_planned, Some(2), "{cut:?}");
            brute_check(&sol.net, &spec, &sol.report);
        }
        Err(Error::TimeLimit { .. }) => {}
        Err(e) => panic!("{e}"),
    }
    let spec = parse_spec("m = 10\ndims = 4\n[[net]]\ndims = [0, 1]\n", "small.toml").unwrap();
    let free = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    let roomy = solve(&spec, &capped(600.0), &|_| {}).unwrap();
    assert_eq!(free.net, roomy.net);
    assert!(roomy.cut.is_none());
    let out = genmat(&[
        "solve",
        &spec_path("default.toml"),
        "-o",
        "/dev/null",
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(0));
    let err = stderr(&out);
    let lines: Vec<&str> = err.lines().collect();
    assert_eq!(lines.len(), 2, "{err}");
    assert!(
        lines[0].contains("2 improvement passes") && lines[0].contains("capped at 600 s"),
        "{err}"
    );
    assert!(lines[1].starts_with("genmat: solved"), "{err}");
}

/// `explain`: each row's "without it" is what `solve` gives for the spec
/// with that condition's line removed, measured by the verifier; Sobol's
/// verdict is the independent checker's; the CLI prints a row per hard
/// condition and valid JSON.
#[test]
fn explain_prices_every_ask_as_solve_and_verify_see_it() {
    let lines = [
        "[[net]]\ndims = [0, 1]\n",
        "[[net]]\ndims = [2, 3]\n",
        "[[net]]\ndims = [0, 1, 4]\nt = 1\n",
        "[[net]]\ndims = [3, 4]\nweight = 0.5\n",
    ];
    let head = "m = 10\ndims = 5\n";
    let text: String = head.to_string() + &lines.concat();
    let spec = parse_spec(&text, "ex.toml").unwrap();
    let ex = genmat::solve::explain(&spec, &SolveOptions::default()).unwrap();
    assert_eq!(ex.asks.len(), 3, "one row per hard condition");
    let sobol =
        DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &[0, 1, 2, 3, 4], 10, 10).unwrap();
    for a in &ex.asks {
        let rest: String = head.to_string()
            + &lines
                .iter()
                .enumerate()
                .filter(|&(i, _)| i != a.condition)
                .map(|(_, l)| *l)
                .collect::<String>();
        let variant = parse_spec(&rest, "rest.toml").unwrap();
        let (merit, written) = expected_variant_merit(&spec, &variant, &SolveOptions::default());
        assert_eq!(a.dropped.as_written_net, written, "{}", a.name);
        for (q, o) in &merit.unwrap().by_order {
            assert_eq!(
                a.dropped.final_size[q],
                (*o.max.last().unwrap(), *o.sum.last().unwrap()),
                "{}: order {q}",
                a.name
            );
        }
        let c = &spec.conditions()[a.condition];
        assert_eq!(
            a.sobol_meets,
            Some(genmat::verify::spec_check::check_condition(&sobol, c).ok)
        );
    }
    // Sorted by what dropping buys: the dropped variants' merits ascend.
    assert!(
        ex.asks
            .windows(2)
            .all(|w| w[0].dropped.primary <= w[1].dropped.primary)
    );
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ex.toml");
    std::fs::write(&p, &text).unwrap();
    let out = genmat(&["explain", p.to_str().unwrap(), "--threads", "2"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let table = String::from_utf8(out.stdout).unwrap();
    assert_eq!(
        table
            .lines()
            .filter(|l| l.starts_with("| ") && !l.starts_with("| line"))
            .count(),
        3,
        "{table}"
    );
    let out = genmat(&["explain", p.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["asks"].as_array().unwrap().len(), 3);
}

/// What `explain` must show for a variant of `spec` (hard conditions a
/// subset of the spec's, or looser): the merit, measured by the checker,
/// of the better of the variant's own solve and the spec as written's
/// net on the variant's merit (the variant's own on a tie; the written
/// net when the variant's search finds none), and whether it is the
/// written net's.
fn expected_variant_merit(
    spec: &genmat::spec::Spec,
    variant: &genmat::spec::Spec,
    options: &SolveOptions,
) -> (Option<genmat::verify::merit::MeritReport>, bool) {
    use genmat::verify::spec_check::check_spec;
    let written = solve(spec, options, &|_| {}).unwrap().net;
    let written = check_spec(&written, variant, None).unwrap();
    assert!(
        written.hard_ok(),
        "the written net meets the variant's asks"
    );
    let own = match solve(variant, options, &|_| {}) {
        Ok(sol) => check_spec(&sol.net, variant, None).unwrap(),
        Err(Error::TimeLimit { .. }) => return (written.merit, true),
        Err(e) => panic!("{e}"),
    };
    assert!(own.hard_ok());
    match (&own.merit, &written.merit) {
        (Some(o), Some(w)) if (w.primary, w.secondary) < (o.primary, o.secondary) => {
            (written.merit, true)
        }
        _ => (own.merit, false),
    }
}

/// `explain --study`: each variant's error ratio is what the report's
/// study (`run_study`, the same cases and replicate seeds) measures for
/// the net `solve` gives the variant spec, Owen-scrambled, over
/// Owen-scrambled Sobol'; the CLI prints it and refuses a study the spec
/// cannot carry.
#[test]
fn explain_with_a_study_prices_asks_in_the_error() {
    use genmat::eval::samplers::NetSampler;
    use genmat::eval::{IntegrandKind, Sampler, Study, run_study};
    let lines = ["[[net]]\ndims = [0, 1]\n", "[[net]]\ndims = [2, 3]\n"];
    let head = "m = 10\ndims = 4\n";
    let text = head.to_string() + &lines.concat();
    let spec = parse_spec(&text, "ex.toml").unwrap();
    let study = Study {
        integrands: vec![IntegrandKind::Gaussian, IntegrandKind::GenzProductPeak],
        dims: vec![2, 4],
        log2_n: 4..=12,
        replicates: 4,
        seed: 5,
        scene: Default::default(),
    };
    let ex =
        genmat::solve::explain_with_study(&spec, &SolveOptions::default(), Some(&study)).unwrap();
    assert_eq!(ex.study_log2_n, Some((4, 10)), "N cut to the spec's 2^m");
    let mut fitted = study.clone();
    fitted.log2_n = 4..=10;
    for a in &ex.asks {
        let rest = head.to_string() + lines[1 - a.condition];
        let variant = parse_spec(&rest, "rest.toml").unwrap();
        let net = solve(&variant, &SolveOptions::default(), &|_| {})
            .unwrap()
            .net;
        let samplers: Vec<Box<dyn Sampler>> = vec![
            Box::new(NetSampler::owen("variant", net)),
            Box::new(NetSampler::sobol(true)),
        ];
        let rows = run_study(&samplers, &fitted, &|_| {}).unwrap();
        assert_eq!(a.dropped.errors.len(), 4, "2 integrands x 2 dims");
        for e in &a.dropped.errors {
            let of = |sampler: &str| -> Vec<f64> {
                rows.iter()
                    .filter(|r| {
                        r.sampler == sampler && r.integrand == e.integrand && r.dims == e.dims
                    })
                    .map(|r| r.rmse)
                    .collect()
            };
            let (v, b) = (of("variant"), of("sobol-owen"));
            assert_eq!(v.len(), 7);
            let logs: f64 = v.iter().zip(&b).map(|(x, y)| (x / y).ln()).sum();
            let want = (logs / v.len() as f64).exp();
            assert!(
                (e.ratio - want).abs() < 1e-9 * want,
                "{} {}D: {} against {want}",
                e.integrand,
                e.dims,
                e.ratio
            );
        }
        let all = a.dropped.errors.iter().map(|e| e.ratio.ln()).sum::<f64>() / 4.0;
        assert!((a.dropped.error_ratio.unwrap() - all.exp()).abs() < 1e-12);
    }
    // Sorted by the error without each ask, lowest first.
    assert!(
        ex.asks
            .windows(2)
            .all(|w| w[0].dropped.error_ratio <= w[1].dropped.error_ratio)
    );
    assert!(
        ex.summary.contains("In the study's error"),
        "{}",
        ex.summary
    );

    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("ex.toml");
    std::fs::write(&p, &text).unwrap();
    let st = dir.path().join("study.toml");
    std::fs::write(
        &st,
        "integrands = [\"gaussian\"]\ndims = [2]\nmax_log2_n = 8\nreplicates = 2\n",
    )
    .unwrap();
    let explain_study = || {
        genmat(&[
            "explain",
            p.to_str().unwrap(),
            "--study",
            st.to_str().unwrap(),
        ])
    };
    let out = explain_study();
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let table = String::from_utf8(out.stdout).unwrap();
    assert!(table.contains("N = 2^4..2^8 and gaussian 2D"), "{table}");
    assert_eq!(table.matches("err ").count(), 1 + 2 * 2, "{table}");
    // A case of more dimensions than the spec has, and --quick alone.
    std::fs::write(&st, "integrands = [\"gaussian\"]\ndims = [8]\n").unwrap();
    let out = explain_study();
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("needs 8 dimensions; the spec has 4"),
        "{}",
        stderr(&out)
    );
    let out = genmat(&["explain", p.to_str().unwrap(), "--quick"]);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
}

/// `explain` on every bundled spec and every MatBuilder profile (at
/// effort 0, so the cap only ends a hard search that has not met its
/// conditions): a row per hard condition, and each solved "without it" is
/// what `solve` gives for the spec without that condition, measured by
/// the verifier; the infeasible profile is exit 3's error with its
/// conflicts named. The cap is 60 s: most variants solve in well under a
/// second, but `pathtracer.toml` without its pixel pair leaves the t <= 1
/// time triple a block of its own, whose search takes 1.5–10 s by seed
/// (8 s at the spec's seed 7, on 2 threads), and a variant cut by the cap
/// would report the net as written where the uncut solve has its own.
#[test]
fn explain_works_on_every_bundled_spec_and_profile() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("constraints");
    let mut files: Vec<std::path::PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .chain(std::fs::read_dir(dir.join("matbuilder")).unwrap())
        .map(|e| e.unwrap().path())
        .filter(|p| {
            let name = p.file_name().unwrap().to_string_lossy().into_owned();
            name.ends_with(".txt") || (name.ends_with(".toml") && p.parent().unwrap() == dir)
        })
        .collect();
    files.sort();
    assert_eq!(files.len(), 17, "4 specs and 13 profiles: {files:?}");
    let options = SolveOptions {
        effort: 0.0,
        cap: Some(std::time::Duration::from_secs(60)),
        threads: Some(2),
        ..SolveOptions::default()
    };
    // A variant explain solved within the cap solves the same way again
    // (at effort 0 the cap only ends a search that has not yet met the
    // hard conditions); a loaded machine must not cut the second run.
    let again = SolveOptions {
        cap: Some(std::time::Duration::from_secs(120)),
        ..options.clone()
    };
    let mut checked = 0;
    for f in &files {
        let name = f.display().to_string();
        let spec = parse_spec(&std::fs::read_to_string(f).unwrap(), &name).unwrap();
        let hard: Vec<usize> = (0..spec.conditions().len())
            .filter(|&i| spec.conditions()[i].is_hard())
            .collect();
        let ex = match genmat::solve::explain(&spec, &options) {
            Ok(ex) => ex,
            Err(Error::Infeasible { conditions, .. }) => {
                assert!(name.ends_with("optimal_control.txt"), "{name}");
                assert!(!conditions.is_empty(), "{name}");
                continue;
            }
            Err(e) => panic!("{name}: {e}"),
        };
        assert_eq!(ex.asks.len(), hard.len(), "{name}");
        let mut rows: Vec<usize> = ex.asks.iter().map(|a| a.condition).collect();
        rows.sort();
        assert_eq!(rows, hard, "{name}: one row per hard condition");
        for a in &ex.asks {
            assert_eq!(a.dropped.outcome, genmat::solve::Outcome::Solved, "{name}");
            let mut rest = spec.conditions().to_vec();
            rest.remove(a.condition);
            let variant = spec.with_conditions(rest);
            let (merit, written) = expected_variant_merit(&spec, &variant, &again);
            assert_eq!(a.dropped.as_written_net, written, "{name}: {}", a.name);
            if let Some(merit) = merit {
                for (q, o) in &merit.by_order {
                    assert_eq!(
                        a.dropped.final_size[q],
                        (*o.max.last().unwrap(), *o.sum.last().unwrap()),
                        "{name}: without {}, order {q}",
                        a.name
                    );
                }
            }
            checked += 1;
        }
    }
    assert!(checked > 50, "{checked} rows checked");
}

/// A projection of order <= 4 far above Joe–Kuo Sobol' is named: the
/// spec asks only for (0,2) pixel and light pairs and leaves its pixel +
/// lens + light projections to the default merit (pairs and triples), so
/// order 4 goes to chance. Every reported t is the counting oracle's.
#[test]
fn projections_far_above_sobol_are_named() {
    let text = "m = 16\ndims = [\"pixel_x\", \"pixel_y\", \"lens_u\", \"lens_v\", \"light_u\", \"light_v\"]\n\
                [[net]]\ndims = [\"pixel_x\", \"pixel_y\"]\n[[net]]\ndims = [\"light_u\", \"light_v\"]\n";
    let spec = parse_spec(text, "lp.toml").unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    let far = genmat::solve::far_above_sobol(&spec, &sol.net).unwrap();
    assert!(!far.is_empty());
    let sobol =
        DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &[0, 1, 2, 3, 4, 5], 16, 16).unwrap();
    for r in far.iter().take(4) {
        assert!(r.net_t > r.base_t + 2, "{r:?}");
        assert_eq!(
            brute::t_value(&sol.net.with_cols(r.k).unwrap(), &r.dims).unwrap(),
            r.net_t,
            "{r:?}"
        );
        assert_eq!(
            brute::t_value(&sobol.with_cols(r.k).unwrap(), &r.dims).unwrap(),
            r.base_t,
            "{r:?}"
        );
    }
    assert!(
        far.windows(2)
            .all(|w| w[0].net_t - w[0].base_t >= w[1].net_t - w[1].base_t)
    );
}

/// The default merit scores order 4 over the groups the conditions name
/// together and every four consecutive dimensions (written out here by
/// hand for `default.toml`), at `DEFAULT_GROUP_WEIGHT`; `groups = false`,
/// explicit orders and a listed group change that as documented.
#[test]
fn the_default_merit_scores_the_scene_s_groups_of_four() {
    let path = spec_path("default.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let spec = parse_spec(&text, &path).unwrap();
    let mr = spec.merit().unwrap();
    assert_eq!(mr.orders(), &[2, 3, 4]);
    assert_eq!(mr.weight_of(4), genmat::spec::DEFAULT_GROUP_WEIGHT);
    // Pairs (0 1) (2 3) (5 6) (7 8), the time triple (0 1 4), the 4-D
    // (0 1 2 3): unions of two pairs, and the windows 0123 .. 5678.
    // The soft cross pairs (0 2) and (1 3) add their unions with the pairs
    // and the triple: 0124 0134 0256 0278 1356 1378; the soft 4-D groups of
    // the shadow are groups themselves: 0245 2456.
    let want: Vec<Vec<usize>> = vec![
        vec![0, 1, 2, 3],
        vec![0, 1, 2, 4],
        vec![0, 1, 3, 4],
        vec![0, 1, 5, 6],
        vec![0, 1, 7, 8],
        vec![0, 2, 4, 5],
        vec![0, 2, 5, 6],
        vec![0, 2, 7, 8],
        vec![1, 2, 3, 4],
        vec![1, 3, 5, 6],
        vec![1, 3, 7, 8],
        vec![2, 3, 4, 5],
        vec![2, 3, 5, 6],
        vec![2, 3, 7, 8],
        vec![2, 4, 5, 6],
        vec![3, 4, 5, 6],
        vec![4, 5, 6, 7],
        vec![5, 6, 7, 8],
    ];
    assert_eq!(mr.projections(4), want);
    let off = parse_spec(&format!("{text}\n[merit]\ngroups = false\n"), "off").unwrap();
    assert_eq!(off.merit().unwrap().orders(), &[2, 3]);
    let explicit = parse_spec(&format!("{text}\n[merit]\norders = [2, 3]\n"), "o").unwrap();
    assert_eq!(explicit.merit().unwrap().orders(), &[2, 3]);
    let listed = parse_spec(
        &format!(
            "{text}\n[merit]\ngroups = [[\"time\", \"light_u\", \"light_v\", \"pixel_x\"]]\ngroup_weight = 3\n"
        ),
        "listed",
    )
    .unwrap();
    let mr = listed.merit().unwrap();
    assert_eq!(mr.projections(4), vec![vec![0, 4, 5, 6]]);
    assert_eq!(mr.weight_of(4), 3.0);
}

/// Two (0,2)-pairs oriented to commute with their internal solution
/// have first rows dependent on many columns: pixel + lens had t_k =
/// k - 3 at k = 4..9 on `default.toml` (seed 1) and `pathtracer.toml`.
/// The solver counts a group of four with dependent first rows as a clash
/// (src/solve/lines.rs); checked here by counting points per elementary
/// interval, at every prefix from 6 to 9. The spec is `default.toml`
/// without its soft cross pairs, the asks the trap was found on: with
/// them seeds 2–4 have t = k - 3 at k = 6 and 7 (not at 8 and 9), the
/// price the cross pairs' early columns pay there (BENCHMARKS.md, "The
/// render at 16 spp: the lens's cross pairs").
#[test]
fn pixel_and_lens_do_not_share_a_first_digit_parity() {
    let path = spec_path("default.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let cut = text
        .find("[[net]]                       # defocus")
        .expect("the cross pairs");
    let spec = parse_spec(&text[..cut], &path).unwrap();
    for seed in [1, 2] {
        let opts = SolveOptions {
            seed: Some(seed),
            ..SolveOptions::default()
        };
        let net = solve(&spec, &opts, &|_| {}).unwrap().net;
        for k in 6..=9 {
            let t = brute::t_value(&net.with_cols(k).unwrap(), &[0, 1, 2, 3]).unwrap();
            assert!(t < k - 3, "seed {seed}: pixel + lens t = {t} at k = {k}");
        }
    }
}

/// A time limit shorter than the merit's evaluations is not overrun by
/// them: `dims = 21201`, m = 2, `--time-limit 1` took 19.5 s (quadratic
/// look-ups and three full evaluations of 340,000 pairs). The solve now
/// leaves the merit out, says so, and the net still meets the spec. The
/// limit is 0.05 s: one evaluation is timed at about 0.1 s on 2 cores, so
/// three are six times the limit (at 0.2 s the margin was 1.5x, and a
/// loaded machine once timed it under the threshold).
#[test]
fn a_merit_slower_than_the_time_limit_is_left_out_and_said() {
    let spec = parse_spec("base = 2\nm = 2\ndims = 21201\n", "wide.toml").unwrap();
    let options = SolveOptions {
        time_limit: Some(std::time::Duration::from_secs_f64(0.05)),
        threads: Some(2),
        ..SolveOptions::default()
    };
    let sol = solve(&spec, &options, &|_| {}).unwrap();
    assert!(
        sol.warnings.iter().any(|w| w
            .message
            .contains("the merit was neither optimised nor measured")),
        "{:?}",
        sol.warnings
    );
    assert!(sol.report.merit.is_none());
    assert_eq!(sol.net.n_dims(), 21201);
    // A small spec under the same limit keeps its merit.
    let small = parse_spec("base = 2\nm = 8\ndims = 6\n", "small.toml").unwrap();
    let sol = solve(&small, &options, &|_| {}).unwrap();
    assert!(sol.report.merit.is_some());
    assert!(
        sol.warnings
            .iter()
            .all(|w| !w.message.contains("neither optimised"))
    );
}

/// The degenerate-pair check stops at a deadline after its first 8192
/// pairs, and what it found is what the whole check finds among them
/// (pairs less than 32 apart, in order, as `pairs` lists them).
#[test]
fn the_degenerate_pair_check_stops_at_its_deadline() {
    use genmat::verify::degenerate::{pairs, pairs_until};
    let n = 400;
    let dims: Vec<usize> = (0..n).collect();
    let net = DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &dims, 8, 8).unwrap();
    let all = pairs(&net, &dims);
    let cut = pairs_until(&net, &dims, Some(std::time::Instant::now()));
    let listed: usize = (0..n).map(|i| (n - 1 - i).min(31)).sum();
    assert_eq!((cut.checked, cut.total), (8192, listed));
    // Position of (a, b) in the list: pairs by first dimension, then by
    // the second, less than 32 apart.
    let at = |a: usize, b: usize| (0..a).map(|i| (n - 1 - i).min(31)).sum::<usize>() + b - a - 1;
    let want: Vec<_> = all
        .iter()
        .filter(|d| at(d.dims[0], d.dims[1]) < 8192)
        .cloned()
        .collect();
    assert!(
        !want.is_empty() && want.len() < all.len(),
        "{} of {}",
        want.len(),
        all.len()
    );
    assert_eq!(cut.found, want);
    assert_eq!(pairs_until(&net, &dims, None).found, all);
}

/// `compare` streams its projections in chunks of 16,384 and folds them:
/// over 44,850 pairs and 4,960 triples (several chunks) its rows and its
/// ten worst regressions are what the t-values of every projection at
/// once give, folded here. (It held them all before: 2.4 GB for 4,096
/// dimensions.)
#[test]
fn compare_folds_its_chunks_into_what_all_projections_give() {
    use genmat::verify::merit::t_profile;
    use std::collections::BTreeMap;
    let m = 10;
    let table = genmat::JoeKuoTable::embedded();
    let base_dims: Vec<usize> = (0..300).collect();
    let baseline = DigitalNet::sobol(table, &base_dims, m, m).unwrap();
    // The net: its first 150 dimensions other Sobol' ones (many pairs
    // better, many worse than the baseline's), 0 and 1 alike; the rest the
    // baseline's own. So the largest t at the larger prefixes is in the
    // first chunks, not in the last (pairs of the last 155 dimensions).
    let mut shuffled: Vec<usize> = (0..300)
        .map(|d| if d < 150 { (d * 7 + 3) % 301 + 300 } else { d })
        .collect();
    shuffled[1] = shuffled[0];
    let net = DigitalNet::sobol(table, &shuffled, m, m).unwrap();
    let dims: Vec<usize> = (0..300).collect();
    let cmp =
        genmat::verify::compare::compare(&net, &baseline, &dims, &[2], 1, m, Some(2)).unwrap();
    let small: Vec<usize> = (0..32).collect();
    let cmp3 =
        genmat::verify::compare::compare(&net, &baseline, &small, &[3, 2], 4, m, Some(2)).unwrap();
    for (cmp, dims, orders, from) in [(&cmp, &dims, vec![2], 1), (&cmp3, &small, vec![2, 3], 4)] {
        let all: BTreeMap<usize, Vec<Vec<usize>>> = orders
            .iter()
            .map(|&q| {
                let mut out = Vec::new();
                let mut idx: Vec<usize> = (0..q).collect();
                loop {
                    out.push(idx.iter().map(|&i| dims[i]).collect());
                    if !genmat::combin::next_combination(&mut idx, dims.len()) {
                        break (q, out);
                    }
                }
            })
            .collect();
        let a = t_profile(&net, all.clone(), from, m, Some(2)).unwrap();
        let b = t_profile(&baseline, all.clone(), from, m, Some(2)).unwrap();
        let mut want_rows = Vec::new();
        for &q in &orders {
            for k in from..=m {
                let (ta, tb) = (a.at(q, k), b.at(q, k));
                let by = |f: fn(&usize, &usize) -> bool| {
                    ta.iter().zip(tb).filter(|(x, y)| f(x, y)).count()
                };
                want_rows.push((
                    q,
                    k,
                    ta.len(),
                    *ta.iter().max().unwrap(),
                    ta.iter().sum::<usize>(),
                    *tb.iter().max().unwrap(),
                    tb.iter().sum::<usize>(),
                    by(|x, y| x < y),
                    by(|x, y| x == y),
                    by(|x, y| x > y),
                ));
            }
        }
        let got_rows: Vec<_> = cmp
            .rows
            .iter()
            .map(|r| {
                (
                    r.order, r.k, r.count, r.net_max, r.net_sum, r.base_max, r.base_sum, r.better,
                    r.equal, r.worse,
                )
            })
            .collect();
        assert_eq!(got_rows, want_rows);
        assert!(want_rows.iter().any(|r| r.7 > 0) && want_rows.iter().any(|r| r.9 > 0));
        // The ten worst at the last prefix: largest excess, lower order,
        // then dimensions.
        let mut worst: Vec<(usize, usize, Vec<usize>)> = Vec::new();
        for &q in &orders {
            for ((p, &x), &y) in all[&q].iter().zip(a.at(q, m)).zip(b.at(q, m)) {
                if x > y {
                    worst.push((x - y, q, p.clone()));
                }
            }
        }
        worst.sort_by(|r, s| s.0.cmp(&r.0).then(r.1.cmp(&s.1)).then(r.2.cmp(&s.2)));
        worst.truncate(10);
        let got: Vec<_> = cmp
            .regressions
            .iter()
            .map(|r| (r.net_t - r.base_t, r.dims.len(), r.dims.clone()))
            .collect();
        assert_eq!(got, worst);
        assert_eq!(worst.len(), 10);
    }
}

/// A large effort under a short time limit does not score every
/// candidate of the first placement: `--effort 1000 --time-limit 0.3` on
/// the default spec took 110 s (32,000 orientations a block, each
/// scored); now the candidates past the deadline are left unscored and
/// the net still meets the spec.
#[test]
fn a_large_effort_does_not_outlast_the_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e.json");
    let start = std::time::Instant::now();
    let o = genmat(&[
        "solve",
        &spec_path("default.toml"),
        "-o",
        out.to_str().unwrap(),
        "--quiet",
        "--time-limit",
        "0.3",
        "--effort",
        "1000",
        "--threads",
        "2",
    ]);
    let secs = start.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
    assert!(secs < 10.0, "{secs:.1} s");
    let v = genmat(&[
        "verify",
        out.to_str().unwrap(),
        "--spec",
        &spec_path("default.toml"),
    ]);
    assert_eq!(v.status.code(), Some(0), "{}", stderr(&v));
}

/// Two more of issue 30's reproducers under a short time limit, by what
/// the solve says: 24 dimensions with `orders = [2, 3, 4]` (12,926
/// projections, about 0.6 s an evaluation on 2 cores; 27–39 s at
/// `--time-limit 1` once) leave the merit out, and 4,000 dimensions with
/// `merit = false` (the degenerate-pair check of 123,504 pairs took
/// 1.6 s past the limit) cut that check at the deadline.
#[test]
fn extreme_specs_say_what_the_time_limit_left_out() {
    let dir = tempfile::tempdir().unwrap();
    for (text, limit, says) in [
        (
            "base = 2\nm = 16\ndims = 24\n[merit]\norders = [2, 3, 4]\n",
            "0.1",
            "the merit was neither optimised nor measured",
        ),
        (
            "base = 2\nm = 20\ndims = 4000\nmerit = false\n",
            "0.05",
            "the time limit ended the check for degenerate pairs after 8192 of its 123504 pairs",
        ),
    ] {
        let p = dir.path().join("x.toml");
        std::fs::write(&p, text).unwrap();
        let out = dir.path().join("x.json");
        let o = genmat(&[
            "solve",
            p.to_str().unwrap(),
            "-o",
            out.to_str().unwrap(),
            "--time-limit",
            limit,
            "--threads",
            "2",
        ]);
        assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
        assert!(stderr(&o).contains(says), "{text}: {}", stderr(&o));
        assert!(out.exists());
    }
}

/// The conflict search of an infeasible spec keeps to a time limit: the
/// sweep found `default.toml` with its soft 4-D group made hard (its
/// `weight` line dropped) at `--time-limit 0.1` ending after 0.98 s alone
/// and 1.4 s under load, as the search of minimal conflicts took its own
/// 3 s budget. Now it ends by the limit plus half a second, saying the set
/// may not be minimal; the contract is the limit plus a second.
#[test]
fn the_conflict_search_keeps_to_the_time_limit() {
    let text = std::fs::read_to_string(
        Path::new(env!("CARGO_MANIFEST_DIR")).join("constraints/default.toml"),
    )
    .unwrap()
    .replace("weight = 1.0\n", "");
    let spec = parse_spec(&text, "hard_group.toml").unwrap();
    let options = SolveOptions {
        time_limit: Some(std::time::Duration::from_secs_f64(0.1)),
        threads: Some(1),
        ..SolveOptions::default()
    };
    let start = std::time::Instant::now();
    let err = solve(&spec, &options, &|_| {}).unwrap_err();
    let secs = start.elapsed().as_secs_f64();
    match &err {
        Error::Infeasible { conditions, .. } => {
            assert!(
                conditions
                    .iter()
                    .any(|c| c.contains("pixel_x pixel_y lens_u lens_v")),
                "{err}"
            );
        }
        other => panic!("{other}"),
    }
    // The contract allows 1.1 s; the search's own end is at 0.6 s (the
    // old 3 s budget took 0.98 s here alone).
    assert!(secs < 0.8, "{secs:.2} s at a 0.1 s limit: {err}");
}

/// Solve `text` within a wall-clock cap of `secs` seconds (an error past
/// it), checked by the counting oracle.
fn solve_within(text: &str, case: &str, secs: f64) {
    let spec = parse_spec(text, case).unwrap();
    let options = SolveOptions {
        cap: Some(std::time::Duration::from_secs_f64(secs)),
        ..Default::default()
    };
    let sol = solve(&spec, &options, &|_| {}).unwrap_or_else(|e| panic!("{case}: {e}"));
    brute_check(&sol.net, &spec, &sol.report);
}

#[test]
fn a_condition_asked_only_from_a_late_prefix_is_found() {
    // A t <= 1 triple from k = 10 beside a (0,2)-pair: the search as
    // written left nine columns free and found no net in 120 s (every
    // prefix from k = 1 takes milliseconds, and is a solution).
    let text = "m = 12\nrows = 12\nmerit = false\ndims = 3\n\
                [[net]]\ndims = [0, 1]\n\
                [[net]]\ndims = [0, 1, 2]\nt = 1\nfrom = 10\n";
    solve_within(text, "late triple", 10.0);
}

#[test]
fn a_profile_with_a_condition_left_out_still_solves() {
    // MatBuilder's rendering profile without `net 4 0 1`: the busiest
    // dimension (6) as the identity left one part of five dimensions, and
    // no net in 60 s; dimension 4 leaves parts of two and three.
    let path = spec_path("matbuilder/rendering.txt");
    let text: String = std::fs::read_to_string(&path)
        .unwrap()
        .lines()
        .filter(|l| l.trim() != "net 4 0 1")
        .map(|l| format!("{l}\n"))
        .collect();
    assert!(text.contains("net 4 2 3"), "the profile changed");
    solve_within(&text, "rendering without net 4 0 1", 10.0);
}

/// A block's further internal solutions are optional, and a search's cost
/// is heavy-tailed: this block (a (0,2)-pair inside a t <= 2 triple asked
/// from k = 3, as `explain` loosens a t <= 1 ask) found its first solution
/// in 18 nodes and, before its further searches were capped by the
/// first's nodes, spent 5031 backtracks and 90 s on the later ones. The
/// net still meets both asks, by the independent checker and the
/// verifier's t of the triple.
#[test]
fn a_block_s_further_searches_are_capped_by_its_first() {
    let text = "m = 16\ndims = 5\nseed = 50\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [0, 1, 4]\nt = 2\nfrom = 3\n";
    let spec = parse_spec(text, "capped").unwrap();
    let sol = solve(&spec, &SolveOptions::default(), &|_| {}).unwrap();
    assert!(
        sol.stats.backtracks < 100,
        "{} backtracks",
        sol.stats.backtracks
    );
    let check = genmat::verify::spec_check::check_spec(&sol.net, &spec, None).unwrap();
    assert!(check.hard_ok());
    let t = genmat::verify::t_value(&sol.net, &[0, 1, 4]).unwrap();
    assert!(t <= 2, "t = {t}");
}

/// A block that Joe–Kuo Sobol' meets gives way to Sobol' when its first
/// search is hard: a t <= 1 triple over 3 dimensions at m = 24, which
/// Sobol's first three dimensions meet (a (1,3)-sequence), took 32 s and
/// 1385 backtracks to search (m = 32: 119 s); now its search stops after
/// a few nodes a column and the block is Sobol's. At effort 0 the net is
/// the first solution, so it is Joe–Kuo's matrices, and the verifier
/// counts t = 1 over the three. A time limit that cuts the search first
/// gives way to Sobol' too: exit 0 with a net, not exit 4.
#[test]
fn a_hard_block_that_sobol_meets_takes_sobol() {
    let text = "m = 24\ndims = 3\n[[net]]\ndims = [0, 1, 2]\nt = 1\n";
    let spec = parse_spec(text, "triple").unwrap();
    let options = SolveOptions {
        effort: 0.0,
        ..SolveOptions::default()
    };
    let sol = solve(&spec, &options, &|_| {}).unwrap();
    let sobol = DigitalNet::sobol(genmat::JoeKuoTable::embedded(), &[0, 1, 2], 24, 24).unwrap();
    assert_eq!(sol.net, sobol);
    let report = genmat::verify::verify(
        &sol.net,
        &genmat::verify::VerifyOptions {
            max_order: 3,
            ..Default::default()
        },
        &|_| {},
    )
    .unwrap();
    assert_eq!(report.t, Some(1));
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("triple.toml");
    std::fs::write(&p, text).unwrap();
    let out_path = dir.path().join("out.json");
    let out = genmat(&[
        "solve",
        p.to_str().unwrap(),
        "--time-limit",
        "0.5",
        "-o",
        out_path.to_str().unwrap(),
        "--quiet",
    ]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    assert!(out_path.exists());
}
