//! Which transport carries each data channel, and the Zenoh session's options
//! (`--transport`, `--zenoh-channels`, `--zenoh-connect`, `--zenoh-listen`, `--zenoh-config`),
//! and the faults asked for on Zenoh links (`--link-fault`, [`super::link_fault`];
//! docs/zenoh.md). The options exist in every build; a build without the `zenoh` feature
//! refuses them by name ([`NOT_BUILT`]).

use std::path::PathBuf;

use cpsloop_common::naming::Channel;

use super::link_fault::LinkFault;

/// The transport of a loop's data channels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum TransportKind {
    /// iceoryx2 shared memory: all roles on one host.
    #[default]
    Iceoryx2,
    /// Zenoh over TCP/UDP: roles on any hosts that reach each other.
    Zenoh,
}

impl TransportKind {
    pub fn name(self) -> &'static str {
        match self {
            Self::Iceoryx2 => "iceoryx2",
            Self::Zenoh => "zenoh",
        }
    }
}

/// A bad transport option.
#[derive(Debug, thiserror::Error)]
pub enum TransportOptError {
    #[error("{option} {value:?}: {allowed}")]
    Value {
        option: &'static str,
        value: String,
        allowed: String,
    },
    #[error("--zenoh-config {path}: {why}")]
    ConfigFile { path: String, why: String },
    #[error("zenoh configuration key {key}: {why}")]
    ConfigKey { key: &'static str, why: String },
    #[error("picking a free loopback port for zenoh: {0}")]
    Port(#[from] std::io::Error),
}

/// The transport options of a run or of one role.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TransportOpts {
    pub kind: TransportKind,
    /// With [`TransportKind::Iceoryx2`]: the data channels that go over Zenoh instead (a
    /// mixed deployment; the other channels stay on iceoryx2).
    pub zenoh_channels: Vec<Channel>,
    /// Endpoints the Zenoh session connects to (`tcp/HOST:PORT`).
    pub connect: Vec<String>,
    /// Endpoints the Zenoh session listens on.
    pub listen: Vec<String>,
    /// Zenoh's own JSON5 configuration file (mode, scouting, access control, TLS).
    pub config: Option<PathBuf>,
    /// Loss and delay injected on the sending side of Zenoh channels (`--link-fault`).
    pub faults: Vec<(Channel, LinkFault)>,
}

/// The channels a role's data may travel on (telemetry stays on iceoryx2).
pub const DATA_CHANNELS: [Channel; 4] = [
    Channel::SensorTrue,
    Channel::SensorAttacked,
    Channel::Command,
    Channel::Actuator,
];

/// Parses a data channel's name (`sensor/true`, `sensor/attacked`, `command`, `actuator`).
pub fn parse_data_channel(name: &str) -> Result<Channel, TransportOptError> {
    DATA_CHANNELS
        .into_iter()
        .find(|c| c.suffix() == name)
        .ok_or_else(|| TransportOptError::Value {
            option: "--zenoh-channels",
            value: name.into(),
            allowed: format!("one of {}", DATA_CHANNELS.map(|c| c.suffix()).join(", ")),
        })
}

/// Checks an endpoint's syntax (`tcp/127.0.0.1:7447`, `tcp/[::1]:7447`).
#[cfg(feature = "zenoh")]
pub fn parse_endpoint(option: &'static str, value: &str) -> Result<String, TransportOptError> {
    value
        .parse::<zenoh::config::EndPoint>()
        .map(|_| value.to_string())
        .map_err(|e| TransportOptError::Value {
            option,
            value: value.into(),
            allowed: format!(
                "a Zenoh endpoint such as tcp/127.0.0.1:7447 ({})",
                zenoh_why(&e)
            ),
        })
}

/// Without the `zenoh` feature no endpoint can be used: the option is refused by name.
#[cfg(not(feature = "zenoh"))]
pub fn parse_endpoint(option: &'static str, value: &str) -> Result<String, TransportOptError> {
    Err(TransportOptError::Value {
        option,
        value: value.into(),
        allowed: NOT_BUILT.into(),
    })
}

/// Why a Zenoh option or channel is refused by a build without the `zenoh` feature.
pub const NOT_BUILT: &str = "this build of cpsloop has no Zenoh transport (build it with \
                             `--features zenoh`; the `cpsloop` package has it by default)";

impl TransportOpts {
    /// True when `channel` travels over Zenoh.
    pub fn on_zenoh(&self, channel: Channel) -> bool {
        self.kind == TransportKind::Zenoh || self.zenoh_channels.contains(&channel)
    }

