//! The transport floors of the lockstep rows: the real loop's three role processes with roles
//! that do no work. Each floor process opens its frame ports the way a role process does and
//! runs the real loop's driver (`cpsloop_runtime::runner::drive`, with the roles' lockstep
//! [`Timing`]: the same wait strategies, pauses, timeouts and shutdown checks) over a [`Step`]
//! with the per-step protocol of the real role's runner (one frame per hop per step, sequence
//! numbers checked, the same hop stamps, the stop frame forwarded, the plant's telemetry one
//! step late) and no role compute: the plant sends a fixed state ([`plant`]), the attacker
//! forwards everything unchanged ([`attacker`]), the controller answers v = 0
//! ([`controller`]). Nothing is published as telemetry: the plant's telemetry goes into the
//! latency histograms in its own process ([`latency`]). What the real loop costs beyond its
//! floor is the roles' compute and their telemetry (and the launcher that records it).
//!
//! The same roles run over iceoryx2 ([`iceoryx2`]) and over Unix datagram sockets ([`uds`]).
//!
//! [`Step`]: cpsloop_runtime::runner::Step

mod attacker;
mod controller;
mod iceoryx2;
mod latency;
mod plant;
#[cfg(test)]
pub(crate) mod tests;
mod uds;

use std::path::Path;
use std::time::Duration;

use anyhow::{Context, Result};
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::runner::{drive, Timing};
use cpsloop_runtime::transport::{FrameRx, FrameTx};
use cpsloop_runtime::Mode;

use crate::child::{Role, Transport};
use attacker::FloorAttacker;
use controller::FloorController;
pub(crate) use latency::PlantOutcome;
use plant::FloorPlant;

/// How a floor process waits: as a lockstep role process with `wait` and `timeout`.
pub(crate) fn timing(wait: WaitStrategy, timeout: Duration) -> Timing {
    Timing {
        mode: Mode::Lockstep,
        wait,
        timeout,
    }
}

/// One floor role process over `transport` (Unix sockets in `sockets`); the plant returns
/// what it measured.
pub(crate) fn run_role(
    transport: Transport,
    role: Role,
    loop_id: &str,
    sockets: Option<&Path>,
    timing: &Timing,
    steps: u64,
    shutdown: &Shutdown,
) -> Result<Option<PlantOutcome>> {
    match transport {
        Transport::Iceoryx2 => iceoryx2::run_role(role, loop_id, timing, steps, shutdown),
        Transport::Uds => {
            let dir = sockets.context("--sockets DIR is required with --transport uds")?;
            uds::run_role(role, dir, timing, steps, shutdown)
        }
    }
}

/// Drives the floor's plant over its two channels to the end; what it measured.
fn plant(
    sensor: impl FrameTx<SensorFrame>,
    actuator: impl FrameRx<ActuatorFrame>,
    steps: u64,
    timing: &Timing,
    shutdown: &Shutdown,
) -> Result<Option<PlantOutcome>> {
    let mut plant = FloorPlant::new(sensor, actuator, steps);
    drive(&mut plant, timing, shutdown)?;
    Ok(Some(plant.outcome()))
}

/// Drives the floor's attacker over its four channels to the end.
fn attacker(
    sensor_true: impl FrameRx<SensorFrame>,
    sensor_attacked: impl FrameTx<SensorFrame>,
    command: impl FrameRx<CommandFrame>,
    actuator: impl FrameTx<ActuatorFrame>,
    timing: &Timing,
    shutdown: &Shutdown,
) -> Result<Option<PlantOutcome>> {
    let mut attacker = FloorAttacker::new(sensor_true, sensor_attacked, command, actuator);
    drive(&mut attacker, timing, shutdown)?;
    Ok(None)
}

/// Drives the floor's controller over its two channels to the end.
fn controller(
    attacked: impl FrameRx<SensorFrame>,
    command: impl FrameTx<CommandFrame>,
    timing: &Timing,
    shutdown: &Shutdown,
) -> Result<Option<PlantOutcome>> {
    let mut controller = FloorController::new(attacked, command);
    drive(&mut controller, timing, shutdown)?;
    Ok(None)
}
