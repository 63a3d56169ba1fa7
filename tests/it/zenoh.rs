//! The loop over Zenoh on loopback: lockstep equals `sim` (also with only the attacker's
//! controller-facing channels on Zenoh), realtime reports misses and hops, a killed
//! controller is reported, and a second publisher on `command` from another process fails
//! the loop. (That intruder is this test process with a session of the transport's own: a
//! second `cpsloop controller` on one host is refused by iceoryx2 before, at its telemetry
//! service.)

use crate::support::*;
use cpsloop_common::frames::CommandFrame;
use cpsloop_common::naming::Channel;
use cpsloop_runtime::transport::auth::FrameKey;
use cpsloop_runtime::transport::opts::{TransportKind, TransportOpts};
use cpsloop_runtime::transport::zenoh::ZenohLoop;

/// One loop at a time, with the machine to itself ([`alone_on_the_machine`]): loops of three
/// roles, each with Zenoh's thread pools, on a 2-CPU machine starve each other (no rows within
/// the wait, roles slow to exit) and take no less time in parallel than one after the other.
fn one_loop() -> MachineGuard {
    alone_on_the_machine()
}

fn run(tag: &str, extra: &[&str]) -> Finished {
    LoopUnderTest::new(tag).args(extra).run()
}

fn lockstep_equals_sim(tag: &str, transport: &[&str]) {
    let extra = ["--steps", "3000"];
    let run = run(tag, &[transport, &extra].concat());
    assert!(run.success(), "run failed: {}", run.stderr());
    let sim_dir = tempfile::tempdir().unwrap();
    let mut sim = vec!["sim", "--out", sim_dir.path().to_str().unwrap()];
    sim.extend_from_slice(&extra);
    let out = cpsloop(&sim);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let (r, s) = (run.summary(), summary(sim_dir.path()));
    assert!(r["trajectory_sha256"].is_string());
    assert_eq!(r["trajectory_sha256"], s["trajectory_sha256"]);
    assert_eq!(r["complete"], true);
    assert_eq!(r["lost_frames"], 0);
}

#[test]
fn lockstep_over_zenoh_equals_sim() {
    let _one = one_loop();
    lockstep_equals_sim("zenoh-lockstep", &["--transport", "zenoh"]);
}

#[test]
fn a_mixed_loop_with_the_controller_side_on_zenoh_equals_sim() {
    let _one = one_loop();
    let mixed = [
        "--transport",
        "iceoryx2",
        "--zenoh-channels",
        "sensor/attacked,command",
    ];
    lockstep_equals_sim("zenoh-mixed", &mixed);
}

#[test]
fn realtime_over_zenoh_reports_deadline_misses_and_hops() {
    let _one = one_loop();
    let rt = [
        "--transport",
        "zenoh",
        "--mode",
        "realtime",
        "--steps",
        "1500",
    ];
    let run = run("zenoh-realtime", &rt);
    assert!(run.success(), "run failed: {}", run.stderr());
    let s = run.summary();
    assert!(s["deadline_misses"].is_u64(), "{s}");
    assert!(s.get("fault_dropped").is_none(), "no --link-fault: {s}");
    let hops = &s["hops_ns"];
    assert!(hops.is_object(), "per-hop latency: {s}");
    // Every hop is measured on the samples the round trip is (those the controller answered
    // with an ETM event before the deadline); on a heavily loaded machine that can be none,
    // and then the summary says why: the events came late or the deadlines were missed.
    let counted = s["latency_ns"]["count"].as_u64().unwrap();
    let hop_names: Vec<&String> = hops.as_object().unwrap().keys().collect();
    assert_eq!(hop_names.len(), 4, "{hops}");
    for (name, h) in hops.as_object().unwrap() {
        assert_eq!(h["count"].as_u64(), Some(counted), "{name}: {h}");
        if counted > 0 {
            assert!(h["p50"].as_u64().unwrap() > 0, "{name}: {h}");
        }
    }
    let late = s["late_commands"].as_u64().unwrap() + s["late_frames"].as_u64().unwrap();
    assert!(
        counted > 0 || late > 0 || s["deadline_misses"].as_u64().unwrap() > 0,
        "no sample answered in time, and nothing late or missed: {s}"
    );
}

/// Starts an endless run over Zenoh (plus `extra`) and waits until it steps.
fn start_endless(tag: &str, extra: &[&str]) -> Running {
    LoopUnderTest::new(tag)
        .args(["--transport", "zenoh", "--steps", "100000000"])
        .args(extra)
        .spawn()
        .wait_stepping()
}

#[test]
fn sigkill_of_the_controller_over_zenoh_is_reported() {
    let _one = one_loop();
    let run = start_endless("zenoh-kill", &[]);
    let pids = role_pids("controller", &run.id);
    assert_eq!(pids.len(), 1, "controller process");
    kill(pids[0], libc::SIGKILL);
    let out = run.wait();
    let stderr = out.stderr();
    assert!(!out.success());
    assert!(
        stderr.contains("the controller process was killed by signal 9"),
        "{stderr}"
    );
    let s = out.summary();
    assert_eq!(s["complete"], false);
    assert!(s["steps_run"].as_u64().unwrap() > 0);
}

#[test]
fn a_second_publisher_on_command_from_another_process_fails_the_attacker() {
    let _one = one_loop();
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    let endpoint = format!("tcp/127.0.0.1:{port}");
    let run = start_endless("zenoh-intruder", &["--zenoh-listen", &endpoint]);
    let id = run.id.clone();
    // This process joins the loop's Zenoh network at the attacker's endpoint and declares a
    // publisher on the loop's command key, with the liveliness token every publisher of the
    // transport declares. It sends nothing.
    let opts = TransportOpts {
        kind: TransportKind::Zenoh,
        connect: vec![endpoint.clone()],
        ..Default::default()
    };
    let intruder = ZenohLoop::open(&opts, &id, "controller").expect("a session");
    let _publisher = intruder
        .publisher::<CommandFrame>(Channel::Command, &FrameKey::derive(b"the intruder's"))
        .expect("a publisher");
    let out = run.wait();
    let stderr = out.stderr();
    assert!(!out.success(), "{stderr}");
    let s = out.summary();
    assert_eq!(s["complete"], false);
    assert!(s["steps_run"].as_u64().unwrap() > 0, "{s}");
    let failure = s["failure"].as_str().expect("a failure").to_string();
    // The attacker, the command channel's subscriber, refuses it at its next frame; the
    // controller (the other publisher) and the plant are stopped by the launcher.
    let says = format!(
        "the attacker process exited with status 1: two publishers on cpsloop/{id}/command \
         (zenoh sessions "
    );
    assert!(failure.starts_with(&says), "{failure}");
    assert!(
        failure.contains(&intruder.zid()),
        "names the intruder's session: {failure}"
    );
    assert!(
        failure.ends_with("): refusing a loop whose frames may come from an intruder"),
        "{failure}"
    );
    assert!(
        stderr.contains(&failure),
        "the launcher says it too: {stderr}"
    );
}
