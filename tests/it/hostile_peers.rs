//! Hostile peers on a loop's Zenoh network: a rogue session (this test process, with the
//! `zenoh` crate directly and no liveliness token, as any foreign program would) joins at the
//! attacker's endpoint, listens to the four data channels, and puts on each of them, all
//! through the run: forged frames (right layout and length, plausible sequence numbers,
//! values the loop never computes, a tag of zeros), frames sealed with another key, genuine
//! frames it captured sent again (the newest: replayed; the first: an old sequence number),
//! and malformed messages (empty, 3 bytes, an unsealed frame, one byte too many, a sensor
//! frame with n = 1000). The loop must finish as without it: lockstep with `sim`'s
//! trajectory, realtime without any forged value in its trajectory, and summary.json counts
//! what each receiver dropped. Roles started by hand need a key: without one, or with a key
//! file others may read, they refuse to start.

use std::collections::HashMap;
use std::path::Path;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::time::Duration;

use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_common::naming::{service_name, Channel};
use cpsloop_runtime::transport::auth::{ChannelMac, FrameKey, SEAL_LEN};
use cpsloop_runtime::transport::opts::DATA_CHANNELS;
use cpsloop_runtime::transport::wire::WireFrame;
use zenoh::Wait;

use crate::support::*;

/// The command and actuator value every forged frame carries (what the outside tester's
/// rogue sent); the loop never computes it.
const FORGED_V: f64 = 8.46;
/// The ϱ_u of forged actuator frames.
const FORGED_RHO: f64 = 4.25;
/// The state every forged sensor frame carries.
const FORGED_X: f64 = 7.75;

fn free_endpoint() -> String {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    format!("tcp/127.0.0.1:{port}")
}

/// The first and the newest message seen on each data channel (by its name).
type Seen = Arc<Mutex<HashMap<&'static str, (Vec<u8>, Vec<u8>)>>>;

/// A foreign Zenoh session on the loop: it keeps the first and the newest message it sees
/// on each data channel.
struct Rogue {
    session: zenoh::Session,
    loop_id: String,
    seen: Seen,
    _subs: Vec<zenoh::pubsub::Subscriber<()>>,
}

impl Rogue {
    fn join(endpoint: &str, loop_id: &str) -> Self {
        let mut c = zenoh::Config::default();
        c.insert_json5("scouting/multicast/enabled", "false")
            .expect("config");
        c.insert_json5("connect/endpoints", &format!("[\"{endpoint}\"]"))
            .expect("config");
        let session = zenoh::open(c).wait().expect("a rogue session");
        let seen: Seen = Arc::new(Mutex::new(HashMap::new()));
        let subs = DATA_CHANNELS
            .iter()
            .map(|&ch| {
                let seen = seen.clone();
                session
                    .declare_subscriber(service_name(loop_id, ch))
                    .callback(move |s: zenoh::sample::Sample| {
                        let b = s.payload().to_bytes().into_owned();
                        let mut seen = seen.lock().unwrap_or_else(|e| e.into_inner());
                        seen.entry(ch.suffix())
                            .and_modify(|(_, newest)| *newest = b.clone())
                            .or_insert_with(|| (b.clone(), b));
                    })
                    .wait()
                    .expect("a rogue subscriber")
            })
            .collect();
        Self {
            session,
            loop_id: loop_id.to_string(),
            seen,
            _subs: subs,
        }
    }

    fn put(&self, ch: Channel, bytes: Vec<u8>) {
        // A put may fail while the loop's sessions close at the end: nothing to check then.
        let _ = self
            .session
            .put(service_name(&self.loop_id, ch), bytes)
            .wait();
    }

    /// The first and newest genuine messages seen on `ch`.
    fn captured(&self, ch: Channel) -> Option<(Vec<u8>, Vec<u8>)> {
        self.seen
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .get(ch.suffix())
            .cloned()
    }

