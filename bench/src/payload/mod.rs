//! The payload sweep of `cpsloop bench --payload 64,1K,16K,256K,1M`: the bare 4-hop lockstep
//! loop with every frame padded to each size, over iceoryx2 zero-copy ([`iox`]) and over a
//! Unix stream socket ([`stream`]), through three `cpsloop bench-child` processes each; what
//! each side does per hop is in [`frame`]. [`chart`] draws `bench.png`.

pub(crate) mod chart;
pub(crate) mod frame;
mod hops;
mod iox;
mod stream;
mod wait;

use std::path::Path;
use std::time::Duration;

use anyhow::{Context, Result};
use cpsloop_common::naming::Channel;

use crate::child::{Role, Transport};
use crate::children::{self, FloorSpec};
use crate::floor::PlantOutcome;
use crate::report::{ratio, LoopResult, PayloadRow};
use crate::run::Ctx;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{create_node, WaitStrategy};
use cpsloop_runtime::proc::connect::wait_until;
use iox::{IoxRx, IoxTx};
use stream::{StreamRx, StreamTx};
use wait::Pace;

/// One process of the sweep: its role, transport and frames.
pub(crate) struct RoleSpec<'a> {
    pub(crate) transport: Transport,
    pub(crate) role: Role,
    pub(crate) loop_id: &'a str,
    /// The socket folder (uds).
    pub(crate) sockets: Option<&'a Path>,
    pub(crate) wait: WaitStrategy,
    pub(crate) steps: u64,
    /// Every frame's length.
    pub(crate) bytes: usize,
    /// Longest wait for one frame.
    pub(crate) timeout: Duration,
    pub(crate) shutdown: Shutdown,
}

/// One floor role process of the sweep; the plant returns what it measured.
pub(crate) fn run_role(spec: &RoleSpec) -> Result<Option<PlantOutcome>> {
    let pace = Pace {
        strategy: spec.wait,
        timeout: spec.timeout,
        shutdown: spec.shutdown.clone(),
    };
    match spec.transport {
        Transport::Iceoryx2 => over_iceoryx2(spec, &pace),
        Transport::Uds => {
            let dir = spec
                .sockets
                .context("--sockets DIR is required with --transport uds")?;
            over_stream(spec, dir, &pace)
        }
    }
}

fn over_iceoryx2(spec: &RoleSpec, pace: &Pace) -> Result<Option<PlantOutcome>> {
    let (loop_id, bytes, steps) = (spec.loop_id, spec.bytes, spec.steps);
    let node = create_node(loop_id, &format!("payload-{}", spec.role.name()), None)?;
    let (sd, t) = (&pace.shutdown, pace.timeout);
    let tx = |c| IoxTx::new(&node, loop_id, c, bytes);
    let rx = |c| IoxRx::new(&node, loop_id, c, bytes, pace);
    let ready = |txs: &[&IoxTx], rxs: &[&IoxRx]| -> Result<()> {
        wait_until("the payload floor's peers", t, sd, || {
            txs.iter().all(|p| p.subscribers() >= 1) && rxs.iter().all(|p| p.publishers() == 1)
        })?;
        txs.iter().try_for_each(|p| p.update_connections())?;
        rxs.iter().try_for_each(|p| p.update_connections())
    };
    match spec.role {
        Role::Plant => {
            let (mut s, mut a) = (tx(Channel::SensorTrue)?, rx(Channel::Actuator)?);
            ready(&[&s], &[&a])?;
            hops::plant(&mut s, &mut a, steps).map(Some)
        }
        Role::Attacker => {
            let (mut rt, mut ta) = (rx(Channel::SensorTrue)?, tx(Channel::SensorAttacked)?);
            let (mut rc, mut tc) = (rx(Channel::Command)?, tx(Channel::Actuator)?);
            ready(&[&ta, &tc], &[&rt, &rc])?;
            hops::attacker(&mut rt, &mut ta, &mut rc, &mut tc).map(|()| None)
        }
        Role::Controller => {
            let (mut r, mut c) = (rx(Channel::SensorAttacked)?, tx(Channel::Command)?);
            ready(&[&c], &[&r])?;
            hops::controller(&mut r, &mut c).map(|()| None)
        }
    }
}

fn over_stream(spec: &RoleSpec, dir: &Path, pace: &Pace) -> Result<Option<PlantOutcome>> {
    let (bytes, steps) = (spec.bytes, spec.steps);
    let (sd, t) = (&pace.shutdown, pace.timeout);
    let rx = |name| StreamRx::bind(dir, name, bytes, pace);
    let tx = |name| StreamTx::connect(dir, name, bytes, t, sd);
    match spec.role {
        Role::Plant => {
            let mut a = rx("actuator")?;
            let mut s = tx("sensor-true")?;
            hops::plant(&mut s, &mut a, steps).map(Some)
        }
        Role::Attacker => {
            let (mut rt, mut rc) = (rx("sensor-true")?, rx("command")?);
            let (mut ta, mut tc) = (tx("sensor-attacked")?, tx("actuator")?);
            hops::attacker(&mut rt, &mut ta, &mut rc, &mut tc).map(|()| None)
        }
        Role::Controller => {
            let mut r = rx("sensor-attacked")?;
            let mut c = tx("command")?;
            hops::controller(&mut r, &mut c).map(|()| None)
        }
    }
}

