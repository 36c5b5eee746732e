//! `genmat verify` on published tables: LatNet Builder's own merits, the
//! same Niederreiter–Xing matrices in two formats, and the JSON contract.

mod util;

use serde_json::Value;
use util::*;

fn verify_json(args: &[&str]) -> Value {
    let mut argv = vec!["verify"];
    argv.extend_from_slice(args);
    argv.push("--json");
    let out = genmat(&argv);
    assert!(out.status.success(), "{args:?}: {}", stderr(&out));
    serde_json::from_str(&stdout(&out)).unwrap()
}

fn latnet(name: &str) -> String {
    data(&format!("latnet/{name}"))
        .to_str()
        .unwrap()
        .to_string()
}

#[test]
fn latnet_builder_merits_are_reproduced() {
    // Each file's second line is LatNet Builder's "# Merit: M" for the max
    // t over projections of orders 2 and 3 (weights order-dependent:0:0,1,1,
    // norm inf), or over all projections for the evaluations.
    for (file, merit) in [
        ("sobol_s10_m20_randomCBC100_maxt23.net.txt", 6),
        ("poly_s10_m20_randomCBC100_maxt23.net.txt", 7),
        ("sobol_jk6_s3_m4_eval.net.txt", 1),
        ("sobol_s10_m20_fullCBC_maxt23.soboljk.txt", 6),
        ("sobol_jk6_s3_m4_eval.soboljk.txt", 1),
    ] {
        let text = std::fs::read_to_string(latnet(file)).unwrap();
        assert!(
            text.lines()
                .nth(1)
                .unwrap()
                .contains(&format!("Merit: {merit}")),
            "{file}"
        );
        let v = verify_json(&[&latnet(file), "--max-order", "3"]);
        let by = &v["max_t_by_order"];
        let got = by["2"].as_u64().unwrap().max(by["3"].as_u64().unwrap());
        assert_eq!(got, merit, "{file}");
    }
}

#[test]
fn joe_kuo_s10_m20_matches_the_design_example() {
    let v = verify_json(&["--sobol", "--dims", "0-9", "--m", "20"]);
    assert_eq!(v["base"], 2);
    assert_eq!(v["m"], 20);
    assert_eq!(v["s"], 10);
    assert_eq!(v["t"], 11);
    assert_eq!(v["max_t_by_order"]["1"], 0);
    assert_eq!(v["max_t_by_order"]["2"], 4);
    assert_eq!(v["sum_t_by_order"]["2"], 103);
    assert_eq!(v["projections"].as_array().unwrap().len(), 55);
    assert_eq!(v["projections"][10]["dims"], serde_json::json!([0, 1]));
    assert_eq!(v["projections"][10]["t"], 0);
}

#[test]
fn niederreiter_xing_tables_agree_across_formats_and_have_singular_blocks() {
    for s in ["09", "12"] {
        let dnet = data(&format!("dnet/mps.nxs{s}m32.txt"));
        let cmx = data(&format!("hintlib-nx/fkmat{s}.cmx"));
        let a = verify_json(&[dnet.to_str().unwrap(), "--m", "24"]);
        let b = verify_json(&[cmx.to_str().unwrap(), "--m", "24"]);
        assert_eq!(a, b, "s = {s}");
        // Some one-dimensional projections have t > 0: computed, not assumed.
        assert!(a["max_t_by_order"]["1"].as_u64().unwrap() > 0, "s = {s}");
    }
}

#[test]
fn prefixes_and_dims_and_brute_force() {
    let v = verify_json(&[
        "--sobol",
        "--dims",
        "21190,21200",
        "--m",
        "12",
        "--prefixes",
    ]);
    assert_eq!(
        v["projections"][2]["dims"],
        serde_json::json!([21190, 21200])
    );
    let pre = v["prefixes"].as_array().unwrap();
    assert_eq!(pre.len(), 12);
    assert_eq!(pre[0]["m"], 1);
    assert_eq!(pre[11]["t"], v["t"]);
    let b = verify_json(&[
        "--sobol",
        "--dims",
        "21190,21200",
        "--m",
        "12",
        "--prefixes",
        "--brute-force",
    ]);
    assert_eq!(v, b);
    // Faure base 5 is a (0,m,5)-net at every prefix.
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("faure.json");
    let net = genmat::DigitalNet::faure(genmat::Field::new(5).unwrap(), 5, 6).unwrap();
    let mut out = Vec::new();
    genmat::formats::write_net(
        &net,
        genmat::formats::Format::Json,
        &Default::default(),
        &mut out,
    )
    .unwrap();
    std::fs::write(&p, out).unwrap();
    let f = verify_json(&[p.to_str().unwrap(), "--prefixes", "--max-order", "5"]);
    assert_eq!(f["t"], 0);
    assert!(
        f["prefixes"]
            .as_array()
            .unwrap()
            .iter()
            .all(|x| x["t"] == 0)
    );
}

#[test]
fn verify_rejects_bad_requests_with_exit_2() {
    for args in [
        vec![
            "verify",
            "--sobol",
            "--dims",
            "0-3",
            "--m",
            "30",
            "--brute-force",
        ],
        vec!["verify", "--sobol", "--dims", "0-3", "--max-order", "0"],
    ] {
        let out = genmat(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
    }
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("bad.cmx");
    std::fs::write(&p, "C_MATRIX\nC_MATRIX_RING_CARD 2\nMAX_DIMENSION 1\nDIMENSION 0\n1 0 END_LINE\n0 2 END_LINE\nEND_DIMENSION\n").unwrap();
    let out = genmat(&["verify", p.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        stderr(&out).contains("line 6") && stderr(&out).contains("digit 2"),
        "{}",
        stderr(&out)
    );
}
