//! How much of the trajectory `sim` and `run` write: `--no-trajectory`, `--decimate N`, and
//! the warning before a very large `trajectory.csv`.

use std::path::Path;

use anyhow::Result;
use cpsloop_common::telemetry::csv_header;

use crate::output::TrajectoryWriter;

/// Average bytes of one CSV field (shortest round-trip floats, measured on the paper example:
/// 466 bytes for a row of 25 fields).
const BYTES_PER_FIELD: u64 = 19;

/// A trajectory estimated larger than this is announced with a warning before the run.
pub const LARGE_TRAJECTORY_BYTES: u64 = 2_000_000_000;

/// How much of the trajectory to write (the command line's `--no-trajectory`, `--decimate`).
#[derive(Debug, Clone)]
pub struct TrajectoryOpts {
    /// Do not write trajectory.csv (summary.json only; its trajectory_sha256 is null).
    pub no_trajectory: bool,
    /// Write only the rows of steps that are multiples of N (≥ 1).
    pub decimate: u64,
}

impl Default for TrajectoryOpts {
    fn default() -> Self {
        Self {
            no_trajectory: false,
            decimate: 1,
        }
    }
}

/// Estimated size in bytes of trajectory.csv for `steps` steps of order `n`, every `every`-th
/// row written.
pub fn estimated_bytes(steps: u64, n: usize, every: u64) -> u64 {
    let fields = csv_header(n).split(',').count() as u64;
    let rows = steps.div_ceil(every.max(1)) + 1;
    rows.saturating_mul(fields * BYTES_PER_FIELD)
}

impl TrajectoryOpts {
    /// The warning to print before writing a trajectory of `steps` rows of order `n`, when it
    /// would be larger than [`LARGE_TRAJECTORY_BYTES`].
    pub fn size_warning(&self, steps: u64, n: usize) -> Option<String> {
        if self.no_trajectory {
            return None;
        }
        let bytes = estimated_bytes(steps, n, self.decimate);
        (bytes > LARGE_TRAJECTORY_BYTES).then(|| {
            format!(
                "trajectory.csv will be about {:.1} GB ({} steps{}); --decimate N or \
                 --no-trajectory write less",
                bytes as f64 / 1e9,
                steps,
                if self.decimate > 1 {
                    format!(", every {}th written", self.decimate)
                } else {
                    String::new()
                }
            )
        })
    }

    /// The writer of DIR/trajectory.csv, or None with `--no-trajectory`.
    pub fn writer(&self, dir: &Path, n: usize) -> Result<Option<TrajectoryWriter>> {
        if self.no_trajectory {
            return Ok(None);
        }
        TrajectoryWriter::decimated(&dir.join("trajectory.csv"), n, self.decimate).map(Some)
    }

    /// Warns (log) when the trajectory of `steps` rows would be large.
    pub fn warn_if_large(&self, steps: u64, n: usize) {
        if let Some(w) = self.size_warning(steps, n) {
            tracing::warn!("{w}");
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_estimate_matches_the_paper_example_and_warns_above_2_gb() {
        // 40000 rows of 25 fields measured 18.6 MB.
        let b = estimated_bytes(40_000, 2, 1);
        assert!((18_000_000..20_000_000).contains(&b), "{b}");
        let opts = TrajectoryOpts::default();
        assert!(opts.size_warning(40_000, 2).is_none());
        let w = opts.size_warning(100_000_000, 2).expect("a warning");
        assert!(w.contains("about 47.5 GB"), "{w}");
        let decimated = TrajectoryOpts {
            decimate: 100,
            ..TrajectoryOpts::default()
        };
        assert!(decimated.size_warning(100_000_000, 2).is_none());
        let none = TrajectoryOpts {
            no_trajectory: true,
            ..TrajectoryOpts::default()
        };
        assert!(none.size_warning(u64::MAX, 2).is_none());
    }
}
