//! The same bare 4-hop loop over Unix domain datagram sockets (the baseline a zero-copy
//! transport has to beat), on the runtime's datagram transport
//! ([`cpsloop_runtime::transport::uds`]): each receiver binds one socket per channel, each
//! sender connects to it; every frame is copied into the kernel and out again.
//!
//! Waiting mirrors `cpsloop_runtime::ipc::wait` ([`super::poll`]): `event` blocks in `poll(2)`, `spin`
//! polls the non-blocking socket, `hybrid` polls with `yield_now` and then with 50 µs sleeps.

use std::path::Path;
use std::time::Duration;

use anyhow::Result;

use super::hops::{self, PlantOutcome, WaitedRx};
use super::{poll, Role};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{WaitError, WaitStrategy, Waiter};
use cpsloop_runtime::transport::uds::{UdsRx, UdsTx, Wire};
use cpsloop_runtime::transport::FrameRx as _;

/// A receiver of the runtime's Unix datagram transport with this process's wait strategy.
struct Waited<T> {
    rx: UdsRx<T>,
    waiter: Waiter,
    timeout: Duration,
}

impl<T: Wire> Waited<T> {
    fn bind(dir: &Path, name: &str, waiter: &Waiter, timeout: Duration) -> Result<Self> {
        Ok(Self {
            rx: UdsRx::bind(dir, name)?,
            waiter: waiter.clone(),
            timeout,
        })
    }
}

impl<T: Wire> WaitedRx<T> for Waited<T> {
    fn recv(&self, what: &'static str) -> Result<T, WaitError> {
        let mut block = |slice| self.rx.block(slice).map(|_| ());
        poll::wait_for(
            &self.waiter,
            self.timeout,
            what,
            || self.rx.try_recv(),
            Some(&mut block),
        )
    }
}

/// One floor role process over Unix datagram sockets in `dir`.
pub fn run_role(
    role: Role,
    dir: &Path,
    wait: WaitStrategy,
    steps: u64,
    timeout: Duration,
    shutdown: Shutdown,
) -> Result<Option<PlantOutcome>> {
    let waiter = Waiter::new(wait, shutdown.clone());
    let sd = &shutdown;
    match role {
        Role::Plant => {
            let rx = Waited::bind(dir, "actuator", &waiter, timeout)?;
            let tx = UdsTx::connect(dir, "sensor-true", timeout, sd)?;
            hops::plant(&tx, &rx, steps).map(Some)
        }
        Role::Attacker => {
            let rx_true = Waited::bind(dir, "sensor-true", &waiter, timeout)?;
            let rx_cmd = Waited::bind(dir, "command", &waiter, timeout)?;
            let tx_att = UdsTx::connect(dir, "sensor-attacked", timeout, sd)?;
            let tx_act = UdsTx::connect(dir, "actuator", timeout, sd)?;
            hops::attacker(&rx_true, &tx_att, &rx_cmd, &tx_act)?;
            Ok(None)
        }
        Role::Controller => {
            let rx = Waited::bind(dir, "sensor-attacked", &waiter, timeout)?;
            let tx = UdsTx::connect(dir, "command", timeout, sd)?;
            hops::controller(&rx, &tx)?;
            Ok(None)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_floor_loop_runs_over_sockets_in_threads() {
        let dir = tempfile::tempdir().expect("temp dir");
        let steps = 200;
        for wait in [WaitStrategy::Event, WaitStrategy::Hybrid] {
            let d = dir.path().to_path_buf();
            let t = Duration::from_secs_f64(cpsloop_runtime::DEFAULT_TIMEOUT_S);
            let out = super::super::roles_in_threads(move |role| {
                run_role(role, &d, wait, steps, t, Shutdown::never())
            });
            assert_eq!(out.latency.count, steps);
            assert_eq!(out.hops.attacker_to_plant.count, steps);
        }
    }
}