    /// True when any of `channels` travels over Zenoh (the role then opens a session).
    pub fn any_on_zenoh(&self, channels: &[Channel]) -> bool {
        channels.iter().any(|&c| self.on_zenoh(c))
    }

    /// The fault injected on `channel`'s link, if any.
    pub fn fault(&self, channel: Channel) -> Option<LinkFault> {
        self.faults
            .iter()
            .find(|(c, _)| *c == channel)
            .map(|(_, f)| *f)
    }

    /// Fails when Zenoh options are given but no data channel travels over Zenoh, or a fault
    /// is on a channel that does not (or on one channel twice).
    pub fn validate(&self) -> Result<(), TransportOptError> {
        for (i, (c, f)) in self.faults.iter().enumerate() {
            let bad = |allowed: &str| TransportOptError::Value {
                option: "--link-fault",
                value: fault_arg(*c, f),
                allowed: allowed.into(),
            };
            if !self.on_zenoh(*c) {
                return Err(bad(
                    "only on a channel that travels over Zenoh (--transport zenoh or \
                     --zenoh-channels): it emulates a network link",
                ));
            }
            if self.faults[..i].iter().any(|(d, _)| d == c) {
                return Err(bad("one --link-fault per channel"));
            }
        }
        if self.any_on_zenoh(&DATA_CHANNELS) {
            if cfg!(not(feature = "zenoh")) {
                return Err(TransportOptError::Value {
                    option: if self.kind == TransportKind::Zenoh {
                        "--transport"
                    } else {
                        "--zenoh-channels"
                    },
                    value: if self.kind == TransportKind::Zenoh {
                        "zenoh".into()
                    } else {
                        self.zenoh_channels
                            .iter()
                            .map(|c| c.suffix())
                            .collect::<Vec<_>>()
                            .join(",")
                    },
                    allowed: NOT_BUILT.into(),
                });
            }
            return Ok(());
        }
        let given = [
            ("--zenoh-connect", self.connect.first().cloned()),
            ("--zenoh-listen", self.listen.first().cloned()),
            (
                "--zenoh-config",
                self.config.as_ref().map(|p| p.display().to_string()),
            ),
        ];
        match given.into_iter().find_map(|(o, v)| v.map(|v| (o, v))) {
            Some((option, value)) => Err(TransportOptError::Value {
                option,
                value,
                allowed: "only with --transport zenoh or --zenoh-channels".into(),
            }),
            None => Ok(()),
        }
    }

    /// The options as a role's command line (without endpoints, which are per role).
    pub fn common_args(&self) -> Vec<String> {
        let mut v = vec!["--transport".to_string(), self.kind.name().to_string()];
        if !self.zenoh_channels.is_empty() {
            let names: Vec<&str> = self.zenoh_channels.iter().map(|c| c.suffix()).collect();
            v.extend(["--zenoh-channels".into(), names.join(",")]);
        }
        if let Some(p) = &self.config {
            v.extend(["--zenoh-config".into(), p.display().to_string()]);
        }
        for (c, f) in &self.faults {
            v.extend(["--link-fault".into(), fault_arg(*c, f)]);
        }
        v
    }

    /// Fails when a fault drops frames in lockstep (where one lost frame stalls the loop).
    pub fn check_faults_in(&self, realtime: bool) -> Result<(), TransportOptError> {
        match self.faults.iter().find(|(_, f)| f.loss > 0.0) {
            Some((c, f)) if !realtime => Err(TransportOptError::Value {
                option: "--link-fault",
                value: fault_arg(*c, f),
                allowed: "loss only with --mode realtime (lockstep waits for every frame; \
                          a delay alone is allowed)"
                    .into(),
            }),
            _ => Ok(()),
        }
    }
}

/// `--link-fault`'s value for `fault` on `channel` (as [`super::link_fault::parse_link_fault`]
/// reads it).
pub fn fault_arg(channel: Channel, f: &LinkFault) -> String {
    format!(
        "{}:loss={},delay={}ns,seed={}",
        channel.suffix(),
        f.loss,
        f.delay.as_nanos(),
        f.seed
    )
}

/// What a launcher passes its roles: on one host the attacker (the peer of both others)
/// listens on `hub`, a loopback endpoint, and the plant and the controller connect to it.
pub struct LocalHub(pub Option<String>);

impl LocalHub {
    /// A free loopback TCP port when any data channel is on Zenoh.
    pub fn pick(opts: &TransportOpts) -> Result<Self, TransportOptError> {
        opts.validate()?;
        if !opts.any_on_zenoh(&DATA_CHANNELS) {
            return Ok(Self(None));
        }
        let port = std::net::TcpListener::bind("127.0.0.1:0")?
            .local_addr()?
            .port();
        Ok(Self(Some(format!("tcp/127.0.0.1:{port}"))))
    }

