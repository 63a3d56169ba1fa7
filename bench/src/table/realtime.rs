//! The realtime table: the loop at each rate and load beside its wake-up floor.

use std::fmt::Write;

use super::cells::us;
use crate::report::BenchReport;

/// The realtime rows: the loop at each rate and load beside the wake-up floor of the same run.
pub(super) fn realtime_table(s: &mut String, r: &BenchReport) {
    if r.realtime.is_empty() {
        return;
    }
    let _ = writeln!(s, "\n## Realtime loop against its wake-up floor\n");
    let _ = writeln!(
        s,
        "| rate | load | wait | misses/steps | missing rows | lost | CPU % | scheduling | loop p50 / p99 / max | floor over budget/periods | floor p99 | floor max | outcome |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    );
    for rt in &r.realtime {
        let rate = if rt.rate_hz > 0.0 {
            rt.rate_hz
        } else if rt.dt > 0.0 {
            1.0 / rt.dt
        } else {
            0.0
        };
        let lat = rt.latency.as_ref().map_or("–".to_string(), |l| {
            format!("{} / {} / {}", us(l.p50), us(l.p99), us(l.max))
        });
        let (budget, fp99, fmax) = match (&rt.floor, &rt.floor_failure) {
            (Some(f), _) => (
                format!("{}/{}", f.over_budget, f.periods),
                us(f.p99_ns),
                us(f.max_ns),
            ),
            (None, Some(why)) => (format!("– ({why})"), "–".into(), "–".into()),
            (None, None) => ("–".into(), "–".into(), "–".into()),
        };
        let outcome = match (&rt.failure, rt.diverged) {
            (Some(f), _) => format!("failed: {f}"),
            (None, true) => "diverged".into(),
            (None, false) if !rt.complete => {
                format!("incomplete: {}/{} steps", rt.steps_run, rt.steps)
            }
            (None, false) => "complete".into(),
        };
        let _ = writeln!(
            s,
            "| {rate:.0} Hz | {} | {} | {}/{} | {} | {} | {} | {} | {lat} | {budget} | {fp99} | {fmax} | {outcome} |",
            rt.load,
            rt.strategy,
            rt.deadline_misses.map_or("–".into(), |d| d.to_string()),
            rt.steps_run + rt.missing_steps,
            rt.missing_steps,
            rt.lost_frames,
            rt.cpu_percent.map_or("–".into(), |c| format!("{c:.1}")),
            rt.scheduling
                .as_deref()
                .map_or("–".into(), crate::wakeup::short_scheduling),
        );
    }
    let floor = r.realtime.iter().find_map(|rt| rt.floor.as_ref());
    let (threads, work) = floor.map_or((0, 0), |f| (f.threads, f.work_ns));
    let _ = writeln!(
        s,
        "\nLatencies in µs. Misses: sample periods that ended before the plant had its actuator \
         frame, of the steps stepped (recorded rows and missing ones); missing rows: steps \
         whose telemetry was lost; lost: frames that never arrived. CPU %: the roles and the launcher per second of the run's wall clock, in percent of \
         one core, the load's hogs and the floor's threads left out. Floor: the wake-up probe \
         of `cpsloop rtcheck` ({threads} threads, one pinned per CPU, at the loop's rate and \
         policy) in the bench process while the loop stepped, beside the same hogs; over \
         budget: wake-ups later than the period less {} µs of work. Each row's per-step \
         latencies are in `realtime-<wait>-<rate>hz-load<N>/latency.csv` (`step,hop,ns`).",
        us(work)
    );
}
