//! A profile compiled for a plant of order n: expressions parsed once, windows resolved.

use cpsloop_common::expr::Expr;
use cpsloop_common::profile::{AttackComponent, AttackProfileSpec, Window};
use cpsloop_common::MAX_ORDER;

use crate::error::AttackError;

/// Value table of attack expressions: `t, step, v, x1..x8` (slots 0, 1, 2, 3..).
pub const VARS: [&str; 3 + MAX_ORDER] = [
    "t", "step", "v", "x1", "x2", "x3", "x4", "x5", "x6", "x7", "x8",
];
const X_SLOT: usize = 3;

/// One compiled component.
#[derive(Debug, Clone)]
pub enum Component {
    /// x̌_i = (1 + a_i) x_i (Assumption 1).
    SensorScale {
        a: Vec<Expr>,
        window: Option<Window>,
    },
    /// x̌_i += b_i.
    SensorBias {
        b: Vec<Expr>,
        window: Option<Window>,
    },
    /// ϱ_u += rho.
    ActuatorInject {
        rho: Box<Expr>,
        window: Option<Window>,
    },
}

/// A validated, compiled profile.
#[derive(Debug, Clone)]
pub struct CompiledProfile {
    pub name: String,
    pub outside_assumption1: bool,
    pub components: Vec<Component>,
}

fn vars_for(n: usize) -> &'static [&'static str] {
    &VARS[..X_SLOT + n]
}

fn compile_list(
    spec: &AttackProfileSpec,
    idx: usize,
    kind: &'static str,
    texts: &[String],
    n: usize,
) -> Result<Vec<Expr>, AttackError> {
    if texts.len() != n {
        return Err(AttackError::WrongStateCount {
            profile: spec.name.clone(),
            component: idx,
            kind,
            got: texts.len(),
            n,
        });
    }
    texts
        .iter()
        .map(|t| {
            Expr::compile(t, vars_for(n)).map_err(|source| AttackError::Expression {
                profile: spec.name.clone(),
                component: idx,
                kind,
                source,
            })
        })
        .collect()
}

impl CompiledProfile {
    /// Compiles `spec` for order n; checks Assumption 1 over [0, horizon] unless the profile
    /// declares itself outside it.
    pub fn compile(spec: &AttackProfileSpec, n: usize, horizon: f64) -> Result<Self, AttackError> {
        let mut components = Vec::with_capacity(spec.components.len());
        for (idx, c) in spec.components.iter().enumerate() {
            components.push(match c {
                AttackComponent::SensorScale { a, window } => Component::SensorScale {
                    a: compile_list(spec, idx, "sensor_scale", a, n)?,
                    window: *window,
                },
                AttackComponent::SensorBias { b, window } => Component::SensorBias {
                    b: compile_list(spec, idx, "sensor_bias", b, n)?,
                    window: *window,
                },
                AttackComponent::ActuatorInject { rho, window } => Component::ActuatorInject {
                    rho: Box::new(Expr::compile(rho, vars_for(n)).map_err(|source| {
                        AttackError::Expression {
                            profile: spec.name.clone(),
                            component: idx,
                            kind: "actuator_inject",
                            source,
                        }
                    })?),
                    window: *window,
                },
            });
        }
        let p = Self {
            name: spec.name.clone(),
            outside_assumption1: spec.outside_assumption1,
            components,
        };
        if !p.outside_assumption1 {
            p.check_assumption1(n, horizon)?;
        }
        Ok(p)
    }

    /// Samples 1 + a_i(t, x) on a grid of t in [0, horizon] (every 10 ms, at most 100000
    /// points) and a few states in [−2, 2]ⁿ: every scale must stay > 0.
    fn check_assumption1(&self, n: usize, horizon: f64) -> Result<(), AttackError> {
        let points = ((horizon / 0.01).ceil() as usize).clamp(1, 100_000);
        let probes = [0.0, 1.0, -1.0, 2.0, -2.0, 0.5];
        let mut values = [0.0; 3 + MAX_ORDER];
        for c in &self.components {
            let Component::SensorScale { a, window } = c else {
                continue;
            };
            for j in 0..=points {
                let t = horizon * j as f64 / points as f64;
                if window.is_some_and(|w| !w.contains(t)) {
                    continue;
                }
                values[0] = t;
                for (pi, probe) in probes.iter().enumerate() {
                    for (i, slot) in values[X_SLOT..X_SLOT + n].iter_mut().enumerate() {
                        *slot = if i % 2 == 0 {
                            *probe
                        } else {
                            probes[(pi + 1) % probes.len()]
                        };
                    }
                    for (i, e) in a.iter().enumerate() {
                        let s = 1.0 + e.eval(&values);
                        if s.is_finite() && s <= 0.0 {
                            return Err(AttackError::OutsideAssumption1 {
                                profile: self.name.clone(),
                                state: i + 1,
                                t,
                                value: s,
                            });
                        }
                    }
                }
            }
        }
        Ok(())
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
