//! `replay FILE.mcap` without `--role` republishes a recording on a loop's telemetry services;
//! `cpsloop record --loop ID` records it again, frame for frame (README.md, "Recording a
//! running loop").

use crate::support::*;
use cpsloop_record::Recording;

#[test]
fn a_republished_recording_is_recorded_again_frame_for_frame() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-replay");
    let dir = tempfile::tempdir().unwrap();
    let orig = dir.path().join("orig.mcap");
    let again = dir.path().join("again.mcap");
    ok(&cpsloop(&[
        "sim",
        "--steps",
        "3000",
        "--out",
        dir.path().join("sim").to_str().unwrap(),
        "--record",
        orig.to_str().unwrap(),
    ]));
    // The recorder waits for the loop's first process: here the replay.
    let recorder = spawn(&["record", "--loop", &id, "--out", again.to_str().unwrap()]);
    let replay = ok(&cpsloop(&[
        "replay",
        orig.to_str().unwrap(),
        "--loop",
        &id,
        "--speed",
        "0",
    ]));
    assert!(replay.contains("replayed 3000 steps"), "{replay}");
    let out = ok(&recorder.wait_with_output().unwrap());
    assert!(
        out.contains("recorded 3000 steps") && out.contains("missed 0 steps"),
        "{out}"
    );
    let (a, b) = (
        Recording::read(&orig, false).unwrap(),
        Recording::read(&again, false).unwrap(),
    );
    assert_eq!(a.rows().unwrap(), b.rows().unwrap());
    assert_eq!(a.sensor_true, b.sensor_true);
    assert_eq!(a.sensor_attacked, b.sensor_attacked);
    assert_eq!(a.command, b.command);
    assert_eq!(a.actuator, b.actuator);
    // Step frames in order; the plant's final frame (its counters) once, wherever the
    // writer put it among the last steps.
    assert_eq!(
        a.plant_steps().collect::<Vec<_>>(),
        b.plant_steps().collect::<Vec<_>>()
    );
    let last = |r: &Recording| {
        r.plant
            .iter()
            .filter(|p| p.flags & 1 != 0)
            .cloned()
            .collect::<Vec<_>>()
    };
    assert_eq!(last(&a), last(&b));
    assert_eq!(last(&a).len(), 1);
    assert_eq!(a.attacker, b.attacker);
    assert_eq!(a.controller, b.controller);
    assert_eq!(a.latency, b.latency);
    // The scenario came with the replay (the plant's configuration), not the recorder's options.
    assert_eq!(b.run.get("steps").map(String::as_str), Some("3000"));
}
