//! The realtime loop over Zenoh on loopback with `--link-fault` (loss and delay injected per
//! frame where netem is missing): it completes, stays bounded under the paper attack, and
//! summary.json's lost, late and missed counts are nonzero and agree with what the fault layer
//! says it dropped on each channel (the roles' log lines). The loops run with the machine to
//! themselves (Zenoh's thread pools of two loops starve each other on two CPUs).

use std::collections::BTreeMap;

use crate::support::*;

/// (frames sent, frames dropped) per channel, from the `--link-fault` lines of the roles.
fn dropped(stderr: &str) -> BTreeMap<String, (u64, u64)> {
    let field = |line: &str, key: &str| -> Option<String> {
        let rest = &line[line.find(key)? + key.len()..];
        let end = rest.find([' ', '"']).unwrap_or(rest.len());
        Some(rest[..end].to_string())
    };
    stderr
        .lines()
        .filter(|l| l.contains("fault_dropped="))
        .filter_map(|l| {
            let channel = field(l, "channel=\"")?;
            let sent = field(l, "frames=")?.parse().ok()?;
            let dropped = field(l, "fault_dropped=")?.parse().ok()?;
            Some((channel, (sent, dropped)))
        })
        .collect()
}

fn faulty_run(tag: &str, steps: &str, faults: &[&str]) -> (serde_json::Value, String) {
    let mut run = LoopUnderTest::new(tag).mode_realtime().args([
        "--attack",
        "paper",
        "--steps",
        steps,
        "--transport",
        "zenoh",
    ]);
    for f in faults {
        run = run.args(["--link-fault", f]);
    }
    let out = run.run();
    let stderr = out.stderr();
    assert!(out.success(), "run failed: {stderr}");
    (out.summary(), stderr)
}

fn count(s: &serde_json::Value, path: &[&str]) -> u64 {
    let mut v = s;
    for p in path {
        v = &v[*p];
    }
    v.as_u64().unwrap_or_else(|| panic!("{path:?} in {s}"))
}

#[test]
fn a_remote_controller_behind_loss_and_delay_keeps_the_paper_attack_bounded() {
    let _machine = alone_on_the_machine();
    // The controller's links (both ways) 1 % loss and 5 ms delay, the plant's 1 % loss.
    let (s, stderr) = faulty_run(
        "faults-remote",
        "2000",
        &[
            "sensor/attacked:loss=0.01,delay=5ms",
            "command:loss=0.01,delay=5ms",
            "sensor/true:loss=0.01",
            "actuator:loss=0.01",
        ],
    );
    let d = dropped(&stderr);
    println!("dropped {d:?}\nsummary {s}");
    assert_eq!(d.len(), 4, "each faulty link reports: {stderr}");
    // The summary has what each link's fault layer dropped, as its role logged it.
    for (channel, (_, dropped)) in &d {
        assert_eq!(
            count(&s, &["fault_dropped", channel]),
            *dropped,
            "{channel}: {s}"
        );
    }
    assert_eq!(s["complete"], true);
    assert_eq!(s["diverged"], false, "bounded under the paper attack");
    let lost = &s["lost_by_channel"];
    let (st, sa, act) = (
        count(lost, &["sensor/true"]),
        count(lost, &["sensor/attacked"]),
        count(lost, &["actuator"]),
    );
    // Every true-state frame dropped is a gap the attacker sees (the stop frame is never
    // dropped, so the last gap counts too).
    assert_eq!(st, d["sensor/true"].1);
    assert!(st > 0);
    // The controller does not count a gap right before the stop frame; the plant does not
    // count a sample whose forward was dropped but which an event answered.
    assert!(sa > 0 && sa <= d["sensor/attacked"].1, "{sa} {d:?}");
    assert!(act > 0 && act <= d["actuator"].1, "{act} {d:?}");
    // A dropped command is a gap in the commands' numbers at the attacker (but for dropped
    // ones after the last command that arrived).
    let cmd = count(lost, &["command"]);
    assert!(cmd <= d["command"].1, "{cmd} {d:?}");
    assert_eq!(count(&s, &["lost_frames"]), st + sa + act + cmd);
    // A sample never answered is a period without an answer in time.
    let misses = count(&s, &["deadline_misses"]);
    assert!(
        misses >= st + act,
        "{misses} misses, {st} + {act} unanswered"
    );
    // Every event the attacker forwards answers a sample 10 ms back: late.
    let late = count(&s, &["late_frames"]);
    assert!(late > 0, "events arrive 10 ms after their sample: {s}");
    // At the attacker every command is late (10 ms after its sample): those it forwarded
    // reach the plant late, the others only update the held v.
    let late_commands: u64 = stderr
        .lines()
        .find_map(|l| l.split("late_commands=").nth(1))
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("the attacker reports its late commands: {stderr}"));
    let commands = d["command"].0 - d["command"].1;
    assert!(
        late_commands > 0 && late_commands <= commands,
        "{late_commands} late of {commands} delivered"
    );
    // The summary has the attacker's count (its telemetry carries it).
    assert_eq!(count(&s, &["late_commands"]), late_commands, "{s}");
}

#[test]
fn with_every_link_delayed_every_period_misses_and_every_answer_is_late() {
    let _machine = alone_on_the_machine();
    let (s, stderr) = faulty_run("faults-all", "1000", &["all:loss=0.01,delay=5ms"]);
    let d = dropped(&stderr);
    println!("dropped {d:?}\nsummary {s}");
    assert_eq!(s["complete"], true);
    assert_eq!(s["diverged"], false);
    // Round trip ≥ 10 ms at a 1 ms period: no answer is ever in time, but for sample 0,
    // whose period starts when its first answer arrives (the clock starts with the loop
    // closed).
    assert_eq!(count(&s, &["deadline_misses"]), 999);
    let (sent, lost) = d["actuator"];
    let delivered = sent - lost;
    let late = count(&s, &["late_frames"]);
    // All that reached the plant was late; how many were still on the way when it ended
    // depends on the machine's load.
    assert!(
        late > 0 && late <= delivered,
        "{late} late of {delivered} delivered"
    );
    assert_eq!(
        count(&s, &["lost_by_channel", "sensor/true"]),
        d["sensor/true"].1
    );
    assert!(count(&s, &["lost_frames"]) > 0);
}

#[test]
fn bad_link_faults_are_refused_by_name() {
    for (args, says) in [
        (
            vec!["--transport", "zenoh", "--link-fault", "command:loss=1.5"],
            "loss=1.5",
        ),
        (
            vec!["--transport", "zenoh", "--link-fault", "actuatr:loss=0.1"],
            "actuatr",
        ),
        (
            vec!["--link-fault", "command:delay=5ms"],
            "only on a channel that travels over Zenoh",
        ),
        (
            vec!["--transport", "zenoh", "--link-fault", "command:loss=0.1"],
            "loss only with --mode realtime",
        ),
    ] {
        let dir = tempfile::tempdir().unwrap();
        let id = loop_id("faults-bad");
        let mut a = vec!["run", "--loop", &id, "--out", dir.path().to_str().unwrap()];
        a.extend(args.iter().copied());
        let out = cpsloop(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{args:?} accepted");
        assert!(
            err.contains("--link-fault") && err.contains(says),
            "{args:?}: {err}"
        );
    }
}
