//! `--record FILE.mcap` on `sim` and `run`, read back with the `mcap` crate's reader, and what
//! `report` and `replay` do with a recording.

use std::collections::BTreeMap;
use std::path::Path;

use crate::support::{alone_on_the_machine, cpsloop, loop_id, ok, sharing_the_machine};
use cpsloop_common::telemetry::write_csv_row;
use cpsloop_record::Recording;

/// The recording's rows, written as trajectory.csv writes them (shortest round-trip floats:
/// equal text is equal bits), against the file, line by line.
fn assert_rows_reproduce_trajectory(mcap: &Path, run_dir: &Path) {
    let rec = Recording::read(mcap, false).expect("the recording reads");
    let n = rec.order().expect("the order n is recorded");
    let csv = std::fs::read_to_string(run_dir.join("trajectory.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().skip(1).collect();
    let rows = rec.rows().expect("the telemetry joins into rows");
    assert_eq!(rows.len(), lines.len());
    for (row, line) in rows.iter().zip(&lines) {
        let mut s = String::new();
        write_csv_row(&mut s, n, row);
        assert_eq!(s.trim_end(), *line, "step {}", row.plant.step);
    }
}

/// Messages per topic and the JSON of every message, decoded with the `mcap` crate alone.
fn raw_messages(path: &Path) -> BTreeMap<String, Vec<serde_json::Value>> {
    let bytes = std::fs::read(path).unwrap();
    let mut out: BTreeMap<String, Vec<serde_json::Value>> = BTreeMap::new();
    for m in mcap::MessageStream::new(&bytes).unwrap() {
        let m = m.expect("every message decodes");
        assert_eq!(m.channel.message_encoding, "json");
        let schema = m
            .channel
            .schema
            .as_ref()
            .expect("every channel has a schema");
        assert_eq!(schema.encoding, "jsonschema");
        let v = serde_json::from_slice(&m.data).expect("a JSON message");
        out.entry(m.channel.topic.clone()).or_default().push(v);
    }
    out
}

fn column(csv: &str, name: &str) -> Vec<f64> {
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let i = header.iter().position(|h| *h == name).unwrap();
    lines
        .map(|l| l.split(',').nth(i).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn a_lockstep_run_recording_reproduces_its_trajectory_and_replays_identically() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let file = dir.path().join("run.mcap");
    let id = loop_id("recording-run");
    let stdout = ok(&cpsloop(&[
        "run",
        "--loop",
        &id,
        "--steps",
        "3000",
        "--out",
        out.to_str().unwrap(),
        "--record",
        file.to_str().unwrap(),
    ]));
    assert!(stdout.contains("recorded "), "{stdout}");
    assert_rows_reproduce_trajectory(&file, &out);

    // The loop channels, read with the mcap crate alone, carry the trajectory's values.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let raw = raw_messages(&file);
    for topic in [
        "/sensor/true",
        "/sensor/attacked",
        "/command",
        "/actuator",
        "/latency",
    ] {
        assert_eq!(raw[topic].len(), 3000, "{topic}");
    }
    assert_eq!(
        raw["/telemetry/plant"].len(),
        3001,
        "3000 steps and the final frame"
    );
    let num = |v: &serde_json::Value| v.as_f64().unwrap();
    let xa1: Vec<f64> = raw["/sensor/attacked"]
        .iter()
        .map(|m| num(&m["x"][0]))
        .collect();
    assert_eq!(xa1, column(&csv, "xa1"));
    let x2: Vec<f64> = raw["/sensor/true"]
        .iter()
        .map(|m| num(&m["x"][1]))
        .collect();
    assert_eq!(x2, column(&csv, "x2"));
    let v: Vec<f64> = raw["/command"].iter().map(|m| num(&m["v"])).collect();
    assert_eq!(v, column(&csv, "v"));
    let rho: Vec<f64> = raw["/actuator"].iter().map(|m| num(&m["rho_u"])).collect();
    assert_eq!(rho, column(&csv, "rho_u"));
    // Stamps of a real transport: every hop sent before it was received.
    let a = &raw["/sensor/attacked"][10];
    assert!(a["send"]["mono_ns"].as_u64().unwrap() <= a["recv"]["mono_ns"].as_u64().unwrap());
    assert!(a["send"]["wall"]["sec"].as_u64().unwrap() > 1_600_000_000);
    // Every frame of every loop channel carries both its stamps.
    for topic in ["/sensor/true", "/sensor/attacked", "/command", "/actuator"] {
        for m in &raw[topic] {
            let (send, recv) = (m["send"]["mono_ns"].as_u64(), m["recv"]["mono_ns"].as_u64());
            assert!(send.is_some() && send <= recv, "{topic}: {m}");
        }
    }
    assert!(raw["/actuator"].iter().all(|m| m["dropped"] == false));
    assert_eq!(raw["/profile"].len(), 1);
    assert!(raw["/profile"][0]["text"]
        .as_str()
        .unwrap()
        .contains("[[component]]"));

    // latency.csv: step, hop, ns for every step.
    let lat = std::fs::read_to_string(out.join("latency.csv")).unwrap();
    assert!(lat.starts_with("step,hop,ns\n0,loop,"), "{}", &lat[..80]);
    assert_eq!(lat.lines().filter(|l| l.contains(",loop,")).count(), 3000);

    // The metadata: the build and the resolved scenario.
    let rec = Recording::read(&file, false).unwrap();
    assert_eq!(rec.run["command"], "run");
    assert_eq!(rec.run["mode"], "lockstep");
    assert!(!rec.run["git_commit"].is_empty());
    assert!(rec.scenario["scenario.toml"].contains("steps = 3000"));
    assert!(rec
        .summary
        .as_deref()
        .unwrap()
        .contains("\"complete\": true"));

    let stdout = ok(&cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "controller",
    ]));
    assert!(stdout.contains("identical over 3000 steps"), "{stdout}");

    // A controller changed on purpose parts from the recording at the first step it acts on.
    let o = cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "controller",
        "--set",
        "controller.params.c=[0.75,0.26]",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("first difference at step 1: controller nu"),
        "{stdout}"
    );

    // The attacker too: identical, and another profile parts at once.
    let stdout = ok(&cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "attacker",
    ]));
    assert!(stdout.contains("identical over 3000 steps"), "{stdout}");
    let o = cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "attacker",
        "--set",
        "attack=none",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("first difference at step 0: x̌[0]"),
        "{stdout}"
    );

    // And the plant: identical, and another x(0) parts at step 0.
    let stdout = ok(&cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "plant",
    ]));
    assert!(stdout.contains("identical over 3000 steps"), "{stdout}");
    let o = cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "plant",
        "--set",
        "plant.x0=[0.5,-0.4]",
    ]);
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}");
    assert!(
        stdout.contains("first difference at step 0: true-state x[1]"),
        "{stdout}"
    );

    // report FILE.mcap draws what report DIR draws.
    let figs = dir.path().join("figs");
    let stdout = ok(&cpsloop(&[
        "report",
        file.to_str().unwrap(),
        "--no-baseline",
        "--out",
        figs.to_str().unwrap(),
    ]));
    let from_dir = dir.path().join("figs-dir");
    ok(&cpsloop(&[
        "report",
        out.to_str().unwrap(),
        "--no-baseline",
        "--out",
        from_dir.to_str().unwrap(),
    ]));
    let names = |d: &Path| {
        let mut v: Vec<_> = std::fs::read_dir(d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        v.sort();
        v
    };
    assert_eq!(names(&figs), names(&from_dir), "{stdout}");
    let svg = |d: &Path| std::fs::read_to_string(d.join("fig1_states.svg")).unwrap();
    assert_eq!(svg(&figs), svg(&from_dir));
}

