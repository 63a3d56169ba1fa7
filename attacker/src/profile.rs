//! A profile compiled for one loop: expressions parsed once, windows and parameters checked,
//! buffers of replay and delay allocated, random streams seeded, Assumption 1 checked.

use cpsloop_common::expr::Expr;
use cpsloop_common::profile::{AttackComponent, AttackProfileSpec, PerState, Window};
use cpsloop_common::rng::SplitMix64;
use cpsloop_common::MAX_ORDER;

use crate::check::check_assumption1;
use crate::component::Component;
use crate::error::AttackError;
use crate::ring::{FrameLog, FrameRing};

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
    pub name: String,
    pub outside_assumption1: bool,
    pub components: Vec<Component>,
    pub context: CompileContext,
}

fn vars_for(n: usize) -> &'static [&'static str] {
    &VARS[..X_SLOT + n]
}

/// Compiler of one component (carries what every error message names).
struct At<'a> {
    profile: &'a str,
    component: usize,
    kind: &'static str,
    n: usize,
}

impl At<'_> {
    fn invalid(&self, message: impl Into<String>) -> AttackError {
        AttackError::Invalid {
            profile: self.profile.to_string(),
            component: self.component,
            kind: self.kind,
            message: message.into(),
        }
    }

    fn expr(&self, text: &str) -> Result<Expr, AttackError> {
        Expr::compile(text, vars_for(self.n)).map_err(|source| AttackError::Expression {
            profile: self.profile.to_string(),
            component: self.component,
            kind: self.kind,
            source,
        })
    }

    fn list(&self, texts: &PerState) -> Result<Vec<Expr>, AttackError> {
        match texts {
            PerState::All(t) => {
                let e = self.expr(t)?;
                Ok(vec![e; self.n])
            }
            PerState::Each(list) if list.len() != self.n => Err(AttackError::WrongStateCount {
                profile: self.profile.to_string(),
                component: self.component,
                kind: self.kind,
                got: list.len(),
                n: self.n,
            }),
            PerState::Each(list) => list.iter().map(|t| self.expr(t)).collect(),
        }
    }

    fn window(&self, key: &str, w: &Option<Window>) -> Result<(), AttackError> {
        let Some(w) = w else { return Ok(()) };
        if !w.start.is_finite() || w.end.is_some_and(|e| !(e.is_finite() && e > w.start)) {
            return Err(self.invalid(format!(
                "{key} = {{ start = {}, end = {:?} }}: start finite, end finite and > start",
                w.start, w.end
            )));
        }
        Ok(())
    }

    /// The random stream of this component: the scenario seed mixed with its position.
    fn rng(&self, seed: u64) -> SplitMix64 {
        let mut mix =
            SplitMix64::new(seed ^ (self.component as u64 + 1).wrapping_mul(0xA076_1D64_78BD_642F));
        SplitMix64::new(mix.next_u64())
    }
}

fn compile_component(
    at: &At<'_>,
    c: &AttackComponent,
    ctx: &CompileContext,
) -> Result<Component, AttackError> {
    Ok(match c {
        AttackComponent::SensorScale { a, window } => {
            at.window("window", window)?;
            Component::SensorScale {
                a: at.list(a)?,
                window: *window,
            }
        }
        AttackComponent::SensorBias { b, window } => {
            at.window("window", window)?;
            Component::SensorBias {
                b: at.list(b)?,
                window: *window,
            }
        }
        AttackComponent::RandomScale {
            lo,
            hi,
            period,
            window,
        } => {
            at.window("window", window)?;
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(at.invalid(format!("lo = {lo}, hi = {hi}: finite with lo ≤ hi")));
            }
            let hold = match period {
                None => 1,
                Some(p) if p.is_finite() && *p > 0.0 => ((p / ctx.dt).round() as u64).max(1),
                Some(p) => return Err(at.invalid(format!("period = {p}: a finite number > 0"))),
            };
            Component::RandomScale {
                lo: *lo,
                hi: *hi,
                hold,
                window: *window,
                rng: at.rng(ctx.seed),
                a: [0.0; MAX_ORDER],
                age: None,
            }
        }
        AttackComponent::Replay { record, play } => {
            at.window("record", &Some(*record))?;
            at.window("play", &Some(*play))?;
            let Some(end) = record.end else {
                return Err(at.invalid("record needs an end (what is recorded is replayed later)"));
            };
            if play.start < end {
                return Err(at.invalid(format!(
                    "play.start = {} is before record.end = {end}: play after recording",
                    play.start
                )));
            }
            let frames = ((end - record.start) / ctx.dt).ceil() + 1.0;
            if frames > MAX_REPLAY_FRAMES as f64 {
                return Err(at.invalid(format!(
                    "record window of {} s is {frames} frames at dt = {}: at most {MAX_REPLAY_FRAMES}",
                    end - record.start,
                    ctx.dt
                )));
            }
            Component::Replay {
                record: *record,
                play: *play,
                log: FrameLog::new(ctx.n, frames as usize),
                played: 0,
            }
        }
        AttackComponent::Delay {
            steps,
            channel,
            window,
        } => {
            at.window("window", window)?;
            if *steps == 0 || *steps > MAX_DELAY_STEPS {
                return Err(at.invalid(format!(
                    "steps = {steps}: an integer in 1..={MAX_DELAY_STEPS}"
                )));
            }
            let width = match channel {
                cpsloop_common::profile::DelayChannel::Sensor => ctx.n,
                cpsloop_common::profile::DelayChannel::Command => 1,
            };
            Component::Delay {
                steps: *steps as usize,
                channel: *channel,
                window: *window,
                ring: FrameRing::new(width, *steps as usize + 1),
                newest_step: None,
            }
        }
        AttackComponent::Dos {
            probability,
            window,
        } => {
            at.window("window", window)?;
            if !(0.0..=1.0).contains(probability) {
                return Err(at.invalid(format!("probability = {probability}: a number in [0, 1]")));
            }
            Component::Dos {
                probability: *probability,
                window: *window,
                rng: at.rng(ctx.seed),
                drop_now: false,
            }
        }
        AttackComponent::ActuatorInject { rho, window } => {
            at.window("window", window)?;
            Component::ActuatorInject {
                rho: Box::new(at.expr(rho)?),
                window: *window,
            }
        }
    })
}

impl CompiledProfile {
    /// Compiles `spec` for `ctx`; checks Assumption 1 over [0, horizon] unless the profile
    /// declares itself outside it.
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
        let mut components = Vec::with_capacity(spec.components.len());
        for (idx, c) in spec.components.iter().enumerate() {
            let at = At {
                profile: &spec.name,
                component: idx,
                kind: c.kind(),
                n: ctx.n,
            };
            components.push(compile_component(&at, c, ctx)?);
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
