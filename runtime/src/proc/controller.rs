//! The controller process: its iceoryx2 ports around the controller's runner.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use cpsloop_common::frames::{CommandFrame, ControllerTelemetryBatch, SensorFrame};
use cpsloop_common::naming::Channel;

use super::config_check::compare_if_by_hand;
use super::connect::join_loop;
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::ipc::{create_node, Tx};
use crate::runner::{drive, ControllerRunner};
use crate::transport::data_ports::DataPorts;
use crate::RoleName;

pub fn run(args: &RoleArgs, shutdown: Shutdown, token: Option<&RunToken>) -> Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let node = create_node(&args.loop_id, "controller", token)?;
    let ev = args.wait.uses_events();
    let channels = [Channel::SensorAttacked, Channel::Command];
    let data = DataPorts::new(
        &node,
        &args.loop_id,
        "controller",
        ev,
        &args.transport,
        &channels,
    )?;
    let rx = data.rx::<SensorFrame>(Channel::SensorAttacked)?;
    let tx = data.tx::<CommandFrame>(Channel::Command)?;
    let tel = Tx::<ControllerTelemetryBatch>::telemetry(
        &node,
        &args.loop_id,
        Channel::TelemetryController,
        args.telemetry_delivery(&shutdown),
    )?;
    join_loop(
        "the attacker (sensor/attacked publisher, command subscriber)",
        args.connect_timeout(),
        &shutdown,
        &args.loop_id,
        token,
        || {
            data.duplicate()
                || (rx.publishers() == 1
                    && tx.subscribers() >= 1
                    && (!args.record || tel.subscribers() >= 1))
        },
        || [rx.ports(), tx.ports(), tel.ports()].concat(),
    )?;
    data.check()?;
    let _config = compare_if_by_hand(&node, args, RoleName::Controller, &loaded, token, &shutdown)?;
    rx.update_connections()?;
    tx.update_connections()?;
    tel.update_connections()?;
    let mut controller = ControllerRunner::new(
        s,
        args.mode,
        (rx, tx, args.telemetry(tel, s.dt, &shutdown)),
        now_ns,
    )?;
    let _sched = super::step_thread::enter(args)?;
    drive(&mut controller, &args.timing(), &shutdown)?;
    if let Some(why) = controller.unexpected_stop() {
        // The plant stops the loop when its launcher terminates the roles: then this role's
        // own termination follows within moments. Without it the stop is not the launcher's.
        let until = Instant::now() + OWN_SHUTDOWN_GRACE;
        while !shutdown.requested() && Instant::now() < until {
            std::thread::sleep(Duration::from_millis(5));
        }
        if shutdown.requested() {
            bail!("termination requested ({why})");
        }
        tracing::warn!("{why}, with no termination of this controller: not its launcher's");
        bail!("{why}, with no termination of this controller: refusing a stop that is not its launcher's");
    }
    Ok(())
}

/// How long after an unexpected stop frame the controller waits for its own termination.
const OWN_SHUTDOWN_GRACE: Duration = Duration::from_millis(500);
