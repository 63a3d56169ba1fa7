//! A profile compiled for one loop: expressions parsed once, windows and parameters checked,
//! buffers of replay and delay allocated, random streams seeded, Assumption 1 checked.

use cpsloop_common::expr::Expr;
use cpsloop_common::profile::{AttackComponent, AttackProfileSpec, PerState, Window};
use cpsloop_common::rng::SplitMix64;
use cpsloop_common::MAX_ORDER;

use cpsloop_common::error::{Num, Sig};

use crate::check::{check_assumption1, first_non_finite};
use crate::component::{Component, CustomComponent};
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

/// Compiler of one component (carries what every error message names, and collects every
/// error instead of stopping at the first).
struct At<'a> {
    profile: &'a str,
    component: usize,
    kind: &'static str,
    ctx: &'a CompileContext,
    errors: Vec<AttackError>,
}

impl At<'_> {
    fn invalid(&mut self, message: impl Into<String>) {
        self.errors.push(AttackError::Invalid {
            profile: self.profile.to_string(),
            component: self.component,
            kind: self.kind,
            message: message.into(),
        });
    }

    /// Compiles one expression and probes it for non-finite values inside `window`.
    fn expr(
        &mut self,
        key: String,
        text: &str,
        channel: Channel,
        window: &Option<Window>,
    ) -> Option<Expr> {
        let n = self.ctx.n;
        let e = match Expr::compile(text, vars_for(n)) {
            Ok(e) => e,
            Err(source) => {
                self.errors.push(AttackError::Expression {
                    profile: self.profile.to_string(),
                    component: self.component,
                    kind: self.kind,
                    key,
                    source: Box::new(source),
                });
                return None;
            }
        };
        if channel == Channel::Sensor && e.uses("v") {
            let mut allowed = vec!["t", "step"];
            allowed.extend(&VARS[X_SLOT..X_SLOT + n]);
            self.errors.push(AttackError::SensorUsesCommand {
                profile: self.profile.to_string(),
                component: self.component,
                kind: self.kind,
                key,
                text: text.to_string(),
                allowed: allowed.join(", "),
            });
            return None;
        }
        if let Some(p) = first_non_finite(&e, channel, window, self.ctx) {
            self.errors.push(AttackError::NonFinite {
                profile: self.profile.to_string(),
                component: self.component,
                kind: self.kind,
                key,
                text: text.to_string(),
                at: Box::new(p),
            });
            return None;
        }
        Some(e)
    }

    fn list(&mut self, name: &str, texts: &PerState, window: &Option<Window>) -> Option<Vec<Expr>> {
        let n = self.ctx.n;
        match texts {
            PerState::All(t) => {
                let e = self.expr(name.to_string(), t, Channel::Sensor, window)?;
                Some(vec![e; n])
            }
            PerState::Each(list) if list.len() != n => {
                self.errors.push(AttackError::WrongStateCount {
                    profile: self.profile.to_string(),
                    component: self.component,
                    kind: self.kind,
                    got: list.len(),
                    n,
                });
                None
            }
            PerState::Each(list) => {
                let compiled: Vec<Option<Expr>> = list
                    .iter()
                    .enumerate()
                    .map(|(i, t)| self.expr(format!("{name}[{i}]"), t, Channel::Sensor, window))
                    .collect();
                compiled.into_iter().collect()
            }
        }
    }

    /// Checks a window; true when it is valid.
    fn window(&mut self, key: &str, w: &Option<Window>) -> bool {
        let Some(w) = w else { return true };
        if !w.start.is_finite() || w.end.is_some_and(|e| !(e.is_finite() && e > w.start)) {
            let end = w
                .end
                .map(|e| format!(", end = {}", Num(e)))
                .unwrap_or_default();
            self.invalid(format!(
                "{key} = {{ start = {}{end} }}: start finite, end finite and > start",
                Num(w.start)
            ));
            return false;
        }
        true
    }

    /// The random stream of this component: the scenario seed mixed with its position.
    fn rng(&self, seed: u64) -> SplitMix64 {
        let mut mix =
            SplitMix64::new(seed ^ (self.component as u64 + 1).wrapping_mul(0xA076_1D64_78BD_642F));
        SplitMix64::new(mix.next_u64())
    }
}

