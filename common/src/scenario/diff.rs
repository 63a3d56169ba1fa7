//! Where two resolved scenarios differ, key by key (roles started by hand with different
//! options refuse each other naming the keys).

use toml::Value;

/// One difference: the dotted key, its value in `a` and in `b` (None: missing).
#[derive(Debug, Clone, PartialEq)]
pub struct KeyDiff {
    /// The dotted key, e.g. `controller.params.c[0]`.
    pub key: String,
    /// Its value in the first scenario, as TOML text (None: not set).
    pub a: Option<String>,
    /// Its value in the second scenario, as TOML text (None: not set).
    pub b: Option<String>,
}

impl std::fmt::Display for KeyDiff {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let show = |v: &Option<String>| v.clone().unwrap_or_else(|| "(not set)".into());
        write!(f, "`{}` = {} vs {}", self.key, show(&self.a), show(&self.b))
    }
}

/// Every leaf key whose value differs between `a` and `b`, in key order.
pub fn diff(a: &Value, b: &Value) -> Vec<KeyDiff> {
    let mut out = Vec::new();
    walk("", Some(a), Some(b), &mut out);
    out
}

fn walk(key: &str, a: Option<&Value>, b: Option<&Value>, out: &mut Vec<KeyDiff>) {
    match (a, b) {
        (Some(Value::Table(ta)), Some(Value::Table(tb))) => {
            let mut keys: Vec<&String> = ta.keys().chain(tb.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let sub = if key.is_empty() {
                    k.clone()
                } else {
                    format!("{key}.{k}")
                };
                walk(&sub, ta.get(k), tb.get(k), out);
            }
        }
        (a, b) if a != b => out.push(KeyDiff {
            key: key.to_string(),
            a: a.map(Value::to_string),
            b: b.map(Value::to_string),
        }),
        _ => {}
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_every_differing_leaf() {
        let a: Value = toml::from_str("steps = 10\ndt = 0.001\n[plant]\norder = 2\n").unwrap();
        let b: Value =
            toml::from_str("steps = 10\ndt = 0.002\n[plant]\norder = 3\nx0 = [1.0]\n").unwrap();
        let d = diff(&a, &b);
        let keys: Vec<&str> = d.iter().map(|k| k.key.as_str()).collect();
        assert_eq!(keys, ["dt", "plant.order", "plant.x0"]);
        assert_eq!(d[1].to_string(), "`plant.order` = 2 vs 3");
        assert_eq!(d[2].a, None);
        assert!(diff(&a, &a).is_empty());
    }
}
