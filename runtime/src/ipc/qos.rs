//! Every service of a loop has exactly cpsloop's settings, or it is refused.
//!
//! iceoryx2 treats the settings given when opening a service as minimums: a service that
//! another process created first with a deeper buffer, more subscribers or more servers opens
//! fine. Such a service lets a squatter in (a second server answering swap requests) or makes
//! a role map far more shared memory than it needs, so each setting is compared with ours.

use anyhow::{bail, Result};

/// Nodes that may open one service of a loop: its roles, the launcher, a recorder and a few
/// clients.
pub const MAX_NODES: usize = 8;

/// One setting of a service: its name (as iceoryx2's builder calls it), our value, the value
/// the service has.
pub type Setting = (&'static str, usize, usize);

/// Fails naming every setting of `service` that differs from ours.
pub fn require_exact(service: &str, settings: &[Setting]) -> Result<()> {
    let differ: Vec<String> = settings
        .iter()
        .filter(|(_, ours, found)| ours != found)
        .map(|(name, ours, found)| format!("{name} = {found} (cpsloop uses {ours})"))
        .collect();
    if !differ.is_empty() {
        bail!(
            "service {service} was created by another process with other settings: {}; \
             refusing it (if it is a leftover of an old run, `cpsloop clean` removes it)",
            differ.join(", ")
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_the_setting_that_differs() {
        assert!(require_exact("s", &[("a", 1, 1), ("b", 16, 16)]).is_ok());
        let e = require_exact(
            "cpsloop/v/actuator",
            &[("a", 1, 1), ("buffer", 16, 64), ("nodes", 8, 20)],
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("buffer = 64 (cpsloop uses 16), nodes = 20 (cpsloop uses 8)"),
            "{e}"
        );
    }
}