    /// The transport options of role `role` (`plant`, `attacker`, `controller`); `with_hub`
    /// when it shares the attacker's network namespace (the hub then reaches it). The
    /// attacker does not connect to the endpoints it listens on.
    pub fn role_args(&self, opts: &TransportOpts, role: &str, with_hub: bool) -> Vec<String> {
        let mut v = opts.common_args();
        let attacker = role == "attacker";
        let hub = self.0.as_ref().filter(|_| with_hub || attacker);
        if attacker {
            for e in hub.into_iter().chain(&opts.listen) {
                v.extend(["--zenoh-listen".into(), e.clone()]);
            }
        } else if let Some(hub) = hub {
            v.extend(["--zenoh-connect".into(), hub.clone()]);
        }
        for e in &opts.connect {
            if !(attacker && opts.listen.contains(e)) {
                v.extend(["--zenoh-connect".into(), e.clone()]);
            }
        }
        v
    }

    /// Fails when `role`, not in the attacker's network namespace (by the option
    /// `--netns {placed}`), has channels on Zenoh and no `--zenoh-connect` endpoint.
    pub fn check_reachable(
        &self,
        opts: &TransportOpts,
        role: &str,
        placed: &str,
        with_hub: bool,
    ) -> Result<(), TransportOptError> {
        let channels = role_channels(role);
        if self.0.is_none() || with_hub || !opts.any_on_zenoh(channels) || !opts.connect.is_empty()
        {
            return Ok(());
        }
        let names: Vec<&str> = channels
            .iter()
            .filter(|&&c| opts.on_zenoh(c))
            .map(|c| c.suffix())
            .collect();
        Err(TransportOptError::Value {
            option: "--netns",
            value: placed.into(),
            allowed: format!(
                "the {role}'s {} travel over Zenoh, and the launcher's loopback endpoint on the \
                 attacker is not reachable from another network namespace: give \
                 --zenoh-listen (an address of the attacker's namespace the {role} reaches) \
                 and --zenoh-connect (that address)",
                names.join(", ")
            ),
        })
    }
}

/// The data channels of `role` (the attacker's are all four).
pub fn role_channels(role: &str) -> &'static [Channel] {
    match role {
        "plant" => &[Channel::SensorTrue, Channel::Actuator],
        "controller" => &[Channel::SensorAttacked, Channel::Command],
        _ => &DATA_CHANNELS,
    }
}

/// A Zenoh error's text without the source location Zenoh appends (` at /…/lib.rs:12.`).
pub fn zenoh_why(e: &dyn std::fmt::Display) -> String {
    let text = e.to_string();
    match text.rfind(" at /") {
        Some(i) => text[..i].to_string(),
        None => text,
    }
}

#[cfg(all(test, not(feature = "zenoh")))]
mod without_zenoh {
    use super::*;

    #[test]
    fn a_build_without_zenoh_refuses_its_options_by_name() {
        let all = TransportOpts {
            kind: TransportKind::Zenoh,
            ..Default::default()
        };
        let e = all.validate().unwrap_err().to_string();
        assert!(
            e.starts_with("--transport \"zenoh\"") && e.contains("--features zenoh"),
            "{e}"
        );
        let one = TransportOpts {
            zenoh_channels: vec![Channel::Command],
            ..Default::default()
        };
        let e = one.validate().unwrap_err().to_string();
        assert!(e.starts_with("--zenoh-channels \"command\""), "{e}");
        let e = parse_endpoint("--zenoh-connect", "tcp/127.0.0.1:7447").unwrap_err();
        assert!(e.to_string().contains("--features zenoh"), "{e}");
    }
}

// The options' tests need Zenoh's endpoint parser and configuration.
#[cfg(all(test, feature = "zenoh"))]
mod tests {
    use super::*;

    #[test]
    fn channels_and_endpoints_are_checked_by_name() {
        assert_eq!(parse_data_channel("command").ok(), Some(Channel::Command));
        let e = parse_data_channel("telemetry/plant")
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("--zenoh-channels") && e.contains("sensor/attacked"),
            "{e}"
        );
        assert!(parse_endpoint("--zenoh-connect", "tcp/127.0.0.1:7447").is_ok());
        let e = parse_endpoint("--zenoh-connect", "127.0.0.1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("--zenoh-connect") && e.contains("tcp/"), "{e}");
        assert!(!e.contains(".rs:"), "no source location of Zenoh's: {e}");
    }