#[test]
fn a_sim_recording_reproduces_its_trajectory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("sim");
    let file = dir.path().join("sim.mcap");
    ok(&cpsloop(&[
        "sim",
        "--steps",
        "2000",
        "--attack",
        "none",
        "--set",
        "timeline=[{t = 1.0, attack = \"paper\"}]",
        "--out",
        out.to_str().unwrap(),
        "--record",
        file.to_str().unwrap(),
    ]));
    assert_rows_reproduce_trajectory(&file, &out);
    let rec = Recording::read(&file, false).unwrap();
    // The swap to the timeline's profile, with its text; the sim has no transport stamps.
    let names: Vec<_> = rec
        .profiles
        .iter()
        .map(|p| (p.step, p.name.as_str()))
        .collect();
    assert_eq!(names, [(0, "none"), (1000, "paper")]);
    assert!(rec.profiles[1].text.as_deref().unwrap().contains("cos(t)"));
    // A DoS profile's drops are recorded frame by frame, so its plant and attacker replay.
    let dos = dir.path().join("dos.mcap");
    ok(&cpsloop(&[
        "sim",
        "--steps",
        "200",
        "--attack",
        "dos",
        "--out",
        dir.path().join("dos").to_str().unwrap(),
        "--record",
        dos.to_str().unwrap(),
    ]));
    let with_drops = Recording::read(&dos, false).unwrap();
    assert_eq!(with_drops.actuator.len(), 200);
    let dropped = with_drops
        .actuator
        .iter()
        .filter(|a| a.dropped == Some(true))
        .count();
    let kept = with_drops
        .actuator
        .iter()
        .filter(|a| a.dropped == Some(false))
        .count();
    // Probability 0.5 over 200 frames (seeded): some of each, and every frame says which.
    assert!(
        dropped > 50 && kept > 50 && dropped + kept == 200,
        "{dropped} {kept}"
    );
    for role in ["plant", "attacker"] {
        let o = cpsloop(&["replay", dos.to_str().unwrap(), "--role", role]);
        let stdout = String::from_utf8_lossy(&o.stdout);
        assert!(
            o.status.success() && stdout.contains("identical over 200 steps"),
            "replay --role {role}: {stdout}{}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    assert!(rec.sensor_attacked.iter().all(|m| m.send.is_none()));
    assert!(!dir.path().join("sim/latency.csv").exists());
}

/// One bit flipped anywhere in a recording is refused by the CRC checks, or (where no check
/// covers the bit) leaves what is read identical: never a different trajectory believed.
/// 1000 flips at random bytes and bits of a lockstep run's recording (stamps, latency, swaps).
#[test]
fn a_flipped_bit_is_refused_or_changes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("run.mcap");
    ok(&cpsloop(&[
        "run",
        "--steps",
        "300",
        "--loop",
        &loop_id("flips"),
        "--out",
        dir.path().join("run").to_str().unwrap(),
        "--record",
        file.to_str().unwrap(),
    ]));
    let bytes = std::fs::read(&file).unwrap();
    let whole = format!(
        "{:?}",
        Recording::read(&file, false).expect("the whole file reads")
    );
    let flipped = dir.path().join("flipped.mcap");
    let (mut refused, mut unchanged) = (0, 0);
    let mut rng = cpsloop_common::rng::SplitMix64::new(0x5eed);
    for _ in 0..1000 {
        let at = (rng.next_u64() % bytes.len() as u64) as usize;
        let mut b = bytes.clone();
        b[at] ^= 1 << (rng.next_u64() % 8);
        std::fs::write(&flipped, &b).unwrap();
        match Recording::read(&flipped, false) {
            Err(e) => {
                assert!(!e.to_string().is_empty());
                refused += 1;
            }
            Ok(r) => {
                assert_eq!(
                    format!("{r:?}").replace("flipped.mcap", "run.mcap"),
                    whole,
                    "a flip at byte {at} was read as a different recording"
                );
                unchanged += 1;
            }
        }
    }
    // Nearly every byte is covered by a CRC; the rest (e.g. unused CRC fields) change nothing.
    assert!(
        refused >= 950,
        "{refused} refused, {unchanged} read unchanged"
    );
}

