//! The odd-root power `[y]^p = sign(y)·|y|^p` used by the command filter (6) and the
//! compensating signal (7); defined for negative y and equal to 0 at y = 0.

/// sign(y) with sign(0) = 0 (unlike `f64::signum`, which gives ±1 at ±0), as in (6).
pub fn sign(y: f64) -> f64 {
    if y > 0.0 {
        1.0
    } else if y < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// `[y]^p = sign(y)|y|^p` (notation of docs/EQUATIONS.md; the terms of (6) and (7)).
pub fn odd_power(y: f64, p: f64) -> f64 {
    sign(y) * y.abs().powf(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cube_root_of_minus_eight_is_minus_two() {
        assert!((odd_power(-8.0, 1.0 / 3.0) + 2.0).abs() < 1e-12);
        assert!((odd_power(8.0, 1.0 / 3.0) - 2.0).abs() < 1e-12);
    }

    #[test]
    fn zero_maps_to_zero() {
        for p in [0.2, 0.5, 1.0, 3.0] {
            assert_eq!(odd_power(0.0, p), 0.0);
            assert_eq!(odd_power(-0.0, p), 0.0);
        }
        assert_eq!(sign(0.0), 0.0);
        assert_eq!(sign(-0.0), 0.0);
    }

    #[test]
    fn odd_symmetry() {
        for &y in &[1e-9, 0.3, 1.0, 2.5, 17.0, 1e6] {
            for &p in &[0.2, 0.5, 1.0 / 3.0, 0.6, 2.0] {
                assert_eq!(odd_power(-y, p), -odd_power(y, p));
                assert!(odd_power(y, p) > 0.0);
                assert!((odd_power(y, p) - y.powf(p)).abs() <= 1e-12 * y.powf(p));
            }
        }
    }
}
