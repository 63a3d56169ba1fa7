//! The live-view server: binds, accepts clients (one thread each) and, once the run is
//! known, starts the hub and returns the tap for the launcher. The library entry point of
//! `run --foxglove` (and of any other command that has a [`Tap`] to feed).
//!
//! [`Tap`]: cpsloop_runtime::tap::Tap

use std::net::{SocketAddr, TcpListener};
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::mpsc::sync_channel;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use super::client::{self, Hello};
use super::handshake::Handshakes;
use super::hub::{Hub, LiveInfo};
use super::registry::Registry;
use super::tap::{Admission, LiveTap};
use super::{channels, protocol};

/// Frames queued from the tap to the hub before the tap drops frames.
const FEED_QUEUE: usize = 1024;
/// Clients served at once, once done with their handshakes; more are closed at once (each
/// costs a thread). Handshakes in progress take no slot.
const MAX_CLIENTS: usize = 32;
/// How often the accept loop looks for a connection (and for the end of the run).
const ACCEPT_POLL: Duration = Duration::from_millis(20);

/// Options of a live view.
#[derive(Debug, Clone)]
pub struct Options {
    /// At most this many steps per second are shown (and as many ETM events between them).
    pub rate_hz: u32,
    /// The server name Foxglove shows.
    pub name: String,
}

impl Default for Options {
    fn default() -> Self {
        Self {
            rate_hz: 100,
            name: "cpsloop".into(),
        }
    }
}

/// Why a live view could not start.
#[derive(Debug, thiserror::Error)]
pub enum FoxgloveError {
    /// The address cannot be listened on.
    #[error("cannot listen on {addr}: {source}")]
    Bind {
        /// The address.
        addr: SocketAddr,
        /// Why not.
        source: std::io::Error,
    },
    /// A thread of the live view could not be started.
    #[error("starting a live-view thread: {0}")]
    Thread(std::io::Error),
    /// [`Server::tap`] was called a second time.
    #[error("the live view already feeds a run (one tap per server)")]
    AlreadyTapped,
}

/// What a finished live view did.
#[derive(Debug, Clone, Copy, Default)]
pub struct Stats {
    /// Clients that connected.
    pub clients: u64,
    /// Admitted frames the hub had no room for.
    pub dropped_frames: u64,
    /// Messages a slow client had no room for.
    pub dropped_messages: u64,
}

/// A running live view. Drop (or [`finish`](Server::finish)) it after the tap it gave.
pub struct Server {
    addr: SocketAddr,
    opts: Options,
    registry: Arc<Registry>,
    dropped_frames: Arc<AtomicU64>,
    accept: Option<JoinHandle<()>>,
    hub: Option<JoinHandle<()>>,
}

impl Server {
    /// Listens on `addr` (a non-loopback address is logged as a warning: anyone who can
    /// reach it can watch) and accepts clients; they see channels, and data once [`tap`]ped.
    ///
    /// [`tap`]: Server::tap
    pub fn start(addr: SocketAddr, opts: Options) -> Result<Self, FoxgloveError> {
        let bind = |source| FoxgloveError::Bind { addr, source };
        let listener = TcpListener::bind(addr).map_err(bind)?;
        listener.set_nonblocking(true).map_err(bind)?;
        let addr = listener.local_addr().map_err(bind)?;
        if !addr.ip().is_loopback() {
            tracing::warn!(
                "the Foxglove live view listens beyond this machine: anyone on the network \
                 who can reach {addr} can watch the loop"
            );
        }
        let registry = Arc::new(Registry::default());
        let chans = channels::all();
        let session = format!(
            "{}-{}",
            std::process::id(),
            cpsloop_runtime::ipc::clock::now_ns()
        );
        let hello = Arc::new(Hello {
            server_info: protocol::server_info(&opts.name, &session),
            advertise: protocol::advertise(&chans),
            channels: chans.iter().map(|c| c.id).collect(),
        });
        let r = Arc::clone(&registry);
        let accept = std::thread::Builder::new()
            .name("foxglove-accept".into())
            .spawn(move || accept_loop(&listener, &r, &hello))
            .map_err(FoxgloveError::Thread)?;
        Ok(Self {
            addr,
            opts,
            registry,
            dropped_frames: Arc::default(),
            accept: Some(accept),
            hub: None,
        })
    }

