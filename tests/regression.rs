//! One test per reproducer of issue 9 (bad or extreme inputs that
//! panicked, hung, ate memory, replaced files or gave the wrong exit code),
//! each named for the bug it pins. Every run here is bounded in time and
//! in memory (`ulimit -v`), so an allocation before validation fails the
//! test instead of the machine.

mod util;

use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use util::*;

/// Run genmat with at most `mem_mb` MB of address space and `secs`
/// seconds; returns the output and the time taken.
fn bounded(args: &[&str], mem_mb: u64, secs: u64) -> (Output, Duration) {
    let start = Instant::now();
    let mut child = Command::new("sh")
        .arg("-c")
        .arg(format!("ulimit -v {}; exec \"$0\" \"$@\"", mem_mb * 1024))
        .arg(env!("CARGO_BIN_EXE_genmat"))
        .args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("sh runs");
    // Read both pipes while waiting, so a chatty child never blocks.
    let mut so = child.stdout.take().unwrap();
    let mut se = child.stderr.take().unwrap();
    let ro = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut so, &mut v).unwrap();
        v
    });
    let re = std::thread::spawn(move || {
        let mut v = Vec::new();
        std::io::Read::read_to_end(&mut se, &mut v).unwrap();
        v
    });
    let status = loop {
        if let Some(st) = child.try_wait().unwrap() {
            break st;
        }
        if start.elapsed() > Duration::from_secs(secs) {
            let _ = child.kill();
            panic!("{args:?} ran over {secs} s");
        }
        std::thread::sleep(Duration::from_millis(20));
    };
    let out = Output {
        status,
        stdout: ro.join().unwrap(),
        stderr: re.join().unwrap(),
    };
    (out, start.elapsed())
}

/// Exit code 2, a message, no panic, within the bounds.
fn bad_input(args: &[&str], words: &str) {
    let (out, _) = bounded(args, 1500, 20);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
    assert!(!err.contains("panicked"), "{args:?}: {err}");
    assert!(err.contains(words), "{args:?}: {err}");
}

fn write(dir: &tempfile::TempDir, name: &str, text: &str) -> String {
    let p = dir.path().join(name);
    std::fs::write(&p, text).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn dims_up_to_u64_max_is_exit_2_in_every_subcommand() {
    let list = "0-18446744073709551615";
    bad_input(
        &["points", "--sobol", "--dims", list, "-n", "4"],
        "more than",
    );
    bad_input(
        &["verify", "--sobol", "--dims", list, "--m", "4"],
        "more than",
    );
    bad_input(
        &[
            "export", "--sobol", "--dims", list, "--m", "4", "--to", "json",
        ],
        "more than",
    );
    bad_input(
        &["plot", "--sobol", "--dims", list, "--t-heatmap"],
        "more than",
    );
}

#[test]
fn dims_up_to_u32_max_is_refused_before_allocating() {
    bad_input(
        &["verify", "--sobol", "--dims", "0-4294967295", "--m", "4"],
        "more than",
    );
    bad_input(
        &["points", "--sobol", "--dims", "0-21201", "-n", "4"],
        "dimension 21201 does not exist",
    );
}

#[test]
fn a_time_limit_of_1e300_is_exit_2() {
    bad_input(
        &["solve", "--time-limit", "1e300", "--quiet"],
        "at most 604800",
    );
    bad_input(&["solve", "--time-limit=-1", "--quiet"], "above 0");
}

#[test]
fn toml_dims_of_u64_max_or_ten_billion_are_exit_2_at_once() {
    let dir = tempfile::tempdir().unwrap();
    for n in ["18446744073709551615", "10000000000", "100000"] {
        let p = write(&dir, "d.toml", &format!("base = 2\nm = 8\ndims = {n}\n"));
        let (out, took) = bounded(&["solve", &p, "--quiet"], 500, 10);
        assert_eq!(out.status.code(), Some(2), "{n}: {}", stderr(&out));
        assert!(stderr(&out).contains("at most 21201"), "{}", stderr(&out));
        assert!(took < Duration::from_secs(2), "{n}: {took:?}");
    }
}

#[test]
fn matbuilder_s_of_u64_max_or_a_billion_is_exit_2_at_once() {
    let dir = tempfile::tempdir().unwrap();
    for s in ["18446744073709551615", "1000000000"] {
        let p = write(&dir, "p.txt", &format!("p=2\ns={s}\nm=8\nnet 0 1\n"));
        bad_input(&["solve", &p, "--quiet"], "line 2");
    }
}

#[test]
fn a_soboljk_header_of_u64_max_or_a_billion_dims_is_exit_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(data("latnet/sobol_jk6_s3_m4_eval.soboljk.txt")).unwrap();
    for s in ["18446744073709551615", "1000000000"] {
        let p = write(
            &dir,
            "j.txt",
            &text.replacen("3    # s = 3", &format!("{s}    # s"), 1),
        );
        bad_input(&["verify", &p], "j.txt, line 4");
    }
}

