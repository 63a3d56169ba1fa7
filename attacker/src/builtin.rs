//! Built-in attack profiles, kept as the same TOML a user would write (so `attack show NAME`
//! prints a working starting point).

/// (name, TOML text) of every built-in profile.
pub const BUILTINS: &[(&str, &str)] = &[
    ("none", include_str!("../profiles/none.toml")),
    ("paper", include_str!("../profiles/paper.toml")),
    (
        "paper-strong",
        include_str!("../profiles/paper-strong.toml"),
    ),
    ("bias", include_str!("../profiles/bias.toml")),
    ("replay", include_str!("../profiles/replay.toml")),
    ("dos", include_str!("../profiles/dos.toml")),
    ("delay", include_str!("../profiles/delay.toml")),
    ("sign-flip", include_str!("../profiles/sign-flip.toml")),
    ("random", include_str!("../profiles/random.toml")),
];

/// TOML text of the built-in profile `name`.
pub fn builtin_toml(name: &str) -> Option<&'static str> {
    BUILTINS.iter().find(|(n, _)| *n == name).map(|(_, t)| *t)
}

/// Names of all built-ins.
pub fn builtin_names() -> Vec<&'static str> {
    BUILTINS.iter().map(|(n, _)| *n).collect()
}
