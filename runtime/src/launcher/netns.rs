//! `cpsloop run --netns ROLE=NAME`: a role started in a network namespace of its own, as
//! `ip netns exec NAME <role> …`. `ip` execs the role in place, so the pid the launcher
//! supervises, stops and restarts is the role's. Shared memory is not network-namespaced:
//! the role's iceoryx2 channels and its telemetry still reach the launcher; its Zenoh
//! endpoints are the user's (docs/zenoh.md, "A role in another network namespace").

use std::collections::BTreeMap;
use std::path::Path;

use crate::RoleName;

/// Where `ip netns add NAME` puts a namespace.
const NETNS_DIR: &str = "/run/netns";
/// The longest file name (NAME_MAX), which a namespace's name is under [`NETNS_DIR`].
const NAME_MAX: usize = 255;

/// A bad `--netns` option.
#[derive(Debug, thiserror::Error)]
pub enum NetnsError {
    /// A `--netns` value that is not allowed.
    #[error("--netns {value:?}: {allowed}")]
    Value {
        /// The value given.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A network namespace that does not exist.
    #[error("--netns {role}={name}: no network namespace {name} ({path} does not exist; `ip netns add {name}` makes one)")]
    Missing {
        /// The role to start in it.
        role: &'static str,
        /// The namespace's name.
        name: String,
        /// The file it would be.
        path: String,
    },
}

fn bad(value: &str, allowed: impl Into<String>) -> NetnsError {
    NetnsError::Value {
        value: value.into(),
        allowed: allowed.into(),
    }
}

/// Parses one `ROLE=NAME` (ROLE plant, attacker or controller; NAME a namespace's name).
pub fn parse_netns(arg: &str) -> Result<(RoleName, String), NetnsError> {
    let Some((role, name)) = arg.split_once('=') else {
        return Err(bad(arg, "ROLE=NAME, e.g. controller=edge"));
    };
    let role: RoleName = role
        .parse()
        .map_err(|_| bad(arg, "ROLE is one of plant, attacker, controller"))?;
    check_name(name).map_err(|why| bad(arg, why))?;
    Ok((role, name.to_string()))
}

/// What `ip netns` accepts, and a little less: 1 to 255 of `A-Z a-z 0-9 . _ -`, not `.` or
/// `..`, not starting with `-` (which `ip` would read as an option).
fn check_name(name: &str) -> Result<(), String> {
    let allowed = "NAME is 1 to 255 letters, digits, '.', '_' or '-', not starting with '-' \
                   and not . or ..";
    let chars_ok = name
        .bytes()
        .all(|b| b.is_ascii_alphanumeric() || matches!(b, b'.' | b'_' | b'-'));
    if name.is_empty()
        || name.len() > NAME_MAX
        || !chars_ok
        || name.starts_with('-')
        || name == "."
        || name == ".."
    {
        return Err(allowed.into());
    }
    Ok(())
}

/// The roles placed in a network namespace (the others stay in the launcher's).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct NetnsMap(BTreeMap<&'static str, String>);

impl NetnsMap {
    /// The placement of `pairs`, refusing a role given twice.
    pub fn new(pairs: &[(RoleName, String)]) -> Result<Self, NetnsError> {
        let mut map = BTreeMap::new();
        for (role, name) in pairs {
            if let Some(first) = map.insert(role.name(), name.clone()) {
                return Err(bad(
                    &format!("{}={name}", role.name()),
                    format!(
                        "the {} is placed in {first} already (one namespace per role)",
                        role.name()
                    ),
                ));
            }
        }
        Ok(Self(map))
    }

    /// The namespace of `role`, if it has one.
    pub fn of(&self, role: RoleName) -> Option<&str> {
        self.0.get(role.name()).map(String::as_str)
    }

    /// True when `role` shares the attacker's network (the launcher's loopback Zenoh
    /// endpoint, on the attacker, reaches it).
    pub fn shares_attackers_net(&self, role: RoleName) -> bool {
        self.of(role) == self.of(RoleName::Attacker)
    }

    /// Fails when a namespace does not exist (rather than a role failing to start).
    pub fn check_exist(&self) -> Result<(), NetnsError> {
        self.check_exist_in(Path::new(NETNS_DIR))
    }

    fn check_exist_in(&self, dir: &Path) -> Result<(), NetnsError> {
        for (&role, name) in &self.0 {
            let path = dir.join(name);
            if !path.exists() {
                return Err(NetnsError::Missing {
                    role,
                    name: name.clone(),
                    path: path.display().to_string(),
                });
            }
        }
        Ok(())
    }

    /// Role → namespace, for summary.json (empty when every role is in the launcher's).
    pub fn describe(&self) -> BTreeMap<String, String> {
        self.0
            .iter()
            .map(|(r, n)| (r.to_string(), n.clone()))
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn roles_and_names_are_checked() {
        assert_eq!(
            parse_netns("controller=edge-1").ok(),
            Some((RoleName::Controller, "edge-1".into()))
        );
        for (arg, says) in [
            ("controller", "ROLE=NAME"),
            ("launcher=x", "one of plant, attacker, controller"),
            ("plant=", "1 to 255"),
            ("plant=a/b", "letters, digits"),
            ("plant=..", "not . or .."),
            ("plant=-n", "not starting with '-'"),
            ("plant=a b", "letters, digits"),
        ] {
            let e = parse_netns(arg).unwrap_err().to_string();
            assert!(
                e.starts_with(&format!("--netns {arg:?}: ")) && e.contains(says),
                "{arg}: {e}"
            );
        }
        assert!(parse_netns(&format!("plant={}", "n".repeat(256))).is_err());
    }

    #[test]
    fn a_role_placed_twice_is_refused_and_the_hub_is_the_attackers_net() {
        let e = NetnsMap::new(&[
            (RoleName::Controller, "a".into()),
            (RoleName::Controller, "b".into()),
        ])
        .unwrap_err()
        .to_string();
        assert_eq!(
            e,
            "--netns \"controller=b\": the controller is placed in a already (one namespace \
             per role)"
        );
        let m = NetnsMap::new(&[(RoleName::Controller, "edge".into())]).expect("one role");
        assert_eq!(m.of(RoleName::Controller), Some("edge"));
        assert!(m.shares_attackers_net(RoleName::Plant));
        assert!(!m.shares_attackers_net(RoleName::Controller));
        assert_eq!(
            m.describe(),
            BTreeMap::from([("controller".to_string(), "edge".to_string())])
        );
        let dir = tempfile::tempdir().expect("tempdir");
        let e = m.check_exist_in(dir.path()).unwrap_err().to_string();
        assert!(e.contains("no network namespace edge"), "{e}");
        std::fs::write(dir.path().join("edge"), b"").expect("write");
        assert!(m.check_exist_in(dir.path()).is_ok());
    }
}
