//! The module rules of docs/design.md §4, read off the source: the
//! library's modules form no cycle, the verifier never uses the solver or
//! the error study (the grader is never the graded), `field` and `linalg`
//! know nothing of nets, and nothing outside the CLI prints or exits.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

/// Every `.rs` file under `dir`.
fn sources(dir: &Path) -> Vec<PathBuf> {
    let mut out = Vec::new();
    for e in std::fs::read_dir(dir).unwrap() {
        let p = e.unwrap().path();
        if p.is_dir() {
            out.extend(sources(&p));
        } else if p.extension().is_some_and(|x| x == "rs") {
            out.push(p);
        }
    }
    out
}

/// The top-level module a file of src/ belongs to (`solve` for
/// src/solve/score.rs and src/solve.rs).
fn module_of(src: &Path, file: &Path) -> String {
    let rel = file.strip_prefix(src).unwrap();
    let first = rel
        .components()
        .next()
        .unwrap()
        .as_os_str()
        .to_string_lossy();
    first.trim_end_matches(".rs").to_string()
}

/// The code of a file without its `#[cfg(test)]` module (test code may
/// reach for oracles anywhere) and without comments.
fn code(text: &str) -> String {
    let body = match text.find("#[cfg(test)]\nmod tests") {
        Some(i) => &text[..i],
        None => text,
    };
    body.lines()
        .map(|l| match l.find("//") {
            Some(i) => &l[..i],
            None => l,
        })
        .collect::<Vec<_>>()
        .join("\n")
}

/// Module -> the modules its code names as `crate::X`.
fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    let mut g: BTreeMap<String, BTreeSet<String>> = BTreeMap::new();
    for f in sources(&src) {
        let m = module_of(&src, &f);
        if m == "main" || m == "lib" {
            continue;
        }
        let text = code(&std::fs::read_to_string(&f).unwrap());
        let uses = g.entry(m.clone()).or_default();
        for (i, _) in text.match_indices("crate::") {
            let name: String = text[i + 7..]
                .chars()
                .take_while(|c| c.is_ascii_alphanumeric() || *c == '_')
                .collect();
            if !name.is_empty() && name != m && name.chars().next().unwrap().is_lowercase() {
                uses.insert(name);
            }
        }
    }
    g
}

#[test]
fn the_library_modules_form_no_cycle() {
    let g = graph();
    assert!(g.len() >= 12, "{:?}", g.keys());
    // Depth-first search for a back edge; the path names the cycle.
    fn visit(
        g: &BTreeMap<String, BTreeSet<String>>,
        m: &str,
        path: &mut Vec<String>,
        done: &mut BTreeSet<String>,
    ) {
        if done.contains(m) {
            return;
        }
        if let Some(i) = path.iter().position(|x| x == m) {
            panic!("module cycle: {} -> {m}", path[i..].join(" -> "));
        }
        path.push(m.to_string());
        for n in g.get(m).into_iter().flatten() {
            visit(g, n, path, done);
        }
        path.pop();
        done.insert(m.to_string());
    }
    let mut done = BTreeSet::new();
    for m in g.keys() {
        visit(&g, m, &mut Vec::new(), &mut done);
    }
}

#[test]
fn the_never_arrows_hold() {
    let g = graph();
    let uses = |a: &str, b: &str| g.get(a).is_some_and(|s| s.contains(b));
    for (a, b) in [
        ("verify", "solve"),
        ("verify", "eval"),
        ("field", "net"),
        ("linalg", "net"),
        ("linalg", "spec"),
    ] {
        assert!(!uses(a, b), "`{a}` uses `{b}`");
    }
    for m in g.keys().filter(|m| *m != "cli") {
        assert!(!uses(m, "cli"), "the library module `{m}` uses the CLI");
    }
    // And the check sees arrows where there are some.
    assert!(uses("solve", "verify") && uses("spec", "formats"));
}

#[test]
fn nothing_outside_the_cli_prints_or_exits() {
    let src = Path::new(env!("CARGO_MANIFEST_DIR")).join("src");
    for f in sources(&src) {
        let m = module_of(&src, &f);
        if m == "cli" || m == "main" {
            continue;
        }
        let text = code(&std::fs::read_to_string(&f).unwrap());
        for bad in [
            "println!",
            "eprintln!",
            "print!(",
            "eprint!(",
            "process::exit",
        ] {
            assert!(!text.contains(bad), "{}: `{bad}`", f.display());
        }
    }
}
