//! `run --foxglove`: a real WebSocket client (tungstenite) against the live view of a loop,
//! its messages checked against the run's trajectory.csv bit for bit, and what the server
//! does with clients that misbehave. No timing assertions: `--foxglove-wait` holds the loop
//! until a client subscribed.

mod support;

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, ChildStdout};
use std::time::Duration;

use cpsloop::foxglove::protocol::{decode_message_data, SUBPROTOCOL};
use serde_json::{json, Value};
use support::{cpsloop, loop_id, spawn};
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

type Ws = WebSocket<MaybeTlsStream<TcpStream>>;

/// A run serving a live view on a free loopback port, started once a client subscribed.
struct LiveRun {
    child: Child,
    stdout: BufReader<ChildStdout>,
    addr: SocketAddr,
}

fn live_run(tag: &str, out: &std::path::Path, steps: &str, extra: &[&str]) -> LiveRun {
    let id = loop_id(tag);
    let mut args = vec!["run", "--loop", &id, "--steps", steps];
    args.extend(["--out", out.to_str().unwrap()]);
    args.extend(["--foxglove", "0", "--foxglove-wait", "120"]);
    args.extend(extra);
    let mut child = spawn(&args);
    let mut stdout = BufReader::new(child.stdout.take().unwrap());
    let mut line = String::new();
    let addr = loop {
        line.clear();
        assert!(
            stdout.read_line(&mut line).unwrap() > 0,
            "no address printed"
        );
        if let Some(rest) = line.trim().strip_prefix("foxglove: ws://") {
            let addr = rest.split_whitespace().next().unwrap();
            break addr.parse::<SocketAddr>().unwrap();
        }
    };
    // A bare port binds loopback.
    assert!(addr.ip().is_loopback(), "{addr}");
    LiveRun {
        child,
        stdout,
        addr,
    }
}

impl LiveRun {
    /// Waits for the run to end; its stdout.
    fn finish(mut self) -> String {
        let mut rest = String::new();
        self.stdout.read_to_string(&mut rest).unwrap();
        let mut err = String::new();
        if let Some(mut e) = self.child.stderr.take() {
            e.read_to_string(&mut err).unwrap();
        }
        let status = self.child.wait().unwrap();
        assert!(status.success(), "stdout: {rest}\nstderr: {err}");
        rest
    }
}

/// A client that offers the Foxglove subprotocol; the channels it was advertised by topic.
fn connect(addr: SocketAddr) -> (Ws, BTreeMap<String, u64>) {
    let mut req = format!("ws://{addr}/").into_client_request().unwrap();
    req.headers_mut().insert(
        "Sec-WebSocket-Protocol",
        HeaderValue::from_static(SUBPROTOCOL),
    );
    let (mut ws, resp) = tungstenite::connect(req).expect("the handshake succeeds");
    assert_eq!(
        resp.headers().get("Sec-WebSocket-Protocol").unwrap(),
        SUBPROTOCOL
    );
    if let MaybeTlsStream::Plain(s) = ws.get_mut() {
        s.set_read_timeout(Some(Duration::from_secs(300))).unwrap();
    }
    let info = next_json(&mut ws);
    assert_eq!(info["op"], "serverInfo");
    let adv = next_json(&mut ws);
    assert_eq!(adv["op"], "advertise");
    let mut channels = BTreeMap::new();
    for c in adv["channels"].as_array().unwrap() {
        assert_eq!(
            (c["encoding"].as_str(), c["schemaEncoding"].as_str()),
            (Some("json"), Some("jsonschema"))
        );
        let schema: Value = serde_json::from_str(c["schema"].as_str().unwrap()).unwrap();
        assert_eq!(schema["type"], "object");
        channels.insert(
            c["topic"].as_str().unwrap().to_string(),
            c["id"].as_u64().unwrap(),
        );
    }
    (ws, channels)
}

/// The next text message, as JSON.
fn next_json(ws: &mut Ws) -> Value {
    loop {
        if let Message::Text(t) = ws.read().expect("a message") {
            return serde_json::from_str(&t).expect("JSON text");
        }
    }
}

/// Subscribes to `topics` with subscription ids 100, 101, …; the topic of each id.
fn subscribe(
    ws: &mut Ws,
    channels: &BTreeMap<String, u64>,
    topics: &[&str],
) -> BTreeMap<u32, String> {
    let subs: Vec<Value> = (100..)
        .zip(topics)
        .map(|(id, t)| json!({"id": id, "channelId": channels[*t]}))
        .collect();
    let msg = json!({"op": "subscribe", "subscriptions": subs});
    ws.send(Message::text(msg.to_string())).unwrap();
    (100..).zip(topics.iter().map(|t| t.to_string())).collect()
}

/// Every message data frame until the server closes: (topic, timestamp, JSON).
fn read_until_closed(ws: &mut Ws, subs: &BTreeMap<u32, String>) -> Vec<(String, u64, Value)> {
    let mut out = Vec::new();
    loop {
        match ws.read() {
            Ok(Message::Binary(b)) => {
                let (sub, ts, payload) = decode_message_data(&b).expect("a message data frame");
                let v = serde_json::from_slice(payload).expect("a JSON payload");
                out.push((subs[&sub].clone(), ts, v));
            }
            Ok(_) => {}
            Err(_) => return out,
        }
    }
}

/// trajectory.csv by step: column name → text.
fn trajectory(dir: &std::path::Path) -> BTreeMap<u64, BTreeMap<String, String>> {
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<String> = lines.next().unwrap().split(',').map(String::from).collect();
    lines
        .map(|l| {
            let row: BTreeMap<String, String> = header
                .iter()
                .cloned()
                .zip(l.split(',').map(String::from))
                .collect();
            (row["step"].parse().unwrap(), row)
        })
        .collect()
}

fn same_bits(json: &Value, csv: &str) -> bool {
    json.as_f64().unwrap().to_bits() == csv.parse::<f64>().unwrap().to_bits()
}

#[test]
fn live_messages_match_the_trajectory_bit_for_bit() {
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

/// Realtime: commands arrive on ETM events only, each the controller's v of its step.
#[test]
fn a_realtime_run_serves_its_events_live() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let realtime = ["--mode", "realtime", "--foxglove-rate", "1000"];
    let run = live_run("fox-realtime", &out, "1500", &realtime);
    let (mut ws, channels) = connect(run.addr);
    let subs = subscribe(&mut ws, &channels, &["/command", "/telemetry/plant"]);
    let got = read_until_closed(&mut ws, &subs);
    let stdout = run.finish();
    assert!(stdout.contains("foxglove: 1 clients"), "{stdout}");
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
}

#[test]
fn misbehaving_clients_get_error_statuses_and_the_run_goes_on() {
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
            cpsloop::record::topics::ALL.contains(&topic),
            "{path}: no topic {topic}"
        );
        if field.is_empty() {
            continue;
        }
        let field = field.split('[').next().unwrap();
        let (_, schema) = cpsloop::record::schema::of(topic);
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
