//! `genmat export --to joe-kuo`: the direction numbers of a Sobol' net,
//! checked by a Bratley–Fox generator written here from the file alone
//! (Bratley and Fox, ACM TOMS 14 (1988), Algorithm 659: v_c = m_c / 2^c
//! for c <= s, then v_c = a_1 v_{c-1} ^ .. ^ a_{s-1} v_{c-s+1} ^ v_{c-s}
//! ^ v_{c-s} / 2^s; point n is the XOR of v_c over the set bits of n),
//! point for point against `genmat points` of the original net, and by
//! genmat's own reader.

mod util;

use std::path::Path;

use util::*;

/// The points 0..n of a direction-number file as 32-bit integers, by the
/// recurrence alone: dimension 0 the identity, one line `d s a m_1..m_s`
/// per further dimension.
fn bratley_fox(text: &str, m: usize, n: u64) -> Vec<Vec<u32>> {
    let mut dirs: Vec<Vec<u32>> = vec![(0..m).map(|c| 1u32 << (31 - c)).collect()];
    for line in text.lines() {
        let line = line.split('#').next().unwrap().trim();
        if line.is_empty() || line.starts_with('d') {
            continue;
        }
        let v: Vec<u64> = line
            .split_whitespace()
            .map(|t| t.parse().unwrap())
            .collect();
        let (s, a, ms) = (v[1] as usize, v[2], &v[3..]);
        assert_eq!(ms.len(), s, "{line}");
        let mut d: Vec<u32> = Vec::with_capacity(m);
        for c in 0..m {
            let x = if c < s {
                (ms[c] as u32) << (31 - c)
            } else {
                let mut x = d[c - s] ^ (d[c - s] >> s);
                for k in 1..s {
                    if (a >> (s - 1 - k)) & 1 == 1 {
                        x ^= d[c - k];
                    }
                }
                x
            };
            d.push(x);
        }
        dirs.push(d);
    }
    (0..n)
        .map(|i| {
            dirs.iter()
                .map(|d| {
                    (0..m)
                        .filter(|&c| i >> c & 1 == 1)
                        .fold(0u32, |x, c| x ^ d[c])
                })
                .collect()
        })
        .collect()
}

fn points_u32(args: &[&str], n: u64) -> Vec<Vec<u32>> {
    let mut a = vec!["points"];
    a.extend_from_slice(args);
    let ns = n.to_string();
    a.extend_from_slice(&["-n", &ns, "--format", "u32"]);
    let o = genmat(&a);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    stdout(&o)
        .lines()
        .map(|l| l.split_whitespace().map(|t| t.parse().unwrap()).collect())
        .collect()
}

fn export_jk(args: &[&str], to: &Path) -> String {
    let mut a = vec!["export"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["--to", "joe-kuo", "-o", to.to_str().unwrap()]);
    let o = genmat(&a);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
    std::fs::read_to_string(to).unwrap()
}

#[test]
fn a_sobol_net_round_trips_through_its_direction_numbers() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("net.json");
    // 300 dimensions (degrees up to 11) at m = 16, 32 rows.
    export_sobol_json(&net, "0-299", "16");
    let jk = dir.path().join("net.jk");
    let text = export_jk(&[net.to_str().unwrap()], &jk);
    // Joe–Kuo's own lines: the table's first lines, as published.
    let table = std::fs::read_to_string(data("../../data/new-joe-kuo-6.21201")).unwrap();
    let published: Vec<&str> = table.lines().skip(1).take(299).collect();
    let written: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.starts_with('d'))
        .collect();
    assert_eq!(written.len(), 299);
    for (w, p) in written.iter().zip(&published) {
        let w: Vec<&str> = w.split_whitespace().collect();
        let p: Vec<&str> = p.split_whitespace().collect();
        assert_eq!(w, p);
    }
    let n = 1 << 12;
    let want = points_u32(&[net.to_str().unwrap()], n);
    assert_eq!(bratley_fox(&text, 16, n), want);
    // genmat reads it back: the same points at m = 16.
    assert_eq!(points_u32(&[jk.to_str().unwrap(), "--m", "16"], n), want);
}

#[test]
fn dimensions_out_of_joe_kuo_s_order_find_their_polynomials() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("picked.json");
    // Position i holds another dimension's matrix: its polynomial is not
    // the one Joe–Kuo give position i, and is found in the table.
    export_sobol_json(&net, "0,9,4,30,200,7", "20");
    let text = export_jk(&[net.to_str().unwrap()], &dir.path().join("picked.jk"));
    let n = 1 << 13;
    assert_eq!(
        bratley_fox(&text, 20, n),
        points_u32(&[net.to_str().unwrap()], n)
    );
}

