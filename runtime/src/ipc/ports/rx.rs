//! The subscriber side of a channel, and its listener.

use std::fmt::Debug;

use anyhow::{Context, Result};
use cpsloop_common::naming::Channel;
use iceoryx2::port::listener::Listener;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory as PubSubFactory;

use super::futex_event::FutexIpc;
use super::{is_telemetry, open_event, open_pubsub, ports_of, Events};
use crate::ipc::roll_call::Port;
use crate::ipc::Ipc;

/// Subscriber side of a channel.
pub struct Rx<T: Debug + ZeroCopySend + Copy + 'static> {
    /// The channel this port subscribes to.
    pub channel: Channel,
    service: PubSubFactory<Ipc, T, ()>,
    subscriber: Subscriber<Ipc, T, ()>,
    pub(crate) listener: Option<Listener<FutexIpc>>,
    _event: Option<Events>,
}

impl<T: Debug + ZeroCopySend + Copy + 'static> Rx<T> {
    /// A subscriber of `channel` in loop `loop_id`, with a listener on the channel's event
    /// service when `events` (a data channel).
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

    /// Publisher ports on this channel's service.
    pub fn publishers(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    /// Every port on this channel's service, ours included.
    pub fn ports(&self) -> Vec<Port> {
        ports_of(&self.service, self.channel)
    }

    /// Connects to new publishers.
    pub fn update_connections(&self) -> Result<()> {
        self.subscriber
            .update_connections()
            .with_context(|| format!("update_connections on {:?}", self.channel))
    }
}
