//! Ablation of a preset against another: which parameters differ, and the preset with one of
//! them restored at a time. Pure: the runs are the caller's.

use cpsloop_common::preset::ControllerParams;
use toml::Value;

use crate::search::{set_param, SpaceError};

/// One parameter where the two presets differ (a list counts as one parameter).
#[derive(Debug, Clone, PartialEq)]
pub struct Departure {
    /// Dotted key under `[controller.params]`.
    pub key: String,
    /// Its value in the preset ablated.
    pub ours: Value,
    /// Its value in the preset compared against.
    pub theirs: Value,
}

fn flatten(prefix: &str, v: &Value, out: &mut Vec<(String, Value)>) {
    match v {
        Value::Table(t) => {
            for (k, v) in t {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, v, out);
            }
        }
        other => out.push((prefix.to_string(), other.clone())),
    }
}

fn leaves(p: &ControllerParams) -> Vec<(String, Value)> {
    let mut out = Vec::new();
    if let Ok(v) = Value::try_from(p) {
        flatten("", &v, &mut out);
    }
    out
}

/// The parameters where `ours` departs from `theirs`, in key order. A key present in only
/// one of them (an optional field) counts as a departure only when `ours` has it.
pub fn departures(ours: &ControllerParams, theirs: &ControllerParams) -> Vec<Departure> {
    let theirs = leaves(theirs);
    leaves(ours)
        .into_iter()
        .filter_map(|(key, ours)| {
            let t = theirs
                .iter()
                .find(|(k, _)| *k == key)
                .map(|(_, v)| v.clone());
            match t {
                Some(t) if t == ours => None,
                Some(theirs) => Some(Departure { key, ours, theirs }),
                None => None,
            }
        })
        .collect()
}

/// `ours` with departure `d` restored to the other preset's value.
pub fn restore(ours: &ControllerParams, d: &Departure) -> Result<ControllerParams, SpaceError> {
    set_param(ours, &d.key, d.theirs.clone())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tuned_departs_from_paper_where_its_doc_says_and_restoring_undoes_one() {
        let tuned = ControllerParams::tuned();
        let paper = ControllerParams::paper();
        let keys: Vec<String> = departures(&tuned, &paper)
            .into_iter()
            .map(|d| d.key)
            .collect();
        for k in [
            "c",
            "gamma1",
            "phi0",
            "etm.mu1",
            "etm.delta1",
            "eta0",
            "eta1",
        ] {
            assert!(keys.iter().any(|x| x == k), "{k} missing from {keys:?}");
        }
        assert!(departures(&paper, &paper).is_empty());
        let d = departures(&tuned, &paper)
            .into_iter()
            .find(|d| d.key == "gamma1")
            .unwrap();
        let r = restore(&tuned, &d).unwrap();
        assert_eq!(r.gamma1, paper.gamma1);
        assert_eq!(departures(&r, &paper).len(), keys.len() - 1);
    }
}
