//! One client's thread, once its handshake is done ([`crate::handshake`]): the greeting
//! (server info and advertise), then its requests and the frames of its subscriptions on a
//! non-blocking socket. A client has a budget: [`QUEUE`] messages queued by the hub and
//! [`WRITE_BUFFER`](crate::handshake::WRITE_BUFFER) bytes unsent on its socket; beyond it
//! loses its own messages (counted), and one that reads nothing for [`STALL`] is dropped.
//! Nothing it does reaches the loop.

use std::io::ErrorKind;
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tungstenite::{Error as WsError, Message};

pub use super::handshake::Ws;
use super::protocol::{self, Level};
use super::registry::{Outgoing, Registry};
use super::subscriptions::{Reply, Subscriptions};

/// Messages queued for one client before the hub drops its messages.
pub const QUEUE: usize = 4096;
/// How long a client thread waits for a message before it reads its socket again.
const POLL: Duration = Duration::from_millis(10);
/// Longest wait for a client's answer to the close at the end of the run (the run's end
/// waits for it: short).
const CLOSE_PATIENCE: Duration = Duration::from_millis(300);
/// A client whose write buffer stays full this long (it does not read) is dropped.
pub const STALL: Duration = Duration::from_secs(2);
/// Frames read from a client per poll (a flooding client cannot starve its writes).
const READS_PER_POLL: usize = 64;

/// The server's greeting: server info and advertise texts, and the advertised channel ids.
pub struct Hello {
    pub(crate) server_info: String,
    pub(crate) advertise: String,
    pub(crate) channels: Vec<u32>,
}

/// Serves one client, done with its handshake ([`crate::handshake`]), until it closes, it
/// stops reading for [`STALL`], or the run ends.
pub fn serve(mut ws: Ws, registry: Arc<Registry>, hello: Arc<Hello>) {
    let peer = ws.get_ref().peer_addr().ok();
    tracing::info!(?peer, "foxglove: client connected");
    let (tx, rx) = sync_channel(QUEUE);
    let Some(id) = registry.join(tx) else {
        return close(&mut ws);
    };
    let mut session = Session {
        subs: Subscriptions::default(),
        registry: Arc::clone(&registry),
        hello,
        stalled_since: None,
    };
    session.run(&mut ws, &rx);
    registry.leave(id);
    tracing::info!(?peer, "foxglove: client disconnected");
}

/// Whether a socket error only says "try again".
fn would_block(e: &WsError) -> bool {
    matches!(e, WsError::Io(io) if matches!(io.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted))
}

struct Session {
    subs: Subscriptions,
    registry: Arc<Registry>,
    hello: Arc<Hello>,
    /// Since when the client's write buffer has been full (None: it takes what is sent).
    stalled_since: Option<Instant>,
}

impl Session {
    fn run(&mut self, ws: &mut Ws, rx: &Receiver<Arc<Outgoing>>) {
        loop {
            if !self.read(ws) {
                return;
            }
            let first = match rx.recv_timeout(POLL) {
                Ok(m) => Some(m),
                Err(RecvTimeoutError::Timeout) => None,
                // The run ended and the queue is drained.
                Err(RecvTimeoutError::Disconnected) => return close(ws),
            };
            for m in first.into_iter().chain(rx.try_iter()) {
                if !self.forward(ws, &m) {
                    return;
                }
            }
            if matches!(ws.flush(), Err(e) if !would_block(&e)) {
                return;
            }
        }
    }

    /// Reads what the client sent; false when the connection is gone.
    fn read(&mut self, ws: &mut Ws) -> bool {
        for _ in 0..READS_PER_POLL {
            let text = match ws.read() {
                Ok(Message::Text(t)) => t.to_string(),
                Ok(Message::Binary(_)) => {
                    self.status(ws, "binary client messages are not supported");
                    continue;
                }
                Ok(_) => continue,
                Err(e) if would_block(&e) => return true,
                Err(_) => return false,
            };
            let replies = match protocol::parse_client(&text) {
                Ok(op) => {
                    let known = |c| self.hello.channels.contains(&c);
                    self.subs.apply(op, known)
                }
                Err(e) => vec![Reply::Status(Level::Error, e.to_string())],
            };
            for r in replies {
                self.reply(ws, r);
            }
        }
        true
    }

