//! Throughput: the in-process `sim` against the three-process lockstep loop, steps per second.

use std::time::Instant;

use anyhow::Result;
use cpsloop_runtime::load::ScenarioOpts;

use crate::args::BenchArgs;
use crate::report::{StrategyRow, Throughput};

/// Wall time of `sim::simulate` (no outputs) on the default scenario; (steps run, seconds).
fn sim_once() -> Result<(u64, f64)> {
    let loaded = ScenarioOpts::default().load()?;
    let started = Instant::now();
    let res = cpsloop_runtime::sim::simulate(&loaded, |_| Ok(()))?;
    Ok((res.metrics.steps_run, started.elapsed().as_secs_f64()))
}

/// Sim steps/s (best of the repetitions) against the default strategy's lockstep run (None
/// when no lockstep run succeeded).
pub(crate) fn measure(args: &BenchArgs, lockstep: &[StrategyRow]) -> Result<Option<Throughput>> {
    let default = cpsloop_runtime::proc::DEFAULT_WAIT.name();
    let Some(row) = lockstep
        .iter()
        .find(|r| r.strategy == default && r.real_loop.failure.is_none())
        .or_else(|| lockstep.iter().find(|r| r.real_loop.failure.is_none()))
    else {
        return Ok(None);
    };
    let mut walls = Vec::new();
    let mut sim_steps = 0;
    for _ in 0..args.sim_repeats.max(1) {
        let (steps, wall) = sim_once()?;
        sim_steps = steps;
        walls.push(wall);
    }
    let best = walls.iter().copied().fold(f64::INFINITY, f64::min);
    let l = &row.real_loop;
    Ok(Some(Throughput {
        sim_steps,
        sim_wall_s: walls,
        sim_steps_per_s: sim_steps as f64 / best.max(1e-12),
        lockstep_strategy: row.strategy.clone(),
        lockstep_steps: l.steps,
        lockstep_wall_s: l.wall_s,
        lockstep_steps_per_s: l.steps as f64 / l.wall_s.max(1e-12),
    }))
}
