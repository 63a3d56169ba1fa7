//! The controller process: its ports ([`super::wiring`]) around the controller's runner.

use std::time::{Duration, Instant};

use anyhow::{bail, Result};
use cpsloop_common::frames::{CommandFrame, ControllerTelemetryBatch, SensorFrame};
use cpsloop_common::naming::Channel;

use super::wiring::Wiring;
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::runner::ControllerRunner;
use crate::RoleName;

/// The controller role to its end.
pub fn run(args: &RoleArgs, shutdown: Shutdown, token: Option<&RunToken>) -> Result<()> {
    let w = Wiring::new(RoleName::Controller, args, &shutdown, token)?;
    let data = w.data_ports()?;
    let rx = data.rx::<SensorFrame>(Channel::SensorAttacked)?;
    let tx = data.tx::<CommandFrame>(Channel::Command)?;
    let tel = w.telemetry::<ControllerTelemetryBatch>()?;
    let _config = w.join(&data, &[&rx, &tx], &tel)?;
    let s = &w.loaded.scenario;
    let tel = args.telemetry(tel, s.dt, &shutdown);
    let mut controller = ControllerRunner::new(s, args.mode, (rx, tx, tel), now_ns)?;
    w.drive(&mut controller)?;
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
