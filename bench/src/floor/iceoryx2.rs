//! The iceoryx2 floor's processes: each opens its data channels as a role process does (its
//! node, `DataPorts` on the default transport, the wait for its peers and the roll call of
//! `join_loop`, `update_connections`), then drives its floor role.

use anyhow::Result;
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_common::naming::Channel;
use cpsloop_runtime::ipc::create_node;
use cpsloop_runtime::ipc::roll_call::Port;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::proc::connect::join_loop;
use cpsloop_runtime::proc::CONNECT_TIMEOUT_MIN;
use cpsloop_runtime::runner::Timing;
use cpsloop_runtime::transport::data_ports::DataPorts;
use cpsloop_runtime::transport::opts::TransportOpts;

use super::{attacker, controller, plant, PlantOutcome};
use crate::child::Role;

/// The data channels of `role`.
fn channels(role: Role) -> &'static [Channel] {
    match role {
        Role::Plant => &[Channel::SensorTrue, Channel::Actuator],
        Role::Attacker => &[
            Channel::SensorTrue,
            Channel::SensorAttacked,
            Channel::Command,
            Channel::Actuator,
        ],
        Role::Controller => &[Channel::SensorAttacked, Channel::Command],
    }
}

/// One floor role process over iceoryx2 on loop `loop_id`; the plant returns what it
/// measured.
pub(crate) fn run_role(
    role: Role,
    loop_id: &str,
    timing: &Timing,
    steps: u64,
    shutdown: &Shutdown,
) -> Result<Option<PlantOutcome>> {
    let name = role.name();
    let node = create_node(loop_id, name, None)?;
    let opts = TransportOpts::default();
    let ev = timing.wait.uses_events();
    let data = DataPorts::new(&node, loop_id, name, ev, &opts, channels(role))?;
    let connect = timing.timeout.max(CONNECT_TIMEOUT_MIN);
    let join = |what: &str, ready: &dyn Fn() -> bool, ports: &dyn Fn() -> Vec<Port>| {
        join_loop(what, connect, shutdown, loop_id, None, ready, ports)
    };
    match role {
        Role::Plant => {
            let tx = data.tx::<SensorFrame>(Channel::SensorTrue)?;
            let rx = data.rx::<ActuatorFrame>(Channel::Actuator)?;
            join(
                "the floor attacker (sensor/true subscriber, actuator publisher)",
                &|| tx.subscribers() >= 1 && rx.publishers() == 1,
                &|| [tx.ports(), rx.ports()].concat(),
            )?;
            tx.update_connections()?;
            rx.update_connections()?;
            plant(tx, rx, steps, timing, shutdown)
        }
        Role::Attacker => {
            let rt = data.rx::<SensorFrame>(Channel::SensorTrue)?;
            let ta = data.tx::<SensorFrame>(Channel::SensorAttacked)?;
            let rc = data.rx::<CommandFrame>(Channel::Command)?;
            let tc = data.tx::<ActuatorFrame>(Channel::Actuator)?;
            join(
                "the floor plant and controller (all four data channels)",
                &|| {
                    rt.publishers() == 1
                        && ta.subscribers() >= 1
                        && rc.publishers() == 1
                        && tc.subscribers() >= 1
                },
                &|| [rt.ports(), ta.ports(), rc.ports(), tc.ports()].concat(),
            )?;
            rt.update_connections()?;
            ta.update_connections()?;
            rc.update_connections()?;
            tc.update_connections()?;
            attacker(rt, ta, rc, tc, timing, shutdown)
        }
        Role::Controller => {
            let rx = data.rx::<SensorFrame>(Channel::SensorAttacked)?;
            let tx = data.tx::<CommandFrame>(Channel::Command)?;
            join(
                "the floor attacker (sensor/attacked publisher, command subscriber)",
                &|| rx.publishers() == 1 && tx.subscribers() >= 1,
                &|| [rx.ports(), tx.ports()].concat(),
            )?;
            rx.update_connections()?;
            tx.update_connections()?;
            controller(rx, tx, timing, shutdown)
        }
    }
}
