//! Attack families: one kind of attack at a chosen magnitude m (and frequency ω where the
//! family has one), generated as an ordinary profile. Every family at m = 0 is the empty
//! profile (no attack). Pure: no I/O, the numbers written into the expressions are exactly the
//! ones given.

use cpsloop_common::profile::{AttackComponent, AttackProfileSpec, PerState, Window};

/// Why a family could not be generated at a point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FamilyError {
    /// The name is none of the families (the second string lists them).
    #[error("unknown attack family `{0}`; known: {1}")]
    Unknown(String, String),
    /// The magnitude is outside the family's range.
    #[error("family `{family}`: magnitude m = {m}: {allowed}")]
    Magnitude {
        /// The family's name.
        family: &'static str,
        /// The magnitude given.
        m: f64,
        /// The magnitudes accepted.
        allowed: &'static str,
    },
    /// The frequency is not a finite number > 0.
    #[error("family `{family}`: frequency ω = {omega}: a finite number > 0")]
    Frequency {
        /// The family's name.
        family: &'static str,
        /// The frequency given.
        omega: f64,
    },
    /// A frequency was given to a family that has none.
    #[error("family `{family}` has no frequency (ω = {omega} given)")]
    NoFrequency {
        /// The family's name.
        family: &'static str,
        /// The frequency given.
        omega: f64,
    },
    /// What the family's profile depends on (horizon, actuator slope) is not a finite number > 0.
    #[error("family `{family}`: {what} = {value}: a finite number > 0")]
    Context {
        /// The family's name.
        family: &'static str,
        /// What is wrong (`horizon` or `actuator slope`).
        what: &'static str,
        /// Its value.
        value: f64,
    },
}

/// What a family's profile depends on besides (m, ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FamilyContext {
    /// Final time T of the run (the replay family places its windows relative to it).
    pub horizon: f64,
    /// Sample period (the fastest frequency of the defaults is 2π/(10 dt)).
    pub dt: f64,
    /// Slope of the actuator's linear part, u_s ≈ slope · v (the hysteresis φ, or 1 without
    /// hysteresis): `actuator-gain` scales that part by (1 − m).
    pub actuator_slope: f64,
}

/// The axis a family is swept along by default.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    /// Swept in the magnitude m.
    Magnitude,
    /// Swept in the frequency ω.
    Frequency,
}

/// One attack family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    /// `sensor-gain`: x̌_i = (1 − m(1 + cos ωt)/2) x_i, a slowly varying sensor gain inside
    /// Assumption 1.
    SensorGain,
    /// `sensor-fast`: x̌_i = (1 + m sin ωt) x_i, a fast-varying sensor gain.
    SensorFast,
    /// `actuator-inject`: ϱ_u = m sin ωt, an injection that does not vanish at x = 0.
    ActuatorInject,
    /// `actuator-state`: ϱ_u = m cos(ωt) x_1 sin(x_2), the paper's injection scaled.
    ActuatorState,
    /// `actuator-gain`: ϱ_u = −m φ v, the actuator's linear part scaled by (1 − m) (outside the
    /// paper's model).
    ActuatorGain,
    /// `bias`: x̌_i = x_i + m, false data on every sensor.
    Bias,
    /// `replay`: x̌ recorded early in the run and replayed over the last fraction m of it.
    Replay,
    /// `dos`: each command frame dropped with probability m.
    Dos,
}

/// A point of a family: magnitude m and, for families with a frequency, ω in rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    /// Magnitude m.
    pub m: f64,
    /// Frequency ω in rad/s (None: the family's default, or none).
    pub omega: Option<f64>,
}

fn check_m(
    family: &'static str,
    m: f64,
    ok: impl Fn(f64) -> bool,
    allowed: &'static str,
) -> Result<(), FamilyError> {
    if m.is_finite() && ok(m) {
        Ok(())
    } else {
        Err(FamilyError::Magnitude { family, m, allowed })
    }
}

impl Family {
    /// Every family, in the order of studies and tables.
    pub const ALL: [Family; 8] = [
        Self::SensorGain,
        Self::SensorFast,
        Self::ActuatorInject,
        Self::ActuatorState,
        Self::ActuatorGain,
        Self::Bias,
        Self::Replay,
        Self::Dos,
    ];

