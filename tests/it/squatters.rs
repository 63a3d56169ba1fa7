//! Hostile local processes: a squatter that holds a port on one of a loop's services before
//! the loop starts, or created a service with other settings, stops the run before the plant
//! takes a step. The rogue is this test process itself, built from cpsloop's own frame types.

use std::path::Path;

use crate::support::*;
use cpsloop_common::frames::{
    ActuatorFrame, AttackerTelemetryBatch, CommandFrame, ControllerTelemetryBatch,
    PlantTelemetryBatch, ProfileRequest, ProfileResponse, SensorFrame,
};
use cpsloop_common::naming::{service_name, Channel};
use cpsloop_runtime::ipc::ports::DATA_BUFFER;
use cpsloop_runtime::ipc::{Rx, Tx};
use iceoryx2::prelude::*;

/// A node outside every loop's name prefix (so the launcher does not refuse the loop id).
fn rogue_node(name: &str) -> Node<ipc::Service> {
    NodeBuilder::new()
        .name(&NodeName::new(name).unwrap())
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .unwrap()
}

/// A port of the rogue on `channel` (a publisher or a subscriber, with cpsloop's own QoS),
/// held as long as the value lives.
fn hold(
    node: &Node<ipc::Service>,
    id: &str,
    c: Channel,
    publisher: bool,
) -> Box<dyn std::any::Any> {
    fn port<T: std::fmt::Debug + ZeroCopySend + Copy + 'static>(
        node: &Node<ipc::Service>,
        id: &str,
        c: Channel,
        publisher: bool,
    ) -> Box<dyn std::any::Any> {
        if publisher {
            Box::new(Tx::<T>::new(node, id, c, false).unwrap())
        } else {
            Box::new(Rx::<T>::new(node, id, c, false).unwrap())
        }
    }
    match c {
        Channel::SensorTrue | Channel::SensorAttacked => {
            port::<SensorFrame>(node, id, c, publisher)
        }
        Channel::Command => port::<CommandFrame>(node, id, c, publisher),
        Channel::Actuator => port::<ActuatorFrame>(node, id, c, publisher),
        Channel::TelemetryPlant => port::<PlantTelemetryBatch>(node, id, c, publisher),
        Channel::TelemetryAttacker => port::<AttackerTelemetryBatch>(node, id, c, publisher),
        Channel::TelemetryController => port::<ControllerTelemetryBatch>(node, id, c, publisher),
    }
}

/// Runs the short lockstep loop `run` into `dir` and returns (exit ok, summary.failure,
/// stderr).
fn run_loop(run: LoopUnderTest, dir: &Path) -> (bool, String, String) {
    let id = run.id().to_string();
    let out = run
        .args(["--steps", "2000", "--timeout", "3"])
        .out(dir)
        .run()
        .output;
    let stderr = String::from_utf8_lossy(&out.stderr).to_string();
    // A launcher that is refused a service of its own (telemetry) stops before it starts any
    // role, and writes nothing.
    if !dir.join("summary.json").exists() {
        assert!(!dir.join("trajectory.csv").exists());
        return (out.status.success(), String::new(), stderr);
    }
    let s = summary(dir);
    assert_eq!(
        s["steps_run"], 0,
        "the plant took a step with a squatter on loop {id}: {s}"
    );
    let rows = std::fs::read_to_string(dir.join("trajectory.csv"))
        .map(|t| t.lines().count())
        .unwrap_or(0);
    assert!(rows <= 1, "{rows} lines in trajectory.csv");
    (
        out.status.success(),
        s["failure"].as_str().unwrap_or_default().to_string(),
        stderr,
    )
}

#[test]
fn a_squatter_on_any_channel_stops_the_run_before_the_plant_steps() {
    let _machine = sharing_the_machine();
    for (i, c) in Channel::ALL.into_iter().enumerate() {
        for publisher in [true, false] {
            let run = LoopUnderTest::new(&format!("squat-{i}{}", u8::from(publisher)));
            let id = run.id().to_string();
            let node = rogue_node(&format!("squatter-{id}"));
            let held = hold(&node, &id, c, publisher);
            let dir = tempfile::tempdir().unwrap();
            let (ok, failure, stderr) = run_loop(run, dir.path());
            let side = if publisher { "publisher" } else { "subscriber" };
            assert!(!ok, "{side} squatter on {c:?}: the run succeeded");
            let named = failure.contains("another process already publishes there")
                || failure.contains(&format!(
                    "the {side} on {} belongs to node `squatter-{id}`",
                    service_name(&id, c)
                ));
            assert!(named, "{side} squatter on {c:?}: {failure}\n{stderr}");
            drop(held);
            drop(node);
            assert!(loop_leftovers(&id).is_empty(), "{:?}", loop_leftovers(&id));
        }
    }
}

