//! The checks of `cpsloop run`'s options that need the machine, made before anything of the
//! run exists: `--timeout`, the `--zenoh-config` file (read and parsed), each
//! `--zenoh-listen` endpoint of the attacker (bound and released at once) and each
//! `--zenoh-connect` endpoint of another host (a TCP connection tried), the `--key-file`
//! (read, mode 0600). A bad one is refused
//! in one line naming the option, its value and what is allowed; no role has started and no
//! folder was created (docs/zenoh.md "Checked before the roles start").

use std::net::{SocketAddr, TcpListener, TcpStream, ToSocketAddrs, UdpSocket};
use std::time::Duration;

use super::netns::NetnsMap;
use super::RunArgs;
use crate::transport::opts::{TransportOptError, TransportOpts, DATA_CHANNELS};
use crate::RoleName;

/// How long a `--zenoh-connect` endpoint may take to accept a TCP connection before the run.
pub const CONNECT_PROBE: Duration = Duration::from_secs(2);

/// The largest `--zenoh-config` file read.
pub const MAX_CONFIG_BYTES: u64 = 1 << 20;

/// Checks `args` before the run starts (see the module documentation).
pub fn check(args: &RunArgs, netns: &NetnsMap) -> anyhow::Result<()> {
    if !(args.timeout.is_finite() && args.timeout > 0.0) {
        anyhow::bail!(
            "--timeout {}: a finite positive number of seconds (e.g. 10)",
            args.timeout
        );
    }
    let attacker_here = netns.of(RoleName::Attacker).is_none();
    let all_here = RoleName::ALL.iter().all(|&r| netns.of(r).is_none());
    check_transport(&args.transport, attacker_here, all_here)?;
    // A key file its roles would refuse (open to others, not a key file) is refused here.
    if let Some(path) = &args.transport.key_file {
        crate::transport::key_file::read(path)?;
    }
    Ok(())
}

/// The transport's checks: the configuration file; with the attacker in this network
/// namespace (`attacker_here`) its listen endpoints; with every role in it (`all_here`) the
/// connect endpoints that are not the attacker's own.
pub fn check_transport(
    opts: &TransportOpts,
    attacker_here: bool,
    all_here: bool,
) -> Result<(), TransportOptError> {
    if !opts.any_on_zenoh(&DATA_CHANNELS) {
        return Ok(());
    }
    check_config(opts)?;
    if attacker_here {
        opts.listen.iter().try_for_each(|e| check_listen(e))?;
    }
    if all_here {
        opts.connect
            .iter()
            .filter(|e| !opts.listen.contains(e))
            .try_for_each(|e| check_connect(e))?;
    }
    Ok(())
}

/// The `--zenoh-config` file: a regular file of at most [`MAX_CONFIG_BYTES`] that Zenoh reads
/// as its configuration.
fn check_config(opts: &TransportOpts) -> Result<(), TransportOptError> {
    let Some(path) = &opts.config else {
        return Ok(());
    };
    let bad = |why: String| TransportOptError::ConfigFile {
        path: path.display().to_string(),
        why: format!("{why}; allowed: a Zenoh JSON5 configuration file of at most 1 MiB"),
    };
    let meta = std::fs::metadata(path).map_err(|e| bad(e.to_string()))?;
    if !meta.is_file() {
        return Err(bad("not a regular file".into()));
    }
    if meta.len() > MAX_CONFIG_BYTES {
        return Err(bad("larger than 1 MiB".into()));
    }
    #[cfg(feature = "zenoh")]
    opts.zenoh_config().map_err(|e| match e {
        TransportOptError::ConfigFile { why, .. } => bad(why),
        other => other,
    })?;
    Ok(())
}

/// The socket addresses of endpoint `value` (`tcp/HOST:PORT[?…][#…]`) and whether it is TCP;
/// None for a protocol other than TCP or UDP.
fn addresses(
    option: &'static str,
    value: &str,
) -> Result<Option<(bool, Vec<SocketAddr>)>, TransportOptError> {
    let (tcp, rest) = match value.split_once('/') {
        Some(("tcp", rest)) => (true, rest),
        Some(("udp", rest)) => (false, rest),
        _ => return Ok(None),
    };
    let address = rest.split(['?', '#']).next().unwrap_or_default();
    let found: Vec<SocketAddr> = address
        .to_socket_addrs()
        .map_err(|e| TransportOptError::Value {
            option,
            value: value.into(),
            allowed: format!("an address that resolves ({e})"),
        })?
        .collect();
    Ok(Some((tcp, found)))
}

