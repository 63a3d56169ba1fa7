//! Faults of the launcher itself: stopped (SIGSTOP … SIGCONT), killed (SIGKILL), terminated
//! (SIGTERM), and a full output disk. A lockstep run records every step or fails; the roles
//! never outlive their launcher; `clean` removes whatever a killed launcher left.
//!
//! Each test has the machine to itself ([`alone_on_the_machine`]: they load a 2-core machine
//! with three busy processes each, and bound how long the roles take to react); bounds are
//! generous, the measured figures are printed (`--nocapture`).
//!
//! The full-disk test mounts a tmpfs, which needs root: it is ignored by default and run by
//! `.ci/run` (`cargo test --release --test it -- --ignored fault_injection::`).

use std::path::Path;
use std::time::{Duration, Instant};

use crate::support::*;

/// Generous bound for processes to be gone (the measured figure is far lower).
const GONE_WITHIN: Duration = Duration::from_secs(5);

const ROLES: [&str; 3] = ["plant", "attacker", "controller"];

/// Whether `pid` is a live process (an exited one that nobody reaped yet is not).
fn running(pid: i32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        // The state follows the parenthesised command name.
        Ok(stat) => stat
            .rsplit_once(')')
            .is_some_and(|(_, rest)| !rest.trim_start().starts_with(['Z', 'X'])),
        Err(_) => false,
    }
}

/// Pids of the three roles of `loop_id`, once all three run.
fn role_pids_of(loop_id: &str) -> Vec<i32> {
    let mut pids = Vec::new();
    assert!(
        wait_for(Duration::from_secs(20), || {
            pids = ROLES.iter().flat_map(|r| role_pids(r, loop_id)).collect();
            pids.len() == 3
        }),
        "the three roles of {loop_id} did not start: {pids:?}"
    );
    pids
}

/// How long until none of `pids` runs, or None if some still run after [`GONE_WITHIN`].
fn time_until_gone(pids: &[i32]) -> Option<Duration> {
    let t0 = Instant::now();
    while t0.elapsed() < GONE_WITHIN {
        if !pids.iter().any(|&p| running(p)) {
            return Some(t0.elapsed());
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    None
}

/// Starts a run and waits until it writes rows (the first batch of a lockstep run).
fn start(tag: &str, extra: &[&str]) -> Running {
    let run = start_only(tag, extra);
    assert!(
        wait_for(Duration::from_secs(30), || rows_started(run.out())),
        "{tag}: no rows"
    );
    run
}

/// Starts a run and waits until its three roles run.
fn start_only(tag: &str, extra: &[&str]) -> Running {
    let run = LoopUnderTest::new(tag).args(extra).spawn();
    role_pids_of(&run.id);
    run
}

/// Stops the launcher for `pause`, then lets it go on; waits for its end. (The pause is what
/// the tests measure the launcher against: a fixed time, not a condition.)
fn pause_launcher(run: Running, pause: Duration) -> Finished {
    let pid = run.pid();
    kill(pid, libc::SIGSTOP);
    std::thread::sleep(pause);
    kill(pid, libc::SIGCONT);
    run.wait()
}

fn rows(dir: &Path) -> u64 {
    let csv = read(&dir.join("trajectory.csv"));
    csv.iter().filter(|&&b| b == b'\n').count() as u64 - 1
}

fn temporaries(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn a_stopped_launcher_loses_no_lockstep_step_or_the_run_fails() {
    let _machine = alone_on_the_machine();
    let steps = 400_000u64;
    let run = start("fault-sigstop", &["--steps", &steps.to_string()]);
    let (dir, id) = (run.out().to_path_buf(), run.id.clone());
    let out = pause_launcher(run, Duration::from_secs(2));
    let stderr = out.stderr();
    let s = summary(&dir);
    let recorded = rows(&dir);
    let missing = s["missing_steps"].as_u64().expect("missing_steps reported");
    println!(
        "SIGSTOP 2 s in lockstep: complete={} exit={:?} rows={recorded}/{steps} missing_steps={missing} lost_frames={}",
        s["complete"], out.status().code(), s["lost_frames"]
    );
    if s["complete"] == true {
        assert!(out.success(), "{stderr}");
        assert_eq!(recorded, steps, "complete, so every step has its row");
        assert_eq!(s["steps_run"], steps);
        assert_eq!(missing, 0);
        assert_eq!(s["lost_frames"], 0);
    } else {
        assert!(!out.success(), "an incomplete run exits non-zero");
        assert!(s["failure"].is_string(), "{s}");
    }
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );
}

#[test]
fn a_launcher_stopped_longer_than_the_timeout_fails_the_lockstep_run() {
    let _machine = alone_on_the_machine();
    let run = start(
        "fault-sigstop-long",
        &["--steps", "100000000", "--timeout", "1"],
    );
    let id = run.id.clone();
    let pids = role_pids_of(&id);
    let out = pause_launcher(run, Duration::from_secs(3));
    let stderr = out.stderr();
    assert!(!out.success());
    assert!(
        stderr.contains("lockstep telemetry is never dropped"),
        "the roles name why they gave up: {stderr}"
    );
    let s = out.summary();
    assert_eq!(s["complete"], false);
    assert!(
        rows(out.out()) < 100_000_000,
        "an incomplete run has fewer rows"
    );
    assert_eq!(time_until_gone(&pids).map(|_| ()), Some(()), "roles left");
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );
}

#[test]
fn a_stopped_launcher_in_realtime_loses_no_row() {
    let _machine = alone_on_the_machine();
    // 2 kHz for 10 s; stopped 6 s = 12000 samples, more than the launcher's telemetry queue
    // holds (512 batches): the roles keep what it refuses and send it when it runs again.
    let steps = 20_000u64;
    // Realtime rows reach the file only at the end (in batches of 65536): stop the launcher a
    // while after the roles started instead.
    let run = start_only(
        "fault-rt-sigstop",
        &[
            "--mode",
            "realtime",
            "--dt",
            "0.0005",
            "--steps",
            &steps.to_string(),
        ],
    );
    let id = run.id.clone();
    // 1.5 s into the run (3000 samples at 2 kHz), as the loop's attacker counts them.
    assert!(
        wait_for(Duration::from_secs(30), || attacker_step(&id) > 3000),
        "the loop did not run"
    );
    let out = pause_launcher(run, Duration::from_secs(6));
    let dir = out.out();
    let s = summary(dir);
    let missing = s["missing_steps"].as_u64().expect("missing_steps reported");
    println!(
        "SIGSTOP 6 s in realtime: complete={} rows={}/{steps} missing_steps={missing}",
        s["complete"],
        rows(dir),
    );
    assert!(out.success(), "a starved launcher does not fail the run");
    assert_eq!(s["complete"], true);
    assert_eq!(s["diverged"], false);
    assert_eq!(
        missing, 0,
        "the roles kept every row the stopped launcher could not take"
    );
    assert_eq!(rows(dir), steps, "every step is a row");
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );
}

