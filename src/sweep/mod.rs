//! `cpsloop sweep`: a grid of in-process runs (presets × attacks × ETM strategies × seeds) and
//! a table of their metrics. Pure logic here; the command only parses and prints.

pub mod grid;
pub mod run;
pub mod table;

pub use grid::{parse_etms, parse_seeds, split_list, Grid, GridError, GridPoint};
pub use run::{run_grid, run_point};
pub use table::{csv, markdown, SweepRow, CSV_HEADER};
