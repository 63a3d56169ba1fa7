use super::*;
use cpsloop_common::MAX_ORDER;

const DT: f64 = 1e-3;

fn record_finite(r: &ControllerRecord) -> bool {
    let arrays = [r.z, r.theta, r.big_phi, r.lambda, r.alpha_f];
    [r.nu, r.v, r.phi_hat, r.upsilon, r.h1]
        .iter()
        .all(|v| v.is_finite())
        && arrays.iter().all(|a| a.iter().all(|v| v.is_finite()))
}

/// Chain of integrators ẋ_i = x_{i+1}, ẋ_n = u, explicit Euler at DT, u = v.
fn run_chain(ctl: &mut Controller, x0: &[f64], steps: u64) -> Vec<ControllerRecord> {
    let n = x0.len();
    let mut x = [0.0; MAX_ORDER];
    x[..n].copy_from_slice(x0);
    let mut out = Vec::with_capacity(steps as usize);
    for k in 0..steps {
        let r = ctl
            .step(k, &x[..n])
            .unwrap_or_else(|e| panic!("step {k}: {e}"));
        assert!(record_finite(&r), "non-finite record at step {k}: {r:?}");
        let mut nx = x;
        for i in 0..n - 1 {
            nx[i] = x[i] + DT * x[i + 1];
        }
        nx[n - 1] = x[n - 1] + DT * r.v;
        x = nx;
        assert!(
            x[..n].iter().all(|v| v.is_finite()),
            "plant diverged at step {k}"
        );
        out.push(r);
    }
    out
}

fn paper(kind: ControllerKind, etm: EtmKind) -> Controller {
    Controller::new(&ControllerParams::paper(), kind, etm, 2, DT).unwrap()
}

/// The paper preset with gentler virtual-control gains and a faster command filter: with
/// c = [22, 25] and η = (5, 1) the double-integrator loop diverges (see below).
fn gentle_params() -> ControllerParams {
    let mut p = ControllerParams::paper();
    p.c = vec![5.0, 5.0];
    p.eta0 = vec![20.0];
    p.eta1 = vec![10.0];
    p
}

#[test]
fn closed_loop_on_a_double_integrator_stays_finite() {
    let p = gentle_params();
    for kind in [ControllerKind::Paper, ControllerKind::Baseline] {
        for etm in EtmKind::ALL {
            let mut ctl = Controller::new(&p, kind, etm, 2, DT).unwrap();
            let recs = run_chain(&mut ctl, &[0.5, -0.5], 20_000);
            let events = recs.iter().filter(|r| r.event == 1).count() as u64;
            assert_eq!(events, ctl.transmissions());
            assert_eq!(recs[0].event, 1, "t_0 must transmit");
            assert_eq!(recs.last().map(|r| r.v), Some(ctl.command()));
            if matches!(etm, EtmKind::Time | EtmKind::TimeRegime) {
                assert_eq!(events, 20_000);
            } else {
                assert!(events < 5_000, "{kind:?}/{etm:?}: {events} events");
            }
            // Between events v is held (72); at an event v = ν.
            for w in recs.windows(2) {
                if w[1].event == 0 {
                    assert_eq!(w[1].v, w[0].v);
                } else {
                    assert_eq!(w[1].v, w[1].nu);
                }
            }
            // Regulated: ž_1 = x_1 small over the last 5 s.
            let late = recs[15_000..]
                .iter()
                .map(|r| r.z[0].abs())
                .fold(0.0, f64::max);
            assert!(
                late < 0.1,
                "{kind:?}/{etm:?}: |x1| up to {late} late in the run"
            );
        }
    }
}

#[test]
fn paper_preset_on_a_double_integrator_never_publishes_non_finite_values() {
    // With the paper's numbers verbatim (c = [22, 25], η = (5, 1)) this loop is not stable:
    // the filter cannot follow α_1, Φ_1 runs through several Nussbaum half-waves and the
    // states grow until, at step 1570 (t ≈ 1.57 s), Λ_1 (7) would overflow. The controller
    // must then refuse the step rather than publish NaN/inf, and leave its state as it was.
    for kind in [ControllerKind::Paper, ControllerKind::Baseline] {
        let mut ctl = paper(kind, EtmKind::Switching);
        let mut x = [0.5, -0.5];
        for k in 0..20_000u64 {
            let before = ctl.clone();
            match ctl.step(k, &x) {
                Ok(r) => {
                    assert!(record_finite(&r), "non-finite record at step {k}");
                    x = [x[0] + DT * x[1], x[1] + DT * r.v];
                }
                Err(e) => {
                    assert!(
                        matches!(e, ControllerError::NonFiniteOutput { step, .. } if step == k),
                        "{e}"
                    );
                    assert_eq!(ctl, before);
                    assert!(ctl.command().is_finite());
                    break;
                }
            }
            if !x.iter().all(|v| v.is_finite()) {
                break;
            }
        }
    }
}

