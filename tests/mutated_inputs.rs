//! Valid files of every readable format and valid specs, mutated (numbers
//! swapped for extreme ones, lines dropped or doubled, bytes flipped), fed
//! to every reader: each gives an answer or an input error naming the
//! source — never a panic, never an internal error — within a time bound.
//! The bounded, every-run cousin of the cargo-fuzz targets in `fuzz/`.

mod util;

use std::time::{Duration, Instant};

use genmat::formats::{self, Format, JsonMetadata, ReadOptions, write_net};
use genmat::{DigitalNet, Error, JoeKuoTable};
use proptest::prelude::*;
use util::*;

const EXTREMES: [&str; 10] = [
    "0",
    "1",
    "2",
    "65",
    "4294967295",
    "4294967296",
    "9223372036854775808",
    "18446744073709551615",
    "18446744073709551616",
    "100000000000000000000000",
];

/// Valid inputs of every matrix format, as genmat and others write them.
fn matrix_files() -> Vec<(String, Format)> {
    let net = DigitalNet::sobol(JoeKuoTable::embedded(), &[0, 1, 2], 6, 8).unwrap();
    let meta = JsonMetadata::default();
    let mut out = Vec::new();
    for f in [
        Format::Json,
        Format::Dnet,
        Format::MatBuilder,
        Format::LatNetExplicit,
    ] {
        let mut v = Vec::new();
        write_net(&net, f, &meta, &mut v).unwrap();
        out.push((String::from_utf8(v).unwrap(), f));
    }
    let faure = DigitalNet::faure(genmat::Field::new(3).unwrap(), 3, 4).unwrap();
    let mut v = Vec::new();
    write_net(&faure, Format::Json, &meta, &mut v).unwrap();
    out.push((String::from_utf8(v).unwrap(), Format::Json));
    for (file, f) in [
        ("latnet/sobol_jk6_s3_m4_eval.net.txt", Format::LatNet),
        ("latnet/sobol_jk6_s3_m4_eval.soboljk.txt", Format::JoeKuo),
        ("hintlib-nx/fkmat09.cmx", Format::Cmx),
        ("dnet/mps.nxs09m32.txt", Format::Dnet),
    ] {
        out.push((std::fs::read_to_string(data(file)).unwrap(), f));
    }
    let jk: String = genmat::net::sobol::JOE_KUO_6_21201
        .lines()
        .take(12)
        .collect::<Vec<_>>()
        .join("\n");
    out.push((jk, Format::JoeKuo));
    out
}

fn spec_files() -> Vec<String> {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("constraints");
    let mut v = Vec::new();
    for f in [
        "default.toml",
        "pathtracer.toml",
        "general.toml",
        "base3_texture.toml",
    ] {
        v.push(std::fs::read_to_string(dir.join(f)).unwrap());
    }
    for f in [
        "cascaded.txt",
        "rendering_u.txt",
        "textureEnglish.txt",
        "generic_OA.txt",
    ] {
        v.push(std::fs::read_to_string(dir.join("matbuilder").join(f)).unwrap());
    }
    // Every key of a [merit] table, so mutations reach each of them.
    v.push(
        "m = 10\ndims = [\"a\", \"b\", \"c\", \"d\", \"e\"]\n[[net]]\ndims = [\"a\", \"b\"]\n\
         [merit]\norders = [2, 3]\nweights = [1.0, 0.5]\ndims = [\"a\", \"b\", \"c\", \"d\", \"e\"]\n\
         from = 2\nto = 10\naggregate = \"sum-then-max\"\npower = 1.5\nneighbours = 4\n\
         all_pairs_at = 10\ngroups = [[\"a\", \"b\", \"c\", \"d\"]]\ngroup_weight = 0.5\n"
            .to_string(),
    );
    v
}