#[test]
fn verify_of_5000_sobol_dims_stays_small() {
    let (out, _) = bounded(
        &["verify", "--sobol", "--dims", "0-4999", "--m", "10"],
        400,
        120,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("12497500"), "{}", stdout(&out));
}

#[test]
fn verify_of_the_whole_joe_kuo_table_at_m_2_runs() {
    let (out, _) = bounded(
        &[
            "verify",
            "--sobol",
            "--dims",
            "0-21200",
            "--m",
            "2",
            "--threads",
            "2",
        ],
        400,
        300,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    let s = stdout(&out);
    assert!(s.contains("224730600"), "{s}");
    assert!(s.contains("listed; max and sum cover all of them"), "{s}");
}

#[test]
fn a_headerless_matbuilder_file_with_a_huge_digit_returns_at_once() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "m.txt", "1 0\n0 18446744073709551556\n");
    let (out, took) = bounded(&["verify", &p], 200, 10);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("too large for any base"),
        "{}",
        stderr(&out)
    );
    assert!(took < Duration::from_secs(2), "{took:?}");
}

#[test]
fn a_hundred_thousand_threads_is_exit_2() {
    bad_input(
        &["verify", "--sobol", "--dims", "0-3", "--threads", "100000"],
        "threads = 100000",
    );
    bad_input(&["solve", "--threads", "0", "--quiet"], "threads = 0");
}

#[test]
fn a_200_dim_all_triples_spec_is_refused_in_milliseconds() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "t.toml",
        "base = 2\nm = 16\ndims = 200\n[[net]]\ndims = \"all-triples\"\nt = 4\n",
    );
    let (out, took) = bounded(&["solve", &p, "--time-limit", "1"], 500, 10);
    assert_eq!(out.status.code(), Some(2), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("at most 100000 conditions"),
        "{}",
        stderr(&out)
    );
    assert!(took < Duration::from_secs(1), "{took:?}");
    // A large spec that is accepted still holds to its time limit.
    let p = write(
        &dir,
        "t30.toml",
        "base = 2\nm = 16\ndims = 30\n[[net]]\ndims = \"all-triples\"\nt = 4\n",
    );
    let (out, took) = bounded(&["solve", &p, "--time-limit", "1"], 1500, 30);
    assert_eq!(out.status.code(), Some(4), "{}", stderr(&out));
    // The limit plus the final check, on a machine the other tests load.
    assert!(took < Duration::from_secs(5), "{took:?}");
}

