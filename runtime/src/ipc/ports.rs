//! Send and receive ports of one channel: a publish-subscribe service plus, for the `event`
//! strategy, an event service of the same name (notify after send, drain on wake-up). The event
//! services use the futex back-end of [`futex_event`] (a service type of their own, so each
//! port with events has a second node, of that type, with the same name as its data node).

pub mod futex_event;

use std::collections::HashSet;
use std::fmt::Debug;
use std::sync::{Arc, Mutex};
use std::time::Duration;

use anyhow::{anyhow, Context, Result};
use cpsloop_common::naming::{service_name, Channel};
use iceoryx2::port::backpressure_strategy::BackpressureStrategy;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::port::{BackpressureAction, BackpressureInfo};
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::event::PortFactory as EventFactory;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use futex_event::FutexIpc;

use super::qos::{require_exact, MAX_NODES};
use super::roll_call::{Port, PortKind};
use super::shutdown::Shutdown;
use super::Ipc;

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

/// What a telemetry publisher does when its subscriber's queue is full.
#[derive(Clone)]
pub enum Delivery {
    /// Drop the frame; the launcher reports the missing steps. Realtime: a stalled launcher
    /// must never hold up the plant's clock.
    Discard,
    /// Wait until the subscriber takes frames, at most `timeout` and only until shutdown is
    /// requested, then fail the send. Lockstep: every step is recorded or the run fails.
    Wait {
        timeout: Duration,
        shutdown: Shutdown,
    },
    /// Never wait: a frame the launcher's full queue cannot take fails the send with
    /// [`QueueFull`], and the sender keeps it to offer again after its next step
    /// ([`crate::transport::batch::BatchTx`]'s backlog). Realtime: a starved
    /// launcher neither holds up the plant's clock nor loses a row. Other subscribers (a
    /// recorder) are dropped to, as under [`Delivery::Wait`].
    Backlog,
    /// As [`Delivery::Wait`], for every subscriber: a replay of a recording
    /// (`replay FILE.mcap` without `--role`), which no loop waits on.
    WaitForAll {
        timeout: Duration,
        shutdown: Shutdown,
    },
}

/// Subscriber ports a [`Delivery::Wait`] publisher waits for: the launcher's. Any other
/// subscriber (a recorder, see README.md "Recording a running loop") is dropped to when its queue is full, so a
/// slow or stopped recorder never holds up the loop.
type Waited = Arc<Mutex<HashSet<u128>>>;

/// The publisher's answer to a full subscriber queue under [`Delivery::Wait`]. iceoryx2 calls
/// it only while the queue is full, so a role whose launcher keeps up never runs it.
fn wait_for_room(
    timeout: Duration,
    shutdown: Shutdown,
    waited: Option<Waited>,
) -> impl Fn(&BackpressureInfo) -> BackpressureAction + Send + 'static {
    move |info| {
        let launcher = waited.as_ref().is_none_or(|w| {
            w.lock()
                .map(|w| w.contains(&info.receiver_port_id))
                .unwrap_or(false)
        });
        if !launcher {
            BackpressureAction::DiscardData
        } else if shutdown.requested() || info.elapsed_time > timeout {
            BackpressureAction::DiscardDataAndFail
        } else {
            BackpressureAction::Retry
        }
    }
}

/// The answer of a [`Delivery::Backlog`] publisher to a full queue: the launcher's fails the
/// send at once (the frame is kept by the sender), any other subscriber's is dropped to.
fn fail_at_once(
    waited: Waited,
) -> impl Fn(&BackpressureInfo) -> BackpressureAction + Send + 'static {
    move |info| {
        let launcher = waited
            .lock()
            .map(|w| w.contains(&info.receiver_port_id))
            .unwrap_or(false);
        if launcher {
            BackpressureAction::DiscardDataAndFail
        } else {
            BackpressureAction::DiscardData
        }
    }
}

/// A [`Delivery::Backlog`] send the launcher's full queue could not take (the frame was not
/// delivered to it; the sender keeps it).
#[derive(Debug, thiserror::Error)]
#[error("the launcher's {0:?} queue is full")]
pub struct QueueFull(pub Channel);

