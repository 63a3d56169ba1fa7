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
    lockstep_tables(&mut s, r);
    realtime_table(&mut s, r);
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

/// The lockstep rows: round trips, ratios and hops of each strategy (none when skipped).
fn lockstep_tables(s: &mut String, r: &BenchReport) {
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

/// The realtime rows: the loop at each rate and load beside the wake-up floor of the same run.
fn realtime_table(s: &mut String, r: &BenchReport) {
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
                .map_or("–".into(), super::wakeup::short_scheduling),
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

    #[test]
    fn renders_realtime_rows_with_their_floor_and_failures() {
        use super::super::report::{FloorRow, RealtimeRow};
        let ok = RealtimeRow {
            strategy: "event".into(),
            dt: 0.0005,
            steps: 100,
            steps_run: 99,
            complete: true,
            deadline_misses: Some(3),
            lost_frames: 2,
            latency: fixture::at(40_000, 90_000).latency,
            rate_hz: 2000.0,
            load: 2,
            scheduling: Some(
                "plant=fifo:49,attacker=fifo:49,controller=fifo:49,launcher=other".into(),
            ),
            missing_steps: 1,
            cpu_percent: Some(41.25),
            floor: Some(FloorRow {
                over_budget: 4,
                periods: 200,
                p50_ns: 5_000,
                p99_ns: 60_000,
                max_ns: 250_000,
                scheduling: "fifo:49".into(),
                threads: 2,
                work_ns: 100_000,
                cpu_s: 0.01,
            }),
            ..RealtimeRow::default()
        };
        // A row of a bench.json from before the grid: its rate is its dt's.
        let old: RealtimeRow = serde_json::from_str(
            r#"{"strategy":"hybrid","dt":0.001,"steps":100,"steps_run":0,"complete":false,
                "diverged":false,"deadline_misses":null,"lost_frames":0,"rejected_frames":0,
                "latency":null,"failure":"peer silent"}"#,
        )
        .expect("an old realtime row");
        let mut report = fixture::report(Vec::new(), Vec::new());
        report.realtime = vec![ok, old];
        let md = markdown(&report);
        assert!(
            md.contains(
                "| 2000 Hz | 2 | event | 3/100 | 1 | 2 | 41.2 | fifo:49, launcher other | \
                 40.0 / 90.0 / 90.0 | 4/200 | 60.0 | 250.0 | complete |"
            ),
            "{md}"
        );
        assert!(
            md.contains("| 1000 Hz | 0 | hybrid | –/0 | 0 | 0 | – | – | – | – | – | – | failed: peer silent |"),
            "{md}"
        );
        assert!(md.contains("(2 threads, one pinned per CPU"), "{md}");
        assert!(
            !md.contains("## Lockstep") && md.contains("No lockstep rows."),
            "{md}"
        );
    }
}
