//! The payload sweep of `cpsloop bench --payload 64,1K,16K,256K,1M`: the bare 4-hop lockstep
//! loop with every frame padded to each size, over iceoryx2 zero-copy ([`iox`]) and over a
//! Unix stream socket ([`stream`]), through three `cpsloop bench-child` processes each; what
//! each side does per hop is in [`frame`]. [`chart`] draws `bench.png`.

pub mod chart;
pub mod frame;
pub mod hops;
pub mod iox;
pub mod stream;

use std::path::Path;
use std::time::Duration;

use anyhow::{Context, Result};
use cpsloop_common::naming::Channel;

use super::children::{self, FloorSpec};
use super::hops::PlantOutcome;
use super::report::{ratio, LoopResult, PayloadRow};
use super::{Role, Transport};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{create_node, WaitStrategy, Waiter};
use cpsloop_runtime::proc::connect::wait_until;
use iox::{IoxRx, IoxTx};
use stream::{StreamRx, StreamTx};

/// One floor role process of the sweep, frames of `bytes`; the plant returns what it measured.
#[allow(clippy::too_many_arguments)]
pub fn run_role(
    transport: Transport,
    role: Role,
    loop_id: &str,
    sockets: Option<&Path>,
    wait: WaitStrategy,
    steps: u64,
    bytes: usize,
    timeout: Duration,
    shutdown: Shutdown,
) -> Result<Option<PlantOutcome>> {
    let waiter = Waiter::new(wait, shutdown.clone());
    match transport {
        Transport::Iceoryx2 => over_iceoryx2(role, loop_id, &waiter, steps, bytes, timeout),
        Transport::Uds => {
            let dir = sockets.context("--sockets DIR is required with --transport uds")?;
            over_stream(role, dir, &waiter, steps, bytes, timeout)
        }
    }
}

fn over_iceoryx2(
    role: Role,
    loop_id: &str,
    w: &Waiter,
    steps: u64,
    bytes: usize,
    t: Duration,
) -> Result<Option<PlantOutcome>> {
    let node = create_node(loop_id, &format!("payload-{}", role.name()), None)?;
    let sd = &w.shutdown;
    let tx = |c| IoxTx::new(&node, loop_id, c, bytes);
    let rx = |c| IoxRx::new(&node, loop_id, c, bytes, w, t);
    let ready = |txs: &[&IoxTx], rxs: &[&IoxRx]| -> Result<()> {
        wait_until("the payload floor's peers", t, sd, || {
            txs.iter().all(|p| p.subscribers() >= 1) && rxs.iter().all(|p| p.publishers() == 1)
        })?;
        txs.iter().try_for_each(|p| p.update_connections())?;
        rxs.iter().try_for_each(|p| p.update_connections())
    };
    match role {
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

fn over_stream(
    role: Role,
    dir: &Path,
    w: &Waiter,
    steps: u64,
    bytes: usize,
    t: Duration,
) -> Result<Option<PlantOutcome>> {
    let sd = &w.shutdown;
    let rx = |name| StreamRx::bind(dir, name, bytes, w, t);
    let tx = |name| StreamTx::connect(dir, name, bytes, t, sd);
    match role {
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
pub struct Sweep<'a> {
    pub exe: &'a Path,
    pub out: &'a Path,
    pub pid: u32,
    pub wait: WaitStrategy,
    pub steps: u64,
    pub timeout: f64,
    /// Where the floor's processes run.
    pub placement: cpsloop_runtime::placement::Placement,
}

/// One transport at one frame size (a failure is a result that says so).
pub fn measure(s: &Sweep, transport: Transport, bytes: usize, shutdown: &Shutdown) -> LoopResult {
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
pub fn row(s: &Sweep, bytes: usize, iceoryx2: LoopResult, uds: LoopResult) -> PayloadRow {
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
                let out = crate::roles_in_threads(move |role| {
                    let sd = Shutdown::never();
                    run_role(transport, role, &id, Some(&d), w, steps, bytes, t, sd)
                });
                assert_eq!(out.latency.count, steps, "{name} {bytes}");
                assert_eq!(out.hops.controller_to_attacker.count, steps);
            }
        }
    }
}
