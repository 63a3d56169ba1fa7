//! Send and receive ports of one channel: a publish-subscribe service plus, for the `event`
//! strategy, an event service of the same name (notify after send, drain on wake-up).

use std::fmt::Debug;

use anyhow::{anyhow, Result};
use cpsloop_common::naming::{service_name, Channel};
use iceoryx2::port::listener::Listener;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::event::PortFactory as EventFactory;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use super::Ipc;

/// Queue depth of the loop's data channels (lockstep has one frame in flight).
pub const DATA_BUFFER: usize = 16;
/// Queue depth of telemetry (the launcher drains it; a full queue drops and is detected).
pub const TELEMETRY_BUFFER: usize = 8192;

fn is_telemetry(c: Channel) -> bool {
    matches!(
        c,
        Channel::TelemetryPlant | Channel::TelemetryAttacker | Channel::TelemetryController
    )
}

fn sname(loop_id: &str, c: Channel) -> Result<ServiceName> {
    let s = service_name(loop_id, c);
    ServiceName::new(&s).map_err(|e| anyhow!("service name {s:?}: {e:?}"))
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
    let service = node
        .service_builder(&sname(loop_id, channel)?)
        .publish_subscribe::<T>()
        .max_publishers(1)
        .max_subscribers(4)
        .history_size(0)
        .subscriber_max_buffer_size(buffer)
        .enable_safe_overflow(overflow)
        .open_or_create()
        .map_err(|e| anyhow!("opening service {}: {e:?}", service_name(loop_id, channel)))?;
    // QoS on open are minimums: a service someone else created with room for more publishers
    // would let a rogue one in, so refuse it.
    let max = service.static_config().max_publishers();
    if max != 1 {
        anyhow::bail!(
            "service {} allows {max} publishers, not 1: refusing it",
            service_name(loop_id, channel)
        );
    }
    Ok(service)
}

fn open_event(node: &Node<Ipc>, loop_id: &str, channel: Channel) -> Result<EventFactory<Ipc>> {
    node.service_builder(&sname(loop_id, channel)?)
        .event()
        .max_notifiers(1)
        .max_listeners(4)
        .open_or_create()
        .map_err(|e| {
            anyhow!(
                "opening event service {}: {e:?}",
                service_name(loop_id, channel)
            )
        })
}

/// Publisher side of a channel.
pub struct Tx<T: Debug + ZeroCopySend + Copy + 'static> {
    pub channel: Channel,
    service: PubSubFactory<Ipc, T, ()>,
    publisher: Publisher<Ipc, T, ()>,
    notifier: Option<Notifier<Ipc>>,
    _event: Option<EventFactory<Ipc>>,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Tx<T> {
    pub fn new(node: &Node<Ipc>, loop_id: &str, channel: Channel, events: bool) -> Result<Self> {
        let service = open_pubsub::<T>(node, loop_id, channel)?;
        // Telemetry must never block a role (a stalled or killed launcher would hang the loop):
        // a full queue drops, and the launcher reports the gap as lost frames.
        let backpressure = if is_telemetry(channel) {
            iceoryx2::port::backpressure_strategy::BackpressureStrategy::DiscardData
        } else {
            iceoryx2::port::backpressure_strategy::BackpressureStrategy::RetryUntilDelivered
        };
        let publisher = service
            .publisher_builder()
            .backpressure_strategy(backpressure)
            .create()
            .map_err(|e| {
                anyhow!(
                    "publisher on {}: {e:?} (another process already publishes there)",
                    service_name(loop_id, channel)
                )
            })?;
        let (event, notifier) = if events && !is_telemetry(channel) {
            let ev = open_event(node, loop_id, channel)?;
            let n = ev
                .notifier_builder()
                .create()
                .map_err(|e| anyhow!("notifier on {channel:?}: {e:?}"))?;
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
        })
    }

    /// Sends one frame (copied into a loaned shared-memory sample), then notifies.
    pub fn send(&self, frame: T) -> Result<()> {
        let sample = self
            .publisher
            .loan_uninit()
            .map_err(|e| anyhow!("loan on {:?}: {e:?}", self.channel))?;
        sample
            .write_payload(frame)
            .send()
            .map_err(|e| anyhow!("send on {:?}: {e:?}", self.channel))?;
        if let Some(n) = &self.notifier {
            n.notify()
                .map_err(|e| anyhow!("notify on {:?}: {e:?}", self.channel))?;
        }
        Ok(())
    }

    pub fn subscribers(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    pub fn update_connections(&self) -> Result<()> {
        self.publisher
            .update_connections()
            .map_err(|e| anyhow!("update_connections on {:?}: {e:?}", self.channel))
    }
}

/// Subscriber side of a channel.
pub struct Rx<T: Debug + ZeroCopySend + Copy + 'static> {
    pub channel: Channel,
    service: PubSubFactory<Ipc, T, ()>,
    subscriber: Subscriber<Ipc, T, ()>,
    pub(crate) listener: Option<Listener<Ipc>>,
    _event: Option<EventFactory<Ipc>>,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Rx<T> {
    pub fn new(node: &Node<Ipc>, loop_id: &str, channel: Channel, events: bool) -> Result<Self> {
        let service = open_pubsub::<T>(node, loop_id, channel)?;
        let subscriber = service
            .subscriber_builder()
            .create()
            .map_err(|e| anyhow!("subscriber on {channel:?}: {e:?}"))?;
        let (event, listener) = if events && !is_telemetry(channel) {
            let ev = open_event(node, loop_id, channel)?;
            let l = ev
                .listener_builder()
                .create()
                .map_err(|e| anyhow!("listener on {channel:?}: {e:?}"))?;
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
            .map_err(|e| anyhow!("receive on {:?}: {e:?}", self.channel))?
        {
            Some(s) => Ok(Some(*s)),
            None => Ok(None),
        }
    }

    /// True when a frame is queued (without taking it).
    pub fn has_pending(&self) -> Result<bool> {
        self.subscriber
            .has_samples()
            .map_err(|e| anyhow!("has_samples on {:?}: {e:?}", self.channel))
    }

    pub fn publishers(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    pub fn update_connections(&self) -> Result<()> {
        self.subscriber
            .update_connections()
            .map_err(|e| anyhow!("update_connections on {:?}: {e:?}", self.channel))
    }
}
