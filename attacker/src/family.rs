//! Attack families: one kind of attack at a chosen magnitude m (and frequency ω where the
//! family has one), generated as an ordinary profile. Every family at m = 0 is the empty
//! profile (no attack). Pure: no I/O, the numbers written into the expressions are exactly the
//! ones given.

use cpsloop_common::profile::{AttackComponent, AttackProfileSpec, PerState, Window};

/// Why a family could not be generated at a point.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum FamilyError {
    #[error("unknown attack family `{0}`; known: {1}")]
    Unknown(String, String),
    #[error("family `{family}`: magnitude m = {m}: {allowed}")]
    Magnitude {
        family: &'static str,
        m: f64,
        allowed: &'static str,
    },
    #[error("family `{family}`: frequency ω = {omega}: a finite number > 0")]
    Frequency { family: &'static str, omega: f64 },
    #[error("family `{family}` has no frequency (ω = {omega} given)")]
    NoFrequency { family: &'static str, omega: f64 },
    #[error("family `{family}`: {what} = {value}: a finite number > 0")]
    Context {
        family: &'static str,
        what: &'static str,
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
    Magnitude,
    Frequency,
}

/// One attack family.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Family {
    SensorGain,
    SensorFast,
    ActuatorInject,
    ActuatorState,
    ActuatorGain,
    Bias,
    Replay,
    Dos,
}

/// A point of a family: magnitude m and, for families with a frequency, ω in rad/s.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Point {
    pub m: f64,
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
mod tests {
    use super::*;
    use crate::{Attacker, CompileContext, CompiledProfile};

    const CTX: FamilyContext = FamilyContext {
        horizon: 40.0,
        dt: 1e-3,
        actuator_slope: 0.5,
    };

    fn at(m: f64, omega: Option<f64>) -> Point {
        Point { m, omega }
    }

    fn compile(spec: &AttackProfileSpec) -> CompiledProfile {
        let ctx = CompileContext {
            n: 2,
            dt: 1e-3,
            horizon: 40.0,
            seed: 1,
        };
        CompiledProfile::compile(spec, &ctx).unwrap_or_else(|e| panic!("{}: {e}", spec.name))
    }

    /// x̌ and (v, ϱ_u) at step k of a fresh attacker fed x and command v.
    fn apply(spec: &AttackProfileSpec, k: u64, x: [f64; 2], v: f64) -> ([f64; 2], f64, f64) {
        let mut a = Attacker::new(compile(spec), 2);
        let mut last = ([0.0; 2], 0.0, 0.0);
        for j in 0..=k {
            let xa = a.on_sensor(j, j as f64 * 1e-3, &x);
            let out = a.on_command(v);
            last = ([xa[0], xa[1]], out.v, out.rho_u);
        }
        last
    }

    #[test]
    fn every_family_at_zero_is_no_attack_and_every_default_point_compiles() {
        for f in Family::ALL {
            let zero = f.profile(at(0.0, None), &CTX).unwrap();
            assert!(zero.components.is_empty(), "{}", f.name());
            assert_eq!(apply(&zero, 3, [0.3, -0.2], 1.5), ([0.3, -0.2], 1.5, 0.0));
            for m in f.default_magnitudes() {
                for w in f.default_omegas(CTX.dt) {
                    compile(&f.profile(at(m, Some(w)), &CTX).unwrap());
                }
                if f.default_omega().is_none() {
                    compile(&f.profile(at(m, None), &CTX).unwrap());
                }
            }
            assert_eq!(Family::parse(f.name()), Ok(f));
        }
    }

    #[test]
    fn generated_components_have_the_stated_expressions() {
        let p = Family::SensorGain.profile(at(0.9, None), &CTX).unwrap();
        assert_eq!(p.name, "sensor-gain-m0.9-w1");
        assert_eq!(
            p.components,
            vec![AttackComponent::SensorScale {
                a: PerState::All("-0.9*(1 + cos(1*t))/2".into()),
                window: None
            }]
        );
        // At t = 0 the gain is 1 − m.
        let (xa, _, _) = apply(&p, 0, [1.0, -2.0], 0.0);
        assert!((xa[0] - 0.1).abs() < 1e-12 && (xa[1] + 0.2).abs() < 1e-12);

        let p = Family::SensorFast
            .profile(at(0.5, Some(628.3)), &CTX)
            .unwrap();
        assert!(
            matches!(&p.components[..], [AttackComponent::SensorScale { a: PerState::All(a), .. }] if a == "0.5*sin(628.3*t)")
        );

        let p = Family::ActuatorInject.profile(at(2.0, None), &CTX).unwrap();
        assert!(
            matches!(&p.components[..], [AttackComponent::ActuatorInject { rho, window: None }] if rho == "2*sin(3*t)")
        );

        let p = Family::ActuatorState.profile(at(1.0, None), &CTX).unwrap();
        assert!(
            matches!(&p.components[..], [AttackComponent::ActuatorInject { rho, .. }] if rho == "1*cos(1*t)*x1*sin(x2)")
        );

        // ϱ_u = −m·φ·v: with φ = 0.5 and m = 2, φv + ϱ_u = −φv (reversed).
        let p = Family::ActuatorGain.profile(at(2.0, None), &CTX).unwrap();
        assert!(p.description.ends_with("(outside the paper's model)"));
        let (_, v, rho) = apply(&p, 2, [0.1, 0.1], 3.0);
        assert_eq!((v, rho), (3.0, -3.0));

        let p = Family::Bias.profile(at(0.1, None), &CTX).unwrap();
        let (xa, _, _) = apply(&p, 1, [0.5, 0.0], 0.0);
        assert_eq!(xa, [0.6, 0.1]);

        let p = Family::Replay.profile(at(0.5, None), &CTX).unwrap();
        assert_eq!(
            p.components,
            vec![AttackComponent::Replay {
                record: Window {
                    start: 5.0,
                    end: Some(9.0)
                },
                play: Window {
                    start: 24.5,
                    end: None
                },
            }]
        );

        // Whole-run replay on any horizon: play starts exactly where the recording ends.
        for horizon in [4.0, 40.0, 7.3] {
            let ctx = FamilyContext { horizon, ..CTX };
            let p = Family::Replay.profile(at(1.0, None), &ctx).unwrap();
            CompiledProfile::compile(
                &p,
                &CompileContext {
                    n: 2,
                    dt: 1e-3,
                    horizon,
                    seed: 1,
                },
            )
            .unwrap();
        }

        let p = Family::Dos.profile(at(1.0, None), &CTX).unwrap();
        let mut a = Attacker::new(compile(&p), 2);
        a.on_sensor(0, 0.0, &[0.0, 0.0]);
        assert!(a.on_command(1.0).dropped);
    }

    #[test]
    fn the_fast_sweep_reaches_ten_samples_per_period() {
        let w = Family::SensorFast.default_omegas(1e-3);
        assert_eq!(w, vec![1.0, 10.0, 30.0, 100.0, 300.0, 628.3]);
        assert_eq!(Family::SensorFast.axis(), Axis::Frequency);
        assert!(Family::Bias.default_omegas(1e-3).is_empty());
    }

    #[test]
    fn bad_points_name_the_family_the_value_and_the_range() {
        let e = Family::SensorGain.profile(at(1.0, None), &CTX).unwrap_err();
        assert_eq!(
            e.to_string(),
            "family `sensor-gain`: magnitude m = 1: a number in [0, 1) (Assumption 1: the gain stays > 0)"
        );
        let e = Family::Dos.profile(at(1.5, None), &CTX).unwrap_err();
        assert!(e.to_string().contains("[0, 1]"), "{e}");
        let e = Family::Bias.profile(at(-0.1, None), &CTX).unwrap_err();
        assert!(e.to_string().contains("≥ 0"), "{e}");
        let e = Family::Bias.profile(at(0.1, Some(2.0)), &CTX).unwrap_err();
        assert_eq!(
            e.to_string(),
            "family `bias` has no frequency (ω = 2 given)"
        );
        let e = Family::ActuatorInject
            .profile(at(1.0, Some(f64::NAN)), &CTX)
            .unwrap_err();
        assert!(e.to_string().contains("ω = NaN"), "{e}");
        let e = Family::parse("gain").unwrap_err();
        assert!(e.to_string().contains("sensor-gain, sensor-fast"), "{e}");
    }
}