#[test]
fn identical_runs_are_bit_identical() {
    for kind in [ControllerKind::Paper, ControllerKind::Baseline] {
        let p = gentle_params();
        let mut ca = Controller::new(&p, kind, EtmKind::Switching, 2, DT).unwrap();
        let mut cb = Controller::new(&p, kind, EtmKind::Switching, 2, DT).unwrap();
        let a = run_chain(&mut ca, &[0.5, -0.5], 20_000);
        let b = run_chain(&mut cb, &[0.5, -0.5], 20_000);
        assert_eq!(a.len(), b.len());
        for (ra, rb) in a.iter().zip(&b) {
            // Compare bits (so that even NaN payloads or −0 would count).
            let bits = |r: &ControllerRecord| {
                let mut v: Vec<u64> = vec![r.step, r.event as u64, r.nu.to_bits(), r.v.to_bits()];
                for arr in [r.z, r.theta, r.big_phi, r.lambda, r.alpha_f] {
                    v.extend(arr.iter().map(|x| x.to_bits()));
                }
                v.extend([r.phi_hat.to_bits(), r.upsilon.to_bits(), r.h1.to_bits()]);
                v
            };
            assert_eq!(bits(ra), bits(rb));
        }
    }
}

#[test]
fn non_finite_input_is_rejected_without_state_change() {
    for kind in [ControllerKind::Paper, ControllerKind::Baseline] {
        let mut clean = paper(kind, EtmKind::Switching);
        let mut hit = paper(kind, EtmKind::Switching);
        let inputs: Vec<[f64; 2]> = (0..300)
            .map(|k| [0.5 - 1e-3 * k as f64, -0.5 + 2e-3 * k as f64])
            .collect();
        for (k, x) in inputs.iter().enumerate() {
            let k = k as u64;
            if k % 50 == 7 {
                let before = hit.clone();
                for bad in [
                    [f64::NAN, x[1]],
                    [x[0], f64::INFINITY],
                    [f64::NEG_INFINITY, f64::NAN],
                ] {
                    let err = hit.step(k, &bad).unwrap_err();
                    assert!(
                        matches!(err, ControllerError::NonFiniteInput { step, .. } if step == k),
                        "{err}"
                    );
                }
                assert!(matches!(
                    hit.step(k, &[0.1]),
                    Err(ControllerError::InputLength { .. })
                ));
                assert_eq!(hit, before, "state changed by a rejected step");
                assert_eq!(hit.command(), before.command());
            }
            let a = clean.step(k, x).unwrap();
            let b = hit.step(k, x).unwrap();
            assert_eq!(a, b, "step {k} differs after a rejected input");
        }
        assert_eq!(clean.transmissions(), hit.transmissions());
    }
    // Index reporting.
    let mut c = paper(ControllerKind::Paper, EtmKind::Time);
    let err = c.step(3, &[0.0, f64::NAN]).unwrap_err();
    assert!(
        matches!(err, ControllerError::NonFiniteInput { step: 3, index: 1, value } if value.is_nan()),
        "{err}"
    );
}

#[test]
fn non_finite_output_is_rejected_without_state_change() {
    // A finite but astronomically large input overflows the quadratic terms of (19).
    let mut c = paper(ControllerKind::Paper, EtmKind::Switching);
    c.step(0, &[0.5, -0.5]).unwrap();
    let before = c.clone();
    let err = c.step(1, &[1e200, 1e200]).unwrap_err();
    assert!(
        matches!(err, ControllerError::NonFiniteOutput { step: 1, .. }),
        "{err}"
    );
    assert_eq!(c, before);
    assert!(c.step(2, &[0.49, -0.5]).is_ok());
}

#[test]
fn constructor_checks_order_and_lengths() {
    let p = ControllerParams::paper();
    for n in [0, 1, MAX_ORDER + 1] {
        assert!(matches!(
            Controller::new(&p, ControllerKind::Paper, EtmKind::Switching, n, DT),
            Err(ControllerError::BadOrder { .. })
        ));
    }
    assert!(matches!(
        Controller::new(&p, ControllerKind::Paper, EtmKind::Switching, 3, DT),
        Err(ControllerError::ParamLength { .. })
    ));
    let mut q = p.clone();
    q.fuzzy.centres.clear();
    assert!(Controller::new(&q, ControllerKind::Baseline, EtmKind::Time, 2, DT).is_err());
}

