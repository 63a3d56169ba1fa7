//! Classical RK4 over fixed arrays, and the right-hand side of the strict-feedback model (1):
//! `ẋ_i = f_{σ,i}(x̄_i) + x_{i+1}` (i < n), `ẋ_n = f_{σ,n}(x̄_n) + u_s + ϱ_u + d(x̄_n, t)`.

use cpsloop_common::MAX_ORDER;

use crate::disturbance::Disturbance;
use crate::dynamics::{var_table, Dynamics};

/// State vector; entries past the order n stay zero.
pub type State = [f64; MAX_ORDER];

/// One RK4 step of `ẋ = g(t, x)` (first n entries) from (t, x) with step h.
pub fn rk4_step<G>(n: usize, t: f64, h: f64, x: &State, mut g: G) -> State
where
    G: FnMut(f64, &State, &mut State),
{
    let stage = |x: &State, k: &State, a: f64| {
        let mut y = *x;
        for i in 0..n {
            y[i] = x[i] + a * k[i];
        }
        y
    };
    let (mut k1, mut k2, mut k3, mut k4) = (
        [0.0; MAX_ORDER],
        [0.0; MAX_ORDER],
        [0.0; MAX_ORDER],
        [0.0; MAX_ORDER],
    );
    g(t, x, &mut k1);
    g(t + h / 2.0, &stage(x, &k1, h / 2.0), &mut k2);
    g(t + h / 2.0, &stage(x, &k2, h / 2.0), &mut k3);
    g(t + h, &stage(x, &k3, h), &mut k4);
    let mut y = *x;
    for i in 0..n {
        y[i] = x[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    y
}

/// Model (1) in one mode with the actuator output u_s and the injection ϱ_u held.
#[derive(Debug, Clone, Copy)]
pub struct StrictFeedback<'a> {
    pub(crate) dynamics: &'a Dynamics,
    pub(crate) disturbance: &'a Disturbance,
    pub(crate) n: usize,
    /// σ, held over the sample period.
    pub(crate) mode: u32,
    pub(crate) u_s: f64,
    pub(crate) rho_u: f64,
}

impl StrictFeedback<'_> {
    /// ẋ at (t, x); d is evaluated here, i.e. at every RK4 stage.
    pub fn derivative(&self, t: f64, x: &State, dx: &mut State) {
        let n = self.n;
        let vars = var_table(t, x);
        self.dynamics.eval(self.mode, n, &vars, dx);
        for i in 0..n - 1 {
            dx[i] += x[i + 1];
        }
        dx[n - 1] = dx[n - 1] + self.u_s + self.rho_u + self.disturbance.eval(&vars);
    }

    /// Integrates from (t0, x) over `dt` with `substeps` RK4 steps of dt/substeps; sub-step
    /// times are t0 + j·h (not accumulated).
    pub fn integrate(&self, t0: f64, dt: f64, substeps: u32, x: &State) -> State {
        let h = dt / f64::from(substeps);
        let mut y = *x;
        for j in 0..substeps {
            y = rk4_step(self.n, t0 + f64::from(j) * h, h, &y, |t, x, dx| {
                self.derivative(t, x, dx)
            });
        }
        y
    }
}