#[test]
fn two_dims_fixed_to_the_identity_plus_a_pair_net_is_exit_3() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(
        &dir,
        "f.toml",
        "base = 2\nm = 8\ndims = 2\n[[fixed]]\ndim = 0\nmatrix = \"identity\"\n[[fixed]]\ndim = 1\nmatrix = \"identity\"\n[[net]]\ndims = [0, 1]\n",
    );
    let out = genmat(&["solve", &p, "--quiet"]);
    assert_eq!(out.status.code(), Some(3), "{}", stderr(&out));
    assert!(
        stderr(&out).contains("given matrices only"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn matbuilder_headers_that_disagree_with_the_body_are_errors() {
    let dir = tempfile::tempdir().unwrap();
    let p = write(&dir, "a.txt", "# p=3\n# s=2\n# m=2\n1 0\n0 1\n");
    bad_input(&["verify", &p], "s=2, but 1 matrix follows");
    let p = write(&dir, "b.txt", "# p=3\n# s=1\n# m=3\n1 0\n0 1\n");
    bad_input(&["verify", &p], "m=3, but the rows have 2 digits");
    // What genmat writes reads back.
    let out = dir.path().join("w.txt");
    let o = genmat(&[
        "export",
        "--sobol",
        "--dims",
        "0-2",
        "--m",
        "5",
        "--to",
        "matbuilder",
        "-o",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(genmat(&["verify", out.to_str().unwrap()]).status.success());
}

#[test]
fn sobol_m_0_and_rows_1000_are_errors_not_coerced() {
    bad_input(
        &["points", "--sobol", "--dims", "0-1", "--m", "0", "-n", "4"],
        "--m 0",
    );
    bad_input(
        &[
            "points", "--sobol", "--dims", "0-1", "--rows", "1000", "-n", "4",
        ],
        "--rows 1000",
    );
    bad_input(
        &[
            "points", "--sobol", "--dims", "0-1", "--rows", "65", "-n", "4",
        ],
        "--rows 65",
    );
}

#[test]
fn a_plot_shape_of_u64_max_is_exit_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.svg");
    bad_input(
        &[
            "plot",
            "--sobol",
            "--dims",
            "0,1",
            "--m",
            "4",
            "--shape",
            "18446744073709551615,1",
            "-o",
            out.to_str().unwrap(),
        ],
        "too many grid lines",
    );
    assert!(!out.exists());
}

#[test]
fn unknown_keys_inside_a_json_matrix_entry_are_rejected() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("g.json");
    assert!(
        genmat(&[
            "export",
            "--sobol",
            "--dims",
            "0-1",
            "--m",
            "3",
            "--to",
            "json",
            "-o",
            good.to_str().unwrap()
        ])
        .status
        .success()
    );
    let text = std::fs::read_to_string(&good).unwrap();
    let bad = text.replacen("\"columns\"", "\"colour\": 3, \"columns\"", 1);
    let p = write(&dir, "b.json", &bad);
    bad_input(&["verify", &p], "unknown key `colour`");
}

/// A column that is no 64-bit unsigned integer is named by its place
/// and value, at its line (it was serde's "did not match any variant of
/// untagged enum JsonMatrix", with no line); base-3 digits the same.
#[test]
fn a_bad_json_column_is_named_at_its_line() {
    let dir = tempfile::tempdir().unwrap();
    let good = dir.path().join("g.json");
    export_sobol_json(&good, "0-1", "4");
    let text = std::fs::read_to_string(&good).unwrap();
    // Dimension 1's second column, on its own line.
    let second = text.match_indices("3221225472").next().unwrap().0;
    let line = text[..second].matches('\n').count() + 1;
    for (value, shown) in [
        ("-3221225472", "columns[1] = -3221225472"),
        ("3221225472.5", "columns[1] = 3221225472.5"),
        (
            "18446744073709551616",
            "columns[1] = 1.8446744073709552e+19",
        ),
    ] {
        let bad = text.replacen("3221225472", value, 1);
        let p = write(&dir, "b.json", &bad);
        let (out, _) = bounded(&["verify", &p], 1500, 20);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(2), "{err}");
        assert!(err.contains(&format!("line {line}, column")), "{err}");
        assert!(
            err.contains(&format!(
                "matrices[1]: {shown}: expected an integer from 0 to"
            )),
            "{err}"
        );
    }
    // Base 3: a digit, at its line.
    let base3 = |d: &str| {
        format!(
            "{{\"format\": \"genmat-net\", \"version\": \"0.1.0\", \"base\": 3, \"m\": 2,\n\"rows\": 2, \"s\": 1, \"matrices\": [\n{{\"rows\": [[1, 0],\n[0, {d}]]}}]}}\n"
        )
    };
    let p = write(&dir, "ok3.json", &base3("2"));
    assert!(genmat(&["verify", &p]).status.success());
    let p = write(&dir, "bad3.json", &base3("-2"));
    let (out, _) = bounded(&["verify", &p], 1500, 20);
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("line 4, column 5"), "{err}");
    assert!(
        err.contains("matrices[0]: rows[1][1] = -2: expected an integer from 0 to"),
        "{err}"
    );
}

