//! The compiler of one profile component: checks its windows and parameters, compiles its
//! expressions (probing them for non-finite values), allocates its buffers and seeds its
//! random stream, collecting every error instead of stopping at the first.

use cpsloop_common::error::{Num, Sig};
use cpsloop_common::expr::Expr;
use cpsloop_common::profile::{AttackComponent, DelayChannel, PerState, Window};
use cpsloop_common::rng::SplitMix64;
use cpsloop_common::MAX_ORDER;

use super::{vars_for, Channel, CompileContext, MAX_DELAY_STEPS, MAX_REPLAY_FRAMES, VARS, X_SLOT};
use crate::check::first_non_finite;
use crate::component::Component;
use crate::error::AttackError;
use crate::ring::{FrameLog, FrameRing};

/// Compiler of one component (carries what every error message names, and collects every
/// error instead of stopping at the first).
pub(super) struct At<'a> {
    pub(super) profile: &'a str,
    pub(super) component: usize,
    pub(super) kind: &'static str,
    pub(super) ctx: &'a CompileContext,
    pub(super) errors: Vec<AttackError>,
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
pub(super) fn compile_component(at: &mut At<'_>, c: &AttackComponent) -> Option<Component> {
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
        } => random_scale(at, lo, hi, period, window),
        AttackComponent::Replay { record, play } => replay(at, record, play),
        AttackComponent::Delay {
            steps,
            channel,
            window,
        } => delay(at, steps, channel, window),
        AttackComponent::Dos {
            probability,
            window,
        } => dos(at, probability, window),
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

/// A random scale: lo ≤ hi, a positive period (held for whole steps), a seeded stream.
fn random_scale(
    at: &mut At<'_>,
    lo: &f64,
    hi: &f64,
    period: &Option<f64>,
    window: &Option<Window>,
) -> Option<Component> {
    let ctx = *at.ctx;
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

/// A replay: a record window with an end, played after it, its log allocated.
fn replay(at: &mut At<'_>, record: &Window, play: &Window) -> Option<Component> {
    let ctx = *at.ctx;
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

/// A delay of 1..=[`MAX_DELAY_STEPS`] steps on one channel, its ring allocated.
fn delay(
    at: &mut At<'_>,
    steps: &u64,
    channel: &DelayChannel,
    window: &Option<Window>,
) -> Option<Component> {
    let ctx = *at.ctx;
    let ok = at.window("window", window);
    if *steps == 0 || *steps > MAX_DELAY_STEPS {
        at.invalid(format!(
            "steps = {steps}: an integer in 1..={MAX_DELAY_STEPS}"
        ));
        return None;
    }
    let width = match channel {
        DelayChannel::Sensor => ctx.n,
        DelayChannel::Command => 1,
    };
    ok.then(|| Component::Delay {
        steps: *steps as usize,
        channel: *channel,
        window: *window,
        ring: FrameRing::new(width, *steps as usize + 1),
        newest_step: None,
    })
}

/// Denial of service: a probability in [0, 1], a seeded stream.
fn dos(at: &mut At<'_>, probability: &f64, window: &Option<Window>) -> Option<Component> {
    let ctx = *at.ctx;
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
