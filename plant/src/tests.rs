use super::*;
use cpsloop_common::scenario::{
    DisturbanceSpec, HysteresisSpec, PlantModelSpec, Scenario, SwitchingSpec,
};

fn paper_spec() -> PlantSpec {
    Scenario::default_scenario().plant
}

fn strings(v: &[&str]) -> Vec<String> {
    v.iter().map(|s| s.to_string()).collect()
}

#[test]
fn paper_plant_first_step_and_record() {
    let mut p = Plant::new(&paper_spec(), 1).unwrap();
    assert_eq!(
        (p.order(), p.modes(), p.state(), p.time(), p.step_index()),
        (2, 2, &[0.5, -0.5][..], 0.0, 0)
    );
    let r = p.step(0.3, 0.1, 0.001).unwrap();
    assert_eq!((r.step, r.t, r.mode, r.n), (0, 0.0, 1, 2));
    assert_eq!(&r.x[..2], &[0.5, -0.5]);
    assert!(r.x[2..].iter().all(|v| *v == 0.0));
    assert_eq!(r.d, 0.0); // sin(3·0) = 0
    assert_eq!(r.u_s, hysteresis::jump(2.0, 0.5, 1.0, 0.0, 0.0, 0.3));
    assert_eq!(p.u_s(), r.u_s);
    // One Euler-sized check: ẋ1(0) = x2 + x1 sin x1 ≈ −0.2603, so x1 moves by ≈ −2.6e-4.
    assert!((p.state()[0] - (0.5 - 0.2602872306978985e-3)).abs() < 1e-6);
    assert_eq!((p.step_index(), p.time()), (1, 0.001));
    // Mode 2 from t = 2.2 s (k = 2200).
    for _ in 1..2200 {
        assert_eq!(p.step(0.3, 0.0, 0.001).unwrap().mode, 1);
    }
    let r = p.step(0.3, 0.0, 0.001).unwrap();
    assert_eq!((r.step, r.mode), (2200, 2));
    assert_eq!(r.t, 2.2);
    assert_eq!(p.mode(1.0), 1);
    assert_eq!(p.mode(3.0), 2);
}

/// The native formula of an n = 3 plant, written out: f = (x1 sin x1, x1 x2, cos(x2) x3 + t),
/// d = 0.1 sin(t) x3; u_s = v (no hysteresis).
fn native3(t: f64, x: &[f64; 3], u: f64) -> [f64; 3] {
    [
        x[0] * x[0].sin() + x[1],
        x[0] * x[1] + x[2],
        (x[1].cos() * x[2] + t) + u + 0.1 * t.sin() * x[2],
    ]
}

#[test]
fn order_three_expression_plant_matches_native_rk4() {
    let spec = PlantSpec {
        order: 3,
        model: PlantModelSpec::Expr {
            modes: vec![strings(&["x1*sin(x1)", "x1*x2", "cos(x2)*x3 + t"])],
        },
        disturbance: DisturbanceSpec::Expr {
            d: "0.1*sin(t)*x3".into(),
        },
        hysteresis: HysteresisSpec {
            enabled: false,
            omega: 1.0,
            phi: 1.0,
            xi: 1.0,
            u0: 0.0,
        },
        switching: SwitchingSpec::Periodic { dwell: vec![1.0] },
        x0: vec![0.4, -0.2, 0.9],
        substeps: 2,
    };
    let mut p = Plant::new(&spec, 0).unwrap();
    let (dt, v, rho) = (0.01, 0.7, -0.2);
    let mut x = [0.4, -0.2, 0.9];
    for k in 0..3 {
        let r = p.step(v, rho, dt).unwrap();
        assert_eq!(r.u_s, v);
        assert!((r.d - 0.1 * (k as f64 * dt).sin() * x[2]).abs() < 1e-15);
        // Native RK4 with two sub-steps of dt/2.
        let h = dt / 2.0;
        for j in 0..2 {
            let t = k as f64 * dt + j as f64 * h;
            let add = |x: &[f64; 3], k: &[f64; 3], a: f64| {
                [x[0] + a * k[0], x[1] + a * k[1], x[2] + a * k[2]]
            };
            let k1 = native3(t, &x, v + rho);
            let k2 = native3(t + h / 2.0, &add(&x, &k1, h / 2.0), v + rho);
            let k3 = native3(t + h / 2.0, &add(&x, &k2, h / 2.0), v + rho);
            let k4 = native3(t + h, &add(&x, &k3, h), v + rho);
            for (i, xi) in x.iter_mut().enumerate() {
                *xi += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
            }
        }
        for (i, (got, want)) in p.state().iter().zip(&x).enumerate() {
            // Measured difference 0 (same operations in the same order).
            assert!(
                (got - want).abs() < 1e-14,
                "step {k}, x{}: {got} vs {want}",
                i + 1
            );
        }
    }
}

