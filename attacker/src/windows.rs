//! Time windows that are already over: windows count seconds of the run, not time since the
//! profile came into force, so a profile swapped in late can have components that never act
//! (a replay whose record window is past records nothing, and x̌ = x while it "plays").

use std::fmt;

use cpsloop_common::error::Sig;
use cpsloop_common::profile::{AttackComponent, AttackProfileSpec, Window};

/// One window of a profile that ends at or before the time the profile comes into force.
#[derive(Debug, Clone, PartialEq)]
pub struct PastWindow {
    /// 1-based position of the component in the profile.
    pub(crate) component: usize,
    /// The component's `kind`.
    pub(crate) kind: &'static str,
    /// `window`, or `record` / `play` of a replay.
    pub(crate) key: &'static str,
    /// Start of the window, in seconds.
    pub(crate) start: f64,
    /// End of the window, in seconds.
    pub(crate) end: f64,
    /// When the profile comes into force.
    pub(crate) t_now: f64,
}

impl fmt::Display for PastWindow {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "component {} ({}): {} = [{}, {}) s is over at t = {} s, so it never acts",
            self.component,
            self.kind,
            self.key,
            Sig(self.start),
            Sig(self.end),
            Sig(self.t_now)
        )?;
        if self.key == "record" {
            write!(f, " (nothing is recorded: x̌ = x while it plays)")?;
        }
        Ok(())
    }
}

/// The windows of `profile` entirely in the past when it comes into force at `t_now` (a
/// window without `end` is never over).
pub fn windows_in_past(profile: &AttackProfileSpec, t_now: f64) -> Vec<PastWindow> {
    let mut out = Vec::new();
    for (i, c) in profile.components.iter().enumerate() {
        let mut check = |key: &'static str, w: &Window| {
            if let Some(end) = w.end.filter(|&e| e <= t_now) {
                out.push(PastWindow {
                    component: i + 1,
                    kind: c.kind(),
                    key,
                    start: w.start,
                    end,
                    t_now,
                });
            }
        };
        match c {
            AttackComponent::Replay { record, play } => {
                check("record", record);
                check("play", play);
            }
            AttackComponent::SensorScale { window, .. }
            | AttackComponent::SensorBias { window, .. }
            | AttackComponent::RandomScale { window, .. }
            | AttackComponent::Delay { window, .. }
            | AttackComponent::Dos { window, .. }
            | AttackComponent::ActuatorInject { window, .. } => {
                if let Some(w) = window {
                    check("window", w);
                }
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn profile(text: &str) -> AttackProfileSpec {
        AttackProfileSpec::from_toml(text).expect("a profile")
    }

    #[test]
    fn the_builtin_replay_swapped_in_at_70_s_has_nothing_to_record() {
        let replay = crate::builtin_profile("replay").expect("built-in");
        let past = windows_in_past(&replay, 70.0);
        assert_eq!(past.len(), 1, "{past:?}");
        assert_eq!(
            (past[0].key, past[0].start, past[0].end),
            ("record", 10.0, 14.0)
        );
        assert!(past[0]
            .to_string()
            .contains("record = [10, 14) s is over at t = 70 s"));
        // Before its record window ends, nothing is over.
        assert!(windows_in_past(&replay, 8.0).is_empty());
        assert!(windows_in_past(&replay, 13.9).is_empty());
    }

    #[test]
    fn windows_ending_at_or_before_the_swap_are_listed_open_ones_never() {
        let p = profile(
            r#"name = "w"
[[component]]
kind = "sensor_bias"
b = "0.1"
window = { start = 1.0, end = 5.0 }
[[component]]
kind = "actuator_inject"
rho = "1"
window = { start = 2.0 }
[[component]]
kind = "dos"
window = { start = 3.0, end = 6.0 }
[[component]]
kind = "sensor_scale"
a = "0.1"
"#,
        );
        let past = windows_in_past(&p, 5.0);
        assert_eq!(past.len(), 1);
        assert_eq!((past[0].component, past[0].kind), (1, "sensor_bias"));
        let later: Vec<usize> = windows_in_past(&p, 100.0)
            .iter()
            .map(|w| w.component)
            .collect();
        assert_eq!(later, [1, 3]);
    }
}
