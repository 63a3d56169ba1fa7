//! Profiles travel with the loop as text: a recorder attached to a loop (`record --loop`)
//! writes the profile the loop's roles loaded, whatever its working folder holds, and a replay
//! of the recording reads nothing but the recording. Over a loop started by hand with a
//! profile given by a relative path, and over a launcher's loop, joined from step 0 and late.

use std::path::Path;
use std::process::Child;
use std::time::Duration;

use crate::support::*;
use cpsloop_record::Recording;

/// The roles' profile: a sensor bias only this file has.
const PROFILE: &str = "name = \"bias-only-here\"\n\
    [[component]]\nkind = \"sensor_bias\"\nb = [\"0.0123\", \"0.0\"]\n";
/// A profile swapped in while the loop runs.
const SWAPPED: &str = "name = \"swapped-in\"\n\
    [[component]]\nkind = \"sensor_bias\"\nb = [\"0.0456\", \"0.0\"]\n";
/// A profile of the same file name, and an `attack.toml`, in the recorder's folder.
const DECOY: &str = "name = \"decoy\"\n\
    [[component]]\nkind = \"sensor_bias\"\nb = [\"0.5\", \"0.5\"]\n";

/// Two folders: the roles' (with `my.toml`) and the recorder's (with decoys of that name and
/// of `attack.toml`).
fn folders() -> (tempfile::TempDir, tempfile::TempDir) {
    let (roles, recorder) = (tempfile::tempdir().unwrap(), tempfile::tempdir().unwrap());
    std::fs::write(roles.path().join("my.toml"), PROFILE).unwrap();
    std::fs::write(recorder.path().join("my.toml"), DECOY).unwrap();
    std::fs::write(recorder.path().join("attack.toml"), DECOY).unwrap();
    (roles, recorder)
}

/// `record --loop id` from folder `cwd`, waiting for the loop (its log read as it comes).
fn recorder_in(cwd: &Path, id: &str) -> (Child, StderrLog) {
    let mut rec = spawn_in(
        Some(cwd),
        &["record", "--loop", id, "--out", "rec.mcap"],
        &[("RUST_LOG", "warn,cpsloop_record=info")],
    );
    let log = StderrLog::of(&mut rec);
    (rec, log)
}

/// What the recording in `cwd` says its profile is, checked against the roles' file: the
/// recorded scenario files, the launch profile's message, and a replay of the attacker run
/// from the recorder's folder (whose decoys a path resolved there would pick).
fn assert_recorded_profile(cwd: &Path, steps: &str) {
    let mcap = cwd.join("rec.mcap");
    let rec = Recording::read(&mcap, false).expect("the recording reads");
    let attack = rec.scenario.get("attack.toml").expect("the profile's text");
    assert!(attack.contains("bias-only-here"), "{attack}");
    assert!(attack.contains("0.0123"), "{attack}");
    let launch = rec.profiles.first().expect("the launch profile");
    assert_eq!(launch.name, "bias-only-here");
    assert!(
        launch.text.as_deref().is_some_and(|t| t.contains("0.0123")),
        "{launch:?}"
    );
    let summary: serde_json::Value =
        serde_json::from_str(rec.summary.as_deref().expect("a summary")).unwrap();
    assert_eq!(summary["attack"], "bias-only-here", "{summary}");
    let replay = std::process::Command::new(exe())
        .current_dir(cwd)
        .args(["replay", "rec.mcap", "--role", "attacker"])
        .output()
        .unwrap();
    let out = ok(&replay);
    assert!(
        out.contains(&format!("identical over {steps} steps")),
        "{out}"
    );
}