/// The attacker's `--zenoh-listen` endpoint: bound here and released, so a port in use or an
/// address not of this host is refused before the attacker finds out.
fn check_listen(value: &str) -> Result<(), TransportOptError> {
    let Some((tcp, found)) = addresses("--zenoh-listen", value)? else {
        return Ok(());
    };
    for addr in found {
        let bound = if tcp {
            TcpListener::bind(addr).map(drop)
        } else {
            UdpSocket::bind(addr).map(drop)
        };
        bound.map_err(|e| TransportOptError::Value {
            option: "--zenoh-listen",
            value: value.into(),
            allowed: format!("a free port on an address of this host ({addr}: {e})"),
        })?;
    }
    Ok(())
}

/// A `--zenoh-connect` endpoint of another peer or router: it must accept a TCP connection
/// within [`CONNECT_PROBE`] (UDP cannot be tried).
fn check_connect(value: &str) -> Result<(), TransportOptError> {
    let Some((true, found)) = addresses("--zenoh-connect", value)? else {
        return Ok(());
    };
    let mut why = String::from("it resolves to no address");
    for addr in found {
        match TcpStream::connect_timeout(&addr, CONNECT_PROBE) {
            Ok(_) => return Ok(()),
            Err(e) => why = format!("{addr}: {e}"),
        }
    }
    Err(TransportOptError::Value {
        option: "--zenoh-connect",
        value: value.into(),
        allowed: format!(
            "a peer or router that accepts connections when the run starts ({why}); the \
             attacker's own endpoint belongs in --zenoh-listen as well"
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::naming::Channel;

    fn on_zenoh() -> TransportOpts {
        TransportOpts {
            zenoh_channels: vec![Channel::Command],
            ..Default::default()
        }
    }

    #[test]
    fn a_port_in_use_and_a_peer_that_does_not_answer_are_refused() {
        let taken = TcpListener::bind("127.0.0.1:0").unwrap();
        let port = taken.local_addr().unwrap().port();
        let busy = TransportOpts {
            listen: vec![format!("tcp/127.0.0.1:{port}")],
            ..on_zenoh()
        };
        let e = check_transport(&busy, true, true).unwrap_err().to_string();
        assert!(e.starts_with("--zenoh-listen \"tcp/127.0.0.1:"), "{e}");
        assert_eq!(e.matches("in use").count(), 1, "{e}");
        assert!(
            check_transport(&busy, false, false).is_ok(),
            "not this namespace"
        );
        let reached = TransportOpts {
            connect: vec![format!("tcp/127.0.0.1:{port}")],
            ..on_zenoh()
        };
        assert!(check_transport(&reached, true, true).is_ok());
        drop(taken);
        let e = check_transport(&reached, true, true)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--zenoh-connect \"tcp/127.0.0.1:") && e.contains("accepts"),
            "{e}"
        );
        let own = TransportOpts {
            listen: reached.connect.clone(),
            ..reached.clone()
        };
        assert!(
            check_transport(&own, true, true).is_ok(),
            "the attacker's own"
        );
    }

    #[test]
    fn a_missing_config_file_is_refused_naming_it() {
        let missing = TransportOpts {
            config: Some("/no/such/zenoh.json5".into()),
            ..on_zenoh()
        };
        let e = check_transport(&missing, true, true)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("--zenoh-config /no/such/zenoh.json5: "),
            "{e}"
        );
        let endless = TransportOpts {
            config: Some("/dev/zero".into()),
            ..on_zenoh()
        };
        let e = check_transport(&endless, true, true)
            .unwrap_err()
            .to_string();
        assert!(e.contains("not a regular file"), "{e}");
        let off = TransportOpts {
            config: Some("/no/such/zenoh.json5".into()),
            ..Default::default()
        };
        assert!(
            check_transport(&off, true, true).is_ok(),
            "no Zenoh channel"
        );
    }
}
