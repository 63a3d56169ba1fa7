//! A scenario resolved and validated, with its attack profiles: what every role is built from.

use anyhow::{Context, Result};
use cpsloop_attacker::{CompileContext, CompiledProfile, CustomComponent};
use cpsloop_common::profile::AttackProfileSpec;
use cpsloop_common::scenario::{step_at_time, Scenario};

/// A scenario ready to run.
#[derive(Debug, Clone)]
pub struct Loaded {
    /// The resolved, validated scenario.
    pub scenario: Scenario,
    /// The scenario's attack profile.
    pub profile: AttackProfileSpec,
    /// The profiles of `scenario.timeline`, in its order.
    pub timeline: Vec<AttackProfileSpec>,
    /// Attack components written in Rust, appended to every profile compiled from this
    /// scenario (the launch profile and the timeline's; a hot-swapped profile has only its
    /// own). In-process only: a role process loads its scenario from a file.
    pub custom: Vec<Box<dyn CustomComponent>>,
}

impl Loaded {
    /// Warns about each window of a timeline profile that is over when the profile comes
    /// into force (windows count seconds of the run: such a component never acts). Called by
    /// `sim` and the launcher of `run` (not by each role, which would repeat it).
    pub fn warn_windows_in_past(&self) {
        for (j, (entry, spec)) in self
            .scenario
            .timeline
            .iter()
            .zip(&self.timeline)
            .enumerate()
        {
            for w in cpsloop_attacker::windows::windows_in_past(spec, entry.t) {
                tracing::warn!("timeline[{j}]: profile `{}`: {w}", spec.name);
            }
        }
    }

    /// What this scenario's profiles are compiled for.
    pub fn compile_context(&self) -> CompileContext {
        let s = &self.scenario;
        CompileContext {
            n: s.plant.order,
            dt: s.dt,
            horizon: s.horizon(),
            seed: s.seed,
        }
    }

    /// Compiles the attack profile for this scenario's plant.
    pub fn compiled_profile(&self) -> Result<CompiledProfile> {
        let p = CompiledProfile::compile(&self.profile, &self.compile_context())
            .with_context(|| format!("attack profile `{}`", self.scenario.attack))?;
        Ok(self.with_custom(p))
    }

    /// Puts `component` in the loop's attacker, after the profile's own components.
    pub fn with_custom_component(mut self, component: impl CustomComponent + 'static) -> Self {
        self.custom.push(Box::new(component));
        self
    }

    fn with_custom(&self, mut p: CompiledProfile) -> CompiledProfile {
        for c in &self.custom {
            p.push_custom(c.clone());
        }
        p
    }

    /// Compiles the timeline: (step from which it is in force, profile) per entry.
    pub fn compiled_timeline(&self) -> Result<Vec<(u64, CompiledProfile)>> {
        let ctx = self.compile_context();
        self.scenario
            .timeline
            .iter()
            .zip(&self.timeline)
            .enumerate()
            .map(|(j, (entry, spec))| {
                let p = CompiledProfile::compile(spec, &ctx)
                    .with_context(|| format!("timeline[{j}]: attack profile `{}`", entry.attack))?;
                Ok((step_at_time(entry.t, ctx.dt), self.with_custom(p)))
            })
            .collect()
    }
}