/// What the sweep shares with the rest of one bench run.
struct Sweep<'a> {
    exe: &'a Path,
    out: &'a Path,
    pid: u32,
    wait: WaitStrategy,
    steps: u64,
    timeout: f64,
    /// Where the floor's processes run.
    placement: cpsloop_runtime::placement::Placement,
}

/// The payload sweep: every size over both transports (empty when skipped or interrupted).
pub(crate) fn rows(ctx: &Ctx, progress: &mut dyn FnMut(&str)) -> Vec<PayloadRow> {
    let args = ctx.args;
    if args.payload_steps == 0 {
        return Vec::new();
    }
    let sweep = Sweep {
        exe: &ctx.exe,
        out: &ctx.out,
        pid: ctx.pid,
        wait: args.payload_wait,
        steps: args.payload_steps,
        timeout: cpsloop_runtime::DEFAULT_TIMEOUT_S,
        placement: ctx.placement,
    };
    let mut rows = Vec::new();
    for &bytes in &args.payload {
        if ctx.shutdown.requested() {
            break;
        }
        let name = frame::size_name(bytes);
        progress(&format!("payload {name}: iceoryx2 floor"));
        let iox = measure(&sweep, Transport::Iceoryx2, bytes, &ctx.shutdown);
        progress(&format!("payload {name}: Unix stream floor"));
        let uds = measure(&sweep, Transport::Uds, bytes, &ctx.shutdown);
        rows.push(row(&sweep, bytes, iox, uds));
    }
    rows
}

/// One transport at one frame size (a failure is a result that says so).
fn measure(s: &Sweep, transport: Transport, bytes: usize, shutdown: &Shutdown) -> LoopResult {
    let sockets = (transport == Transport::Uds)
        .then(|| std::env::temp_dir().join(format!("cpsloop-bench-{}-payload-{bytes}", s.pid)));
    let spec = FloorSpec {
        exe: s.exe,
        transport,
        wait: s.wait,
        steps: s.steps,
        loop_id: format!("bench-{}-payload-{}-{bytes}", s.pid, transport.name()),
        dir: s.out.join(format!("payload-{}-{bytes}", transport.name())),
        sockets: sockets.clone(),
        timeout: s.timeout,
        payload: Some(bytes),
        placement: s.placement,
    };
    let made = sockets
        .as_deref()
        .map_or(Ok(()), cpsloop_runtime::output::ensure_dir);
    let result = made
        .and_then(|()| children::run_floor(&spec, shutdown))
        .unwrap_or_else(|e| LoopResult::failed(s.steps, format!("{e:#}")));
    if let Some(dir) = sockets {
        let _ = std::fs::remove_dir_all(dir);
    }
    result
}

/// The row of one frame size from its two measurements.
fn row(s: &Sweep, bytes: usize, iceoryx2: LoopResult, uds: LoopResult) -> PayloadRow {
    let p50 = |r: &LoopResult| r.latency.map(|x| x.p50);
    let p99 = |r: &LoopResult| r.latency.map(|x| x.p99);
    PayloadRow {
        bytes,
        strategy: s.wait.name().into(),
        steps: s.steps,
        uds_over_iceoryx2_p50: ratio(p50(&uds), p50(&iceoryx2)),
        uds_over_iceoryx2_p99: ratio(p99(&uds), p99(&iceoryx2)),
        iceoryx2,
        uds,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_payload_loop_runs_over_both_transports_in_threads() {
        let dir = tempfile::tempdir().expect("temp dir");
        let steps = 50;
        for transport in [Transport::Iceoryx2, Transport::Uds] {
            for bytes in [64, 1 << 20] {
                let name = transport.name();
                let id = format!("payloadtest-{}-{name}-{bytes}", std::process::id());
                let d = dir.path().join(format!("{name}-{bytes}"));
                std::fs::create_dir_all(&d).expect("socket dir");
                let t = Duration::from_secs_f64(cpsloop_runtime::DEFAULT_TIMEOUT_S);
                let w = WaitStrategy::Hybrid;
                let out = crate::floor::tests::roles_in_threads(move |role| {
                    run_role(&RoleSpec {
                        transport,
                        role,
                        loop_id: &id,
                        sockets: Some(&d),
                        wait: w,
                        steps,
                        bytes,
                        timeout: t,
                        shutdown: Shutdown::never(),
                    })
                });
                assert_eq!(out.latency.count, steps, "{name} {bytes}");
                assert_eq!(out.hops.controller_to_attacker.count, steps);
            }
        }
    }
}
