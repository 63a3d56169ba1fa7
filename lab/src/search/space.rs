//! A search space: the controller parameters a search may move, each within a range, on top
//! of a starting preset. Written in TOML; the built-in spaces are in `spaces/`.

use cpsloop_common::preset::ControllerParams;
use serde::Deserialize;
use thiserror::Error;
use toml::Value;

/// Why a search space cannot be used.
#[derive(Debug, Error)]
pub enum SpaceError {
    /// The space's TOML does not parse as a space.
    #[error("search space: {0}")]
    Syntax(String),
    /// A parameter's key or range is not usable.
    #[error("search space param `{key}`: {problem}")]
    Param {
        /// The parameter's key.
        key: String,
        /// What is wrong.
        problem: String,
    },
    /// The space is neither a file nor a built-in (the second string lists them).
    #[error("unknown search space `{0}`: a file, or one of {1}")]
    Unknown(String, String),
}

/// One searched parameter: `key` is a field of `[controller.params]`, dotted for nested
/// tables, with `[i]` for one element of a list (e.g. `c[0]`, `etm.mu1`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Param {
    /// The parameter's key under `[controller.params]`.
    pub key: String,
    /// Lower end of its range.
    pub lo: f64,
    /// Upper end of its range.
    pub hi: f64,
    /// Sample log-uniformly (for scale parameters spanning decades).
    #[serde(default)]
    pub log: bool,
}

/// A search space.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Space {
    /// The space's name.
    pub name: String,
    /// What the space is for.
    pub description: String,
    /// The preset the moved parameters start from.
    pub preset: String,
    /// The controller that runs: `paper` or `baseline-tuned`.
    pub controller: String,
    /// Parameters set to fixed values before the search (same key syntax as `param`).
    #[serde(default)]
    pub fixed: toml::Table,
    /// The parameters the search moves (`[[param]]` tables).
    #[serde(rename = "param")]
    pub params: Vec<Param>,
}

const BUILTIN: [(&str, &str); 3] = [
    ("paper-free", include_str!("spaces/paper-free.toml")),
    ("tuned", include_str!("spaces/tuned.toml")),
    ("baseline", include_str!("spaces/baseline.toml")),
];

/// Names of the built-in spaces.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTIN.iter().map(|(n, _)| *n).collect()
}

/// The TOML text of a built-in space.
pub fn builtin_text(name: &str) -> Option<&'static str> {
    BUILTIN.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

fn split_key(key: &str) -> (Vec<&str>, Option<usize>) {
    match key.strip_suffix(']').and_then(|k| k.split_once('[')) {
        Some((path, idx)) => (path.split('.').collect(), idx.parse().ok()),
        None => (key.split('.').collect(), None),
    }
}

fn slot<'a>(root: &'a mut Value, key: &str) -> Result<&'a mut Value, String> {
    let (path, index) = split_key(key);
    if key.contains('[') && index.is_none() {
        return Err("an index must be a non-negative integer, e.g. c[0]".into());
    }
    let mut cur = root;
    for part in path {
        cur = cur
            .get_mut(part)
            .ok_or_else(|| format!("no field `{part}` in the controller parameters"))?;
    }
    match index {
        None => Ok(cur),
        Some(i) => {
            let len = cur.as_array().map(Vec::len);
            cur.as_array_mut()
                .and_then(|a| a.get_mut(i))
                .ok_or_else(|| match len {
                    Some(len) => format!("index {i} beyond the list's {len} entries"),
                    None => "not a list".into(),
                })
        }
    }
}

/// `params` with `key` set to `value` (a float or any TOML value).
pub fn set_param(
    params: &ControllerParams,
    key: &str,
    value: Value,
) -> Result<ControllerParams, SpaceError> {
    let err = |problem: String| SpaceError::Param {
        key: key.to_string(),
        problem,
    };
    let mut v = Value::try_from(params).map_err(|e| err(e.to_string()))?;
    *slot(&mut v, key).map_err(err)? = value;
    v.try_into()
        .map_err(|e: toml::de::Error| err(e.to_string()))
}

