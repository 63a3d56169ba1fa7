//! The loop over Zenoh on loopback: lockstep equals `sim` (also with only the attacker's
//! controller-facing channels on Zenoh), realtime reports misses and hops, a killed
//! controller is reported. (A second publisher on a channel is refused: the transport's own
//! test, runtime/src/runtime/transport/zenoh_tests.rs; on one host iceoryx2 refuses a second
//! controller before, at its telemetry service.)

mod support;

use std::time::Duration;

use support::*;

fn run(tag: &str, extra: &[&str]) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    let id = loop_id(tag);
    let mut args = vec!["run", "--loop", &id, "--out", dir.path().to_str().unwrap()];
    args.extend_from_slice(extra);
    let out = cpsloop(&args);
    (dir, out)
}

fn lockstep_equals_sim(tag: &str, transport: &[&str]) {
    let extra = ["--steps", "3000"];
    let (run_dir, out) = run(tag, &[transport, &extra].concat());
    assert!(
        out.status.success(),
        "run failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sim_dir = tempfile::tempdir().unwrap();
    let mut sim = vec!["sim", "--out", sim_dir.path().to_str().unwrap()];
    sim.extend_from_slice(&extra);
    let out = cpsloop(&sim);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (r, s) = (summary(run_dir.path()), summary(sim_dir.path()));
    assert!(r["trajectory_sha256"].is_string());
    assert_eq!(r["trajectory_sha256"], s["trajectory_sha256"]);
    assert_eq!(r["complete"], true);
    assert_eq!(r["lost_frames"], 0);
}

#[test]
fn lockstep_over_zenoh_equals_sim() {
    lockstep_equals_sim("lockstep", &["--transport", "zenoh"]);
}

#[test]
fn a_mixed_loop_with_the_controller_side_on_zenoh_equals_sim() {
    let mixed = [
        "--transport",
        "iceoryx2",
        "--zenoh-channels",
        "sensor/attacked,command",
    ];
    lockstep_equals_sim("mixed", &mixed);
}

#[test]
fn realtime_over_zenoh_reports_deadline_misses_and_hops() {
    let rt = [
        "--transport",
        "zenoh",
        "--mode",
        "realtime",
        "--steps",
        "1500",
    ];
    let (dir, out) = run("realtime", &rt);
    assert!(
        out.status.success(),
        "run failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = summary(dir.path());
    assert!(s["deadline_misses"].is_u64(), "{s}");
    let hops = &s["hops_ns"];
    assert!(hops.is_object(), "per-hop latency: {s}");
    for (name, h) in hops.as_object().unwrap() {
        assert!(h["count"].as_u64().unwrap_or(0) > 0, "{name}: {h}");
    }
}

#[test]
fn sigkill_of_the_controller_over_zenoh_is_reported() {
    let dir = tempfile::tempdir().unwrap();
    let id = loop_id("kill");
    let args = [
        "run",
        "--transport",
        "zenoh",
        "--loop",
        &id,
        "--out",
        dir.path().to_str().unwrap(),
        "--steps",
        "100000000",
    ];
    let child = spawn(&args);
    assert!(
        wait_for(Duration::from_secs(30), || rows_started(dir.path())),
        "no rows"
    );
    let pids = role_pids("controller", &id);
    assert_eq!(pids.len(), 1, "controller process");
    kill(pids[0], libc::SIGKILL);
    let out = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success());
    assert!(
        stderr.contains("the controller process was killed by signal 9"),
        "{stderr}"
    );
    let s = summary(dir.path());
    assert_eq!(s["complete"], false);
    assert!(s["steps_run"].as_u64().unwrap() > 0);
}
