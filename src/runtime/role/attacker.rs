//! The attacker role: the attacker library plus the loop policy around profile swaps (the
//! scenario's timeline, hot-swap requests), shared by `sim` and the attacker process.

use anyhow::Result;
use cpsloop_attacker::{compile_text, Attacker, CompiledProfile};
use cpsloop_common::frames::{
    ActuatorFrame, HopStamps, NameBytes, SensorFrame, ACTUATOR_DROPPED, ACTUATOR_EVENT,
};
use cpsloop_common::scenario::step_at_time;
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

use crate::runtime::Loaded;

/// What the attacker sends on to the plant at one step.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorOut {
    /// Command forwarded.
    pub v: f64,
    /// Injection ϱ_u.
    pub rho_u: f64,
    /// The command was dropped (DoS): the plant keeps its held v; ϱ_u still applies.
    pub dropped: bool,
    pub record: AttackRecord,
}

/// When a swap takes effect.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SwapAt {
    /// The next step the attacker processes.
    Next,
    /// Exactly at step K (refused if the attacker is already past it).
    Step(u64),
    /// At the first step with t_k ≥ T.
    Time(f64),
}

/// A swap the attacker accepted.
#[derive(Debug, Clone, PartialEq)]
pub struct SwapAccepted {
    /// From this step on the new profile is in force.
    pub step: u64,
    /// t = step · dt.
    pub t: f64,
    pub profile: String,
    /// Its index in the trajectory's `profile` column (unless an earlier swap is added).
    pub index: u32,
}

/// Attacker adapter (the attack itself is the profile's business).
pub struct AttackerRole {
    pub attacker: Attacker,
    /// Name of the profile in force, as telemetry carries it (updated at swaps only).
    name: NameBytes,
    /// System order n.
    n: usize,
}

impl AttackerRole {
    /// The attacker with `profile` and no timeline.
    pub fn new(profile: CompiledProfile, n: usize) -> Self {
        let name = NameBytes::new(&profile.name);
        Self {
            attacker: Attacker::new(profile, n),
            name,
            n,
        }
    }

    /// The attacker of a scenario: its profile, and its timeline scheduled.
    pub fn from_loaded(loaded: &Loaded) -> Result<Self> {
        let mut role = Self::new(loaded.compiled_profile()?, loaded.scenario.plant.order);
        for (step, profile) in loaded.compiled_timeline()? {
            role.attacker.schedule(step, profile)?;
        }
        Ok(role)
    }

    pub fn on_sensor(&mut self, step: u64, t: f64, x: &[f64]) -> [f64; MAX_ORDER] {
        let xa = self.attacker.on_sensor(step, t, x);
        if self.attacker.last_swap().is_some() {
            self.name = NameBytes::new(self.attacker.profile_name());
            tracing::info!(
                step,
                t,
                profile = self.attacker.profile_name(),
                "attack profile swapped"
            );
        }
        xa
    }

    /// The sensor channel at one step: the attacked copy of the true-state frame `f`, stamped
    /// `attacker_sensor`.
    pub fn attack_frame(&mut self, f: &SensorFrame, now: u64) -> SensorFrame {
        let n = self.n;
        let mut out = *f;
        out.x = self.on_sensor(f.step, f.t, &f.x[..n]);
        out.stamps.attacker_sensor = now;
        out
    }

    /// The actuator channel at this step: what goes on to the plant.
    pub fn on_command(&mut self, x_attacked: [f64; MAX_ORDER], v: f64) -> ActuatorOut {
        let out = self.attacker.on_command(v);
        ActuatorOut {
            v: out.v,
            rho_u: out.rho_u,
            dropped: out.dropped,
            record: self.attacker.record(x_attacked, out.v, out.rho_u),
        }
    }

    /// Name of the profile in force.
    pub fn profile_name(&self) -> NameBytes {
        self.name
    }

    /// Validates a profile's text for this loop and schedules it; Err(reason) leaves the
    /// running profile (and the schedule) as they were.
    pub fn request_swap(&mut self, text: &str, at: SwapAt) -> Result<SwapAccepted, String> {
        let ctx = self.attacker.context();
        let steps = step_at_time(ctx.horizon, ctx.dt);
        let next = self.attacker.next_step();
        let step = match at {
            SwapAt::Next => next,
            SwapAt::Step(k) => k,
            SwapAt::Time(t) if t.is_finite() && t >= 0.0 => step_at_time(t, ctx.dt),
            SwapAt::Time(t) => return Err(format!("--at-time {t}: a finite time ≥ 0")),
        };
        if step < next {
            return Err(format!(
                "step {step} is already past: the attacker is at step {next}"
            ));
        }
        if step >= steps {
            return Err(format!(
                "step {step} is past the end of the run ({steps} steps)"
            ));
        }
        let profile = compile_text(text, "requested profile", &ctx).map_err(|e| e.to_string())?;
        let name = profile.name.clone();
        self.attacker
            .schedule(step, profile)
            .map_err(|e| e.to_string())?;
        Ok(SwapAccepted {
            step,
            t: step as f64 * ctx.dt,
            profile: name,
            index: self.attacker.index_at(step),
        })
    }
}

impl ActuatorOut {
    /// The actuator frame of one step, stamped `attacker_actuator`.
    pub fn frame(
        &self,
        seq: u64,
        step: u64,
        event: bool,
        mut stamps: HopStamps,
        now: u64,
    ) -> ActuatorFrame {
        stamps.attacker_actuator = now;
        let flags = if event { ACTUATOR_EVENT } else { 0 }
            | if self.dropped { ACTUATOR_DROPPED } else { 0 };
        ActuatorFrame {
            seq,
            step,
            v: self.v,
            rho_u: self.rho_u,
            event: flags,
            _pad: 0,
            stamps,
        }
    }
}