    #[test]
    fn a_mixed_deployment_puts_only_the_named_channels_on_zenoh() {
        let o = TransportOpts {
            zenoh_channels: vec![Channel::Command],
            ..Default::default()
        };
        assert!(o.on_zenoh(Channel::Command) && !o.on_zenoh(Channel::Actuator));
        assert_eq!(
            o.common_args(),
            ["--transport", "iceoryx2", "--zenoh-channels", "command"]
        );
        let all = TransportOpts {
            kind: TransportKind::Zenoh,
            listen: vec!["tcp/127.0.0.1:0".into()],
            ..Default::default()
        };
        assert!(DATA_CHANNELS.iter().all(|&c| all.on_zenoh(c)));
        assert!(all.zenoh_config().is_ok());
        let stray = TransportOpts {
            connect: vec!["tcp/127.0.0.1:7447".into()],
            ..Default::default()
        };
        let e = stray.validate().unwrap_err().to_string();
        assert!(
            e.contains("--zenoh-connect") && e.contains("--transport zenoh"),
            "{e}"
        );
    }

    #[test]
    fn link_faults_reach_the_roles_and_only_zenoh_channels() {
        let faults =
            super::super::link_fault::parse_link_fault("command:loss=0.01,delay=5ms").unwrap();
        let o = TransportOpts {
            zenoh_channels: vec![Channel::Command],
            faults: faults.clone(),
            ..Default::default()
        };
        assert!(o.validate().is_ok());
        let args = o.common_args();
        let given = &args[args.len() - 1];
        assert_eq!(
            super::super::link_fault::parse_link_fault(given).unwrap(),
            faults,
            "{given}"
        );
        let e = o.check_faults_in(false).unwrap_err().to_string();
        assert!(e.contains("--link-fault") && e.contains("realtime"), "{e}");
        assert!(o.check_faults_in(true).is_ok());
        let off = TransportOpts {
            faults: super::super::link_fault::parse_link_fault("actuator:delay=1ms").unwrap(),
            ..o.clone()
        };
        let e = off.validate().unwrap_err().to_string();
        assert!(e.contains("actuator") && e.contains("Zenoh"), "{e}");
        let twice = TransportOpts {
            faults: [faults.clone(), faults].concat(),
            ..o
        };
        let e = twice.validate().unwrap_err().to_string();
        assert!(e.contains("one --link-fault per channel"), "{e}");
    }

    #[test]
    fn a_role_in_another_namespace_connects_only_where_told() {
        let hub = LocalHub(Some("tcp/127.0.0.1:9".into()));
        let far = "tcp/10.0.0.1:7447".to_string();
        let mixed = TransportOpts {
            zenoh_channels: vec![Channel::SensorAttacked, Channel::Command],
            ..Default::default()
        };
        let e = hub
            .check_reachable(&mixed, "controller", "controller=edge", false)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--netns \"controller=edge\": the controller's sensor/attacked, command")
                && e.contains("--zenoh-connect"),
            "{e}"
        );
        assert!(
            hub.check_reachable(&mixed, "plant", "plant=edge", false)
                .is_ok(),
            "on iceoryx2"
        );
        assert!(hub.check_reachable(&mixed, "controller", "", true).is_ok());
        let told = TransportOpts {
            listen: vec![far.clone()],
            connect: vec![far.clone()],
            ..mixed
        };
        assert!(hub
            .check_reachable(&told, "controller", "controller=edge", false)
            .is_ok());
        let common = [
            "--transport",
            "iceoryx2",
            "--zenoh-channels",
            "sensor/attacked,command",
        ];
        let args = |role, with_hub| hub.role_args(&told, role, with_hub);
        assert_eq!(
            args("controller", false),
            [&common[..], &["--zenoh-connect", far.as_str()]].concat()
        );
        assert_eq!(
            args("plant", true),
            [
                &common[..],
                &[
                    "--zenoh-connect",
                    "tcp/127.0.0.1:9",
                    "--zenoh-connect",
                    far.as_str()
                ]
            ]
            .concat()
        );
        assert_eq!(
            args("attacker", true),
            [
                &common[..],
                &[
                    "--zenoh-listen",
                    "tcp/127.0.0.1:9",
                    "--zenoh-listen",
                    far.as_str()
                ]
            ]
            .concat()
        );
    }
}
