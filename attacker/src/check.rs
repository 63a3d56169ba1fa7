//! Assumption 1 of the paper: every sensor scale 1 + a_i stays > 0. Checked by sampling (the
//! expressions are arbitrary): t on a grid over [0, T] and a few probe states in [−2, 2]ⁿ.

use cpsloop_common::MAX_ORDER;

use crate::component::Component;
use crate::error::AttackError;
use crate::profile::{CompiledProfile, X_SLOT};

/// Probe values of the states (alternated between neighbouring states).
const PROBES: [f64; 6] = [0.0, 1.0, -1.0, 2.0, -2.0, 0.5];

/// Samples every 10 ms (at most 100000 points) over [0, horizon].
pub fn check_assumption1(p: &CompiledProfile) -> Result<(), AttackError> {
    let ctx = &p.context;
    let n = ctx.n;
    let points = ((ctx.horizon / 0.01).ceil() as usize).clamp(1, 100_000);
    let mut values = [0.0; 3 + MAX_ORDER];
    let fail = |state: usize, t: f64, value: f64| AttackError::OutsideAssumption1 {
        profile: p.name.clone(),
        state,
        t,
        value,
    };
    for c in &p.components {
        match c {
            Component::RandomScale { lo, window, .. } if 1.0 + lo <= 0.0 => {
                return Err(fail(1, window.map_or(0.0, |w| w.start), 1.0 + lo));
            }
            Component::SensorScale { a, window } => {
                for j in 0..=points {
                    let t = ctx.horizon * j as f64 / points as f64;
                    if window.is_some_and(|w| !w.contains(t)) {
                        continue;
                    }
                    values[0] = t;
                    values[1] = (t / ctx.dt).round();
                    for pi in 0..PROBES.len() {
                        for (i, slot) in values[X_SLOT..X_SLOT + n].iter_mut().enumerate() {
                            *slot = PROBES[(pi + i) % PROBES.len()];
                        }
                        for (i, e) in a.iter().enumerate() {
                            let s = 1.0 + e.eval(&values);
                            if s.is_finite() && s <= 0.0 {
                                return Err(fail(i + 1, t, s));
                            }
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}