#[test]
fn an_impersonator_without_the_run_token_is_refused() {
    let _machine = sharing_the_machine();
    // Named like the loop's attacker would be by hand, but the launched loop's roles carry
    // their launcher's token: the plant refuses it before step 0.
    let run = LoopUnderTest::new("squat-impersonator");
    let id = run.id().to_string();
    let node = rogue_node(&format!("cpsloop-x/{id}/attacker"));
    let _actuator = hold(&node, &id, Channel::Actuator, true);
    let _sensor = hold(&node, &id, Channel::SensorTrue, false);
    let dir = tempfile::tempdir().unwrap();
    let (ok, failure, stderr) = run_loop(run, dir.path());
    assert!(!ok);
    assert!(
        failure.contains("another process already publishes there")
            || failure.contains("refusing to start"),
        "{failure}\n{stderr}"
    );
}

/// Creates a publish-subscribe service of `T` on `channel` with buffer `buffer` and
/// `subscribers` subscribers, and returns it (it lives as long as the value).
fn odd_service<T: std::fmt::Debug + ZeroCopySend + Copy + 'static>(
    node: &Node<ipc::Service>,
    id: &str,
    channel: Channel,
    buffer: usize,
    subscribers: usize,
    history: usize,
) -> Box<dyn std::any::Any> {
    let name = ServiceName::new(&service_name(id, channel)).unwrap();
    Box::new(
        node.service_builder(&name)
            .publish_subscribe::<T>()
            .max_publishers(1)
            .max_subscribers(subscribers)
            .history_size(history)
            .subscriber_max_buffer_size(buffer)
            .enable_safe_overflow(!matches!(
                channel,
                Channel::TelemetryPlant | Channel::TelemetryAttacker | Channel::TelemetryController
            ))
            .create()
            .unwrap(),
    )
}

#[test]
fn services_with_other_settings_are_refused_naming_the_setting() {
    let _machine = sharing_the_machine();
    let cases: [(&str, Channel, usize, usize, usize, &str); 3] = [
        // A deeper queue than the loop's (a shallower one iceoryx2 itself refuses to open).
        (
            "buf",
            Channel::Actuator,
            2048,
            4,
            0,
            "subscriber_max_buffer_size = 2048 (cpsloop uses 1024)",
        ),
        (
            "subs",
            Channel::SensorTrue,
            DATA_BUFFER,
            64,
            16,
            "max_subscribers = 64 (cpsloop uses 4)",
        ),
        (
            "tel",
            Channel::TelemetryPlant,
            200_000,
            16,
            0,
            "subscriber_max_buffer_size = 200000 (cpsloop uses 512)",
        ),
    ];
    for (tag, channel, buffer, subs, history, setting) in cases {
        let run = LoopUnderTest::new(&format!("squat-qos-{tag}"));
        let id = run.id().to_string();
        let node = rogue_node(&format!("qos-{id}"));
        let service = match channel {
            Channel::Actuator => {
                odd_service::<ActuatorFrame>(&node, &id, channel, buffer, subs, history)
            }
            Channel::SensorTrue => {
                odd_service::<SensorFrame>(&node, &id, channel, buffer, subs, history)
            }
            _ => odd_service::<PlantTelemetryBatch>(&node, &id, channel, buffer, subs, history),
        };
        let dir = tempfile::tempdir().unwrap();
        let (ok, failure, stderr) = run_loop(run, dir.path());
        assert!(!ok);
        let want = format!(
            "service {} was created by another process with other settings",
            service_name(&id, channel)
        );
        assert!(
            failure.contains(setting) || stderr.contains(setting),
            "{tag}: want {setting:?} in {failure}\n{stderr}"
        );
        assert!(
            failure.contains(&want) || stderr.contains(&want),
            "{tag}: want {want:?} in {failure}\n{stderr}"
        );
        drop(service);
    }
}

#[test]
fn a_swap_server_with_room_for_two_is_refused() {
    let _machine = sharing_the_machine();
    let run = LoopUnderTest::new("squat-qos-srv");
    let id = run.id().to_string();
    let node = rogue_node(&format!("qos-{id}"));
    let name = ServiceName::new(&format!("cpsloop/{id}/control/profile")).unwrap();
    let _service = node
        .service_builder(&name)
        .request_response::<ProfileRequest, ProfileResponse>()
        .max_servers(2)
        .create()
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let (ok, failure, stderr) = run_loop(run, dir.path());
    assert!(!ok);
    let want = "max_servers = 2 (cpsloop uses 1)";
    assert!(
        failure.contains(want) || stderr.contains(want),
        "{failure}\n{stderr}"
    );
}
