//! Backlash-like hysteresis of the actuator, model (1):
//! `du_s/dt = ω |dv/dt| (φ v − u_s) + ξ dv/dt`.
//!
//! The command v is piecewise constant (held between events), so u_s only changes when v
//! jumps. Over a jump the equation is rate-independent: in the v domain, with s = sign(Δv),
//! `du_s/dv = ω s (φ v − u_s) + ξ`, solved exactly by
//! `u_new = φ v_new + c0 + (u_old − φ v_old − c0) e^{−ω|Δv|}`, `c0 = (ξ − φ)/(ω s)`.

use cpsloop_common::scenario::HysteresisSpec;

use crate::error::PlantError;

/// The hysteresis state: the last command v and the output u_s(v).
#[derive(Debug, Clone)]
pub struct Hysteresis {
    enabled: bool,
    omega: f64,
    phi: f64,
    xi: f64,
    v: f64,
    u_s: f64,
}

impl Hysteresis {
    /// Starts at v = 0, u_s = u0 (u_s = 0 when disabled).
    pub fn new(spec: &HysteresisSpec) -> Result<Self, PlantError> {
        let check = |name, value: f64, ok: bool, allowed| {
            if ok {
                Ok(())
            } else {
                Err(PlantError::Hysteresis {
                    name,
                    value,
                    allowed,
                })
            }
        };
        let positive = |v: f64| v.is_finite() && v > 0.0;
        check(
            "omega",
            spec.omega,
            positive(spec.omega),
            "a finite number > 0",
        )?;
        check("phi", spec.phi, positive(spec.phi), "a finite number > 0")?;
        check("xi", spec.xi, spec.xi.is_finite(), "a finite number")?;
        check("u0", spec.u0, spec.u0.is_finite(), "a finite number")?;
        Ok(Self {
            enabled: spec.enabled,
            omega: spec.omega,
            phi: spec.phi,
            xi: spec.xi,
            v: 0.0,
            u_s: if spec.enabled { spec.u0 } else { 0.0 },
        })
    }

    /// u_s after the command jumps to `v_new` (exact v-domain solution); does not change the
    /// state (see [`Hysteresis::commit`]).
    pub fn output_after(&self, v_new: f64) -> f64 {
        if !self.enabled {
            return v_new;
        }
        jump(self.omega, self.phi, self.xi, self.v, self.u_s, v_new)
    }

    /// Records that the command is now `v` and the output `u_s`.
    pub fn commit(&mut self, v: f64, u_s: f64) {
        self.v = v;
        self.u_s = u_s;
    }

    /// The current output u_s.
    pub fn output(&self) -> f64 {
        self.u_s
    }

    /// The last command v.
    pub fn command(&self) -> f64 {
        self.v
    }
}

/// Exact solution of `du_s/dv = ω s (φ v − u_s) + ξ` from (v_old, u_old) to v_new.
pub fn jump(omega: f64, phi: f64, xi: f64, v_old: f64, u_old: f64, v_new: f64) -> f64 {
    let dv = v_new - v_old;
    if dv == 0.0 {
        return u_old;
    }
    let s = dv.signum();
    let c0 = (xi - phi) / (omega * s);
    phi * v_new + c0 + (u_old - phi * v_old - c0) * (-omega * dv.abs()).exp()
}

#[cfg(test)]
mod tests {
    use super::*;

    const PAPER: (f64, f64, f64) = (2.0, 0.5, 1.0);
    const OTHER: (f64, f64, f64) = (5.0, 1.2, 0.4);

