//! The Zenoh transport: one session per role process, one publisher or subscriber per data
//! channel on the key expression `cpsloop/<loop id>/<channel>` (the iceoryx2 service names),
//! frames in the fixed little-endian layout of [`super::wire`], sealed ([`super::auth`]). Publishers are reliable
//! (Zenoh's default) and block under congestion, as lockstep needs; subscribers queue into a
//! FIFO that [`BytesRx::try_take`] polls and [`BytesRx::wait`] waits on. Liveliness tokens
//! ([`super::zenoh_peers`]) show the peers; a second publisher on a channel ends the wait for
//! the peers, and after step 0 fails the channel's subscriber at its next frame.

use std::sync::Arc;
use std::time::Duration;

use anyhow::{anyhow, bail, Result};
use cpsloop_common::naming::{loop_prefix, service_name, Channel};
use zenoh::handlers::{FifoChannel, FifoChannelHandler};
use zenoh::liveliness::LivelinessToken;
use zenoh::pubsub::{Publisher, Subscriber};
use zenoh::qos::CongestionControl;
use zenoh::sample::{Sample, SampleKind};
use zenoh::{Session, Wait};

use super::auth::{ChannelMac, FrameKey};
use super::network::{BytesRx, BytesTx, NetRx, NetTx, NetworkSession};
use super::opts::{zenoh_why, TransportOpts};
use super::wire::WireFrame;
use super::zenoh_peers::{alive_key, publisher_key, Change, Peers};

/// Frames a subscriber queues before Zenoh's reception blocks (back-pressure).
const FIFO_FRAMES: usize = 256;

/// How long a role waits for its session to close at its end. Zenoh's close can hang until
/// its own 10 s timeout (a peer closing at the same moment; eclipse-zenoh/zenoh#2675, #1267),
/// which would hold a finished role past the launcher's exit grace. Every frame is out by
/// then, so the process exits and its sockets close with it.
const CLOSE_BOUND: Duration = Duration::from_millis(500);

/// Errors of opening a session or declaring on it.
#[derive(Debug, thiserror::Error)]
pub enum ZenohError {
    /// A bad transport option.
    #[error(transparent)]
    Options(#[from] super::opts::TransportOptError),
    /// The session did not open (Zenoh's reason).
    #[error("opening the zenoh session: {0}")]
    Open(String),
    /// A publisher, subscriber or token could not be declared.
    #[error("declaring {what} on {key}: {why}")]
    Declare {
        /// What was declared.
        what: &'static str,
        /// The key expression.
        key: String,
        /// Zenoh's reason.
        why: String,
    },
}

fn declare_err<'a>(
    what: &'static str,
    key: &'a str,
) -> impl FnOnce(zenoh::Error) -> ZenohError + 'a {
    move |e| ZenohError::Declare {
        what,
        key: key.to_string(),
        why: zenoh_why(&e),
    }
}

/// One role's Zenoh session in loop `loop_id`, with its liveliness token and the loop's
/// live tokens.
pub struct ZenohLoop {
    session: Session,
    loop_id: String,
    peers: Arc<Peers>,
    /// The liveliness token and the token subscriber: `None` only once dropped.
    declared: Option<(LivelinessToken, Subscriber<()>)>,
}

impl ZenohLoop {
    /// Opens the session `opts` describe and declares `role`'s liveliness token.
    pub fn open(opts: &TransportOpts, loop_id: &str, role: &str) -> Result<Self, ZenohError> {
        let config = opts.zenoh_config()?;
        let session = zenoh::open(config)
            .wait()
            .map_err(|e| ZenohError::Open(zenoh_why(&e)))?;
        let zid = session.zid().to_string();
        let peers = Arc::new(Peers::new(loop_id));
        let all = format!("{}**", loop_prefix(Some(loop_id)));
        let seen = peers.clone();
        let watch = session
            .liveliness()
            .declare_subscriber(&all)
            .history(true)
            .callback(move |s: Sample| {
                let change = match s.kind() {
                    SampleKind::Put => Change::Put,
                    SampleKind::Delete => Change::Delete,
                };
                seen.update(s.key_expr().as_str(), change);
            })
            .wait()
            .map_err(declare_err("a liveliness subscriber", &all))?;
        let key = alive_key(loop_id, role, &zid);
        let alive = session
            .liveliness()
            .declare_token(&key)
            .wait()
            .map_err(declare_err("a liveliness token", &key))?;
        tracing::info!(loop_id, role, zid, "zenoh session open");
        Ok(Self {
            session,
            loop_id: loop_id.to_string(),
            peers,
            declared: Some((alive, watch)),
        })
    }

    /// The session's Zenoh id (as its liveliness tokens and a refusal name it).
    pub fn zid(&self) -> String {
        self.session.zid().to_string()
    }

    /// What the session sees of the loop.
    pub fn peers(&self) -> &Peers {
        &self.peers
    }

    /// Fails when a channel has two publishers (a second controller, say), naming them.
    pub fn check_unique_publishers(&self) -> Result<()> {
        match self.peers.refusal() {
            Some(why) => bail!("{why}"),
            None => Ok(()),
        }
    }