impl StrictFeedback<'_> {
    /// Integrates as [`StrictFeedback::integrate`] does and returns the first evaluation of
    /// f_{σ,i} at a finite state that is not finite: (i, 0-based; t; x). The error path of a
    /// step that became non-finite (it costs a second integration).
    pub fn first_non_finite_f(
        &self,
        t0: f64,
        dt: f64,
        substeps: u32,
        x: &State,
    ) -> Option<(usize, f64, State)> {
        let n = self.n;
        let h = dt / f64::from(substeps);
        let mut y = *x;
        let mut found = None;
        for j in 0..substeps {
            y = rk4_step(n, t0 + f64::from(j) * h, h, &y, |t, x, dx| {
                self.derivative(t, x, dx);
                if found.is_none() && x[..n].iter().all(|v| v.is_finite()) {
                    let mut f = [0.0; MAX_ORDER];
                    self.dynamics.eval(self.mode, n, &var_table(t, x), &mut f);
                    if let Some(i) = f[..n].iter().position(|v| !v.is_finite()) {
                        found = Some((i, t, *x));
                    }
                }
            });
            if found.is_some() {
                break;
            }
        }
        found
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::scenario::{DisturbanceSpec, PlantModelSpec};

    fn expr_model(fs: &[&str]) -> Dynamics {
        let spec = PlantModelSpec::Expr {
            modes: vec![fs.iter().map(|s| s.to_string()).collect()],
        };
        Dynamics::new(&spec, fs.len()).unwrap()
    }

    #[test]
    fn linear_chain_with_held_input_is_exact() {
        // ẋ1 = x2, ẋ2 = u (f = 0): x2 = x2₀ + u t, x1 = x1₀ + x2₀ t + u t²/2 (RK4 is exact
        // for this polynomial solution up to rounding).
        let dynamics = expr_model(&["0", "0"]);
        let disturbance = Disturbance::None;
        let m = StrictFeedback {
            dynamics: &dynamics,
            disturbance: &disturbance,
            n: 2,
            mode: 1,
            u_s: 0.75,
            rho_u: -0.25,
        };
        let (x10, x20, u) = (0.5, -0.5, 0.5);
        let mut x = [0.0; MAX_ORDER];
        x[0] = x10;
        x[1] = x20;
        let dt = 1e-3;
        for k in 0..2000 {
            x = m.integrate(k as f64 * dt, dt, 1, &x);
        }
        let t = 2.0;
        // Measured error 8.9e-16 (x1), 7.8e-16 (x2) after 2000 steps.
        assert!(
            (x[0] - (x10 + x20 * t + u * t * t / 2.0)).abs() < 1e-12,
            "{}",
            x[0]
        );
        assert!((x[1] - (x20 + u * t)).abs() < 1e-12, "{}", x[1]);
        assert!(x[2..].iter().all(|v| *v == 0.0));
    }

    #[test]
    fn rk4_is_fourth_order_on_an_oscillator_with_time_varying_input() {
        // ẋ1 = x2, ẋ2 = −x1 + d, d = cos(2t): x1 = (4/3) cos t − (1/3) cos 2t for x(0) = (1, 0).
        let dynamics = expr_model(&["0", "-x1"]);
        let disturbance = Disturbance::new(
            &DisturbanceSpec::Expr {
                d: "cos(2*t)".into(),
            },
            2,
        )
        .unwrap();
        let m = StrictFeedback {
            dynamics: &dynamics,
            disturbance: &disturbance,
            n: 2,
            mode: 1,
            u_s: 0.0,
            rho_u: 0.0,
        };
        let exact = |t: f64| {
            (
                4.0 / 3.0 * t.cos() - (2.0 * t).cos() / 3.0,
                -4.0 / 3.0 * t.sin() + 2.0 / 3.0 * (2.0 * t).sin(),
            )
        };
        let err = |dt: f64| {
            let mut x = [0.0; MAX_ORDER];
            x[0] = 1.0;
            let steps = (2.0 / dt).round() as u64;
            for k in 0..steps {
                x = m.integrate(k as f64 * dt, dt, 1, &x);
            }
            let (e1, e2) = exact(2.0);
            (x[0] - e1).abs().max((x[1] - e2).abs())
        };
        let (coarse, fine) = (err(0.1), err(0.05));
        let ratio = coarse / fine;
        assert!(
            (13.0..19.0).contains(&ratio),
            "error ratio {ratio} (order 4 gives 16)"
        );
        // Measured: ratio 16.5; at dt = 1e-3 the error is 1.6e-14 (also via 4 sub-steps of 4 ms).
        assert!(err(1e-3) < 1e-12);
        let mut x = [0.0; MAX_ORDER];
        x[0] = 1.0;
        for k in 0..500 {
            x = m.integrate(k as f64 * 4e-3, 4e-3, 4, &x);
        }
        assert!((x[0] - exact(2.0).0).abs() < 1e-12);
    }
}
