//! `replay --role attacker`: the recorded true-state frames and commands fed into a fresh
//! attacker through the attacker's runner, its hot swaps put in at their recorded steps, and
//! every attacked-state frame, actuator frame and telemetry record compared with the recording.
//! Lockstep only: in realtime the attacker's forwards depend on when frames arrived.

use anyhow::{bail, Result};
use cpsloop_common::frames::{
    ActuatorFrame, AttackerTelemetry, CommandFrame, SensorFrame, ACTUATOR_DROPPED, FLAG_STOP,
};
use cpsloop_runtime::role::{AttackerRole, SwapAt};
use cpsloop_runtime::runner::{AttackerPorts, AttackerRunner, Poll, Step, SwapRequests};
use cpsloop_runtime::transport::memory::Queue;
use cpsloop_runtime::transport::{FrameRx, FrameTx};
use cpsloop_runtime::Mode;

use super::messages::CommandMsg;
use super::read::Recording;
use super::replay::{first_difference, sensor_frame, Verdict};
use cpsloop_runtime::load::Loaded;

/// The recorded hot swaps (profiles beyond the launch profile and the timeline), put in at
/// the step they took effect.
struct RecordedSwaps {
    /// (step, text), in step order.
    swaps: Vec<(u64, String)>,
    next_step: u64,
    error: Option<String>,
}

impl SwapRequests for RecordedSwaps {
    fn poll(&mut self, role: &mut AttackerRole) -> Result<()> {
        let step = self.next_step;
        self.next_step += 1;
        while let Some((at, text)) = self.swaps.first().cloned() {
            if at != step {
                break;
            }
            self.swaps.remove(0);
            if let Err(e) = role.request_swap(&text, SwapAt::Step(at)) {
                self.error = Some(format!("the recorded swap at step {at} is refused: {e}"));
            }
        }
        Ok(())
    }
}

fn command(m: &CommandMsg) -> CommandFrame {
    CommandFrame {
        seq: m.seq,
        step: m.step,
        v: m.v.0,
        event: u32::from(m.event),
        ..Default::default()
    }
}

type Runner = AttackerRunner<
    Queue<SensorFrame>,
    Queue<SensorFrame>,
    Queue<CommandFrame>,
    Queue<ActuatorFrame>,
    Queue<AttackerTelemetry>,
    RecordedSwaps,
>;

fn pump(r: &mut Runner) -> Result<()> {
    while let Poll::Progress = r.poll()? {}
    Ok(())
}

/// The attacker's queues: true state in, attacked state out, command in, actuator frame
/// out, telemetry out.
type Queues = (
    Queue<SensorFrame>,
    Queue<SensorFrame>,
    Queue<CommandFrame>,
    Queue<ActuatorFrame>,
    Queue<AttackerTelemetry>,
);

/// Replays the attacker of `rec` built from `loaded`.
pub fn attacker(rec: &Recording, loaded: &Loaded) -> Result<Verdict> {
    let steps = replayable_steps(rec)?;
    let n = loaded.scenario.plant.order;
    let q = (
        Queue::<SensorFrame>::default(),
        Queue::<SensorFrame>::default(),
        Queue::<CommandFrame>::default(),
        Queue::<ActuatorFrame>::default(),
        Queue::<AttackerTelemetry>::default(),
    );
    let mut runner = start(rec, loaded, &q)?;
    for k in 0..steps {
        if let Some(v) = replay_step(rec, &q, &mut runner, k, n)? {
            return Ok(v);
        }
    }
    q.0.send(&SensorFrame {
        seq: steps as u64,
        step: steps as u64,
        flags: FLAG_STOP,
        ..Default::default()
    })?;
    pump(&mut runner)?;
    if steps > 0 {
        if let Some(v) = telemetry_difference(&q.4, rec, steps - 1, n)? {
            return Ok(v);
        }
    }
    Ok(Verdict::Identical {
        steps: steps as u64,
    })
}

