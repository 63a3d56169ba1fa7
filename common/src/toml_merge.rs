//! Deep merge of TOML tables: user files and CLI options override defaults key by key.

use toml::Value;

/// Merges `over` into `base`: tables merge recursively, every other value replaces. A table
/// whose `kind` (the tag of a variant) differs from the base's replaces it whole, so fields of
/// the old variant do not leak into the new one.
pub fn merge(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Table(b), Value::Table(o))
            if b.get("kind").is_none()
                || o.get("kind").is_none()
                || b.get("kind") == o.get("kind") =>
        {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, o) => *b = o,
    }
}

/// Sets a dotted key (`controller.preset`) to `value`, creating tables on the way.
pub fn set_path(root: &mut Value, dotted: &str, value: Value) {
    let mut cur = root;
    let parts: Vec<&str> = dotted.split('.').collect();
    for (i, p) in parts.iter().enumerate() {
        if !cur.is_table() {
            *cur = Value::Table(Default::default());
        }
        let Value::Table(t) = cur else { return };
        if i + 1 == parts.len() {
            t.insert((*p).to_string(), value);
            return;
        }
        cur = t
            .entry((*p).to_string())
            .or_insert_with(|| Value::Table(Default::default()));
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn merges_nested_and_sets_paths() {
        let mut base: Value = toml::from_str("a = 1\n[b]\nc = 2\nd = 3").unwrap();
        merge(&mut base, toml::from_str("[b]\nc = 5").unwrap());
        set_path(&mut base, "e.f", Value::Integer(7));
        assert_eq!(base["a"].as_integer(), Some(1));
        assert_eq!(base["b"]["c"].as_integer(), Some(5));
        assert_eq!(base["b"]["d"].as_integer(), Some(3));
        assert_eq!(base["e"]["f"].as_integer(), Some(7));
        let mut tagged: Value = toml::from_str("[s]\nkind = \"a\"\nx = 1").unwrap();
        merge(
            &mut tagged,
            toml::from_str("[s]\nkind = \"b\"\ny = 2").unwrap(),
        );
        assert!(tagged["s"].get("x").is_none());
        assert_eq!(tagged["s"]["y"].as_integer(), Some(2));
    }
}