#[test]
fn paper_native_equals_paper_as_expressions() {
    let mut expr_spec = paper_spec();
    expr_spec.model = PlantModelSpec::Expr {
        modes: vec![
            strings(&["x1*sin(x1)", "x2*cos(x1)"]),
            strings(&["x1*cos(x1)", "x1*x2 + x2*sin(x1)"]),
        ],
    };
    expr_spec.disturbance = DisturbanceSpec::Expr {
        d: "0.5*sin(x1*x2)*sin(3*t)".into(),
    };
    let mut a = Plant::new(&paper_spec(), 1).unwrap();
    let mut b = Plant::new(&expr_spec, 1).unwrap();
    let mut max_diff: f64 = 0.0;
    for k in 0..5000 {
        let v = (k as f64 * 0.003).sin();
        let (ra, rb) = (
            a.step(v, 0.05, 0.001).unwrap(),
            b.step(v, 0.05, 0.001).unwrap(),
        );
        assert_eq!(ra.mode, rb.mode);
        for i in 0..2 {
            max_diff = max_diff.max((ra.x[i] - rb.x[i]).abs());
        }
    }
    // Measured 0: exmex evaluates these bit-identically to the native code.
    assert!(max_diff < 1e-12, "{max_diff}");
}

#[test]
fn non_finite_inputs_change_nothing() {
    let mut p = Plant::new(&paper_spec(), 1).unwrap();
    p.step(0.4, 0.0, 0.001).unwrap();
    let before = (p.state().to_vec(), p.time(), p.step_index(), p.u_s());
    for (v, rho, dt) in [
        (f64::NAN, 0.0, 0.001),
        (f64::INFINITY, 0.0, 0.001),
        (0.1, f64::NAN, 0.001),
        (0.1, 0.0, f64::NAN),
    ] {
        assert!(matches!(
            p.step(v, rho, dt),
            Err(PlantError::NonFiniteCommand { step: 1, .. })
        ));
    }
    assert!(matches!(
        p.step(0.1, 0.0, 0.0),
        Err(PlantError::SamplePeriod { .. })
    ));
    assert!(matches!(
        p.step(0.1, 0.0, 0.002),
        Err(PlantError::SamplePeriodChanged { .. })
    ));
    assert_eq!(
        before,
        (p.state().to_vec(), p.time(), p.step_index(), p.u_s())
    );
    // The next good step is the one that would have come without the failures.
    let mut q = Plant::new(&paper_spec(), 1).unwrap();
    q.step(0.4, 0.0, 0.001).unwrap();
    assert_eq!(
        p.step(0.2, 0.0, 0.001).unwrap(),
        q.step(0.2, 0.0, 0.001).unwrap()
    );
    assert_eq!(p.state(), q.state());
}

