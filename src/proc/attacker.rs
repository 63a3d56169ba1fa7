//! The attacker process, in the loop path: sensor channel plant → controller (x → x̌) and
//! actuator channel controller → plant (v, plus the injection ϱ_u).
//! Lockstep: one sensor frame, then the command answering it. Realtime: forwards every
//! sensor frame at once with the held command, and each ETM event when it arrives.
//! Between two steps (sensor frame k received, not yet processed) it answers hot-swap
//! requests (`cpsloop attack set`), see [`crate::swap`].

use std::time::Instant;

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{
    ActuatorFrame, AttackerTelemetry, CommandFrame, HopStamps, SensorFrame, ACTUATOR_DROPPED,
    ACTUATOR_EVENT, FLAG_STOP,
};
use cpsloop_common::naming::Channel;

use super::connect::wait_until;
use super::{Mode, RoleArgs};
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::{create_node, Rx, Tx, WaitError, WaitStrategy, Waiter};
use crate::roles::{ActuatorOut, AttackerRole};
use crate::swap::server::SwapServer;

pub fn run(args: &RoleArgs, shutdown: Shutdown) -> Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let n = s.plant.order;
    let mut attacker = AttackerRole::from_loaded(&loaded)?;
    let node = create_node(&args.loop_id, "attacker")?;
    let swaps = SwapServer::new(&node, &args.loop_id)?;
    let ev = args.wait.uses_events();
    let id = &args.loop_id;
    let rx_true = Rx::<SensorFrame>::new(&node, id, Channel::SensorTrue, ev)?;
    let tx_att = Tx::<SensorFrame>::new(&node, id, Channel::SensorAttacked, ev)?;
    let rx_cmd = Rx::<CommandFrame>::new(&node, id, Channel::Command, ev)?;
    let tx_act = Tx::<ActuatorFrame>::new(&node, id, Channel::Actuator, ev)?;
    let tel = Tx::<AttackerTelemetry>::telemetry(
        &node,
        id,
        Channel::TelemetryAttacker,
        args.telemetry_delivery(&shutdown),
    )?;
    wait_until(
        "the plant and the controller (all four data channels)",
        args.timeout(),
        &shutdown,
        || {
            rx_true.publishers() == 1
                && tx_att.subscribers() >= 1
                && rx_cmd.publishers() == 1
                && tx_act.subscribers() >= 1
                && (!args.record || tel.subscribers() >= 1)
        },
    )?;
    rx_true.update_connections()?;
    tx_att.update_connections()?;
    rx_cmd.update_connections()?;
    tx_act.update_connections()?;
    tel.update_connections()?;
    let waiter = Waiter::new(args.wait, shutdown.clone());
    // The telemetry of step k goes out right after the attacked frame of step k + 1, off the
    // loop's critical path.
    let mut pending: Option<AttackerTelemetry> = None;
    let mut t = AttackerTelemetry::default();
    let mut expected = 0u64;
    let mut held_v = 0.0;
    loop {
        let f = match waiter.recv(&rx_true, "true-state frames from the plant", args.timeout()) {
            Ok(f) => f,
            Err(WaitError::Shutdown) => bail!("termination requested"),
            Err(e) => return Err(e).context(format!("attacker after step {expected}")),
        };
        if f.flags & FLAG_STOP != 0 {
            tx_att.send(f)?;
            if let Some(p) = pending.take() {
                tel.send(p)?;
            }
            return Ok(());
        }
        // Lockstep: a gap breaks the one-frame-per-step protocol. Realtime has no per-step
        // delivery guarantee (a restarted attacker joins at whatever step the plant is at); its
        // misses are the plant's deadline misses.
        if f.seq != expected && args.mode == Mode::Lockstep {
            bail!(
                "true-state frame out of sequence: expected {expected}, got {}",
                f.seq
            );
        }
        expected = f.seq + 1;
        swaps.poll(&mut attacker)?;
        let xa = attacker.on_sensor(f.step, f.t, &f.x[..n]);
        t.profile_name = attacker.profile_name();
        let mut out = f;
        out.x = xa;
        out.stamps.attacker_sensor = now_ns();
        tx_att.send(out)?;
        if let Some(p) = pending.take() {
            tel.send(p)?;
        }
        match args.mode {
            Mode::Lockstep => {
                let c = match waiter.recv(&rx_cmd, "commands from the controller", args.timeout()) {
                    Ok(c) => c,
                    Err(WaitError::Shutdown) => bail!("termination requested"),
                    Err(e) => return Err(e).context(format!("attacker at step {}", f.seq)),
                };
                if c.seq != f.seq {
                    bail!("command out of sequence: expected {}, got {}", f.seq, c.seq);
                }
                let out = attacker.on_command(xa, c.v);
                tx_act.send(actuator_frame(c.seq, c.step, &out, c.event != 0, c.stamps))?;
                t.record = out.record;
            }
            Mode::Realtime => {
                // Commands that arrived since the last sample (ETM events) update the held v.
                while let Some(c) = rx_cmd.try_recv()? {
                    held_v = c.v;
                }
                let out_now = attacker.on_command(xa, held_v);
                tx_act.send(actuator_frame(f.seq, f.step, &out_now, false, out.stamps))?;
                t.record = out_now.record;
                // Forward an event answering this sample if it comes within the period.
                let until = Instant::now() + std::time::Duration::from_secs_f64(s.dt * 0.8);
                if let Some(c) = wait_event(&rx_cmd, &rx_true, until, args.wait, &shutdown)? {
                    held_v = c.v;
                    let ev = attacker.on_command(xa, c.v);
                    tx_act.send(actuator_frame(c.seq, c.step, &ev, true, c.stamps))?;
                    t.record = ev.record;
                }
            }
        }
        pending = Some(t);
    }
}

/// The actuator frame of one step, stamped now.
fn actuator_frame(
    seq: u64,
    step: u64,
    out: &ActuatorOut,
    event: bool,
    mut stamps: HopStamps,
) -> ActuatorFrame {
    stamps.attacker_actuator = now_ns();
    let flags =
        if event { ACTUATOR_EVENT } else { 0 } | if out.dropped { ACTUATOR_DROPPED } else { 0 };
    ActuatorFrame {
        seq,
        step,
        v: out.v,
        rho_u: out.rho_u,
        event: flags,
        _pad: 0,
        stamps,
    }
}

/// Realtime: waits for a command until `until`, until the next sensor frame is queued, or
/// until shutdown is requested.
fn wait_event(
    rx_cmd: &Rx<CommandFrame>,
    rx_true: &Rx<SensorFrame>,
    until: Instant,
    wait: WaitStrategy,
    shutdown: &Shutdown,
) -> Result<Option<CommandFrame>> {
    loop {
        if let Some(c) = rx_cmd.try_recv()? {
            return Ok(Some(c));
        }
        if Instant::now() >= until || rx_true.has_pending()? || shutdown.requested() {
            return Ok(None);
        }
        match wait {
            WaitStrategy::Spin => std::hint::spin_loop(),
            _ => std::thread::yield_now(),
        }
    }
}
