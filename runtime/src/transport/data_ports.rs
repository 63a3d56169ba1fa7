//! A role's data channels on the transport each one is configured for ([`TransportOpts`]):
//! iceoryx2 ports, or the channels of a network session ([`super::network`]), behind one
//! boxed type, so the role processes and the runner do not care which. Network channels are
//! sealed with the run's frame key ([`key_file::resolve`]; refused without one). A network
//! channel with a `--link-fault` sends through the fault injector (`zenoh` feature).

use std::time::Duration;

use anyhow::Result;
use cpsloop_common::naming::Channel;
use iceoryx2::prelude::{Node, ZeroCopySend};

use super::auth::{ChannelMac, FrameKey};
use super::key_file;
use super::link_fault::MustArrive;
use super::network::{open_session, NetRx, NetTx, NetworkSession};
use super::opts::TransportOpts;
use super::wire::WireFrame;
use super::{FrameRx, FrameTx, Offer};
use crate::ipc::roll_call::Port;
use crate::ipc::{Ipc, Rx, Tx};

/// Bounds of a data frame on every transport.
pub trait DataFrame:
    std::fmt::Debug + ZeroCopySend + Copy + Send + WireFrame + MustArrive + 'static
{
}
impl<T: std::fmt::Debug + ZeroCopySend + Copy + Send + WireFrame + MustArrive + 'static> DataFrame
    for T
{
}

/// The sending end of a data channel on some transport.
pub trait DataSender<T>: FrameTx<T> {
    /// Connected subscribers (over a network transport: 1 when any matches).
    fn subscribers(&self) -> usize;
    /// The ports on the channel for the roll call (none over a network transport).
    fn ports(&self) -> Vec<Port> {
        Vec::new()
    }
    /// Connects to new subscribers (nothing to do over a network transport).
    fn update_connections(&self) -> Result<()> {
        Ok(())
    }
}

/// The receiving end of a data channel on some transport.
pub trait DataReceiver<T>: FrameRx<T> {
    /// Connected publishers (over a network transport: their liveliness tokens).
    fn publishers(&self) -> usize;
    /// The ports on the channel for the roll call (none over a network transport).
    fn ports(&self) -> Vec<Port> {
        Vec::new()
    }
    /// Connects to new publishers (nothing to do over a network transport).
    fn update_connections(&self) -> Result<()> {
        Ok(())
    }
}

/// Sending side of a data channel. (One per channel for the role's life; the box costs one
/// indirect call per send, nanoseconds against a hop of tens of microseconds.)
pub type DataTx<T> = Box<dyn DataSender<T>>;
/// Receiving side of a data channel.
pub type DataRx<T> = Box<dyn DataReceiver<T>>;

impl<T> FrameTx<T> for Box<dyn DataSender<T>> {
    fn send(&self, frame: &T) -> Result<()> {
        (**self).send(frame)
    }
    fn offer(&self, frame: &T) -> Result<Offer> {
        (**self).offer(frame)
    }
    fn send_quiet(&self, frame: &T) -> Result<()> {
        (**self).send_quiet(frame)
    }
    fn flush(&self) -> Result<()> {
        (**self).flush()
    }
    fn dropped_on_purpose(&self) -> u64 {
        (**self).dropped_on_purpose()
    }
}

impl<T> FrameRx<T> for Box<dyn DataReceiver<T>> {
    fn try_recv(&self) -> Result<Option<T>> {
        (**self).try_recv()
    }
    fn has_pending(&self) -> Result<bool> {
        (**self).has_pending()
    }
    fn block(&self, slice: Duration) -> Result<bool> {
        (**self).block(slice)
    }
    fn forged(&self) -> u64 {
        (**self).forged()
    }
}

impl<T: DataFrame> DataSender<T> for Tx<T> {
    fn subscribers(&self) -> usize {
        Tx::subscribers(self)
    }
    fn ports(&self) -> Vec<Port> {
        Tx::ports(self)
    }
    fn update_connections(&self) -> Result<()> {
        Tx::update_connections(self)
    }
}

impl<T: DataFrame> DataReceiver<T> for Rx<T> {
    fn publishers(&self) -> usize {
        Rx::publishers(self)
    }
    fn ports(&self) -> Vec<Port> {
        Rx::ports(self)
    }
    fn update_connections(&self) -> Result<()> {
        Rx::update_connections(self)
    }
}