    /// One of each hostile message on every data channel.
    fn attack_once(&self) {
        for ch in DATA_CHANNELS {
            let captured = self.captured(ch);
            let next = captured
                .as_ref()
                .map_or(0, |(_, newest)| frame_seq(ch, newest) + 1);
            let (frame, len) = forged_frame(ch, next);
            let mut zero_tag = frame.clone();
            zero_tag.extend_from_slice(&u64::MAX.to_le_bytes());
            zero_tag.extend_from_slice(&[0; 16]);
            let mut wrong_key = frame.clone();
            ChannelMac::new(&FrameKey::derive(b"not this run's key"), &self.loop_id, ch)
                .seal(&mut wrong_key, u64::MAX - 1);
            let mut too_long = zero_tag.clone();
            too_long.push(0);
            let mut msgs = vec![
                zero_tag,
                wrong_key,
                too_long,
                Vec::new(),
                vec![1, 2, 3],
                frame,
            ];
            if matches!(ch, Channel::SensorTrue | Channel::SensorAttacked) {
                let mut big = SensorFrame {
                    seq: next,
                    step: next,
                    n: 1000,
                    ..Default::default()
                };
                big.x = [FORGED_X; cpsloop_common::frames::MAX_ORDER];
                let mut b = Vec::new();
                big.encode(&mut b);
                b.resize(len + SEAL_LEN, 0);
                msgs.push(b);
            }
            if let Some((first, newest)) = captured {
                msgs.push(newest);
                msgs.push(first);
            }
            for m in msgs {
                self.put(ch, m);
            }
        }
    }
}

/// The frame sequence number of a captured (sealed) message on `ch`.
fn frame_seq(ch: Channel, sealed: &[u8]) -> u64 {
    let head = |len: usize| sealed.get(..len).unwrap_or_default();
    match ch {
        Channel::SensorTrue | Channel::SensorAttacked => {
            SensorFrame::decode(head(SensorFrame::LEN)).map_or(0, |f| f.seq)
        }
        Channel::Command => CommandFrame::decode(head(CommandFrame::LEN)).map_or(0, |f| f.seq),
        _ => ActuatorFrame::decode(head(ActuatorFrame::LEN)).map_or(0, |f| f.seq),
    }
}

/// A well-formed frame of `ch`'s type with sequence number `seq` and the forged values, and
/// its length.
fn forged_frame(ch: Channel, seq: u64) -> (Vec<u8>, usize) {
    let mut b = Vec::new();
    match ch {
        Channel::SensorTrue | Channel::SensorAttacked => {
            let mut f = SensorFrame {
                seq,
                step: seq,
                n: 2,
                ..Default::default()
            };
            f.x[..2].fill(FORGED_X);
            f.encode(&mut b);
        }
        Channel::Command => CommandFrame {
            seq,
            step: seq,
            v: FORGED_V,
            event: 1,
            ..Default::default()
        }
        .encode(&mut b),
        _ => ActuatorFrame {
            seq,
            step: seq,
            v: FORGED_V,
            rho_u: FORGED_RHO,
            event: 1,
            ..Default::default()
        }
        .encode(&mut b),
    }
    let len = b.len();
    (b, len)
}

/// Runs `loop_` (over Zenoh, the attacker listening at `endpoint`) with a rogue attacking
/// it from the first step to the end.
fn under_attack(loop_: LoopUnderTest, endpoint: &str) -> Finished {
    let run = loop_
        .args(["--zenoh-listen", endpoint])
        .spawn()
        .wait_stepping();
    let rogue = Rogue::join(endpoint, &run.id);
    let stop = Arc::new(AtomicBool::new(false));
    let attacker = {
        let stop = stop.clone();
        std::thread::spawn(move || {
            while !stop.load(Ordering::Relaxed) {
                rogue.attack_once();
                std::thread::sleep(Duration::from_millis(5));
            }
        })
    };
    let out = run.wait();
    stop.store(true, Ordering::Relaxed);
    attacker.join().expect("the rogue's thread");
    out
}

/// Every channel's receiver dropped something, and nothing was rejected as out of bounds
/// (no forged value reached a role's computation).
fn assert_dropped_on_every_channel(s: &serde_json::Value) {
    let forged = &s["forged_frames"];
    for ch in DATA_CHANNELS {
        let n = forged[ch.suffix()].as_u64();
        assert!(n.is_some_and(|n| n > 0), "{}: {forged}", ch.suffix());
    }
    assert_eq!(s["rejected_frames"], 0, "{s}");
}

/// The trajectory's values in the columns `cols`.
fn column_values(dir: &Path, cols: &[&str]) -> Vec<f64> {
    let text = std::fs::read_to_string(dir.join("trajectory.csv")).expect("trajectory.csv");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let idx: Vec<usize> = cols
        .iter()
        .map(|c| header.iter().position(|h| h == c).expect("a column"))
        .collect();
    lines
        .flat_map(|l| {
            let fields: Vec<&str> = l.split(',').collect();
            idx.iter()
                .map(|&i| fields[i].parse::<f64>().expect("a number"))
                .collect::<Vec<_>>()
        })
        .collect()
}

