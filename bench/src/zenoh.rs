//! The real loop over Zenoh on loopback (`cpsloop run --transport zenoh`), measured in the
//! same bench run as each lockstep row's iceoryx2 loop and floors, and its ratios to them
//! (docs/PERFORMANCE.md "Zenoh").

use std::path::Path;

use serde::{Deserialize, Serialize};

use super::mac_cost::{self, MacCost};
use super::report::{ratio, LoopResult, StrategyRow};
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::launcher::{self, RunArgs};
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::placement::PinSpec;
use cpsloop_runtime::proc::Mode;
use cpsloop_runtime::transport::opts::{TransportKind, TransportOpts};

/// The loop over Zenoh beside one lockstep row.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ZenohRow {
    /// The wait strategy.
    pub strategy: String,
    /// Steps of the run.
    pub steps: u64,
    /// The real loop with every data channel over Zenoh.
    pub real_loop_zenoh: LoopResult,
    /// Round trip of the Zenoh loop over the Unix datagram floor's.
    pub over_uds_floor_p50: Option<f64>,
    /// The same ratio at p99.
    pub over_uds_floor_p99: Option<f64>,
    /// Round trip of the Zenoh loop over the iceoryx2 loop's.
    pub over_iceoryx2_loop_p50: Option<f64>,
    /// The same ratio at p99.
    pub over_iceoryx2_loop_p99: Option<f64>,
    /// The frame MAC's cost per hop, measured right after this loop (absent in reports
    /// from before frames were authenticated).
    #[serde(default)]
    pub mac: Option<MacCost>,
}

/// One Zenoh loop per lockstep row (the same strategy, `strategies[i]` for row i, and steps).
pub(crate) fn rows(
    pin: &PinSpec,
    out: &Path,
    pid: u32,
    strategies: &[WaitStrategy],
    lockstep: &[StrategyRow],
    progress: &mut dyn FnMut(&str),
) -> Vec<ZenohRow> {
    lockstep
        .iter()
        .zip(strategies)
        .map(|(row, &wait)| {
            let name = wait.name();
            progress(&format!(
                "lockstep {name}: real loop over zenoh, {} steps",
                row.steps
            ));
            let l = measure(
                pin,
                wait,
                row.steps,
                &format!("bench-{pid}-zenoh-{name}"),
                out,
            );
            ZenohRow {
                strategy: name.into(),
                steps: row.steps,
                over_uds_floor_p50: ratio(p50(&l), p50(&row.floor_uds)),
                over_uds_floor_p99: ratio(p99(&l), p99(&row.floor_uds)),
                over_iceoryx2_loop_p50: ratio(p50(&l), p50(&row.real_loop)),
                over_iceoryx2_loop_p99: ratio(p99(&l), p99(&row.real_loop)),
                real_loop_zenoh: l,
                mac: Some(mac_cost::measure()),
            }
        })
        .collect()
}

fn p50(r: &LoopResult) -> Option<u64> {
    r.latency.map(|s| s.p50)
}

fn p99(r: &LoopResult) -> Option<u64> {
    r.latency.map(|s| s.p99)
}

fn measure(pin: &PinSpec, wait: WaitStrategy, steps: u64, loop_id: &str, out: &Path) -> LoopResult {
    let args = RunArgs {
        scenario: ScenarioOpts {
            steps: Some(steps),
            ..ScenarioOpts::default()
        },
        mode: Mode::Lockstep,
        wait: Some(wait),
        loop_id: Some(loop_id.into()),
        out: Some(out.join(format!("loop-zenoh-{}", wait.name()))),
        pin: pin.clone(),
        transport: TransportOpts {
            kind: TransportKind::Zenoh,
            ..TransportOpts::default()
        },
        ..RunArgs::default()
    };
    match launcher::run(&args) {
        Ok(o) => LoopResult {
            steps: o.summary.metrics.steps_run,
            latency: o.summary.latency_ns,
            hops: o.summary.hops_ns,
            wall_s: o.summary.wall_s,
            vm_hwm_kib: Vec::new(),
            failure: o.failure,
        },
        Err(e) => LoopResult::failed(steps, format!("the loop over zenoh: {e:#}")),
    }
}

fn us(v: Option<u64>) -> String {
    v.map_or_else(
        || "failed".into(),
        |ns| format!("{:.1}", ns as f64 / 1000.0),
    )
}

fn x(r: Option<f64>) -> String {
    r.map_or_else(|| "–".into(), |v| format!("{v:.2}×"))
}

/// The bench.md section of the Zenoh rows and the MAC's cost beside them (empty without
/// rows).
pub fn markdown(rows: &[ZenohRow], lockstep: &[StrategyRow]) -> String {
    if rows.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "\n## Lockstep over Zenoh (loopback TCP), round trip µs p50 / p99\n\n\
         | strategy | UDS floor | iceoryx2 loop | Zenoh loop | Zenoh / UDS floor | Zenoh / iceoryx2 loop |\n\
         | --- | --- | --- | --- | --- | --- |\n",
    );
    for (z, l) in rows.iter().zip(lockstep) {
        s += &format!(
            "| {} | {} / {} | {} / {} | {} / {} | {} / {} | {} / {} |\n",
            z.strategy,
            us(p50(&l.floor_uds)),
            us(p99(&l.floor_uds)),
            us(p50(&l.real_loop)),
            us(p99(&l.real_loop)),
            us(p50(&z.real_loop_zenoh)),
            us(p99(&z.real_loop_zenoh)),
            x(z.over_uds_floor_p50),
            x(z.over_uds_floor_p99),
            x(z.over_iceoryx2_loop_p50),
            x(z.over_iceoryx2_loop_p99),
        );
    }
    s + &mac_markdown(rows)
}

/// The table of the frame MAC's cost per hop beside each Zenoh loop's round trip (empty
/// when no row measured it).
fn mac_markdown(rows: &[ZenohRow]) -> String {
    let measured: Vec<(&ZenohRow, MacCost)> =
        rows.iter().filter_map(|z| z.mac.map(|m| (z, m))).collect();
    if measured.is_empty() {
        return String::new();
    }
    let mut s = String::from(
        "\n## Frame MAC (HMAC-SHA256, 16 B) per hop beside the Zenoh round trip\n\n\
         | strategy | seal + check, ns: sensor / command / actuator | 4 hops, µs | Zenoh loop p50, µs | 4 hops / Zenoh p50 |\n\
         | --- | --- | --- | --- | --- |\n",
    );
    for (z, m) in measured {
        let rt = m.round_trip_ns();
        let zenoh = p50(&z.real_loop_zenoh);
        let share = zenoh
            .filter(|&p| p > 0)
            .map_or_else(|| "–".into(), |p| format!("{:.2} %", 100.0 * rt / p as f64));
        s += &format!(
            "| {} | {:.0} / {:.0} / {:.0} | {:.2} | {} | {} |\n",
            z.strategy,
            m.sensor_ns,
            m.command_ns,
            m.actuator_ns,
            rt / 1000.0,
            us(zenoh),
            share
        );
    }
    s
}