#[test]
fn a_condition_named_with_json_punctuation_round_trips() {
    // The JSON writer once pretty-printed by replacing `},{` in the text.
    let dir = tempfile::tempdir().unwrap();
    let spec = write(
        &dir,
        "s.toml",
        "base = 2\nm = 6\ndims = 3\n[[net]]\ndims = [0, 1]\nname = \"pair},{x\"\n",
    );
    let out = dir.path().join("o.json");
    let o = genmat(&["solve", &spec, "-o", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let v = genmat(&["verify", out.to_str().unwrap(), "--spec", &spec]);
    assert!(v.status.success(), "{}", stderr(&v));
    let parsed: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&out).unwrap()).unwrap();
    assert_eq!(parsed["verified"]["conditions"][0]["name"], "pair},{x");
}

#[test]
fn the_report_json_is_not_written_when_the_output_fails() {
    let dir = tempfile::tempdir().unwrap();
    let report = dir.path().join("r.json");
    let o = genmat(&[
        "solve",
        "--quiet",
        "-o",
        "/nonexistent/dir/out.json",
        "--report-json",
        report.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("/nonexistent/dir/out.json"),
        "{}",
        stderr(&o)
    );
    assert!(!stderr(&o).contains(".tmp"), "{}", stderr(&o));
    assert!(!report.exists());
}

#[test]
fn output_to_a_symlink_writes_its_target_and_keeps_the_link() {
    let dir = tempfile::tempdir().unwrap();
    let target = dir.path().join("real.json");
    std::fs::write(&target, "old").unwrap();
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let o = genmat(&["solve", "--quiet", "-o", link.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        std::fs::symlink_metadata(&link)
            .unwrap()
            .file_type()
            .is_symlink()
    );
    assert!(
        std::fs::read_to_string(&target)
            .unwrap()
            .contains("genmat-net")
    );
}

#[test]
fn output_to_a_fifo_is_written_into_it_not_replaced() {
    let dir = tempfile::tempdir().unwrap();
    let fifo = dir.path().join("f");
    assert!(
        Command::new("mkfifo")
            .arg(&fifo)
            .status()
            .unwrap()
            .success()
    );
    let reader = {
        let fifo = fifo.clone();
        std::thread::spawn(move || std::fs::read_to_string(fifo).unwrap())
    };
    let o = genmat(&[
        "export",
        "--sobol",
        "--dims",
        "0-1",
        "--m",
        "3",
        "--to",
        "dnet",
        "-o",
        fifo.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(reader.join().unwrap().starts_with("# dnet"));
    assert!(
        !std::fs::metadata(&fifo).unwrap().is_file(),
        "the FIFO was replaced"
    );
}

#[test]
fn a_signal_removes_the_temporary_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("big.bin");
    for sig in ["TERM", "INT", "HUP"] {
        let mut child = Command::new(env!("CARGO_BIN_EXE_genmat"))
            .args([
                "points",
                "--sobol",
                "--dims",
                "0-15",
                "-n",
                "1000000000",
                "--format",
                "f32le",
                "-o",
            ])
            .arg(&out)
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Wait until the temporary file exists, then signal.
        let start = Instant::now();
        while std::fs::read_dir(dir.path()).unwrap().count() == 0 {
            assert!(
                start.elapsed() < Duration::from_secs(10),
                "no temporary file appeared"
            );
            std::thread::sleep(Duration::from_millis(10));
        }
        assert!(
            Command::new("kill")
                .arg(format!("-{sig}"))
                .arg(child.id().to_string())
                .status()
                .unwrap()
                .success()
        );
        let status = child.wait().unwrap();
        assert!(!status.success(), "{sig}");
        let left: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert!(left.is_empty(), "{sig}: {left:?}");
    }
}

#[test]
fn a_stale_temporary_file_of_a_killed_run_is_removed_by_the_next_success() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("m.json");
    // PID 4194304 is above Linux's pid_max: no process has it.
    let stale = dir.path().join(".m.json.genmat-4194304.tmp");
    std::fs::write(&stale, "half").unwrap();
    let o = genmat(&["solve", "--quiet", "-o", out.to_str().unwrap()]);
    assert!(o.status.success());
    assert!(out.exists());
    assert!(!stale.exists());
}

/// `points --sobol -n 1` asked for a net of 0 columns and failed; one
/// point is the origin, in every format, scrambled or not.
#[test]
fn one_sobol_point_is_written() {
    let (out, _) = bounded(&["points", "--sobol", "-n", "1", "--dims", "0-2"], 1500, 20);
    assert!(out.status.success(), "{}", stderr(&out));
    assert_eq!(String::from_utf8_lossy(&out.stdout), "0 0 0\n");
    let (out, _) = bounded(
        &[
            "points",
            "--sobol",
            "-n",
            "1",
            "--dims",
            "5",
            "--randomize",
            "owen",
            "--format",
            "u32",
        ],
        1500,
        20,
    );
    assert!(out.status.success(), "{}", stderr(&out));
    // Owen-scrambled, the first point of any prefix is still one value.
    assert_eq!(String::from_utf8_lossy(&out.stdout).lines().count(), 1);
}

/// `completions` (every shell) and `man` into a closed pipe end as a
/// closed pipe should (exit 0, no panic) and into a full disk as a failed
/// write (exit 1, named): clap_complete used to panic (exit 101).
#[test]
fn completions_and_man_survive_a_closed_pipe_and_a_full_disk() {
    use std::process::{Command, Stdio};
    let cases: Vec<Vec<&str>> = ["bash", "zsh", "fish", "elvish", "powershell"]
        .iter()
        .map(|s| vec!["completions", *s])
        .chain([vec!["man"]])
        .collect();
    for args in &cases {
        let mut child = Command::new(env!("CARGO_BIN_EXE_genmat"))
            .args(args)
            .stdout(Stdio::piped())
            .stderr(Stdio::piped())
            .spawn()
            .unwrap();
        drop(child.stdout.take());
        let out = child.wait_with_output().unwrap();
        assert_eq!(
            out.status.code(),
            Some(0),
            "{args:?} | closed: {}",
            stderr(&out)
        );
        if std::path::Path::new("/dev/full").exists() {
            let full = std::fs::OpenOptions::new()
                .write(true)
                .open("/dev/full")
                .unwrap();
            let out = Command::new(env!("CARGO_BIN_EXE_genmat"))
                .args(args)
                .stdout(full)
                .output()
                .unwrap();
            let err = stderr(&out);
            assert_eq!(out.status.code(), Some(1), "{args:?} > /dev/full: {err}");
            assert!(
                !err.contains("panicked") && err.contains("No space left"),
                "{args:?}: {err}"
            );
        }
    }
}

/// Nothing is left behind: a report path that cannot be written is
/// refused before the net is written, and two outputs naming one file are
/// refused (exit 2) before either is.
#[test]
fn solve_writes_no_output_when_another_output_is_bad() {
    let dir = tempfile::tempdir().unwrap();
    let net = dir.path().join("o.json");
    let n = net.to_str().unwrap();
    bad_input(
        &[
            "solve",
            "-o",
            n,
            "--report-json",
            "/nonexistent/r.json",
            "--quiet",
        ],
        "does not exist",
    );
    assert!(!net.exists());
    bad_input(
        &["solve", "-o", n, "--report-json", n, "--quiet"],
        "name one file",
    );
    assert!(!net.exists());
    let link = dir.path().join("link.json");
    std::os::unix::fs::symlink(&net, &link).unwrap();
    bad_input(
        &[
            "solve",
            "-o",
            n,
            "--report-json",
            link.to_str().unwrap(),
            "--quiet",
        ],
        "name one file",
    );
    assert!(!net.exists());
}

/// `verify --spec` checks `[[fixed]]`: Joe–Kuo Sobol's dimension 0 is the
/// identity, so a spec fixing it to the reversed identity fails (exit 5,
/// naming the dimension and where it first differs) and one fixing it to
/// the identity passes.
#[test]
fn verify_spec_checks_the_fixed_dimensions() {
    let dir = tempfile::tempdir().unwrap();
    for (matrix, code) in [("reversed-identity", 5), ("identity", 0)] {
        let p = write(
            &dir,
            &format!("{matrix}.toml"),
            &format!(
                "m = 8\ndims = [\"x\", \"y\"]\n[[fixed]]\ndim = \"x\"\nmatrix = \"{matrix}\"\n"
            ),
        );
        let out = genmat(&[
            "verify", "--sobol", "--dims", "0-1", "--m", "8", "--spec", &p,
        ]);
        let err = stderr(&out);
        assert_eq!(out.status.code(), Some(code), "{matrix}: {err}");
        if code == 5 {
            assert!(
                err.contains("fixed dimension 0 (x)") && err.contains("row 0"),
                "{err}"
            );
        }
    }
}
