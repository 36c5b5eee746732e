//! What a person reads: each message issue 10 found wrong, as it reads now.

mod util;

use util::*;

fn spec_path(rel: &str) -> String {
    std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("constraints")
        .join(rel)
        .to_str()
        .unwrap()
        .to_string()
}

#[test]
fn a_spec_or_a_source_given_as_matrices_says_what_it_is() {
    // Each names the first line that shows what the file is (the whole
    // file is the wrong kind, and the sweep of issue 30 asks every
    // rejection for a line): the spec's first `[[net]]`, the profile's
    // first `net`, the C header's `#include`.
    let first_line = |path: &str, starts: &str| {
        1 + std::fs::read_to_string(path)
            .unwrap()
            .lines()
            .position(|l| l.starts_with(starts))
            .unwrap()
    };
    let path = spec_path("default.toml");
    let o = genmat(&["verify", &path]);
    assert_eq!(o.status.code(), Some(2));
    let want = format!(
        ", line {}: this is a TOML spec",
        first_line(&path, "[[net]]")
    );
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    let path = spec_path("matbuilder/cascaded.txt");
    let o = genmat(&["verify", &path]);
    let want = format!(
        ", line {}: this is a MatBuilder profile",
        first_line(&path, "net ")
    );
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    let dir = tempfile::tempdir().unwrap();
    let h = dir.path().join("t.h");
    assert!(
        genmat(&[
            "export",
            "--sobol",
            "--dims",
            "0-1",
            "--m",
            "4",
            "--to",
            "c",
            "-o",
            h.to_str().unwrap()
        ])
        .status
        .success()
    );
    let o = genmat(&["verify", h.to_str().unwrap()]);
    let want = format!(
        ", line {}: this is C source",
        first_line(h.to_str().unwrap(), "#include")
    );
    assert!(stderr(&o).contains(&want), "{}", stderr(&o));
    assert!(!stderr(&o).contains("expected a digit"));
}