#[test]
fn roles_exit_when_the_launcher_is_killed_and_clean_removes_the_rest() {
    let _machine = alone_on_the_machine();
    let mut run = start("fault-kill9", &["--steps", "100000000"]);
    let id = run.id.clone();
    let pids = role_pids_of(&id);
    kill(run.pid(), libc::SIGKILL);
    let took = time_until_gone(&pids);
    run.child.wait().unwrap();
    let dir = run.out();
    println!("roles gone {took:?} after SIGKILL of the launcher");
    assert!(took.is_some(), "roles still running: {pids:?}");
    assert!(
        !temporaries(dir).is_empty(),
        "a killed launcher leaves its temporary"
    );

    let out = cpsloop(&["clean", "--loop", &id, "--out", dir.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "{stdout}");
    assert!(stdout.contains("trajectory.csv."), "{stdout}");
    assert_eq!(temporaries(dir), Vec::<String>::new());
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );

    // The loop id is free again.
    let out = cpsloop(&[
        "run",
        "--loop",
        &id,
        "--steps",
        "200",
        "--out",
        dir.to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
}

#[test]
fn roles_exit_when_the_launcher_is_terminated() {
    let _machine = alone_on_the_machine();
    let run = start("fault-sigterm", &["--steps", "100000000"]);
    let id = run.id.clone();
    let pids = role_pids_of(&id);
    kill(run.pid(), libc::SIGTERM);
    let took = time_until_gone(&pids);
    let out = run.wait();
    println!("roles gone {took:?} after SIGTERM of the launcher");
    assert!(took.is_some(), "roles still running: {pids:?}");
    assert!(!out.success());
    let s = out.summary();
    assert_eq!(s["complete"], false);
    assert_eq!(
        s["failure"], "interrupted by SIGTERM",
        "the signal is named"
    );
    assert_eq!(
        s["lost_frames"], 0,
        "rows recorded before the stop are whole"
    );
    assert_eq!(temporaries(out.out()), Vec::<String>::new());
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );
}

#[test]
fn a_role_terminated_directly_exits_at_once() {
    let _machine = alone_on_the_machine();
    let run = start("fault-role-sigterm", &["--steps", "100000000"]);
    let id = run.id.clone();
    let pids = role_pids_of(&id);
    for &p in &pids {
        kill(p, libc::SIGTERM);
    }
    let took = time_until_gone(&pids);
    let out = run.wait();
    println!("roles gone {took:?} after SIGTERM of each role");
    assert!(took.is_some(), "roles still running: {pids:?}");
    assert!(!out.success());
    assert!(loop_leftovers(&id).is_empty());
}

/// A small tmpfs, unmounted on drop.
struct SmallDisk {
    dir: tempfile::TempDir,
}

impl SmallDisk {
    /// Mounts a tmpfs of `size` (e.g. "4m"), or says why it cannot (as root, it can).
    fn mount(size: &str) -> Result<Self, String> {
        // SAFETY: geteuid has no preconditions.
        if unsafe { libc::geteuid() } != 0 {
            return Err("not running as root".into());
        }
        let dir = tempfile::tempdir().map_err(|e| e.to_string())?;
        let out = std::process::Command::new("mount")
            .args(["-t", "tmpfs", "-o", &format!("size={size}"), "tmpfs"])
            .arg(dir.path())
            .output()
            .map_err(|e| format!("running mount: {e}"))?;
        if !out.status.success() {
            return Err(format!(
                "mount failed: {}",
                String::from_utf8_lossy(&out.stderr).trim()
            ));
        }
        Ok(Self { dir })
    }
}

impl Drop for SmallDisk {
    fn drop(&mut self) {
        let _ = std::process::Command::new("umount")
            .arg(self.dir.path())
            .status();
    }
}

#[test]
#[ignore = "needs root (mounts a tmpfs): run by .ci/run with --ignored"]
fn a_full_disk_fails_the_run_without_orphans_or_a_file_that_looks_complete() {
    let _machine = alone_on_the_machine();
    let disk =
        SmallDisk::mount("4m").unwrap_or_else(|why| panic!("cannot mount a small tmpfs: {why}"));
    let out_dir = disk.dir.path();
    let run = LoopUnderTest::new("fault-fulldisk")
        .steps(400_000)
        .out(out_dir)
        .spawn();
    let id = run.id.clone();
    let pids = role_pids_of(&id);
    let out = run.wait();
    let stderr = out.stderr();
    assert!(!out.success(), "a full disk fails the run");
    assert!(stderr.contains("No space left"), "{stderr}");
    let took = time_until_gone(&pids);
    println!("full disk: roles gone {took:?} after the launcher exited; {stderr}");
    assert!(took.is_some(), "orphans: {pids:?}");
    assert!(
        !out_dir.join("trajectory.csv").exists(),
        "no half trajectory under the final name"
    );
    assert_eq!(temporaries(out_dir), Vec::<String>::new());
    if out_dir.join("summary.json").exists() {
        assert_eq!(summary(out_dir)["complete"], false);
    }
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );
}

