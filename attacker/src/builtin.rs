//! Built-in attack profiles, kept as the same TOML a user would write (so `attack show NAME`
//! prints a working starting point).

/// (name, TOML text) of every built-in profile.
pub const BUILTINS: &[(&str, &str)] = &[
    ("none", include_str!("../profiles/none.toml")),
    ("paper", include_str!("../profiles/paper.toml")),
];

/// TOML text of the built-in profile `name`.
pub fn builtin_toml(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Names of all built-ins.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|(n, _)| *n).collect()
}
