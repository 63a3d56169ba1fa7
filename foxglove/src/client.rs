//! One client's thread: the handshake (subprotocol `foxglove.websocket.v1`), server info and
//! advertise, then its requests and the frames of its subscriptions on a non-blocking
//! socket. A client that does not read fills its own write buffer and queue, and loses its
//! own messages (counted); nothing it does reaches the loop.

use std::io::ErrorKind;
use std::net::TcpStream;
use std::sync::mpsc::{sync_channel, Receiver, RecvTimeoutError};
use std::sync::Arc;
use std::time::{Duration, Instant};

use tungstenite::handshake::server::{ErrorResponse, Request, Response};
use tungstenite::http::{HeaderValue, StatusCode};
use tungstenite::protocol::WebSocketConfig;
use tungstenite::{Error as WsError, Message, WebSocket};

use super::protocol::{self, Level, SUBPROTOCOL};
use super::registry::{Outgoing, Registry};
use super::subscriptions::{Reply, Subscriptions};

/// Messages queued for one client before the hub drops its messages.
const QUEUE: usize = 4096;
/// How long a client thread waits for a message before it reads its socket again.
const POLL: Duration = Duration::from_millis(10);
/// Longest time a handshake (or one blocking write of the greeting) may take.
const PATIENCE: Duration = Duration::from_secs(5);
/// Longest wait for a client's answer to the close at the end of the run.
const CLOSE_PATIENCE: Duration = Duration::from_secs(2);
/// Frames read from a client per poll (a flooding client cannot starve its writes).
const READS_PER_POLL: usize = 64;

/// The server's greeting: server info and advertise texts, and the advertised channel ids.
pub struct Hello {
    pub(crate) server_info: String,
    pub(crate) advertise: String,
    pub(crate) channels: Vec<u32>,
}

type Ws = WebSocket<TcpStream>;

/// Serves one accepted connection until it closes or the run ends.
pub fn serve(stream: TcpStream, registry: Arc<Registry>, hello: Arc<Hello>) {
    let peer = stream.peer_addr().ok();
    let mut ws = match handshake(stream, &hello) {
        Ok(ws) => ws,
        Err(e) => {
            tracing::warn!(?peer, "foxglove: a connection failed its handshake: {e}");
            return;
        }
    };
    tracing::info!(?peer, "foxglove: client connected");
    let (tx, rx) = sync_channel(QUEUE);
    let Some(id) = registry.join(tx) else {
        return close(&mut ws);
    };
    let mut session = Session {
        subs: Subscriptions::default(),
        registry: Arc::clone(&registry),
        hello,
    };
    session.run(&mut ws, &rx);
    registry.leave(id);
    tracing::info!(?peer, "foxglove: client disconnected");
}

/// Accepts the WebSocket of `stream` and sends the greeting; then the socket is non-blocking.
fn handshake(stream: TcpStream, hello: &Hello) -> Result<Ws, String> {
    let setup = |s: &TcpStream| -> std::io::Result<()> {
        s.set_nodelay(true)?;
        s.set_read_timeout(Some(PATIENCE))?;
        s.set_write_timeout(Some(PATIENCE))
    };
    setup(&stream).map_err(|e| e.to_string())?;
    let config = WebSocketConfig::default()
        .max_write_buffer_size(4 << 20)
        .max_message_size(Some(1 << 20))
        .max_frame_size(Some(1 << 20));
    let mut ws = tungstenite::accept_hdr_with_config(stream, choose_subprotocol, Some(config))
        .map_err(|e| e.to_string())?;
    ws.send(Message::text(hello.server_info.clone()))
        .and_then(|()| ws.send(Message::text(hello.advertise.clone())))
        .map_err(|e| e.to_string())?;
    ws.get_mut()
        .set_nonblocking(true)
        .map_err(|e| e.to_string())?;
    Ok(ws)
}

/// Selects `foxglove.websocket.v1`, or refuses a client that does not offer it.
fn choose_subprotocol(req: &Request, mut resp: Response) -> Result<Response, ErrorResponse> {
    let offered = req
        .headers()
        .get_all("Sec-WebSocket-Protocol")
        .iter()
        .filter_map(|v| v.to_str().ok())
        .flat_map(|v| v.split(','))
        .any(|p| p.trim() == SUBPROTOCOL);
    if offered {
        resp.headers_mut().insert(
            "Sec-WebSocket-Protocol",
            HeaderValue::from_static(SUBPROTOCOL),
        );
        Ok(resp)
    } else {
        let mut e = ErrorResponse::new(Some(format!(
            "this server speaks the WebSocket subprotocol {SUBPROTOCOL} only\n"
        )));
        *e.status_mut() = StatusCode::BAD_REQUEST;
        Err(e)
    }
}

/// Whether a socket error only says "try again".
fn would_block(e: &WsError) -> bool {
    matches!(e, WsError::Io(io) if matches!(io.kind(), ErrorKind::WouldBlock | ErrorKind::TimedOut | ErrorKind::Interrupted))
}

struct Session {
    subs: Subscriptions,
    registry: Arc<Registry>,
    hello: Arc<Hello>,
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

    /// Queues a message on the socket; a full write buffer drops it (counted).
    fn write(&mut self, ws: &mut Ws, msg: Message) -> bool {
        match ws.write(msg) {
            Ok(()) => true,
            Err(WsError::WriteBufferFull(_)) => {
                self.registry
                    .dropped_messages
                    .fetch_add(1, std::sync::atomic::Ordering::Relaxed);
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
