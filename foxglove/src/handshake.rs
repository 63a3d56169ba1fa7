//! The WebSocket handshakes in progress, all on the accept thread and non-blocking: each has
//! [`HANDSHAKE_DEADLINE`] for the whole handshake (not per read), and at most
//! [`MAX_HANDSHAKES`] are in progress (a new connection beyond that pushes out the oldest).
//! A connection that trickles its request holds no thread and no client slot, so it can
//! neither keep honest clients out nor hold up the end of the run.

use std::collections::VecDeque;
use std::net::{SocketAddr, TcpStream};
use std::time::{Duration, Instant};

use tungstenite::handshake::server::{ErrorResponse, Request, Response, ServerHandshake};
use tungstenite::handshake::{HandshakeError, MidHandshake};
use tungstenite::http::{HeaderValue, StatusCode};
use tungstenite::protocol::WebSocketConfig;
use tungstenite::{Message, WebSocket};

use super::client::Hello;
use super::protocol::SUBPROTOCOL;

/// Longest time a whole handshake may take, from the connection's accept.
pub const HANDSHAKE_DEADLINE: Duration = Duration::from_secs(2);
/// Handshakes in progress at once.
pub const MAX_HANDSHAKES: usize = 64;
/// Bytes a client's socket may hold unsent (its write buffer; beyond, its messages drop).
pub const WRITE_BUFFER: usize = 1 << 20;

type Choose = fn(&Request, Response) -> Result<Response, ErrorResponse>;
type Mid = MidHandshake<ServerHandshake<TcpStream, Choose>>;

/// A connection done with its handshake, greeted (server info and advertise queued).
pub type Ws = WebSocket<TcpStream>;

/// The handshakes in progress.
#[derive(Default)]
pub struct Handshakes {
    pending: VecDeque<(Mid, SocketAddr, Instant)>,
}

impl Handshakes {
    /// Starts the handshake of an accepted connection (non-blocking); returns it at once
    /// when the request had already arrived whole.
    pub fn start(&mut self, stream: TcpStream, peer: SocketAddr, hello: &Hello) -> Option<Ws> {
        if let Err(e) = stream
            .set_nonblocking(true)
            .and_then(|()| stream.set_nodelay(true))
        {
            tracing::warn!(%peer, "foxglove: a connection cannot be set up: {e}");
            return None;
        }
        let config = WebSocketConfig::default()
            .max_write_buffer_size(WRITE_BUFFER)
            .max_message_size(Some(1 << 20))
            .max_frame_size(Some(1 << 20));
        let first = ServerHandshake::start(stream, choose_subprotocol as Choose, Some(config));
        self.advance(first.handshake(), peer, Instant::now(), hello)
    }

    /// Goes on with every handshake in progress; returns those that completed. Those past
    /// their deadline are closed.
    pub fn poll(&mut self, hello: &Hello) -> Vec<Ws> {
        let mut done = Vec::new();
        for (mid, peer, started) in std::mem::take(&mut self.pending) {
            if started.elapsed() >= HANDSHAKE_DEADLINE {
                tracing::warn!(%peer, "foxglove: handshake not done within {HANDSHAKE_DEADLINE:?}; closed");
                continue;
            }
            done.extend(self.advance(mid.handshake(), peer, started, hello));
        }
        done
    }

    /// Handshakes in progress.
    pub fn len(&self) -> usize {
        self.pending.len()
    }

    /// Whether no handshake is in progress.
    pub fn is_empty(&self) -> bool {
        self.pending.is_empty()
    }

    fn advance(
        &mut self,
        step: Result<Ws, HandshakeError<ServerHandshake<TcpStream, Choose>>>,
        peer: SocketAddr,
        started: Instant,
        hello: &Hello,
    ) -> Option<Ws> {
        match step {
            Ok(ws) => greet(ws, hello),
            Err(HandshakeError::Interrupted(mid)) => {
                if self.pending.len() >= MAX_HANDSHAKES {
                    if let Some((_, old, _)) = self.pending.pop_front() {
                        tracing::warn!(peer = %old, "foxglove: {MAX_HANDSHAKES} handshakes in progress; the oldest closed");
                    }
                }
                self.pending.push_back((mid, peer, started));
                None
            }
            Err(HandshakeError::Failure(e)) => {
                tracing::warn!(%peer, "foxglove: a connection failed its handshake: {e}");
                None
            }
        }
    }
}

/// Queues the greeting (server info, advertise); the client's thread sends it.
fn greet(mut ws: Ws, hello: &Hello) -> Option<Ws> {
    let queued = ws
        .write(Message::text(hello.server_info.clone()))
        .and_then(|()| ws.write(Message::text(hello.advertise.clone())));
    match queued {
        Ok(()) => Some(ws),
        Err(e) => {
            tracing::warn!("foxglove: greeting a client: {e}");
            None
        }
    }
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
