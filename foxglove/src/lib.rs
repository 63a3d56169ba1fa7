//! A live view of a running loop in Foxglove: a WebSocket server speaking the Foxglove
//! WebSocket protocol (subprotocol `foxglove.websocket.v1`) that serves the same topics,
//! schemas and JSON messages as a recording (`cpsloop::record`), so one Foxglove layout
//! (`docs/foxglove-layout.json`) works on the live loop and on an MCAP file.
//!
//! How it runs beside the loop (see the README section "Watching a loop live in Foxglove"):
//! - the [`LiveTap`] runs on the launcher's telemetry thread: per step it reads the clock,
//!   decimates to at most `rate_hz` steps per second (plus ETM events and profile swaps at
//!   the same rate) and hands the admitted frames to the hub thread through a bounded queue,
//!   dropping (and counting) a frame when the hub falls behind; it never blocks the loop;
//! - the hub thread builds the messages and hands each connected client its copy through the
//!   client's own bounded queue (dropped and counted when the client falls behind);
//! - the accept thread does every handshake, non-blocking, each within a 2 s deadline for the
//!   whole handshake, so connections that trickle their request hold no thread and no client
//!   slot, and never hold up the end of the run;
//! - one thread per client (at most 32) answers `subscribe`/`unsubscribe` and writes the
//!   frames of its subscriptions on a non-blocking socket, within a budget (a bounded queue
//!   and write buffer), so a client that reads slowly only loses its own messages and one
//!   that reads nothing for 2 s is dropped; at the end each is closed within 300 ms.
//!
//! Why a small protocol implementation over `tungstenite` rather than the `foxglove` SDK
//! crate: the SDK's default features pull in `aws-lc-rs` (cmake and a C toolchain build),
//! zstd and lz4 through its own `mcap`, tokio and tokio-tungstenite, and it needs Rust 1.88
//! (this workspace builds with 1.85). The part of the protocol a live plot needs (server info,
//! advertise, subscribe, unsubscribe, status, message data) is a few hundred lines on sync
//! `tungstenite` (default `handshake` feature only: pure Rust, no TLS) and std threads.
#![warn(missing_docs)]

pub mod addr;
pub mod channels;
pub mod client;
pub mod decimate;
pub mod handshake;
pub mod hub;
pub mod protocol;
pub mod registry;
pub mod server;
pub mod subscriptions;
pub mod tap;

pub use addr::{parse_addr, AddrError, DEFAULT_ADDR, DEFAULT_ADDR_TEXT};
pub use hub::LiveInfo;
pub use server::{FoxgloveError, Options, Server, Stats};
pub use tap::LiveTap;
