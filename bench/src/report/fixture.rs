//! Reports for the tests of the modules that render and compare them.

use super::*;

/// A loop result with these p50, p99 (ns) over 10 steps.
pub(crate) fn at(p50: u64, p99: u64) -> LoopResult {
    LoopResult {
        steps: 10,
        latency: Some(Stats {
            count: 10,
            p50,
            p90: p50,
            p99,
            p999: p99,
            max: p99,
        }),
        ..Default::default()
    }
}

/// One lockstep strategy's row (ratios left out).
pub(crate) fn strategy(
    name: &str,
    capped: bool,
    real_loop: LoopResult,
    floor_iceoryx2: LoopResult,
    floor_uds: LoopResult,
) -> StrategyRow {
    StrategyRow {
        strategy: name.into(),
        steps: 10,
        capped,
        real_loop,
        floor_iceoryx2,
        floor_uds,
        loop_over_floor_p50: None,
        loop_over_floor_p99: None,
        uds_over_iceoryx2_p50: None,
        uds_over_iceoryx2_p99: None,
    }
}

/// A report of these rows on a made-up 2-CPU machine.
pub(crate) fn report(lockstep: Vec<StrategyRow>, payload: Vec<PayloadRow>) -> BenchReport {
    BenchReport {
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
        lockstep,
        realtime: Vec::new(),
        throughput: None,
        memory: None,
        payload,
        zenoh: Vec::new(),
        recording: None,
        pin: "auto".into(),
        placement: "plant=0,attacker=1,controller=0,launcher=0".into(),
        placement_events: "plant=0,attacker=0,controller=0,launcher=1".into(),
        binaries: Vec::new(),
        zenoh_built: true,
        wall_s: 1.0,
    }
}
