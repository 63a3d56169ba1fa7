use clap::Parser;

use cpsloop_runtime::launcher::RunArgs;
use cpsloop_runtime::proc::RoleArgs;
use cpsloop_runtime::RoleName;

use super::*;

#[derive(Parser)]
struct Run {
    #[command(flatten)]
    run: RunCli,
}

#[test]
fn run_without_options_is_the_library_default() {
    let parsed: RunArgs = Run::parse_from(["run"]).run.into();
    let default = RunArgs::default();
    assert_eq!(format!("{parsed:?}"), format!("{default:?}"));
}

#[test]
fn options_reach_the_library_types() {
    let parsed: RunArgs = Run::parse_from([
        "run",
        "--mode",
        "realtime",
        "--wait",
        "spin",
        "--controller",
        "resilient",
        "--etm",
        "time-regime",
        "--set",
        "plant.x0=[1,-1]",
    ])
    .run
    .into();
    assert_eq!(parsed.mode, Mode::Realtime);
    assert_eq!(parsed.wait, Some(WaitStrategy::Spin));
    assert_eq!(parsed.scenario.controller, Some(ControllerKind::Paper));
    assert_eq!(parsed.scenario.etm, Some(EtmKind::TimeRegime));
    assert_eq!(parsed.scenario.set.len(), 1);
}

#[test]
fn netns_placements_reach_the_library_and_bad_ones_are_refused() {
    let run: RunArgs = Run::parse_from(["run", "--netns", "controller=edge"])
        .run
        .into();
    assert_eq!(run.netns, [(RoleName::Controller, "edge".to_string())]);
    for (bad, says) in [
        (
            "launcher=edge",
            "ROLE is one of plant, attacker, controller",
        ),
        ("controller=a/b", "NAME is 1 to 255 letters"),
        ("controller", "ROLE=NAME"),
    ] {
        let text = Run::try_parse_from(["run", "--netns", bad])
            .err()
            .expect("refused")
            .to_string();
        assert!(text.contains(&format!("--netns {bad:?}")), "{text}");
        assert!(text.contains(says), "{text}");
    }
}

#[derive(Parser)]
struct Role {
    #[command(flatten)]
    role: RoleCli,
}

#[test]
fn telemetry_batch_and_recorder_nice_reach_the_library_types() {
    let run: RunArgs = Run::parse_from(["run", "--telemetry-batch", "4", "--recorder-nice", "0"])
        .run
        .into();
    assert_eq!(run.telemetry_batch, Some(4));
    assert_eq!(run.recorder_nice, 0);
    let role: RoleArgs = Role::parse_from(["plant", "--loop", "x", "--telemetry-batch", "1"])
        .role
        .into();
    assert_eq!(role.telemetry_batch(0.001), 1);
}

#[test]
fn out_of_range_batches_and_nice_values_are_refused() {
    for bad in ["0", "17", "x"] {
        let e = Run::try_parse_from(["run", "--telemetry-batch", bad])
            .err()
            .expect("refused");
        let text = e.to_string();
        assert!(text.contains("--telemetry-batch"), "{text}");
        assert!(text.contains("from 1 to 16"), "{text}");
    }
    assert!(Run::try_parse_from(["run", "--recorder-nice", "20"]).is_err());
    assert!(Run::try_parse_from(["run", "--recorder-nice", "-1"]).is_err());
}

#[test]
fn a_role_without_options_is_the_library_default() {
    let parsed: RoleArgs = Role::parse_from(["plant", "--loop", "x"]).role.into();
    let default = RoleArgs::new("x");
    assert_eq!(format!("{parsed:?}"), format!("{default:?}"));
}

#[test]
fn a_link_fault_key_given_twice_and_a_timeout_not_finite_are_refused() {
    let refused = |args: &[&str]| match Run::try_parse_from(args) {
        Ok(_) => panic!("{args:?} accepted"),
        Err(e) => e.to_string(),
    };
    let e = refused(&["run", "--link-fault", "command:loss=0.1,loss=0.2"]);
    assert!(e.contains("loss given twice"), "{e}");
    assert!(Run::try_parse_from(["run", "--link-fault", "command:loss=0.1,delay=1ms"]).is_ok());
    for t in ["nan", "inf", "0"] {
        let e = refused(&["run", "--timeout", t]);
        assert!(e.contains("finite positive number of seconds"), "{t}: {e}");
    }
}
