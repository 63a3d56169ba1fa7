//! Small helpers for numbers and counts in console lines.

use cpsloop_common::error::Sig;

/// `v` with `decimals` decimals, or 6 significant digits in exponent form when that would be
/// long (a diverged run's control effort, 1e300, is not printed with 300 digits).
pub fn fixed(v: f64, decimals: usize) -> String {
    if v.is_finite() && v.abs() < 1e6 {
        format!("{v:.decimals$}")
    } else {
        Sig(v).to_string()
    }
}

/// `n` with the singular or plural of `word` ("1 run", "2 runs").
pub fn count(n: impl Into<u64>, word: &str) -> String {
    let n = n.into();
    if n == 1 {
        format!("{n} {word}")
    } else {
        format!("{n} {word}s")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_numbers_read_well() {
        assert_eq!(count(1u64, "run"), "1 run");
        assert_eq!(count(0u64, "run"), "0 runs");
        assert_eq!(count(12u64, "row"), "12 rows");
        assert_eq!(fixed(30.295, 2), "30.30");
        assert_eq!(fixed(1e300, 2), "1e300");
        assert_eq!(fixed(1126476108451.4844, 2), "1126480000000");
        assert_eq!(fixed(1.5e20, 2), "1.5e20");
        assert_eq!(fixed(f64::NAN, 2), "NaN");
    }
}
