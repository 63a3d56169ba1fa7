//! The plant process: its iceoryx2 ports around the plant's runner.

use anyhow::{bail, Result};
use cpsloop_common::frames::{ActuatorFrame, PlantTelemetryBatch, SensorFrame};
use cpsloop_common::naming::Channel;

use super::config_check::compare_if_by_hand;
use super::connect::join_loop;
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::ipc::{create_node, Tx};
use crate::runner::{drive, PlantRunner};
use crate::transport::data_ports::DataPorts;
use crate::RoleName;

pub fn run(args: &RoleArgs, shutdown: Shutdown, token: Option<&RunToken>) -> Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let node = create_node(&args.loop_id, "plant", token)?;
    let ev = args.wait.uses_events();
    let channels = [Channel::SensorTrue, Channel::Actuator];
    let data = DataPorts::new(
        &node,
        &args.loop_id,
        "plant",
        ev,
        &args.transport,
        &channels,
    )?;
    let tx = data.tx::<SensorFrame>(Channel::SensorTrue)?;
    let rx = data.rx::<ActuatorFrame>(Channel::Actuator)?;
    let tel = Tx::<PlantTelemetryBatch>::telemetry(
        &node,
        &args.loop_id,
        Channel::TelemetryPlant,
        args.telemetry_delivery(&shutdown),
    )?;
    join_loop(
        "the attacker (sensor/true subscriber, actuator publisher)",
        args.connect_timeout(),
        &shutdown,
        &args.loop_id,
        token,
        || {
            data.duplicate()
                || (tx.subscribers() >= 1
                    && rx.publishers() == 1
                    && (!args.record || tel.subscribers() >= 1))
        },
        || [tx.ports(), rx.ports(), tel.ports()].concat(),
    )?;
    data.check()?;
    let _config = compare_if_by_hand(&node, args, RoleName::Plant, &loaded, token, &shutdown)?;
    tx.update_connections()?;
    rx.update_connections()?;
    tel.update_connections()?;
    let mut plant = PlantRunner::new(
        s,
        args.mode,
        (tx, rx, args.telemetry(tel, s.dt, &shutdown)),
        now_ns,
    )?;
    let _sched = super::step_thread::enter(args)?;
    drive(&mut plant, &args.timing(), &shutdown)?;
    if let Some(why) = plant.failure() {
        bail!("{why}");
    }
    if !args.record {
        println!(
            "plant: {} steps done (loop {}), {} deadline misses",
            s.steps,
            args.loop_id,
            plant.telemetry().deadline_misses
        );
    }
    Ok(())
}