impl Space {
    /// Parses and checks a space (ranges finite, lo < hi, lo > 0 for log ranges).
    pub fn parse(text: &str) -> Result<Self, SpaceError> {
        let s: Space = toml::from_str(text).map_err(|e| SpaceError::Syntax(e.to_string()))?;
        for p in &s.params {
            let bad = |problem: &str| SpaceError::Param {
                key: p.key.clone(),
                problem: problem.to_string(),
            };
            if !(p.lo.is_finite() && p.hi.is_finite() && p.lo < p.hi) {
                return Err(bad("lo and hi must be finite numbers with lo < hi"));
            }
            if p.log && p.lo <= 0.0 {
                return Err(bad("a log range needs lo > 0"));
            }
        }
        if s.params.is_empty() {
            return Err(SpaceError::Syntax("no [[param]] to search".into()));
        }
        Ok(s)
    }

    /// A built-in space by name.
    pub fn builtin(name: &str) -> Result<Self, SpaceError> {
        let text = builtin_text(name)
            .ok_or_else(|| SpaceError::Unknown(name.into(), builtin_names().join(", ")))?;
        Self::parse(text)
    }

    /// The starting parameters: `base` with the space's fixed values.
    pub fn start(&self, base: &ControllerParams) -> Result<ControllerParams, SpaceError> {
        let mut p = base.clone();
        for (k, v) in &self.fixed {
            p = set_param(&p, k, v.clone())?;
        }
        Ok(p)
    }

    /// `base` with the point `u` (one value per param, each in [0, 1]) mapped into the ranges.
    pub fn apply(
        &self,
        base: &ControllerParams,
        u: &[f64],
    ) -> Result<ControllerParams, SpaceError> {
        let mut p = base.clone();
        for (param, &ui) in self.params.iter().zip(u) {
            p = set_param(&p, &param.key, Value::Float(param.value(ui)))?;
        }
        Ok(p)
    }

    /// The unit-cube point of `params` (where it lies inside each range, clamped).
    pub fn locate(&self, params: &ControllerParams) -> Vec<f64> {
        let v = Value::try_from(params).unwrap_or(Value::Table(Default::default()));
        self.params
            .iter()
            .map(|p| {
                let mut v = v.clone();
                let x = slot(&mut v, &p.key)
                    .ok()
                    .and_then(|s| s.as_float().or_else(|| s.as_integer().map(|i| i as f64)))
                    .unwrap_or(p.lo);
                p.unit(x)
            })
            .collect()
    }
}

impl Param {
    /// The value at u ∈ [0, 1] of the range.
    pub fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.log {
            (self.lo.ln() + u * (self.hi.ln() - self.lo.ln())).exp()
        } else {
            self.lo + u * (self.hi - self.lo)
        }
    }

    /// Where x lies in the range, in [0, 1].
    pub fn unit(&self, x: f64) -> f64 {
        let u = if self.log {
            (x.max(self.lo).ln() - self.lo.ln()) / (self.hi.ln() - self.lo.ln())
        } else {
            (x - self.lo) / (self.hi - self.lo)
        };
        u.clamp(0.0, 1.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn builtin_spaces_parse_and_their_keys_exist() {
        for name in builtin_names() {
            let s = Space::builtin(name).unwrap();
            let base = ControllerParams::preset(&s.preset).unwrap();
            let start = s.start(&base).unwrap();
            let mid = vec![0.5; s.params.len()];
            s.apply(&start, &mid).unwrap();
        }
    }

    #[test]
    fn values_are_set_by_key_and_index_and_round_trip() {
        let p = ControllerParams::paper();
        let q = set_param(&p, "c[1]", Value::Float(3.5)).unwrap();
        assert_eq!(q.c, vec![22.0, 3.5]);
        let q = set_param(&q, "etm.mu1", Value::Float(0.1)).unwrap();
        assert_eq!(q.etm.mu1, 0.1);
        let e = set_param(&p, "c[7]", Value::Float(1.0)).unwrap_err();
        assert!(
            e.to_string()
                .contains("index 7 beyond the list's 2 entries"),
            "{e}"
        );
        let e = set_param(&p, "nope", Value::Float(1.0)).unwrap_err();
        assert!(e.to_string().contains("no field `nope`"), "{e}");
        let log = Param {
            key: "gamma1".into(),
            lo: 1e-4,
            hi: 1.0,
            log: true,
        };
        assert!((log.value(0.5) - 1e-2).abs() < 1e-12);
        assert!((log.unit(1e-2) - 0.5).abs() < 1e-12);
    }
}
