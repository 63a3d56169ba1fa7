//! Checks by sampling (the expressions are arbitrary), at t on a grid over [0, T] and a few
//! probe states in [−2, 2]ⁿ: every expression is finite there, and Assumption 1 of the paper
//! holds (every sensor scale 1 + a_i stays > 0).

use cpsloop_common::expr::probe::{probe_state, probe_times, PROBE_VALUES};
use cpsloop_common::expr::Expr;
use cpsloop_common::profile::Window;
use cpsloop_common::MAX_ORDER;

use crate::component::Component;
use crate::error::{AttackError, ProbePoint};
use crate::profile::{Channel, CompileContext, CompiledProfile, X_SLOT};

/// Most probe times per expression (every 10 ms over [0, T], thinned beyond).
const MAX_POINTS: usize = 100_000;

/// The value table at probe state `p` and time t (v probed too on the actuator channel).
fn probe_values(ctx: &CompileContext, p: usize, t: f64, channel: Channel) -> [f64; 3 + MAX_ORDER] {
    let n = ctx.n;
    let state = probe_state(p, n);
    let mut values = [0.0; 3 + MAX_ORDER];
    values[0] = t;
    values[1] = (t / ctx.dt).round();
    if channel == Channel::Actuator {
        values[2] = state[n];
    }
    values[X_SLOT..X_SLOT + n].copy_from_slice(&state[..n]);
    values
}

/// The first probe point inside `window` at which `e` is NaN or ±inf.
pub(crate) fn first_non_finite(
    e: &Expr,
    channel: Channel,
    window: &Option<Window>,
    ctx: &CompileContext,
) -> Option<ProbePoint> {
    let n = ctx.n;
    for t in probe_times(ctx.horizon, MAX_POINTS) {
        if window.is_some_and(|w| !w.contains(t)) {
            continue;
        }
        for p in 0..PROBE_VALUES.len() {
            let values = probe_values(ctx, p, t, channel);
            let value = e.eval(&values);
            if !value.is_finite() {
                return Some(ProbePoint {
                    t,
                    x: values[X_SLOT..X_SLOT + n].to_vec(),
                    v: (channel == Channel::Actuator).then_some(values[2]),
                    value,
                });
            }
        }
    }
    None
}

/// Assumption 1: reports the first point where 1 + a_i ≤ 0 for every state i that has one.
pub fn check_assumption1(p: &CompiledProfile) -> Result<(), AttackError> {
    let ctx = &p.context;
    let fail = |state: usize, t: f64, value: f64| AttackError::OutsideAssumption1 {
        profile: p.name.clone(),
        state,
        t,
        value,
    };
    let mut errors = Vec::new();
    let mut failed = [false; MAX_ORDER];
    for c in &p.components {
        match c {
            Component::RandomScale { lo, window, .. } if 1.0 + lo <= 0.0 && !failed[0] => {
                errors.push(fail(1, window.map_or(0.0, |w| w.start), 1.0 + lo));
                failed[0] = true;
            }
            Component::SensorScale { a, window } => {
                for (i, e) in a.iter().enumerate() {
                    if failed[i] {
                        continue;
                    }
                    'probe: for t in probe_times(ctx.horizon, MAX_POINTS) {
                        if window.is_some_and(|w| !w.contains(t)) {
                            continue;
                        }
                        for pi in 0..PROBE_VALUES.len() {
                            let s = 1.0 + e.eval(&probe_values(ctx, pi, t, Channel::Sensor));
                            if s.is_finite() && s <= 0.0 {
                                errors.push(fail(i + 1, t, s));
                                failed[i] = true;
                                break 'probe;
                            }
                        }
                    }
                }
            }
            _ => {}
        }
    }
    match AttackError::collect(&p.name, errors) {
        Some(e) => Err(e),
        None => Ok(()),
    }
}
