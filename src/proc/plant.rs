//! The plant process: publishes the true state each step, applies the actuator frame.
//! Lockstep: waits for the answer to each sample. Realtime: advances on the wall clock at the
//! sample period and applies the newest actuator frame that arrived in time.

use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{
    ActuatorFrame, HopStamps, PlantTelemetry, SensorFrame, ACTUATOR_DROPPED, FLAG_STOP,
    TELEMETRY_DIVERGED, TELEMETRY_LAST,
};
use cpsloop_common::metrics::beyond_bound;
use cpsloop_common::naming::Channel;

use super::connect::wait_until;
use super::{Mode, RoleArgs};
use crate::ipc::clock::now_ns;
use crate::ipc::shutdown::Shutdown;
use crate::ipc::{create_node, Rx, Tx, WaitError, WaitStrategy, Waiter};
use crate::roles::PlantRole;

pub fn run(args: &RoleArgs, shutdown: Shutdown) -> Result<()> {
    let loaded = args.scenario.load()?;
    let s = &loaded.scenario;
    let mut plant = PlantRole::new(s)?;
    let n = plant.order();
    let node = create_node(&args.loop_id, "plant")?;
    let ev = args.wait.uses_events();
    let tx = Tx::<SensorFrame>::new(&node, &args.loop_id, Channel::SensorTrue, ev)?;
    let rx = Rx::<ActuatorFrame>::new(&node, &args.loop_id, Channel::Actuator, ev)?;
    let tel = Tx::<PlantTelemetry>::telemetry(
        &node,
        &args.loop_id,
        Channel::TelemetryPlant,
        args.telemetry_delivery(&shutdown),
    )?;
    wait_until(
        "the attacker (sensor/true subscriber, actuator publisher)",
        args.timeout(),
        &shutdown,
        || {
            tx.subscribers() >= 1
                && rx.publishers() == 1
                && (!args.record || tel.subscribers() >= 1)
        },
    )?;
    tx.update_connections()?;
    rx.update_connections()?;
    tel.update_connections()?;
    let waiter = Waiter::new(args.wait, shutdown.clone());
    let mut t = PlantTelemetry::default();
    // The telemetry of step k goes out right after the sensor frame of step k + 1, so that
    // recording stays off the loop's critical path.
    let mut pending: Option<PlantTelemetry> = None;
    let stop = |pending: &mut Option<PlantTelemetry>,
                t: &mut PlantTelemetry,
                step: u64,
                time: f64,
                flags: u32|
     -> Result<()> {
        if let Some(p) = pending.take() {
            tel.send(p)?;
        }
        tx.send(SensorFrame {
            seq: step,
            step,
            t: time,
            n: n as u32,
            flags: FLAG_STOP,
            ..Default::default()
        })?;
        t.flags = flags;
        t.record.step = step;
        t.record.t = time;
        tel.send(*t)
    };
    let period = Duration::from_secs_f64(s.dt);
    let started = Instant::now();
    for k in 0..s.steps {
        let (time, x) = plant.sample();
        if beyond_bound(&x[..n], s.divergence_bound) {
            return stop(
                &mut pending,
                &mut t,
                k,
                time,
                TELEMETRY_DIVERGED | TELEMETRY_LAST,
            );
        }
        let frame = SensorFrame {
            seq: k,
            step: k,
            t: time,
            n: n as u32,
            x,
            stamps: HopStamps {
                plant_send: now_ns(),
                ..Default::default()
            },
            ..Default::default()
        };
        tx.send(frame)?;
        if let Some(p) = pending.take() {
            tel.send(p)?;
        }
        let answer = match args.mode {
            Mode::Lockstep => {
                let a = match waiter.recv(&rx, "actuator frames from the attacker", args.timeout())
                {
                    Ok(a) => a,
                    Err(WaitError::Shutdown) => {
                        stop(&mut pending, &mut t, k, time, TELEMETRY_LAST)?;
                        bail!("termination requested at step {k}");
                    }
                    Err(e) => return Err(e).context(format!("plant at step {k}")),
                };
                if a.seq != k {
                    bail!(
                        "actuator frame out of sequence: expected {k}, got {}",
                        a.seq
                    );
                }
                Some((a, now_ns()))
            }
            Mode::Realtime => {
                let deadline = started + period * (k as u32 + 1).max(1);
                let got = collect_until(&rx, deadline, k, args.wait, &shutdown)?;
                if shutdown.requested() {
                    stop(&mut pending, &mut t, k, time, TELEMETRY_LAST)?;
                    bail!("termination requested at step {k}");
                }
                if got.is_none() {
                    t.deadline_misses += 1;
                }
                got
            }
        };
        let (applied, stamps, recv) = match answer {
            Some((a, recv)) if a.event & ACTUATOR_DROPPED != 0 => {
                (plant.apply_dropped(a.rho_u), a.stamps, recv)
            }
            Some((a, recv)) => (plant.apply(a.v, a.rho_u), a.stamps, recv),
            None => (plant.apply_held(), HopStamps::default(), 0),
        };
        let Ok(rec) = applied else {
            return stop(
                &mut pending,
                &mut t,
                k,
                time,
                TELEMETRY_DIVERGED | TELEMETRY_LAST,
            );
        };
        t.record = rec;
        t.stamps = stamps;
        t.plant_recv = recv;
        t.rejected_frames = plant.rejected_frames;
        t.flags = 0;
        pending = Some(t);
    }
    let (time, _) = plant.sample();
    stop(&mut pending, &mut t, s.steps, time, TELEMETRY_LAST)?;
    tracing::info!(
        steps = s.steps,
        rejected = t.rejected_frames,
        deadline_misses = t.deadline_misses,
        "plant finished"
    );
    if !args.record {
        println!(
            "plant: {} steps done (loop {}), {} deadline misses",
            s.steps, args.loop_id, t.deadline_misses
        );
    }
    Ok(())
}

/// Realtime: gathers actuator frames until `deadline`; returns the newest answering sample
/// `k` (an ETM event frame wins over the attacker's plain forward of the held command).
fn collect_until(
    rx: &Rx<ActuatorFrame>,
    deadline: Instant,
    k: u64,
    wait: WaitStrategy,
    shutdown: &Shutdown,
) -> Result<Option<(ActuatorFrame, u64)>> {
    let mut best: Option<(ActuatorFrame, u64)> = None;
    loop {
        while let Some(a) = rx.try_recv()? {
            if a.seq == k {
                best = Some((a, now_ns()));
            }
        }
        let now = Instant::now();
        if now >= deadline || shutdown.requested() {
            return Ok(best);
        }
        match wait {
            WaitStrategy::Spin => std::hint::spin_loop(),
            WaitStrategy::Hybrid => std::thread::yield_now(),
            WaitStrategy::Event => {
                // Socket receive timeouts have scheduler-tick granularity (ms): blocking on the
                // listener would overshoot the sample deadline, and a timeout that rounds to
                // zero blocks forever. Keep the wall clock with short sleeps instead; the
                // listener still wakes the plant for long remaining periods.
                let remaining = deadline - now;
                match rx.listener.as_ref() {
                    Some(l) if remaining >= Duration::from_millis(20) => {
                        let _ = l.timed_wait(|_| {}, remaining - Duration::from_millis(10));
                    }
                    _ => std::thread::sleep(remaining.min(Duration::from_micros(50))),
                }
            }
        }
    }
}
