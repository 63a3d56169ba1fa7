//! The plant's runner: publishes the true state each step and applies the actuator frame.
//! Lockstep: waits for the answer to each sample. Realtime: advances on the wall clock at the
//! sample period and applies the newest actuator frame that arrived in time; it counts the
//! frames that came after their period (late) and the samples no frame ever answered (lost).
//! The realtime clock starts when the loop is closed: sample 0 waits for its first answer
//! (as long as a lockstep frame may take), and its period begins when that answer arrives,
//! so the roles' start-up (joining, locking memory) is never counted as missed periods.

use super::waits;
use std::time::{Duration, Instant};

use anyhow::{anyhow, Result};
use cpsloop_common::frames::{
    ActuatorFrame, PlantTelemetry, SensorFrame, FLAG_STOP, FLAG_STOP_DIVERGED, FLAG_STOP_FAILED,
    FLAG_STOP_INTERRUPTED, TELEMETRY_DIVERGED, TELEMETRY_LAST,
};
use cpsloop_common::metrics::beyond_bound;
use cpsloop_common::scenario::Scenario;

use super::late::LateTelemetry;
use super::sequence::check_seq;
use super::{Poll, Step, Wait};
use crate::role::{PlantRole, PlantStop};
use crate::rt::deadline::period_end;
use crate::transport::{FrameRx, FrameTx};
use crate::Mode;

/// Where the plant is within step k.
enum Phase {
    /// Step k's sample is next.
    Sample,
    /// The sensor frame of step k (sampled at `t`) is out; its answer is awaited.
    Answer {
        t: f64,
        /// Realtime: the end of the sample period (None for sample 0 until its first answer
        /// starts the clock), and the newest answer so far.
        deadline: Option<Instant>,
        best: Option<(ActuatorFrame, u64)>,
    },
    Done,
}

/// The plant role over a sensor channel `S`, an actuator channel `A` and telemetry `T`.
pub struct PlantRunner<S, A, T> {
    /// The plant's role: the switched system and its integrator.
    pub role: PlantRole,
    sensor: S,
    actuator: A,
    telemetry: T,
    mode: Mode,
    steps: u64,
    bound: f64,
    period: Duration,
    /// Hop stamps (CLOCK_MONOTONIC ns; a clock of zeros in-process).
    now: fn() -> u64,
    /// The realtime clock's origin: when the first answer to sample 0 arrived.
    started: Option<Instant>,
    k: u64,
    /// Realtime: the lowest sample no actuator frame has answered yet, in order (a frame
    /// answering a later sample means none will come for those before it: lost).
    unanswered: u64,
    phase: Phase,
    /// This step's telemetry, and the previous step's, sent after the next sensor frame.
    t: PlantTelemetry,
    pending: LateTelemetry<PlantTelemetry>,
    /// Why the plant failed (the loop was stopped, the run is incomplete).
    failure: Option<String>,
}

