//! A role's data channels on the transport each one is configured for ([`TransportOpts`]):
//! iceoryx2 ports or Zenoh publishers and subscribers behind one type, so the role processes
//! and the runner do not care which (README "Beyond one machine"). A Zenoh channel with a
//! `--link-fault` sends through [`FaultyTx`].

use std::fmt::Debug;
use std::time::Duration;

use anyhow::Result;
use cpsloop_common::naming::Channel;
use iceoryx2::prelude::{Node, ZeroCopySend};

use super::fault::{FaultyTx, MustArrive};
use super::wire::WireFrame;
use super::zenoh::{ZenohLoop, ZenohRx, ZenohTx};
use super::zenoh_opts::TransportOpts;
use super::{FrameRx, FrameTx};
use crate::ipc::roll_call::Port;
use crate::ipc::{Ipc, Rx, Tx};

/// Bounds of a data frame on either transport.
pub trait DataFrame: Debug + ZeroCopySend + Copy + Send + WireFrame + MustArrive + 'static {}
impl<T: Debug + ZeroCopySend + Copy + Send + WireFrame + MustArrive + 'static> DataFrame for T {}

/// Sending side of a data channel. (One per channel for the role's life: its size does not
/// matter, and boxing the iceoryx2 port would put an indirection on every send.)
#[allow(clippy::large_enum_variant)]
pub enum DataTx<T: DataFrame> {
    Iceoryx2(Tx<T>),
    Zenoh(ZenohTx<T>),
    /// Over Zenoh, with injected loss and delay.
    Faulty(FaultyTx<T, ZenohTx<T>>),
}

/// Receiving side of a data channel (unboxed, as [`DataTx`]).
#[allow(clippy::large_enum_variant)]
pub enum DataRx<T: DataFrame> {
    Iceoryx2(Rx<T>),
    Zenoh(ZenohRx<T>),
}

impl<T: DataFrame> DataTx<T> {
    /// Connected subscribers (over Zenoh: 1 when any matches).
    pub fn subscribers(&self) -> usize {
        match self {
            Self::Iceoryx2(t) => t.subscribers(),
            Self::Zenoh(t) => t.subscribers(),
            Self::Faulty(t) => t.inner().subscribers(),
        }
    }
    /// The ports on the channel for the roll call (none over Zenoh).
    pub fn ports(&self) -> Vec<Port> {
        match self {
            Self::Iceoryx2(t) => t.ports(),
            Self::Zenoh(_) | Self::Faulty(_) => Vec::new(),
        }
    }
    pub fn update_connections(&self) -> Result<()> {
        match self {
            Self::Iceoryx2(t) => t.update_connections(),
            Self::Zenoh(_) | Self::Faulty(_) => Ok(()),
        }
    }
}

impl<T: DataFrame> DataRx<T> {
    /// Connected publishers (over Zenoh: their liveliness tokens).
    pub fn publishers(&self) -> usize {
        match self {
            Self::Iceoryx2(r) => r.publishers(),
            Self::Zenoh(r) => r.publishers(),
        }
    }
    /// The ports on the channel for the roll call (none over Zenoh).
    pub fn ports(&self) -> Vec<Port> {
        match self {
            Self::Iceoryx2(r) => r.ports(),
            Self::Zenoh(_) => Vec::new(),
        }
    }
    pub fn update_connections(&self) -> Result<()> {
        match self {
            Self::Iceoryx2(r) => r.update_connections(),
            Self::Zenoh(_) => Ok(()),
        }
    }
}

impl<T: DataFrame> FrameTx<T> for DataTx<T> {
    fn send(&self, frame: &T) -> Result<()> {
        match self {
            Self::Iceoryx2(t) => FrameTx::send(t, frame),
            Self::Zenoh(t) => t.send(frame),
            Self::Faulty(t) => t.send(frame),
        }
    }
    fn send_quiet(&self, frame: &T) -> Result<()> {
        match self {
            Self::Iceoryx2(t) => FrameTx::send_quiet(t, frame),
            Self::Zenoh(t) => t.send(frame),
            Self::Faulty(t) => t.send(frame),
        }
    }
    fn dropped_on_purpose(&self) -> u64 {
        match self {
            Self::Faulty(t) => t.dropped_on_purpose(),
            Self::Iceoryx2(_) | Self::Zenoh(_) => 0,
        }
    }
}

impl<T: DataFrame> FrameRx<T> for DataRx<T> {
    fn try_recv(&self) -> Result<Option<T>> {
        match self {
            Self::Iceoryx2(r) => FrameRx::try_recv(r),
            Self::Zenoh(r) => r.try_recv(),
        }
    }
    fn has_pending(&self) -> Result<bool> {
        match self {
            Self::Iceoryx2(r) => FrameRx::has_pending(r),
            Self::Zenoh(r) => r.has_pending(),
        }
    }
    fn block(&self, slice: Duration) -> Result<bool> {
        match self {
            Self::Iceoryx2(r) => r.block(slice),
            Self::Zenoh(r) => r.block(slice),
        }
    }
}

/// Opens a role's data channels: on its iceoryx2 node, or on a Zenoh session it opens when
/// any of `channels` (the role's) travels over Zenoh.
pub struct DataPorts<'a> {
    node: &'a Node<Ipc>,
    loop_id: &'a str,
    events: bool,
    opts: &'a TransportOpts,
    zenoh: Option<ZenohLoop>,
}

impl<'a> DataPorts<'a> {
    pub fn new(
        node: &'a Node<Ipc>,
        loop_id: &'a str,
        role: &str,
        events: bool,
        opts: &'a TransportOpts,
        channels: &[Channel],
    ) -> Result<Self> {
        opts.validate()?;
        let zenoh = if opts.any_on_zenoh(channels) {
            Some(ZenohLoop::open(opts, loop_id, role)?)
        } else {
            None
        };
        Ok(Self {
            node,
            loop_id,
            events,
            opts,
            zenoh,
        })
    }

    pub fn tx<T: DataFrame>(&self, channel: Channel) -> Result<DataTx<T>> {
        match (&self.zenoh, self.opts.on_zenoh(channel)) {
            (Some(z), true) => {
                let tx = z.publisher(channel)?;
                match self.opts.fault(channel) {
                    Some(f) => Ok(DataTx::Faulty(FaultyTx::new(tx, channel, f)?)),
                    None => Ok(DataTx::Zenoh(tx)),
                }
            }
            _ => Ok(DataTx::Iceoryx2(Tx::new(
                self.node,
                self.loop_id,
                channel,
                self.events,
            )?)),
        }
    }

    pub fn rx<T: DataFrame>(&self, channel: Channel) -> Result<DataRx<T>> {
        match (&self.zenoh, self.opts.on_zenoh(channel)) {
            (Some(z), true) => Ok(DataRx::Zenoh(z.subscriber(channel)?)),
            _ => Ok(DataRx::Iceoryx2(Rx::new(
                self.node,
                self.loop_id,
                channel,
                self.events,
            )?)),
        }
    }

    /// True when a Zenoh channel has two publishers (the wait for the peers then ends, and
    /// [`DataPorts::check`] says why).
    pub fn duplicate(&self) -> bool {
        self.zenoh
            .as_ref()
            .is_some_and(|z| z.peers().duplicate().is_some())
    }

    /// Fails when a Zenoh channel has two publishers.
    pub fn check(&self) -> Result<()> {
        match &self.zenoh {
            Some(z) => z.check_unique_publishers(),
            None => Ok(()),
        }
    }
}
