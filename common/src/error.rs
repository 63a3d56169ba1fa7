//! Configuration errors: every bad value is reported with its key, the value and what is allowed.

use std::fmt;

/// One invalid configuration value, shown on one line as `key = value: allowed` (or
/// `key: allowed` when there is no value, e.g. a missing key).
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{key}{}: {allowed}", if .value.is_empty() { String::new() } else { format!(" = {}", .value) })]
pub struct ConfigError {
    /// Dotted path of the key, e.g. `controller.params.c[1]`.
    pub key: String,
    /// The offending value as written (or as resolved).
    pub value: String,
    /// What would have been accepted.
    pub allowed: String,
}

impl ConfigError {
    /// One error for `key`: `value` is shown as written (empty for none), `allowed` says what would
    /// be accepted; both are folded onto one line.
    pub fn new(
        key: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        let one_line = |s: String| {
            s.lines()
                .map(str::trim)
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join("; ")
        };
        Self {
            key: key.into(),
            value: one_line(value.to_string()),
            allowed: one_line(allowed.into()),
        }
    }
}

/// All the errors found in one configuration (validation never stops at the first).
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConfigErrors(pub Vec<ConfigError>);

impl ConfigErrors {
    /// Adds one error.
    pub fn push(&mut self, e: ConfigError) {
        self.0.push(e);
    }
    /// True when no error was found.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }
    pub(crate) fn into_result(self) -> Result<(), ConfigErrors> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(self)
        }
    }
    /// Appends every error of `other`.
    pub fn extend(&mut self, other: ConfigErrors) {
        self.0.extend(other.0);
    }
    /// True when some error names exactly this key.
    pub fn has_key(&self, key: &str) -> bool {
        self.0.iter().any(|e| e.key == key)
    }
}

impl fmt::Display for ConfigErrors {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} invalid configuration value(s):", self.0.len())?;
        for e in &self.0 {
            write!(f, "\n  - {e}")?;
        }
        Ok(())
    }
}

impl std::error::Error for ConfigErrors {}

/// A number as a message shows it: the shortest text that reads back to the same f64, in
/// exponent form when very large or small (`1e300`, not 301 digits), integers without `.0`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Num(pub f64);

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        let a = v.abs();
        if !v.is_finite() || a == 0.0 || (1e-5..1e16).contains(&a) {
            write!(f, "{v}")
        } else {
            write!(f, "{v:e}")
        }
    }
}

/// A computed number (a time, a probed value) rounded to 6 significant digits, so sampling
/// noise such as `15.200000000000001` reads `15.2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sig(pub f64);

impl fmt::Display for Sig {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let v = self.0;
        if !v.is_finite() {
            return write!(f, "{v}");
        }
        let rounded: f64 = format!("{v:.5e}").parse().unwrap_or(v);
        write!(f, "{}", Num(rounded))
    }
}

/// A list of numbers as `[a, b, …]` with [`Num`].
pub fn num_list(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| Num(*x).to_string()).collect();
    format!("[{}]", items.join(", "))
}

/// A point as `(a, b, …)` with [`Sig`].
pub fn sig_point(v: &[f64]) -> String {
    let items: Vec<String> = v.iter().map(|x| Sig(*x).to_string()).collect();
    format!("({})", items.join(", "))
}

impl From<ConfigError> for ConfigErrors {
    fn from(e: ConfigError) -> Self {
        Self(vec![e])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_in_messages_are_short() {
        assert_eq!(Num(1e300).to_string(), "1e300");
        assert_eq!(Num(-2.0).to_string(), "-2");
        assert_eq!(Num(0.001).to_string(), "0.001");
        assert_eq!(Num(1.5e-7).to_string(), "1.5e-7");
        assert_eq!(Num(f64::NAN).to_string(), "NaN");
        assert_eq!(Sig(15.200000000000001).to_string(), "15.2");
        assert_eq!(Sig(2.0 / 3.0).to_string(), "0.666667");
        assert_eq!(Sig(1e-300 / 3.0).to_string(), "3.33333e-301");
        assert_eq!(num_list(&[1.0, 0.25]), "[1, 0.25]");
        assert_eq!(sig_point(&[0.1 + 0.2, -2.0]), "(0.3, -2)");
    }
}
