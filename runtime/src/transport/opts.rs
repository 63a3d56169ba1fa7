//! Which transport carries each data channel, and the Zenoh session's options
//! (`--transport`, `--zenoh-channels`, `--zenoh-connect`, `--zenoh-listen`, `--zenoh-config`),
//! the key file of its frame tags (`--key-file`, [`super::key_file`]),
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
    /// The name in `--transport` (`iceoryx2`, `zenoh`).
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
    /// An option's value that is not allowed.
    #[error("{option} {value:?}: {allowed}")]
    Value {
        /// The option (`--transport`, `--zenoh-channels`, `--link-fault`, …).
        option: &'static str,
        /// The value given.
        value: String,
        /// What is allowed instead.
        allowed: String,
    },
    /// A `--zenoh-config` file that cannot be read or is not a Zenoh configuration.
    #[error("--zenoh-config {path}: {why}")]
    ConfigFile {
        /// The file.
        path: String,
        /// Zenoh's reason.
        why: String,
    },
    /// A key of the Zenoh configuration that cannot be set.
    #[error("zenoh configuration key {key}: {why}")]
    ConfigKey {
        /// The key.
        key: &'static str,
        /// Zenoh's reason.
        why: String,
    },
    /// No free loopback port for the launcher's Zenoh hub.
    #[error("picking a free loopback port for zenoh: {0}")]
    Port(#[from] std::io::Error),
}

/// The transport options of a run or of one role.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct TransportOpts {
    /// The transport of the data channels.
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
    /// The key file of the network channels' frame tags (`--key-file`; without it a role
    /// uses its launcher's run token, [`super::key_file::resolve`]).
    pub key_file: Option<PathBuf>,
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

/// Checks an endpoint's syntax (`tcp/127.0.0.1:7447`, `tcp/[::1]:7447`) and its port (1 to
/// 65535; 0, any free port, only for `--zenoh-listen`).
#[cfg(feature = "zenoh")]
pub fn parse_endpoint(option: &'static str, value: &str) -> Result<String, TransportOptError> {
    let bad = |allowed: String| TransportOptError::Value {
        option,
        value: value.into(),
        allowed,
    };
    value.parse::<zenoh::config::EndPoint>().map_err(|e| {
        bad(format!(
            "a Zenoh endpoint such as tcp/127.0.0.1:7447 ({})",
            zenoh_why(&e)
        ))
    })?;
    super::endpoint::check_port(value, option == "--zenoh-listen").map_err(bad)?;
    Ok(value.to_string())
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
            (
                "--key-file",
                self.key_file.as_ref().map(|p| p.display().to_string()),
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
        if let Some(p) = &self.key_file {
            v.extend(["--key-file".into(), p.display().to_string()]);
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

/// A Zenoh error's text on one line, without the source locations Zenoh appends
/// (` at /…/lib.rs:12.`) or a reason said twice ([`super::endpoint::one_line`]).
pub fn zenoh_why(e: &dyn std::fmt::Display) -> String {
    super::endpoint::one_line(&e.to_string())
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
}
