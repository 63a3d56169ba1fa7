//! The crashes found, each a test: `report` and `replay --role` on a crafted recording (every
//! CRC valid) end with one line naming the file, the field, its value and what is allowed.

use super::parts;
use crate::support::cpsloop;
use crate::support::mcap_edit::Parts;
use cpsloop_record::topics;

/// Writes `p` to FILE, runs `report FILE --no-baseline` and `replay FILE --role controller`,
/// and returns their error lines; both must fail without a panic, with one error line that
/// names the file and holds every one of `want`.
fn refused(p: &Parts, name: &str, want: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join(name);
    std::fs::write(&file, p.write()).unwrap();
    let f = file.to_str().unwrap();
    for args in [
        vec!["report", f, "--no-baseline"],
        vec!["replay", f, "--role", "controller"],
    ] {
        let o = cpsloop(&args);
        let err = String::from_utf8_lossy(&o.stderr);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(!o.status.success(), "{args:?} accepted it: {out}{err}");
        assert_eq!(o.status.code(), Some(1), "{args:?}: {err}");
        assert!(!out.contains("identical"), "{args:?}: {out}");
        let lines: Vec<&str> = err.lines().filter(|l| !l.trim().is_empty()).collect();
        assert_eq!(lines.len(), 1, "{args:?}: one error line: {err}");
        assert!(lines[0].contains(name), "{args:?}: names the file: {err}");
        for w in want {
            assert!(lines[0].contains(w), "{args:?}: `{w}` in {err}");
        }
    }
}

fn with_run(key: &str, value: &str) -> Parts {
    let mut p = parts().0.clone();
    p.meta(topics::META_RUN).insert(key.into(), value.into());
    p
}

#[test]
fn order_0_in_the_metadata_is_refused_not_a_capacity_overflow() {
    let want = [
        "`n` of the cpsloop.run metadata is 0",
        "an integer in 1..=8",
    ];
    refused(&with_run("n", "0"), "n0.mcap", &want);
}

#[test]
fn order_9_in_the_metadata_is_refused_not_an_index_out_of_bounds() {
    let want = ["`n` of the cpsloop.run metadata is 9", "1..=8"];
    refused(&with_run("n", "9"), "n9.mcap", &want);
}

#[test]
fn a_huge_order_in_the_metadata_is_refused_not_a_terabyte_allocation() {
    for n in ["1000", "4294967295", "18446744073709551616"] {
        let want = [format!("`n` of the cpsloop.run metadata is {n}")];
        let want: Vec<&str> = want.iter().map(String::as_str).collect();
        refused(&with_run("n", n), "huge-n.mcap", &want);
    }
}

/// `replay --role` said "identical over 60 steps" of a file whose metadata names another
/// order than its messages carry.
#[test]
fn an_order_the_messages_do_not_carry_is_refused_by_replay() {
    let want = ["`n` of message 0 on /telemetry/plant is 2", "n = 3"];
    refused(&with_run("n", "3"), "n3.mcap", &want);
    let mut p = parts().0.clone();
    for m in p.on(topics::SENSOR_ATTACKED).take(1) {
        m.json["x"] = serde_json::json!([0.5, 0.5, 0.5]);
    }
    refused(
        &p,
        "x3.mcap",
        &["`x` of message 0 on /sensor/attacked is 3 values"],
    );
}

#[test]
fn absurd_step_counts_are_refused() {
    for steps in ["0", "100000001", "18446744073709551615", "1e20"] {
        let want = [format!("`steps` of the cpsloop.run metadata is {steps}")];
        let want: Vec<&str> = want.iter().map(String::as_str).collect();
        refused(&with_run("steps", steps), "steps.mcap", &want);
    }
    // Fewer stated steps than recorded.
    refused(
        &with_run("steps", "10"),
        "few.mcap",
        &[
            "`step` of message 10 on /telemetry/plant is 10",
            "below `steps` = 10",
        ],
    );
}

#[test]
fn non_finite_and_absurd_sample_periods_and_times_are_refused() {
    for dt in ["NaN", "inf", "1e308", "0", "-0.001"] {
        let want = [format!("`dt` of the cpsloop.run metadata is {dt}")];
        let want: Vec<&str> = want.iter().map(String::as_str).collect();
        refused(&with_run("dt", dt), "dt.mcap", &want);
    }
    for t in [
        serde_json::json!("NaN"),
        serde_json::json!("inf"),
        serde_json::json!(1e308),
    ] {
        let mut p = parts().0.clone();
        for m in p.on(topics::TELEMETRY_PLANT).skip(5).take(1) {
            m.json["t"] = t.clone();
        }
        refused(
            &p,
            "t.mcap",
            &[
                "`t` of message 5 on /telemetry/plant is",
                "a finite time in [0, steps · dt",
            ],
        );
    }
}

#[test]
fn a_missing_or_duplicated_channel_is_refused() {
    let mut p = parts().0.clone();
    p.drop_topic(topics::LATENCY);
    refused(
        &p,
        "no-latency.mcap",
        &[
            "the number of messages on /latency is 0",
            "one per recorded step (60",
        ],
    );
    let mut p = parts().0.clone();
    p.double_topic(topics::TELEMETRY_CONTROLLER);
    refused(
        &p,
        "twice.mcap",
        &[
            "the channels of topic /telemetry/controller",
            "one channel per topic",
        ],
    );
}