#[test]
fn a_rogue_on_every_channel_leaves_a_lockstep_loop_equal_to_sim() {
    let _alone = alone_on_the_machine();
    let endpoint = free_endpoint();
    let steps = ["--steps", "3000"];
    let run = under_attack(
        LoopUnderTest::new("hostile-lockstep")
            .args(["--transport", "zenoh"])
            .args(steps),
        &endpoint,
    );
    assert!(run.success(), "run failed: {}", run.stderr());
    let s = run.summary();
    assert_eq!(s["complete"], true, "{s}");
    let sim_dir = tempfile::tempdir().unwrap();
    let out = cpsloop(
        &[
            &["sim", "--out", sim_dir.path().to_str().unwrap()],
            &steps[..],
        ]
        .concat(),
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(s["trajectory_sha256"].is_string(), "{s}");
    assert_eq!(
        s["trajectory_sha256"],
        summary(sim_dir.path())["trajectory_sha256"]
    );
    assert_dropped_on_every_channel(&s);
    assert!(
        run.stdout()
            .contains("dropped as forged, replayed or malformed"),
        "the console says so: {}",
        run.stdout()
    );
}

#[test]
fn a_rogue_on_every_channel_never_reaches_a_realtime_loop() {
    let _alone = alone_on_the_machine();
    let endpoint = free_endpoint();
    let run = under_attack(
        LoopUnderTest::new("hostile-realtime")
            .args(["--transport", "zenoh"])
            .mode_realtime()
            .steps(3000),
        &endpoint,
    );
    assert!(run.success(), "run failed: {}", run.stderr());
    let s = run.summary();
    assert_eq!(s["complete"], true, "{s}");
    assert_dropped_on_every_channel(&s);
    let applied = column_values(run.out(), &["v", "rho_u", "nu"]);
    assert!(!applied.is_empty());
    assert!(
        !applied.iter().any(|&v| v == FORGED_V || v == FORGED_RHO),
        "a forged command or actuator value reached the loop"
    );
    let states = column_values(run.out(), &["x1", "x2", "xa1", "xa2", "z1", "z2"]);
    assert!(
        !states.contains(&FORGED_X),
        "a forged state reached the loop"
    );
}

/// A role by hand with `args` (its stderr), which must fail.
fn role_refused(args: &[&str]) -> String {
    let out = cpsloop(args);
    assert!(!out.status.success(), "a role started: {out:?}");
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn a_network_role_without_a_key_or_with_an_open_key_file_refuses_to_start() {
    let _shared = sharing_the_machine();
    let id = loop_id("hostile-nokey");
    let e = role_refused(&["controller", "--loop", &id, "--transport", "zenoh"]);
    assert!(
        e.contains("needs a frame key") && e.contains("cpsloop keygen"),
        "{e}"
    );
    let dir = tempfile::tempdir().unwrap();
    let key = dir.path().join("loop.key");
    let key_s = key.to_str().unwrap();
    ok(&cpsloop(&["keygen", key_s]));
    let again = cpsloop(&["keygen", key_s]);
    assert!(!again.status.success());
    let e = String::from_utf8_lossy(&again.stderr);
    assert!(e.contains("refusing to overwrite"), "{e}");
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o644)).unwrap();
    let e = role_refused(&[
        "controller",
        "--loop",
        &id,
        "--transport",
        "zenoh",
        "--key-file",
        key_s,
    ]);
    assert!(e.contains("must be 0600"), "{e}");
    let lines: Vec<&str> = e.lines().filter(|l| l.contains("0600")).collect();
    assert_eq!(lines.len(), 1, "one line: {e}");
}

#[test]
fn run_hands_its_key_file_to_the_roles_and_refuses_an_open_one_before_they_start() {
    let _alone = alone_on_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let key = dir.path().join("run.key");
    let key_s = key.to_str().unwrap();
    ok(&cpsloop(&["keygen", key_s]));
    let run = LoopUnderTest::new("hostile-keyfile")
        .args(["--transport", "zenoh", "--key-file", key_s])
        .steps(300)
        .run();
    assert!(run.success(), "run failed: {}", run.stderr());
    assert_eq!(run.summary()["complete"], true);
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&key, std::fs::Permissions::from_mode(0o604)).unwrap();
    let out_dir = dir.path().join("refused");
    let out = cpsloop(&[
        "run",
        "--loop",
        &loop_id("hostile-keyfile-open"),
        "--out",
        out_dir.to_str().unwrap(),
        "--transport",
        "zenoh",
        "--key-file",
        key_s,
        "--steps",
        "300",
    ]);
    assert!(!out.status.success());
    let e = String::from_utf8_lossy(&out.stderr);
    assert!(e.contains("mode 604") && e.contains("must be 0600"), "{e}");
    assert!(!out_dir.exists(), "refused before the run made its folder");
}
