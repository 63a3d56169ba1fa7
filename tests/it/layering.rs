//! The workspace's layers, checked on the source, the manifests and the built role binaries:
//! inside the runtime crate, the loop's core (roles, runner, transports, recorder) depends on
//! nothing above it, so nothing can form a cycle through it; the runtime names none of the
//! crates built on it (lab, bench, foxglove); only the command-line crate and the `cpsloop`
//! command know clap; Zenoh is an optional dependency of the runtime; and the role processes
//! link neither the reports, the studies nor the progress bars (they may link the recording
//! library, for `--record FILE.mcap`).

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

/// The loop's core inside the runtime crate: what `sim` and every role process run.
const LOOP_CORE: [&str; 8] = [
    "runtime/src/role",
    "runtime/src/runner",
    "runtime/src/transport",
    "runtime/src/recorder.rs",
    "runtime/src/tap.rs",
    "runtime/src/loaded.rs",
    "runtime/src/mode.rs",
    "runtime/src/swaps.rs",
];

#[test]
fn the_loop_core_depends_on_no_module_above_it() {
    let above = [
        "crate::load",
        "crate::swap",
        "crate::sim",
        "crate::launcher",
        "crate::proc",
        "crate::fair_baseline",
        "cpsloop_cli",
        "cpsloop_lab",
        "cpsloop_bench",
        "cpsloop_foxglove",
    ];
    let mut found = Vec::new();
    for part in LOOP_CORE {
        found.extend(uses(part, &above));
    }
    assert!(found.is_empty(), "{found:#?}");
    // The check sees the core's files (a moved module would make it vacuous).
    assert!(!uses("runtime/src/runner", &["use crate::"]).is_empty());
}

#[test]
fn the_runtime_names_no_crate_built_on_it() {
    let above = [
        "cpsloop_cli",
        "cpsloop_lab",
        "cpsloop_bench",
        "cpsloop_foxglove",
    ];
    let mut found = uses("runtime/src", &above);
    found.extend(uses("record/src", &above));
    found.extend(uses(
        "lab/src",
        &["cpsloop_bench", "cpsloop_foxglove", "cpsloop_cli"],
    ));
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn loading_a_scenario_forms_no_cycle() {
    // load -> fair_baseline -> sim -> the loop's core: none of them may name load again, nor
    // swap.
    let mut found = uses("runtime/src/load.rs", &["crate::swap"]);
    for f in ["runtime/src/fair_baseline.rs", "runtime/src/sim.rs"] {
        found.extend(uses(f, &["crate::load", "crate::swap"]));
    }
    assert!(found.is_empty(), "{found:#?}");
}

#[test]
fn only_the_command_line_crates_know_clap() {
    let mut found = Vec::new();
    for dir in [
        "runtime/src",
        "record/src",
        "lab/src",
        "bench/src",
        "foxglove/src",
    ] {
        found.extend(uses(dir, &["clap"]));
    }
    assert!(found.is_empty(), "{found:#?}");
    assert!(!uses("cli/src", &["clap"]).is_empty());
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
        "tungstenite",
        "cpsloop-cli",
        "cpsloop-lab",
        "cpsloop-bench",
        "cpsloop-foxglove",
    ] {
        assert!(!deps.contains_key(heavy), "runtime depends on {heavy}");
    }
    // Zenoh (and the link-fault injector with it) only behind the runtime's `zenoh` feature.
    assert_eq!(
        deps["zenoh"].get("optional").and_then(|o| o.as_bool()),
        Some(true),
        "zenoh must be an optional dependency of the runtime: {:?}",
        deps["zenoh"]
    );
    let cli = dependencies("cli");
    for heavy in [
        "plotters",
        "indicatif",
        "csv",
        "mcap",
        "zenoh",
        "cpsloop-lab",
    ] {
        assert!(!cli.contains_key(heavy), "cli depends on {heavy}");
    }
    let lab = dependencies("lab");
    for heavy in [
        "clap",
        "zenoh",
        "tungstenite",
        "cpsloop-cli",
        "cpsloop-bench",
    ] {
        assert!(!lab.contains_key(heavy), "lab depends on {heavy}");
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
    assert!(contains(&main, b"cpsloop_lab") && contains(&main, b"cpsloop_foxglove"));
    assert!(contains(&main, b"cpsloop_record") && contains(&main, b"mcap::write"));
    for bin in bins {
        let bytes = std::fs::read(bin).expect("reading a role binary");
        assert!(contains(&bytes, b"iceoryx2"), "{bin}");
        for crate_name in [
            &b"plotters"[..],
            b"indicatif",
            b"cpsloop_lab",
            b"cpsloop_bench",
            b"cpsloop_foxglove",
            b"tungstenite",
        ] {
            assert!(
                !contains(&bytes, crate_name),
                "{bin} links {}",
                String::from_utf8_lossy(crate_name)
            );
        }
    }
}
