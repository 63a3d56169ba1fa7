//! Network transports (roles on several hosts): a role's session carries its data channels as
//! byte messages in the fixed layout of [`super::wire`], so a transport implements three small
//! object-safe traits ([`NetworkSession`], [`BytesTx`], [`BytesRx`]) and the typed ends
//! ([`NetTx`], [`NetRx`]) are written once for all of them.
//!
//! Adding a transport is one file implementing [`NetworkSession`] and one line in
//! [`open_session`] (and its name in [`super::opts::TransportKind`]). Zenoh is the one
//! transport today, built with the `zenoh` cargo feature.

use std::cell::RefCell;
use std::marker::PhantomData;
use std::time::Duration;

use anyhow::{Context, Result};
use cpsloop_common::naming::Channel;

use super::opts::TransportOpts;
use super::wire::WireFrame;
use super::{FrameRx, FrameTx};

/// One role's session on a network transport, opening its data channels.
pub trait NetworkSession {
    /// The session's id, as its peers and a refusal name it.
    fn id(&self) -> String;
    /// The publisher of `channel` (declared so that the peers see it).
    fn publisher(&self, channel: Channel) -> Result<Box<dyn BytesTx>>;
    /// The subscriber of `channel`.
    fn subscriber(&self, channel: Channel) -> Result<Box<dyn BytesRx>>;
    /// True when a channel has two publishers (the wait for the peers then ends).
    fn duplicate(&self) -> bool;
    /// Fails when a channel has two publishers, naming them.
    fn check_unique_publishers(&self) -> Result<()>;
}

/// The sending end of one channel, in bytes.
pub trait BytesTx: Send + Sync {
    /// Sends one encoded frame (reliably, blocking under congestion).
    fn put(&self, bytes: Vec<u8>) -> Result<()>;
    /// Connected subscribers (1 when any matches, where the transport does not count them).
    fn subscribers(&self) -> usize;
}

/// The receiving end of one channel, in bytes.
pub trait BytesRx: Send {
    /// The next message if one is queued; fails once the channel is refused (an intruder).
    fn try_take(&self) -> Result<Option<Vec<u8>>>;
    /// Waits at most `slice` for the next message.
    fn wait(&self, slice: Duration) -> Result<Option<Vec<u8>>>;
    /// Live publishers on the channel.
    fn publishers(&self) -> usize;
    /// The channel's name on the transport (for error messages).
    fn key(&self) -> &str;
}

/// Whether this build has the Zenoh transport (the `zenoh` cargo feature).
pub const ZENOH_BUILT: bool = cfg!(feature = "zenoh");

/// Opens `role`'s session in loop `loop_id` on the network transport `opts` ask for.
pub fn open_session(
    opts: &TransportOpts,
    loop_id: &str,
    role: &str,
) -> Result<Box<dyn NetworkSession>> {
    #[cfg(feature = "zenoh")]
    {
        Ok(Box::new(super::zenoh::ZenohLoop::open(
            opts, loop_id, role,
        )?))
    }
    #[cfg(not(feature = "zenoh"))]
    {
        let _ = (opts, loop_id, role);
        anyhow::bail!("{}", super::opts::NOT_BUILT)
    }
}

/// A typed sender over any network transport.
pub struct NetTx<T> {
    inner: Box<dyn BytesTx>,
    _frame: PhantomData<fn(T)>,
}

impl<T> NetTx<T> {
    /// A typed sender over the byte sender `inner`.
    pub fn new(inner: Box<dyn BytesTx>) -> Self {
        Self {
            inner,
            _frame: PhantomData,
        }
    }
    /// Matching subscribers (over a network: 1 when any matches).
    pub fn subscribers(&self) -> usize {
        self.inner.subscribers()
    }
}

impl<T: WireFrame> FrameTx<T> for NetTx<T> {
    fn send(&self, frame: &T) -> Result<()> {
        let mut bytes = Vec::with_capacity(T::LEN);
        frame.encode(&mut bytes);
        self.inner.put(bytes)
    }
}

/// A typed receiver over any network transport; a frame taken to answer
/// [`FrameRx::has_pending`] or [`FrameRx::block`] is kept for the next try_recv.
pub struct NetRx<T> {
    inner: Box<dyn BytesRx>,
    pending: RefCell<Option<T>>,
}

