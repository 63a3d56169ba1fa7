//! Puts the git commit the recording library is built from into `CPSLOOP_GIT_COMMIT`
//! ("unknown" without git or outside a checkout), for the metadata of its recordings.

use std::process::Command;

fn git(args: &[&str]) -> Option<String> {
    let out = Command::new("git").args(args).output().ok()?;
    if !out.status.success() {
        return None;
    }
    let s = String::from_utf8(out.stdout).ok()?.trim().to_string();
    (!s.is_empty()).then_some(s)
}

fn main() {
    let commit = git(&["rev-parse", "HEAD"]).unwrap_or_else(|| "unknown".into());
    println!("cargo:rustc-env=CPSLOOP_GIT_COMMIT={commit}");
    // Rebuilt when HEAD moves (a commit, a checkout), in a worktree as in a plain clone.
    for dir in [
        git(&["rev-parse", "--git-dir"]),
        git(&["rev-parse", "--git-common-dir"]),
    ]
    .into_iter()
    .flatten()
    {
        for file in ["HEAD", "refs/heads", "packed-refs"] {
            // A path that does not exist would rerun this script on every build.
            let path = std::path::Path::new(&dir).join(file);
            if path.exists() {
                println!("cargo:rerun-if-changed={}", path.display());
            }
        }
    }
    println!("cargo:rerun-if-changed=build.rs");
}
