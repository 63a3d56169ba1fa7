//! cpsloop-runtime: the loop of the paper's controller, switched plant and deception attacker,
//! run in one process ([`sim`]) or as three processes ([`launcher`], [`proc`]).
//!
//! - [`role`]: the roles (pure `step` types over the `plant`, `attacker` and `controller`
//!   crates); [`runner`]: one runner that drives the sequence protocol over a transport;
//!   [`transport`]: the transports (in-memory, iceoryx2, Unix datagram, Zenoh); [`recorder`]:
//!   the telemetry join shared by `sim` and the launcher.
//! - [`proc`]: a role's process (ports, connection waits, roll call, scenario check).
//! - [`launcher`]: starts, supervises and records the three role processes of one loop.
//! - [`swap`]: the attacker's hot-swap service and its client.
//! - [`ipc`]: iceoryx2 services, QoS, run tokens, cleanup, shutdown.
//! - [`load`], [`summary`], [`output`]: scenarios from plain options, the summary schema,
//!   atomic outputs.
//!
//! This crate knows no command line and draws no figures: the `cpsloop-cli` crate maps clap
//! options onto its plain types, `cpsloop-lab` adds sweeps, studies and figures,
//! `cpsloop-bench` the benchmarks.
//!
//! # Embedding the loop
//!
//! A scenario is chosen with [`load::ScenarioOpts`] (every field `None` keeps the default
//! scenario), resolved and validated into a [`Loaded`], and run in-process by
//! [`sim::simulate`] (rows to a closure) or [`sim::run_sim`] (writes `trajectory.csv` and
//! `summary.json`, returns the summary with the trajectory's SHA-256):
//!
//! ```
//! use cpsloop_runtime::load::{ControllerKind, ScenarioOpts};
//!
//! let opts = ScenarioOpts {
//!     controller: Some(ControllerKind::Paper),
//!     steps: Some(2000),
//!     ..ScenarioOpts::default()
//! };
//! let loaded = opts.load()?;
//! let mut max_x1 = 0.0_f64;
//! let result = cpsloop_runtime::sim::simulate(&loaded, |row| {
//!     max_x1 = max_x1.max(row.plant.x[0].abs());
//!     Ok(())
//! })?;
//! assert!(!result.metrics.diverged && max_x1 > 0.0);
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! An attack component written in Rust ([`cpsloop_attacker::CustomComponent`]) joins the
//! scenario's attack profile with [`Loaded::with_custom_component`]:
//!
//! ```
//! use cpsloop_attacker::{CommandOut, CustomComponent, StepView};
//!
//! /// Halves every command the controller sends.
//! #[derive(Debug, Clone)]
//! struct Halve;
//!
//! impl CustomComponent for Halve {
//!     fn on_command(&mut self, _step: &StepView<'_>, out: &mut CommandOut) {
//!         out.v *= 0.5;
//!     }
//!     fn clone_box(&self) -> Box<dyn CustomComponent> {
//!         Box::new(self.clone())
//!     }
//! }
//!
//! let opts = cpsloop_runtime::load::ScenarioOpts {
//!     steps: Some(2000),
//!     ..Default::default()
//! };
//! let loaded = opts.load()?.with_custom_component(Halve);
//! let mut halved = true;
//! cpsloop_runtime::sim::simulate(&loaded, |row| {
//!     halved &= row.attack.v == 0.5 * row.controller.v;
//!     Ok(())
//! })?;
//! assert!(halved);
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! The three-process loop is [`launcher::run`] with a [`launcher::RunArgs`] (its
//! `Default` is what `cpsloop run` does without options). `examples/embed_sim.rs` and
//! `examples/custom_attack.rs` are complete programs.

#![warn(missing_docs)]

/// The identity of this build of the loop's code (a hash of its sources and build profile):
/// the launcher starts a role binary only when the binary reports the same id.
pub const BUILD_ID: &str = env!("CPSLOOP_BUILD_ID");

pub mod fair_baseline;
pub mod input;
pub mod ipc;
pub mod launcher;
pub mod load;
mod loaded;
pub mod logging;
mod mode;
pub mod output;
pub mod placement;
pub mod priority;
pub mod proc;
pub mod recorder;
pub mod role;
pub mod rt;
pub mod runner;
pub mod scenario_file;
pub mod sim;
pub mod summary;
pub mod swap;
mod swaps;
pub mod tap;
pub mod text;
pub mod traj_opts;
pub mod transport;
pub mod wait;

pub use loaded::Loaded;
pub use mode::{Mode, DEFAULT_TIMEOUT_S};
pub use role::RoleName;
pub use swaps::SwapTracker;