impl<T: WireFrame> NetRx<T> {
    /// A typed receiver over the byte receiver `inner`.
    pub fn new(inner: Box<dyn BytesRx>) -> Self {
        Self {
            inner,
            pending: RefCell::new(None),
        }
    }
    /// Publishers seen (their liveliness tokens).
    pub fn publishers(&self) -> usize {
        self.inner.publishers()
    }
    fn decode(&self, bytes: &[u8]) -> Result<T> {
        T::decode(bytes).with_context(|| format!("a frame on {}", self.inner.key()))
    }
}

impl<T: WireFrame> FrameRx<T> for NetRx<T> {
    fn try_recv(&self) -> Result<Option<T>> {
        if let Some(f) = self.pending.borrow_mut().take() {
            return Ok(Some(f));
        }
        match self.inner.try_take()? {
            Some(b) => self.decode(&b).map(Some),
            None => Ok(None),
        }
    }

    fn has_pending(&self) -> Result<bool> {
        if self.pending.borrow().is_none() {
            let f = match self.inner.try_take()? {
                Some(b) => Some(self.decode(&b)?),
                None => None,
            };
            *self.pending.borrow_mut() = f;
        }
        Ok(self.pending.borrow().is_some())
    }

    fn block(&self, slice: Duration) -> Result<bool> {
        if self.pending.borrow().is_some() {
            return Ok(true);
        }
        if let Some(b) = self.inner.wait(slice)? {
            let f = self.decode(&b)?;
            *self.pending.borrow_mut() = Some(f);
        }
        Ok(true)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::frames::CommandFrame;
    use std::sync::{Arc, Mutex};

    /// A loopback channel: what is put is taken, in order.
    #[derive(Clone, Default)]
    struct Pipe(Arc<Mutex<std::collections::VecDeque<Vec<u8>>>>);

    impl BytesTx for Pipe {
        fn put(&self, bytes: Vec<u8>) -> Result<()> {
            self.0
                .lock()
                .map_err(|_| anyhow::anyhow!("poisoned"))?
                .push_back(bytes);
            Ok(())
        }
        fn subscribers(&self) -> usize {
            1
        }
    }

    impl BytesRx for Pipe {
        fn try_take(&self) -> Result<Option<Vec<u8>>> {
            Ok(self
                .0
                .lock()
                .map_err(|_| anyhow::anyhow!("poisoned"))?
                .pop_front())
        }
        fn wait(&self, _slice: Duration) -> Result<Option<Vec<u8>>> {
            self.try_take()
        }
        fn publishers(&self) -> usize {
            1
        }
        fn key(&self) -> &str {
            "pipe"
        }
    }

    #[test]
    fn typed_ends_round_trip_frames_in_order_and_keep_a_peeked_one() {
        let pipe = Pipe::default();
        let tx = NetTx::<CommandFrame>::new(Box::new(pipe.clone()));
        let rx = NetRx::<CommandFrame>::new(Box::new(pipe.clone()));
        for seq in 0..3 {
            let f = CommandFrame {
                seq,
                v: seq as f64 * 0.25,
                ..Default::default()
            };
            tx.send(&f).unwrap();
        }
        assert!(rx.has_pending().unwrap());
        assert!(rx.block(Duration::ZERO).unwrap());
        let got: Vec<(u64, f64)> = std::iter::from_fn(|| rx.try_recv().unwrap())
            .map(|f| (f.seq, f.v))
            .collect();
        assert_eq!(got, [(0, 0.0), (1, 0.25), (2, 0.5)]);
        assert!(!rx.has_pending().unwrap());
    }

    #[test]
    fn a_short_message_is_refused_naming_the_channel() {
        let pipe = Pipe::default();
        pipe.put(vec![1, 2, 3]).unwrap();
        let rx = NetRx::<CommandFrame>::new(Box::new(pipe));
        let e = rx.try_recv().unwrap_err();
        assert!(format!("{e:#}").contains("a frame on pipe"), "{e:#}");
    }

    #[cfg(not(feature = "zenoh"))]
    #[test]
    fn without_the_feature_a_session_is_refused_saying_how_to_get_one() {
        let e = open_session(&TransportOpts::default(), "x", "plant")
            .err()
            .unwrap();
        assert!(e.to_string().contains("--features zenoh"), "{e}");
    }
}
