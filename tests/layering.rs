//! The workspace's layers, checked on the source, the manifests and the built role binaries:
//! inside the runtime crate, the runtime module (roles, runner, transports, recorder) depends
//! on nothing above it, so nothing can form a cycle through it; only the command-line crate and
//! modules know clap; and the role processes link neither the reports nor the progress bars
//! (they may link the recording library, for `--record FILE.mcap`).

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
    let found = uses("runtime/src/runtime", &above);
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn loading_a_scenario_forms_no_cycle() {
    // load -> fair_baseline -> sim -> runtime: none of them may name load again, nor swap.
    let mut found = uses("runtime/src/load.rs", &["crate::swap"]);
    for f in ["runtime/src/fair_baseline.rs", "runtime/src/sim.rs"] {
        found.extend(uses(f, &["crate::load", "crate::swap"]));
    }
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn only_the_command_line_modules_know_clap() {
    let mut found = Vec::new();
    for dir in ["runtime/src", "src/bench", "src/report", "src/sweep"] {
        found.extend(uses(dir, &["clap"]));
    }
    assert!(found.is_empty(), "{found:#?}");
}

/// The `[dependencies]` table of a workspace member's manifest.
fn dependencies(member: &str) -> toml::Table {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join(member)
        .join("Cargo.toml");
    let text = std::fs::read_to_string(&path).expect("reading a manifest");
    let manifest: toml::Table = text.parse().expect("a manifest parses");
    manifest["dependencies"]
        .as_table()
        .expect("a [dependencies] table")
        .clone()
}

#[test]
fn the_runtime_crate_depends_on_no_command_line_plotting_or_progress_crate() {
    let deps = dependencies("runtime");
    assert!(deps.contains_key("iceoryx2"), "{deps:?}");
    for heavy in [
        "clap",
        "plotters",
        "indicatif",
        "csv",
        "mcap",
        "cpsloop-cli",
    ] {
        assert!(!deps.contains_key(heavy), "runtime depends on {heavy}");
    }
    let cli = dependencies("cli");
    for heavy in ["plotters", "indicatif", "csv", "mcap"] {
        assert!(!cli.contains_key(heavy), "cli depends on {heavy}");
    }
}

#[test]
fn the_role_binaries_link_no_report_or_progress_code() {
    let bins = [
        env!("CARGO_BIN_EXE_cpsloop-plant"),
        env!("CARGO_BIN_EXE_cpsloop-attacker"),
        env!("CARGO_BIN_EXE_cpsloop-controller"),
    ];
    let contains = |hay: &[u8], needle: &[u8]| hay.windows(needle.len()).any(|w| w == needle);
    // The `cpsloop` command links both, so the check can see them when they are there.
    let main = std::fs::read(env!("CARGO_BIN_EXE_cpsloop")).expect("reading cpsloop");
    assert!(contains(&main, b"plotters") && contains(&main, b"indicatif"));
    assert!(contains(&main, b"cpsloop_record") && contains(&main, b"mcap::write"));
    for bin in bins {
        let bytes = std::fs::read(bin).expect("reading a role binary");
        assert!(contains(&bytes, b"iceoryx2"), "{bin}");
        for crate_name in [&b"plotters"[..], b"indicatif", b"cpsloop::report"] {
            assert!(
                !contains(&bytes, crate_name),
                "{bin} links {}",
                String::from_utf8_lossy(crate_name)
            );
        }
    }
}
