//! Ensembles: the same scenario run from many initial states (a grid, a random box, or tiny
//! perturbations) in parallel, summarised as distributions instead of one number.

mod paired;
mod starts;
pub(crate) mod stats;

pub use paired::PairedRatio;
pub(crate) use starts::SplitMix64;
pub use starts::{Starts, StartsError, MAX_STARTS};
pub use stats::{quantile, Dist, EnsembleStats};

use anyhow::{Context, Result};
use cpsloop_common::metrics::RunMetrics;

use crate::parallel::parallel_map;
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::sim::simulate;

/// `loaded` with x(0) replaced (the state must have the plant's order and be finite, as
/// [`Starts::states`] guarantees), every gain kept as it is; see [`at_start`].
pub fn with_x0(loaded: &Loaded, x0: &[f64]) -> Loaded {
    let mut l = loaded.clone();
    l.scenario.plant.x0 = x0.to_vec();
    l
}

/// `loaded` started from x0 with the gain-matched baseline's gains by the scenario's
/// gain-matching rule: unchanged under `nominal` (matched once, at the scenario's x(0)),
/// matched again from x0 under `per-start`. What every ensemble runs.
pub fn at_start(loaded: &Loaded, x0: &[f64]) -> Result<Loaded> {
    let mut l = with_x0(loaded, x0);
    cpsloop_runtime::fair_baseline::resolve(&mut l)
        .with_context(|| format!("gain matching from x(0) = {x0:?}"))?;
    Ok(l)
}

/// Runs `loaded` from every state in `states` on up to `jobs` threads (no trajectory is
/// kept); `done(i)` is called as run i finishes. Metrics come back in the order of `states`.
pub fn run_states(
    loaded: &Loaded,
    states: &[Vec<f64>],
    jobs: usize,
    done: &(dyn Fn(usize) + Sync),
) -> Result<Vec<RunMetrics>> {
    parallel_map(
        states,
        jobs,
        &|x0| {
            let res = simulate(&at_start(loaded, x0)?, |_| Ok(()))
                .with_context(|| format!("run from x(0) = {x0:?}"))?;
            Ok(res.metrics)
        },
        &|i, _| done(i),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_runtime::load::ScenarioOpts;

    #[test]
    fn an_ensemble_run_equals_the_single_run_from_that_state() {
        let loaded = ScenarioOpts {
            steps: Some(300),
            ..ScenarioOpts::default()
        }
        .load()
        .unwrap();
        let states = Starts::Grid {
            lo: vec![-1.0, -1.0],
            hi: vec![1.0, 1.0],
            points: vec![2, 2],
        }
        .states(2)
        .unwrap();
        let runs = run_states(&loaded, &states, 2, &|_| {}).unwrap();
        assert_eq!(runs.len(), 4);
        let single = simulate(&with_x0(&loaded, &states[2]), |_| Ok(())).unwrap();
        assert_eq!(runs[2], single.metrics);
        assert_ne!(runs[0], runs[3]);
    }
}
