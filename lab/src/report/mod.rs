//! `cpsloop report`: the paper's figures (PNG and SVG) from a run's outputs
//! (`DIR/trajectory.csv`, `DIR/summary.json`).
//!
//! Figures 1–6 draw the run itself; Fig. 7 contrasts its states with the non-resilient
//! baseline (another run's folder, or simulated in-process with the same scenario); a latency
//! chart is added when summary.json holds `latency_ns` (multi-process runs).

pub mod baseline;
pub mod csv;
pub mod decimate;
pub mod figures;
pub mod font;
pub mod heatmap;
pub mod latency;
pub mod plot;
pub mod run_info;

use std::path::{Path, PathBuf};

use anyhow::Result;

use cpsloop_runtime::output::ensure_dir;

/// Default image size (pixels).
pub const DEFAULT_SIZE: (u32, u32) = (1200, 800);

/// Where Fig. 7's baseline comes from.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum BaselineSource {
    /// Read another run's folder.
    Dir(PathBuf),
    /// Simulate it in-process with the run's scenario (`scenario`: the run's scenario file,
    /// needed when the run did not use the built-in example).
    Simulate {
        /// The run's scenario file (None: the built-in example).
        scenario: Option<PathBuf>,
    },
    /// No Fig. 7.
    Skip,
}

/// What to draw, and how large.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ReportOptions {
    /// Image size in pixels (width, height).
    pub size: (u32, u32),
    /// Where Fig. 7's baseline comes from.
    pub baseline: BaselineSource,
}

impl Default for ReportOptions {
    fn default() -> Self {
        Self {
            size: DEFAULT_SIZE,
            baseline: BaselineSource::Simulate { scenario: None },
        }
    }
}

/// Draws the figures of the run in `run_dir` into `out_dir`; returns the files written
/// (PNG and SVG of each figure, in figure order). A simulated baseline runs over at most as
/// many steps as the run's trajectory has rows.
pub fn render(run_dir: &Path, out_dir: &Path, opts: &ReportOptions) -> Result<Vec<PathBuf>> {
    let (w, h) = opts.size;
    anyhow::ensure!(
        (200..=8000).contains(&w) && (150..=8000).contains(&h),
        "image size {w}×{h}: width must be 200..8000 and height 150..8000 pixels"
    );
    let info = cpsloop_runtime::summary::Summary::read(&run_dir.join("summary.json"))?;
    let traj = csv::read_trajectory(&run_dir.join("trajectory.csv"))?;
    ensure_dir(out_dir)?;
    let mut written = Vec::new();
    for fig in figures::run_figures(&info, &traj) {
        written.extend(plot::save(&fig, out_dir, opts.size)?);
    }
    let base = match &opts.baseline {
        BaselineSource::Dir(d) => Some(baseline::from_dir(d)?),
        BaselineSource::Simulate { scenario } => {
            let rows = u64::try_from(traj.len()).unwrap_or(u64::MAX);
            Some(baseline::simulated(
                &info,
                run_dir,
                scenario.as_deref(),
                rows,
            )?)
        }
        BaselineSource::Skip => None,
    };
    if let Some(base) = base {
        anyhow::ensure!(
            base.traj.n == traj.n,
            "the baseline has order n = {}, the run n = {}",
            base.traj.n,
            traj.n
        );
        let fig = figures::versus_baseline(&info, &traj, &base);
        written.extend(plot::save(&fig, out_dir, opts.size)?);
    }
    if let Some(chart) = latency::LatencyChart::of(&info) {
        written.extend(plot::save(&chart, out_dir, opts.size)?);
    }
    Ok(written)
}
