//! What `sim` writes and prints, run through the binary as a user would.

use std::time::Duration;

use crate::support::{
    cpsloop, kill, loop_id, rows_started, sharing_the_machine, spawn, summary, wait_for,
    LoopUnderTest,
};

fn tmp_files(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

#[test]
fn a_run_diverged_before_half_time_has_no_band() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    // sign-flip leaves Assumption 1 and diverges at t ≈ 19 s, before T/2 = 20 s.
    let o = cpsloop(&["sim", "--attack", "sign-flip", "--out", out]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    let s = summary(dir.path());
    assert_eq!(s["diverged"], true, "{s}");
    assert!(s["max_abs_x_last_half"].is_null(), "{s}");
    assert!(stdout.contains("max|x| (t ≥ T/2) = –"), "{stdout}");
}

#[test]
fn summary_reports_the_attack_impact_per_profile() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    let o = cpsloop(&[
        "sim",
        "--steps",
        "3000",
        "--attack",
        "none",
        "--set",
        "timeline=[{t = 1.0, attack = \"paper\"}]",
        "--out",
        out,
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s = summary(dir.path());
    let a = &s["attack_impact"];
    let segs = a["segments"].as_array().expect("segments");
    assert_eq!(segs.len(), 2, "{a}");
    assert_eq!(
        (segs[0]["profile"].as_u64(), segs[0]["steps"].as_u64()),
        (Some(0), Some(1000))
    );
    assert_eq!(
        (segs[1]["profile"].as_u64(), segs[1]["from_step"].as_u64()),
        (Some(1), Some(1000))
    );
    // No attack before the swap: the residual comes from the paper attack alone.
    assert!(a["residual_max_abs"].as_f64().unwrap() > 0.0, "{a}");
    let iae: f64 = segs.iter().map(|g| g["iae"].as_f64().unwrap()).sum();
    assert!((iae - s["iae"].as_f64().unwrap()).abs() < 1e-9, "{s}");
}

#[test]
fn an_interrupted_sim_writes_what_it_has_and_leaves_no_temporaries() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    // Far longer than the test waits.
    let child = spawn(&["sim", "--steps", "100000000", "--out", out]);
    assert!(
        wait_for(Duration::from_secs(60), || rows_started(dir.path())),
        "the sim never started writing"
    );
    kill(child.id() as i32, libc::SIGINT);
    let o = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert_eq!(
        o.status.code(),
        Some(1),
        "stopped cleanly, not by the signal: {stderr}"
    );
    let s = summary(dir.path());
    assert_eq!(s["complete"], false, "{s}");
    assert!(s["failure"].as_str().unwrap().contains("SIGINT"), "{s}");
    let rows = std::fs::read_to_string(dir.path().join("trajectory.csv"))
        .unwrap()
        .lines()
        .count() as u64
        - 1;
    assert_eq!(rows, s["steps_run"].as_u64().unwrap());
    assert!(dir.path().join("scenario.toml").is_file());
    assert!(
        tmp_files(dir.path()).is_empty(),
        "{:?}",
        tmp_files(dir.path())
    );
}

#[test]
fn decimate_and_no_trajectory_write_less_and_say_so() {
    let dir = tempfile::tempdir().unwrap();
    let path = |name: &str| dir.path().join(name);
    let run = |name: &str, extra: &[&str]| {
        let out = path(name);
        let mut args = vec!["sim", "--steps", "1000", "--out", out.to_str().unwrap()];
        args.extend_from_slice(extra);
        let o = cpsloop(&args);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            summary(&out),
            std::fs::read_to_string(out.join("trajectory.csv")).ok(),
        )
    };
    let (full, all) = run("full", &[]);
    let (dec, some) = run("dec", &["--decimate", "10"]);
    let (none, absent) = run("none", &["--no-trajectory"]);
    let (all, some) = (all.unwrap(), some.unwrap());
    // Every 10th step's row, the same bytes as in the full file.
    let kept: Vec<&str> = all
        .lines()
        .enumerate()
        .filter(|(i, _)| *i == 0 || (i - 1) % 10 == 0)
        .map(|(_, l)| l)
        .collect();
    assert_eq!(some.lines().collect::<Vec<_>>(), kept);
    assert_eq!(dec["decimate"], 10);
    assert!(
        full.get("decimate").is_none(),
        "the default writes every row"
    );
    assert_ne!(dec["trajectory_sha256"], full["trajectory_sha256"]);
    // The metrics use every step either way.
    for key in ["iae", "transmissions", "max_abs_x_last_half"] {
        assert_eq!(dec[key], full[key], "{key}");
        assert_eq!(none[key], full[key], "{key}");
    }
    assert!(absent.is_none());
    assert!(none["trajectory_sha256"].is_null());
    let o = cpsloop(&[
        "sim",
        "--decimate",
        "0",
        "--out",
        path("zero").to_str().unwrap(),
    ]);
    assert!(!o.status.success());
}