#[test]
fn a_net_that_is_not_sobol_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let designed = dir.path().join("designed.json");
    solve_base3_net(&designed);
    let out = dir.path().join("x.jk");
    let o = genmat(&[
        "export",
        designed.to_str().unwrap(),
        "--to",
        "joe-kuo",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("base 2"), "{}", stderr(&o));
    assert!(!out.exists(), "no half-written file");
    // Base 2, dimension 0 the identity, dimension 1 not a Sobol' matrix.
    let net = dir.path().join("net.json");
    export_sobol_json(&net, "0-2", "8");
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&net).unwrap()).unwrap();
    v["matrices"][1]["columns"][3] = v["matrices"][2]["columns"][3].clone();
    std::fs::write(&net, v.to_string()).unwrap();
    let o = genmat(&[
        "export",
        net.to_str().unwrap(),
        "--to",
        "joe-kuo",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("dimension 1 is not the Sobol' matrix"),
        "{}",
        stderr(&o)
    );
    assert!(!out.exists());
}

#[test]
fn searched_direction_numbers_extend_past_the_scored_m() {
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("sobol.toml");
    std::fs::write(
        &spec,
        "construction = \"sobol\"\nm = 10\ndims = 30\nmerit = false\n\n[sobol]\ncandidates = 8\n",
    )
    .unwrap();
    let spec = spec.to_str().unwrap();
    let jk = dir.path().join("found.jk");
    let json = dir.path().join("found.json");
    for (to, out) in [("joe-kuo", &jk), ("json", &json)] {
        let o = genmat(&[
            "solve",
            spec,
            "--quiet",
            "--to",
            to,
            "-o",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
    }
    let text = std::fs::read_to_string(&jk).unwrap();
    // The solved net at m = 10 is the table's first 10 columns...
    let n = 1 << 10;
    let at10 = points_u32(&[json.to_str().unwrap()], n);
    assert_eq!(bratley_fox(&text, 10, n), at10);
    // ... and the table goes on: 2^14 points at m = 14, read by genmat,
    // equal the recurrence's.
    let n = 1 << 14;
    assert_eq!(
        points_u32(&[jk.to_str().unwrap(), "--m", "14"], n),
        bratley_fox(&text, 14, n)
    );
    // Bad combinations are named with their line.
    for (body, words) in [
        (
            "construction = \"sobol\"\nm = 8\ndims = 3\n[[net]]\ndims = [0, 1]\n",
            "no [[net]] conditions",
        ),
        (
            "construction = \"sobol\"\nbase = 3\nm = 8\ndims = 3\n",
            "a base other than 2",
        ),
        (
            "m = 8\ndims = 3\n[sobol]\ncandidates = 4\n",
            "needs construction = \"sobol\"",
        ),
        (
            "construction = \"lattice\"\nm = 8\ndims = 3\n",
            "unknown construction",
        ),
        ("construction = \"sobol\"\nm = 8\ndims = 30000\n", "21201"),
        (
            "construction = \"sobol\"\nm = 8\ndims = 3\n[sobol]\ncriterion = \"d10\"\n",
            "criterion = \"d10\": expected \"t-sums\" or \"d1\" to \"d9\"",
        ),
        (
            "construction = \"sobol\"\nm = 8\ndims = 3\n[sobol]\ncriterion = \"D6\"\n",
            "(Joe and Kuo's D^(q)",
        ),
    ] {
        let p = dir.path().join("bad.toml");
        std::fs::write(&p, body).unwrap();
        let o = genmat(&[
            "solve",
            p.to_str().unwrap(),
            "--quiet",
            "-o",
            dir.path().join("x.json").to_str().unwrap(),
        ]);
        assert_eq!(o.status.code(), Some(2), "{body}: {}", stderr(&o));
        assert!(stderr(&o).contains(words), "{body}: {}", stderr(&o));
    }
}

/// The bundled spec, cut by a time limit: the dimensions the search did
/// not reach keep Joe–Kuo's numbers, and the table is whole.
#[test]
fn the_bundled_direction_spec_under_a_time_limit_writes_a_whole_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("dirs.txt");
    let spec = data("../../constraints/sobol/directions.toml");
    let o = genmat(&[
        "solve",
        spec.to_str().unwrap(),
        "--time-limit",
        "0.3",
        "--to",
        "joe-kuo",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("the time limit stopped"),
        "{}",
        stderr(&o)
    );
    let text = std::fs::read_to_string(&out).unwrap();
    let lines: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with(['#', 'd']))
        .collect();
    assert_eq!(lines.len(), 199);
    let table = std::fs::read_to_string(data("../../data/new-joe-kuo-6.21201")).unwrap();
    let last = table.lines().nth(199).unwrap();
    assert_eq!(
        lines[198].split_whitespace().collect::<Vec<_>>(),
        last.split_whitespace().collect::<Vec<_>>()
    );
}

/// `--time-limit` holds on the largest direction searches (issue 30's
/// promise, a wall time of at most the limit plus a second): from scratch
/// over all 21201 dimensions with Property A, and improving 4000 (whose
/// pairs alone take half a minute) at m = 64.
#[test]
fn the_largest_direction_searches_keep_to_the_time_limit() {
    let dir = tempfile::tempdir().unwrap();
    for (body, lines) in [
        (
            "construction = \"sobol\"\nm = 32\ndims = 21201\nmerit = false\n[sobol]\nstart = \"scratch\"\nproperty_a = 1111\n",
            21200,
        ),
        (
            "construction = \"sobol\"\nm = 64\ndims = 4000\nmerit = false\n",
            3999,
        ),
    ] {
        let spec = dir.path().join("big.toml");
        std::fs::write(&spec, body).unwrap();
        let out = dir.path().join("big.jk");
        let start = std::time::Instant::now();
        let o = genmat(&[
            "solve",
            spec.to_str().unwrap(),
            "--time-limit",
            "0.5",
            "--quiet",
            "--to",
            "joe-kuo",
            "-o",
            out.to_str().unwrap(),
        ]);
        let secs = start.elapsed().as_secs_f64();
        assert!(o.status.success(), "{}", stderr(&o));
        // The contract is 1.5 s alone on the machine; the suite runs its
        // tests side by side, so this asks 2.5 s (without the bound the
        // first took minutes, the second half a minute).
        assert!(secs < 2.5, "{body}: {secs:.2} s at --time-limit 0.5");
        let text = std::fs::read_to_string(&out).unwrap();
        let n = text.lines().filter(|l| !l.starts_with(['#', 'd'])).count();
        assert_eq!(n, lines, "{body}");
    }
}

/// The improving search in steps, as `genmat.dist.directions` drives it
/// over a cluster: each dimension's candidates judged from a table rebuilt
/// from the initial numbers alone and the judge the state gives (what a
/// worker gets), in two halves, then the choice on the state the improver
/// holds. The table is the one `search` finds in one process, and the
/// search changed some dimensions (else the equality would say nothing).
#[test]
fn the_improving_search_in_steps_is_the_search() {
    use genmat::solve::directions::{
        DirectionOptions, Improver, Start, judge_candidates, search, table_with_initials,
    };
    let options = DirectionOptions {
        dims: 60,
        m: 12,
        candidates: 16,
        seed: 3,
        start: Start::JoeKuo,
        passes: 2,
        ..Default::default()
    };
    let whole = search(&options, &|_| {}).unwrap();
    let mut steps = Improver::new(&options).unwrap().unwrap();
    let mut kept = 0;
    for _ in 0..steps.passes() {
        for j in 1..steps.n_dims() {
            let cands = steps.candidates(j);
            let table = table_with_initials(&steps.initials()).unwrap();
            let judge = steps.judge_of(j);
            let (a, b) = cands.split_at(cands.len() / 2);
            let mut deltas = judge_candidates(&table, &judge, a).unwrap();
            deltas.extend(judge_candidates(&table, &judge, b).unwrap());
            kept += usize::from(steps.choose_by_deltas(j, &deltas).unwrap().is_some());
        }
    }
    let stepped = steps.finish();
    assert_eq!(stepped.table, whole.table);
    assert_eq!(stepped.scores, whole.scores);
    let jk = genmat::JoeKuoTable::embedded();
    let changed = (0..59)
        .filter(|&d| whole.table.entries()[d].initial != jk.entries()[d].initial)
        .count();
    assert!(
        changed > 0 && kept >= changed,
        "{changed} changed, {kept} kept"
    );
    // A judge of another table, or a wrong count, is an error.
    let mut again = Improver::new(&options).unwrap().unwrap();
    let small = table_with_initials(&again.initials()[..30]).unwrap();
    assert!(judge_candidates(&small, &again.judge_of(5), &again.candidates(5)).is_err());
    let n = again.candidates(5).len();
    assert!(again.choose_by_deltas(5, &vec![None; n + 1]).is_err());
}