    /// Classical RK4 on a scalar ODE y' = g(s, y) from s0 to s1 in `steps` steps.
    fn rk4(g: impl Fn(f64, f64) -> f64, s0: f64, s1: f64, y0: f64, steps: usize) -> f64 {
        let h = (s1 - s0) / steps as f64;
        let mut y = y0;
        for j in 0..steps {
            let s = s0 + j as f64 * h;
            let k1 = g(s, y);
            let k2 = g(s + h / 2.0, y + h / 2.0 * k1);
            let k3 = g(s + h / 2.0, y + h / 2.0 * k2);
            let k4 = g(s + h, y + h * k3);
            y += h / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        y
    }

    #[test]
    fn big_jump_matches_integrated_v_domain_ode() {
        for (omega, phi, xi) in [PAPER, OTHER] {
            for (v_old, u_old, v_new) in [
                (0.0f64, 0.0, 3.0),
                (3.0, 1.7, -2.0),
                (-1.0, 0.3, -1.5),
                (0.5, -2.0, 4.0),
            ] {
                let s = (v_new - v_old).signum();
                // Integrate du/dv in v from v_old to v_new (h may be negative).
                let num = rk4(
                    |v, u| omega * s * (phi * v - u) + xi,
                    v_old,
                    v_new,
                    u_old,
                    100_000,
                );
                let exact = jump(omega, phi, xi, v_old, u_old, v_new);
                // Measured max difference 9.3e-15 over these cases.
                assert!(
                    (num - exact).abs() < 1e-12,
                    "{omega} {phi} {xi}: {num} vs {exact}"
                );
            }
        }
    }

    #[test]
    fn closed_form_at_small_jumps_matches_time_domain_ode() {
        // v(t) = 1.5 sin(2πt) on [0, 2] (two hysteresis loops). The time-domain ODE is
        // integrated with RK4 at dt = 1e-6 using dv/dt analytically; the closed form is
        // applied at each jump of v sampled every 1e-3 s (the samples hit the turning points).
        let v = |t: f64| 1.5 * (2.0 * std::f64::consts::PI * t).sin();
        let dv = |t: f64| 1.5 * 2.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * t).cos();
        for (omega, phi, xi) in [PAPER, OTHER] {
            let spec = HysteresisSpec {
                enabled: true,
                omega,
                phi,
                xi,
                u0: 0.2,
            };
            let mut h = Hysteresis::new(&spec).unwrap();
            let g = |t: f64, u: f64| omega * dv(t).abs() * (phi * v(t) - u) + xi * dv(t);
            let mut u_time = 0.2;
            let mut max_err: f64 = 0.0;
            let mut max_u: f64 = 0.0;
            for j in 1..=2000 {
                let (t0, t1) = ((j - 1) as f64 * 1e-3, j as f64 * 1e-3);
                u_time = rk4(g, t0, t1, u_time, 1000);
                let u_jump = h.output_after(v(t1));
                h.commit(v(t1), u_jump);
                max_err = max_err.max((u_time - u_jump).abs());
                max_u = max_u.max(u_jump.abs());
            }
            // Measured max difference 1.9e-14 (paper) / 2.8e-14 (other) over the 2000 samples.
            assert!(max_err < 1e-12, "max |u_time − u_closed| = {max_err}");
            assert!(max_u > 0.5, "the loop was exercised");
        }
    }

    #[test]
    fn many_small_jumps_equal_one_big_jump_and_loop_is_hysteretic() {
        let (omega, phi, xi) = OTHER;
        let big = jump(omega, phi, xi, 0.0, 0.0, 2.0);
        let mut u = 0.0;
        for j in 0..200 {
            u = jump(omega, phi, xi, j as f64 * 0.01, u, (j + 1) as f64 * 0.01);
        }
        assert!((u - big).abs() < 1e-13);
        // Going up to v = 1 and coming back to v = 1 from above gives different outputs.
        let up = jump(omega, phi, xi, 0.0, 0.0, 1.0);
        let down = jump(omega, phi, xi, 2.0, big, 1.0);
        assert!((up - down).abs() > 0.1, "{up} vs {down}");
    }

    #[test]
    fn disabled_is_identity_and_bad_specs_are_refused() {
        let spec = HysteresisSpec {
            enabled: false,
            omega: 2.0,
            phi: 0.5,
            xi: 1.0,
            u0: 3.0,
        };
        let h = Hysteresis::new(&spec).unwrap();
        assert_eq!(h.output(), 0.0);
        assert_eq!(h.output_after(-1.25), -1.25);
        let on = Hysteresis::new(&HysteresisSpec {
            enabled: true,
            ..spec.clone()
        })
        .unwrap();
        assert_eq!((on.output(), on.command()), (3.0, 0.0));
        assert_eq!(on.output_after(0.0), 3.0);
        for bad in [
            HysteresisSpec {
                omega: 0.0,
                ..spec.clone()
            },
            HysteresisSpec {
                phi: -1.0,
                ..spec.clone()
            },
            HysteresisSpec {
                xi: f64::NAN,
                ..spec.clone()
            },
            HysteresisSpec {
                u0: f64::INFINITY,
                ..spec.clone()
            },
        ] {
            assert!(matches!(
                Hysteresis::new(&bad),
                Err(PlantError::Hysteresis { .. })
            ));
        }
    }
}
