//! The same bare 4-hop loop over Unix domain datagram sockets (the baseline a zero-copy
//! transport has to beat), on the runtime's datagram transport
//! ([`crate::runtime::transport::uds`]): each receiver binds one socket per channel, each
//! sender connects to it; every frame is copied into the kernel and out again.
//!
//! Waiting mirrors `crate::ipc::wait`: `event` blocks in `poll(2)` (≤ 50 ms at a time, then
//! checks the timeout and shutdown), `spin` polls the non-blocking socket, `hybrid` polls with
//! `yield_now` and then with 50 µs sleeps.

use std::path::Path;
use std::time::{Duration, Instant};

use anyhow::Result;

use super::hops::{self, FrameRx, PlantOutcome};
use super::Role;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::{WaitError, WaitStrategy, Waiter};
use crate::runtime::transport::uds::{UdsRx, UdsTx, Wire};
use crate::runtime::transport::FrameRx as TransportRx;

/// Longest `poll(2)` before the timeout and shutdown are checked (`event`).
const EVENT_SLICE: Duration = Duration::from_millis(50);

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

impl<T: Wire> FrameRx<T> for Waited<T> {
    fn recv(&self, what: &'static str) -> Result<T, WaitError> {
        let started = Instant::now();
        let check = || -> Result<(), WaitError> {
            if self.waiter.shutdown.requested() {
                return Err(WaitError::Shutdown);
            }
            if started.elapsed() > self.timeout {
                return Err(WaitError::Timeout {
                    what,
                    after: self.timeout,
                });
            }
            Ok(())
        };
        let mut polls: u32 = 0;
        loop {
            if let Some(f) = self.rx.try_recv()? {
                return Ok(f);
            }
            match self.waiter.strategy {
                WaitStrategy::Event => {
                    self.rx.block(EVENT_SLICE)?;
                    check()?;
                }
                WaitStrategy::Spin => {
                    std::hint::spin_loop();
                    polls = polls.wrapping_add(1);
                    if polls % 4096 == 0 {
                        check()?;
                    }
                }
                WaitStrategy::Hybrid => {
                    let yields = self.waiter.yields;
                    if polls < yields {
                        std::thread::yield_now();
                    } else {
                        std::thread::sleep(Duration::from_micros(50));
                    }
                    polls = polls.saturating_add(1);
                    if polls % 256 == 0 || polls > yields {
                        check()?;
                    }
                }
            }
        }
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
            let t = Duration::from_secs_f64(crate::runtime::DEFAULT_TIMEOUT_S);
            let spawn = |role: Role| {
                let d = d.clone();
                std::thread::spawn(move || run_role(role, &d, wait, steps, t, Shutdown::never()))
            };
            let c = spawn(Role::Controller);
            let a = spawn(Role::Attacker);
            let p = spawn(Role::Plant);
            let out = p
                .join()
                .expect("plant thread")
                .expect("plant")
                .expect("plant outcome");
            assert!(a
                .join()
                .expect("attacker thread")
                .expect("attacker")
                .is_none());
            assert!(c
                .join()
                .expect("controller thread")
                .expect("controller")
                .is_none());
            assert_eq!(out.latency.count, steps);
            assert_eq!(out.hops.attacker_to_plant.count, steps);
        }
    }
}