    /// The address it listens on (the port chosen when 0 was asked for).
    pub fn local_addr(&self) -> SocketAddr {
        self.addr
    }

    /// Starts serving the run `info` describes; returns the tap to give its recorder.
    pub fn tap(&mut self, info: LiveInfo) -> Result<LiveTap, FoxgloveError> {
        if self.hub.is_some() {
            return Err(FoxgloveError::AlreadyTapped);
        }
        let (tx, rx) = sync_channel(FEED_QUEUE);
        let hub = Hub::new(info, Arc::clone(&self.registry));
        self.hub = Some(
            std::thread::Builder::new()
                .name("foxglove-hub".into())
                .spawn(move || hub.run(rx))
                .map_err(FoxgloveError::Thread)?,
        );
        Ok(LiveTap {
            tx,
            admission: Admission::new(self.opts.rate_hz),
            dropped: Arc::clone(&self.dropped_frames),
            now: cpsloop_runtime::ipc::clock::now_ns,
        })
    }

    /// Waits until a client subscribed to a channel, at most `timeout`; whether one did.
    pub fn wait_for_subscriber(&self, timeout: Duration) -> bool {
        let until = Instant::now() + timeout;
        while self.registry.subscriptions() == 0 {
            if Instant::now() >= until {
                return false;
            }
            std::thread::sleep(ACCEPT_POLL);
        }
        true
    }

    /// Serves what is queued, closes every client and says what the view did. Call once the
    /// tap was dropped (the recorder's end), which lets the hub finish.
    pub fn finish(mut self) -> Stats {
        self.stop();
        Stats {
            clients: self.registry.clients_served.load(Ordering::Relaxed),
            dropped_frames: self.dropped_frames.load(Ordering::Relaxed),
            dropped_messages: self.registry.dropped_messages.load(Ordering::Relaxed),
        }
    }

    fn stop(&mut self) {
        if let Some(hub) = self.hub.take() {
            let _ = hub.join();
        }
        self.registry.close();
        if let Some(accept) = self.accept.take() {
            let _ = accept.join();
        }
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        self.stop();
    }
}

/// Accepts connections and does their handshakes ([`Handshakes`], on this thread) until the
/// run ends; each client done with its handshake gets a thread, at most [`MAX_CLIENTS`] at
/// once. Then waits for the client threads, which close their clients within a bounded time.
fn accept_loop(listener: &TcpListener, registry: &Arc<Registry>, hello: &Arc<Hello>) {
    let mut clients: Vec<JoinHandle<()>> = Vec::new();
    let mut handshakes = Handshakes::default();
    while !registry.closing() {
        let mut ready = handshakes.poll(hello);
        loop {
            match listener.accept() {
                Ok((stream, peer)) => ready.extend(handshakes.start(stream, peer, hello)),
                Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => break,
                Err(e) => {
                    tracing::warn!("foxglove: accepting a connection: {e}");
                    break;
                }
            }
        }
        clients.retain(|t| !t.is_finished());
        for ws in ready {
            if clients.len() >= MAX_CLIENTS {
                tracing::warn!("foxglove: {MAX_CLIENTS} clients already; closed");
                continue;
            }
            let (r, h) = (Arc::clone(registry), Arc::clone(hello));
            let spawned = std::thread::Builder::new()
                .name("foxglove-client".into())
                .spawn(move || client::serve(ws, r, h));
            match spawned {
                Ok(t) => clients.push(t),
                Err(e) => tracing::warn!("foxglove: no thread for a client: {e}"),
            }
        }
        std::thread::sleep(ACCEPT_POLL);
    }
    // Handshakes in progress are closed with the run.
    drop(handshakes);
    for t in clients {
        let _ = t.join();
    }
}
