//! The attacker process: its ports ([`super::wiring`]) and the hot-swap server
//! ([`crate::swap`]) around the attacker's runner.

use anyhow::{Context, Result};
use cpsloop_common::frames::{ActuatorFrame, AttackerTelemetryBatch, CommandFrame, SensorFrame};
use cpsloop_common::naming::Channel;

use super::wiring::Wiring;
use super::RoleArgs;
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::token::RunToken;
use crate::role::AttackerRole;
use crate::runner::{AttackerPorts, AttackerRunner};
use crate::swap::log::SwapLog;
use crate::swap::server::SwapServer;
use crate::RoleName;

/// The attacker role to its end.
pub fn run(args: &RoleArgs, shutdown: Shutdown, token: Option<&RunToken>) -> Result<()> {
    let w = Wiring::new(RoleName::Attacker, args, &shutdown, token)?;
    let mut attacker = AttackerRole::from_loaded(&w.loaded)?;
    let log = swap_log(args, &mut attacker)?;
    let swaps = SwapServer::new(w.node(), &args.loop_id, token, log)?;
    let data = w.data_ports()?;
    // The controller's side first (see the attacker's table in [`super::wiring`]).
    let sensor_attacked = data.tx::<SensorFrame>(Channel::SensorAttacked)?;
    let command = data.rx::<CommandFrame>(Channel::Command)?;
    w.wait_for(&data, RoleName::Controller, &[&sensor_attacked, &command])?;
    let sensor_true = data.rx::<SensorFrame>(Channel::SensorTrue)?;
    let actuator = data.tx::<ActuatorFrame>(Channel::Actuator)?;
    let tel = w.telemetry::<AttackerTelemetryBatch>()?;
    let _config = w.join(
        &data,
        &[&sensor_attacked, &command, &sensor_true, &actuator],
        &tel,
    )?;
    let dt = w.loaded.scenario.dt;
    let ports = AttackerPorts {
        telemetry: args.telemetry(tel, dt, &shutdown),
        sensor_true,
        sensor_attacked,
        command,
        actuator,
    };
    let mut runner = AttackerRunner::new(attacker, dt, args.mode, ports, swaps, now_ns);
    let done = w.drive(&mut runner);
    if runner.non_finite_commands() > 0 {
        tracing::warn!(
            non_finite_commands = runner.non_finite_commands(),
            "non-finite commands replaced by the last finite one at the samples after them"
        );
    }
    if !args.transport.faults.is_empty() {
        // The attacker's own count: no telemetry field carries it.
        tracing::warn!(
            late_commands = runner.late_commands(),
            "commands that came after their sample's period"
        );
    }
    done
}

/// The swap log of `--swap-log`, opened, with the swaps already in it put back into
/// `attacker` (a restarted attacker resumes the profile in force and the pending swaps).
fn swap_log(args: &RoleArgs, attacker: &mut AttackerRole) -> Result<Option<SwapLog>> {
    let Some(path) = &args.swap_log else {
        return Ok(None);
    };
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
    Ok(Some(log))
}
