//! `bench.md`: the report as Markdown tables (latencies in µs).

mod cells;
mod lockstep;
mod memory;
mod payload;
mod realtime;
#[cfg(test)]
mod tests;

use std::fmt::Write;

use crate::report::BenchReport;

/// The whole report as Markdown.
pub fn markdown(r: &BenchReport) -> String {
    let mut s = String::new();
    header(&mut s, r);
    lockstep::lockstep_tables(&mut s, r);
    realtime::realtime_table(&mut s, r);
    throughput_table(&mut s, r);
    memory::memory_table(&mut s, r);
    payload::payload_table(&mut s, r);
    let _ = writeln!(s, "\nBench wall time: {:.1} s.", r.wall_s);
    s
}

/// The title, the machine, the placement and the frames.
fn header(s: &mut String, r: &BenchReport) {
    let m = &r.machine;
    let _ = writeln!(s, "# cpsloop bench\n");
    let _ = writeln!(
        s,
        "Machine: {} ({} CPUs), {}. Load average (1, 5, 15 min) before: {}; after: {}.\n",
        m.cpu_model, m.cpus, m.kernel, m.loadavg_before, m.loadavg_after
    );
    let _ = writeln!(
        s,
        "Placement (`--pin {}`), the real loops and the floors alike: {} (event waits: {}).\n",
        r.pin, r.placement, r.placement_events
    );
    let f = &r.frame_bytes;
    let lockstep = if r.lockstep.is_empty() {
        "No lockstep rows.".to_string()
    } else {
        format!(
            "Lockstep steps: {} (pure spin capped at {}: three spinning processes on two cores \
             cost a scheduler tick per hop). Every step is recorded (no warm-up) in the loop \
             and the floors alike.",
            r.steps, r.spin_steps
        )
    };
    let _ = writeln!(
        s,
        "Frames: sensor {} B (plant → attacker → controller), command {} B, actuator {} B. \
         {lockstep}\n",
        f.sensor, f.command, f.actuator
    );
}

/// The in-process sim against the lockstep loop (none when not measured).
fn throughput_table(s: &mut String, r: &BenchReport) {
    let Some(t) = &r.throughput else {
        return;
    };
    let _ = writeln!(s, "\n## Throughput\n");
    let _ = writeln!(s, "| what | steps | wall | steps/s |\n|---|---|---|---|");
    let best = t.sim_wall_s.iter().copied().fold(f64::INFINITY, f64::min);
    let _ = writeln!(
        s,
        "| sim (in-process, best of {}) | {} | {:.3} s | {:.0} |",
        t.sim_wall_s.len(),
        t.sim_steps,
        best,
        t.sim_steps_per_s
    );
    let _ = writeln!(
        s,
        "| lockstep, {} (spawn + connect + steps + outputs) | {} | {:.3} s | {:.0} |",
        t.lockstep_strategy, t.lockstep_steps, t.lockstep_wall_s, t.lockstep_steps_per_s
    );
}