    /// The publisher of `channel`, with its liveliness token.
    pub fn bytes_publisher(&self, channel: Channel) -> Result<ZenohTx, ZenohError> {
        let key = service_name(&self.loop_id, channel);
        let publisher = self
            .session
            .declare_publisher(key.clone())
            .congestion_control(CongestionControl::Block)
            .express(true)
            .wait()
            .map_err(declare_err("a publisher", &key))?;
        let tk = publisher_key(&self.loop_id, channel, &self.session.zid().to_string());
        let token = self
            .session
            .liveliness()
            .declare_token(&tk)
            .wait()
            .map_err(declare_err("a liveliness token", &tk))?;
        Ok(ZenohTx {
            publisher,
            _token: token,
            _session: self.session.clone(),
            key,
        })
    }

    /// The subscriber of `channel`.
    pub fn bytes_subscriber(&self, channel: Channel) -> Result<ZenohRx, ZenohError> {
        let key = service_name(&self.loop_id, channel);
        let sub = self
            .session
            .declare_subscriber(key.clone())
            .with(FifoChannel::new(FIFO_FRAMES))
            .wait()
            .map_err(declare_err("a subscriber", &key))?;
        Ok(ZenohRx {
            sub,
            _session: self.session.clone(),
            peers: self.peers.clone(),
            channel,
            key,
        })
    }

    /// The typed publisher of `channel` (frames of type `T`, sealed with `key`).
    pub fn publisher<T: WireFrame>(
        &self,
        channel: Channel,
        key: &FrameKey,
    ) -> Result<NetTx<T>, ZenohError> {
        let mac = ChannelMac::new(key, &self.loop_id, channel);
        Ok(NetTx::new(Box::new(self.bytes_publisher(channel)?), mac))
    }

    /// The typed subscriber of `channel` (frames of type `T`, checked with `key`).
    pub fn subscriber<T: WireFrame>(
        &self,
        channel: Channel,
        key: &FrameKey,
    ) -> Result<NetRx<T>, ZenohError> {
        let mac = ChannelMac::new(key, &self.loop_id, channel);
        Ok(NetRx::new(Box::new(self.bytes_subscriber(channel)?), mac))
    }
}

impl NetworkSession for ZenohLoop {
    fn id(&self) -> String {
        self.zid()
    }
    fn publisher(&self, channel: Channel) -> Result<Box<dyn BytesTx>> {
        Ok(Box::new(self.bytes_publisher(channel)?))
    }
    fn subscriber(&self, channel: Channel) -> Result<Box<dyn BytesRx>> {
        Ok(Box::new(self.bytes_subscriber(channel)?))
    }
    fn duplicate(&self) -> bool {
        self.peers.duplicate().is_some()
    }
    fn check_unique_publishers(&self) -> Result<()> {
        ZenohLoop::check_unique_publishers(self)
    }
}

/// Sending side of a channel over Zenoh.
pub struct ZenohTx {
    publisher: Publisher<'static>,
    _token: LivelinessToken,
    _session: Session,
    key: String,
}

impl BytesTx for ZenohTx {
    fn put(&self, bytes: Vec<u8>) -> Result<()> {
        self.publisher
            .put(bytes)
            .wait()
            .map_err(|e| anyhow!("publishing on {}: {e}", self.key))
    }
    /// 1 when a subscriber matches the channel, else 0 (Zenoh does not count them).
    fn subscribers(&self) -> usize {
        self.publisher
            .matching_status()
            .wait()
            .map_or(0, |m| usize::from(m.matching()))
    }
}

impl Drop for ZenohLoop {
    /// Undeclares the token and closes the session on a thread of its own, waiting at most
    /// [`CLOSE_BOUND`] for it.
    fn drop(&mut self) {
        let session = self.session.clone();
        let declared = self.declared.take();
        let (done, closed) = std::sync::mpsc::channel();
        let closer = std::thread::Builder::new()
            .name("zenoh-close".into())
            .spawn(move || {
                drop(declared);
                let _ = done.send(session.close().wait().map_err(|e| zenoh_why(&e)));
            });
        if let Err(e) = closer {
            tracing::warn!("no thread to close the zenoh session on: {e}");
            return;
        }
        match closed.recv_timeout(CLOSE_BOUND) {
            Ok(Ok(())) => {}
            Ok(Err(why)) => {
                tracing::warn!(loop_id = self.loop_id, "closing the zenoh session: {why}")
            }
            Err(_) => tracing::warn!(
                loop_id = self.loop_id,
                "the zenoh session did not close within {CLOSE_BOUND:?}; left to the process's exit"
            ),
        }
    }
}

/// Receiving side of a channel over Zenoh.
pub struct ZenohRx {
    sub: Subscriber<FifoChannelHandler<Sample>>,
    _session: Session,
    peers: Arc<Peers>,
    channel: Channel,
    key: String,
}

impl BytesRx for ZenohRx {
    fn try_take(&self) -> Result<Option<Vec<u8>>> {
        if let Some(why) = self.peers.refusal_on(self.channel) {
            bail!("{why}");
        }
        match self.sub.handler().try_recv() {
            Ok(s) => Ok(s.map(|s| s.payload().to_bytes().into_owned())),
            Err(e) => Err(anyhow!("receiving on {}: {e}", self.key)),
        }
    }

    fn wait(&self, slice: Duration) -> Result<Option<Vec<u8>>> {
        match self.sub.handler().recv_timeout(slice) {
            Ok(s) => Ok(s.map(|s| s.payload().to_bytes().into_owned())),
            Err(e) => Err(anyhow!("waiting on {}: {e}", self.key)),
        }
    }

    /// Live publishers on the channel (by their liveliness tokens).
    fn publishers(&self) -> usize {
        self.peers.publishers(self.channel)
    }

    fn key(&self) -> &str {
        &self.key
    }
}