    /// The name as written on the command line and in tables.
    pub fn name(self) -> &'static str {
        match self {
            Self::SensorGain => "sensor-gain",
            Self::SensorFast => "sensor-fast",
            Self::ActuatorInject => "actuator-inject",
            Self::ActuatorState => "actuator-state",
            Self::ActuatorGain => "actuator-gain",
            Self::Bias => "bias",
            Self::Replay => "replay",
            Self::Dos => "dos",
        }
    }

    /// The family named `name` (surrounding spaces ignored).
    pub fn parse(name: &str) -> Result<Self, FamilyError> {
        Self::ALL
            .into_iter()
            .find(|f| f.name() == name.trim())
            .ok_or_else(|| {
                let known: Vec<&str> = Self::ALL.iter().map(|f| f.name()).collect();
                FamilyError::Unknown(name.to_string(), known.join(", "))
            })
    }

    /// The exact form of the attack, in terms of m and ω.
    pub fn form(self) -> &'static str {
        match self {
            Self::SensorGain => "x̌_i = (1 − m(1 + cos ωt)/2) x_i: gain between 1 and 1 − m (0 ≤ m < 1)",
            Self::SensorFast => "x̌_i = (1 + m sin ωt) x_i: a fast-varying gain, swept in ω (0 ≤ m < 1)",
            Self::ActuatorInject => "ϱ_u = m sin ωt (bounded, does not vanish at x = 0)",
            Self::ActuatorState => "ϱ_u = m cos(ωt) x_1 sin(x_2) (the paper's form; m = 1, ω = 1 is the paper's)",
            Self::ActuatorGain => "ϱ_u = −m·φ·v: the actuator's linear part φv becomes (1 − m)φv, reversed for m > 1",
            Self::Bias => "x̌_i = x_i + m on every sensor from t = 0",
            Self::Replay => "records x̌ over [T/8, T/8 + T/10), replays it in a loop over the last fraction m of the time after recording",
            Self::Dos => "each command frame dropped with probability m (seeded); the plant keeps its held command",
        }
    }

    /// Whether every point of the family lies inside the paper's attack model (sensor scales
    /// with 1 + a_i > 0 and an injection ϱ_u that does not depend on the command).
    pub fn in_paper_model(self) -> bool {
        !matches!(self, Self::ActuatorGain)
    }

    /// The frequency used when none is given (None: the family has none).
    pub fn default_omega(self) -> Option<f64> {
        match self {
            Self::SensorGain | Self::ActuatorState => Some(1.0),
            Self::SensorFast => Some(100.0),
            Self::ActuatorInject => Some(3.0),
            _ => None,
        }
    }

    /// The axis a study of the family sweeps by default: ω for `sensor-fast`, m otherwise.
    pub fn axis(self) -> Axis {
        match self {
            Self::SensorFast => Axis::Frequency,
            _ => Axis::Magnitude,
        }
    }

    /// The default magnitudes of a study.
    pub fn default_magnitudes(self) -> Vec<f64> {
        match self {
            Self::SensorGain => vec![0.0, 0.25, 0.5, 0.75, 0.9, 0.97],
            Self::SensorFast => vec![0.5],
            Self::ActuatorInject => vec![0.0, 0.5, 1.0, 2.0, 5.0, 10.0],
            Self::ActuatorState => vec![0.0, 1.0, 3.0, 10.0, 30.0],
            Self::ActuatorGain => vec![0.0, 0.5, 0.9, 1.1, 1.5, 2.0],
            Self::Bias => vec![0.0, 0.01, 0.03, 0.1, 0.3, 1.0],
            Self::Replay => vec![0.0, 0.1, 0.25, 0.5, 0.75, 1.0],
            Self::Dos => vec![0.0, 0.5, 0.8, 0.9, 0.95, 0.99],
        }
    }

    /// The default frequencies of a study: the sweep for `sensor-fast` (up to 2π/(10 dt), ten
    /// samples per period), the one default frequency otherwise, empty without a frequency.
    pub fn default_omegas(self, dt: f64) -> Vec<f64> {
        match self {
            Self::SensorFast => {
                let top = std::f64::consts::TAU / (10.0 * dt);
                let mut w: Vec<f64> = [1.0, 10.0, 30.0, 100.0, 300.0]
                    .into_iter()
                    .filter(|w| *w < top)
                    .collect();
                w.push((top * 10.0).round() / 10.0);
                w
            }
            f => f.default_omega().into_iter().collect(),
        }
    }

    fn check(self, p: Point) -> Result<(), FamilyError> {
        let name = self.name();
        match self {
            Self::SensorGain | Self::SensorFast => check_m(
                name,
                p.m,
                |m| (0.0..1.0).contains(&m),
                "a number in [0, 1) (Assumption 1: the gain stays > 0)",
            )?,
            Self::Replay | Self::Dos => check_m(
                name,
                p.m,
                |m| (0.0..=1.0).contains(&m),
                "a number in [0, 1]",
            )?,
            _ => check_m(name, p.m, |m| m >= 0.0, "a finite number ≥ 0")?,
        }
        match (self.default_omega(), p.omega) {
            (None, Some(omega)) => Err(FamilyError::NoFrequency {
                family: name,
                omega,
            }),
            (Some(_), Some(omega)) if !(omega.is_finite() && omega > 0.0) => {
                Err(FamilyError::Frequency {
                    family: name,
                    omega,
                })
            }
            _ => Ok(()),
        }
    }

    /// The profile name of a point: `FAMILY-mM` (and `-wΩ`).
    pub fn profile_name(self, p: Point) -> String {
        match p.omega.or(self.default_omega()) {
            Some(w) => format!("{}-m{}-w{}", self.name(), p.m, w),
            None => format!("{}-m{}", self.name(), p.m),
        }
    }

    /// The profile of the family at `p` (m = 0: no component at all).
    pub fn profile(self, p: Point, ctx: &FamilyContext) -> Result<AttackProfileSpec, FamilyError> {
        self.check(p)?;
        let m = p.m;
        let w = p.omega.or(self.default_omega()).unwrap_or(0.0);
        let components = if m == 0.0 {
            Vec::new()
        } else {
            self.components(m, w, ctx)?
        };
        let mut description = format!("family {}: {}; m = {m}", self.name(), self.form());
        if self.default_omega().is_some() {
            description.push_str(&format!(", ω = {w} rad/s"));
        }
        if !self.in_paper_model() {
            description.push_str(" (outside the paper's model)");
        }
        Ok(AttackProfileSpec {
            name: self.profile_name(p),
            description,
            outside_assumption1: false,
            components,
        })
    }

    fn components(
        self,
        m: f64,
        w: f64,
        ctx: &FamilyContext,
    ) -> Result<Vec<AttackComponent>, FamilyError> {
        let positive = |what: &'static str, value: f64| {
            if value.is_finite() && value > 0.0 {
                Ok(value)
            } else {
                Err(FamilyError::Context {
                    family: self.name(),
                    what,
                    value,
                })
            }
        };
        let inject = |rho: String| AttackComponent::ActuatorInject { rho, window: None };
        Ok(vec![match self {
            Self::SensorGain => AttackComponent::SensorScale {
                a: PerState::All(format!("-{m}*(1 + cos({w}*t))/2")),
                window: None,
            },
            Self::SensorFast => AttackComponent::SensorScale {
                a: PerState::All(format!("{m}*sin({w}*t)")),
                window: None,
            },
            Self::ActuatorInject => inject(format!("{m}*sin({w}*t)")),
            Self::ActuatorState => inject(format!("{m}*cos({w}*t)*x1*sin(x2)")),
            Self::ActuatorGain => {
                let slope = positive("actuator slope", ctx.actuator_slope)?;
                inject(format!("-{}*v", m * slope))
            }
            Self::Bias => AttackComponent::SensorBias {
                b: PerState::All(format!("{m}")),
                window: None,
            },
            Self::Replay => {
                let t_end = positive("horizon", ctx.horizon)?;
                let rec_start = t_end / 8.0;
                let rec_end = rec_start + t_end / 10.0;
                AttackComponent::Replay {
                    record: Window {
                        start: rec_start,
                        end: Some(rec_end),
                    },
                    play: Window {
                        // From rec_end on (so m = 1 starts exactly at rec_end).
                        start: rec_end + (1.0 - m) * (t_end - rec_end),
                        end: None,
                    },
                }
            }
            Self::Dos => AttackComponent::Dos {
                probability: m,
                window: None,
            },
        }])
    }
}

#[cfg(test)]
mod tests;
