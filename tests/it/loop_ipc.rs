//! The three-process loop with real processes and real shared memory.

use std::time::{Duration, Instant};

use crate::support::*;
use cpsloop_common::frames::CommandFrame;
use cpsloop_common::naming::Channel;

fn run_and_sim(tag: &str, extra: &[&str]) -> (Finished, tempfile::TempDir) {
    let sim_dir = tempfile::tempdir().unwrap();
    let run = LoopUnderTest::new(tag)
        .args(["--mode", "lockstep"])
        .args(extra)
        .run();
    let id = run.id.clone();
    assert!(run.success(), "run failed: {}", run.stderr());
    let mut sim_args = vec!["sim", "--out", sim_dir.path().to_str().unwrap()];
    sim_args.extend_from_slice(extra);
    let out = cpsloop(&sim_args);
    assert!(
        out.status.success(),
        "sim failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        loop_leftovers(&id).is_empty(),
        "resources left: {:?}",
        loop_leftovers(&id)
    );
    (run, sim_dir)
}

#[test]
fn lockstep_trajectory_equals_sim_byte_for_byte() {
    let _machine = sharing_the_machine();
    for (tag, extra) in [
        ("ipc-short", vec!["--steps", "3000", "--attack", "none"]),
        ("ipc-full", vec![]),
        (
            "ipc-baseline",
            vec![
                "--steps",
                "5000",
                "--controller",
                "baseline",
                "--etm",
                "time",
            ],
        ),
    ] {
        let (run, sim) = run_and_sim(tag, &extra);
        let a = read(&run.out().join("trajectory.csv"));
        let b = read(&sim.path().join("trajectory.csv"));
        assert!(a.len() > 1000);
        assert!(a == b, "{tag}: lockstep trajectory differs from sim");
        let (rs, ss) = (run.summary(), summary(sim.path()));
        assert_eq!(rs["trajectory_sha256"], ss["trajectory_sha256"]);
        assert_eq!(rs["transmissions"], ss["transmissions"]);
        assert_eq!(rs["lost_frames"], 0);
        assert_eq!(rs["complete"], true);
        assert_eq!(rs["mode"], "lockstep");
        let steps = rs["steps_run"].as_u64().unwrap();
        assert!(steps > 0);
        assert_eq!(
            rs["latency_ns"]["count"].as_u64(),
            Some(steps),
            "{tag}: every step has a loop latency"
        );
        assert!(ss.get("latency_ns").is_none(), "sim has no latency");
    }
}

/// Every telemetry batch size records every step the same way: a batch that does not divide
/// the steps (5 of 3001) still delivers its last frames.
#[test]
fn every_telemetry_batch_size_records_the_same_trajectory() {
    let _machine = sharing_the_machine();
    let sim_dir = tempfile::tempdir().unwrap();
    let steps = ["--steps", "3001", "--attack", "paper"];
    let mut sim_args = vec!["sim", "--out", sim_dir.path().to_str().unwrap()];
    sim_args.extend_from_slice(&steps);
    assert!(cpsloop(&sim_args).status.success());
    let want = summary(sim_dir.path())["trajectory_sha256"].clone();
    for (batch, nice) in [("1", "0"), ("5", "10"), ("16", "19")] {
        let run = LoopUnderTest::new(&format!("ipc-batch{batch}"))
            .args(steps)
            .args(["--telemetry-batch", batch, "--recorder-nice", nice])
            .run();
        assert!(run.success(), "batch {batch}: {}", run.stderr());
        let s = run.summary();
        assert_eq!(s["trajectory_sha256"], want, "batch {batch}");
        assert_eq!(s["steps_run"], 3001);
        assert_eq!(s["telemetry_batch"].as_u64(), batch.parse::<u64>().ok());
        assert_eq!(s["recorder_nice"].as_i64(), nice.parse::<i64>().ok());
    }
}

