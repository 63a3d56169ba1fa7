//! `cpsloop sweep`: a grid of in-process runs (presets × controllers × attacks × ETM
//! strategies × seeds), one run per cell or a Monte Carlo ensemble over x(0) per cell, and
//! tables of their metrics. Pure logic here; the command only parses and prints.

pub mod csv_out;
pub mod grid;
pub mod mc;
pub mod mc_table;
pub mod run;
pub mod table;
pub mod x0;

pub use grid::{
    parse_controllers, parse_etms, parse_seeds, split_list, Grid, GridError, GridPoint,
};
pub use mc::{prepare, run_cells, total_runs, Cell, CellKey, CellRuns};
pub use mc_table::{cell_stats, runs_csv, stats_csv, stats_markdown, CellStats, StatsJson};
pub use run::{run_grid, run_point};
pub use table::{csv, markdown, SweepRow, CSV_HEADER};
pub use x0::{X0Box, X0Error, X0Options, X0Spec};
