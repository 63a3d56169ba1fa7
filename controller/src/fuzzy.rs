//! Fuzzy logic system (FLS) basis of every step: only the scalar `s = ψᵀ(Ž) ψ(Ž)` enters the
//! control and adaptive laws ((18)–(20), (49), (55), (78)–(80)).
//!
//! Rule l has centre c_l in every input, μ_l(z) = exp(−(z − c_l)²/width), and
//! ψ_l = Π_j μ_l(z_j) / Σ_k Π_j μ_k(z_j) (normalised Gaussian basis).
//!
//! Numerics: in the log domain, log Π_j μ_l(z_j) = −(Σ_j z_j² − 2 c_l Σ_j z_j + m c_l²)/width
//! for m inputs. The Σ_j z_j² part is the same for every rule and cancels in the
//! normalisation, so the rule weights are computed from a_l = m(2 c_l z̄ − c_l²)/width with
//! z̄ = Σ_j z_j/m, and the largest a_l is subtracted before exponentiating. This stays exact
//! (up to rounding) for ordinary inputs and never underflows to 0/0 for huge ones: at least one
//! rule always has weight 1. If a_l itself overflows (|z̄| near f64::MAX), the limit is used:
//! all weight on the rule(s) with the largest c_l·sign(z̄). The result is never NaN.

use cpsloop_common::preset::FuzzyParams;
use cpsloop_common::MAX_ORDER;

use crate::error::ControllerError;

/// Largest number of antecedent inputs: Ž_n = [ž_n, x̌_1..x̌_n, Θ̂_{n−1}].
pub const MAX_INPUTS: usize = MAX_ORDER + 2;

/// The normalised Gaussian basis ψ shared by every step (same rules, any number of inputs).
#[derive(Debug, Clone, PartialEq)]
pub struct FuzzyBasis {
    centres: Vec<f64>,
    inv_width: f64,
}

impl FuzzyBasis {
    /// Builds the basis from the preset's rule centres and width (allocates once).
    pub fn new(p: &FuzzyParams) -> Result<Self, ControllerError> {
        if p.centres.is_empty() {
            return Err(ControllerError::ParamLength {
                name: "fuzzy.centres",
                len: 0,
                expected: "at least 1".into(),
            });
        }
        for (i, c) in p.centres.iter().enumerate() {
            if !c.is_finite() {
                return Err(ControllerError::InvalidParam {
                    name: format!("fuzzy.centres[{i}]"),
                    value: *c,
                    expected: "a finite number",
                });
            }
        }
        if !(p.width.is_finite() && p.width > 0.0) {
            return Err(ControllerError::InvalidParam {
                name: "fuzzy.width".into(),
                value: p.width,
                expected: "a finite number > 0",
            });
        }
        Ok(Self {
            centres: p.centres.clone(),
            inv_width: 1.0 / p.width,
        })
    }

    /// Number of rules L.
    pub fn rules(&self) -> usize {
        self.centres.len()
    }

    /// Log-weights a_l relative to their maximum (so the largest is 0), or `None` when they
    /// overflow. Calls `f(l, a_l − max)` for each rule.
    fn relative_log_weights(&self, z: &[f64], mut f: impl FnMut(usize, f64)) -> bool {
        let m = z.len().max(1) as f64;
        let zbar: f64 = z.iter().map(|zj| zj / m).sum();
        let scale = m * self.inv_width;
        let a = |c: f64| scale * (2.0 * c * zbar - c * c);
        let mut max = f64::NEG_INFINITY;
        for &c in &self.centres {
            let al = a(c);
            if !al.is_finite() {
                return false;
            }
            max = max.max(al);
        }
        for (l, &c) in self.centres.iter().enumerate() {
            f(l, a(c) - max);
        }
        true
    }

    /// Limit of ψ when the log-weights overflow: uniform over the rules maximising c_l·sign(z̄).
    fn limit_weights(&self, z: &[f64], mut f: impl FnMut(usize, f64)) {
        let dir = if z.iter().map(|zj| zj / z.len().max(1) as f64).sum::<f64>() >= 0.0 {
            1.0
        } else {
            -1.0
        };
        let best = self
            .centres
            .iter()
            .map(|c| dir * c)
            .fold(f64::NEG_INFINITY, f64::max);
        for (l, &c) in self.centres.iter().enumerate() {
            f(
                l,
                if dir * c == best {
                    0.0
                } else {
                    f64::NEG_INFINITY
                },
            );
        }
    }

    /// ψ(Ž) into `psi[..L]` (normalised Gaussian basis, section II); `psi.len()` ≥ L.
    pub fn basis(&self, z: &[f64], psi: &mut [f64]) {
        let mut sum = 0.0;
        let mut put = |l: usize, rel: f64| {
            let w = rel.exp();
            psi[l] = w;
            sum += w;
        };
        if !self.relative_log_weights(z, &mut put) {
            self.limit_weights(z, &mut put);
        }
        for p in psi.iter_mut().take(self.rules()) {
            *p /= sum;
        }
    }

    /// s = ψᵀ(Ž) ψ(Ž), the only FLS quantity the laws use (e.g. (18), (49), (78)). In [1/L, 1].
    pub fn psi_t_psi(&self, z: &[f64]) -> f64 {
        let (mut sum, mut sum_sq) = (0.0, 0.0);
        let mut put = |_: usize, rel: f64| {
            let w = rel.exp();
            sum += w;
            sum_sq += w * w;
        };
        if !self.relative_log_weights(z, &mut put) {
            self.limit_weights(z, &mut put);
        }
        sum_sq / (sum * sum)
    }
}

