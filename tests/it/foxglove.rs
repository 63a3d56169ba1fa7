//! `run --foxglove`: a real WebSocket client (tungstenite) against the live view of a loop,
//! its messages checked against the run's trajectory.csv bit for bit, and what the server
//! does with clients that misbehave. No timing assertions: `--foxglove-wait` holds the loop
//! until a client subscribed.

pub mod client;

use std::collections::BTreeMap;
use std::net::TcpStream;
use std::time::Duration;

use crate::support::cpsloop;
use client::{
    connect, live_run, next_json, read_until_closed, same_bits, subscribe, trajectory, Ws,
};
use serde_json::Value;
use tungstenite::Message;

#[test]
fn live_messages_match_the_trajectory_bit_for_bit() {
    let _machine = crate::support::sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let run = live_run("fox-values", &out, "20000", &["--foxglove-rate", "2000"]);
    // A client that subscribes to everything and never reads must not stall the run.
    let (mut idle, channels) = connect(run.addr);
    let all: Vec<&str> = channels.keys().map(String::as_str).collect();
    subscribe(&mut idle, &channels, &all);
    let (mut ws, channels) = connect(run.addr);
    let topics = [
        "/telemetry/plant",
        "/telemetry/controller",
        "/sensor/attacked",
        "/profile",
    ];
    let subs = subscribe(&mut ws, &channels, &topics);
    let got = read_until_closed(&mut ws, &subs);
    run.finish();
    drop(idle);
    let rows = trajectory(&out);
    let mut seen = BTreeMap::<&str, usize>::new();
    for (topic, ts, m) in &got {
        *seen.entry(topic.as_str()).or_default() += 1;
        if topic == "/profile" {
            assert_eq!(m["index"], 0);
            assert!(m["text"].as_str().is_some_and(|t| !t.is_empty()), "{m}");
            continue;
        }
        if m["flags"].as_u64().unwrap_or(0) & 1 == 1 {
            continue; // the plant's final frame, not a row
        }
        let row = &rows[&m["step"].as_u64().unwrap()];
        match topic.as_str() {
            "/telemetry/plant" => {
                assert!(
                    same_bits(&m["x"][0], &row["x1"]) && same_bits(&m["x"][1], &row["x2"]),
                    "{m}"
                );
                assert_eq!(m["mode"].to_string(), row["sigma"]);
                assert_eq!(*ts, (m["t"].as_f64().unwrap() * 1e9).round() as u64);
            }
            "/telemetry/controller" => assert!(same_bits(&m["nu"], &row["nu"]), "{m}"),
            _ => assert!(
                same_bits(&m["x"][0], &row["xa1"]) && same_bits(&m["x"][1], &row["xa2"]),
                "{m}"
            ),
        }
    }
    for t in topics {
        assert!(
            seen.get(t).copied().unwrap_or(0) > 0,
            "no {t} message: {seen:?}"
        );
    }
}

