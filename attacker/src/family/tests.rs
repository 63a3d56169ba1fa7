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
