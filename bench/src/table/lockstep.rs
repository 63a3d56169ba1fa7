//! The lockstep tables: round trips of the loop and its floors, their ratios and hops.

use std::fmt::Write;

use super::cells::{hop_row, loop_row, x};
use crate::report::BenchReport;

/// The lockstep rows: round trips, ratios and hops of each strategy (none when skipped).
pub(super) fn lockstep_tables(s: &mut String, r: &BenchReport) {
    if r.lockstep.is_empty() {
        return;
    }
    let _ = writeln!(s, "## Lockstep round trip (µs)\n");
    let _ = writeln!(
        s,
        "| wait | path | count | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|---|"
    );
    for row in &r.lockstep {
        let w = &row.strategy;
        loop_row(s, w, "loop (3 roles + recorder)", &row.real_loop);
        loop_row(s, w, "floor iceoryx2", &row.floor_iceoryx2);
        loop_row(s, w, "floor Unix datagram", &row.floor_uds);
    }
    let _ = writeln!(s, "\n## Ratios\n");
    let _ = writeln!(
        s,
        "| wait | loop/floor p50 | loop/floor p99 | UDS/iceoryx2 p50 | UDS/iceoryx2 p99 |\n|---|---|---|---|---|"
    );
    for row in &r.lockstep {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} |",
            row.strategy,
            x(row.loop_over_floor_p50),
            x(row.loop_over_floor_p99),
            x(row.uds_over_iceoryx2_p50),
            x(row.uds_over_iceoryx2_p99)
        );
    }
    let _ = writeln!(s, "\n## Hops, p50 / p99 (µs)\n");
    let _ = writeln!(
        s,
        "| wait | path | plant → attacker | attacker → controller | controller → attacker | attacker → plant |\n|---|---|---|---|---|---|"
    );
    for row in &r.lockstep {
        hop_row(s, &row.strategy, "loop", &row.real_loop.hops);
        hop_row(s, &row.strategy, "floor iceoryx2", &row.floor_iceoryx2.hops);
        hop_row(s, &row.strategy, "floor UDS", &row.floor_uds.hops);
    }
}