#[test]
fn clean_removes_the_temporaries_of_dead_writers() {
    let dir = tempfile::tempdir().unwrap();
    // Pids are below 2^22 on Linux: this writer never exists.
    let stale = dir.path().join("trajectory.csv.2147483647.0.tmp");
    let live = dir
        .path()
        .join(format!("trajectory.csv.{}.0.tmp", std::process::id()));
    std::fs::write(&stale, b"x").unwrap();
    std::fs::write(&live, b"x").unwrap();
    // With a loop of its own: `clean` without `--loop` would also remove the dead nodes of
    // every other test's loop.
    let o = cpsloop(&[
        "clean",
        "--loop",
        &loop_id("outputs-clean"),
        "--out",
        dir.path().to_str().unwrap(),
    ]);
    assert!(o.status.success());
    assert!(String::from_utf8_lossy(&o.stdout).contains("trajectory.csv.2147483647.0.tmp"));
    assert!(!stale.exists() && live.exists());
}

#[test]
fn realtime_shows_deadline_misses_missing_rows_and_what_latency_counts() {
    let _machine = sharing_the_machine();
    let run = LoopUnderTest::new("outputs-rt-console")
        .mode_realtime()
        .steps(1500)
        .run();
    let stdout = run.stdout();
    assert!(run.success(), "{stdout}\n{}", run.stderr());
    let s = run.summary();
    let misses = s["deadline_misses"].as_u64().expect("deadline_misses");
    assert!(
        stdout.contains(&format!("deadline misses={misses} of ")),
        "{stdout}"
    );
    let missing = s["missing_steps"].as_u64().expect("missing_steps");
    assert!(
        stdout.contains(&format!("missing rows={missing}:")),
        "{stdout}"
    );
    let count = s["latency_ns"]["count"].as_u64().unwrap();
    let covers = s["latency_covers"].as_str().expect("latency_covers");
    assert!(
        covers.starts_with(&format!("{count} samples: those the controller answered")),
        "{covers}"
    );
    assert!(
        stdout.contains(&format!("latency counts {covers}")),
        "{stdout}"
    );
}

#[test]
fn lockstep_prints_no_deadline_count_and_logs_have_no_colour_codes() {
    let _machine = sharing_the_machine();
    let run = LoopUnderTest::new("outputs-ls-console")
        .steps(500)
        .env("RUST_LOG", "info")
        .run();
    assert!(run.success());
    let (stdout, stderr) = (run.stdout(), run.stderr());
    assert!(stderr.contains("plant finished"), "{stderr}");
    assert!(!stderr.contains("deadline"), "{stderr}");
    assert!(!stdout.contains("deadline"), "{stdout}");
    // stderr is a pipe here: no ANSI escape codes.
    assert!(!stderr.contains('\u{1b}'), "{stderr}");
    assert!(run.summary().get("deadline_misses").is_none());
}

#[test]
fn a_role_started_by_hand_says_what_it_waits_for() {
    let o = cpsloop(&[
        "controller",
        "--loop",
        &loop_id("outputs-by-hand"),
        "--timeout",
        "0.5",
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("waiting for the attacker"), "{stderr}");
    assert!(stderr.contains("to connect"), "{stderr}");
}
