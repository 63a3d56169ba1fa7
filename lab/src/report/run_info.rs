//! What the report reads from `summary.json` ([`Summary`], the type it is written from):
//! which run it was (for titles) and, for multi-process runs, the latency percentiles.

/// Latency percentiles and hops, the types `summary.json` is written from.
pub use cpsloop_runtime::summary::{HopsNs as Hops, LatencyStats as Percentiles, Summary};
