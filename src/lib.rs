//! cpsloop: the paper's event-triggered adaptive finite-time controller, a switched plant and
//! a deception attacker, run in one process (`sim`) or as three iceoryx2 processes (`run`).
//!
//! This library holds what the `cpsloop` binary's commands share: loading a scenario from
//! plain options ([`load`]), the loop's runtime (roles, runner, transports: [`runtime`]), the
//! in-process loop ([`sim`]), the three-process launcher ([`launcher`]) and atomic outputs.
//! Only [`cli`] knows the command line; everything else takes plain Rust values.
//!
//! # Embedding the loop
//!
//! A scenario is chosen with [`load::ScenarioOpts`] (every field `None` keeps the default
//! scenario), resolved and validated into a [`runtime::Loaded`], and run in-process by
//! [`sim::simulate`] (rows to a closure) or [`sim::run_sim`] (writes `trajectory.csv` and
//! `summary.json`, returns the summary with the trajectory's SHA-256):
//!
//! ```
//! use cpsloop::load::{ControllerKind, ScenarioOpts};
//!
//! let opts = ScenarioOpts {
//!     controller: Some(ControllerKind::Paper),
//!     steps: Some(2000),
//!     ..ScenarioOpts::default()
//! };
//! let loaded = opts.load()?;
//! let mut max_x1 = 0.0_f64;
//! let result = cpsloop::sim::simulate(&loaded, |row| {
//!     max_x1 = max_x1.max(row.plant.x[0].abs());
//!     Ok(())
//! })?;
//! assert!(!result.metrics.diverged && max_x1 > 0.0);
//! # Ok::<(), anyhow::Error>(())
//! ```
//!
//! An attack component written in Rust ([`cpsloop_attacker::CustomComponent`]) joins the
//! scenario's attack profile with [`runtime::Loaded::with_custom_component`]:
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
//! let opts = cpsloop::load::ScenarioOpts {
//!     steps: Some(2000),
//!     ..Default::default()
//! };
//! let loaded = opts.load()?.with_custom_component(Halve);
//! let mut halved = true;
//! cpsloop::sim::simulate(&loaded, |row| {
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

pub mod ablation;
pub mod basin;
pub mod bench;
pub mod cli;
pub mod ensemble;
pub mod foxglove;
pub mod parallel;
pub mod progress;
pub mod report;
pub mod resilience;
pub mod search;
pub mod sweep;

// Recordings (MCAP) live in their own crate, which the role binaries link too.
pub use cpsloop_record as record;

// The loop itself lives in the runtime crate; its modules keep their paths here.
pub use cpsloop_runtime::{
    fair_baseline, ipc, launcher, load, logging, output, placement, proc, runtime, scenario_file,
    sim, summary, swap, text, traj_opts,
};
