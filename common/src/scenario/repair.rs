//! Deserialising a merged scenario while collecting every serde-level error, each with its
//! key and value: after an error the offending value is replaced by its default and
//! deserialisation runs again.

use toml::Value;

use super::Scenario;
use crate::error::{ConfigError, ConfigErrors};

/// True when `key` is `prefix` or lies under it (`prefix.…` or `prefix[…`).
pub(super) fn is_under(key: &str, prefix: &str) -> bool {
    key.strip_prefix(prefix)
        .is_some_and(|rest| rest.is_empty() || rest.starts_with('.') || rest.starts_with('['))
}

/// A path into a TOML value.
#[derive(Debug, Clone, PartialEq)]
enum Seg {
    Key(String),
    Index(usize),
}

fn render_path(path: &[Seg]) -> String {
    let mut out = String::new();
    for seg in path {
        match seg {
            Seg::Key(k) if out.is_empty() => out.push_str(k),
            Seg::Key(k) => {
                out.push('.');
                out.push_str(k);
            }
            Seg::Index(i) => out.push_str(&format!("[{i}]")),
        }
    }
    out
}

fn lookup<'a>(v: &'a Value, path: &[Seg]) -> Option<&'a Value> {
    path.iter().try_fold(v, |v, seg| match seg {
        Seg::Key(k) => v.get(k.as_str()),
        Seg::Index(i) => v.get(*i),
    })
}

/// Replaces the value at `path` by `with` (or removes it when `with` is None); false when
/// there is nothing at `path`.
fn replace(v: &mut Value, path: &[Seg], with: Option<Value>) -> bool {
    let Some((last, parents)) = path.split_last() else {
        return false;
    };
    let mut cur = v;
    for seg in parents {
        let next = match seg {
            Seg::Key(k) => cur.get_mut(k.as_str()),
            Seg::Index(i) => cur.get_mut(*i),
        };
        match next {
            Some(n) => cur = n,
            None => return false,
        }
    }
    match (last, cur, with) {
        (Seg::Key(k), Value::Table(t), Some(w)) => {
            t.insert(k.clone(), w);
            true
        }
        (Seg::Key(k), Value::Table(t), None) => t.remove(k).is_some(),
        (Seg::Index(i), Value::Array(a), Some(w)) if *i < a.len() => {
            a[*i] = w;
            true
        }
        (Seg::Index(i), Value::Array(a), None) if *i < a.len() => {
            a.remove(*i);
            true
        }
        _ => false,
    }
}

/// A value as an error message shows it (short, on one line).
fn render_value(v: &Value) -> String {
    let text = match v {
        Value::Float(f) => crate::error::Num(*f).to_string(),
        Value::String(s) => format!("{s:?}"),
        other => other.to_string(),
    };
    let text = text.split_whitespace().collect::<Vec<_>>().join(" ");
    if text.chars().count() > 80 {
        format!("{}…", text.chars().take(79).collect::<String>())
    } else {
        text
    }
}

/// Deserialises `merged`, collecting every serde-level error: after each one the offending
/// value is replaced by its default (or removed when it has none, e.g. an unknown key) and
/// deserialisation runs again. Returns the scenario (None if it could not be repaired) and the
/// keys that were repaired.
pub(super) fn deserialize_all(
    mut merged: Value,
    defaults: &Value,
    errs: &mut ConfigErrors,
) -> (Option<Scenario>, Vec<String>) {
    let mut repaired: Vec<String> = Vec::new();
    for _ in 0..64 {
        let e = match serde_path_to_error::deserialize::<_, Scenario>(merged.clone()) {
            Ok(s) => return (Some(s), repaired),
            Err(e) => e,
        };
        // An internally tagged enum hides the path below it: stop at its table.
        let path: Vec<Seg> = e
            .path()
            .iter()
            .map_while(|seg| match seg {
                serde_path_to_error::Segment::Seq { index } => Some(Seg::Index(*index)),
                serde_path_to_error::Segment::Map { key } => Some(Seg::Key(key.clone())),
                _ => None,
            })
            .collect();
        let message = e.into_inner().message().trim().to_string();
        let key = render_path(&path);
        let missing = message
            .strip_prefix("missing field `")
            .and_then(|m| m.strip_suffix('`'));
        let error = match (missing, lookup(&merged, &path)) {
            (Some(field), _) => ConfigError::new(
                if key.is_empty() {
                    field.to_string()
                } else {
                    format!("{key}.{field}")
                },
                "",
                "missing: this key is required here",
            ),
            (None, Some(v)) => ConfigError::new(key.clone(), render_value(v), message),
            (None, None) => ConfigError::new(key.clone(), "", message),
        };
        errs.push(error);
        if path.is_empty() || repaired.contains(&key) {
            return (None, repaired);
        }
        let default = lookup(defaults, &path).cloned();
        if !replace(&mut merged, &path, default) {
            return (None, repaired);
        }
        repaired.push(key);
    }
    (None, repaired)
}
