//! cpsloop-runtime: the loop of the paper's controller, switched plant and deception attacker,
//! run in one process ([`sim`]) or as three processes ([`launcher`], [`proc`]).
//!
//! - [`runtime`]: the roles (pure `step` types over the `plant`, `attacker` and `controller`
//!   crates), one runner that drives the sequence protocol over a transport, and the
//!   transports (in-memory, iceoryx2, Unix datagram).
//! - [`proc`]: a role's process (ports, connection waits, roll call, scenario check).
//! - [`launcher`]: starts, supervises and records the three role processes of one loop.
//! - [`swap`]: the attacker's hot-swap service and its client.
//! - [`ipc`]: iceoryx2 services, QoS, run tokens, cleanup, shutdown.
//! - [`load`], [`summary`], [`output`]: scenarios from plain options, the summary schema,
//!   atomic outputs.
//!
//! This crate knows no command line and draws no figures: the `cpsloop-cli` crate maps clap
//! options onto its plain types, and the `cpsloop` crate adds reports, benches and sweeps.

/// The identity of this build of the loop's code (a hash of its sources and build profile):
/// the launcher starts a role binary only when the binary reports the same id.
pub const BUILD_ID: &str = env!("CPSLOOP_BUILD_ID");

pub mod fair_baseline;
pub mod ipc;
pub mod launcher;
pub mod load;
pub mod logging;
pub mod output;
pub mod placement;
pub mod priority;
pub mod proc;
pub mod rt;
pub mod runtime;
pub mod scenario_file;
pub mod sim;
pub mod summary;
pub mod swap;
pub mod text;
pub mod traj_opts;
