//! `bench.md`: the report as Markdown tables (latencies in µs).

use std::collections::BTreeMap;
use std::fmt::Write;

use super::report::{BenchReport, Hops, LoopResult, Stats};

fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1000.0)
}

fn x(r: Option<f64>) -> String {
    r.map_or("–".into(), |v| format!("{v:.2}×"))
}

fn stats_cells(s: &Stats) -> String {
    format!(
        "{} | {} | {} | {} | {} | {}",
        s.count,
        us(s.p50),
        us(s.p90),
        us(s.p99),
        us(s.p999),
        us(s.max)
    )
}

fn loop_row(out: &mut String, strategy: &str, what: &str, r: &LoopResult) {
    let cells = match (&r.latency, &r.failure) {
        (Some(s), _) => stats_cells(s),
        (None, Some(f)) => format!("failed: {f} | | | | |"),
        (None, None) => "– | | | | |".into(),
    };
    let _ = writeln!(out, "| {strategy} | {what} | {cells} |");
}

fn hop_row(out: &mut String, strategy: &str, what: &str, h: &Option<Hops>) {
    let Some(h) = h else { return };
    let c = |s: &Stats| format!("{} / {}", us(s.p50), us(s.p99));
    let _ = writeln!(
        out,
        "| {strategy} | {what} | {} | {} | {} | {} |",
        c(&h.plant_to_attacker),
        c(&h.attacker_to_controller),
        c(&h.controller_to_attacker),
        c(&h.attacker_to_plant)
    );
}

fn kib(k: u64) -> String {
    format!("{:.1} MiB", k as f64 / 1024.0)
}

