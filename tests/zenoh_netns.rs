//! A mixed deployment across network namespaces: the plant and the attacker on iceoryx2 in
//! this namespace, the attacker's controller-facing channels on Zenoh, the controller in a
//! namespace of its own behind a veth pair with 1 % loss and 5 ms delay (netem), in realtime
//! with the paper attack. The roles are started by hand (the launcher starts its roles in its
//! own namespace), so the plant's own report is what is checked. Skipped, with the reason
//! printed, where namespaces cannot be made (not root, no `ip`); without netem (a kernel
//! without sch_netem) the link is clean, which the test prints.

mod support;

use std::process::{Command, Output, Stdio};

use support::*;

/// A namespace and a veth pair, removed on drop.
struct Netns {
    name: String,
    host_if: String,
}

fn ip(args: &[&str]) -> Result<Output, String> {
    let out = Command::new("ip")
        .args(args)
        .output()
        .map_err(|e| format!("ip: {e}"))?;
    if out.status.success() {
        Ok(out)
    } else {
        Err(format!(
            "ip {}: {}",
            args.join(" "),
            String::from_utf8_lossy(&out.stderr).trim()
        ))
    }
}

impl Netns {
    /// `tag`'s namespace with the veth ends `10.213.<n>.1/30` here and `.2` there.
    fn make(tag: &str, n: u8) -> Result<Self, String> {
        let name = format!("cpz{tag}");
        let (host_if, ns_if) = (format!("vz{tag}a"), format!("vz{tag}b"));
        ip(&["netns", "add", &name])?;
        let me = Self {
            name: name.clone(),
            host_if: host_if.clone(),
        };
        let (here, there) = (format!("10.213.{n}.1/30"), format!("10.213.{n}.2/30"));
        ip(&[
            "link", "add", &host_if, "type", "veth", "peer", "name", &ns_if,
        ])?;
        ip(&["link", "set", &ns_if, "netns", &name])?;
        ip(&["addr", "add", &here, "dev", &host_if])?;
        ip(&["link", "set", &host_if, "up"])?;
        ip(&["-n", &name, "addr", "add", &there, "dev", &ns_if])?;
        ip(&["-n", &name, "link", "set", &ns_if, "up"])?;
        ip(&["-n", &name, "link", "set", "lo", "up"])?;
        let tc = Command::new("tc")
            .args(["qdisc", "add", "dev", &host_if, "root", "netem"])
            .args(["loss", "1%", "delay", "5ms"])
            .output()
            .map_err(|e| format!("tc: {e}"))?;
        if !tc.status.success() {
            // Namespaces without netem (a kernel without sch_netem) still test the deployment.
            println!(
                "netem unavailable ({}): the veth has no loss or delay",
                String::from_utf8_lossy(&tc.stderr).trim()
            );
        }
        Ok(me)
    }
}

impl Drop for Netns {
    fn drop(&mut self) {
        let _ = ip(&["link", "del", &self.host_if]);
        let _ = ip(&["netns", "del", &self.name]);
    }
}

fn role(prefix: &[&str], name: &str, id: &str, extra: &[&str]) -> std::process::Child {
    let exe = exe();
    let mut cmd = match prefix.split_first() {
        Some((first, rest)) => {
            let mut c = Command::new(first);
            c.args(rest).arg(&exe);
            c
        }
        None => Command::new(&exe),
    };
    cmd.arg(name)
        .args(["--loop", id, "--mode", "realtime", "--attack", "paper"])
        .args(["--steps", "2000", "--timeout", "30", "--pin", "none"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("role starts")
}

#[test]
fn a_controller_behind_a_lossy_veth_keeps_the_realtime_loop_bounded() {
    let tag = format!("{}", std::process::id() % 100_000);
    let ns = match Netns::make(&tag, (std::process::id() % 250) as u8) {
        Ok(ns) => ns,
        Err(why) => {
            println!("skipped: network namespaces unavailable ({why})");
            return;
        }
    };
    let id = loop_id("netns");
    let hub = format!("tcp/10.213.{}.1:17447", std::process::id() % 250);
    let mixed = [
        "--transport",
        "iceoryx2",
        "--zenoh-channels",
        "sensor/attacked,command",
    ];
    let attacker = role(
        &[],
        "attacker",
        &id,
        &[&mixed[..], &["--zenoh-listen", &hub]].concat(),
    );
    let in_ns = ["ip", "netns", "exec", ns.name.as_str()];
    let ctl = ["--transport", "zenoh", "--zenoh-connect", hub.as_str()];
    let controller = role(&in_ns, "controller", &id, &ctl);
    let plant = role(&[], "plant", &id, &mixed);
    let p = plant.wait_with_output().expect("plant");
    let a = attacker.wait_with_output().expect("attacker");
    let c = controller.wait_with_output().expect("controller");
    let said = String::from_utf8_lossy(&p.stdout).into_owned();
    for (who, o) in [("plant", &p), ("attacker", &a), ("controller", &c)] {
        assert!(
            o.status.success(),
            "{who}: {}",
            String::from_utf8_lossy(&o.stderr)
        );
    }
    // "plant: 2000 steps done (loop …), N deadline misses": every step ran and none
    // diverged (a diverged plant fails), with the controller's answers 10 ms late or lost.
    assert!(said.contains("plant: 2000 steps done"), "{said}");
    let misses: Option<u64> = said
        .rsplit_once("), ")
        .and_then(|(_, r)| r.split_whitespace().next())
        .and_then(|n| n.parse().ok());
    assert!(
        misses.is_some(),
        "the plant counts its deadline misses: {said:?}"
    );
    println!("{}", said.trim());
}
