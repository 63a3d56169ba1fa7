//! `cpsloop bench`: the real three-process loop against its transport floor, measured side by
//! side in one run.
//!
//! Per wait strategy (lockstep): the real loop (`launcher::run`), its floor over iceoryx2 (the
//! same role processes, driver and waits with roles that do no work, in three
//! `cpsloop bench-child` processes), and the same floor over Unix datagram sockets.
//! Then the realtime loop over a grid of rates × loads × wait strategies, each run beside the
//! wake-up floor measured during it, `sim` throughput against lockstep throughput, the memory
//! of one loop, and the payload sweep (the bare loop with frames of 64 B to 1 MiB, iceoryx2
//! against a Unix stream).
//! [`run`] writes DIR/bench.json, DIR/bench.md and (with a sweep) DIR/bench.png atomically;
//! [`check`] compares a run with a saved bench.json.

#![warn(missing_docs)]

mod args;
mod binaries;
pub mod check;
mod child;
mod children;
mod floor;
mod lockstep;
mod mac_cost;
mod machine;
mod memory;
mod payload;
mod real;
mod realtime;
mod recording;
pub mod report;
mod run;
pub mod table;
mod throughput;
mod wakeup;
pub mod zenoh;

pub use args::BenchArgs;
pub use child::{child, BenchChildArgs, Role, Transport};
pub use payload::frame::parse_size as parse_frame_size;
pub use run::{load_report, run};
