//! A profile compiled for one loop: expressions parsed once, windows and parameters checked,
//! buffers of replay and delay allocated, random streams seeded, Assumption 1 checked.

use cpsloop_common::profile::AttackProfileSpec;
use cpsloop_common::MAX_ORDER;

use crate::check::check_assumption1;
use crate::component::{Component, CustomComponent};
use crate::error::AttackError;

/// Value table of attack expressions: `t, step, v, x1..x8` (slots 0, 1, 2, 3..).
pub const VARS: [&str; 3 + MAX_ORDER] = [
    "t", "step", "v", "x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8",
];
pub(crate) const X_SLOT: usize = 3;

/// Longest profile name in bytes (the name travels in fixed-size telemetry).
pub const MAX_NAME_BYTES: usize = 64;
/// Most frames a replay may record (its log is allocated at compile time: n · 8 bytes each).
pub const MAX_REPLAY_FRAMES: usize = 200_000;
/// Longest delay in steps (its ring is allocated at compile time).
pub const MAX_DELAY_STEPS: u64 = 100_000;

/// What a profile is compiled for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CompileContext {
    /// System order n.
    pub n: usize,
    /// Sample period (replay buffers, random periods).
    pub dt: f64,
    /// Final time T (the Assumption-1 check samples [0, T]).
    pub horizon: f64,
    /// Scenario seed (random scale, DoS).
    pub seed: u64,
}

/// A validated, compiled profile with its per-run state.
#[derive(Debug, Clone)]
pub struct CompiledProfile {
    /// The profile's name.
    pub name: String,
    /// The profile declares itself outside Assumption 1 (not checked).
    pub outside_assumption1: bool,
    /// The compiled components, in the order they act.
    pub components: Vec<Component>,
    /// What it was compiled for.
    pub context: CompileContext,
}

impl CompiledProfile {
    /// Appends a component written in Rust: it runs after the components compiled from the
    /// profile's spec (and after those pushed before it).
    pub fn push_custom(&mut self, component: Box<dyn CustomComponent>) {
        self.components.push(Component::Custom(component));
    }
}

fn vars_for(n: usize) -> &'static [&'static str] {
    &VARS[..X_SLOT + n]
}

/// Most components one profile may have.
pub const MAX_COMPONENTS: usize = 256;

/// Which channel an expression belongs to (sensor expressions cannot read `v`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Channel {
    Sensor,
    Actuator,
}

mod compile;

use compile::{compile_component, At};

impl CompiledProfile {
    /// Compiles `spec` for `ctx`; checks Assumption 1 over [0, horizon] unless the profile
    /// declares itself outside it. Every problem found is reported (one error, or
    /// [`AttackError::Several`]).
    pub fn compile(spec: &AttackProfileSpec, ctx: &CompileContext) -> Result<Self, AttackError> {
        let bad_name = |message: String| AttackError::BadName {
            profile: spec.name.clone(),
            message,
        };
        if spec.name.trim().is_empty() {
            return Err(bad_name("must not be empty".into()));
        }
        if spec.name.len() > MAX_NAME_BYTES {
            return Err(bad_name(format!(
                "is {} bytes long: at most {MAX_NAME_BYTES}",
                spec.name.len()
            )));
        }
        if spec.components.len() > MAX_COMPONENTS {
            return Err(AttackError::TooManyComponents {
                profile: spec.name.clone(),
                count: spec.components.len(),
                max: MAX_COMPONENTS,
            });
        }
        let mut errors = Vec::new();
        let mut components = Vec::with_capacity(spec.components.len());
        for (idx, c) in spec.components.iter().enumerate() {
            let mut at = At {
                profile: &spec.name,
                component: idx,
                kind: c.kind(),
                ctx,
                errors: Vec::new(),
            };
            let compiled = compile_component(&mut at, c);
            errors.append(&mut at.errors);
            components.extend(compiled);
        }
        if let Some(e) = AttackError::collect(&spec.name, errors) {
            return Err(e);
        }
        let p = Self {
            name: spec.name.clone(),
            outside_assumption1: spec.outside_assumption1,
            components,
            context: *ctx,
        };
        if !p.outside_assumption1 {
            check_assumption1(&p)?;
        }
        Ok(p)
    }
}

/// Fills the expression value table for (t, step, v, x).
pub fn fill_values(values: &mut [f64; 3 + MAX_ORDER], t: f64, step: u64, v: f64, x: &[f64]) {
    values[0] = t;
    values[1] = step as f64;
    values[2] = v;
    for (slot, xi) in values[X_SLOT..].iter_mut().zip(x) {
        *slot = *xi;
    }
}