impl<S, A, T> PlantRunner<S, A, T>
where
    S: FrameTx<SensorFrame>,
    A: FrameRx<ActuatorFrame>,
    T: FrameTx<PlantTelemetry>,
{
    /// The plant of scenario `s` over its sensor, actuator and telemetry channels; `now`
    /// stamps the hops.
    pub fn new(
        s: &Scenario,
        mode: Mode,
        (sensor, actuator, telemetry): (S, A, T),
        now: fn() -> u64,
    ) -> Result<Self> {
        Ok(Self {
            role: PlantRole::new(s)?,
            sensor,
            actuator,
            telemetry,
            mode,
            steps: s.steps,
            bound: s.divergence_bound,
            period: Duration::from_secs_f64(s.dt),
            now,
            started: None,
            k: 0,
            unanswered: 0,
            phase: Phase::Sample,
            t: PlantTelemetry::default(),
            pending: LateTelemetry::new(),
            failure: None,
        })
    }

    /// Why the plant failed, if it did: the loop was stopped (the peers got the stop frame)
    /// but the run is incomplete.
    pub fn failure(&self) -> Option<&str> {
        self.failure.as_deref()
    }

    /// The cumulative telemetry (counters) so far.
    pub fn telemetry(&self) -> &PlantTelemetry {
        &self.t
    }

    fn flush(&mut self) -> Result<()> {
        self.pending.send(&self.telemetry, |_| {})
    }

    /// Ends the run at `step` (time `t`): the stop frame (with `why`, a `FLAG_STOP_*` reason,
    /// 0 at the last step) to the attacker, then the final telemetry frame with `flags`.
    fn stop(&mut self, step: u64, t: f64, flags: u32, why: u32) -> Result<Poll> {
        self.phase = Phase::Done;
        self.flush()?;
        self.sensor.send(&SensorFrame {
            seq: step,
            step,
            t,
            n: self.role.order() as u32,
            flags: FLAG_STOP | why,
            ..Default::default()
        })?;
        self.t.flags = flags;
        self.t.record.step = step;
        self.t.record.t = t;
        self.t.fault_dropped = self.sensor.dropped_on_purpose();
        self.t.forged_frames = self.actuator.forged();
        self.telemetry.send(&self.t)?;
        self.telemetry.flush()?;
        Ok(Poll::Done)
    }

    fn sample(&mut self) -> Result<Poll> {
        let k = self.k;
        let (t, x) = self.role.sample();
        if k == self.steps {
            // Lockstep has no deadlines: no deadline count to report.
            if self.mode == Mode::Realtime {
                tracing::info!(
                    steps = k,
                    rejected = self.t.rejected_frames,
                    deadline_misses = self.t.deadline_misses,
                    late = self.t.late_frames,
                    lost = self.t.lost_frames,
                    "plant finished"
                );
            } else {
                tracing::info!(
                    steps = k,
                    rejected = self.t.rejected_frames,
                    "plant finished"
                );
            }
            return self.stop(k, t, TELEMETRY_LAST, 0);
        }
        if beyond_bound(&x[..self.role.order()], self.bound) {
            return self.stop(
                k,
                t,
                TELEMETRY_DIVERGED | TELEMETRY_LAST,
                FLAG_STOP_DIVERGED,
            );
        }
        let frame = self.role.sensor_frame(k, t, x, (self.now)());
        self.sensor.send(&frame)?;
        self.flush()?;
        self.phase = Phase::Answer {
            t,
            deadline: self.started.map(|s| period_end(s, self.period, k)),
            best: None,
        };
        Ok(Poll::Progress)
    }

    /// Applies the answer to step k (None: the held command) and queues its telemetry.
    fn apply(&mut self, t: f64, answer: Option<(ActuatorFrame, u64)>) -> Result<Poll> {
        let k = self.k;
        let rec = match self.role.on_actuator(answer.as_ref().map(|(a, _)| a)) {
            Ok(rec) => rec,
            Err(PlantStop::Diverged) => {
                return self.stop(
                    k,
                    t,
                    TELEMETRY_DIVERGED | TELEMETRY_LAST,
                    FLAG_STOP_DIVERGED,
                );
            }
            Err(PlantStop::Failed(e)) => {
                self.failure = Some(e.to_string());
                return self.stop(k, t, TELEMETRY_LAST, FLAG_STOP_FAILED);
            }
        };
        let (stamps, recv) = answer.map_or((Default::default(), 0), |(a, r)| (a.stamps, r));
        self.t.record = rec;
        self.t.stamps = stamps;
        self.t.plant_recv = recv;
        self.t.rejected_frames = self.role.rejected_frames;
        self.t.fault_dropped = self.sensor.dropped_on_purpose();
        self.t.forged_frames = self.actuator.forged();
        self.t.flags = 0;
        self.pending.hold(self.t);
        self.k += 1;
        self.phase = Phase::Sample;
        Ok(Poll::Progress)
    }
}

/// Realtime bookkeeping of an actuator frame answering sample `seq`, received while sample
/// `k` is out: (1, 0) when it is late (its period is over), and the samples before it that no
/// frame answered, now known lost (the attacker forwards in sample order, the links keep it).
/// `unanswered` is the lowest sample not answered yet. A frame for a sample not yet sent is
/// neither.
fn tally(unanswered: &mut u64, k: u64, seq: u64) -> (u64, u64) {
    if seq > k {
        return (0, 0);
    }
    let late = u64::from(seq < k);
    let lost = seq.saturating_sub(*unanswered);
    *unanswered = (*unanswered).max(seq.saturating_add(1));
    (late, lost)
}