#[test]
fn a_file_that_is_not_a_whole_recording_is_refused_with_what_is_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("sim.mcap");
    ok(&cpsloop(&[
        "sim",
        "--steps",
        "3000",
        "--out",
        dir.path().join("sim").to_str().unwrap(),
        "--record",
        file.to_str().unwrap(),
    ]));
    let bytes = std::fs::read(&file).unwrap();

    let junk = dir.path().join("junk.mcap");
    std::fs::write(&junk, b"step,t\n0,0\n").unwrap();
    let o = cpsloop(&["replay", junk.to_str().unwrap(), "--role", "controller"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(err.contains("junk.mcap: not an MCAP file"), "{err}");

    let cut = dir.path().join("cut.mcap");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let o = cpsloop(&["report", cut.to_str().unwrap(), "--no-baseline"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success());
    assert!(
        err.contains("cut.mcap: damaged recording: a record of")
            && err.contains("runs past the end of the file")
            && err.contains("`--partial` reads the"),
        "{err}"
    );
    // What a killed writer leaves is readable up to its last complete chunk, every role's
    // telemetry cut at the same whole step.
    let partial = Recording::read(&cut, true).expect("a partial read");
    let why = partial.truncated.clone().expect("a partial read says why");
    let kept = partial.controller.len();
    assert!(why.contains(&format!("{kept} whole steps kept")), "{why}");
    assert!(kept > 0 && kept < 3000, "{kept}");
    assert_eq!(partial.attacker.len(), kept);
    assert!(partial
        .controller
        .iter()
        .enumerate()
        .all(|(k, c)| c.step == k as u64));
    assert!(partial.plant_steps().all(|p| p.step < kept as u64));
    // `replay --partial` compares the whole steps and says it read only part of the file.
    let o = cpsloop(&[
        "replay",
        cut.to_str().unwrap(),
        "--role",
        "controller",
        "--partial",
    ]);
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success() && out.contains(&format!("identical over {kept} steps")),
        "{out}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // A cut before the first whole chunk has nothing to compare: an error, never "identical
    // over 0 steps".
    let early = dir.path().join("early.mcap");
    std::fs::write(&early, &bytes[..200]).unwrap();
    let o = cpsloop(&[
        "replay",
        early.to_str().unwrap(),
        "--role",
        "controller",
        "--partial",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{err}");
    assert!(!String::from_utf8_lossy(&o.stdout).contains("identical"));

    let o = cpsloop(&["sim", "--record", "out.csv"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("`out.csv`: a file name ending in .mcap"),
        "{err}"
    );
}

/// `attack set` on loop `id`, retried until its attacker answers.
fn attack_set(id: &str, args: &[&str]) -> std::process::Output {
    let started = std::time::Instant::now();
    loop {
        let mut a = vec!["attack", "set", "--loop", id];
        a.extend_from_slice(args);
        let out = cpsloop(&a);
        if out.status.success() || started.elapsed() > std::time::Duration::from_secs(20) {
            return out;
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
}

#[test]
fn a_hot_swap_is_recorded_with_its_text_and_the_attacker_replays_it() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let file = dir.path().join("swap.mcap");
    let id = loop_id("recording-swap");
    let child = crate::support::spawn(&[
        "run",
        "--loop",
        &id,
        "--steps",
        "60000",
        "--attack",
        "none",
        "--out",
        out.to_str().unwrap(),
        "--record",
        file.to_str().unwrap(),
    ]);
    let set = attack_set(&id, &["bias", "--at-step", "45000"]);
    assert!(
        set.status.success(),
        "{}",
        String::from_utf8_lossy(&set.stderr)
    );
    ok(&child.wait_with_output().unwrap());
    let rec = Recording::read(&file, false).unwrap();
    let swaps: Vec<_> = rec
        .profiles
        .iter()
        .map(|p| (p.step, p.index, p.name.as_str(), p.sender.is_some()))
        .collect();
    assert_eq!(swaps, [(0, 0, "none", false), (45000, 1, "bias", true)]);
    assert!(rec.profiles[1]
        .text
        .as_deref()
        .unwrap()
        .contains("sensor_bias"));
    let stdout = ok(&cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "attacker",
    ]));
    assert!(stdout.contains("identical over 60000 steps"), "{stdout}");
}

#[test]
fn a_realtime_recording_replays_the_controller_identically() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("rt.mcap");
    let id = loop_id("recording-rt");
    ok(&cpsloop(&[
        "run",
        "--loop",
        &id,
        "--mode",
        "realtime",
        "--steps",
        "2000",
        "--out",
        dir.path().join("run").to_str().unwrap(),
        "--record",
        file.to_str().unwrap(),
    ]));
    let rec = Recording::read(&file, false).unwrap();
    assert_eq!(rec.mode(), "realtime");
    // Realtime sends commands on ETM events only.
    assert!(rec.command.iter().all(|c| c.event));
    assert!(rec.command.len() < rec.controller.len());
    // Every actuator frame is recorded: each step's held command at the sample, then the ETM
    // event if one came in the period; the plant applied at most one of them.
    let steps = rec.controller.len();
    let mut per_step = std::collections::BTreeMap::<u64, Vec<_>>::new();
    for a in &rec.actuator {
        per_step.entry(a.step).or_default().push(a);
    }
    assert_eq!(per_step.len(), steps);
    let events = rec.actuator.iter().filter(|a| a.event).count();
    assert!(events > 0, "no ETM event forwarded");
    assert_eq!(rec.actuator.len(), steps + events);
    for (step, frames) in &per_step {
        assert!(
            !frames[0].event,
            "step {step}: the held command comes first"
        );
        assert!(frames.len() <= 2 && frames.iter().skip(1).all(|f| f.event));
        assert!(frames
            .iter()
            .all(|f| f.dropped == Some(false) && f.send.is_some()));
        assert!(frames.iter().filter(|f| f.recv.is_some()).count() <= 1);
    }
    // Each role stamps what it sent and received itself, whichever frame the plant applied.
    assert!(rec
        .sensor_true
        .iter()
        .all(|m| m.send.is_some() && m.recv.is_some()));
    assert!(rec
        .sensor_attacked
        .iter()
        .all(|m| m.send.is_some() && m.recv.is_some()));
    assert!(rec.command.iter().all(|c| c.send.is_some()));
    // A command is stamped on arrival when its event was forwarded in its own period (on a
    // busy machine an event can come after the next sample, unstamped: not asserted here).
    let answered: Vec<_> = rec
        .command
        .iter()
        .filter_map(|c| c.send.zip(c.recv))
        .collect();
    assert!(answered.len() <= events, "{} of {events}", answered.len());
    assert!(answered.iter().all(|(s, r)| s.mono_ns <= r.mono_ns));
    let stdout = ok(&cpsloop(&[
        "replay",
        file.to_str().unwrap(),
        "--role",
        "controller",
    ]));
    assert!(stdout.contains("identical over"), "{stdout}");
    let o = cpsloop(&["replay", file.to_str().unwrap(), "--role", "attacker"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("needs a lockstep recording"), "{err}");
}

/// `latency.csv`'s lines of one hop: (step, ns).
fn hop_lines(csv: &str, hop: &str) -> Vec<(u64, u64)> {
    csv.lines()
        .skip(1)
        .filter_map(|l| {
            let mut f = l.split(',');
            let (step, h, ns) = (f.next()?, f.next()?, f.next()?);
            (h == hop).then(|| (step.parse().unwrap(), ns.parse().unwrap()))
        })
        .collect()
}

#[test]
fn latency_csv_without_a_recording_holds_the_summarys_samples() {
    let _machine = sharing_the_machine();
    for mode in ["lockstep", "realtime"] {
        let dir = tempfile::tempdir().unwrap();
        let out = dir.path().join("run");
        let id = loop_id("recording-latcsv");
        let stdout = ok(&cpsloop(&[
            "run",
            "--loop",
            &id,
            "--mode",
            mode,
            "--steps",
            "400",
            "--out",
            out.to_str().unwrap(),
            "--latency-csv",
        ]));
        assert!(stdout.contains("per-step latency:"), "{stdout}");
        assert!(!stdout.contains("recorded "), "no recording: {stdout}");
        let csv = std::fs::read_to_string(out.join("latency.csv")).unwrap();
        assert!(csv.starts_with("step,hop,ns\n"), "{mode}");
        let summary = crate::support::summary(&out);
        let steps = summary["steps_run"].as_u64().unwrap();
        // A round trip for every sample (in realtime, to whichever frame the plant applied;
        // a sample whose period ended before any frame came has none).
        let round_trips = hop_lines(&csv, "loop");
        let got: Vec<u64> = round_trips.iter().map(|(s, _)| *s).collect();
        assert!(got.windows(2).all(|w| w[0] < w[1]), "{mode}: in step order");
        assert!(got.last() < Some(&steps), "{mode}");
        let misses = summary["deadline_misses"].as_u64().unwrap_or(0);
        assert!(
            got.len() as u64 + misses >= steps,
            "{mode}: {} of {steps}",
            got.len()
        );
        if mode == "lockstep" {
            assert_eq!(got, (0..steps).collect::<Vec<_>>());
        }
        assert!(round_trips.iter().all(|(_, ns)| *ns > 0), "{mode}");
        // The controller's hops are there on the samples the summary's latency counts: every
        // step in lockstep, the ETM-answered ones in realtime.
        let counted = summary["latency_ns"]["count"].as_u64().unwrap();
        let answered = hop_lines(&csv, "controller").len() as u64;
        assert_eq!(answered, counted, "{mode}");
        if mode == "lockstep" {
            assert_eq!(counted, steps);
            // The summary's histogram keeps 3 significant digits of the same round trips.
            let max = round_trips.iter().map(|(_, ns)| *ns).max().unwrap() as f64;
            let summary_max = summary["latency_ns"]["max"].as_f64().unwrap();
            assert!(
                (max - summary_max).abs() <= 0.001 * max,
                "{max} vs {summary_max}"
            );
        } else {
            // Most samples are answered by the attacker's held command.
            assert!(counted < steps, "{mode}: {counted} of {steps}");
        }
        let left: Vec<_> = std::fs::read_dir(&out)
            .unwrap()
            .map(|e| e.unwrap().file_name().into_string().unwrap())
            .filter(|n| n.ends_with(".tmp") || n.ends_with(".mcap"))
            .collect();
        assert!(left.is_empty(), "{mode}: {left:?}");
    }
}

#[test]
fn bench_leaves_the_latencies_of_its_realtime_rows_and_recorded_rounds() {
    // A benchmark: its loops and measurements have the machine to themselves.
    let _machine = alone_on_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    ok(&cpsloop(&[
        "bench",
        "--out",
        out.to_str().unwrap(),
        "--steps",
        "200",
        "--strategies",
        "hybrid",
        "--realtime-steps",
        "200",
        "--realtime-rates",
        "1000",
        "--realtime-loads",
        "0",
        "--memory-steps",
        "0",
        "--payload-steps",
        "0",
        "--sim-repeats",
        "1",
    ]));
    let bench: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("bench.json")).unwrap()).unwrap();
    for row in bench["realtime"].as_array().unwrap() {
        let wait = row["strategy"].as_str().unwrap();
        let (rate, load) = (
            row["rate_hz"].as_f64().unwrap(),
            row["load"].as_u64().unwrap(),
        );
        let dir = format!("realtime-{wait}-{rate}hz-load{load}");
        let csv = std::fs::read_to_string(out.join(dir).join("latency.csv"))
            .unwrap_or_else(|e| panic!("realtime {wait}: {e}"));
        let round_trips = hop_lines(&csv, "loop").len() as u64;
        let steps = row["steps_run"].as_u64().unwrap();
        let misses = row["deadline_misses"].as_u64().unwrap();
        assert!(
            round_trips + misses >= steps,
            "{wait}: {round_trips} of {steps}"
        );
        // The controller's hops are the samples the row's latency counts.
        let counted = row["latency"]["count"].as_u64().unwrap_or(0);
        assert_eq!(
            hop_lines(&csv, "controller").len() as u64,
            counted,
            "{wait}"
        );
    }
    assert!(!bench["realtime"].as_array().unwrap().is_empty());
    for k in 0..2 {
        let csv = std::fs::read_to_string(out.join(format!("recording-{k}/latency.csv"))).unwrap();
        assert_eq!(hop_lines(&csv, "loop").len(), 200, "recorded round {k}");
    }
}
