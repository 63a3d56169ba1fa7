//! The transport floor over iceoryx2: the bare 4-hop loop ([`super::hops`]) on the project's own
//! ports and wait strategies (`cpsloop_runtime::ipc`), in three processes, without role compute,
//! telemetry or launcher. What the real loop costs beyond this is the loop's own overhead.

use std::fmt::Debug;
use std::time::Duration;

use anyhow::Result;
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_common::naming::Channel;
use iceoryx2::prelude::ZeroCopySend;

use super::hops::{self, PlantOutcome, WaitedRx};
use super::Role;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{create_node, Rx, Tx, WaitError, WaitStrategy, Waiter};
use cpsloop_runtime::proc::connect::wait_until;

/// A subscriber with the process's wait strategy.
struct Waited<'a, T: Debug + ZeroCopySend + Copy + 'static> {
    rx: &'a Rx<T>,
    waiter: &'a Waiter,
    timeout: Duration,
}

impl<'a, T: Debug + ZeroCopySend + Copy + 'static> Waited<'a, T> {
    fn new(rx: &'a Rx<T>, waiter: &'a Waiter, timeout: Duration) -> Self {
        Self {
            rx,
            waiter,
            timeout,
        }
    }
}

impl<T: Debug + ZeroCopySend + Copy + 'static> WaitedRx<T> for Waited<'_, T> {
    fn recv(&self, what: &'static str) -> Result<T, WaitError> {
        self.waiter.recv(self.rx, what, self.timeout)
    }
}

/// One floor role process over iceoryx2; the plant returns what it measured.
pub fn run_role(
    role: Role,
    loop_id: &str,
    wait: WaitStrategy,
    steps: u64,
    timeout: Duration,
    shutdown: Shutdown,
) -> Result<Option<PlantOutcome>> {
    let node = create_node(loop_id, &format!("floor-{}", role.name()), None)?;
    let ev = wait.uses_events();
    let waiter = Waiter::new(wait, shutdown.clone());
    let w = &waiter;
    match role {
        Role::Plant => {
            let tx = Tx::<SensorFrame>::new(&node, loop_id, Channel::SensorTrue, ev)?;
            let rx = Rx::<ActuatorFrame>::new(&node, loop_id, Channel::Actuator, ev)?;
            wait_until("the floor attacker", timeout, &shutdown, || {
                tx.subscribers() >= 1 && rx.publishers() == 1
            })?;
            tx.update_connections()?;
            rx.update_connections()?;
            hops::plant(&tx, &Waited::new(&rx, w, timeout), steps).map(Some)
        }
        Role::Attacker => {
            let rx_true = Rx::<SensorFrame>::new(&node, loop_id, Channel::SensorTrue, ev)?;
            let tx_att = Tx::<SensorFrame>::new(&node, loop_id, Channel::SensorAttacked, ev)?;
            let rx_cmd = Rx::<CommandFrame>::new(&node, loop_id, Channel::Command, ev)?;
            let tx_act = Tx::<ActuatorFrame>::new(&node, loop_id, Channel::Actuator, ev)?;
            wait_until("the floor plant and controller", timeout, &shutdown, || {
                rx_true.publishers() == 1
                    && tx_att.subscribers() >= 1
                    && rx_cmd.publishers() == 1
                    && tx_act.subscribers() >= 1
            })?;
            rx_true.update_connections()?;
            tx_att.update_connections()?;
            rx_cmd.update_connections()?;
            tx_act.update_connections()?;
            hops::attacker(
                &Waited::new(&rx_true, w, timeout),
                &tx_att,
                &Waited::new(&rx_cmd, w, timeout),
                &tx_act,
            )?;
            Ok(None)
        }
        Role::Controller => {
            let rx = Rx::<SensorFrame>::new(&node, loop_id, Channel::SensorAttacked, ev)?;
            let tx = Tx::<CommandFrame>::new(&node, loop_id, Channel::Command, ev)?;
            wait_until("the floor attacker", timeout, &shutdown, || {
                rx.publishers() == 1 && tx.subscribers() >= 1
            })?;
            rx.update_connections()?;
            tx.update_connections()?;
            hops::controller(&Waited::new(&rx, w, timeout), &tx)?;
            Ok(None)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_floor_loop_runs_over_iceoryx2_in_threads() {
        let steps = 200;
        for wait in [WaitStrategy::Event, WaitStrategy::Hybrid] {
            let id = format!("floortest-{}-{}", std::process::id(), wait.name());
            let t = Duration::from_secs_f64(cpsloop_runtime::DEFAULT_TIMEOUT_S);
            let out = super::super::roles_in_threads(move |role| {
                run_role(role, &id, wait, steps, t, Shutdown::never())
            });
            assert_eq!(out.latency.count, steps);
            assert_eq!(out.hops.plant_to_attacker.count, steps);
        }
    }
}