impl<S, A, T> Step for PlantRunner<S, A, T>
where
    S: FrameTx<SensorFrame>,
    A: FrameRx<ActuatorFrame>,
    T: FrameTx<PlantTelemetry>,
{
    fn poll(&mut self) -> Result<Poll> {
        let k = self.k;
        match &mut self.phase {
            Phase::Done => Ok(Poll::Done),
            Phase::Sample => self.sample(),
            Phase::Answer { t, .. } if self.mode == Mode::Lockstep => {
                let t = *t;
                let Some(a) = self.actuator.try_recv()? else {
                    return Ok(Poll::Pending(waits::ACTUATOR));
                };
                let recv = (self.now)();
                check_seq(self.mode, "actuator frame", k, a.seq)?;
                self.apply(t, Some((a, recv)))
            }
            Phase::Answer { t, deadline, best } => {
                // An ETM event frame wins over the attacker's plain forward of the held
                // command: the newest answer to sample k counts.
                while let Some(a) = self.actuator.try_recv()? {
                    let (late, lost) = tally(&mut self.unanswered, k, a.seq);
                    self.t.late_frames += late;
                    self.t.lost_frames += lost;
                    if a.seq == k {
                        *best = Some((a, (self.now)()));
                    }
                }
                let deadline = match (*deadline, best.is_some()) {
                    (Some(d), _) => d,
                    (None, false) => {
                        return Ok(Poll::Pending(waits::FIRST_ACTUATOR));
                    }
                    (None, true) => {
                        // The loop is closed: the clock starts, sample 0's period with it.
                        let now = Instant::now();
                        self.started = Some(now);
                        let d = period_end(now, self.period, 0);
                        *deadline = Some(d);
                        d
                    }
                };
                if Instant::now() < deadline {
                    return Ok(Poll::Pending(Wait::Deadline { port: 0, deadline }));
                }
                let (t, best) = (*t, best.take());
                if best.is_none() {
                    self.t.deadline_misses += 1;
                    tracing::debug!(step = k, "deadline missed: no answer to the sample in time");
                }
                self.apply(t, best)
            }
        }
    }

    fn block(&self, _port: usize, slice: Duration) -> Result<bool> {
        self.actuator.block(slice)
    }

    fn interrupted(&mut self) -> anyhow::Error {
        let k = self.k;
        // The attacker and the launcher are owed the stop frame and the final telemetry,
        // whether sample k is out or not.
        let stopped = match self.phase {
            Phase::Answer { t, .. } => self.stop(k, t, TELEMETRY_LAST, FLAG_STOP_INTERRUPTED).err(),
            Phase::Sample => {
                let t = self.role.sample().0;
                self.stop(k, t, TELEMETRY_LAST, FLAG_STOP_INTERRUPTED).err()
            }
            Phase::Done => None,
        };
        let e = anyhow!("termination requested at step {k}");
        match stopped {
            Some(s) => s.context(e),
            None => e,
        }
    }

    fn whereabouts(&self) -> String {
        format!("plant at step {}", self.k)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn late_and_lost_answers_are_told_apart() {
        let mut next = 0;
        // Sample 0 answered in time (twice: forward and event), 1 late, 2 and 3 never, 4 in
        // time, then a late duplicate of 4.
        assert_eq!(tally(&mut next, 0, 0), (0, 0));
        assert_eq!(tally(&mut next, 0, 0), (0, 0));
        assert_eq!(tally(&mut next, 2, 1), (1, 0));
        assert_eq!(tally(&mut next, 4, 4), (0, 2));
        assert_eq!(tally(&mut next, 5, 4), (1, 0));
        assert_eq!(next, 5);
        // A frame for a sample not sent yet changes nothing.
        assert_eq!(tally(&mut next, 5, 9), (0, 0));
        assert_eq!(next, 5);
        // The first answers of a run lost: counted once a later one comes.
        let mut fresh = 0;
        assert_eq!(tally(&mut fresh, 3, 3), (0, 3));
    }
}