impl<T: DataFrame> DataSender<T> for NetTx<T> {
    fn subscribers(&self) -> usize {
        NetTx::subscribers(self)
    }
}

impl<T: DataFrame> DataReceiver<T> for NetRx<T> {
    fn publishers(&self) -> usize {
        NetRx::publishers(self)
    }
}

#[cfg(feature = "zenoh")]
impl<T: DataFrame> DataSender<T> for super::fault::FaultyTx<T, NetTx<T>> {
    fn subscribers(&self) -> usize {
        self.inner().subscribers()
    }
}

/// Opens a role's data channels: on its iceoryx2 node, or on a network session it opens when
/// any of `channels` (the role's) travels over the network.
pub struct DataPorts<'a> {
    node: &'a Node<Ipc>,
    loop_id: &'a str,
    events: bool,
    opts: &'a TransportOpts,
    /// The network session and the run's frame key, when a channel travels over the network.
    network: Option<(Box<dyn NetworkSession>, FrameKey)>,
}

impl<'a> DataPorts<'a> {
    /// The data ports of `role`: checks `opts` and opens a network session when any of
    /// `channels` travels over the network.
    pub fn new(
        node: &'a Node<Ipc>,
        loop_id: &'a str,
        role: &str,
        events: bool,
        opts: &'a TransportOpts,
        channels: &[Channel],
    ) -> Result<Self> {
        opts.validate()?;
        let network = if opts.any_on_zenoh(channels) {
            let key = key_file::resolve(opts.key_file.as_deref())?;
            Some((open_session(opts, loop_id, role)?, key))
        } else {
            None
        };
        Ok(Self {
            node,
            loop_id,
            events,
            opts,
            network,
        })
    }

    /// The sender of `channel` on its transport (behind the link-fault injector where
    /// `--link-fault` asks for one).
    pub fn tx<T: DataFrame>(&self, channel: Channel) -> Result<DataTx<T>> {
        match (&self.network, self.opts.on_zenoh(channel)) {
            (Some((n, key)), true) => {
                let mac = ChannelMac::new(key, self.loop_id, channel);
                let tx = NetTx::<T>::new(n.publisher(channel)?, mac);
                match self.opts.fault(channel) {
                    Some(f) => faulty(tx, channel, f),
                    None => Ok(Box::new(tx)),
                }
            }
            _ => Ok(Box::new(Tx::<T>::new(
                self.node,
                self.loop_id,
                channel,
                self.events,
            )?)),
        }
    }

    /// The receiver of `channel` on its transport.
    pub fn rx<T: DataFrame>(&self, channel: Channel) -> Result<DataRx<T>> {
        match (&self.network, self.opts.on_zenoh(channel)) {
            (Some((n, key)), true) => {
                let mac = ChannelMac::new(key, self.loop_id, channel);
                Ok(Box::new(NetRx::<T>::new(n.subscriber(channel)?, mac)))
            }
            _ => Ok(Box::new(Rx::<T>::new(
                self.node,
                self.loop_id,
                channel,
                self.events,
            )?)),
        }
    }

    /// True when a network channel has two publishers (the wait for the peers then ends, and
    /// [`DataPorts::check`] says why).
    pub fn duplicate(&self) -> bool {
        self.network.as_ref().is_some_and(|(n, _)| n.duplicate())
    }

    /// Fails when a network channel has two publishers.
    pub fn check(&self) -> Result<()> {
        match &self.network {
            Some((n, _)) => n.check_unique_publishers(),
            None => Ok(()),
        }
    }
}

/// `tx` behind the link fault `f` (the injector is part of the `zenoh` feature; without it
/// [`TransportOpts::validate`] has refused the fault already).
fn faulty<T: DataFrame>(
    tx: NetTx<T>,
    channel: Channel,
    f: super::link_fault::LinkFault,
) -> Result<DataTx<T>> {
    #[cfg(feature = "zenoh")]
    {
        Ok(Box::new(super::fault::FaultyTx::new(tx, channel, f)?))
    }
    #[cfg(not(feature = "zenoh"))]
    {
        let _ = (tx, channel, f);
        anyhow::bail!("{}", super::opts::NOT_BUILT)
    }
}
