//! The payload sweep over iceoryx2, zero-copy: each frame is a loaned shared-memory slice of
//! `bytes` bytes, produced in place and sent; the receiver consumes it in place.

use anyhow::{Context, Result};
use cpsloop_common::naming::{service_name, Channel};
use iceoryx2::port::backpressure_strategy::BackpressureStrategy;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::subscriber::Subscriber;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::*;
use iceoryx2::service::port_factory::publish_subscribe::PortFactory;
use iceoryx2::service::port_factory::PortFactory as _;

use super::frame::{consume, produce, Head};
use super::hops::{BlobRx, BlobTx};
use super::wait::Pace;
use cpsloop_runtime::ipc::{Ipc, WaitError};

type Factory = PortFactory<Ipc, [u8], ()>;

fn open(node: &Node<Ipc>, loop_id: &str, channel: Channel) -> Result<Factory> {
    let name = service_name(loop_id, channel);
    let sname = ServiceName::new(&name).with_context(|| format!("service name {name:?}"))?;
    node.service_builder(&sname)
        .publish_subscribe::<[u8]>()
        .max_publishers(1)
        .max_subscribers(1)
        .history_size(0)
        .subscriber_max_buffer_size(2)
        .subscriber_max_borrowed_samples(1)
        .enable_safe_overflow(false)
        .open_or_create()
        .with_context(|| format!("opening service {name}"))
}

/// Publisher of one channel's frames.
pub(crate) struct IoxTx {
    service: Factory,
    publisher: Publisher<Ipc, [u8], ()>,
    bytes: usize,
}

impl IoxTx {
    pub(crate) fn new(
        node: &Node<Ipc>,
        loop_id: &str,
        channel: Channel,
        bytes: usize,
    ) -> Result<Self> {
        let service = open(node, loop_id, channel)?;
        let publisher = service
            .publisher_builder()
            .initial_max_slice_len(bytes)
            .backpressure_strategy(BackpressureStrategy::RetryUntilDelivered)
            .create()
            .with_context(|| format!("publisher on {channel:?}"))?;
        Ok(Self {
            service,
            publisher,
            bytes,
        })
    }

    pub(crate) fn subscribers(&self) -> usize {
        self.service.dynamic_config().number_of_subscribers()
    }

    pub(crate) fn update_connections(&self) -> Result<()> {
        self.publisher
            .update_connections()
            .context("update_connections on a payload publisher")
    }
}

impl BlobTx for IoxTx {
    fn send(&mut self, head: &Head) -> Result<()> {
        let mut sample = self
            .publisher
            .loan_slice_uninit(self.bytes)
            .context("loaning a payload sample")?;
        produce(sample.payload_mut(), head);
        // SAFETY: `produce` wrote every byte of the payload.
        let sample = unsafe { sample.assume_init() };
        sample.send().context("sending a payload sample")?;
        Ok(())
    }
}

/// Subscriber of one channel's frames, with this process's wait strategy.
pub(crate) struct IoxRx {
    service: Factory,
    subscriber: Subscriber<Ipc, [u8], ()>,
    bytes: usize,
    pace: Pace,
}

impl IoxRx {
    pub(crate) fn new(
        node: &Node<Ipc>,
        loop_id: &str,
        channel: Channel,
        bytes: usize,
        pace: &Pace,
    ) -> Result<Self> {
        let service = open(node, loop_id, channel)?;
        let subscriber = service
            .subscriber_builder()
            .create()
            .with_context(|| format!("subscriber on {channel:?}"))?;
        Ok(Self {
            service,
            subscriber,
            bytes,
            pace: pace.clone(),
        })
    }

    pub(crate) fn publishers(&self) -> usize {
        self.service.dynamic_config().number_of_publishers()
    }

    pub(crate) fn update_connections(&self) -> Result<()> {
        self.subscriber
            .update_connections()
            .context("update_connections on a payload subscriber")
    }
}

impl BlobRx for IoxRx {
    fn recv(&mut self, what: &'static str) -> Result<Head, WaitError> {
        let (sub, bytes) = (&self.subscriber, self.bytes);
        let try_once = || -> Result<Option<Head>> {
            match sub.receive().context("receiving a payload sample")? {
                Some(s) => consume(s.payload(), bytes).map(Some),
                None => Ok(None),
            }
        };
        self.pace.wait_for(what, try_once)
    }
}
