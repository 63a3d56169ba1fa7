//! The Zenoh transport between two sessions of this process on loopback.

use std::time::{Duration, Instant};

use cpsloop_common::frames::CommandFrame;
use cpsloop_common::naming::Channel;

use super::auth::FrameKey;
use super::opts::{TransportKind, TransportOpts};
use super::zenoh::ZenohLoop;
use super::{FrameRx, FrameTx};

fn opts(listen: Option<&str>, connect: Option<&str>) -> TransportOpts {
    TransportOpts {
        kind: TransportKind::Zenoh,
        listen: listen.into_iter().map(String::from).collect(),
        connect: connect.into_iter().map(String::from).collect(),
        ..Default::default()
    }
}

fn until(mut cond: impl FnMut() -> bool) -> bool {
    let end = Instant::now() + Duration::from_secs(20);
    while Instant::now() < end {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    false
}

#[test]
fn frames_cross_sessions_in_order_and_a_second_publisher_is_refused() {
    let port = std::net::TcpListener::bind("127.0.0.1:0")
        .and_then(|l| l.local_addr())
        .expect("a free port")
        .port();
    let hub = format!("tcp/127.0.0.1:{port}");
    let id = format!("zt{}", std::process::id());
    let attacker = ZenohLoop::open(&opts(Some(&hub), None), &id, "attacker").expect("open");
    let controller = ZenohLoop::open(&opts(None, Some(&hub)), &id, "controller").expect("open");
    let key = FrameKey::derive(b"zenoh test");
    let rx = attacker
        .subscriber::<CommandFrame>(Channel::Command, &key)
        .expect("sub");
    let tx = controller
        .publisher::<CommandFrame>(Channel::Command, &key)
        .expect("pub");
    assert!(until(|| tx.subscribers() == 1 && rx.publishers() == 1));
    assert!(until(|| attacker.peers().alive("controller") == 1));
    for seq in 0..3 {
        let f = CommandFrame {
            seq,
            v: seq as f64 * 0.5,
            ..Default::default()
        };
        tx.send(&f).expect("send");
    }
    let mut got = Vec::new();
    while got.len() < 3 {
        assert!(rx.block(Duration::from_secs(20)).expect("block"));
        assert!(rx.has_pending().expect("peek"), "a frame within the wait");
        got.extend(rx.try_recv().expect("recv").map(|f| (f.seq, f.v)));
    }
    assert_eq!(got, [(0, 0.0), (1, 0.5), (2, 1.0)]);
    let intruder = ZenohLoop::open(&opts(None, Some(&hub)), &id, "controller").expect("open");
    let _second = intruder
        .publisher::<CommandFrame>(Channel::Command, &key)
        .expect("pub");
    assert!(until(|| attacker.check_unique_publishers().is_err()));
    let e = rx.try_recv().expect_err("frames refused").to_string();
    assert!(
        e.contains(&format!("two publishers on cpsloop/{id}/command")),
        "{e}"
    );
    drop(controller);
    assert!(
        until(|| attacker.peers().alive("controller") == 1),
        "one left"
    );
}