/// `record --loop ID --foxglove`: the recorder of a running loop serves it live too, with the
/// values the loop's own trajectory has.
#[test]
fn record_loop_serves_the_loop_it_records() {
    let _machine = crate::support::sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let (out, mcap) = (dir.path().join("run"), dir.path().join("rec.mcap"));
    let id = crate::support::loop_id("fox-record");
    let rec_id = id.clone();
    let rec = client::live(
        &[
            "record",
            "--loop",
            &id,
            "--out",
            mcap.to_str().unwrap(),
            "--steps",
            "60000",
            "--foxglove-rate",
            "2000",
        ],
        rec_id,
    );
    let (mut ws, channels) = connect(rec.addr);
    let subs = subscribe(&mut ws, &channels, &["/telemetry/plant"]);
    // The recorder attaches once the client subscribed; the loop starts after it.
    let run = cpsloop(&[
        "run",
        "--loop",
        &id,
        "--steps",
        "60000",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let got = read_until_closed(&mut ws, &subs);
    let printed = rec.finish();
    assert!(printed.contains("foxglove: 1 clients"), "{printed}");
    let rows = trajectory(&out);
    let steps: Vec<&Value> = got
        .iter()
        .map(|(_, _, m)| m)
        .filter(|m| m["flags"].as_u64().unwrap_or(0) & 1 == 0)
        .collect();
    assert!(steps.len() > 10, "only {} live steps", steps.len());
    for m in steps {
        let row = &rows[&m["step"].as_u64().unwrap()];
        assert!(
            same_bits(&m["x"][0], &row["x1"]) && same_bits(&m["x"][1], &row["x2"]),
            "{m}"
        );
    }
}

/// Realtime: commands arrive on ETM events only, each the controller's v of its step.
#[test]
fn a_realtime_run_serves_its_events_live() {
    let _machine = crate::support::sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let mcap = dir.path().join("run.mcap");
    let realtime = ["--mode", "realtime", "--foxglove-rate", "1000"];
    let args = [&realtime[..], &["--record", mcap.to_str().unwrap()]].concat();
    let run = live_run("fox-realtime", &out, "1500", &args);
    let (mut ws, channels) = connect(run.addr);
    let subs = subscribe(&mut ws, &channels, &["/command", "/telemetry/plant"]);
    // A client that comes and goes mid-run.
    let (mut passer, _) = connect(run.addr);
    subscribe(&mut passer, &channels, &["/telemetry/plant"]);
    for _ in 0..3 {
        while !matches!(passer.read().unwrap(), Message::Binary(_)) {}
    }
    drop(passer);
    let got = read_until_closed(&mut ws, &subs);
    let stdout = run.finish();
    assert!(stdout.contains("foxglove: 2 clients"), "{stdout}");
    let rows = trajectory(&out);
    let commands: Vec<&Value> = got
        .iter()
        .filter(|(t, _, _)| t == "/command")
        .map(|(_, _, m)| m)
        .collect();
    assert!(!commands.is_empty());
    for m in commands {
        let row = &rows[&m["step"].as_u64().unwrap()];
        assert_eq!(m["event"], true, "{m}");
        assert_eq!(row["event"], "1");
        assert!(same_bits(&m["v"], &row["v"]), "{m}");
    }
    assert!(got.iter().any(|(t, _, _)| t == "/telemetry/plant"));
    assert_same_channels_as_the_recording(&channels, &mcap);
}

/// The live view's topics, schema names and schemas are the recording's.
fn assert_same_channels_as_the_recording(live: &client::Channels, mcap: &std::path::Path) {
    let bytes = std::fs::read(mcap).unwrap();
    let summary = mcap::Summary::read(&bytes).unwrap().expect("a summary");
    let mut recorded = BTreeMap::new();
    for c in summary.channels.values() {
        let s = c.schema.as_ref().expect("a schema");
        let schema: Value = serde_json::from_slice(&s.data).unwrap();
        recorded.insert(c.topic.clone(), (s.name.clone(), schema));
    }
    let live: BTreeMap<String, (String, Value)> = live
        .iter()
        .map(|(t, (_, name, schema))| (t.clone(), (name.clone(), schema.clone())))
        .collect();
    assert_eq!(live, recorded);
}

/// A hot swap shows on `/profile` with its name and text, at a step it is in force.
#[test]
fn a_hot_swap_updates_the_live_profile() {
    let _machine = crate::support::sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    // Realtime: the run lasts 5 s of wall time, whatever the machine's load.
    let args = ["--attack", "none", "--mode", "realtime"];
    let run = live_run("fox-swap", &out, "5000", &args);
    let (mut ws, channels) = connect(run.addr);
    let subs = subscribe(&mut ws, &channels, &["/profile"]);
    let swap = ["attack", "set", "paper", "--loop", &run.loop_id];
    let swapped =
        crate::support::wait_for(Duration::from_secs(20), || cpsloop(&swap).status.success());
    assert!(swapped, "the swap was not accepted");
    let got = read_until_closed(&mut ws, &subs);
    run.finish();
    let names: Vec<(&str, u64)> = got
        .iter()
        .map(|(_, _, m)| (m["name"].as_str().unwrap(), m["index"].as_u64().unwrap()))
        .collect();
    assert_eq!(names, [("none", 0), ("paper", 1)]);
    let swap = &got[1].2;
    assert!(swap["text"].as_str().unwrap().contains("paper"), "{swap}");
    let rows = trajectory(&out);
    let step = swap["step"].as_u64().unwrap();
    assert_eq!(rows[&step]["profile"], "1");
}

#[test]
fn misbehaving_clients_get_error_statuses_and_the_run_goes_on() {
    let _machine = crate::support::sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let run = live_run("fox-garbage", &out, "2000", &[]);
    // Not a WebSocket at all, then one without the Foxglove subprotocol.
    let mut raw = TcpStream::connect(run.addr).unwrap();
    std::io::Write::write_all(&mut raw, b"garbage\r\n\r\n").unwrap();
    match tungstenite::connect(format!("ws://{}/", run.addr)) {
        Err(tungstenite::Error::Http(resp)) => assert_eq!(resp.status(), 400),
        other => panic!("a client without the subprotocol was not refused: {other:?}"),
    }
    let (mut ws, channels) = connect(run.addr);
    let expect_error = |ws: &mut Ws, msg: Message| {
        ws.send(msg).unwrap();
        let s = next_json(ws);
        assert_eq!(
            (s["op"].as_str(), s["level"].as_u64()),
            (Some("status"), Some(2)),
            "{s}"
        );
    };
    expect_error(&mut ws, Message::text("garbage"));
    expect_error(
        &mut ws,
        Message::text(r#"{"op":"subscribe","subscriptions":[{"id":1,"channelId":999}]}"#),
    );
    expect_error(
        &mut ws,
        Message::text(r#"{"op":"unsubscribe","subscriptionIds":[12345]}"#),
    );
    expect_error(&mut ws, Message::binary(vec![0xde, 0xad]));
    // Still served.
    let subs = subscribe(&mut ws, &channels, &["/telemetry/plant"]);
    let got = read_until_closed(&mut ws, &subs);
    run.finish();
    assert!(!got.is_empty());
    drop(raw);
}

#[test]
fn a_bad_address_or_rate_is_refused_naming_the_option() {
    for (args, needles) in [
        (
            &["run", "--foxglove", "nonsense"][..],
            &["--foxglove", "`nonsense`", "IP:PORT"][..],
        ),
        (
            &["run", "--foxglove", "--foxglove-rate", "0"][..],
            &["--foxglove-rate", "0"][..],
        ),
        (
            &["run", "--foxglove-wait", "5"][..],
            &["required", "--foxglove [<ADDR>]"][..],
        ),
        (
            &["run", "--foxglove", "--foxglove-wait", "0"][..],
            &["--foxglove-wait", "at most 3600"][..],
        ),
    ] {
        let o = cpsloop(args);
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success(), "{args:?} was accepted");
        for n in needles {
            assert!(err.contains(n), "{args:?}: no {n} in {err}");
        }
    }
}

/// A 100-step lockstep run with `foxglove` options.
fn short_run(tag: &str, foxglove: &[&str]) -> std::process::Output {
    let dir = tempfile::tempdir().unwrap();
    crate::support::LoopUnderTest::new(tag)
        .args(["--steps", "100"])
        .out(dir.path().join("run"))
        .args(foxglove)
        .run()
        .output
}

#[test]
fn the_default_address_is_loopback_and_another_is_warned_about() {
    let _machine = crate::support::sharing_the_machine();
    // No ADDR: 127.0.0.1:8765, served or (taken by another program) refused naming it.
    let o = short_run("fox-default", &["--foxglove"]);
    let (stdout, err) = (
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr),
    );
    if o.status.success() {
        assert!(
            stdout.contains("foxglove: ws://127.0.0.1:8765 "),
            "{stdout}"
        );
    } else {
        assert!(err.contains("cannot listen on 127.0.0.1:8765"), "{err}");
    }
    // Beyond loopback on purpose: served, with a warning.
    let o = short_run("fox-open", &["--foxglove", "0.0.0.0:0"]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        o.status.success() && err.contains("anyone on the network"),
        "{err}"
    );
}

/// Every message path of `docs/foxglove-layout.json` names an advertised topic and a field of
/// its schema (so the layout plots something live and on a recording).
#[test]
fn the_layout_plots_fields_of_the_served_schemas() {
    let text = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/docs/foxglove-layout.json"
    ))
    .unwrap();
    let layout: Value = serde_json::from_str(&text).unwrap();
    let panels = layout["configById"].as_object().unwrap();
    let mut paths = Vec::new();
    for (id, cfg) in panels {
        if id.starts_with("Plot!") {
            for p in cfg["paths"].as_array().unwrap() {
                paths.push(p["value"].as_str().unwrap().to_string());
            }
        } else if let Some(t) = cfg["topicPath"].as_str() {
            paths.push(t.to_string());
        }
    }
    assert!(paths.len() >= 10, "{paths:?}");
    for path in &paths {
        let (topic, field) = path.split_once('.').unwrap_or((path, ""));
        assert!(
            cpsloop_record::topics::ALL.contains(&topic),
            "{path}: no topic {topic}"
        );
        if field.is_empty() {
            continue;
        }
        let field = field.split('[').next().unwrap();
        let (_, schema) = cpsloop_record::schema::of(topic);
        assert!(
            schema["properties"].get(field).is_some(),
            "{path}: no field {field}"
        );
    }
    // The paper's figures are all there.
    for want in [
        "/telemetry/plant.x[0]",
        "/sensor/attacked.x[0]",
        "/telemetry/controller.nu",
        "/telemetry/plant.u_s",
        "/telemetry/plant.mode",
        "/latency.loop_ns",
        "/profile",
    ] {
        assert!(paths.iter().any(|p| p == want), "{want} not in the layout");
    }
    // Panels of the mosaic all have a configuration.
    fn leaves(v: &Value, out: &mut Vec<String>) {
        match v {
            Value::String(s) => out.push(s.clone()),
            Value::Object(o) => ["first", "second"]
                .iter()
                .filter_map(|k| o.get(*k))
                .for_each(|c| leaves(c, out)),
            _ => panic!("not a mosaic node: {v}"),
        }
    }
    let mut ids = Vec::new();
    leaves(&layout["layout"], &mut ids);
    assert_eq!(ids.len(), panels.len());
    assert!(ids.iter().all(|i| panels.contains_key(i)), "{ids:?}");
}
