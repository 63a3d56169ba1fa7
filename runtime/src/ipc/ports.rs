//! Send and receive ports of one channel: a publish-subscribe service plus, for the `event`
//! strategy, an event service of the same name (notify after send, drain on wake-up). The event
//! services use the futex back-end of [`futex_event`] (a service type of their own, so each
//! port with events has a second node, of that type, with the same name as its data node).

mod delivery;
pub mod futex_event;
mod rx;
mod tx;

use std::fmt::Debug;

use anyhow::{Context, Result};
use cpsloop_common::naming::{service_name, Channel};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::event::PortFactory as EventFactory;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use futex_event::FutexIpc;

use super::qos::{require_exact, MAX_NODES};
use super::roll_call::{Port, PortKind};
use super::Ipc;

pub use delivery::{Delivery, QueueFull};
pub use rx::Rx;
pub use tx::Tx;

/// Queue depth of the loop's data channels. Lockstep has one frame in flight; in realtime a
/// receiver that could not run for a while (a vCPU the host descheduled, a stall the wake-up
/// floor of `cpsloop rtcheck` shows too) finds every frame of up to a second at 1 kHz still
/// queued, and the trajectory keeps a row for each step instead of losing the overwritten ones.
pub const DATA_BUFFER: usize = 1024;
/// Queue depth of telemetry, in batches (512 × 16 = 8192 lockstep frames; the launcher drains
/// it; what a full queue does is the publisher's [`Delivery`]).
pub const TELEMETRY_BUFFER: usize = 512;
/// Subscribers a channel may have: its role, a recorder and two spare.
pub const MAX_SUBSCRIBERS: usize = 4;
/// Samples a subscriber may hold at once (ours take one at a time).
const BORROWED_SAMPLES: usize = 2;

fn is_telemetry(c: Channel) -> bool {
    matches!(
        c,
        Channel::TelemetryPlant | Channel::TelemetryAttacker | Channel::TelemetryController
    )
}

fn sname(loop_id: &str, c: Channel) -> Result<ServiceName> {
    let s = service_name(loop_id, c);
    ServiceName::new(&s).with_context(|| format!("service name {s:?}"))
}

/// Opens (or creates) the publish-subscribe service of `channel`; every process uses the same
/// QoS, and exactly one publisher is allowed (a second one is refused by iceoryx2).
pub fn open_pubsub<T: Debug + ZeroCopySend + Copy + 'static>(
    node: &Node<Ipc>,
    loop_id: &str,
    channel: Channel,
) -> Result<PubSubFactory<Ipc, T, ()>> {
    let (buffer, overflow) = if is_telemetry(channel) {
        (TELEMETRY_BUFFER, false)
    } else {
        (DATA_BUFFER, true)
    };
    let name = service_name(loop_id, channel);
    let service = node
        .service_builder(&sname(loop_id, channel)?)
        .publish_subscribe::<T>()
        .max_publishers(1)
        .max_subscribers(MAX_SUBSCRIBERS)
        .max_nodes(MAX_NODES)
        .history_size(0)
        .subscriber_max_buffer_size(buffer)
        .subscriber_max_borrowed_samples(BORROWED_SAMPLES)
        .enable_safe_overflow(overflow)
        .open_or_create()
        .with_context(|| format!("opening service {name}"))?;
    let c = service.static_config();
    require_exact(
        &name,
        &[
            ("max_publishers", 1, c.max_publishers()),
            ("max_subscribers", MAX_SUBSCRIBERS, c.max_subscribers()),
            ("max_nodes", MAX_NODES, c.max_nodes()),
            ("history_size", 0, c.history_size()),
            (
                "subscriber_max_buffer_size",
                buffer,
                c.subscriber_max_buffer_size(),
            ),
            (
                "subscriber_max_borrowed_samples",
                BORROWED_SAMPLES,
                c.subscriber_max_borrowed_samples(),
            ),
            (
                "enable_safe_overflow",
                usize::from(overflow),
                usize::from(c.has_safe_overflow()),
            ),
        ],
    )?;
    Ok(service)
}

/// The event service of a data channel with its own node (see the module's documentation).
struct Events {
    service: EventFactory<FutexIpc>,
    _node: Node<FutexIpc>,
}

/// The node of `node`'s event ports: the same name, the futex event service type.
fn event_node(node: &Node<Ipc>) -> Result<Node<FutexIpc>> {
    NodeBuilder::new()
        .name(node.name())
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<FutexIpc>()
        .with_context(|| format!("creating the event node of {:?}", node.name().as_str()))
}

fn open_event(node: &Node<Ipc>, loop_id: &str, channel: Channel) -> Result<Events> {
    let name = service_name(loop_id, channel);
    let node = event_node(node)?;
    let service = node
        .service_builder(&sname(loop_id, channel)?)
        .event()
        .max_notifiers(1)
        .max_listeners(MAX_SUBSCRIBERS)
        .max_nodes(MAX_NODES)
        .open_or_create()
        .with_context(|| format!("opening event service {name}"))?;
    let c = service.static_config();
    require_exact(
        &format!("{name} (event)"),
        &[
            ("max_notifiers", 1, c.max_notifiers()),
            ("max_listeners", MAX_SUBSCRIBERS, c.max_listeners()),
            ("max_nodes", MAX_NODES, c.max_nodes()),
        ],
    )?;
    Ok(Events {
        service,
        _node: node,
    })
}

/// The publishers and subscribers of a channel's service, with their nodes.
fn ports_of<T: Debug + ZeroCopySend + Copy + 'static>(
    service: &PubSubFactory<Ipc, T, ()>,
    channel: Channel,
) -> Vec<Port> {
    let mut ports = Vec::new();
    let config = service.dynamic_config();
    config.list_publishers(|p| {
        ports.push(Port {
            channel,
            kind: PortKind::Publisher,
            node: p.node_id.value(),
        });
        CallbackProgression::Continue
    });
    config.list_subscribers(|p| {
        ports.push(Port {
            channel,
            kind: PortKind::Subscriber,
            node: p.node_id.value(),
        });
        CallbackProgression::Continue
    });
    ports
}
