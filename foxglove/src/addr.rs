//! The address of `--foxglove [ADDR]`: loopback unless told otherwise.

use std::net::{IpAddr, Ipv4Addr, SocketAddr};

/// Where the live view listens when no address is given.
pub const DEFAULT_ADDR: SocketAddr = SocketAddr::new(IpAddr::V4(Ipv4Addr::LOCALHOST), 8765);
/// [`DEFAULT_ADDR`] as a command line writes it.
pub const DEFAULT_ADDR_TEXT: &str = "127.0.0.1:8765";

/// An address that does not parse.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
#[error(
    "`{value}`: expected IP:PORT (e.g. 127.0.0.1:8765 or [::1]:8765), localhost:PORT, \
     or a PORT alone (on 127.0.0.1)"
)]
pub struct AddrError {
    pub(crate) value: String,
}

/// Parses `IP:PORT`, `localhost:PORT` or a bare `PORT` (on 127.0.0.1; 0 picks a free one).
pub fn parse_addr(value: &str) -> Result<SocketAddr, AddrError> {
    let v = value.trim();
    let err = || AddrError {
        value: value.to_string(),
    };
    if let Ok(port) = v.parse::<u16>() {
        return Ok(SocketAddr::new(DEFAULT_ADDR.ip(), port));
    }
    if let Some(port) = v.strip_prefix("localhost:") {
        let port = port.parse::<u16>().map_err(|_| err())?;
        return Ok(SocketAddr::new(DEFAULT_ADDR.ip(), port));
    }
    v.parse::<SocketAddr>().map_err(|_| err())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_default_and_a_bare_port_are_loopback() {
        assert!(DEFAULT_ADDR.ip().is_loopback());
        assert_eq!(parse_addr(DEFAULT_ADDR_TEXT), Ok(DEFAULT_ADDR));
        let a = parse_addr("9000").unwrap();
        assert!(a.ip().is_loopback());
        assert_eq!(a.port(), 9000);
        assert_eq!(parse_addr("localhost:1234").unwrap().port(), 1234);
    }

    #[test]
    fn explicit_addresses_parse_and_nonsense_is_named_in_the_error() {
        assert_eq!(
            parse_addr("0.0.0.0:8765").unwrap(),
            "0.0.0.0:8765".parse().unwrap()
        );
        assert!(parse_addr("[::1]:8765").unwrap().ip().is_loopback());
        for bad in [
            "",
            "nonsense",
            "127.0.0.1",
            "127.0.0.1:99999",
            "localhost:x",
        ] {
            let e = parse_addr(bad).unwrap_err();
            assert!(e.to_string().contains(&format!("`{bad}`")), "{e}");
        }
    }
}
