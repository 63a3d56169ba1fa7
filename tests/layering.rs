//! The library's layers, checked on the source: the runtime (roles, runner, transports,
//! recorder) depends on nothing above it, so nothing can form a cycle through it, and only the
//! command-line module knows clap.

use std::path::{Path, PathBuf};

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    if dir.is_file() {
        out.push(dir.to_path_buf());
        return;
    }
    for entry in std::fs::read_dir(dir).expect("reading the source folder") {
        let path = entry.expect("a folder entry").path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// Every line of the file `dir` or of the files below it that contains one of `needles`, as
/// `file: line` (comments and test modules, from `#[cfg(test)]` on, left out).
fn uses(dir: &str, needles: &[&str]) -> Vec<String> {
    let mut files = Vec::new();
    rust_files(&Path::new(env!("CARGO_MANIFEST_DIR")).join(dir), &mut files);
    let mut found = Vec::new();
    for f in files {
        let text = std::fs::read_to_string(&f).expect("reading a source file");
        let code = text.lines().take_while(|l| l.trim() != "#[cfg(test)]");
        for line in code.filter(|l| !l.trim_start().starts_with("//")) {
            if needles.iter().any(|n| line.contains(n)) {
                found.push(format!("{}: {}", f.display(), line.trim()));
            }
        }
    }
    found
}

#[test]
fn the_runtime_depends_on_no_module_above_it() {
    let above = [
        "crate::load",
        "crate::swap",
        "crate::sim",
        "crate::launcher",
        "crate::proc",
        "crate::cli",
        "crate::bench",
        "crate::fair_baseline",
        "crate::report",
    ];
    let found = uses("src/runtime", &above);
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn loading_a_scenario_forms_no_cycle() {
    // load -> fair_baseline -> sim -> runtime: none of them may name load again, nor swap.
    let mut found = uses("src/load.rs", &["crate::swap"]);
    for f in ["src/fair_baseline.rs", "src/sim.rs"] {
        found.extend(uses(f, &["crate::load", "crate::swap"]));
    }
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn only_the_command_line_modules_know_clap() {
    let mut found = Vec::new();
    for dir in [
        "src/runtime",
        "src/launcher",
        "src/proc",
        "src/ipc",
        "src/swap",
        "src/bench",
        "src/load.rs",
        "src/sim.rs",
    ] {
        found.extend(uses(dir, &["clap"]));
    }
    assert!(found.is_empty(), "{found:#?}");
}