/// Publisher side of a channel.
pub struct Tx<T: Debug + ZeroCopySend + Copy + 'static> {
    pub channel: Channel,
    service: PubSubFactory<Ipc, T, ()>,
    publisher: Publisher<Ipc, T, ()>,
    notifier: Option<Notifier<FutexIpc>>,
    _event: Option<Events>,
    delivery: Delivery,
    waited: Waited,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Tx<T> {
    /// A data channel publisher (it waits for room: the loop's frames are never dropped), or a
    /// telemetry publisher that drops on a full queue.
    pub fn new(node: &Node<Ipc>, loop_id: &str, channel: Channel, events: bool) -> Result<Self> {
        Self::build(node, loop_id, channel, events, Delivery::Discard)
    }

    /// A telemetry publisher with the given treatment of a full queue.
    pub fn telemetry(
        node: &Node<Ipc>,
        loop_id: &str,
        channel: Channel,
        delivery: Delivery,
    ) -> Result<Self> {
        Self::build(node, loop_id, channel, false, delivery)
    }

    fn build(
        node: &Node<Ipc>,
        loop_id: &str,
        channel: Channel,
        events: bool,
        delivery: Delivery,
    ) -> Result<Self> {
        let service = open_pubsub::<T>(node, loop_id, channel)?;
        let waited = Waited::default();
        let builder = service.publisher_builder();
        let builder = match (&delivery, is_telemetry(channel)) {
            (_, false) => builder.backpressure_strategy(BackpressureStrategy::RetryUntilDelivered),
            (Delivery::Discard, true) => {
                builder.backpressure_strategy(BackpressureStrategy::DiscardData)
            }
            (Delivery::Wait { timeout, shutdown }, true) => builder
                .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
                .set_backpressure_handler(wait_for_room(
                    *timeout,
                    shutdown.clone(),
                    Some(waited.clone()),
                )),
            (Delivery::Backlog, true) => builder
                .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
                .set_backpressure_handler(fail_at_once(waited.clone())),
            (Delivery::WaitForAll { timeout, shutdown }, true) => builder
                .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
                .set_backpressure_handler(wait_for_room(*timeout, shutdown.clone(), None)),
        };
        let publisher = builder.create().with_context(|| {
            format!(
                "publisher on {} (another process already publishes there)",
                service_name(loop_id, channel)
            )
        })?;
        let (event, notifier) = if events && !is_telemetry(channel) {
            let ev = open_event(node, loop_id, channel)?;
            let n = ev
                .service
                .notifier_builder()
                .create()
                .with_context(|| format!("notifier on {channel:?}"))?;
            (Some(ev), Some(n))
        } else {
            (None, None)
        };
        Ok(Self {
            channel,
            service,
            publisher,
            notifier,
            _event: event,
            delivery,
            waited,
        })
    }

    /// Sends one frame (copied into a loaned shared-memory sample), then notifies.
    pub fn send(&self, frame: T) -> Result<()> {
        self.publish(frame)?;
        if let Some(n) = &self.notifier {
            n.notify()
                .with_context(|| format!("notify on {:?}", self.channel))?;
        }
        Ok(())
    }

    /// Sends one frame without notifying: a receiver blocked on the channel's event takes it
    /// at its next look (the realtime plant, at its sample deadline).
    pub fn send_quiet(&self, frame: T) -> Result<()> {
        self.publish(frame)
    }

    fn publish(&self, frame: T) -> Result<()> {
        let sample = self
            .publisher
            .loan_uninit()
            .with_context(|| format!("loan on {:?}", self.channel))?;
        sample
            .write_payload(frame)
            .send()
            .map_err(|e| self.send_error(e))?;
        Ok(())
    }

    /// Why a send failed, in words: under [`Delivery::Wait`] a failed delivery means the
    /// subscriber's queue stayed full.
    fn send_error(&self, e: iceoryx2::port::SendError) -> anyhow::Error {
        match (&self.delivery, e) {
            (Delivery::Wait { shutdown, .. }, iceoryx2::port::SendError::UnableToDeliver)
                if shutdown.requested() =>
            {
                anyhow!(
                    "termination requested while the launcher's {:?} queue was full",
                    self.channel
                )
            }
            (Delivery::Wait { timeout, .. }, iceoryx2::port::SendError::UnableToDeliver) => {
                anyhow!(
                    "the launcher took no {:?} frame for {timeout:?} (lockstep telemetry is \
                     never dropped, so the role gives up)",
                    self.channel
                )
            }
            (Delivery::Backlog, iceoryx2::port::SendError::UnableToDeliver) => {
                anyhow::Error::new(QueueFull(self.channel))
            }
            (_, e) => anyhow::Error::new(e).context(format!("send on {:?}", self.channel)),
        }
    }

    pub fn subscribers(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    /// Every port on this channel's service, ours included.
    pub fn ports(&self) -> Vec<Port> {
        ports_of(&self.service, self.channel)
    }

    /// Connects to new subscribers; a [`Delivery::Wait`] publisher also learns which of them
    /// are the launcher's (the only ones it waits for).
    pub fn update_connections(&self) -> Result<()> {
        self.publisher
            .update_connections()
            .with_context(|| format!("update_connections on {:?}", self.channel))?;
        if matches!(self.delivery, Delivery::Wait { .. } | Delivery::Backlog) {
            let launcher = launcher_subscribers(&self.service)?;
            if let Ok(mut w) = self.waited.lock() {
                *w = launcher;
            }
        }
        Ok(())
    }
}

/// The subscriber ports of `service` whose node is a loop's launcher.
fn launcher_subscribers<T: Debug + ZeroCopySend + Copy + 'static>(
    service: &PubSubFactory<Ipc, T, ()>,
) -> Result<HashSet<u128>> {
    let nodes = super::roll_call::nodes()?;
    let mut out = HashSet::new();
    service.dynamic_config().list_subscribers(|s| {
        if let Some(super::roll_call::NodeSeen::Alive(name)) = nodes.get(&s.node_id.value()) {
            if cpsloop_common::naming::is_launcher_node(name) {
                out.insert(s.subscriber_id.value());
            }
        }
        CallbackProgression::Continue
    });
    Ok(out)
}