/// The number of steps of a lockstep recording with one true-state frame, command, actuator
/// frame and attacker telemetry message per step; an error for any other recording.
fn replayable_steps(rec: &Recording) -> Result<usize> {
    if rec.mode() != "lockstep" {
        bail!(
            "{}: replay --role attacker needs a lockstep recording (this one is {})",
            rec.path.display(),
            rec.mode()
        );
    }
    let steps = rec.sensor_true.len();
    if rec.command.len() != steps || rec.attacker.len() != steps || rec.actuator.len() != steps {
        bail!(
            "{}: {steps} true-state frames, {} commands, {} actuator frames, {} attacker \
             telemetry messages: one of each per step expected",
            rec.path.display(),
            rec.command.len(),
            rec.actuator.len(),
            rec.attacker.len()
        );
    }
    Ok(steps)
}

/// A fresh attacker's runner on the queues `q`, with the recorded hot swaps to put in.
fn start(rec: &Recording, loaded: &Loaded, q: &Queues) -> Result<Runner> {
    let known = 1 + loaded.timeline.len() as u32;
    let swaps = rec
        .profiles
        .iter()
        .filter(|p| p.index >= known)
        .map(|p| (p.step, p.text.clone().unwrap_or_default()))
        .collect();
    Ok(AttackerRunner::new(
        AttackerRole::from_loaded(loaded)?,
        loaded.scenario.dt,
        Mode::Lockstep,
        AttackerPorts {
            sensor_true: q.0.clone(),
            sensor_attacked: q.1.clone(),
            command: q.2.clone(),
            actuator: q.3.clone(),
            telemetry: q.4.clone(),
        },
        RecordedSwaps {
            swaps,
            next_step: 0,
            error: None,
        },
        || 0,
    ))
}

/// Feeds step `k`'s true state and command in and compares what comes out (and the
/// telemetry of step k − 1, which goes out with the attacked frame of step k) with the
/// recording: None while everything matches.
fn replay_step(
    rec: &Recording,
    q: &Queues,
    runner: &mut Runner,
    k: usize,
    n: usize,
) -> Result<Option<Verdict>> {
    let step = rec.sensor_true[k].step;
    q.0.send(&sensor_frame(&rec.sensor_true[k], n))?;
    pump(runner)?;
    let Some(xa) = q.1.try_recv()? else {
        return Ok(Some(differs(
            step,
            "the attacker forwarded no attacked-state frame",
        )));
    };
    if let Some(what) = first_difference("x̌", &xa.x[..n], &rec.sensor_attacked[k].x) {
        return Ok(Some(differs(step, &what)));
    }
    q.2.send(&command(&rec.command[k]))?;
    pump(runner)?;
    let Some(a) = q.3.try_recv()? else {
        return Ok(Some(differs(
            step,
            "the attacker forwarded no actuator frame",
        )));
    };
    let want = &rec.actuator[k];
    if let Some(what) = first_difference(
        "actuator (v, rho_u)",
        &[a.v, a.rho_u],
        &[want.v, want.rho_u],
    ) {
        return Ok(Some(differs(step, &what)));
    }
    let dropped = a.event & ACTUATOR_DROPPED != 0;
    if want.dropped.is_some_and(|d| d != dropped) {
        let what = format!("actuator frame dropped = {dropped} (recorded {})", !dropped);
        return Ok(Some(differs(step, &what)));
    }
    // The telemetry of step k goes out with the attacked frame of step k + 1.
    if k > 0 {
        if let Some(v) = telemetry_difference(&q.4, rec, k - 1, n)? {
            return Ok(Some(v));
        }
    }
    Ok(None)
}

fn differs(step: u64, what: &str) -> Verdict {
    Verdict::Differs {
        step,
        what: what.to_string(),
    }
}

/// The replayed telemetry of step `k` against the recorded one.
fn telemetry_difference(
    q: &Queue<AttackerTelemetry>,
    rec: &Recording,
    k: usize,
    n: usize,
) -> Result<Option<Verdict>> {
    let want = &rec.attacker[k];
    let Some(got) = q.try_recv()? else {
        return Ok(Some(differs(want.step, "the attacker sent no telemetry")));
    };
    let r = &got.record;
    if r.profile != want.profile {
        return Ok(Some(differs(
            want.step,
            &format!("profile index {} (recorded {})", r.profile, want.profile),
        )));
    }
    let what = first_difference("attacker telemetry x̌", &r.x_attacked[..n], &want.x_attacked)
        .or_else(|| {
            first_difference(
                "attacker telemetry (v, rho_u)",
                &[r.v, r.rho_u],
                &[want.v, want.rho_u],
            )
        });
    Ok(what.map(|w| differs(want.step, &w)))
}
