//! cpsloop-lab: the studies built on the in-process loop (`cpsloop_runtime::sim`), as a
//! library without a command line. The `cpsloop` command's research subcommands parse their
//! options and call these; a notebook or the Python package can call them the same way.
//!
//! - [`sweep`]: grids of scenarios (presets × controllers × attacks × ETMs × starts).
//! - [`ensemble`]: ensembles of starts x(0) and their statistics (median, p10/p90, fraction
//!   diverged).
//! - [`basin`]: the region of starts each controller settles from.
//! - [`resilience`]: the attack atlas (every attack family × controller on an ensemble).
//! - [`search`]: parameter search on an ensemble; [`ablation`]: one departing parameter
//!   restored at a time.
//! - [`report`]: the paper's figures from a run's outputs or a recording.
//! - [`parallel`]: the runs spread over every core; [`progress`]: a progress bar on a TTY.
#![warn(missing_docs)]

pub mod ablation;
pub mod basin;
pub mod claims;
pub mod ensemble;
pub mod parallel;
pub mod progress;
pub mod report;
pub mod resilience;
pub mod search;
pub mod sweep;