/// Peak RSS of each floor role, the largest over the strategies, per transport.
fn floor_peaks(r: &BenchReport) -> [(&'static str, BTreeMap<String, u64>); 2] {
    let mut iox = BTreeMap::new();
    let mut uds = BTreeMap::new();
    for row in &r.lockstep {
        for (map, res) in [(&mut iox, &row.floor_iceoryx2), (&mut uds, &row.floor_uds)] {
            for (role, k) in &res.vm_hwm_kib {
                let e: &mut u64 = map.entry(role.clone()).or_default();
                *e = (*e).max(*k);
            }
        }
    }
    [("iceoryx2", iox), ("UDS", uds)]
}

/// The whole report as Markdown.
pub fn markdown(r: &BenchReport) -> String {
    let mut s = String::new();
    let m = &r.machine;
    let _ = writeln!(s, "# cpsloop bench\n");
    let _ = writeln!(
        s,
        "Machine: {} ({} CPUs), {}. Load average (1, 5, 15 min) before: {}; after: {}.\n",
        m.cpu_model, m.cpus, m.kernel, m.loadavg_before, m.loadavg_after
    );
    let f = &r.frame_bytes;
    let _ = writeln!(
        s,
        "Frames: sensor {} B (plant → attacker → controller), command {} B, actuator {} B. \
         Lockstep steps: {} (pure spin capped at {}: three spinning processes on two cores \
         cost a scheduler tick per hop). Every step is recorded (no warm-up) in the loop and \
         the floors alike.\n",
        f.sensor, f.command, f.actuator, r.steps, r.spin_steps
    );
    let _ = writeln!(s, "## Lockstep round trip (µs)\n");
    let _ = writeln!(
        s,
        "| wait | path | count | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|---|"
    );
    for row in &r.lockstep {
        let w = &row.strategy;
        loop_row(&mut s, w, "loop (3 roles + recorder)", &row.real_loop);
        loop_row(&mut s, w, "floor iceoryx2", &row.floor_iceoryx2);
        loop_row(&mut s, w, "floor Unix datagram", &row.floor_uds);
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
        hop_row(&mut s, &row.strategy, "loop", &row.real_loop.hops);
        hop_row(
            &mut s,
            &row.strategy,
            "floor iceoryx2",
            &row.floor_iceoryx2.hops,
        );
        hop_row(&mut s, &row.strategy, "floor UDS", &row.floor_uds.hops);
    }
    if !r.realtime.is_empty() {
        let _ = writeln!(s, "\n## Realtime loop\n");
        let _ = writeln!(
            s,
            "| wait | dt | steps run | deadline misses | lost | rejected | count | p50 | p90 | p99 | p99.9 | max | outcome |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        );
        for rt in &r.realtime {
            let lat = rt
                .latency
                .as_ref()
                .map_or("– | | | | | ".to_string(), stats_cells);
            let outcome = match (&rt.failure, rt.diverged) {
                (Some(f), _) => format!("failed: {f}"),
                (None, true) => "diverged".into(),
                (None, false) => "complete".into(),
            };
            let _ = writeln!(
                s,
                "| {} | {} s | {}/{} | {} | {} | {} | {lat} | {outcome} |",
                rt.strategy,
                rt.dt,
                rt.steps_run,
                rt.steps,
                rt.deadline_misses.map_or("–".into(), |d| d.to_string()),
                rt.lost_frames,
                rt.rejected_frames
            );
        }
    }
    if let Some(t) = &r.throughput {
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
    if let Some(mem) = &r.memory {
        let _ = writeln!(s, "\n## Memory\n");
        let _ = writeln!(s, "| process | peak RSS (VmHWM) |\n|---|---|");
        for (role, k) in &mem.roles_vm_hwm_kib {
            let _ = writeln!(s, "| {role} (real role, {}) | {} |", mem.strategy, kib(*k));
        }
        for (what, peaks) in floor_peaks(r) {
            for (role, k) in peaks {
                let _ = writeln!(
                    s,
                    "| floor {what} {role} (max over strategies) | {} |",
                    kib(k)
                );
            }
        }
        let _ = writeln!(
            s,
            "| bench process (runs the launcher in-process) | {} |",
            kib(mem.bench_process_vm_hwm_kib)
        );
        let _ = writeln!(
            s,
            "\nShared memory of one loop: {} files in /dev/shm, {:.1} MiB apparent, {:.1} MiB \
             allocated.\nMethod: {}.",
            mem.shm.files,
            mem.shm.apparent_bytes as f64 / (1024.0 * 1024.0),
            mem.shm.allocated_bytes as f64 / (1024.0 * 1024.0),
            mem.method
        );
    }
    let _ = writeln!(s, "\nBench wall time: {:.1} s.", r.wall_s);
    s
}

#[cfg(test)]
mod tests {
    use super::super::report::{FrameSizes, Machine, StrategyRow};
    use super::*;

    #[test]
    fn renders_rows_ratios_and_failures() {
        let ok = LoopResult {
            steps: 10,
            latency: Some(Stats {
                count: 10,
                p50: 18_400,
                p90: 20_000,
                p99: 30_000,
                p999: 40_000,
                max: 50_000,
            }),
            ..Default::default()
        };
        let report = BenchReport {
            machine: Machine {
                cpu_model: "cpu".into(),
                cpus: 2,
                kernel: "Linux".into(),
                loadavg_before: "0.1 0.2 0.3".into(),
                loadavg_after: "0.1 0.2 0.3".into(),
            },
            frame_bytes: FrameSizes {
                sensor: 144,
                command: 72,
                actuator: 80,
            },
            steps: 10,
            spin_steps: 5,
            lockstep: vec![StrategyRow {
                strategy: "hybrid".into(),
                steps: 10,
                capped: false,
                real_loop: ok.clone(),
                floor_iceoryx2: ok,
                floor_uds: LoopResult::failed(10, "peer silent".into()),
                loop_over_floor_p50: Some(1.0),
                loop_over_floor_p99: Some(1.0),
                uds_over_iceoryx2_p50: None,
                uds_over_iceoryx2_p99: None,
            }],
            realtime: Vec::new(),
            throughput: None,
            memory: None,
            wall_s: 1.0,
        };
        let md = markdown(&report);
        assert!(md.contains(
            "| hybrid | loop (3 roles + recorder) | 10 | 18.4 | 20.0 | 30.0 | 40.0 | 50.0 |"
        ));
        assert!(md.contains("| hybrid | floor Unix datagram | failed: peer silent"));
        assert!(md.contains("| hybrid | 1.00× | 1.00× | – | – |"));
    }
}
