//! The realtime loop as a user runs it: under a CPU load beside it no row is lost and the
//! misses the summary reports are the plant's own count; the scheduling each role got is
//! reported; without the privilege for SCHED_FIFO the run warns once and completes, and an
//! explicit priority it cannot have is refused before any role starts. No timing threshold:
//! how many periods are missed is the bench's business (`cpsloop bench`, `cpsloop rtcheck`).
//! The run under load has the machine to itself (its load takes both CPUs).

use std::process::Command;

use crate::support::{
    alone_on_the_machine, exe, loop_id, ok, sharing_the_machine, summary, LoopUnderTest,
};

/// Rows in trajectory.csv (the header left out).
fn rows(dir: &std::path::Path) -> usize {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
    text.lines().count() - 1
}

/// The plant's own count of deadline misses, from its log line "plant finished".
fn plant_logged_misses(stderr: &str) -> u64 {
    let line = stderr
        .lines()
        .find(|l| l.contains("plant finished"))
        .unwrap_or_else(|| panic!("no 'plant finished' line in:\n{stderr}"));
    let at = line
        .find("deadline_misses=")
        .expect("deadline_misses in the line")
        + 16;
    line[at..]
        .split(|c: char| !c.is_ascii_digit())
        .next()
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("a number after deadline_misses= in {line}"))
}

#[test]
fn under_load_no_row_is_lost_and_the_misses_are_the_plants() {
    let _machine = alone_on_the_machine();
    let run = LoopUnderTest::new("realtime-load")
        .env("RUST_LOG", "cpsloop_runtime=info")
        .mode_realtime()
        .args(["--load", "2", "--steps", "1500"])
        .run();
    run.ok();
    let stderr = run.stderr();
    let s = run.summary();
    assert_eq!(s["complete"], true, "{s}");
    assert_eq!(s["load"], 2);
    assert_eq!(s["missing_steps"].as_u64().unwrap_or(0), 0, "{s}");
    assert_eq!(rows(run.out()), 1500, "every step 0..1500 has its row");
    let misses = s["deadline_misses"]
        .as_u64()
        .expect("realtime counts misses");
    assert_eq!(misses, plant_logged_misses(&stderr));
    // What the kernel says each process got, in the loop's order, the launcher unchanged.
    let sched = s["scheduling"].as_str().expect("scheduling reported");
    let names: Vec<&str> = sched
        .split(',')
        .map(|p| p.split('=').next().unwrap())
        .collect();
    assert_eq!(
        names,
        ["plant", "attacker", "controller", "launcher"],
        "{sched}"
    );
    assert!(sched.ends_with("launcher=other"), "{sched}");
    let cpu = &s["cpu"];
    assert!(cpu["roles_s"].as_f64().unwrap() > 0.0, "{cpu}");
    assert!(cpu["wall_s"].as_f64().unwrap() > 1.0, "{cpu}");
    assert_eq!(s["wait"], "event", "realtime blocks on events by default");
}

/// `cpsloop ARGS` without CAP_SYS_NICE (RLIMIT_RTPRIO is 0 here): SCHED_FIFO is refused.
fn unprivileged(args: &[&str]) -> std::process::Output {
    Command::new("setpriv")
        .args([
            "--bounding-set",
            "-sys_nice",
            "--inh-caps",
            "-sys_nice",
            "--",
        ])
        .arg(exe())
        .args(args)
        .env_remove("RUST_LOG")
        .output()
        .expect("setpriv (util-linux) runs")
}

#[test]
fn without_the_privilege_the_run_warns_once_and_completes() {
    // As root (CI) RLIMIT_RTPRIO does not matter: drop the capability instead; a user who
    // is not root has neither, which is the same case.
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let id = loop_id("realtime-fallback");
    let out = unprivileged(&[
        "run",
        "--mode",
        "realtime",
        "--steps",
        "300",
        "--loop",
        &id,
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    ok(&out);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(
        stderr.matches("SCHED_FIFO was refused").count(),
        1,
        "one warning, not one per role:\n{stderr}"
    );
    assert!(stderr.contains("setcap cap_sys_nice+ep"), "{stderr}");
    let s = summary(dir.path());
    assert_eq!(s["complete"], true);
    assert_eq!(
        s["scheduling"],
        "plant=other,attacker=other,controller=other,launcher=other"
    );
    // An explicit priority it cannot have is an error, before any role starts.
    let out = unprivileged(&[
        "run",
        "--mode",
        "realtime",
        "--rt-priority",
        "20",
        "--steps",
        "10",
        "--out",
        dir.path().join("refused").to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--rt-priority 20: SCHED_FIFO refused"),
        "{stderr}"
    );
    assert!(!dir.path().join("refused").join("summary.json").exists());
}

#[test]
fn options_that_cannot_work_are_refused_with_the_reason() {
    for (args, says) in [
        (
            &["run", "--rt-priority", "10", "--steps", "10"][..],
            "--rt-priority 10: only in --mode realtime",
        ),
        (
            &[
                "run",
                "--mode",
                "realtime",
                "--wait",
                "spin",
                "--rt-priority",
                "10",
            ][..],
            "--wait spin with SCHED_FIFO",
        ),
        (&["run", "--rt-priority", "99"][..], "99"),
        (
            &[
                "run", "--mode", "realtime", "--dt", "0.0001", "--steps", "10",
            ][..],
            "too short for --mode realtime; allowed at least 0.0002 s (5000 Hz)",
        ),
    ] {
        let out = Command::new(exe()).args(args).output().expect("runs");
        assert!(!out.status.success(), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(says), "{args:?}: {stderr}");
    }
}
