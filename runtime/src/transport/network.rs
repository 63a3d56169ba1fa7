//! Network transports (roles on several hosts): a role's session carries its data channels as
//! byte messages in the fixed layout of [`super::wire`], so a transport implements three small
//! object-safe traits ([`NetworkSession`], [`BytesTx`], [`BytesRx`]) and the typed ends
//! ([`NetTx`], [`NetRx`]) are written once for all of them.
//!
//! Every frame is sealed with a tag and a wire sequence number ([`super::auth`]); a receiver
//! drops and counts what is not a genuine new frame of its channel ([`super::net_guard`]).
//!
//! Adding a transport is one file implementing [`NetworkSession`] and one line in
//! [`open_session`] (and its name in [`super::opts::TransportKind`]). Zenoh is the one
//! transport today, built with the `zenoh` cargo feature.

use std::cell::RefCell;
use std::marker::PhantomData;
use std::sync::Mutex;
use std::time::Duration;

use anyhow::Result;
use cpsloop_common::naming::Channel;

use super::auth::{ChannelMac, SEAL_LEN};
use super::net_guard::{wire_seq_origin, Guard};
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

/// A typed sender over any network transport: each frame sealed with the channel's tag and
/// the sender's next wire sequence number ([`super::auth`]).
pub struct NetTx<T> {
    inner: Box<dyn BytesTx>,
    mac: ChannelMac,
    /// The next wire sequence number; held while a frame is sealed and put, so that frames
    /// go out in the order of their numbers.
    next: Mutex<u64>,
    _frame: PhantomData<fn(T)>,
}

impl<T> NetTx<T> {
    /// A typed sender over the byte sender `inner`, sealing with `mac`.
    pub fn new(inner: Box<dyn BytesTx>, mac: ChannelMac) -> Self {
        Self {
            inner,
            mac,
            next: Mutex::new(wire_seq_origin()),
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
        let mut bytes = Vec::with_capacity(T::LEN + SEAL_LEN);
        frame.encode(&mut bytes);
        let mut next = self
            .next
            .lock()
            .map_err(|_| anyhow::anyhow!("a {} sender panicked", T::NAME))?;
        self.mac.seal(&mut bytes, *next);
        *next = next.wrapping_add(1);
        self.inner.put(bytes)
    }
}

/// A typed receiver over any network transport; a frame taken to answer
/// [`FrameRx::has_pending`] or [`FrameRx::block`] is kept for the next try_recv. Messages
/// that are not genuine new frames of the channel are dropped and counted ([`Guard`]).
pub struct NetRx<T> {
    inner: Box<dyn BytesRx>,
    guard: Guard,
    pending: RefCell<Option<T>>,
}

impl<T: WireFrame> NetRx<T> {
    /// A typed receiver over the byte receiver `inner`, checking tags with `mac`.
    pub fn new(inner: Box<dyn BytesRx>, mac: ChannelMac) -> Self {
        Self {
            inner,
            guard: Guard::new(mac),
            pending: RefCell::new(None),
        }
    }
    /// Publishers seen (their liveliness tokens).
    pub fn publishers(&self) -> usize {
        self.inner.publishers()
    }
    /// The first accepted frame of `first` and the messages queued after it (None when every
    /// one is dropped).
    fn accept(&self, first: Option<Vec<u8>>) -> Result<Option<T>> {
        let mut msg = first;
        while let Some(b) = msg {
            if let Some(f) = self.guard.admit::<T>(&b, self.inner.key())? {
                return Ok(Some(f));
            }
            msg = self.inner.try_take()?;
        }
        Ok(None)
    }
}

impl<T: WireFrame> FrameRx<T> for NetRx<T> {
    fn try_recv(&self) -> Result<Option<T>> {
        if let Some(f) = self.pending.borrow_mut().take() {
            return Ok(Some(f));
        }
        self.accept(self.inner.try_take()?)
    }

    fn has_pending(&self) -> Result<bool> {
        if self.pending.borrow().is_none() {
            let f = self.accept(self.inner.try_take()?)?;
            *self.pending.borrow_mut() = f;
        }
        Ok(self.pending.borrow().is_some())
    }

    fn block(&self, slice: Duration) -> Result<bool> {
        if self.pending.borrow().is_some() {
            return Ok(true);
        }
        if let Some(b) = self.inner.wait(slice)? {
            let f = self.accept(Some(b))?;
            *self.pending.borrow_mut() = f;
        }
        Ok(true)
    }

    fn forged(&self) -> u64 {
        self.guard.forged()
    }
}

#[cfg(test)]
mod tests {
    use super::super::net_guard::FORGED_IN_A_ROW_LIMIT;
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