    fn reply(&mut self, ws: &mut Ws, r: Reply) {
        match r {
            Reply::Status(level, text) => {
                tracing::debug!("foxglove: telling a client: {text}");
                self.write(ws, Message::text(protocol::status(level, &text)));
            }
            Reply::Subscribed(channel) => {
                self.registry.subscribed();
                if let Some(m) = self.registry.latched(channel) {
                    self.forward(ws, &m);
                }
            }
        }
    }

    fn status(&mut self, ws: &mut Ws, text: &str) {
        self.reply(ws, Reply::Status(Level::Error, text.to_string()));
    }

    /// Writes `m` if the client subscribed to its channel; false when the connection is gone.
    fn forward(&mut self, ws: &mut Ws, m: &Outgoing) -> bool {
        match self.subs.of_channel(m.channel) {
            Some(sub) => {
                let frame = protocol::message_data(sub, m.log_ns, &m.payload);
                self.write(ws, Message::binary(frame))
            }
            None => true,
        }
    }

    /// Queues a message on the socket; a full write buffer drops it (counted), and a client
    /// whose buffer stayed full for [`STALL`] is dropped (false, as for a closed one).
    fn write(&mut self, ws: &mut Ws, msg: Message) -> bool {
        match ws.write(msg) {
            Ok(()) => {
                self.stalled_since = None;
                true
            }
            Err(WsError::WriteBufferFull(_)) => {
                self.registry
                    .dropped_messages
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                let since = *self.stalled_since.get_or_insert_with(Instant::now);
                if since.elapsed() >= STALL {
                    tracing::warn!("foxglove: a client read nothing for {STALL:?}; dropped");
                    return false;
                }
                true
            }
            Err(e) => would_block(&e),
        }
    }
}

/// Sends a close frame and waits (a bounded time) for the client's answer.
fn close(ws: &mut Ws) {
    let until = Instant::now() + CLOSE_PATIENCE;
    let _ = ws.close(None);
    while Instant::now() < until {
        match ws.read() {
            Err(e) if would_block(&e) => {
                let _ = ws.flush();
                std::thread::sleep(POLL);
            }
            Err(_) => return,
            Ok(_) => {}
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::net::{TcpListener, TcpStream};
    use tungstenite::protocol::{Role, WebSocketConfig};
    use tungstenite::WebSocket;

    #[test]
    fn a_client_that_never_reads_is_dropped_after_its_stall() {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let _never_reads = TcpStream::connect(listener.local_addr().unwrap()).unwrap();
        let (stream, _) = listener.accept().unwrap();
        stream.set_nonblocking(true).unwrap();
        let config =
            WebSocketConfig::default().max_write_buffer_size(crate::handshake::WRITE_BUFFER);
        let mut ws = WebSocket::from_raw_socket(stream, Role::Server, Some(config));
        let mut session = Session {
            subs: Subscriptions::default(),
            registry: Arc::new(Registry::default()),
            hello: Arc::new(Hello {
                server_info: String::new(),
                advertise: String::new(),
                channels: Vec::new(),
            }),
            stalled_since: None,
        };
        let started = Instant::now();
        let payload = vec![0u8; 64 << 10];
        while session.write(&mut ws, Message::binary(payload.clone())) {
            let _ = ws.flush();
            assert!(started.elapsed() < Duration::from_secs(60), "never dropped");
            std::thread::sleep(Duration::from_millis(1));
        }
        assert!(started.elapsed() >= STALL);
        assert!(
            session
                .registry
                .dropped_messages
                .load(std::sync::atomic::Ordering::Relaxed)
                > 0
        );
    }
}