#[test]
fn a_summary_or_scenario_that_states_another_run_is_refused() {
    let mut p = parts().0.clone();
    let s = p.meta(topics::META_SUMMARY);
    let mut json: serde_json::Value = serde_json::from_str(&s["summary.json"]).unwrap();
    json["steps"] = serde_json::json!(100_000_000u64);
    s.insert("summary.json".into(), json.to_string());
    refused(
        &p,
        "summary.mcap",
        &["`steps` of the recorded summary.json is 100000000", "60"],
    );
    let mut p = parts().0.clone();
    let s = p.meta(topics::META_SCENARIO);
    let text = s["scenario.toml"].replacen("steps = 60", "steps = 100000000", 1);
    assert_ne!(text, s["scenario.toml"], "the scenario states its steps");
    s.insert("scenario.toml".into(), text);
    refused(
        &p,
        "scenario.mcap",
        &["`steps` of the recorded scenario.toml is 100000000", "60"],
    );
}

/// A recorded scenario may name any path as its profile: `/dev/zero` was read forever.
#[test]
fn a_recorded_scenario_naming_an_endless_profile_is_refused() {
    let mut p = parts().0.clone();
    let s = p.meta(topics::META_SCENARIO);
    let text = s["scenario.toml"].replacen("attack = \"paper\"", "attack = \"/dev/zero\"", 1);
    assert_ne!(text, s["scenario.toml"], "the scenario names its profile");
    s.insert("scenario.toml".into(), text);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("zero.mcap");
    std::fs::write(&file, p.write()).unwrap();
    let o = cpsloop(&["replay", file.to_str().unwrap(), "--role", "controller"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    // A recorded scenario is built from the recording's texts alone: no path is opened.
    assert!(
        err.contains("attack = \"/dev/zero\": neither a built-in profile"),
        "{err}"
    );
    assert!(err.contains("nor one of the scenario's files"), "{err}");
}

/// Every number consistent and huge (10⁸ steps stated by the metadata, the summary and the
/// scenario, 60 recorded): `report` simulates its baseline over the recorded steps, not 10⁸.
#[test]
fn a_huge_but_consistent_step_count_bounds_the_report_by_the_recorded_steps() {
    let mut p = with_run("steps", "100000000");
    let s = p.meta(topics::META_SUMMARY);
    let mut json: serde_json::Value = serde_json::from_str(&s["summary.json"]).unwrap();
    json["steps"] = serde_json::json!(100_000_000u64);
    s.insert("summary.json".into(), json.to_string());
    let s = p.meta(topics::META_SCENARIO);
    let text = s["scenario.toml"].replacen("steps = 60", "steps = 100000000", 1);
    s.insert("scenario.toml".into(), text);
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("long.mcap");
    std::fs::write(&file, p.write()).unwrap();
    let o = cpsloop(&[
        "report",
        file.to_str().unwrap(),
        "--width",
        "200",
        "--height",
        "150",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    assert!(String::from_utf8_lossy(&o.stdout).contains("fig7_resilient_vs_baseline"));
}

/// The rewritten (uncompressed) recording itself is read, reported and replayed: the checks
/// refuse what is wrong, not what is merely rewritten.
#[test]
fn the_rewritten_recording_is_read_and_replays_identically() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("whole.mcap");
    std::fs::write(&file, &parts().1).unwrap();
    for role in ["controller", "attacker", "plant"] {
        let o = cpsloop(&["replay", file.to_str().unwrap(), "--role", role]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert!(
            out.contains("identical over 60 steps"),
            "{role}: {out}{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

#[test]
fn steps_out_of_order_a_strange_mode_and_stray_frames_are_refused() {
    let mut p = parts().0.clone();
    for m in p.on(topics::TELEMETRY_PLANT).skip(5).take(1) {
        m.json["step"] = serde_json::json!(4);
    }
    refused(
        &p,
        "back.mcap",
        &[
            "`step` of message 5 on /telemetry/plant is 4",
            "above the one before it (4)",
        ],
    );
    refused(
        &with_run("mode", "warp"),
        "mode.mcap",
        &[
            "`mode` of the cpsloop.run metadata is warp",
            "lockstep or realtime",
        ],
    );
    let mut p = parts().0.clone();
    for m in p.on(topics::ACTUATOR).skip(3).take(1) {
        m.json["step"] = serde_json::json!(1000);
    }
    refused(
        &p,
        "stray.mcap",
        &[
            "`step` of message 3 on /actuator is 1000",
            "a recorded step (0..=59)",
        ],
    );
    let mut p = parts().0.clone();
    // A second final frame (flags & 1), before the last recorded step.
    let mut early = p.on(topics::TELEMETRY_PLANT).nth(10).unwrap().clone();
    early.json["flags"] = serde_json::json!(1);
    p.messages.push(early);
    refused(
        &p,
        "finals.mcap",
        &[
            "the final frames on /telemetry/plant is 2 (steps [60, 10])",
            "at most one, after the last recorded step (59)",
        ],
    );
}

/// Steps never recorded (here 20..=29 cut from every channel, as a realtime recording's gap):
/// a replay across them says so.
#[test]
fn a_replay_across_steps_never_recorded_says_so() {
    let mut p = parts().0.clone();
    p.messages.retain(|m| {
        !m.json["step"]
            .as_u64()
            .is_some_and(|s| (20..30).contains(&s))
    });
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("gap.mcap");
    std::fs::write(&file, p.write()).unwrap();
    let o = cpsloop(&["replay", file.to_str().unwrap(), "--role", "controller"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(
        err.contains("the recording has steps never recorded (20..=29)"),
        "{err}"
    );
}