#[test]
fn two_loops_at_once_do_not_cross_talk() {
    let _machine = sharing_the_machine();
    let dirs: Vec<_> = (0..2).map(|_| tempfile::tempdir().unwrap()).collect();
    let ids = [loop_id("ipc-twin-a"), loop_id("ipc-twin-b")];
    let attacks = ["none", "paper"];
    let children: Vec<_> = (0..2)
        .map(|i| {
            spawn(&[
                "run",
                "--loop",
                &ids[i],
                "--steps",
                "8000",
                "--attack",
                attacks[i],
                "--out",
                dirs[i].path().to_str().unwrap(),
            ])
        })
        .collect();
    for (i, c) in children.into_iter().enumerate() {
        let out = c.wait_with_output().unwrap();
        assert!(
            out.status.success(),
            "loop {i}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for i in 0..2 {
        let sim = tempfile::tempdir().unwrap();
        let out = cpsloop(&[
            "sim",
            "--steps",
            "8000",
            "--attack",
            attacks[i],
            "--out",
            sim.path().to_str().unwrap(),
        ]);
        assert!(out.status.success());
        assert!(
            read(&dirs[i].path().join("trajectory.csv"))
                == read(&sim.path().join("trajectory.csv")),
            "loop {i} differs from its own sim: cross-talk"
        );
        assert!(loop_leftovers(&ids[i]).is_empty());
    }
    assert_ne!(
        read(&dirs[0].path().join("trajectory.csv")),
        read(&dirs[1].path().join("trajectory.csv"))
    );
}

#[test]
fn a_second_publisher_on_the_command_service_is_refused() {
    let _machine = sharing_the_machine();
    let run = LoopUnderTest::new("ipc-rogue").steps(100_000_000).spawn();
    let id = run.id.clone();
    assert!(
        wait_for(Duration::from_secs(20), || {
            cpsloop_runtime::ipc::cleanup::alive_nodes(&id)
                .map(|n| n.len() >= 4)
                .unwrap_or(false)
        }),
        "loop did not start"
    );
    assert!(
        wait_for(Duration::from_secs(20), || rows_started(run.out())),
        "no rows recorded"
    );
    let node = cpsloop_runtime::ipc::create_node(&id, "rogue", None).unwrap();
    let rogue = cpsloop_runtime::ipc::Tx::<CommandFrame>::new(&node, &id, Channel::Command, false);
    // The whole chain: iceoryx2's error is the source of the publisher context.
    let err = format!(
        "{:#}",
        rogue.err().expect("a second publisher must be refused")
    );
    assert!(err.contains("ExceedsMaxSupportedPublishers"), "{err}");
    drop(node);
    kill(run.pid(), libc::SIGINT);
    let started = Instant::now();
    let out = run.wait();
    assert!(
        started.elapsed() < Duration::from_secs(5),
        "Ctrl-C took {:?}",
        started.elapsed()
    );
    assert!(!out.success(), "an interrupted run exits non-zero");
    let s = out.summary();
    assert_eq!(s["complete"], false);
    assert!(s["steps_run"].as_u64().unwrap() > 0);
    assert!(
        loop_leftovers(&id).is_empty(),
        "Ctrl-C left {:?}",
        loop_leftovers(&id)
    );
}

#[test]
fn sigkill_of_the_attacker_is_named_and_cleaned_up() {
    let _machine = sharing_the_machine();
    let run = LoopUnderTest::new("ipc-kill").steps(100_000_000).spawn();
    let id = run.id.clone();
    let found = wait_for(Duration::from_secs(20), || {
        !role_pids("attacker", &id).is_empty()
    });
    assert!(found, "attacker process not found");
    // Let it record some rows, then kill it.
    assert!(
        wait_for(Duration::from_secs(20), || rows_started(run.out())),
        "no rows recorded"
    );
    let killed_at = Instant::now();
    for pid in role_pids("attacker", &id) {
        kill(pid, libc::SIGKILL);
    }
    let out = run.wait();
    let took = killed_at.elapsed();
    let stderr = out.stderr();
    assert!(!out.success());
    assert!(
        stderr.contains("attacker"),
        "stderr must name the attacker: {stderr}"
    );
    assert!(stderr.contains("SIGKILL"), "and why: {stderr}");
    assert!(took < Duration::from_secs(5), "supervisor took {took:?}");
    let s = out.summary();
    assert_eq!(s["complete"], false);
    assert!(s["failure"].as_str().unwrap().contains("attacker"));
    let csv = read(&out.out().join("trajectory.csv"));
    assert!(
        csv.split(|b| *b == b'\n').count() > 2,
        "rows recorded before the crash are kept"
    );
    assert!(
        loop_leftovers(&id).is_empty(),
        "stale resources left: {:?}",
        loop_leftovers(&id)
    );
}
