//! Basins of attraction: the sweep's cells (presets × controllers) each run from a regular
//! grid of x(0) = (x1, x2), kept as maps for heatmaps, a CSV and a Markdown summary. Pure
//! logic; the command runs the cells with the sweep's code and writes the files.

pub mod figures;
pub mod table;

use cpsloop_common::metrics::RunMetrics;
use thiserror::Error;

use crate::ensemble::{EnsembleStats, MAX_STARTS};
use crate::sweep::{CellKey, CellRuns, X0Box, X0Spec};

/// Why a basin map cannot be set up.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BasinError {
    /// A range is not `LO:HI` with finite LO < HI.
    #[error("--{option} {value:?}: expected LO:HI with finite LO < HI, e.g. -2:2")]
    BadRange {
        /// The option.
        option: &'static str,
        /// Its value.
        value: String,
    },
    /// The grid has fewer than 2 or more than 1000 points per axis (or too many starts).
    #[error("--grid {0}: from 2 to 1000 points per axis")]
    BadGrid(usize),
    /// The scenario's plant is not of order 2.
    #[error(
        "cpsloop basin maps x(0) = (x1, x2) of a plant of order 2; this scenario has order {0} \
         (for ensembles of any order use `cpsloop sweep --x0-box LO:HI --x0-grid N`)"
    )]
    Order(usize),
}

/// The x(0) grid of a basin map: `grid` × `grid` points over [x1.0, x1.1] × [x2.0, x2.1].
#[derive(Debug, Clone, PartialEq)]
pub struct BasinGrid {
    /// The range of x1(0).
    pub x1: (f64, f64),
    /// The range of x2(0).
    pub x2: (f64, f64),
    /// Points per axis.
    pub grid: usize,
}

/// `LO:HI` of `--option`, LO < HI.
pub fn parse_range(option: &'static str, text: &str) -> Result<(f64, f64), BasinError> {
    let bad = || BasinError::BadRange {
        option,
        value: text.to_string(),
    };
    let (lo, hi) = text.split_once(':').ok_or_else(bad)?;
    let num = |s: &str| s.trim().parse::<f64>().ok().filter(|v| v.is_finite());
    match (num(lo), num(hi)) {
        (Some(lo), Some(hi)) if lo < hi => Ok((lo, hi)),
        _ => Err(bad()),
    }
}

impl BasinGrid {
    /// A grid of `grid` × `grid` points (2 to 1000 per axis, at most [`MAX_STARTS`] in all).
    pub fn new(x1: (f64, f64), x2: (f64, f64), grid: usize) -> Result<Self, BasinError> {
        if !(2..=1000).contains(&grid) || grid * grid > MAX_STARTS {
            return Err(BasinError::BadGrid(grid));
        }
        Ok(Self { x1, x2, grid })
    }

    /// The plant's order must be 2.
    pub fn check_order(n: usize) -> Result<(), BasinError> {
        if n == 2 {
            Ok(())
        } else {
            Err(BasinError::Order(n))
        }
    }

    /// The sweep's ensemble of this grid.
    pub fn x0_spec(&self) -> X0Spec {
        X0Spec::Grid {
            bx: X0Box {
                lo: vec![self.x1.0, self.x2.0],
                hi: vec![self.x1.1, self.x2.1],
            },
            per_axis: self.grid,
        }
    }

    /// `9×9 grid, x1 ∈ [-2, 2], x2 ∈ [-2, 2]`.
    pub fn describe(&self) -> String {
        format!(
            "{g}×{g} grid, x1 ∈ [{}, {}], x2 ∈ [{}, {}]",
            self.x1.0,
            self.x1.1,
            self.x2.0,
            self.x2.1,
            g = self.grid
        )
    }
}

/// One cell's map: `runs[i * x2.len() + j]` started from (x1[i], x2[j]).
#[derive(Debug, Clone, PartialEq)]
pub struct BasinMap {
    /// The cell (preset, controller, …) mapped.
    pub key: CellKey,
    /// The x1(0) of the grid's columns.
    pub x1: Vec<f64>,
    /// The x2(0) of the grid's rows.
    pub x2: Vec<f64>,
    /// The metrics of each run, `runs[i * x2.len() + j]` from (x1[i], x2[j]).
    pub runs: Vec<RunMetrics>,
    /// The statistics of the map's ensemble.
    pub stats: EnsembleStats,
}

impl BasinMap {
    /// The map of a cell run on `grid` (its states in the grid's order, x1 slowest).
    pub fn of(cell: &CellRuns, grid: &BasinGrid, band_threshold: f64) -> Self {
        let g = grid.grid;
        Self {
            key: cell.key.clone(),
            x1: (0..g).map(|i| cell.states[i * g][0]).collect(),
            x2: (0..g).map(|j| cell.states[j][1]).collect(),
            runs: cell.runs.clone(),
            stats: EnsembleStats::of(&cell.runs, band_threshold),
        }
    }

    /// (x1, x2, metrics) of every start, in grid order.
    pub fn points(&self) -> impl Iterator<Item = (f64, f64, &RunMetrics)> + '_ {
        let n2 = self.x2.len();
        self.runs
            .iter()
            .enumerate()
            .map(move |(k, m)| (self.x1[k / n2], self.x2[k % n2], m))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ranges_and_grids_are_checked() {
        assert_eq!(parse_range("x1", "-2:2.5").unwrap(), (-2.0, 2.5));
        for bad in ["2:-2", "1:1", "x:1", "-2", "0:inf"] {
            let e = parse_range("x2", bad).unwrap_err();
            assert!(e.to_string().starts_with("--x2"), "{bad}: {e}");
        }
        assert!(BasinGrid::new((0.0, 1.0), (0.0, 1.0), 1).is_err());
        let e = BasinGrid::check_order(3).unwrap_err();
        assert!(
            e.to_string().contains("order 2; this scenario has order 3"),
            "{e}"
        );
    }

    #[test]
    fn a_map_keeps_the_axes_of_its_grid() {
        let grid = BasinGrid::new((-2.0, 2.0), (-1.0, 1.0), 3).unwrap();
        let states = grid
            .x0_spec()
            .starts(&[0.0, 0.0])
            .unwrap()
            .states(2)
            .unwrap();
        let m = RunMetrics {
            steps_run: 1,
            transmissions: 1,
            iae: 0.0,
            ise: 0.0,
            control_effort: 0.0,
            max_abs_x_last_half: Some(0.0),
            ..RunMetrics::default()
        };
        let cell = CellRuns {
            key: CellKey {
                preset: "tuned".into(),
                controller: "paper".into(),
                attack: "paper".into(),
                etm: "switching".into(),
                seed: 1,
                gain_match: None,
            },
            runs: vec![m; states.len()],
            states: states.clone(),
        };
        let map = BasinMap::of(&cell, &grid, 0.02);
        assert_eq!(map.x1, [-2.0, 0.0, 2.0]);
        assert_eq!(map.x2, [-1.0, 0.0, 1.0]);
        let pts: Vec<(f64, f64)> = map.points().map(|(a, b, _)| (a, b)).collect();
        let expect: Vec<(f64, f64)> = states.iter().map(|s| (s[0], s[1])).collect();
        assert_eq!(pts, expect);
    }
}
