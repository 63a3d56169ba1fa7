//! `cpsloop sim`: the three role libraries wired directly in one process. The reference the
//! multi-process lockstep loop must reproduce byte for byte.

use std::path::Path;

use anyhow::Result;
use cpsloop_common::metrics::{beyond_bound, MetricsAccumulator, RunMetrics};
use cpsloop_common::telemetry::TrajectoryRow;

use crate::load::Loaded;
use crate::output::{ensure_dir, TrajectoryWriter};
use crate::roles::{AttackerRole, ControllerRole, PlantRole};
use crate::summary::Summary;

/// What a sim produced besides its rows.
#[derive(Debug, Clone)]
pub struct SimResult {
    pub metrics: RunMetrics,
    pub rejected_frames: u64,
    /// Attack-profile swaps (from the scenario's timeline).
    pub swaps: Vec<crate::summary::Swap>,
}

/// Runs the loop in-process, handing each row to `sink` (return false to stop early).
pub fn simulate(
    loaded: &Loaded,
    mut sink: impl FnMut(&TrajectoryRow) -> Result<()>,
) -> Result<SimResult> {
    let s = &loaded.scenario;
    let mut plant = PlantRole::new(s)?;
    let mut attacker = AttackerRole::from_loaded(loaded)?;
    let mut swaps = crate::swap::SwapTracker::default();
    let mut controller = ControllerRole::new(s)?;
    let n = s.plant.order;
    let mut metrics = MetricsAccumulator::new(n, s.dt, s.steps, s.divergence_bound);
    for k in 0..s.steps {
        let (t, x) = plant.sample();
        if beyond_bound(&x[..n], s.divergence_bound) {
            metrics.mark_diverged(k, t);
            break;
        }
        let xa = attacker.on_sensor(k, t, &x[..n]);
        let crec = controller.on_attacked(k, &xa[..n]);
        let out = attacker.on_command(xa, crec.v);
        let applied = if out.dropped {
            plant.apply_dropped(out.rho_u)
        } else {
            plant.apply(out.v, out.rho_u)
        };
        let arec = out.record;
        let Ok(prec) = applied else {
            metrics.mark_diverged(k, t);
            break;
        };
        let row = TrajectoryRow {
            plant: prec,
            attack: arec,
            controller: crec,
        };
        if !metrics.record(&row) {
            break;
        }
        sink(&row)?;
        swaps.observe(row.plant.step, row.plant.t, arec.profile, || {
            attacker.attacker.profile_name().to_string()
        });
    }
    Ok(SimResult {
        metrics: metrics.finish(),
        rejected_frames: controller.rejected_frames + plant.rejected_frames,
        swaps: swaps.swaps,
    })
}

/// Runs a sim and writes DIR/trajectory.csv and DIR/summary.json.
pub fn run_sim(loaded: &Loaded, dir: &Path) -> Result<Summary> {
    let started = std::time::Instant::now();
    ensure_dir(dir)?;
    let mut writer =
        TrajectoryWriter::create(&dir.join("trajectory.csv"), loaded.scenario.plant.order)?;
    let res = simulate(loaded, |row| writer.write(row))?;
    let sha = writer.finish()?;
    let mut summary = Summary::new("sim", &loaded.scenario, &res.metrics);
    summary.rejected_frames = res.rejected_frames;
    summary.swaps = res.swaps.clone();
    summary.trajectory_sha256 = sha;
    summary.wall_s = started.elapsed().as_secs_f64();
    summary.write(dir)?;
    Ok(summary)
}