/// A role stopped (SIGSTOP) for longer than `--timeout` fails the run naming that role, not
/// the peer that gave up waiting on it: lockstep follows whom each role waited on, realtime
/// (where nobody waits on the controller) notices its telemetry stopped.
#[test]
fn a_hung_role_is_named_in_both_modes() {
    let _machine = alone_on_the_machine();
    for (mode, role) in [
        ("lockstep", "controller"),
        ("realtime", "controller"),
        ("lockstep", "plant"),
        ("realtime", "plant"),
        ("lockstep", "attacker"),
        ("realtime", "attacker"),
    ] {
        let tag = format!("fault-hang-{mode}-{role}");
        let run = start_only(
            &tag,
            &["--mode", mode, "--steps", "100000000", "--timeout", "1"],
        );
        let id = run.id.clone();
        // Let the loop run a moment first: until its attacker is past step 1000.
        assert!(
            wait_for(Duration::from_secs(30), || attacker_step(&id) > 1000),
            "{tag}: the loop did not start"
        );
        let pid = role_pids(role, &id)[0];
        kill(pid, libc::SIGSTOP);
        let stopped = Instant::now();
        let out = run.wait();
        let took = stopped.elapsed();
        kill(pid, libc::SIGCONT);
        println!("{mode}: a stopped {role} named after {took:?}");
        assert!(!out.success(), "{tag}");
        let s = out.summary();
        assert_eq!(s["complete"], false, "{tag}");
        let failure = s["failure"].as_str().unwrap_or_default();
        assert!(
            failure.starts_with(&format!("the {role} stopped making progress")),
            "{tag}: {failure}"
        );
        assert!(failure.contains("stopped (SIGSTOP"), "{tag}: {failure}");
        assert!(took < Duration::from_secs(5), "{tag}: took {took:?}");
        assert!(
            time_until_gone(&[pid]).is_some(),
            "{tag}: the stopped {role} was reaped"
        );
        assert!(
            loop_leftovers(&id).is_empty(),
            "{tag}: {:?}",
            loop_leftovers(&id)
        );
    }
}