/// Subscriber side of a channel.
pub struct Rx<T: Debug + ZeroCopySend + Copy + 'static> {
    pub channel: Channel,
    service: PubSubFactory<Ipc, T, ()>,
    subscriber: Subscriber<Ipc, T, ()>,
    pub(crate) listener: Option<Listener<FutexIpc>>,
    _event: Option<Events>,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Rx<T> {
    pub fn new(node: &Node<Ipc>, loop_id: &str, channel: Channel, events: bool) -> Result<Self> {
        let service = open_pubsub::<T>(node, loop_id, channel)?;
        let subscriber = service
            .subscriber_builder()
            .create()
            .with_context(|| format!("subscriber on {channel:?}"))?;
        let (event, listener) = if events && !is_telemetry(channel) {
            let ev = open_event(node, loop_id, channel)?;
            let l = ev
                .service
                .listener_builder()
                .create()
                .with_context(|| format!("listener on {channel:?}"))?;
            (Some(ev), Some(l))
        } else {
            (None, None)
        };
        Ok(Self {
            channel,
            service,
            subscriber,
            listener,
            _event: event,
        })
    }

    /// One frame if any is queued.
    pub fn try_recv(&self) -> Result<Option<T>> {
        match self
            .subscriber
            .receive()
            .with_context(|| format!("receive on {:?}", self.channel))?
        {
            Some(s) => Ok(Some(*s)),
            None => Ok(None),
        }
    }

    /// True when a frame is queued (without taking it).
    pub fn has_pending(&self) -> Result<bool> {
        self.subscriber
            .has_samples()
            .with_context(|| format!("has_samples on {:?}", self.channel))
    }

    pub fn publishers(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    /// Every port on this channel's service, ours included.
    pub fn ports(&self) -> Vec<Port> {
        ports_of(&self.service, self.channel)
    }

    pub fn update_connections(&self) -> Result<()> {
        self.subscriber
            .update_connections()
            .with_context(|| format!("update_connections on {:?}", self.channel))
    }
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
