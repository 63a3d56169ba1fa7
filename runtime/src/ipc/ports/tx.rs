//! The publisher side of a channel: a data or telemetry publisher, and its notifier.

use std::fmt::Debug;

use anyhow::{anyhow, Context, Result};
use cpsloop_common::naming::{service_name, Channel};
use iceoryx2::port::backpressure_strategy::BackpressureStrategy;
use iceoryx2::port::notifier::Notifier;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use super::delivery::{
    fail_at_once, launcher_subscribers, wait_for_room, Delivery, QueueFull, Waited,
};
use super::futex_event::FutexIpc;
use super::{is_telemetry, open_event, open_pubsub, ports_of, Events};
use crate::ipc::roll_call::Port;
use crate::ipc::Ipc;

/// Publisher side of a channel.
pub struct Tx<T: Debug + ZeroCopySend + Copy + 'static> {
    /// The channel this port publishes on.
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

    /// Subscriber ports on this channel's service.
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
