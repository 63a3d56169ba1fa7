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
    let _ = writeln!(
        s,
        "Placement (`--pin {}`), the real loops and the floors alike: {} (event waits: {}).\n",
        r.pin, r.placement, r.placement_events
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
        let _ = writeln!(
            s,
            "\nEach row's per-step latencies are in `realtime-<wait>/latency.csv` (`step,hop,ns`)."
        );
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
    payload_table(&mut s, r);
    let _ = writeln!(s, "\nBench wall time: {:.1} s.", r.wall_s);
    s
}

/// The payload sweep: both transports per frame size, and how many times faster iceoryx2 is.
fn payload_table(s: &mut String, r: &BenchReport) {
    let Some(first) = r.payload.first() else {
        return;
    };
    let _ = writeln!(
        s,
        "\n## Payload sweep: round trip (µs) against frame size\n"
    );
    let _ = writeln!(
        s,
        "Bare 4-hop lockstep loop, every frame padded to the size, {} wait, {} round trips per \
         size and transport. Per hop the sender writes every byte of the frame (in place in the \
         loaned iceoryx2 sample; into its buffer before the socket copies it into the kernel) \
         and the receiver reads one byte per 64-byte cache line (in place in the sample; in its \
         buffer after the socket copied it out). UDS here is a Unix stream socket (SOCK_STREAM): \
         datagrams of 256 KiB and more exceed an unprivileged socket buffer. Chart: bench.png.\n",
        first.strategy, first.steps
    );
    let _ = writeln!(
        s,
        "| frame | path | count | p50 | p90 | p99 | p99.9 | max |\n|---|---|---|---|---|---|---|---|"
    );
    for p in &r.payload {
        let name = super::payload::frame::size_name(p.bytes);
        loop_row(s, &name, "iceoryx2 (zero-copy)", &p.iceoryx2);
        loop_row(s, &name, "Unix stream socket", &p.uds);
    }
    let _ = writeln!(
        s,
        "\n| frame | UDS/iceoryx2 p50 | UDS/iceoryx2 p99 |\n|---|---|---|"
    );
    for p in &r.payload {
        let _ = writeln!(
            s,
            "| {} | {} | {} |",
            super::payload::frame::size_name(p.bytes),
            x(p.uds_over_iceoryx2_p50),
            x(p.uds_over_iceoryx2_p99)
        );
    }
}

#[cfg(test)]
mod tests {
    use super::super::report::{fixture, PayloadRow};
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
        let mut row = fixture::strategy(
            "hybrid",
            false,
            ok.clone(),
            ok,
            LoopResult::failed(10, "peer silent".into()),
        );
        row.loop_over_floor_p50 = Some(1.0);
        row.loop_over_floor_p99 = Some(1.0);
        let md = markdown(&fixture::report(vec![row], Vec::new()));
        assert!(md.contains(
            "| hybrid | loop (3 roles + recorder) | 10 | 18.4 | 20.0 | 30.0 | 40.0 | 50.0 |"
        ));
        assert!(md.contains("| hybrid | floor Unix datagram | failed: peer silent"));
        assert!(md.contains("| hybrid | 1.00× | 1.00× | – | – |"));
        assert!(!md.contains("Payload sweep"));
    }

    #[test]
    fn renders_the_payload_sweep_with_its_ratios() {
        let row = PayloadRow {
            bytes: 256 * 1024,
            strategy: "hybrid".into(),
            steps: 10,
            iceoryx2: fixture::at(30_000, 90_000),
            uds: fixture::at(150_000, 300_000),
            uds_over_iceoryx2_p50: Some(5.0),
            uds_over_iceoryx2_p99: Some(3.33),
        };
        let md = markdown(&fixture::report(Vec::new(), vec![row]));
        assert!(md.contains("| 256 KiB | iceoryx2 (zero-copy) | 10 | 30.0 | 30.0 | 90.0 |"));
        assert!(md.contains("| 256 KiB | 5.00× | 3.33× |"), "{md}");
    }
}
