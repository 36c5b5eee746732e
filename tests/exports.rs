//! The C and Rust exports, compiled with the system C compiler and with
//! rustc, generate the same points as `genmat points` (pbrt's layout: row
//! 0 in the top bit, the XOR of the columns of the index's set bits, times
//! the scale in the file). Two tables share one translation unit.

mod util;

use std::path::Path;
use std::process::Command;

use util::*;

/// `genmat points` as integers (u32 or u64 text), one point per line.
fn genmat_points(file: &Path, n: u64, format: &str) -> String {
    let o = genmat(&[
        "points",
        file.to_str().unwrap(),
        "-n",
        &n.to_string(),
        "--format",
        format,
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    stdout(&o)
}

fn export(args: &[&str], to: &Path) {
    let mut a = vec!["export"];
    a.extend_from_slice(args);
    a.extend_from_slice(&["-o", to.to_str().unwrap()]);
    let o = genmat(&a);
    assert!(o.status.success(), "{args:?}: {}", stderr(&o));
}

/// Nets to export: Sobol' with 32 rows, a designed net with rows = m (the
/// case that once needed a shift), and a 40-row one (64-bit columns).
fn nets(dir: &Path) -> Vec<(String, std::path::PathBuf, u64, &'static str)> {
    let sobol = dir.join("sobol.json");
    export(
        &["--sobol", "--dims", "0-3", "--m", "10", "--to", "json"],
        &sobol,
    );
    let spec = dir.join("s.toml");
    std::fs::write(&spec, "base = 2\nm = 9\ndims = 3\n[[net]]\ndims = [0, 1]\n").unwrap();
    let designed = dir.join("designed.json");
    let o = genmat(&[
        "solve",
        spec.to_str().unwrap(),
        "-o",
        designed.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let wide = dir.join("wide.json");
    export(
        &[
            "--sobol", "--dims", "0-2", "--m", "8", "--rows", "40", "--to", "json",
        ],
        &wide,
    );
    vec![
        ("sob".into(), sobol, 1 << 10, "u32"),
        ("des".into(), designed, 1 << 9, "u32"),
        ("wide".into(), wide, 1 << 8, "u64"),
    ]
}

#[test]
fn exported_c_compiles_and_gives_genmat_s_points() {
    let dir = tempfile::tempdir().unwrap();
    let nets = nets(dir.path());
    let mut main = String::from("#include <stdio.h>\n#include <inttypes.h>\n");
    for (name, file, _, _) in &nets {
        let h = dir.path().join(format!("{name}.h"));
        export(&[file.to_str().unwrap(), "--to", "c", "--name", name], &h);
        let text = std::fs::read_to_string(&h).unwrap();
        assert!(text.contains("verified: t = "), "{text}");
        assert!(text.contains(&format!("#ifndef {}_MATRICES_H", name.to_uppercase())));
        // Included twice: the guard holds.
        main += &format!("#include \"{name}.h\"\n#include \"{name}.h\"\n");
    }
    main += "int main(int argc, char **argv) {\n    int which = argv[1][0] - '0';\n";
    for (i, (name, _, n, fmt)) in nets.iter().enumerate() {
        let up = name.to_uppercase();
        let ty = if *fmt == "u32" {
            "uint32_t"
        } else {
            "uint64_t"
        };
        let pf = if *fmt == "u32" { "PRIu32" } else { "PRIu64" };
        main += &format!(
            "    if (which == {i}) for (uint64_t k = 0; k < {n}u; k++) {{\n        for (int j = 0; j < {up}_N_DIMS; j++) {{\n            {ty} v = 0;\n            for (int c = 0; c < {up}_N_COLS; c++) if ((k >> c) & 1) v ^= {up}_MATRICES[j][c];\n            printf(j ? \" %\" {pf} : \"%\" {pf}, v);\n        }}\n        printf(\"\\n\");\n    }}\n"
        );
        // The scale factor in the file maps the integer to [0, 1).
        main += &format!("    if (which == {i} && !({up}_SCALE * 2.0 > 0.0)) return 1;\n");
    }
    main += "    return 0;\n}\n";
    std::fs::write(dir.path().join("main.c"), main).unwrap();
    let exe = dir.path().join("main");
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".to_string());
    let o = Command::new(&cc)
        .current_dir(dir.path())
        .args(["-std=c99", "-Wall", "-Werror", "-O1", "main.c", "-o"])
        .arg(&exe)
        .output()
        .expect("a C compiler");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (i, (name, file, n, fmt)) in nets.iter().enumerate() {
        let got = Command::new(&exe).arg(i.to_string()).output().unwrap();
        assert!(got.status.success());
        assert_eq!(
            String::from_utf8_lossy(&got.stdout),
            genmat_points(file, *n, fmt),
            "{name}"
        );
    }
}

#[test]
fn exported_rust_compiles_and_gives_genmat_s_points() {
    let dir = tempfile::tempdir().unwrap();
    let nets = nets(dir.path());
    // The tables' constants that this program does not read are fine.
    let mut main = String::from("#![allow(dead_code)]\n");
    for (name, file, _, _) in &nets {
        let rs = dir.path().join(format!("{name}.rs"));
        export(
            &[file.to_str().unwrap(), "--to", "rust", "--name", name],
            &rs,
        );
        main += &format!("mod {name} {{ include!(\"{name}.rs\"); }}\n");
    }
    main += "fn main() {\n    let which: usize = std::env::args().nth(1).unwrap().parse().unwrap();\n    let mut out = String::new();\n";
    for (i, (name, _, n, fmt)) in nets.iter().enumerate() {
        let up = name.to_uppercase();
        let ty = if *fmt == "u32" { "u32" } else { "u64" };
        main += &format!(
            "    if which == {i} {{\n        for k in 0u64..{n} {{\n            let row: Vec<String> = {name}::{up}_MATRICES.iter().map(|cols| {{\n                let mut v: {ty} = 0;\n                for (c, &col) in cols.iter().enumerate() {{ if (k >> c) & 1 == 1 {{ v ^= col; }} }}\n                assert!((v as f64) * ({name}::{up}_SCALE as f64) < 1.0);\n                v.to_string()\n            }}).collect();\n            out += &row.join(\" \");\n            out.push('\\n');\n        }}\n    }}\n"
        );
    }
    main += "    print!(\"{out}\");\n}\n";
    std::fs::write(dir.path().join("main.rs"), main).unwrap();
    let exe = dir.path().join("main_rs");
    let rustc = std::env::var("RUSTC").unwrap_or_else(|_| "rustc".to_string());
    let o = Command::new(&rustc)
        .current_dir(dir.path())
        .args(["--edition", "2021", "-D", "warnings", "-O", "main.rs", "-o"])
        .arg(&exe)
        .output()
        .expect("rustc");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for (i, (name, file, n, fmt)) in nets.iter().enumerate() {
        let got = Command::new(&exe).arg(i.to_string()).output().unwrap();
        assert!(
            got.status.success(),
            "{}",
            String::from_utf8_lossy(&got.stderr)
        );
        assert_eq!(
            String::from_utf8_lossy(&got.stdout),
            genmat_points(file, *n, fmt),
            "{name}"
        );
    }
}

#[test]
fn a_bad_symbol_name_is_exit_2() {
    let o = genmat(&[
        "export", "--sobol", "--dims", "0-1", "--m", "3", "--to", "c", "--name", "9lives",
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("C identifier"));
}
