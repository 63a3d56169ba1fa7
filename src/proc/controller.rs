//! The controller process: on each attacked-state frame, one controller step; publishes the
//! command (every step in lockstep, ETM events only in realtime) and its telemetry.

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{CommandFrame, ControllerTelemetry, SensorFrame, FLAG_STOP};
use cpsloop_common::naming::Channel;

use super::connect::wait_until;
use super::{Mode, RoleArgs};
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::{create_node, Rx, Tx, WaitError, Waiter};
use crate::roles::ControllerRole;

pub fn run(args: &RoleArgs, shutdown: Shutdown) -> Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let mut ctl = ControllerRole::new(s)?;
    let n = s.plant.order;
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
    let waiter = Waiter::new(args.wait, shutdown);
    let mut expected = 0u64;
    let mut t = ControllerTelemetry::default();
    loop {
        let f = match waiter.recv(
            &rx,
            "attacked-state frames from the attacker",
            args.timeout(),
        ) {
            Ok(f) => f,
            Err(WaitError::Shutdown) => bail!("termination requested"),
            Err(e) => return Err(e).context(format!("controller after step {expected}")),
        };
        if f.flags & FLAG_STOP != 0 {
            return Ok(());
        }
        // Lockstep: a gap breaks the one-frame-per-step protocol (the launcher reports the
        // failure). Realtime: samples missed during an outage are counted by the plant.
        if f.seq != expected && args.mode == Mode::Lockstep {
            bail!(
                "attacked-state frame out of sequence: expected {expected}, got {}",
                f.seq
            );
        }
        expected = f.seq + 1;
        let mut stamps = f.stamps;
        stamps.controller_recv = now_ns();
        let rec = ctl.on_attacked(f.step, &f.x[..n]);
        if args.mode == Mode::Lockstep || rec.event != 0 {
            stamps.controller_send = now_ns();
            tx.send(CommandFrame {
                seq: f.seq,
                step: f.step,
                v: rec.v,
                event: rec.event,
                _pad: 0,
                stamps,
            })?;
        }
        t.record = rec;
        t.rejected_frames = ctl.rejected_frames;
        tel.send(t)?;
    }
}