#[test]
fn non_finite_state_is_an_error_and_changes_nothing() {
    let mut spec = paper_spec();
    spec.model = PlantModelSpec::Expr {
        modes: vec![strings(&["0", "1/(x1 - 0.5)"])],
    };
    spec.switching = SwitchingSpec::Periodic { dwell: vec![1.0] };
    spec.disturbance = DisturbanceSpec::None;
    let mut p = Plant::new(&spec, 1).unwrap();
    let u0 = p.u_s();
    let err = p.step(1.0, 0.0, 0.001).unwrap_err();
    assert_eq!(
        err,
        PlantError::NonFinite {
            step: 0,
            mode: 1,
            index: 2,
            t: 0.0,
            x: vec![0.5, -0.5]
        }
    );
    assert_eq!(
        err.to_string(),
        "step 0: plant f_{1,2} is not finite at t = 0, x = (0.5, -0.5)"
    );
    assert_eq!(
        (p.state(), p.time(), p.step_index(), p.u_s()),
        (&[0.5, -0.5][..], 0.0, 0, u0)
    );
}

#[test]
fn same_spec_and_seed_give_bit_identical_records() {
    let mut spec = paper_spec();
    spec.switching = SwitchingSpec::Random {
        min_dwell: 0.05,
        max_dwell: 0.2,
    };
    spec.substeps = 3;
    let run = |seed: u64| {
        let mut p = Plant::new(&spec, seed).unwrap();
        (0..1000)
            .map(|k| {
                let v = if k % 7 == 0 {
                    (k as f64 * 0.01).cos()
                } else {
                    0.2
                };
                p.step(v, 0.1 * (k as f64 * 0.02).sin(), 0.001).unwrap()
            })
            .collect::<Vec<_>>()
    };
    let (a, b) = (run(5), run(5));
    let bits = |r: &PlantRecord| {
        let mut v = vec![
            r.step,
            r.t.to_bits(),
            u64::from(r.mode),
            r.u_s.to_bits(),
            r.d.to_bits(),
        ];
        v.extend(r.x.iter().map(|x| x.to_bits()));
        v
    };
    assert!(a.iter().zip(&b).all(|(x, y)| bits(x) == bits(y)));
    assert!(a.iter().any(|r| r.mode == 2), "random switching switched");
    let c = run(6);
    assert_ne!(
        a.iter().map(|r| r.mode).collect::<Vec<_>>(),
        c.iter().map(|r| r.mode).collect::<Vec<_>>()
    );
}

#[test]
fn bad_specs_are_errors_not_panics() {
    let base = paper_spec();
    type Case = (PlantSpec, fn(&PlantError) -> bool);
    let cases: Vec<Case> = vec![
        (
            PlantSpec {
                order: 1,
                ..base.clone()
            },
            |e| matches!(e, PlantError::Order { .. }),
        ),
        (
            PlantSpec {
                order: 9,
                ..base.clone()
            },
            |e| matches!(e, PlantError::Order { .. }),
        ),
        (
            PlantSpec {
                x0: vec![1.0],
                ..base.clone()
            },
            |e| matches!(e, PlantError::InitialStateLength { .. }),
        ),
        (
            PlantSpec {
                x0: vec![1.0, f64::NAN],
                ..base.clone()
            },
            |e| matches!(e, PlantError::NonFiniteInitialState { index: 1, .. }),
        ),
        (
            PlantSpec {
                substeps: 0,
                ..base.clone()
            },
            |e| matches!(e, PlantError::Substeps(0)),
        ),
        (
            PlantSpec {
                order: 3,
                x0: vec![0.0; 3],
                ..base.clone()
            },
            |e| matches!(e, PlantError::Model(_)),
        ),
        (
            PlantSpec {
                switching: SwitchingSpec::Periodic { dwell: vec![1.0] },
                ..base.clone()
            },
            |e| matches!(e, PlantError::Switching(_)),
        ),
        (
            PlantSpec {
                hysteresis: HysteresisSpec {
                    omega: -1.0,
                    ..base.hysteresis.clone()
                },
                ..base.clone()
            },
            |e| matches!(e, PlantError::Hysteresis { name: "omega", .. }),
        ),
    ];
    for (spec, ok) in cases {
        let e = Plant::new(&spec, 0).expect_err("should be refused");
        assert!(ok(&e), "{e}");
    }
}
