//! One hop of the loop in one process: send a `SensorFrame` and receive it, through the
//! project's wrappers (`ipc::Tx`/`Rx`, and the runner's `FrameTx`/`FrameRx` over them) against
//! raw iceoryx2 publish-subscribe of the same frame type on a service with the same QoS, so
//! that what our own code adds per hop shows up as a number. And the event wake-up a hop pays
//! with `--wait event`, notify then a wait that finds the notification: iceoryx2's default
//! event back-end (a Unix datagram) against the futex back-end the ports use.
//!
//! Nothing blocks: the frame (or notification) is always there when the receiver looks, so
//! this is the CPU cost of the calls, not a wake-up across processes (`cpsloop bench` measures
//! that).

use std::time::Duration;

use cpsloop_common::frames::SensorFrame;
use cpsloop_common::naming::Channel;
use cpsloop_runtime::ipc::ports::futex_event::FutexIpc;
use cpsloop_runtime::ipc::ports::open_pubsub;
use cpsloop_runtime::ipc::{create_node, Ipc, Rx, Tx};
use cpsloop_runtime::transport::{FrameRx, FrameTx};
use criterion::{black_box, criterion_group, criterion_main, Criterion};
use iceoryx2::prelude::*;

fn loop_id(what: &str) -> String {
    format!("hopbench-{}-{what}", std::process::id())
}

fn frame() -> SensorFrame {
    let mut f = SensorFrame {
        seq: 1,
        n: 2,
        ..Default::default()
    };
    f.x[0] = 0.5;
    f
}

fn pubsub(c: &mut Criterion) {
    let mut g = c.benchmark_group("hop send+receive SensorFrame");
    let f = frame();

    let id = loop_id("raw");
    let node = create_node(&id, "bench", None).expect("node");
    let service = open_pubsub::<SensorFrame>(&node, &id, Channel::SensorTrue).expect("service");
    let publisher = service.publisher_builder().create().expect("publisher");
    let subscriber = service.subscriber_builder().create().expect("subscriber");
    g.bench_function(
        "raw iceoryx2 (loan_uninit, write_payload, send; receive)",
        |b| {
            b.iter(|| {
                let s = publisher.loan_uninit().expect("loan");
                s.write_payload(black_box(f)).send().expect("send");
                let r = subscriber.receive().expect("receive").expect("a sample");
                black_box(*r)
            })
        },
    );

    let id = loop_id("ports");
    let node = create_node(&id, "bench", None).expect("node");
    let tx = Tx::<SensorFrame>::new(&node, &id, Channel::SensorTrue, false).expect("tx");
    let rx = Rx::<SensorFrame>::new(&node, &id, Channel::SensorTrue, false).expect("rx");
    g.bench_function("ipc::Tx::send + ipc::Rx::try_recv", |b| {
        b.iter(|| {
            tx.send(black_box(f)).expect("send");
            black_box(rx.try_recv().expect("receive").expect("a frame"))
        })
    });
    g.bench_function("transport FrameTx::send + FrameRx::try_recv", |b| {
        b.iter(|| {
            FrameTx::send(&tx, black_box(&f)).expect("send");
            black_box(FrameRx::try_recv(&rx).expect("receive").expect("a frame"))
        })
    });

    let id = loop_id("events");
    let node = create_node(&id, "bench", None).expect("node");
    let tx = Tx::<SensorFrame>::new(&node, &id, Channel::SensorTrue, true).expect("tx");
    let rx = Rx::<SensorFrame>::new(&node, &id, Channel::SensorTrue, true).expect("rx");
    g.bench_function(
        "ipc::Tx::send with notify + FrameRx::block + try_recv",
        |b| {
            b.iter(|| {
                tx.send(black_box(f)).expect("send");
                FrameRx::block(&rx, Duration::from_millis(10)).expect("block");
                black_box(rx.try_recv().expect("receive").expect("a frame"))
            })
        },
    );
    g.finish();
}

/// notify + a wait that finds it, on a node of service type S.
fn event_case<S: iceoryx2::service::Service>(c: &mut Criterion, name: &str, what: &str) {
    let node = NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<S>()
        .expect("node");
    let sname = ServiceName::new(&loop_id(what)).expect("service name");
    let ev = node
        .service_builder(&sname)
        .event()
        .open_or_create()
        .expect("event service");
    let notifier = ev.notifier_builder().create().expect("notifier");
    let listener = ev.listener_builder().create().expect("listener");
    c.bench_function(name, |b| {
        b.iter(|| {
            notifier.notify().expect("notify");
            listener
                .timed_wait(
                    |e| {
                        black_box(e);
                    },
                    Duration::from_millis(10),
                )
                .expect("wait")
        })
    });
}

fn events(c: &mut Criterion) {
    event_case::<Ipc>(
        c,
        "event notify+timed_wait: iceoryx2 default (Unix datagram)",
        "ev-default",
    );
    event_case::<FutexIpc>(c, "event notify+timed_wait: futex back-end", "ev-futex");
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .sample_size(30)
        .measurement_time(Duration::from_secs(2))
        .warm_up_time(Duration::from_millis(500));
    targets = pubsub, events
}
criterion_main!(benches);
