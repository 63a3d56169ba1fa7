//! Recording a loop that is already running (`cpsloop record --loop ID`, and a role's
//! `--record FILE.mcap`): an extra subscriber of the loop's three telemetry channels, node
//! role `recorder`, that writes the same MCAP topics as `run --record`. A recorder never
//! holds up the loop (its queue is dropped to when full), so it can miss steps: every missed
//! step is counted per channel and reported, on the console and in the recording's
//! `cpsloop.recorder` metadata (docs/recording.md, "Recording a running loop").

pub mod attach;
pub mod gaps;
pub mod membership;
pub mod scenario;
pub mod session;
pub mod summary;
pub mod thread;

use std::collections::BTreeMap;

use anyhow::Result;

pub use attach::{attach, Attached, TokenSource};
pub use gaps::LoopSeen;
pub use session::{record, Recorded, StopWhen};

/// Name of the metadata record with what the recorder saw.
pub const META_RECORDER: &str = "cpsloop.recorder";

/// The `cpsloop.recorder` metadata: `seen.json` (every channel's counts and the missed steps)
/// and the headline numbers as plain fields.
pub fn metadata(seen: &LoopSeen) -> Result<Vec<(&'static str, BTreeMap<String, String>)>> {
    let mut m = BTreeMap::new();
    m.insert("seen.json".into(), serde_json::to_string(seen)?);
    m.insert("recorded_steps".into(), seen.recorded.seen.to_string());
    m.insert("missed_steps".into(), seen.missed.total.to_string());
    m.insert("stop".into(), format!("{:?}", seen.stop));
    Ok(vec![(META_RECORDER, m)])
}
