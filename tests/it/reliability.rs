//! Reliability with the real processes: crashes of each role, `clean`, restart, bad frames,
//! divergence, isolation between loops.

use std::time::{Duration, Instant};

use crate::support::*;

fn long_run(tag: &str, extra: &[&str]) -> Running {
    LoopUnderTest::new(tag).args(extra).spawn()
}

#[test]
fn sigkill_of_plant_or_controller_is_detected_named_and_cleaned() {
    let _machine = sharing_the_machine();
    for role in ["plant", "controller"] {
        let run = long_run(&format!("rel-kill-{role}"), &["--steps", "100000000"]);
        let id = run.id.clone();
        assert!(
            wait_for(Duration::from_secs(20), || rows_started(run.out())),
            "{role}: no rows"
        );
        let pids = role_pids(role, &id);
        assert_eq!(pids.len(), 1, "{role} process");
        let killed = Instant::now();
        kill(pids[0], libc::SIGKILL);
        let out = run.wait();
        let took = killed.elapsed();
        let stderr = out.stderr();
        assert!(!out.success());
        assert!(
            stderr.contains(&format!("the {role} process was killed by signal 9")),
            "{stderr}"
        );
        assert!(
            took < Duration::from_secs(5),
            "{role}: supervisor took {took:?}"
        );
        let s = out.summary();
        assert_eq!(s["complete"], false);
        assert!(s["steps_run"].as_u64().unwrap() > 0);
        assert_eq!(
            s["lost_frames"], 0,
            "rows recorded before the crash are whole"
        );
        assert!(
            loop_leftovers(&id).is_empty(),
            "{role}: left {:?}",
            loop_leftovers(&id)
        );
    }
}

#[test]
fn clean_removes_what_a_crashed_role_left() {
    let _machine = sharing_the_machine();
    let id = loop_id("rel-clean");
    let mut role = std::process::Command::new(exe())
        .args(["controller", "--loop", &id, "--timeout", "30"])
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    assert!(wait_for(Duration::from_secs(20), || {
        !cpsloop_runtime::ipc::cleanup::alive_nodes(&id)
            .unwrap_or_default()
            .is_empty()
    }));
    kill(role.id() as i32, libc::SIGKILL);
    role.wait().unwrap();
    let out = cpsloop(&["clean", "--loop", &id]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success());
    // iceoryx2 may already have cleaned the dead node when another test created a node, so
    // accept both, but nothing may be left afterwards.
    assert!(
        stdout.contains(&format!("cpsloop/{id}/controller"))
            || stdout.contains("nothing to remove"),
        "{stdout}"
    );
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );
}

#[test]
fn attacker_restart_in_realtime_reports_the_outage() {
    let _machine = sharing_the_machine();
    let run = long_run(
        "rel-restart",
        &[
            "--mode",
            "realtime",
            "--restart",
            "attacker",
            "--steps",
            "6000",
        ],
    );
    let id = run.id.clone();
    assert!(wait_for(Duration::from_secs(20), || rows_started(
        run.out()
    ) || !role_pids(
        "attacker", &id
    )
    .is_empty()));
    // Killed 1.5 s into the run (step 1500 of 1 ms), as its attacker counts the steps.
    assert!(
        wait_for(Duration::from_secs(20), || attacker_step(&id) > 1500),
        "the loop did not run"
    );
    for pid in role_pids("attacker", &id) {
        kill(pid, libc::SIGKILL);
    }
    let out = run.wait();
    let stderr = out.stderr();
    assert!(
        out.success(),
        "a restarted attacker lets the run finish: {stderr}"
    );
    let s = out.summary();
    assert_eq!(s["complete"], true);
    let outages = s["outages"].as_array().expect("outages reported");
    assert_eq!(outages.len(), 1, "{outages:?}");
    assert_eq!(outages[0]["role"], "attacker");
    assert!(outages[0]["duration_s"].as_f64().unwrap() > 0.0);
    let outage_steps = outages[0]["steps_without_fresh_data"].as_u64().unwrap();
    assert!(outage_steps > 0);
    // The samples of the outage never reached the controller nor got an answer: they are
    // lost (periods without an answer, so misses too). The new attacker counts sensor/true
    // from its first frame on, so the outage loses none there; a frame it lost later (a
    // loaded machine can starve it until its subscriber's buffer overflows) went unanswered,
    // so it is a miss beside the outage's.
    let lost = &s["lost_by_channel"];
    let misses = s["deadline_misses"].as_u64().unwrap();
    println!("outage of {outage_steps} steps, {misses} misses, lost {lost}");
    let true_lost = lost["sensor/true"].as_u64().unwrap();
    assert!(
        outage_steps + true_lost <= misses,
        "sensor/true: {true_lost} lost, {outage_steps} steps of outage, {misses} misses: {s}"
    );
    for channel in ["sensor/attacked", "actuator"] {
        let n = lost[channel].as_u64().unwrap();
        assert!(n > 0 && n <= misses, "{channel}: {n}, {misses} misses: {s}");
    }
    assert!(
        loop_leftovers(&id).is_empty(),
        "left {:?}",
        loop_leftovers(&id)
    );
}

