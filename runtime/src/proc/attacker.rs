//! The attacker process: its iceoryx2 ports and the hot-swap server ([`crate::swap`]) around
//! the attacker's runner.

use anyhow::{Context, Result};
use cpsloop_common::frames::{ActuatorFrame, AttackerTelemetryBatch, CommandFrame, SensorFrame};
use cpsloop_common::naming::Channel;

use super::config_check::compare_if_by_hand;
use super::connect::{join_loop, wait_until};
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::ipc::{create_node, Tx};
use crate::role::AttackerRole;
use crate::runner::{drive, AttackerPorts, AttackerRunner};
use crate::swap::log::SwapLog;
use crate::swap::server::SwapServer;
use crate::transport::data_ports::DataPorts;
use crate::transport::zenoh_opts::DATA_CHANNELS;
use crate::RoleName;

pub fn run(args: &RoleArgs, shutdown: Shutdown, token: Option<&RunToken>) -> Result<()> {
    let loaded = args.scenario.load()?;
    let mut attacker = AttackerRole::from_loaded(&loaded)?;
    let log = match &args.swap_log {
        Some(path) => {
            let (log, earlier) = SwapLog::open(path)?;
            for s in &earlier {
                attacker
                    .resume_swap(s.index, s.step, s.sender, &s.text)
                    .with_context(|| format!("putting back the swaps of {}", path.display()))?;
            }
            if !earlier.is_empty() {
                tracing::info!(
                    swaps = earlier.len(),
                    "swaps of the earlier attacker put back"
                );
            }
            Some(log)
        }
        None => None,
    };
    let node = create_node(&args.loop_id, "attacker", token)?;
    let swaps = SwapServer::new(&node, &args.loop_id, token, log)?;
    let ev = args.wait.uses_events();
    let id = &args.loop_id;
    let data = DataPorts::new(&node, id, "attacker", ev, &args.transport, &DATA_CHANNELS)?;
    // The controller's side first: the plant starts its clock once it sees the ports that
    // face it, so they open only when the loop is whole (else a realtime plant misses the
    // deadlines of the controller's start-up).
    let sensor_attacked = data.tx::<SensorFrame>(Channel::SensorAttacked)?;
    let command = data.rx::<CommandFrame>(Channel::Command)?;
    wait_until(
        "the controller (sensor/attacked subscriber, command publisher)",
        args.connect_timeout(),
        &shutdown,
        || data.duplicate() || (sensor_attacked.subscribers() >= 1 && command.publishers() == 1),
    )?;
    let ports = AttackerPorts {
        sensor_true: data.rx::<SensorFrame>(Channel::SensorTrue)?,
        sensor_attacked,
        command,
        actuator: data.tx::<ActuatorFrame>(Channel::Actuator)?,
        telemetry: Tx::<AttackerTelemetryBatch>::telemetry(
            &node,
            id,
            Channel::TelemetryAttacker,
            args.telemetry_delivery(&shutdown),
        )?,
    };
    join_loop(
        "the plant and the controller (all four data channels)",
        args.connect_timeout(),
        &shutdown,
        &args.loop_id,
        token,
        || {
            data.duplicate()
                || (ports.sensor_true.publishers() == 1
                    && ports.sensor_attacked.subscribers() >= 1
                    && ports.command.publishers() == 1
                    && ports.actuator.subscribers() >= 1
                    && (!args.record || ports.telemetry.subscribers() >= 1))
        },
        || {
            [
                ports.sensor_true.ports(),
                ports.sensor_attacked.ports(),
                ports.command.ports(),
                ports.actuator.ports(),
                ports.telemetry.ports(),
            ]
            .concat()
        },
    )?;
    data.check()?;
    let _config = compare_if_by_hand(&node, args, RoleName::Attacker, &loaded, token, &shutdown)?;
    ports.sensor_true.update_connections()?;
    ports.sensor_attacked.update_connections()?;
    ports.command.update_connections()?;
    ports.actuator.update_connections()?;
    ports.telemetry.update_connections()?;
    let dt = loaded.scenario.dt;
    let ports = AttackerPorts {
        telemetry: args.telemetry(ports.telemetry, dt, &shutdown),
        sensor_true: ports.sensor_true,
        sensor_attacked: ports.sensor_attacked,
        command: ports.command,
        actuator: ports.actuator,
    };
    let mut runner = AttackerRunner::new(attacker, dt, args.mode, ports, swaps, now_ns);
    let _sched = super::step_thread::enter(args)?;
    let done = drive(&mut runner, &args.timing(), &shutdown);
    if !args.transport.faults.is_empty() {
        // The attacker's own count: no telemetry field carries it.
        tracing::warn!(
            late_commands = runner.late_commands(),
            "commands that came after their sample's period"
        );
    }
    done
}
