//! Outputs that cannot be written whole (a full disk, here a file size limit the launcher
//! inherits: no root needed) make the run incomplete: summary.json says `complete: false`
//! and its failure names the file, and the run exits 1.

use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Output};

use crate::support::{exe, loop_id, sharing_the_machine, summary};

/// `cpsloop ARGS…` with every file it (and its roles) writes limited to `limit` bytes: a
/// write beyond fails with EFBIG, as one on a full disk fails with ENOSPC.
fn limited(args: &[&str], limit: u64) -> Output {
    let mut cmd = Command::new(exe());
    cmd.args(args).env_remove("RUST_LOG");
    // SAFETY: the closure runs in the forked child before exec and makes two
    // async-signal-safe system calls (signal, setrlimit); it allocates nothing.
    unsafe {
        cmd.pre_exec(move || {
            // Ignored, SIGXFSZ does not kill the writer: its write fails instead.
            libc::signal(libc::SIGXFSZ, libc::SIG_IGN);
            let lim = libc::rlimit {
                rlim_cur: limit,
                rlim_max: limit,
            };
            if libc::setrlimit(libc::RLIMIT_FSIZE, &lim) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.output().expect("cpsloop runs")
}

fn failure(dir: &Path) -> String {
    let s = summary(dir);
    assert_eq!(s["complete"], false, "{s}");
    s["failure"].as_str().unwrap_or_default().to_string()
}

// The default run writes a trajectory.csv of about 18.6 MB and a recording of about 19.9
// MB; iceoryx2's largest shared-memory file is about 14 MB, so a 15 MB limit fails the
// trajectory only, and one of 19.3 MB the recording only.

#[test]
fn a_trajectory_that_cannot_be_written_makes_the_run_incomplete() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let id = loop_id("full-traj");
    let o = limited(
        &["run", "--loop", &id, "--out", out.to_str().unwrap()],
        15_000_000,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    let why = failure(&out);
    assert!(why.contains("trajectory.csv"), "{why}");
    assert!(!out.join("trajectory.csv").exists(), "no half trajectory");
    assert!(summary(&out)["trajectory_sha256"].is_null());
}

#[test]
fn a_recording_that_cannot_be_written_makes_the_run_incomplete() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mcap = dir.path().join("run.mcap");
    let id = loop_id("full-mcap");
    let o = limited(
        &[
            "run",
            "--loop",
            &id,
            "--out",
            out.to_str().unwrap(),
            "--record",
            mcap.to_str().unwrap(),
        ],
        19_300_000,
    );
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    let why = failure(&out);
    assert!(why.contains("run.mcap"), "{why}");
    assert!(!mcap.exists(), "no half recording");
    assert!(
        summary(&out)["trajectory_sha256"].is_string(),
        "the trajectory itself was written"
    );
}
