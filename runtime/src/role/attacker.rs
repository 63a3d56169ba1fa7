//! The attacker role: the attacker library plus the loop policy around profile swaps (the
//! scenario's timeline, hot-swap requests), shared by `sim` and the attacker process.

use anyhow::Result;
use cpsloop_attacker::{compile_text, Attacker, CompileContext, CompiledProfile};
use cpsloop_common::frames::{
    ActuatorFrame, HopStamps, NameBytes, SensorFrame, ACTUATOR_DROPPED, ACTUATOR_EVENT,
};
use cpsloop_common::scenario::step_at_time;
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

use crate::Loaded;

/// What the attacker sends on to the plant at one step.
#[derive(Debug, Clone, Copy)]
pub struct ActuatorOut {
    /// Command forwarded.
    pub v: f64,
    /// Injection ϱ_u.
    pub rho_u: f64,
    /// The command was dropped (DoS): the plant keeps its held v; ϱ_u still applies.
    pub dropped: bool,
    /// What the attack did at this step (for telemetry).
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
    /// The new profile's name.
    pub profile: String,
    /// Its index in the trajectory's `profile` column (fixed when it is accepted).
    pub index: u32,
    /// The swap pending at the same step that this one replaced: (index, profile name).
    pub replaced: Option<(u32, String)>,
}

/// Attacker adapter (the attack itself is the profile's business).
pub struct AttackerRole {
    /// The attacker of the `cpsloop-attacker` crate.
    pub attacker: Attacker,
    /// Name of the profile in force, as telemetry carries it (updated at swaps only).
    name: NameBytes,
    /// System order n.
    n: usize,
    /// The client node of every hot-swapped profile: (profile index, node id).
    senders: Vec<(u32, u128)>,
    /// The sender of the profile in force.
    sender: u128,
}

impl AttackerRole {
    /// The attacker with `profile` and no timeline.
    pub fn new(profile: CompiledProfile, n: usize) -> Self {
        let name = NameBytes::new(&profile.name);
        Self {
            attacker: Attacker::new(profile, n),
            name,
            n,
            senders: Vec::new(),
            sender: 0,
        }
    }

    /// The attacker of a scenario: its profile, and its timeline scheduled.
    pub fn from_loaded(loaded: &Loaded) -> Result<Self> {
        let mut role = Self::new(loaded.compiled_profile()?, loaded.scenario.plant.order);
        let mut timeline = loaded.compiled_timeline()?;
        // In time order, so the timeline's indices rise with time.
        timeline.sort_by_key(|(step, _)| *step);
        for (step, profile) in timeline {
            role.attacker.schedule(step, profile)?;
        }
        Ok(role)
    }

    /// The attacked state x̌ the controller gets for the plant's x at step `step` (Assumption
    /// 1: x̌ = x + ϱ_x); notes a swap that took effect at this step.
    pub fn on_sensor(&mut self, step: u64, t: f64, x: &[f64]) -> [f64; MAX_ORDER] {
        let xa = self.attacker.on_sensor(step, t, x);
        if let Some(swap) = self.attacker.last_swap() {
            let index = swap.index;
            self.name = NameBytes::new(self.attacker.profile_name());
            self.sender = self
                .senders
                .iter()
                .find(|(i, _)| *i == index)
                .map_or(0, |(_, s)| *s);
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
    /// running profile (and the schedule) as they were. In one go, for callers that validate
    /// on the step path (tests, the in-process loop); the attacker process validates in a
    /// thread of its own ([`crate::swap::server`]).
    pub fn request_swap(&mut self, text: &str, at: SwapAt) -> Result<SwapAccepted, String> {
        self.swap_step(at)?;
        let profile = compile_text(text, "the requested profile", &self.attacker.context())
            .map_err(|e| e.to_string())?;
        self.schedule_swap(at, profile, 0)
    }

    /// The step a swap requested for `at` takes effect at, if it can still be scheduled.
    pub fn swap_step(&self, at: SwapAt) -> Result<u64, String> {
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
        Ok(step)
    }

    /// Schedules a validated `profile` for `at`, sent by the client node `sender` (0: none).
    pub fn schedule_swap(
        &mut self,
        at: SwapAt,
        profile: CompiledProfile,
        sender: u128,
    ) -> Result<SwapAccepted, String> {
        let step = self.swap_step(at)?;
        let name = profile.name.clone();
        let scheduled = self
            .attacker
            .schedule(step, profile)
            .map_err(|e| e.to_string())?;
        if sender != 0 {
            self.senders.push((scheduled.index, sender));
        }
        Ok(SwapAccepted {
            step,
            t: step as f64 * self.attacker.context().dt,
            profile: name,
            index: scheduled.index,
            replaced: scheduled.replaced,
        })
    }

    /// Schedules a swap an earlier attacker of this run accepted (from its log): the profile
    /// `text` at `step`, sent by the client node `sender` (0: none), with the index `index` it
    /// had then.
    pub fn resume_swap(&mut self, index: u32, step: u64, sender: u128, text: &str) -> Result<()> {
        let profile = compile_text(text, "a logged swap", &self.attacker.context())?;
        let scheduled = self.attacker.schedule(step, profile)?;
        anyhow::ensure!(
            scheduled.index == index,
            "the logged swap to step {step} had profile index {index}, not {}: the log does not \
             belong to this scenario",
            scheduled.index
        );
        if sender != 0 {
            self.senders.push((index, sender));
        }
        Ok(())
    }

    /// What compiling a requested profile needs (the loop's n, dt, horizon and seed).
    pub fn compile_context(&self) -> CompileContext {
        self.attacker.context()
    }

    /// The client node that sent the profile in force (0: the launch profile or timeline).
    pub fn sender(&self) -> u128 {
        self.sender
    }

    /// The profile in force and the pending swaps, in words (`cpsloop attack status`).
    pub fn status(&self) -> String {
        let a = &self.attacker;
        let mut out = format!(
            "in force: `{}` (profile index {}), next step {}",
            a.profile_name(),
            a.profile_index(),
            a.next_step()
        );
        let dt = a.context().dt;
        for (step, index, name) in a.pending() {
            out.push_str(&format!(
                "\npending: `{name}` (profile index {index}) from step {step} (t = {} s)",
                (step as f64 * dt * 1e9).round() / 1e9
            ));
        }
        if a.pending_swaps() == 0 {
            out.push_str("\nno swap pending");
        }
        out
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
