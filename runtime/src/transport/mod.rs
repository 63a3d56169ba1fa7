//! What the runner needs of a transport: send a frame on a channel, take the next frame of a
//! channel if one is queued, and (for the `event` wait strategy) block until one may be.
//! Implementations: [`memory`] (one process, what `sim` uses), iceoryx2 ([`iceoryx2`], the role
//! processes), Unix datagram sockets ([`uds`], the bench's baseline) and the network
//! transports of [`network`] (Zenoh with the `zenoh` feature: roles on several hosts).
//! [`data_ports`] puts each data channel of a role on the transport asked for, behind the
//! link-fault injector where `--link-fault` asks for one.

pub mod auth;
pub mod batch;
pub mod data_ports;
pub mod endpoint;
#[cfg(feature = "zenoh")]
pub mod fault;
pub mod iceoryx2;
pub mod key_file;
pub mod link_fault;
pub(crate) mod local_hub;
pub mod memory;
pub mod net_guard;
pub mod network;
pub mod opts;
pub mod uds;
pub mod wire;
#[cfg(feature = "zenoh")]
pub mod zenoh;
#[cfg(feature = "zenoh")]
mod zenoh_config;
#[cfg(feature = "zenoh")]
pub mod zenoh_peers;
#[cfg(all(test, feature = "zenoh"))]
mod zenoh_tests;

use std::time::Duration;

use anyhow::Result;

/// What became of a frame offered to a channel that may be full.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Offer {
    /// The frame was sent.
    Sent,
    /// The receiver's queue was full: the frame was not delivered, the sender keeps it.
    Full,
}

/// Sends frames of type T on one channel.
pub trait FrameTx<T> {
    /// Sends `frame`.
    fn send(&self, frame: &T) -> Result<()>;
    /// Sends `frame` unless the receiver's queue is full (a telemetry channel that never
    /// waits); a channel that is never full sends.
    fn offer(&self, frame: &T) -> Result<Offer> {
        self.send(frame).map(|()| Offer::Sent)
    }
    /// Sends `frame` without waking a receiver that blocks on this channel: it takes the frame
    /// when it next looks (a transport without events sends as usual).
    fn send_quiet(&self, frame: &T) -> Result<()> {
        self.send(frame)
    }
    /// Sends what a batching transport holds back (the runner calls it when its role ends).
    fn flush(&self) -> Result<()> {
        Ok(())
    }
    /// Frames this sender dropped on purpose so far (`--link-fault`; 0 for a faultless one).
    fn dropped_on_purpose(&self) -> u64 {
        0
    }
}

/// Receives frames of type T on one channel, without waiting (waiting is the runner's).
pub trait FrameRx<T> {
    /// One frame if any is queued.
    fn try_recv(&self) -> Result<Option<T>>;
    /// True when a frame is queued (without taking it).
    fn has_pending(&self) -> Result<bool>;
    /// Blocks until a frame may have arrived or `slice` passed. Returns false when this
    /// channel cannot block (no event source): the runner then polls.
    fn block(&self, slice: Duration) -> Result<bool> {
        let _ = slice;
        Ok(false)
    }
    /// Messages this receiver dropped as forged, replayed or malformed (a network channel's
    /// [`net_guard`]; 0 for a transport that carries no foreign frames).
    fn forged(&self) -> u64 {
        0
    }
}

/// A telemetry channel nobody listens to (the bench's floor roles).
pub struct NoTelemetry;

impl<T> FrameTx<T> for NoTelemetry {
    fn send(&self, _frame: &T) -> Result<()> {
        Ok(())
    }
}
