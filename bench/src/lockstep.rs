//! The lockstep rows: per wait strategy the real loop, then its floor over iceoryx2 and over
//! Unix datagram sockets (three `cpsloop bench-child` processes each, [`crate::floor`]), and
//! their ratios.

use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::output::ensure_dir;

use crate::child::Transport;
use crate::children::{self, FloorSpec};
use crate::real;
use crate::report::{ratio, LoopResult, StrategyRow};
use crate::run::{or_failed, Ctx};

fn p50(r: &LoopResult) -> Option<u64> {
    r.latency.map(|s| s.p50)
}

fn p99(r: &LoopResult) -> Option<u64> {
    r.latency.map(|s| s.p99)
}

/// One row per lockstep strategy, until termination is requested (none with 0 steps).
pub(crate) fn rows(ctx: &Ctx, progress: &mut dyn FnMut(&str)) -> Vec<StrategyRow> {
    let mut rows = Vec::new();
    for &w in &ctx.args.strategies {
        if ctx.shutdown.requested() || ctx.args.steps == 0 {
            break;
        }
        rows.push(row(ctx, w, progress));
    }
    rows
}

/// One floor of `w` over `transport` (a failure is a result that says so).
fn floor(ctx: &Ctx, w: WaitStrategy, steps: u64, transport: Transport) -> LoopResult {
    let (name, pid) = (w.name(), ctx.pid);
    let (loop_id, dir, sockets) = match transport {
        Transport::Iceoryx2 => (
            format!("bench-{pid}-floor-{name}"),
            format!("floor-iceoryx2-{name}"),
            None,
        ),
        Transport::Uds => (
            format!("bench-{pid}-uds-{name}"),
            format!("floor-uds-{name}"),
            Some(std::env::temp_dir().join(format!("cpsloop-bench-{pid}-{name}"))),
        ),
    };
    let spec = FloorSpec {
        exe: &ctx.exe,
        transport,
        wait: w,
        steps,
        loop_id,
        dir: ctx.out.join(dir),
        sockets: sockets.clone(),
        timeout: cpsloop_runtime::DEFAULT_TIMEOUT_S,
        payload: None,
        placement: if w.uses_events() {
            ctx.placement_events
        } else {
            ctx.placement
        },
    };
    let made = sockets.as_deref().map_or(Ok(()), ensure_dir);
    let result = or_failed(
        steps,
        made.and_then(|()| children::run_floor(&spec, &ctx.shutdown)),
    );
    if let Some(dir) = sockets {
        let _ = std::fs::remove_dir_all(dir);
    }
    result
}

/// One wait strategy in lockstep: the real loop, then the iceoryx2 and UDS floors.
fn row(ctx: &Ctx, w: WaitStrategy, progress: &mut dyn FnMut(&str)) -> StrategyRow {
    let args = ctx.args;
    let capped = w == WaitStrategy::Spin && args.steps > args.spin_steps;
    let steps = if capped { args.spin_steps } else { args.steps };
    let (name, pid) = (w.name(), ctx.pid);
    progress(&format!("lockstep {name}: real loop, {steps} steps"));
    let real_loop = or_failed(
        steps,
        real::lockstep(
            &args.pin,
            w,
            steps,
            &format!("bench-{pid}-{name}"),
            &ctx.out.join(format!("loop-{name}")),
        ),
    );
    progress(&format!("lockstep {name}: iceoryx2 floor"));
    let floor_iceoryx2 = floor(ctx, w, steps, Transport::Iceoryx2);
    progress(&format!("lockstep {name}: Unix datagram floor"));
    let floor_uds = floor(ctx, w, steps, Transport::Uds);
    StrategyRow {
        strategy: name.into(),
        steps,
        capped,
        loop_over_floor_p50: ratio(p50(&real_loop), p50(&floor_iceoryx2)),
        loop_over_floor_p99: ratio(p99(&real_loop), p99(&floor_iceoryx2)),
        uds_over_iceoryx2_p50: ratio(p50(&floor_uds), p50(&floor_iceoryx2)),
        uds_over_iceoryx2_p99: ratio(p99(&floor_uds), p99(&floor_iceoryx2)),
        real_loop,
        floor_iceoryx2,
        floor_uds,
    }
}
