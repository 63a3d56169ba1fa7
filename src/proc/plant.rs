//! The plant process: its iceoryx2 ports around the plant's runner.

use anyhow::{bail, Result};
use cpsloop_common::frames::{ActuatorFrame, PlantTelemetry, SensorFrame};
use cpsloop_common::naming::Channel;

use super::connect::join_loop;
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::ipc::{create_node, Rx, Tx};
use crate::runtime::runner::{drive, PlantRunner};

pub fn run(args: &RoleArgs, shutdown: Shutdown, token: Option<&RunToken>) -> Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let node = create_node(&args.loop_id, "plant", token)?;
    let ev = args.wait.uses_events();
    let tx = Tx::<SensorFrame>::new(&node, &args.loop_id, Channel::SensorTrue, ev)?;
    let rx = Rx::<ActuatorFrame>::new(&node, &args.loop_id, Channel::Actuator, ev)?;
    let tel = Tx::<PlantTelemetry>::telemetry(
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
            tx.subscribers() >= 1
                && rx.publishers() == 1
                && (!args.record || tel.subscribers() >= 1)
        },
        || [tx.ports(), rx.ports(), tel.ports()].concat(),
    )?;
    // Started by hand, the roles may have been given different options: compare. A launcher
    // gives its roles one scenario file (and a restarted role joins a loop already running).
    let _config = match token {
        None => Some(super::config_check::exchange(
            &node,
            &args.loop_id,
            crate::runtime::RoleName::Plant,
            &loaded.resolved_toml()?,
            args.connect_timeout(),
            &shutdown,
        )?),
        Some(_) => None,
    };
    tx.update_connections()?;
    rx.update_connections()?;
    tel.update_connections()?;
    let mut plant = PlantRunner::new(s, args.mode, (tx, rx, tel), now_ns)?;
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