/// Apply mutation `kind` at position `at` (both from the strategy).
fn mutate(text: &str, kind: u8, at: usize, pick: usize) -> String {
    let lines: Vec<&str> = text.lines().collect();
    match kind % 5 {
        0 | 1 => {
            // Replace the at-th number with an extreme one.
            let mut out = String::with_capacity(text.len() + 32);
            let mut n = 0usize;
            let mut chars = text.char_indices().peekable();
            let bytes = text.as_bytes();
            let mut done = false;
            let count = (0..bytes.len())
                .filter(|&i| {
                    bytes[i].is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_digit())
                })
                .count()
                .max(1);
            while let Some((i, c)) = chars.next() {
                if !done && c.is_ascii_digit() && (i == 0 || !bytes[i - 1].is_ascii_digit()) {
                    let mut j = i;
                    while j < bytes.len() && bytes[j].is_ascii_digit() {
                        j += 1;
                    }
                    if n == at % count {
                        out.push_str(EXTREMES[pick % EXTREMES.len()]);
                        while chars.peek().is_some_and(|(k, _)| *k < j) {
                            chars.next();
                        }
                        done = true;
                        continue;
                    }
                    n += 1;
                }
                out.push(c);
            }
            out
        }
        2 if !lines.is_empty() => {
            let k = at % lines.len();
            lines
                .iter()
                .enumerate()
                .filter(|(i, _)| *i != k)
                .map(|(_, l)| *l)
                .collect::<Vec<_>>()
                .join("\n")
        }
        3 if !lines.is_empty() => {
            let k = at % lines.len();
            let mut v: Vec<&str> = lines.clone();
            v.insert(k, lines[k]);
            v.join("\n")
        }
        _ => {
            let mut b = text.as_bytes().to_vec();
            if !b.is_empty() {
                let k = at % b.len();
                b[k] = b" 0123456789-,#={}[]\"\nxe."[pick % 24];
            }
            String::from_utf8_lossy(&b).into_owned()
        }
    }
}

fn acceptable(r: &Result<(), Error>, what: &str, text: &str) {
    match r {
        Ok(()) | Err(Error::Input(_)) => {}
        Err(e) => panic!("{what}: not an input error: {e}\n{text}"),
    }
}

#[test]
fn the_mutations_change_the_text() {
    let files = matrix_files();
    let changed = (0..200)
        .filter(|&i| {
            let (t, _) = &files[i % files.len()];
            mutate(t, (i % 5) as u8, i * 7, i) != *t
        })
        .count();
    assert!(
        changed > 180,
        "{changed} of 200 mutations changed their text"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(400))]
    #[test]
    fn mutated_matrix_files_are_read_or_refused(which in 0usize..64, kind in 0u8..10, at in 0usize..10_000, pick in 0usize..100) {
        let files = matrix_files();
        let (text, fmt) = &files[which % files.len()];
        let bad = mutate(text, kind, at, pick);
        for f in [None, Some(*fmt)] {
            let start = Instant::now();
            let r = formats::read_str(&bad, "mutated.txt", f, ReadOptions::default()).map(|_| ());
            prop_assert!(start.elapsed() < Duration::from_secs(2), "slow: {bad}");
            acceptable(&r, "read", &bad);
            if let Err(Error::Input(e)) = &r {
                prop_assert!(e.location.source.as_deref() == Some("mutated.txt") || e.to_string().contains("mutated.txt"), "{e}");
            }
        }
    }

    #[test]
    fn mutated_specs_are_read_or_refused(which in 0usize..64, kind in 0u8..10, at in 0usize..10_000, pick in 0usize..100) {
        let specs = spec_files();
        let text = &specs[which % specs.len()];
        let bad = mutate(text, kind, at, pick);
        let start = Instant::now();
        let r = genmat::spec::parse_spec(&bad, "mutated.toml").map(|_| ());
        prop_assert!(start.elapsed() < Duration::from_secs(2), "slow: {bad}");
        acceptable(&r, "spec", &bad);
    }
}

#[test]
fn mutated_files_through_the_cli_stay_in_bounds() {
    // A few through the binary, in a shell with 1 GB of address space:
    // exit 0 or 2, never a panic (101) or an abort.
    let dir = tempfile::tempdir().unwrap();
    let files = matrix_files();
    let mut n = 0;
    for (i, (text, _)) in files.iter().enumerate() {
        for pick in [3, 7, 8] {
            let bad = mutate(text, 0, i * 13 + pick, pick);
            let p = dir.path().join(format!("m{n}.txt"));
            std::fs::write(&p, &bad).unwrap();
            n += 1;
            let o = std::process::Command::new("sh")
                .arg("-c")
                .arg("ulimit -v 1048576; exec \"$0\" verify \"$1\" --max-order 2")
                .arg(env!("CARGO_BIN_EXE_genmat"))
                .arg(&p)
                .output()
                .unwrap();
            let code = o.status.code();
            assert!(
                matches!(code, Some(0) | Some(2)),
                "{code:?}: {}\n{bad}",
                stderr(&o)
            );
        }
    }
}
