//! The `summary.json` of a recording of a running loop (what `report FILE.mcap` reads), built
//! from the join like the launcher's: the metrics of the recorded steps, the latency of their
//! stamps, and every missed step as `missing_steps` / `missing_ranges`.

use anyhow::Result;
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::recorder::{stats, Recorder, Rows};
use cpsloop_runtime::summary::Summary;
use cpsloop_runtime::Mode;

use super::gaps::{LoopSeen, Stop};

/// The summary JSON of the recorded part of the loop.
pub fn summarize<S: Rows>(
    loaded: &Loaded,
    mode: Mode,
    mut rec: Recorder<S>,
    seen: &LoopSeen,
) -> Result<String> {
    let counters = rec.counters();
    let swaps = std::mem::take(&mut rec.swaps.swaps);
    let (_, metrics, latency) = rec.finish();
    let m = metrics.finish();
    let mut s = Summary::new(mode.name(), &loaded.scenario, &loaded.profile.name, &m);
    s.complete = seen.missed.total == 0 && seen.stop == Stop::LoopEnded;
    if !s.complete {
        s.failure = Some(format!(
            "the recorder missed {} steps ({} before it joined, {} in gaps, {} after its last; \
             stopped: {:?})",
            seen.missed.total,
            seen.missed.before_join,
            seen.missed.in_gaps,
            seen.missed.after_last,
            seen.stop
        ));
    }
    s.lost_frames = counters.lost_frames;
    s.missing_steps = Some(seen.missed.total);
    s.missing_ranges = missing_ranges(seen);
    s.rejected_frames = counters.rejected_frames;
    s.deadline_misses = (mode == Mode::Realtime).then_some(counters.deadline_misses);
    s.latency_ns = Some(stats(&latency.loop_rt));
    s.hops_ns = Some(latency.hops_ns());
    s.swaps = swaps;
    s.loop_id = Some(seen.loop_id.clone());
    let json = serde_json::to_string_pretty(&s)?;
    Ok(format!("{json}\n"))
}

/// The missed steps as inclusive ranges: before the join, the listed gaps, after the last.
fn missing_ranges(seen: &LoopSeen) -> Vec<[u64; 2]> {
    let r = &seen.recorded;
    let mut out = Vec::new();
    match r.first {
        Some(first) if first > 0 => out.push([0, first - 1]),
        None if seen.missed.before_join > 0 => out.push([0, seen.missed.before_join - 1]),
        _ => {}
    }
    out.extend(r.gaps.iter().copied());
    if let Some(last) = r.last.filter(|_| seen.missed.after_last > 0) {
        out.push([last + 1, last + seen.missed.after_last]);
    }
    out
}
