//! The examples in `examples/`: their bodies called as library code, and the example binaries
//! that `cargo test` builds, run as a user would run them.

#[path = "../../examples/custom_attack.rs"]
mod custom_attack;
#[path = "../../examples/embed_sim.rs"]
mod embed_sim;

use std::path::PathBuf;
use std::process::Command;

use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::sim::{run_sim, SimControl};
use cpsloop_runtime::traj_opts::TrajectoryOpts;

/// An example binary next to the test binary: target/<profile>/examples/NAME.
fn example_binary(name: &str) -> PathBuf {
    let test_exe = std::env::current_exe().expect("the test binary's path");
    let profile_dir = test_exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps");
    profile_dir.join("examples").join(name)
}

fn run_example(name: &str, args: &[&str]) -> String {
    let bin = example_binary(name);
    let out = Command::new(&bin)
        .args(args)
        .output()
        .unwrap_or_else(|e| panic!("running {}: {e}", bin.display()));
    let stdout = String::from_utf8_lossy(&out.stdout).into_owned();
    assert!(
        out.status.success(),
        "{name}: {}\n{stdout}\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    stdout
}

#[test]
fn embed_sim_reproduces_the_command_lines_sim() {
    let dir = tempfile::tempdir().unwrap();
    let summary = embed_sim::embed_sim(&dir.path().join("embedded")).unwrap();
    let reference = run_sim(
        &ScenarioOpts::default().load().unwrap(),
        &dir.path().join("reference"),
        &TrajectoryOpts::default(),
        &SimControl::none(),
    )
    .unwrap();
    let sha = summary.trajectory_sha256.clone().unwrap_or_default();
    assert_eq!(sha.len(), 64);
    assert_eq!(summary.trajectory_sha256, reference.trajectory_sha256);
    assert!(summary.complete && !summary.metrics.diverged);

    let out_dir = dir.path().join("binary");
    let stdout = run_example("embed_sim", &[out_dir.to_str().unwrap()]);
    assert!(
        stdout.contains(&format!("trajectory_sha256 = {}", sha)),
        "{stdout}"
    );
    assert!(out_dir.join("summary.json").is_file());
    assert!(out_dir.join("trajectory.csv").is_file());
}

#[test]
fn a_custom_component_acts_in_the_loop() {
    let clean = custom_attack::custom_attack(None).unwrap();
    assert_eq!(clean.max_sensor_error, 0.0);
    let drift = custom_attack::Drift {
        start: 10.0,
        rate: 0.02,
        gain: 0.9,
    };
    let attacked = custom_attack::custom_attack(Some(drift)).unwrap();
    // x̌1 − x1 = 0.02 (t − 10) at the last step (t = 39.999 s).
    let expected = 0.02 * (attacked.last_t - 10.0);
    assert!(
        (attacked.last_sensor_error - expected).abs() < 1e-9,
        "{attacked:?}"
    );
    assert!(attacked.max_sensor_error > 0.5, "{attacked:?}");
    assert_ne!(attacked.transmissions, clean.transmissions);

    let stdout = run_example("custom_attack", &[]);
    assert!(stdout.contains("no attack:"), "{stdout}");
    assert!(stdout.contains("custom drift:"), "{stdout}");
}
