//! What an endpoint option's value must be beyond Zenoh's own syntax (a port of 1 to 65535;
//! 0 only to listen on any free port), and Zenoh's error texts made fit for one line of a
//! user's terminal (no source locations of Zenoh's, no reason said twice, no line breaks).

/// The protocols whose address is `HOST:PORT`.
const WITH_PORT: [&str; 5] = ["tcp", "udp", "tls", "quic", "ws"];

/// The port of endpoint `value` (`tcp/HOST:PORT[?…][#…]`), None for a protocol without one
/// (`unixsock-stream/…`); `listen` allows port 0 (any free port). The error says what is
/// allowed.
pub fn check_port(value: &str, listen: bool) -> Result<Option<u16>, String> {
    let Some((protocol, rest)) = value.split_once('/') else {
        return Ok(None);
    };
    if !WITH_PORT.contains(&protocol) {
        return Ok(None);
    }
    let address = rest.split(['?', '#']).next().unwrap_or_default();
    let least = if listen { 0 } else { 1 };
    let bad =
        |why: &str| format!("{why}: a port from {least} to 65535, e.g. {protocol}/127.0.0.1:7447");
    let port = match address.rsplit_once(':') {
        Some((host, port)) if !host.is_empty() && !host.ends_with(':') => port,
        _ => return Err(bad("no HOST:PORT")),
    };
    match port.parse::<u16>() {
        Ok(p) if p >= least => Ok(Some(p)),
        Ok(_) => Err(bad("port 0 is only for --zenoh-listen (any free port)")),
        Err(_) if port.parse::<u64>().is_ok() => Err(bad(&format!("port {port} is out of range"))),
        Err(_) => Err(bad(&format!("port {port:?} is not a number"))),
    }
}

/// `text` (a Zenoh error's) on one line: without the source locations Zenoh appends
/// (` at /…/src/tcp.rs:61.`), a reason that repeats the one before it (`…: X: X`) said once,
/// and a configuration parser's multi-line report reduced to its position and expectation.
pub fn one_line(text: &str) -> String {
    let text = strip_locations(text);
    let text = if text.contains('\n') {
        parser_report(&text)
    } else {
        text
    };
    let mut parts: Vec<&str> = Vec::new();
    for part in text.split(": ") {
        let bare = |s: &str| s.trim_matches(['[', ']', ' ', '.']).to_string();
        if parts.last().is_none_or(|p| bare(p) != bare(part)) {
            parts.push(part);
        }
    }
    parts.join(": ").trim_end().to_string()
}

/// `text` without every ` at /PATH.rs:LINE` (and the `.` after it).
fn strip_locations(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(i) = rest.find(" at /") {
        out.push_str(&rest[..i]);
        let tail = &rest[i + " at ".len()..];
        let end = tail
            .find(|c: char| c.is_whitespace() || c == ']')
            .unwrap_or(tail.len());
        if tail[..end].contains(".rs:") {
            rest = &tail[end..];
        } else {
            out.push_str(" at ");
            rest = tail;
        }
    }
    out.push_str(rest);
    out
}

/// A multi-line parser report (` --> 1:9`, the source line, `= expected …`) as
/// `FIRST LINE line 1, column 9: expected …`; other multi-line texts joined with `; `.
fn parser_report(text: &str) -> String {
    let lines: Vec<&str> = text.lines().map(str::trim).collect();
    let at = lines.iter().find_map(|l| {
        l.strip_prefix("--> ")
            .or_else(|| l.split_once(" --> ").map(|p| p.1))
    });
    let expected = lines.iter().find_map(|l| l.strip_prefix("= "));
    match (at, expected) {
        (Some(at), Some(why)) => {
            let first = lines.first().copied().unwrap_or_default();
            let head = match first.split_once("-->") {
                Some((head, _)) => head.trim().trim_end_matches(':'),
                None => first.trim_end_matches(':'),
            };
            let (line, col) = at.split_once(':').unwrap_or((at, "?"));
            let sep = if head.is_empty() { "" } else { ": " };
            format!("{head}{sep}line {line}, column {col}: {why}")
        }
        _ => lines
            .iter()
            .filter(|l| !l.is_empty())
            .copied()
            .collect::<Vec<_>>()
            .join("; "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ports_out_of_range_are_refused_naming_the_range() {
        assert_eq!(check_port("tcp/127.0.0.1:7447", false), Ok(Some(7447)));
        assert_eq!(check_port("tcp/[::1]:7447", false), Ok(Some(7447)));
        assert_eq!(
            check_port("tcp/localhost:7447#iface=lo", false),
            Ok(Some(7447))
        );
        assert_eq!(check_port("tcp/127.0.0.1:0", true), Ok(Some(0)));
        assert_eq!(check_port("unixsock-stream/tmp/z.sock", false), Ok(None));
        let e = check_port("tcp/127.0.0.1:99999", false).unwrap_err();
        assert!(
            e.contains("port 99999 is out of range") && e.contains("1 to 65535"),
            "{e}"
        );
        let e = check_port("tcp/127.0.0.1:0", false).unwrap_err();
        assert!(e.contains("only for --zenoh-listen"), "{e}");
        assert!(check_port("tcp/127.0.0.1", false).is_err());
        assert!(check_port("udp/127.0.0.1:-1", true).is_err());
    }

    #[test]
    fn zenoh_texts_are_one_line_without_locations_or_repeats() {
        let listen = "Can not create a new TCP listener bound to tcp/127.0.0.1:47447: \
                      [127.0.0.1:47447: Address already in use (os error 98) at \
                      /root/.cargo/registry/src/x/zenoh-link-commons-1.10.2/src/tcp.rs:61.] at \
                      /root/.cargo/registry/src/x/zenoh-link-tcp-1.10.2/src/unicast.rs:338.";
        let t = one_line(listen);
        assert!(!t.contains(".rs:") && !t.contains("/root/"), "{t}");
        assert_eq!(t.matches("Address already in use").count(), 1, "{t}");
        let twice = "cannot listen: Address already in use (os error 98): Address already in \
                     use (os error 98)";
        assert_eq!(
            one_line(twice),
            "cannot listen: Address already in use (os error 98)"
        );
        let json5 = " --> 1:9\n  |\n1 | { mode: \"peer\", bogus\n  |         ^---\n  |\n  = \
                     expected boolean or null";
        assert_eq!(
            one_line(json5),
            "line 1, column 9: expected boolean or null"
        );
        assert_eq!(
            one_line("a path at /tmp/x is fine"),
            "a path at /tmp/x is fine"
        );
    }
}