/// Compiles one component; `None` when `at` collected an error.
fn compile_component(at: &mut At<'_>, c: &AttackComponent) -> Option<Component> {
    let ctx = *at.ctx;
    match c {
        AttackComponent::SensorScale { a, window } => {
            let ok = at.window("window", window);
            let a = at.list("a", a, window)?;
            ok.then_some(Component::SensorScale { a, window: *window })
        }
        AttackComponent::SensorBias { b, window } => {
            let ok = at.window("window", window);
            let b = at.list("b", b, window)?;
            ok.then_some(Component::SensorBias { b, window: *window })
        }
        AttackComponent::RandomScale {
            lo,
            hi,
            period,
            window,
        } => {
            let mut ok = at.window("window", window);
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                at.invalid(format!(
                    "lo = {}, hi = {}: finite with lo ≤ hi",
                    Num(*lo),
                    Num(*hi)
                ));
                ok = false;
            }
            let hold = match period {
                None => 1,
                Some(p) if p.is_finite() && *p > 0.0 => ((p / ctx.dt).round() as u64).max(1),
                Some(p) => {
                    at.invalid(format!("period = {}: a finite number > 0", Num(*p)));
                    return None;
                }
            };
            ok.then(|| Component::RandomScale {
                lo: *lo,
                hi: *hi,
                hold,
                window: *window,
                rng: at.rng(ctx.seed),
                a: [0.0; MAX_ORDER],
                age: None,
            })
        }
        AttackComponent::Replay { record, play } => {
            let ok = at.window("record", &Some(*record)) & at.window("play", &Some(*play));
            if !ok {
                return None;
            }
            let Some(end) = record.end else {
                at.invalid("record needs an end (what is recorded is replayed later)");
                return None;
            };
            if play.start < end {
                at.invalid(format!(
                    "play.start = {} is before record.end = {}: play after recording",
                    Num(play.start),
                    Num(end)
                ));
                return None;
            }
            let frames = ((end - record.start) / ctx.dt).ceil() + 1.0;
            if frames > MAX_REPLAY_FRAMES as f64 {
                at.invalid(format!(
                    "record window of {} s is {} frames at dt = {}: at most {MAX_REPLAY_FRAMES}",
                    Sig(end - record.start),
                    Sig(frames),
                    Num(ctx.dt)
                ));
                return None;
            }
            Some(Component::Replay {
                record: *record,
                play: *play,
                log: FrameLog::new(ctx.n, frames as usize),
                played: 0,
            })
        }
        AttackComponent::Delay {
            steps,
            channel,
            window,
        } => {
            let ok = at.window("window", window);
            if *steps == 0 || *steps > MAX_DELAY_STEPS {
                at.invalid(format!(
                    "steps = {steps}: an integer in 1..={MAX_DELAY_STEPS}"
                ));
                return None;
            }
            let width = match channel {
                cpsloop_common::profile::DelayChannel::Sensor => ctx.n,
                cpsloop_common::profile::DelayChannel::Command => 1,
            };
            ok.then(|| Component::Delay {
                steps: *steps as usize,
                channel: *channel,
                window: *window,
                ring: FrameRing::new(width, *steps as usize + 1),
                newest_step: None,
            })
        }
        AttackComponent::Dos {
            probability,
            window,
        } => {
            let mut ok = at.window("window", window);
            if !(0.0..=1.0).contains(probability) {
                at.invalid(format!(
                    "probability = {}: a number in [0, 1]",
                    Num(*probability)
                ));
                ok = false;
            }
            ok.then(|| Component::Dos {
                probability: *probability,
                window: *window,
                rng: at.rng(ctx.seed),
                drop_now: false,
            })
        }
        AttackComponent::ActuatorInject { rho, window } => {
            let ok = at.window("window", window);
            let rho = at.expr("rho".into(), rho, Channel::Actuator, window)?;
            ok.then(|| Component::ActuatorInject {
                rho: Box::new(rho),
                window: *window,
            })
        }
    }
}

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