/// Writes the antecedent vector of step i into `buf` and returns its length:
/// Ž_1 = [ž_1, x̌_1]; Ž_i = [ž_i, x̌_1..x̌_i, Θ̂_{i−1}] for i ≥ 2 (section III, (5), (47)).
/// `x_upto` is x̌_1..x̌_i; `theta_prev` is Θ̂_{i−1} (None for i = 1).
pub fn antecedent(
    buf: &mut [f64; MAX_INPUTS],
    z: f64,
    x_upto: &[f64],
    theta_prev: Option<f64>,
) -> usize {
    buf[0] = z;
    let mut m = 1;
    for &x in x_upto.iter().take(MAX_ORDER) {
        buf[m] = x;
        m += 1;
    }
    if let Some(th) = theta_prev {
        buf[m] = th;
        m += 1;
    }
    m
}

#[cfg(test)]
mod tests {
    use super::*;

    fn paper_basis() -> FuzzyBasis {
        FuzzyBasis::new(&FuzzyParams {
            centres: vec![-2.0, -1.0, 0.0, 1.0, 2.0],
            width: 4.0,
        })
        .unwrap()
    }

    /// Direct (unsafe for large inputs) evaluation of the definition, for comparison.
    fn naive(b: &FuzzyBasis, z: &[f64]) -> Vec<f64> {
        let w: Vec<f64> = b
            .centres
            .iter()
            .map(|c| {
                z.iter()
                    .map(|zj| (-(zj - c) * (zj - c) * b.inv_width).exp())
                    .product()
            })
            .collect();
        let s: f64 = w.iter().sum();
        w.iter().map(|x| x / s).collect()
    }

    /// Small deterministic generator (xorshift) for test inputs.
    fn rng(state: &mut u64) -> f64 {
        *state ^= *state << 13;
        *state ^= *state >> 7;
        *state ^= *state << 17;
        (*state >> 11) as f64 / (1u64 << 53) as f64
    }

    #[test]
    fn matches_the_definition_for_ordinary_inputs() {
        let b = paper_basis();
        let mut psi = [0.0; 5];
        for z in [
            [0.0, 0.0, 0.0],
            [0.5, -0.5, 0.8],
            [1.7, 2.2, -3.0],
            [-4.0, 3.0, 0.1],
        ] {
            b.basis(&z, &mut psi);
            let want = naive(&b, &z);
            for l in 0..5 {
                assert!(
                    (psi[l] - want[l]).abs() < 1e-12,
                    "{z:?}: {psi:?} vs {want:?}"
                );
            }
            let s: f64 = want.iter().map(|p| p * p).sum();
            assert!((b.psi_t_psi(&z) - s).abs() < 1e-12);
        }
    }

    #[test]
    fn normalised_and_bounded_for_random_and_extreme_inputs() {
        let b = paper_basis();
        let l = b.rules() as f64;
        let mut state = 0x9E37_79B9_7F4A_7C15u64;
        let mut psi = [0.0; 5];
        let extremes = [
            0.0,
            1e-300,
            1.0,
            -1.0,
            50.0,
            -50.0,
            1e6,
            -1e6,
            1e150,
            -1e200,
            1e308,
            -1e308,
            f64::MAX,
            f64::MIN,
        ];
        let mut cases: Vec<Vec<f64>> = Vec::new();
        for _ in 0..2000 {
            let m = 1 + (rng(&mut state) * MAX_INPUTS as f64) as usize;
            let mag = 10f64.powf(rng(&mut state) * 12.0 - 3.0);
            cases.push(
                (0..m)
                    .map(|_| (rng(&mut state) * 2.0 - 1.0) * mag)
                    .collect(),
            );
        }
        for &a in &extremes {
            for &c in &extremes {
                cases.push(vec![a, c]);
                cases.push(vec![a, c, a, 0.8]);
            }
        }
        for z in &cases {
            b.basis(z, &mut psi);
            let sum: f64 = psi.iter().sum();
            assert!((sum - 1.0).abs() < 1e-12, "{z:?}: Σψ = {sum}");
            assert!(
                psi.iter().all(|p| p.is_finite() && *p >= 0.0),
                "{z:?}: {psi:?}"
            );
            let s = b.psi_t_psi(z);
            assert!(
                s.is_finite() && s >= 1.0 / l - 1e-12 && s <= 1.0 + 1e-12,
                "{z:?}: s = {s}"
            );
        }
        // Huge inputs: one rule dominates completely.
        assert!((b.psi_t_psi(&[1e6, 1e6]) - 1.0).abs() < 1e-12);
        assert!((b.psi_t_psi(&[-1e6, 3.0, -2e6]) - 1.0).abs() < 1e-12);
    }

    #[test]
    fn antecedent_layout() {
        let mut buf = [0.0; MAX_INPUTS];
        assert_eq!(antecedent(&mut buf, 0.1, &[0.2], None), 2);
        assert_eq!(&buf[..2], &[0.1, 0.2]);
        assert_eq!(antecedent(&mut buf, 0.3, &[0.2, 0.4], Some(0.8)), 4);
        assert_eq!(&buf[..4], &[0.3, 0.2, 0.4, 0.8]);
    }
}