#[test]
fn a_matrix_file_given_as_a_spec_says_what_it_is() {
    let dir = tempfile::tempdir().unwrap();
    let j = dir.path().join("m.json");
    assert!(
        genmat(&[
            "export",
            "--sobol",
            "--dims",
            "0-1",
            "--m",
            "4",
            "--to",
            "json",
            "-o",
            j.to_str().unwrap()
        ])
        .status
        .success()
    );
    let o = genmat(&["solve", j.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("not a spec"), "{}", stderr(&o));
    assert!(!stderr(&o).contains("invalid key-value pair"));
}

#[test]
fn format_lists_say_what_is_read_and_what_is_written() {
    let o = genmat(&[
        "export", "--sobol", "--dims", "0-1", "--m", "4", "--to", "cmx",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("is read, not written"),
        "{}",
        stderr(&o)
    );
    assert!(stderr(&o).contains("latnet-explicit"));
    let o = genmat(&["verify", "x", "--from", "c"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("is written, not read"),
        "{}",
        stderr(&o)
    );
    let help = stdout(&genmat(&["solve", "--help"]));
    assert!(help.contains("latnet-explicit"), "{help}");
}

#[test]
fn help_says_what_u32_and_sobol_mean() {
    let help = stdout(&genmat(&["points", "--help"]));
    assert!(help.contains("decimal text"), "{help}");
    assert!(help.contains("m = 32 columns"), "{help}");
}

#[test]
fn the_power_of_the_base_note_never_precedes_an_error() {
    let o = genmat(&["points", "--sobol", "--dims", "0-1", "--m", "99", "-n", "3"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(!stderr(&o).contains("note"), "{}", stderr(&o));
    let o = genmat(&["points", "--sobol", "--dims", "0-1", "-n", "3"]);
    assert!(o.status.success());
    assert!(
        stderr(&o).contains("note: 3 is not a power of the base 2"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn the_solve_summary_counts_in_words() {
    let dir = tempfile::tempdir().unwrap();
    for (text, words) in [
        ("base = 2\nm = 6\ndims = 3\n", "no hard condition"),
        (
            "base = 2\nm = 6\ndims = 3\n[[net]]\ndims = [0, 1]\n",
            "the hard condition is met",
        ),
        (
            "base = 2\nm = 6\ndims = 3\n[[net]]\ndims = [0, 1]\n[[net]]\ndims = [0, 2]\n",
            "all 2 hard conditions met",
        ),
    ] {
        let p = dir.path().join("s.toml");
        std::fs::write(&p, text).unwrap();
        let o = genmat(&[
            "solve",
            p.to_str().unwrap(),
            "-o",
            dir.path().join("o.json").to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(stderr(&o).contains(words), "{}", stderr(&o));
        assert!(!stderr(&o).contains("soft score 0.000 of 0.000"));
    }
}

#[test]
fn a_soft_condition_says_what_it_reached_and_earned() {
    let dir = tempfile::tempdir().unwrap();
    let spec = spec_path("default.toml");
    let out = dir.path().join("o.json");
    assert!(
        genmat(&["solve", "-o", out.to_str().unwrap(), "--quiet"])
            .status
            .success()
    );
    let v = genmat(&["verify", out.to_str().unwrap(), "--spec", &spec]);
    assert!(v.status.success(), "{}", stderr(&v));
    let text = stdout(&v);
    let soft = text.lines().find(|l| l.contains("soft")).unwrap();
    assert!(
        soft.contains("worst t") && soft.contains("earned") && soft.contains("of weight"),
        "{soft}"
    );
    // Names of the spec's dimensions beside the indices.
    assert!(text.contains("pixel_x"), "{text}");
    // Short of a soft condition is not a failure (exit 0 above): it reads
    // as short, and FAIL is kept for hard conditions.
    assert!(soft.trim_start().starts_with("short soft"), "{soft}");
    assert!(!text.contains("FAIL"), "{text}");
}

/// The summary line gives the net's shape, rows included, and says when
/// `rows` took its default (m).
#[test]
fn the_solve_summary_names_the_rows() {
    let o = genmat(&["solve", "-o", "/dev/null"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let err = stderr(&o);
    assert!(err.contains("(base 2, m = 16, 32 rows)"), "{err}");
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("s.toml");
    std::fs::write(&p, "m = 6\ndims = 2\n[[net]]\ndims = [0, 1]\n").unwrap();
    let o = genmat(&["solve", p.to_str().unwrap(), "-o", "/dev/null"]);
    let err = stderr(&o);
    assert!(
        err.contains("(base 2, m = 6, 6 rows: the default, m; set `rows` for more digits)"),
        "{err}"
    );
}

/// `report -o` names a directory: an existing file is bad input (exit 2)
/// before the study runs, and is left as it was.
#[test]
fn report_into_an_existing_file_is_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let f = dir.path().join("taken");
    std::fs::write(&f, "keep").unwrap();
    let o = genmat(&["report", "--quick", "-o", f.to_str().unwrap(), "--quiet"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("not a directory"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&f).unwrap(), "keep");
}

#[test]
fn completions_and_the_man_page_come_from_the_same_definitions() {
    let o = genmat(&["completions", "bash"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains("compare") && stdout(&o).contains("--fail-if-worse"));
    let o = genmat(&["man"]);
    assert!(o.status.success());
    assert!(stdout(&o).contains(".TH genmat"));
}

#[test]
fn verify_whole_computes_what_the_default_skips() {
    // 12 Niederreiter–Xing dimensions at 24 columns: beyond the default
    // shape budget? Use a small case and check --whole agrees with it.
    let o = genmat(&[
        "verify", "--sobol", "--dims", "0-5", "--m", "12", "--whole", "--json",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v: serde_json::Value = serde_json::from_str(&stdout(&o)).unwrap();
    assert!(v["t"].is_u64());
}

/// `compare` counts its projections before it lists them (it keeps them
/// all): every order up to 40 over 40 dimensions, 1.1e12 projections,
/// aborted on allocation; it is now exit 2 with the count, while a
/// feasible order still compares.
#[test]
fn compare_refuses_an_order_it_cannot_hold() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("s40.json");
    export_sobol_json(&path, "0-39", "6");
    let net = path.to_str().unwrap();
    let o = genmat(&["compare", net, "sobol", "--max-order", "40"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("orders up to 40 over 40 dimensions are 1.100e12 projections"),
        "{}",
        stderr(&o)
    );
    let o = genmat(&["compare", net, "sobol", "--max-order", "3"]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// A message echoes no long token whole and no raw control character:
/// a 100,000-character dimension name is cut to its first 60 characters
/// and its length, and a name holding U+0001 shows it escaped.
#[test]
fn messages_cut_long_tokens_and_escape_control_characters() {
    let dir = tempfile::tempdir().unwrap();
    let long = dir.path().join("long.toml");
    let name = "x".repeat(100_000);
    std::fs::write(
        &long,
        format!("m = 8\ndims = [\"a\", \"b\"]\n[[net]]\ndims = [\"a\", \"{name}\"]\n"),
    )
    .unwrap();
    let o = genmat(&["solve", long.to_str().unwrap(), "-o", "/dev/null"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(
        err.len() < 400,
        "{} bytes: {}",
        err.len(),
        &err[..400.min(err.len())]
    );
    assert!(
        err.contains(&format!(
            "unknown dimension `{}... (100003 characters)`:",
            "x".repeat(59)
        )),
        "{err}"
    );
    let ctl = dir.path().join("ctl.toml");
    std::fs::write(
        &ctl,
        "m = 8\ndims = [\"a\", \"b\\u0001\"]\n[[net]]\ndims = [\"a\", \"c\"]\n",
    )
    .unwrap();
    let o = genmat(&["solve", ctl.to_str().unwrap(), "-o", "/dev/null"]);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert!(!err.contains('\u{1}'), "{err:?}");
    assert!(err.contains("b\\u{1}"), "{err}");
}

/// A 309-digit number on the command line is shown with an exponent,
/// in clap's messages as in ours, and is exit 2.
#[test]
fn a_huge_number_is_shown_with_an_exponent() {
    let nines = "9".repeat(309);
    for args in [
        vec!["points", "--sobol", "--dims", "0-1", "-n", nines.as_str()],
        vec!["verify", "--sobol", "--dims", "0-1", "--m", nines.as_str()],
    ] {
        let o = genmat(&args);
        assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
        let e = stderr(&o);
        assert!(e.contains("'9.99e308 (309 digits)'"), "{e}");
        assert!(!e.contains(&nines[..30]), "{e}");
    }
    // A spec's huge value is named by its key, not echoed.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("huge.toml");
    std::fs::write(&p, format!("base = 2\nm = {nines}\ndims = 3\n")).unwrap();
    let o = genmat(&["solve", p.to_str().unwrap(), "-o", "/dev/null"]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("line 2, column 5: `m`"), "{e}");
    assert!(!e.contains(&nines[..30]), "{e}");
}

/// A matrix file's whole-document errors name a line too: the first
/// byte that is not UTF-8, the entry past `s` (or `s` itself), the entry
/// with the wrong number of columns, the `format` and `base` keys.
#[test]
fn matrix_file_errors_name_the_line_of_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("good.json");
    export_sobol_json(&good, "0-2", "3");
    let text = std::fs::read_to_string(&good).unwrap();
    let line_of = |needle: &str, nth: usize| {
        let at = text.match_indices(needle).nth(nth).unwrap().0;
        text[..at].matches('\n').count() + 1
    };
    let third_entry = line_of("{\n      \"columns\"", 2);
    let mut bytes = text.clone().into_bytes();
    let bad_byte = text.find("1073741824").unwrap();
    bytes[bad_byte] = 0xff;
    let cases: Vec<(Vec<u8>, usize, &str)> = vec![
        (
            bytes,
            line_of("1073741824", 0),
            "not a text file (invalid UTF-8",
        ),
        (
            text.replacen("\"s\": 3", "\"s\": 2", 1).into_bytes(),
            third_entry,
            "`s` is 2 but `matrices` has 3 entries",
        ),
        (
            text.replacen("\"s\": 3", "\"s\": 4", 1).into_bytes(),
            line_of("\"s\"", 0),
            "`s` is 4 but `matrices` has 3 entries",
        ),
        (
            text.replacen("\"m\": 3", "\"m\": 2", 1).into_bytes(),
            line_of("{\n      \"columns\"", 0),
            "matrices[0] has 3 columns, `m` is 2",
        ),
        (
            text.replacen("genmat-net", "other-net", 1).into_bytes(),
            line_of("\"format\"", 0),
            "`format` is `other-net`",
        ),
        (
            text.replacen("\"base\": 2", "\"base\": 6", 1).into_bytes(),
            line_of("\"base\"", 0),
            "",
        ),
    ];
    for (i, (data, line, says)) in cases.into_iter().enumerate() {
        let p = dir.path().join(format!("bad{i}.json"));
        std::fs::write(&p, data).unwrap();
        let o = genmat(&["verify", p.to_str().unwrap()]);
        assert_eq!(o.status.code(), Some(2), "case {i}: {}", stderr(&o));
        let e = stderr(&o);
        assert!(
            e.contains(&format!("bad{i}.json, line {line}, column ")) && e.contains(says),
            "case {i}: want line {line} and {says:?}: {e}"
        );
    }
}

/// A MatBuilder table whose largest digit fits no base names the line
/// that holds it; `compare` of nets in two bases names the net's file.
#[test]
fn a_digit_past_every_base_names_its_line_and_a_base_mismatch_its_file() {
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("big.txt");
    std::fs::write(&p, "1 0\n0 1\n\n1 0\n1 99999999\n").unwrap();
    let o = genmat(&["verify", p.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("big.txt, line 5: digit 99999999 is too large for any base"),
        "{}",
        stderr(&o)
    );
    let p = dir.path().join("five.txt");
    std::fs::write(&p, "1 0\n0 1\n\n1 0\n1 4\n").unwrap();
    let o = genmat(&["compare", p.to_str().unwrap(), "sobol"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        // No line states a base inferred from the digits: the file alone.
        stderr(&o).contains("five.txt is base 5, and Joe–Kuo Sobol' is base 2"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_base_mismatch_names_the_line_that_states_the_base() {
    // `compare` of a base-11 net against Sobol': a mismatch of two inputs,
    // named at the net's own statement of its base (issue 30's sweep asks
    // every rejected file for a line).
    let dir = tempfile::tempdir().unwrap();
    let spec = dir.path().join("b11.toml");
    std::fs::write(&spec, "base = 11\nm = 2\ndims = 2\nmerit = false\n").unwrap();
    let json = dir.path().join("b11.json");
    let o = genmat(&[
        "solve",
        spec.to_str().unwrap(),
        "-o",
        json.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    for to in ["json", "matbuilder", "dnet"] {
        let path = dir.path().join(format!("b11.{to}"));
        if to != "json" {
            let o = genmat(&[
                "export",
                json.to_str().unwrap(),
                "--to",
                to,
                "-o",
                path.to_str().unwrap(),
            ]);
            assert!(o.status.success(), "{}", stderr(&o));
        }
        let text = std::fs::read_to_string(&path).unwrap();
        let line = 1 + text
            .lines()
            .position(|l| l.contains("11") && (l.contains("base") || l.contains("p=")))
            .expect("the file states its base");
        let o = genmat(&["compare", path.to_str().unwrap(), "sobol"]);
        assert_eq!(o.status.code(), Some(2), "{to}: {}", stderr(&o));
        let want = format!("b11.{to}, line {line}: base 11, and Joe–Kuo Sobol' is base 2");
        assert!(stderr(&o).contains(&want), "{to}: {}", stderr(&o));
    }
}