    fn mac(secret: &[u8]) -> ChannelMac {
        ChannelMac::new(
            &super::super::auth::FrameKey::derive(secret),
            "lp",
            Channel::Command,
        )
    }

    fn ends(pipe: &Pipe) -> (NetTx<CommandFrame>, NetRx<CommandFrame>) {
        (
            NetTx::new(Box::new(pipe.clone()), mac(b"k")),
            NetRx::new(Box::new(pipe.clone()), mac(b"k")),
        )
    }

    fn frame(seq: u64) -> CommandFrame {
        CommandFrame {
            seq,
            v: seq as f64 * 0.25,
            ..Default::default()
        }
    }

    #[test]
    fn typed_ends_round_trip_frames_in_order_and_keep_a_peeked_one() {
        let pipe = Pipe::default();
        let (tx, rx) = ends(&pipe);
        for seq in 0..3 {
            tx.send(&frame(seq)).unwrap();
        }
        assert!(rx.has_pending().unwrap());
        assert!(rx.block(Duration::ZERO).unwrap());
        let got: Vec<(u64, f64)> = std::iter::from_fn(|| rx.try_recv().unwrap())
            .map(|f| (f.seq, f.v))
            .collect();
        assert_eq!(got, [(0, 0.0), (1, 0.25), (2, 0.5)]);
        assert!(!rx.has_pending().unwrap());
        assert_eq!(rx.forged(), 0);
    }

    /// A sealed command frame as `tx` puts it (taken back off the end of the pipe).
    fn sealed(tx: &NetTx<CommandFrame>, pipe: &Pipe, f: &CommandFrame) -> Vec<u8> {
        tx.send(f).unwrap();
        pipe.0.lock().unwrap().pop_back().unwrap()
    }

    #[test]
    fn forged_replayed_and_malformed_messages_are_dropped_counted_and_never_fatal() {
        let pipe = Pipe::default();
        let (tx, rx) = ends(&pipe);
        let first = sealed(&tx, &pipe, &frame(0));
        let other_key = NetTx::<CommandFrame>::new(Box::new(pipe.clone()), mac(b"other"));
        let wrong_key = sealed(&other_key, &pipe, &frame(1));
        let mut flipped = first.clone();
        flipped[8] ^= 1;
        let mut unsealed = Vec::new();
        frame(1).encode(&mut unsealed);
        for bad in [
            Vec::new(),
            vec![0; 3],
            unsealed,
            flipped,
            wrong_key,
            vec![0; CommandFrame::LEN + SEAL_LEN],
        ] {
            pipe.put(bad).unwrap();
        }
        pipe.put(first.clone()).unwrap();
        // One more genuine frame, then the first again (replayed) and an older one.
        let second = sealed(&tx, &pipe, &frame(1));
        pipe.put(second.clone()).unwrap();
        pipe.put(first).unwrap();
        pipe.put(second).unwrap();
        let got: Vec<u64> = std::iter::from_fn(|| rx.try_recv().unwrap())
            .map(|f| f.seq)
            .collect();
        assert_eq!(got, [0, 1], "only the genuine frames, once each");
        assert_eq!(rx.forged(), 8, "six forged or malformed, two replayed");
        pipe.put(vec![1, 2, 3]).unwrap();
        assert!(!rx.has_pending().unwrap(), "a dropped message is no frame");
        pipe.put(vec![1, 2, 3]).unwrap();
        assert!(rx.block(Duration::ZERO).unwrap());
        assert!(rx.try_recv().unwrap().is_none());
        assert_eq!(rx.forged(), 10);
    }

    #[test]
    fn a_flood_of_bad_messages_fails_the_channel_naming_it() {
        let pipe = Pipe::default();
        let (tx, rx) = ends(&pipe);
        for _ in 0..FORGED_IN_A_ROW_LIMIT - 1 {
            pipe.put(vec![0; 5]).unwrap();
        }
        let genuine = sealed(&tx, &pipe, &frame(0));
        pipe.put(genuine).unwrap();
        assert_eq!(rx.try_recv().unwrap().map(|f| f.seq), Some(0));
        assert_eq!(rx.forged(), u64::from(FORGED_IN_A_ROW_LIMIT) - 1);
        for _ in 0..FORGED_IN_A_ROW_LIMIT - 1 {
            pipe.put(vec![0; 5]).unwrap();
        }
        assert!(
            rx.try_recv().unwrap().is_none(),
            "a genuine frame reset the row"
        );
        pipe.put(vec![0; 5]).unwrap();
        let e = format!("{:#}", rx.try_recv().unwrap_err());
        assert!(
            e.starts_with("pipe: 1000 frames in a row dropped") && !e.contains('\n'),
            "{e}"
        );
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
