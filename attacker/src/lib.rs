//! The attacker: a man in the middle of the sensor and actuator channels.
//!
//! Sensor channel: the profile's sensor components (scale (1 + a_i) x_i, bias, random scale,
//! replay, delay) transform x into x̌ in the order written. Actuator channel: injection ϱ_u
//! (computed from the true state the attacker saw at the same step), command delay, and DoS
//! (drop: the plant keeps its held command). Profiles can be swapped at a definite step: a
//! swap due at step K takes effect before sensor frame K is processed, so no frame is dropped
//! or duplicated by it.
#![warn(missing_docs)]

pub mod builtin;
mod check;
pub mod component;
pub mod error;
pub mod family;
pub mod profile;
pub mod ring;
pub mod schedule;
pub mod windows;

use cpsloop_common::profile::AttackProfileSpec;
use cpsloop_common::telemetry::AttackRecord;
use cpsloop_common::MAX_ORDER;

pub use component::{CustomComponent, StepView};
pub use error::AttackError;
pub use family::{Family, FamilyContext, FamilyError, Point};
use profile::fill_values;
pub use profile::{CompileContext, CompiledProfile, MAX_NAME_BYTES};
use schedule::Schedule;

/// Parses a profile's TOML text.
pub fn parse_profile(text: &str, origin: &str) -> Result<AttackProfileSpec, AttackError> {
    AttackProfileSpec::from_toml(text).map_err(|e| AttackError::Parse {
        profile: origin.to_string(),
        message: e.to_string().trim_end().to_string(),
    })
}

/// The spec of a built-in profile.
pub fn builtin_profile(name: &str) -> Result<AttackProfileSpec, AttackError> {
    let text = builtin::builtin_toml(name).ok_or_else(|| {
        AttackError::UnknownProfile(name.to_string(), builtin::builtin_names().join(", "))
    })?;
    parse_profile(text, name)
}

/// Parses and compiles a profile's text: what a hot swap validates.
pub fn compile_text(
    text: &str,
    origin: &str,
    ctx: &CompileContext,
) -> Result<CompiledProfile, AttackError> {
    CompiledProfile::compile(&parse_profile(text, origin)?, ctx)
}

/// What the actuator channel carries on at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CommandOut {
    /// Command forwarded.
    pub v: f64,
    /// Injection ϱ_u.
    pub rho_u: f64,
    /// The command frame is dropped: the plant keeps its held v (ϱ_u still applies).
    pub dropped: bool,
}

/// A swap that took effect.
#[derive(Debug, Clone, PartialEq)]
pub struct AppliedSwap {
    /// The step k from which the profile is in force.
    pub step: u64,
    /// t_k of that step.
    pub t: f64,
    /// Index of the profile (in [`Attacker::profile_names`]).
    pub index: u32,
}

/// A swap put in the schedule.
#[derive(Debug, Clone, PartialEq)]
pub struct Scheduled {
    /// Its index in the records' `profile` column.
    pub index: u32,
    /// The swap pending at the same step that it replaced: (index, profile name).
    pub replaced: Option<(u32, String)>,
}

/// The attacker of one loop.
#[derive(Debug, Clone)]
pub struct Attacker {
    n: usize,
    profile: CompiledProfile,
    /// Every profile scheduled, in the order it was scheduled (index 0: the launch profile).
    /// A profile's index is given when it is scheduled and never changes, so the index the
    /// records carry is the one a swap request was answered with.
    names: Vec<String>,
    profile_index: u32,
    schedule: Schedule,
    /// True state seen on the sensor channel at the current step.
    seen_x: [f64; MAX_ORDER],
    seen_t: f64,
    seen_step: u64,
    /// Step the next sensor frame is expected to have (swaps before it are refused).
    next_step: u64,
    values: [f64; 3 + MAX_ORDER],
    last_swap: Option<AppliedSwap>,
}

impl Attacker {
    /// The attacker of a loop of order n, with `profile` in force from step 0 (index 0 of the
    /// records' `profile` column).
    pub fn new(profile: CompiledProfile, n: usize) -> Self {
        Self {
            n,
            names: vec![profile.name.clone()],
            profile,
            profile_index: 0,
            schedule: Schedule::default(),
            seen_x: [0.0; MAX_ORDER],
            seen_t: 0.0,
            seen_step: 0,
            next_step: 0,
            values: [0.0; 3 + MAX_ORDER],
            last_swap: None,
        }
    }