/// Parameters for order 3 (vectors of length 3 and 2): the paper's except c = 1, a faster
/// filter and Φ_i(0) = 2 (N(2) < 0, so no initial positive-feedback search). With the
/// paper-like c = [22, 25, 25] or Φ(0) = 0 this chain of integrators diverges.
fn params_n3() -> ControllerParams {
    let mut p = ControllerParams::paper();
    p.c = vec![1.0, 1.0, 1.0];
    p.sigma = vec![3.0, 2.0, 2.0];
    p.k = vec![6.0; 3];
    p.r1 = vec![2.0, 2.0, 5.0];
    p.r2 = vec![2.0, 2.0, 3.0];
    p.r3 = vec![1.0, 1.0];
    p.eta0 = vec![50.0, 50.0];
    p.eta1 = vec![100.0, 100.0];
    p.theta0 = vec![0.8; 3];
    p.big_phi0 = vec![2.0; 3];
    p.lambda0 = vec![0.0; 2];
    p
}

#[test]
fn order_three_chain_of_integrators_stays_finite() {
    let p = params_n3();
    for kind in [ControllerKind::Paper, ControllerKind::Baseline] {
        let mut ctl = Controller::new(&p, kind, EtmKind::Switching, 3, DT).unwrap();
        let recs = run_chain(&mut ctl, &[0.5, -0.5, 0.2], 20_000);
        if kind == ControllerKind::Paper {
            let late = recs[15_000..]
                .iter()
                .map(|r| r.z[0].abs())
                .fold(0.0, f64::max);
            assert!(late < 0.05, "|x1| up to {late} late in the run");
        }
        // Three steps are really in use: ž_3, Θ̂_3 and α_2^f are recorded.
        assert!(recs.iter().any(|r| r.z[2] != 0.0 && r.alpha_f[1] != 0.0));
        assert!(recs.iter().all(|r| r.z[3..] == [0.0; MAX_ORDER - 3]));
    }
}

#[test]
fn each_mechanism_switch_removes_its_part() {
    let mut p = gentle_params();
    p.big_phi0 = vec![3.0, 3.0];
    let run = |p: &ControllerParams| {
        let mut c = Controller::new(p, ControllerKind::Paper, EtmKind::Switching, 2, DT).unwrap();
        run_chain(&mut c, &[0.4, -0.3], 50)
    };
    let on = run(&p);
    assert!(on[49].lambda[0] != 0.0 && on[49].upsilon != 0.0);
    let mut q = p.clone();
    q.mechanisms.compensating = false;
    assert!(run(&q).iter().all(|r| r.lambda[0] == 0.0));
    let mut q = p.clone();
    q.mechanisms.observer = false;
    assert!(run(&q).iter().all(|r| r.upsilon == 0.0));
    // Without the filter step 2 uses α_1 of the same sample: ž_2 = x̌_2 − α_1.
    let mut q = p.clone();
    q.mechanisms.command_filter = false;
    let mut c = Controller::new(&q, ControllerKind::Paper, EtmKind::Switching, 2, DT).unwrap();
    c.step(0, &[0.4, -0.3]).unwrap();
    let r1 = c.step(1, &[0.41, -0.29]).unwrap();
    assert_eq!(r1.z[1], -0.29 - r1.alpha_f[0]);
    // Without the event trigger every sample transmits.
    let mut q = p.clone();
    q.mechanisms.event_trigger = false;
    assert!(run(&q).iter().all(|r| r.event == 1));
    assert!(on.iter().any(|r| r.event == 0));
}

#[test]
fn the_signed_law_is_the_paper_law_where_n_is_negative_and_reversed_where_positive() {
    let x = [0.4, -0.3];
    let nu = |kind, phi2: f64| {
        let mut p = gentle_params();
        p.big_phi0 = vec![3.0, phi2];
        let mut c = Controller::new(&p, kind, EtmKind::Switching, 2, DT).unwrap();
        c.step(0, &x).unwrap().nu
    };
    // N(3) < 0: identical; N(1) > 0: the sign of (77) reversed.
    assert_eq!(
        nu(ControllerKind::Signed, 3.0),
        nu(ControllerKind::Paper, 3.0)
    );
    assert_eq!(
        nu(ControllerKind::Signed, 1.0),
        -nu(ControllerKind::Paper, 1.0)
    );
    assert_ne!(nu(ControllerKind::Paper, 1.0), 0.0);
}
