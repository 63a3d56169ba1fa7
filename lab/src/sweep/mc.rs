//! Monte Carlo over x(0): every grid cell run from many initial states. All runs of all
//! cells share one work pool, so small cells still keep every core busy.

use anyhow::{Context, Result};
use cpsloop_common::metrics::RunMetrics;
use serde::Serialize;

use super::grid::GridPoint;
use super::run::{describe, load};
use super::x0::X0Spec;
use crate::ensemble::at_start;
use crate::parallel::parallel_map;
use cpsloop_runtime::load::{Loaded, ScenarioOpts};
use cpsloop_runtime::sim::simulate;
use cpsloop_runtime::summary::GainMatchSummary;

/// What names a grid cell: the resolved scenario values of its point.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct CellKey {
    /// The controller preset.
    pub preset: String,
    /// The controller.
    pub controller: String,
    /// The attack profile.
    pub attack: String,
    /// The event-trigger strategy.
    pub etm: String,
    /// The scenario seed.
    pub seed: u64,
    /// The gain-matched baseline's rule and gains (None for every other controller).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub gain_match: Option<String>,
}

impl CellKey {
    /// The key of a loaded scenario.
    pub fn of(loaded: &Loaded) -> Self {
        let s = &loaded.scenario;
        Self {
            preset: s.controller.preset.clone(),
            controller: s.controller.kind.name().to_string(),
            attack: s.attack.clone(),
            etm: s.etm.name().to_string(),
            seed: s.seed,
            gain_match: GainMatchSummary::of(s).map(|g| g.describe()),
        }
    }
}

/// A cell ready to run: its scenario and its initial states.
#[derive(Debug, Clone)]
pub struct Cell {
    /// What names the cell.
    pub key: CellKey,
    /// Its scenario.
    pub loaded: Loaded,
    /// Its initial states x(0).
    pub states: Vec<Vec<f64>>,
}

/// A cell's runs: `runs[j]` started from `states[j]`.
#[derive(Debug, Clone, PartialEq)]
pub struct CellRuns {
    /// What names the cell.
    pub key: CellKey,
    /// Its initial states x(0).
    pub states: Vec<Vec<f64>>,
    /// The metrics of each run, `runs[j]` from `states[j]`.
    pub runs: Vec<RunMetrics>,
}

/// Loads every point and draws its states; the first bad point or setting stops it before
/// anything runs.
pub fn prepare(points: &[GridPoint], base: &ScenarioOpts, spec: &X0Spec) -> Result<Vec<Cell>> {
    points
        .iter()
        .map(|p| {
            let loaded = load(p, base)?;
            let x0 = &loaded.scenario.plant.x0;
            let states = spec
                .starts(x0)
                .and_then(|s| s.states(x0.len()).map_err(Into::into))
                .with_context(|| format!("grid point {}", describe(p)))?;
            Ok(Cell {
                key: CellKey::of(&loaded),
                loaded,
                states,
            })
        })
        .collect()
}

/// Runs every state of every cell on up to `jobs` threads; `done(cell)` is called as each
/// run finishes. Results keep the order of cells and states.
pub fn run_cells(
    cells: &[Cell],
    jobs: usize,
    done: &(dyn Fn(&CellKey) + Sync),
) -> Result<Vec<CellRuns>> {
    let work: Vec<(usize, usize)> = cells
        .iter()
        .enumerate()
        .flat_map(|(c, cell)| (0..cell.states.len()).map(move |j| (c, j)))
        .collect();
    let mut metrics = parallel_map(
        &work,
        jobs,
        &|&(c, j)| {
            let cell = &cells[c];
            let x0 = &cell.states[j];
            let res = simulate(&at_start(&cell.loaded, x0)?, |_| Ok(())).with_context(|| {
                let k = &cell.key;
                format!(
                    "preset={} controller={} attack={} etm={} seed={} from x(0) = {x0:?}",
                    k.preset, k.controller, k.attack, k.etm, k.seed
                )
            })?;
            Ok(res.metrics)
        },
        &|i, _| done(&cells[work[i].0].key),
    )?
    .into_iter();
    Ok(cells
        .iter()
        .map(|cell| CellRuns {
            key: cell.key.clone(),
            states: cell.states.clone(),
            runs: metrics.by_ref().take(cell.states.len()).collect(),
        })
        .collect())
}

/// Total number of runs of `cells`.
pub fn total_runs(cells: &[Cell]) -> usize {
    cells.iter().map(|c| c.states.len()).sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::ensemble::with_x0;
    use crate::sweep::grid::{parse_controllers, Grid};
    use crate::sweep::x0::X0Box;

    #[test]
    fn each_run_equals_the_single_run_from_its_state() {
        let grid = Grid {
            controllers: parse_controllers("paper,baseline").unwrap(),
            ..Grid::default()
        };
        let base = ScenarioOpts {
            steps: Some(200),
            ..ScenarioOpts::default()
        };
        let spec = X0Spec::Grid {
            bx: X0Box::parse("x0-box", "-1:1").unwrap(),
            per_axis: 2,
        };
        let cells = prepare(&grid.points(), &base, &spec).unwrap();
        assert_eq!(total_runs(&cells), 8);
        let out = run_cells(&cells, 3, &|_| {}).unwrap();
        assert_eq!(out.len(), 2);
        assert_eq!(out[1].key.controller, "baseline");
        assert_eq!(out[1].states[2], vec![1.0, -1.0]);
        let single = simulate(&with_x0(&cells[1].loaded, &[1.0, -1.0]), |_| Ok(())).unwrap();
        assert_eq!(out[1].runs[2], single.metrics);
        assert_ne!(out[0].runs[2], out[1].runs[2]);
    }

    #[test]
    fn a_box_of_the_wrong_order_is_refused_before_anything_runs() {
        let spec = X0Spec::Uniform {
            bx: X0Box::parse("x0-box", "-1,-1,-1:1,1,1").unwrap(),
            samples: 2,
            seed: 0,
        };
        let e = prepare(&Grid::default().points(), &ScenarioOpts::default(), &spec).unwrap_err();
        let msg = format!("{e:#}");
        assert!(
            msg.contains("--x0-box: 3 values for a plant of order 2"),
            "{msg}"
        );
    }
}
