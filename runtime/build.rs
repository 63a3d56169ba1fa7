//! Computes `CPSLOOP_BUILD_ID`: a hash of every source the loop's processes are built from
//! (this crate, the command-line options, the model crates, the built-in profiles) and the
//! build profile. The launcher starts a role binary only when its build id equals its own, so
//! a role binary left over from another build never joins a loop.

use std::hash::{DefaultHasher, Hasher};
use std::path::{Path, PathBuf};

/// The folders whose files make up the role processes, relative to this crate.
const SOURCES: [&str; 10] = [
    "src",
    "Cargo.toml",
    "../cli/Cargo.toml",
    "../cli/src",
    "../common/src",
    "../plant/src",
    "../attacker/src",
    "../attacker/profiles",
    "../controller/src",
    "../Cargo.lock",
];

fn files(path: &Path, out: &mut Vec<PathBuf>) {
    if path.is_file() {
        out.push(path.to_path_buf());
        return;
    }
    let Ok(entries) = std::fs::read_dir(path) else {
        return;
    };
    for entry in entries.flatten() {
        files(&entry.path(), out);
    }
}

fn main() {
    let mut all = Vec::new();
    for s in SOURCES {
        println!("cargo:rerun-if-changed={s}");
        files(Path::new(s), &mut all);
    }
    all.sort();
    // SipHash with fixed keys: the same sources give the same id on every machine.
    let mut h = DefaultHasher::new();
    for f in &all {
        h.write(f.to_string_lossy().as_bytes());
        h.write(&std::fs::read(f).unwrap_or_default());
    }
    for var in ["PROFILE", "OPT_LEVEL", "DEBUG", "TARGET"] {
        h.write(std::env::var(var).unwrap_or_default().as_bytes());
    }
    println!("cargo:rustc-env=CPSLOOP_BUILD_ID={:016x}", h.finish());
}
