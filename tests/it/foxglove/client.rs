//! The WebSocket client side of the `foxglove` module: a live run on a free loopback port, a
//! Foxglove client (tungstenite), and the run's trajectory.csv to check against.

use std::collections::BTreeMap;
use std::io::{BufRead, BufReader, Read};
use std::net::{SocketAddr, TcpStream};
use std::process::{Child, ChildStdout};
use std::time::Duration;

use cpsloop_foxglove::protocol::{decode_message_data, SUBPROTOCOL};
use serde_json::{json, Value};
use tungstenite::client::IntoClientRequest;
use tungstenite::http::HeaderValue;
use tungstenite::stream::MaybeTlsStream;
use tungstenite::{Message, WebSocket};

use crate::support::{spawn, LoopUnderTest};

pub type Ws = WebSocket<MaybeTlsStream<TcpStream>>;

/// A run serving a live view on a free loopback port, started once a client subscribed.
pub struct LiveRun {
    child: Child,
    stdout: BufReader<ChildStdout>,
    pub addr: SocketAddr,
    pub loop_id: String,
}

/// The options that serve the live view on a free loopback port once a client subscribed.
const SERVE: [&str; 4] = ["--foxglove", "0", "--foxglove-wait", "120"];

pub fn live_run(tag: &str, out: &std::path::Path, steps: &str, extra: &[&str]) -> LiveRun {
    let run = LoopUnderTest::new(tag)
        .args(["--steps", steps])
        .out(out)
        .args(extra)
        .args(SERVE)
        .spawn();
    serving(run.child, run.id)
}

/// `cpsloop ARGS… --foxglove 0 --foxglove-wait 120` of loop `loop_id`, once it printed the
/// address it serves.
pub fn live(args: &[&str], loop_id: String) -> LiveRun {
    let mut args = args.to_vec();
    args.extend(SERVE);
    serving(spawn(&args), loop_id)
}

/// `child` (serving the live view of loop `loop_id`), once it printed the address it serves.
fn serving(mut child: Child, loop_id: String) -> LiveRun {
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
        loop_id,
    }
}

impl LiveRun {
    /// Waits for the run to end; its stdout.
    pub fn finish(mut self) -> String {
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

/// The advertised channels by topic: (id, schema name, schema).
pub type Channels = BTreeMap<String, (u64, String, Value)>;

/// A client that offers the Foxglove subprotocol, and the channels it was advertised.
pub fn connect(addr: SocketAddr) -> (Ws, Channels) {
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
        let name = c["schemaName"].as_str().unwrap().to_string();
        let topic = c["topic"].as_str().unwrap().to_string();
        channels.insert(topic, (c["id"].as_u64().unwrap(), name, schema));
    }
    (ws, channels)
}

/// The next text message, as JSON.
pub fn next_json(ws: &mut Ws) -> Value {
    loop {
        if let Message::Text(t) = ws.read().expect("a message") {
            return serde_json::from_str(&t).expect("JSON text");
        }
    }
}

/// Subscribes to `topics` with subscription ids 100, 101, …; the topic of each id.
pub fn subscribe(ws: &mut Ws, channels: &Channels, topics: &[&str]) -> BTreeMap<u32, String> {
    let subs: Vec<Value> = (100..)
        .zip(topics)
        .map(|(id, t)| json!({"id": id, "channelId": channels[*t].0}))
        .collect();
    let msg = json!({"op": "subscribe", "subscriptions": subs});
    ws.send(Message::text(msg.to_string())).unwrap();
    (100..).zip(topics.iter().map(|t| t.to_string())).collect()
}

/// Every message data frame until the server closes: (topic, timestamp, JSON).
pub fn read_until_closed(ws: &mut Ws, subs: &BTreeMap<u32, String>) -> Vec<(String, u64, Value)> {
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
pub fn trajectory(dir: &std::path::Path) -> BTreeMap<u64, BTreeMap<String, String>> {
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

pub fn same_bits(json: &Value, csv: &str) -> bool {
    json.as_f64().unwrap().to_bits() == csv.parse::<f64>().unwrap().to_bits()
}
