//! Recorders beside a loop that must never hold it up: a stopped `cpsloop record --loop`
//! does not stall a lockstep `run` (whose telemetry waits for the launcher only), and a role
//! started with `--record FILE.mcap` records its own loop from step 0 (README.md, "Recording
//! a running loop").

use std::time::Duration;

use crate::support::*;
use cpsloop_record::Recording;

/// The number after `label` in `text` ("missed 12 steps" → 12 for "missed ").
fn number_after(text: &str, label: &str) -> u64 {
    let at = text
        .find(label)
        .unwrap_or_else(|| panic!("no {label:?} in {text}"));
    text[at + label.len()..]
        .chars()
        .take_while(char::is_ascii_digit)
        .collect::<String>()
        .parse()
        .unwrap_or_else(|_| panic!("no number after {label:?} in {text}"))
}

#[test]
fn a_stopped_recorder_does_not_stall_a_lockstep_run_and_counts_what_it_missed() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-stop");
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("stopped.mcap");
    let steps = "400000";
    let recorder = spawn(&[
        "record",
        "--loop",
        &id,
        "--out",
        mcap.to_str().unwrap(),
        "--steps",
        steps,
    ]);
    let run = spawn(&[
        "run",
        "--loop",
        &id,
        "--steps",
        steps,
        "--timeout",
        "3",
        "--out",
        dir.path().join("run").to_str().unwrap(),
    ]);
    let recorder_node = format!("cpsloop/{id}/recorder@");
    assert!(
        wait_for(Duration::from_secs(20), || {
            cpsloop_runtime::ipc::cleanup::alive_nodes(&id)
                .is_ok_and(|n| n.iter().any(|n| n.starts_with(&recorder_node)))
        }),
        "the recorder attached"
    );
    // Its subscribers follow its node within milliseconds: on every telemetry service.
    assert!(
        wait_for(Duration::from_secs(20), || recorder_attached(&id)),
        "the recorder subscribed"
    );
    kill(recorder.id() as i32, libc::SIGSTOP);
    // Lockstep telemetry waits for the launcher; the stopped recorder's full queue is dropped to.
    let run = run.wait_with_output().unwrap();
    kill(recorder.id() as i32, libc::SIGCONT);
    ok(&run);
    let s = summary(&dir.path().join("run"));
    assert_eq!(s["complete"], true, "{s}");
    assert_eq!(s["missing_steps"], 0, "{s}");
    let out = ok(&recorder.wait_with_output().unwrap());
    let recorded = number_after(&out, "recorded ");
    let missed = number_after(&out, "missed ");
    assert!(missed > 0, "{out}");
    assert_eq!(recorded + missed, 400000, "{out}");
    let rec = Recording::read(&mcap, false).expect("the recording reads");
    assert_eq!(rec.rows().unwrap().len() as u64, recorded);
}

#[test]
fn a_role_started_with_record_writes_a_readable_recording_of_its_loop() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-role");
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("controller.mcap");
    let by_hand = |role: &str, extra: &[&str]| {
        let mut args = vec![role, "--loop", &id, "--steps", "2000", "--timeout", "20"];
        args.extend_from_slice(extra);
        spawn(&args)
    };
    let controller = by_hand("controller", &["--record", mcap.to_str().unwrap()]);
    let attacker = by_hand("attacker", &[]);
    let plant = by_hand("plant", &[]);
    ok(&plant.wait_with_output().unwrap());
    ok(&attacker.wait_with_output().unwrap());
    let out = ok(&controller.wait_with_output().unwrap());
    assert!(
        out.contains("controller: recorded 2000 steps") && out.contains("missed 0 steps"),
        "{out}"
    );
    let rec = Recording::read(&mcap, false).expect("the recording reads");
    assert_eq!(rec.rows().unwrap().len(), 2000);
    assert_eq!(rec.run.get("command").map(String::as_str), Some("record"));
    let o = cpsloop(&["replay", mcap.to_str().unwrap(), "--role", "controller"]);
    assert!(ok(&o).contains("identical over 2000 steps"));
}