#[test]
fn a_relative_profile_of_roles_started_by_hand_is_recorded_as_its_text() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-rel");
    let (roles_dir, rec_dir) = folders();
    let (recorder, log) = recorder_in(rec_dir.path(), &id);
    assert!(
        log.wait_for_line(Duration::from_secs(20), "waiting for the loop's processes"),
        "{}",
        log.text()
    );
    let steps = "2000";
    let roles: Vec<Child> = ["controller", "attacker", "plant"]
        .iter()
        .map(|r| {
            let args = [r, "--loop", &id, "--steps", steps, "--attack", "my.toml"];
            spawn_in(Some(roles_dir.path()), &args, &[])
        })
        .collect();
    for r in roles {
        ok(&r.wait_with_output().unwrap());
    }
    let mut out = recorder.wait_with_output().unwrap();
    out.stderr = log.finish().into_bytes();
    let text = ok(&out);
    assert!(text.contains("recorded 2000 steps"), "{text}");
    assert_recorded_profile(rec_dir.path(), steps);
}

/// `run --loop id` with the roles' profile, from the roles' folder.
fn launcher(roles_dir: &Path, id: &str, steps: &str) -> Child {
    let out = roles_dir.join("run");
    spawn_in(
        Some(roles_dir),
        &[
            "run",
            "--loop",
            id,
            "--steps",
            steps,
            "--attack",
            "my.toml",
            "--out",
            out.to_str().unwrap(),
        ],
        &[],
    )
}

#[test]
fn a_recorder_of_a_launchers_loop_records_its_profile_from_the_start() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-launch");
    let (roles_dir, rec_dir) = folders();
    let (recorder, log) = recorder_in(rec_dir.path(), &id);
    assert!(
        log.wait_for_line(Duration::from_secs(20), "waiting for the loop's processes"),
        "{}",
        log.text()
    );
    let steps = "3000";
    ok(&launcher(roles_dir.path(), &id, steps)
        .wait_with_output()
        .unwrap());
    let mut out = recorder.wait_with_output().unwrap();
    let stderr = log.finish();
    out.stderr = stderr.clone().into_bytes();
    ok(&out);
    assert!(
        stderr.contains("recording the scenario the plant published"),
        "{stderr}"
    );
    assert_recorded_profile(rec_dir.path(), steps);
}

#[test]
fn a_late_recorder_of_a_launchers_loop_records_its_profile() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-launch-late");
    let (roles_dir, rec_dir) = folders();
    let run = launcher(roles_dir.path(), &id, "60000");
    // The recorder joins a running loop: the plant offers its scenario to late comers.
    assert!(
        wait_for(Duration::from_secs(30), || attacker_step(&id) > 2_000),
        "the loop did not step"
    );
    let (recorder, log) = recorder_in(rec_dir.path(), &id);
    assert!(
        wait_for(Duration::from_secs(20), || recorder_attached(&id)),
        "the recorder did not attach"
    );
    // A swap while it records, given from a third folder: its text reaches the recording.
    let swap_dir = tempfile::tempdir().unwrap();
    std::fs::write(swap_dir.path().join("swap.toml"), SWAPPED).unwrap();
    let set = std::process::Command::new(exe())
        .current_dir(swap_dir.path())
        .args(["attack", "set", "swap.toml", "--loop", &id])
        .output()
        .unwrap();
    ok(&set);
    ok(&run.wait_with_output().unwrap());
    let mut out = recorder.wait_with_output().unwrap();
    let stderr = log.finish();
    out.stderr = stderr.clone().into_bytes();
    ok(&out);
    assert!(
        stderr.contains("recording the scenario the plant published"),
        "{stderr}"
    );
    let rec = Recording::read(&rec_dir.path().join("rec.mcap"), false).unwrap();
    let attack = rec.scenario.get("attack.toml").expect("the profile's text");
    assert!(attack.contains("0.0123"), "{attack}");
    let summary: serde_json::Value =
        serde_json::from_str(rec.summary.as_deref().expect("a summary")).unwrap();
    assert_eq!(summary["attack"], "bias-only-here", "{summary}");
    let swapped = rec
        .profiles
        .iter()
        .find(|p| p.name == "swapped-in")
        .unwrap_or_else(|| panic!("no swapped-in profile in {:?}", rec.profiles));
    assert!(
        swapped
            .text
            .as_deref()
            .is_some_and(|t| t.contains("0.0456")),
        "{swapped:?}"
    );
}