    /// Name of the profile in force.
    pub fn profile_name(&self) -> &str {
        &self.profile.name
    }

    /// Index of the profile in force in the records' `profile` column.
    pub fn profile_index(&self) -> u32 {
        self.profile_index
    }

    /// Every profile scheduled so far (the index of the records points here), including
    /// pending ones and ones replaced before their step.
    pub fn profile_names(&self) -> &[String] {
        &self.names
    }

    /// What the profile in force was compiled for (hot swaps compile for the same).
    pub fn context(&self) -> CompileContext {
        self.profile.context
    }

    /// The first step a swap can still take effect at.
    pub fn next_step(&self) -> u64 {
        self.next_step
    }

    /// Swaps waiting for their step.
    pub fn pending_swaps(&self) -> usize {
        self.schedule.len()
    }

    /// The pending swaps: (step, index, profile name), in step order.
    pub fn pending(&self) -> impl Iterator<Item = (u64, u32, &str)> {
        self.schedule
            .iter()
            .map(|s| (s.step, s.index, s.profile.name.as_str()))
    }

    /// The swap applied by the last [`Attacker::on_sensor`], if it applied one.
    pub fn last_swap(&self) -> Option<&AppliedSwap> {
        self.last_swap.as_ref()
    }

    /// Puts `profile` in force from step `step` on (before that step's sensor frame). A swap
    /// already pending at that step is replaced (it never takes effect).
    pub fn schedule(
        &mut self,
        step: u64,
        profile: CompiledProfile,
    ) -> Result<Scheduled, AttackError> {
        if step < self.next_step {
            return Err(AttackError::SwapInPast {
                requested: step,
                next: self.next_step,
            });
        }
        let index = u32::try_from(self.names.len()).map_err(|_| AttackError::TooManySwaps)?;
        self.names.push(profile.name.clone());
        let replaced = self
            .schedule
            .insert(step, index, profile)
            .map(|old| (old.index, old.profile.name));
        Ok(Scheduled { index, replaced })
    }

    fn apply_due_swaps(&mut self, step: u64, t: f64) {
        self.last_swap = None;
        while let Some(s) = self.schedule.pop_due(step) {
            self.profile = s.profile;
            self.profile_index = s.index;
            self.last_swap = Some(AppliedSwap {
                step,
                t,
                index: self.profile_index,
            });
        }
    }

    /// Sensor channel at step k: returns x̌ (entries past n are zero).
    pub fn on_sensor(&mut self, step: u64, t: f64, x: &[f64]) -> [f64; MAX_ORDER] {
        self.apply_due_swaps(step, t);
        let n = self.n;
        self.seen_x[..n].copy_from_slice(&x[..n]);
        self.seen_t = t;
        self.seen_step = step;
        self.next_step = step + 1;
        let mut out = [0.0; MAX_ORDER];
        out[..n].copy_from_slice(&x[..n]);
        fill_values(&mut self.values, t, step, 0.0, &x[..n]);
        for c in self.profile.components.iter_mut() {
            c.begin_step(n, t);
            c.on_sensor(n, t, &self.values, &mut out);
        }
        out
    }

    /// Actuator channel at the current step (may be called more than once per step in
    /// realtime mode: the step's random draws and delays do not advance twice).
    pub fn on_command(&mut self, v: f64) -> CommandOut {
        fill_values(
            &mut self.values,
            self.seen_t,
            self.seen_step,
            v,
            &self.seen_x[..self.n],
        );
        let mut out = CommandOut {
            v,
            rho_u: 0.0,
            dropped: false,
        };
        for c in self.profile.components.iter_mut() {
            c.on_command(self.n, self.seen_step, self.seen_t, &self.values, &mut out);
        }
        out
    }

    /// The record of the current step.
    pub fn record(&self, x_attacked: [f64; MAX_ORDER], v: f64, rho_u: f64) -> AttackRecord {
        AttackRecord {
            step: self.seen_step,
            x_attacked,
            v,
            rho_u,
            profile: self.profile_index,
        }
    }
}

#[cfg(test)]
mod tests;
