//! The controller process: its iceoryx2 ports around the controller's runner.

use anyhow::Result;
use cpsloop_common::frames::{CommandFrame, ControllerTelemetry, SensorFrame};
use cpsloop_common::naming::Channel;

use super::connect::wait_until;
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::{create_node, Rx, Tx};
use crate::runtime::runner::{drive, ControllerRunner};

pub fn run(args: &RoleArgs, shutdown: Shutdown) -> Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let node = create_node(&args.loop_id, "controller")?;
    let ev = args.wait.uses_events();
    let rx = Rx::<SensorFrame>::new(&node, &args.loop_id, Channel::SensorAttacked, ev)?;
    let tx = Tx::<CommandFrame>::new(&node, &args.loop_id, Channel::Command, ev)?;
    let tel = Tx::<ControllerTelemetry>::telemetry(
        &node,
        &args.loop_id,
        Channel::TelemetryController,
        args.telemetry_delivery(&shutdown),
    )?;
    wait_until(
        "the attacker (sensor/attacked publisher, command subscriber)",
        args.timeout(),
        &shutdown,
        || {
            rx.publishers() == 1
                && tx.subscribers() >= 1
                && (!args.record || tel.subscribers() >= 1)
        },
    )?;
    rx.update_connections()?;
    tx.update_connections()?;
    tel.update_connections()?;
    let mut controller = ControllerRunner::new(s, args.mode, (rx, tx, tel), now_ns)?;
    drive(&mut controller, &args.timing(), &shutdown)
}
