//! The plant process: its ports ([`super::wiring`]) around the plant's runner.

use std::io::Write;

use anyhow::{bail, Result};
use cpsloop_common::frames::{ActuatorFrame, PlantTelemetryBatch, SensorFrame};
use cpsloop_common::naming::Channel;

use super::wiring::Wiring;
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::runner::PlantRunner;
use crate::RoleName;

/// The plant role to its end.
pub fn run(args: &RoleArgs, shutdown: Shutdown, token: Option<&RunToken>) -> Result<()> {
    let w = Wiring::new(RoleName::Plant, args, &shutdown, token)?;
    let data = w.data_ports()?;
    let tx = data.tx::<SensorFrame>(Channel::SensorTrue)?;
    let rx = data.rx::<ActuatorFrame>(Channel::Actuator)?;
    let tel = w.telemetry::<PlantTelemetryBatch>()?;
    let _config = w.join(&data, &[&tx, &rx], &tel)?;
    let s = &w.loaded.scenario;
    let tel = args.telemetry(tel, s.dt, &shutdown);
    let mut plant = PlantRunner::new(s, args.mode, (tx, rx, tel), now_ns)?;
    w.drive(&mut plant)?;
    if let Some(why) = plant.failure() {
        bail!("{why}");
    }
    if !args.record {
        // Errors ignored: the launcher reading the pipe may be gone.
        let _ = writeln!(
            std::io::stdout(),
            "plant: {} steps done (loop {}), {} deadline misses",
            s.steps,
            args.loop_id,
            plant.telemetry().deadline_misses
        );
    }
    Ok(())
}
