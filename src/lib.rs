//! cpsloop: the paper's event-triggered adaptive finite-time controller, a switched plant and
//! a deception attacker, run in one process (`sim`) or as three iceoryx2 processes (`run`).
//!
//! This library holds what the `cpsloop` binary's commands share: loading a scenario from the
//! command line, the in-process loop, the role adapters both loops use, and atomic outputs.

pub mod ablation;
pub mod basin;
pub mod bench;
pub mod ensemble;
pub mod fair_baseline;
pub mod ipc;
pub mod launcher;
pub mod load;
pub mod logging;
pub mod output;
pub mod parallel;
pub mod proc;
pub mod progress;
pub mod report;
pub mod resilience;
pub mod runtime;
pub mod scenario_file;
pub mod search;
pub mod sim;
pub mod summary;
pub mod swap;
pub mod sweep;
pub mod text;
pub mod traj_opts;
