//! Claims: every number the docs state, with the `cpsloop` command that regenerates it.
//!
//! A claims file (`docs/claims.toml`) lists claims: an id, the command (`run`, the arguments
//! of `cpsloop`), the output it reads (`file`, or the command's stdout), the metric (a path
//! into that output), the value last measured, how it is printed (`format`, `template`), a
//! tolerance and whether it belongs to the fast subset. The pages carry markers
//! `<!-- claim:ID -->…<!-- /claim -->`; rendering rewrites what is between them from the
//! claims file, checking compares it, and a rerun compares the measured value with the
//! documented one.
//!
//! This module is the pure part (no files, no processes): [`spec`] parses and validates the
//! claims file, [`format`] prints values, [`markers`] finds and rewrites markers, [`metric`]
//! reads a command's output and extracts a metric, [`compare`] applies tolerances,
//! [`writeback`] writes measured values back into the claims file's text and [`lint`] finds
//! attributions ("because …") next to a claim that cites no ablation. The `cpsloop claims`
//! command does the I/O around it.

pub mod compare;
pub mod format;
pub mod lint;
pub mod markers;
pub mod metric;
pub mod spec;
pub mod writeback;

pub use compare::{within, Tolerance};
pub use format::{render_claim, Format};
pub use markers::{find_markers, render_page, Marker, MarkerError};
pub use metric::{extract, item_of, parse_output, MetricError};
pub use spec::{parse_claims, Claim, ClaimsFile, Item, Kind, SpecError};
