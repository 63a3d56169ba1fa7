//! The Unix datagram floor's processes: the same floor roles and the same driver as the
//! iceoryx2 floor, over the runtime's datagram transport
//! (`cpsloop_runtime::transport::uds`): each receiver binds one socket per channel in the
//! socket folder, each sender connects to it; every frame is copied into the kernel and out
//! again. With `event` a receiver blocks in `poll(2)`.

use std::path::Path;

use anyhow::Result;
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::runner::Timing;
use cpsloop_runtime::transport::uds::{UdsRx, UdsTx};

use super::{attacker, controller, plant, PlantOutcome};
use crate::child::Role;

/// One floor role process over Unix datagram sockets in `dir`; the plant returns what it
/// measured.
pub(crate) fn run_role(
    role: Role,
    dir: &Path,
    timing: &Timing,
    steps: u64,
    shutdown: &Shutdown,
) -> Result<Option<PlantOutcome>> {
    let t = timing.timeout;
    match role {
        Role::Plant => {
            let rx = UdsRx::<ActuatorFrame>::bind(dir, "actuator")?;
            let tx = UdsTx::connect(dir, "sensor-true", t, shutdown)?;
            plant(tx, rx, steps, timing, shutdown)
        }
        Role::Attacker => {
            let rt = UdsRx::<SensorFrame>::bind(dir, "sensor-true")?;
            let rc = UdsRx::<CommandFrame>::bind(dir, "command")?;
            let ta = UdsTx::connect(dir, "sensor-attacked", t, shutdown)?;
            let tc = UdsTx::connect(dir, "actuator", t, shutdown)?;
            attacker(rt, ta, rc, tc, timing, shutdown)
        }
        Role::Controller => {
            let rx = UdsRx::<SensorFrame>::bind(dir, "sensor-attacked")?;
            let tx = UdsTx::connect(dir, "command", t, shutdown)?;
            controller(rx, tx, timing, shutdown)
        }
    }
}
