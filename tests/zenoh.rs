//! The loop over Zenoh on loopback: lockstep equals `sim`, realtime reports misses and hops,
//! a killed controller is reported, a second command publisher is refused.

mod support;

use std::process::{Command, Stdio};
use std::time::Duration;

use support::*;

fn run(tag: &str, extra: &[&str]) -> (tempfile::TempDir, std::process::Output) {
    let dir = tempfile::tempdir().unwrap();
    let id = loop_id(tag);
    let mut args = vec![
        "run",
        "--transport",
        "zenoh",
        "--loop",
        &id,
        "--out",
        dir.path().to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    let out = cpsloop(&args);
    (dir, out)
}

#[test]
fn lockstep_over_zenoh_equals_sim() {
    let extra = ["--steps", "3000"];
    let (run_dir, out) = run("lockstep", &extra);
    assert!(
        out.status.success(),
        "run failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let sim_dir = tempfile::tempdir().unwrap();
    let mut sim = vec!["sim", "--out", sim_dir.path().to_str().unwrap()];
    sim.extend_from_slice(&extra);
    let out = cpsloop(&sim);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let (r, s) = (summary(run_dir.path()), summary(sim_dir.path()));
    assert!(r["trajectory_sha256"].is_string());
    assert_eq!(r["trajectory_sha256"], s["trajectory_sha256"]);
    assert_eq!(r["complete"], true);
    assert_eq!(r["lost_frames"], 0);
}

#[test]
fn realtime_over_zenoh_reports_deadline_misses_and_hops() {
    let (dir, out) = run("realtime", &["--mode", "realtime", "--steps", "1500"]);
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

/// A free loopback port for a by-hand loop.
fn free_port() -> u16 {
    let l = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

fn role(name: &str, id: &str, zenoh: &[&str]) -> std::process::Child {
    let mut args = vec![
        name,
        "--loop",
        id,
        "--transport",
        "zenoh",
        "--steps",
        "100000",
        "--timeout",
        "20",
    ];
    args.extend_from_slice(zenoh);
    Command::new(exe())
        .args(&args)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap()
}

#[test]
fn a_second_command_publisher_is_refused() {
    let id = loop_id("dup");
    let hub = format!("tcp/127.0.0.1:{}", free_port());
    let connect = ["--zenoh-connect", hub.as_str()];
    let mut first = role("controller", &id, &connect);
    let mut second = role("controller", &id, &connect);
    let mut plant = role("plant", &id, &connect);
    let attacker = role("attacker", &id, &["--zenoh-listen", hub.as_str()]);
    let out = attacker.wait_with_output().unwrap();
    for c in [&mut first, &mut second, &mut plant] {
        let _ = c.kill();
        let _ = c.wait();
    }
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{stderr}");
    assert!(
        stderr.contains(&format!("two publishers on cpsloop/{id}/command")),
        "{stderr}"
    );
}
