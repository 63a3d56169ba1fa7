//! iceoryx2 service names of one loop: `cpsloop/<loop id>/<channel>`.

/// The data and telemetry channels of a loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Channel {
    /// plant → attacker: true state.
    SensorTrue,
    /// attacker → controller: attacked state.
    SensorAttacked,
    /// controller → attacker: command.
    Command,
    /// attacker → plant: command + injected ϱ_u.
    Actuator,
    /// plant → launcher and recorder: the plant's telemetry batches.
    TelemetryPlant,
    /// attacker → launcher and recorder: the attacker's telemetry batches.
    TelemetryAttacker,
    /// controller → launcher and recorder: the controller's telemetry batches.
    TelemetryController,
}

impl Channel {
    /// Every channel, data channels first.
    pub const ALL: [Channel; 7] = [
        Self::SensorTrue,
        Self::SensorAttacked,
        Self::Command,
        Self::Actuator,
        Self::TelemetryPlant,
        Self::TelemetryAttacker,
        Self::TelemetryController,
    ];

    /// The role that publishes on the channel (the only publisher it may have).
    pub fn publisher_role(self) -> &'static str {
        match self {
            Self::SensorTrue | Self::TelemetryPlant => "plant",
            Self::SensorAttacked | Self::Actuator | Self::TelemetryAttacker => "attacker",
            Self::Command | Self::TelemetryController => "controller",
        }
    }

    /// The roles that may subscribe to the channel.
    pub fn subscriber_roles(self) -> &'static [&'static str] {
        match self {
            Self::SensorTrue | Self::Command => &["attacker"],
            Self::SensorAttacked => &["controller"],
            Self::Actuator => &["plant"],
            Self::TelemetryPlant | Self::TelemetryAttacker | Self::TelemetryController => {
                &["launcher", RECORDER_ROLE]
            }
        }
    }

    /// The channel's part of the service name, after `cpsloop/<loop id>/`.
    pub fn suffix(self) -> &'static str {
        match self {
            Self::SensorTrue => "sensor/true",
            Self::SensorAttacked => "sensor/attacked",
            Self::Command => "command",
            Self::Actuator => "actuator",
            Self::TelemetryPlant => "telemetry/plant",
            Self::TelemetryAttacker => "telemetry/attacker",
            Self::TelemetryController => "telemetry/controller",
        }
    }
}

/// Node role of `cpsloop record --loop` and of a role's `--record` thread: a subscriber of
/// the telemetry channels only (on a data channel it would count as the peer a role waits
/// for).
pub const RECORDER_ROLE: &str = "recorder";

/// Node role of the launcher (`cpsloop run`).
pub const LAUNCHER_ROLE: &str = "launcher";

/// True when `name` is the node name of some loop's launcher.
pub fn is_launcher_node(name: &str) -> bool {
    name.strip_prefix(ROOT)
        .and_then(|r| r.strip_prefix('/'))
        .and_then(|r| r.split_once('/'))
        .is_some_and(|(_, rest)| rest.split('@').next() == Some(LAUNCHER_ROLE))
}

/// First component of every name of every loop.
pub const ROOT: &str = "cpsloop";

/// Prefix of every service and node name of loop `loop_id` (every loop when None):
/// `cpsloop/<loop id>/` (`cpsloop/`).
pub fn loop_prefix(loop_id: Option<&str>) -> String {
    match loop_id {
        Some(id) => format!("{ROOT}/{id}/"),
        None => format!("{ROOT}/"),
    }
}

/// Service name of `channel` in loop `loop_id`.
pub fn service_name(loop_id: &str, channel: Channel) -> String {
    format!("{ROOT}/{loop_id}/{}", channel.suffix())
}

/// Suffix of a loop's hot-swap (request-response) service.
pub const CONTROL_PROFILE: &str = "control/profile";

/// Name of the hot-swap service of loop `loop_id`.
pub fn control_service_name(loop_id: &str) -> String {
    format!("{ROOT}/{loop_id}/{CONTROL_PROFILE}")
}

/// Node name of `role` in loop `loop_id` (what `iox2 node list` shows); a role started by a
/// launcher carries the launcher's run token after an `@`.
pub fn node_name(loop_id: &str, role: &str, token: Option<&str>) -> String {
    match token {
        Some(t) => format!("{ROOT}/{loop_id}/{role}@{t}"),
        None => format!("{ROOT}/{loop_id}/{role}"),
    }
}

/// The role of a node name of loop `loop_id` and its token (None without one), or None when
/// the name is not of that loop.
pub fn node_role<'a>(loop_id: &str, name: &'a str) -> Option<(&'a str, Option<&'a str>)> {
    let rest = name.strip_prefix(ROOT)?.strip_prefix('/')?;
    let rest = rest.strip_prefix(loop_id)?.strip_prefix('/')?;
    Some(match rest.split_once('@') {
        Some((role, token)) => (role, Some(token)),
        None => (rest, None),
    })
}

/// Node name of an `attack set` client of loop `loop_id` in process `pid`: outside the loop's
/// prefix, since a launcher refuses a loop id that has live nodes.
pub fn swap_client_node_name(loop_id: &str, pid: u32) -> String {
    format!("{ROOT}-attack-set/{loop_id}/{pid}")
}

/// Checks a loop id: 1..=64 characters of [A-Za-z0-9_-].
pub fn validate_loop_id(id: &str) -> Result<(), crate::ConfigError> {
    let ok = !id.is_empty()
        && id.len() <= 64
        && id
            .chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '-' || c == '_');
    if ok {
        Ok(())
    } else {
        Err(crate::ConfigError::new(
            "--loop",
            format!("{id:?}"),
            "1 to 64 characters of A-Z a-z 0-9 - _",
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_carry_the_loop_id() {
        assert_eq!(service_name("a1", Channel::Command), "cpsloop/a1/command");
        let names: std::collections::HashSet<_> =
            Channel::ALL.iter().map(|c| service_name("x", *c)).collect();
        assert_eq!(names.len(), Channel::ALL.len());
        assert!(validate_loop_id("run-7_b").is_ok());
        assert!(validate_loop_id("a/b").is_err());
        assert!(validate_loop_id("").is_err());
    }

    #[test]
    fn node_names_carry_the_role_and_the_token() {
        let with = node_name("v", "plant", Some("ab12"));
        assert_eq!(with, "cpsloop/v/plant@ab12");
        assert_eq!(node_role("v", &with), Some(("plant", Some("ab12"))));
        assert_eq!(
            node_role("v", "cpsloop/v/attacker"),
            Some(("attacker", None))
        );
        assert_eq!(node_role("v", "cpsloop/vv/attacker"), None);
        assert_eq!(node_role("v", "rogue"), None);
        for c in Channel::ALL {
            assert!(!c.subscriber_roles().contains(&c.publisher_role()));
        }
        assert!(is_launcher_node("cpsloop/v/launcher@ab12"));
        assert!(is_launcher_node("cpsloop/v/launcher"));
        assert!(!is_launcher_node("cpsloop/v/recorder@ab12"));
        assert!(!is_launcher_node("rogue/launcher"));
        // A recorder may read telemetry, never a data channel (it would stand in for a peer).
        assert!(Channel::TelemetryPlant
            .subscriber_roles()
            .contains(&RECORDER_ROLE));
        assert!(!Channel::Actuator
            .subscriber_roles()
            .contains(&RECORDER_ROLE));
    }
}
