//! Helpers shared by the integration tests that start the real processes.
#![allow(dead_code)]

use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::time::{Duration, Instant};

pub fn exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_cpsloop"))
}

/// A loop id unique to this test process and `tag`.
pub fn loop_id(tag: &str) -> String {
    format!("t{}-{tag}", std::process::id())
}

pub fn cpsloop(args: &[&str]) -> Output {
    Command::new(exe())
        .args(args)
        .output()
        .expect("cpsloop runs")
}

/// A `cpsloop` process killed when the test thread that started it ends: a failed test
/// leaves no loop running (its roles follow their launcher).
pub fn spawn(args: &[&str]) -> Child {
    spawn_env(args, &[])
}

/// [`spawn`] with extra environment variables. The test's own `RUST_LOG` is not passed on
/// (only one given in `env` is): the child's stderr is a pipe the test reads at the end, and a
/// verbose log would fill it and block the child mid-run.
pub fn spawn_env(args: &[&str], env: &[(&str, &str)]) -> Child {
    let mut cmd = Command::new(exe());
    cmd.env_remove("RUST_LOG");
    cmd.envs(env.iter().copied());
    // SAFETY: the closure runs in the forked child before exec; it makes one
    // async-signal-safe system call (prctl) and allocates nothing.
    unsafe {
        cmd.pre_exec(|| {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cpsloop starts")
}

/// The stdout of a process that must have succeeded (its output is in the panic otherwise).
pub fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}

pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&dir.join("summary.json"))).expect("summary.json is JSON")
}

/// Pids of live processes whose command line contains every one of `needles`.
pub fn pids_with(needles: &[&str]) -> Vec<i32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<i32>() else {
            continue;
        };
        let Ok(cmd) = std::fs::read(entry.path().join("cmdline")) else {
            continue;
        };
        let args: Vec<String> = cmd
            .split(|b| *b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        if needles.iter().all(|n| args.iter().any(|a| a == n)) {
            out.push(pid);
        }
    }
    out
}

/// Waits until `cond` holds or `timeout` passes.
pub fn wait_for(timeout: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let until = Instant::now() + timeout;
    while Instant::now() < until {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// Files of iceoryx2 whose names mention this loop id (services are hashed, so also check the
/// iceoryx2 view through the library).
pub fn loop_leftovers(loop_id: &str) -> Vec<String> {
    let mut left = cpsloop::ipc::cleanup::loop_services(loop_id).unwrap_or_default();
    left.extend(cpsloop::ipc::cleanup::alive_nodes(loop_id).unwrap_or_default());
    left.extend(cpsloop::ipc::cleanup::dead_nodes(loop_id).unwrap_or_default());
    left
}

pub fn kill(pid: i32, sig: i32) {
    let pid = rustix::process::Pid::from_raw(pid).expect("a positive pid");
    let sig = rustix::process::Signal::from_named_raw(sig).expect("a named signal");
    // At worst the process is gone already (ESRCH).
    let _ = rustix::process::kill_process(pid, sig);
}

/// True once the launcher's trajectory temp file in `dir` holds data: rows are being written
/// (the launcher formats rows in chunks of 65536 while a long loop runs, ≈ 1 s of lockstep).
pub fn rows_started(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .any(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with("trajectory.csv")
                && name.ends_with(".tmp")
                && e.metadata().map(|m| m.len() > 0).unwrap_or(false)
        })
}

/// Whether the attacker of loop `loop_id` is past step 0, as `cpsloop attack status` reports
/// ("next step N"). Unlike [`rows_started`] it does not depend on the launcher's trajectory
/// writer, which defers rows in large batches (a slow transport fills one only after seconds).
pub fn loop_stepping(loop_id: &str) -> bool {
    let out = cpsloop(&["attack", "status", "--loop", loop_id]);
    let text = String::from_utf8_lossy(&out.stdout);
    text.split("next step ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse::<u64>().ok())
        .is_some_and(|n| n > 0)
}

/// Pids of the role process `role` of loop `loop_id` (`cpsloop-<role>` or `cpsloop <role>`).
pub fn role_pids(role: &str, loop_id: &str) -> Vec<i32> {
    pids_with(&[loop_id])
        .into_iter()
        .filter(|pid| {
            std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| {
                let args: Vec<&[u8]> = c.split(|b| *b == 0).collect();
                cpsloop::launcher::role_exe::role_of_cmdline(&args) == Some(role)
            })
        })
        .collect()
}
