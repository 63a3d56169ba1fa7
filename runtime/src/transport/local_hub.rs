//! The Zenoh endpoints a launcher hands its roles on one host: the attacker listens on a
//! loopback hub, the plant and the controller connect to it.

use cpsloop_common::naming::Channel;

use super::opts::{TransportOptError, TransportOpts, DATA_CHANNELS};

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

// Beside the options' tests, which need Zenoh.
#[cfg(all(test, feature = "zenoh"))]
mod tests {
    use super::*;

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