#[test]
fn restart_is_refused_in_lockstep() {
    let out = cpsloop(&["run", "--restart", "attacker", "--steps", "10"]);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("only in --mode realtime"));
}

const NAN_PROFILE: &str = r#"
name = "nan-burst"
description = "NaN, then an absurd magnitude, on the sensor channel in two windows"
# 0/0 on odd steps only: validation probes every 10 ms (even steps) and cannot see it, so the
# NaN frames reach the controller at run time.
[[component]]
kind = "sensor_bias"
b = ["0/(1 - step + 2*floor(step/2))", "0"]
window = { start = 1.0, end = 1.25 }
[[component]]
kind = "sensor_bias"
b = ["0", "1000000000000"]
window = { start = 2.0, end = 2.1 }
"#;

#[test]
fn bad_frames_are_rejected_and_nothing_non_finite_gets_through() {
    let _machine = sharing_the_machine();
    let pdir = tempfile::tempdir().unwrap();
    let profile = pdir.path().join("nan.toml");
    std::fs::write(&profile, NAN_PROFILE).unwrap();
    let profile = profile.to_str().unwrap();
    let run = tempfile::tempdir().unwrap();
    let sim = tempfile::tempdir().unwrap();
    let id = loop_id("rel-nan");
    let out = cpsloop(&[
        "run",
        "--loop",
        &id,
        "--steps",
        "4000",
        "--attack",
        profile,
        "--out",
        run.path().to_str().unwrap(),
    ]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let out = cpsloop(&[
        "sim",
        "--steps",
        "4000",
        "--attack",
        profile,
        "--out",
        sim.path().to_str().unwrap(),
    ]);
    assert!(out.status.success());
    for dir in [run.path(), sim.path()] {
        let s = summary(dir);
        assert_eq!(
            s["rejected_frames"],
            125 + 100,
            "every bad frame rejected (odd steps of 1..1.25 s, all of 2..2.1 s), no more"
        );
        assert_eq!(s["diverged"], false);
        assert_eq!(s["complete"], true);
        let csv = String::from_utf8(read(&dir.join("trajectory.csv"))).unwrap();
        let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
        for line in csv.lines().skip(1) {
            for (name, value) in header.iter().zip(line.split(',')) {
                let v: f64 = value.parse().unwrap();
                if name.starts_with("xa") {
                    continue; // what the attacker sent, recorded as it was
                }
                assert!(
                    v.is_finite(),
                    "{name} = {value} in a row: non-finite value got through"
                );
            }
        }
    }
    assert_eq!(
        read(&run.path().join("trajectory.csv")),
        read(&sim.path().join("trajectory.csv"))
    );
}

#[test]
fn divergence_stops_cleanly_with_step_and_time() {
    let _machine = sharing_the_machine();
    let scen = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/order3.toml");
    let scen = scen.to_str().unwrap();
    let run = tempfile::tempdir().unwrap();
    let sim = tempfile::tempdir().unwrap();
    let id = loop_id("rel-diverge");
    // A baseline with far too little gain: it diverges at t ≈ 15 s.
    let common = [
        "--scenario",
        scen,
        "--controller",
        "baseline",
        "--set",
        "controller.params.baseline.c=[0.05,0.05,0.05]",
        "--steps",
        "20000",
    ];
    let mut a = vec!["run", "--loop", &id, "--out", run.path().to_str().unwrap()];
    a.extend_from_slice(&common);
    let out = cpsloop(&a);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let mut b = vec!["sim", "--out", sim.path().to_str().unwrap()];
    b.extend_from_slice(&common);
    assert!(cpsloop(&b).status.success());
    let (rs, ss) = (summary(run.path()), summary(sim.path()));
    assert_eq!(rs["diverged"], true);
    assert_eq!(rs["diverged_step"], ss["diverged_step"]);
    assert_eq!(rs["diverged_t"], ss["diverged_t"]);
    assert!(rs["steps_run"].as_u64().unwrap() < 20000);
    let csv = String::from_utf8(read(&run.path().join("trajectory.csv"))).unwrap();
    assert!(
        !csv.contains("inf") && !csv.contains("NaN"),
        "no inf/NaN rows"
    );
    assert_eq!(
        csv.lines().count() as u64 - 1,
        rs["steps_run"].as_u64().unwrap()
    );
    assert!(loop_leftovers(&id).is_empty());
}

#[test]
fn a_role_of_another_loop_cannot_join_by_accident() {
    let _machine = sharing_the_machine();
    let run = long_run("rel-iso-a", &["--steps", "100000000"]);
    let id = run.id.clone();
    assert!(wait_for(Duration::from_secs(20), || rows_started(
        run.out()
    )));
    let other = loop_id("rel-iso-b");
    let out = cpsloop(&["controller", "--loop", &other, "--timeout", "1"]);
    assert!(!out.status.success());
    assert!(
        String::from_utf8_lossy(&out.stderr).contains("did not connect"),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(!role_pids("plant", &id).is_empty(), "loop A unaffected");
    kill(run.pid(), libc::SIGINT);
    let out = run.wait();
    assert!(!out.success());
    assert_eq!(out.summary()["lost_frames"], 0);
    assert!(loop_leftovers(&id).is_empty());
    assert!(loop_leftovers(&other).is_empty());
}

#[test]
fn one_launcher_per_loop_id() {
    let _machine = sharing_the_machine();
    let id = loop_id("rel-twice");
    let steps = "3000";
    let (a, b) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let run = |dir: &tempfile::TempDir| {
        spawn(&[
            "run",
            "--loop",
            &id,
            "--steps",
            steps,
            "--out",
            dir.path().to_str().unwrap(),
        ])
    };
    let (first, second) = (run(&a), run(&b));
    let outs = [
        (a.path(), first.wait_with_output().unwrap()),
        (b.path(), second.wait_with_output().unwrap()),
    ];
    let ran: Vec<_> = outs.iter().filter(|(_, o)| o.status.success()).collect();
    let refused: Vec<_> = outs.iter().filter(|(_, o)| !o.status.success()).collect();
    assert_eq!(ran.len(), 1, "exactly one launcher runs");
    assert_eq!(refused.len(), 1, "the other is refused");
    let stderr = String::from_utf8_lossy(&refused[0].1.stderr);
    assert!(
        stderr.contains(&format!(
            "loop id `{id}` is in use by another launcher (pid "
        )),
        "{stderr}"
    );
    assert!(
        !refused[0].0.join("summary.json").exists(),
        "the refused one wrote nothing"
    );
    let s = summary(ran[0].0);
    assert_eq!(s["complete"], true);
    let rows = String::from_utf8(read(&ran[0].0.join("trajectory.csv")))
        .unwrap()
        .lines()
        .count()
        - 1;
    assert_eq!(rows.to_string(), steps, "rows == steps");
    assert!(loop_leftovers(&id).is_empty());
    assert!(!std::path::Path::new(&format!("/tmp/iceoryx2/cpsloop-{id}.lock")).exists());
}

/// f_{1,1} is finite on the probe box [−2, 2]² that validation checks, not beyond |x1| = 3,
/// which the state passes at step 62.
const NON_FINITE_PLANT: &str = r#"
steps = 3000
[plant]
x0 = [2.9, 1.0]
[plant.model]
kind = "expr"
modes = [["sqrt(9 - x1*x1)", "x2"], ["sqrt(9 - x1*x1)", "x2"]]
"#;

#[test]
fn a_non_finite_plant_fails_the_run_and_is_not_a_divergence() {
    let _machine = sharing_the_machine();
    let sdir = tempfile::tempdir().unwrap();
    let scen = sdir.path().join("nonfinite.toml");
    std::fs::write(&scen, NON_FINITE_PLANT).unwrap();
    let scen = scen.to_str().unwrap();
    let (run, sim) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let id = loop_id("rel-nonfinite");
    let runs = [
        (
            run.path(),
            cpsloop(&[
                "run",
                "--loop",
                &id,
                "--scenario",
                scen,
                "--out",
                run.path().to_str().unwrap(),
            ]),
        ),
        (
            sim.path(),
            cpsloop(&[
                "sim",
                "--scenario",
                scen,
                "--out",
                sim.path().to_str().unwrap(),
            ]),
        ),
    ];
    for (dir, out) in runs {
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{stderr}");
        let s = summary(dir);
        assert_eq!(s["complete"], false);
        assert_eq!(s["diverged"], false, "a model error is not a divergence");
        let failure = s["failure"].as_str().unwrap_or_default();
        assert!(
            failure.contains("step 62: plant f_{1,1} is not finite at t = 0.0625, x = (3.0"),
            "{failure}"
        );
        assert!(stderr.contains("plant f_{1,1} is not finite"), "{stderr}");
    }
    assert!(loop_leftovers(&id).is_empty());
}

const HUGE_COMMAND_PROFILE: &str = r#"
name = "huge-u"
description = "a finite but absurd actuator injection (1e300) in one window of 100 steps"
[[component]]
kind = "actuator_inject"
rho = "1e300"
window = { start = 1.0, end = 1.1 }
"#;

#[test]
fn commands_beyond_input_bound_are_rejected_by_the_plant() {
    let _machine = sharing_the_machine();
    let pdir = tempfile::tempdir().unwrap();
    let profile = pdir.path().join("huge.toml");
    std::fs::write(&profile, HUGE_COMMAND_PROFILE).unwrap();
    let profile = profile.to_str().unwrap();
    let (run, sim) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    let id = loop_id("rel-huge");
    let common = ["--steps", "3000", "--attack", profile];
    let mut a = vec!["run", "--loop", &id, "--out", run.path().to_str().unwrap()];
    a.extend_from_slice(&common);
    let mut b = vec!["sim", "--out", sim.path().to_str().unwrap()];
    b.extend_from_slice(&common);
    for args in [a, b] {
        let out = cpsloop(&args);
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
    }
    for dir in [run.path(), sim.path()] {
        let s = summary(dir);
        assert_eq!(s["rejected_frames"], 100, "every absurd command rejected");
        assert_eq!(s["diverged"], false);
        assert_eq!(s["complete"], true);
    }
    assert_eq!(
        read(&run.path().join("trajectory.csv")),
        read(&sim.path().join("trajectory.csv"))
    );
    assert!(loop_leftovers(&id).is_empty());
}

/// The controller on its own, fed by a stand-in attacker: a stop frame before the last step
/// that is neither a divergence nor a plant failure, with no termination of the controller's
/// own, is refused (non-zero exit, named); a sequence number that cannot be followed stops it
/// cleanly instead of wrapping.
#[test]
fn a_forged_stop_or_an_exhausted_sequence_ends_the_controller_with_an_error() {
    let _machine = sharing_the_machine();
    use cpsloop_common::frames::{CommandFrame, SensorFrame, FLAG_STOP};
    use cpsloop_common::naming::Channel;
    use cpsloop_runtime::ipc::{create_node, Rx, Tx};
    let forged = SensorFrame {
        seq: 0,
        step: 5,
        n: 2,
        flags: FLAG_STOP,
        ..Default::default()
    };
    let last = SensorFrame {
        seq: u64::MAX,
        n: 2,
        ..Default::default()
    };
    for (tag, mode, frame, expect) in [
        (
            "rel-forged-stop",
            "lockstep",
            forged,
            "refusing a stop that is not its launcher's",
        ),
        (
            "rel-seq-max",
            "realtime",
            last,
            "no frame can follow it; stopping",
        ),
    ] {
        let id = loop_id(tag);
        // The test is the controller's attacker, with a run token as a launcher would give.
        let token = cpsloop_runtime::ipc::token::RunToken::generate().unwrap();
        let node = create_node(&id, "attacker", Some(&token)).unwrap();
        let tx = Tx::<SensorFrame>::new(&node, &id, Channel::SensorAttacked, false).unwrap();
        let rx = Rx::<CommandFrame>::new(&node, &id, Channel::Command, false).unwrap();
        let child = std::process::Command::new(exe())
            .args([
                "controller",
                "--loop",
                &id,
                "--mode",
                mode,
                "--timeout",
                "5",
            ])
            .env(cpsloop_runtime::ipc::token::RUN_TOKEN_ENV, token.as_str())
            .env_remove("RUST_LOG") // a verbose log would fill the unread pipe
            .stdout(std::process::Stdio::piped())
            .stderr(std::process::Stdio::piped())
            .spawn()
            .unwrap();
        assert!(
            wait_for(Duration::from_secs(10), || tx.subscribers() >= 1
                && rx.publishers() == 1),
            "{tag}: the controller did not connect"
        );
        tx.update_connections().unwrap();
        rx.update_connections().unwrap();
        // Connected; the controller's roll call and its entry into the step loop follow, and
        // nothing outside the controller shows when they are done: a fixed head start.
        std::thread::sleep(Duration::from_millis(100));
        tx.send(frame).unwrap();
        let t0 = Instant::now();
        let out = child.wait_with_output().unwrap();
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{tag}: {stderr}");
        assert!(stderr.contains(expect), "{tag}: {stderr}");
        assert!(
            t0.elapsed() < Duration::from_secs(3),
            "{tag}: {:?}",
            t0.elapsed()
        );
        drop((tx, rx, node));
        assert!(
            loop_leftovers(&id).is_empty(),
            "{tag}: {:?}",
            loop_leftovers(&id)
        );
    }
}
