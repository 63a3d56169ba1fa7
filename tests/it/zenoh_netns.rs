//! `cpsloop run --netns`: a mixed deployment across network namespaces, started by the
//! launcher. The plant and the attacker on iceoryx2 in this namespace, the attacker's
//! controller-facing channels on Zenoh, the controller in a namespace of its own behind a veth
//! pair with 1 % loss and 5 ms delay (netem), in realtime with the paper attack; summary.json
//! is checked. Making namespaces needs root (and `ip`): that test is ignored by default and
//! run by `.ci/run` as root (`cargo test --release --test it -- --ignored zenoh_netns::`), and
//! fails, saying why, where the namespaces cannot be made; without netem (a kernel without
//! sch_netem) the link is clean, which the test prints. The refusals of bad placements need
//! neither.

use std::os::unix::fs::MetadataExt;
use std::process::{Command, Output};
use std::time::Duration;

use crate::support::*;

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

/// (device, inode) of a network namespace file (`/proc/PID/ns/net`, `/run/netns/NAME`).
fn ns_id(path: &str) -> (u64, u64) {
    let m = std::fs::metadata(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    (m.dev(), m.ino())
}

/// The parent pid of `pid` (field 4 of /proc/PID/stat).
fn ppid(pid: i32) -> u32 {
    let stat = String::from_utf8_lossy(&read(std::path::Path::new(&format!("/proc/{pid}/stat"))))
        .into_owned();
    let after = stat.rsplit_once(')').expect("stat has a name").1;
    after
        .split_whitespace()
        .nth(1)
        .and_then(|p| p.parse().ok())
        .expect("a ppid")
}

#[test]
#[ignore = "needs root (network namespaces): run by .ci/run with --ignored"]
fn run_starts_the_controller_in_its_namespace_behind_a_lossy_veth() {
    let _machine = alone_on_the_machine();
    let tag = format!("{}", std::process::id() % 100_000);
    let n = (std::process::id() % 250) as u8;
    let ns =
        Netns::make(&tag, n).unwrap_or_else(|why| panic!("network namespaces unavailable: {why}"));
    let id = loop_id("netns-run");
    let dir = tempfile::tempdir().unwrap();
    let hub = format!("tcp/10.213.{n}.1:17447");
    let place = format!("controller={}", ns.name);
    let args = [
        "run",
        "--loop",
        &id,
        "--out",
        dir.path().to_str().unwrap(),
        "--mode",
        "realtime",
        "--attack",
        "paper",
        "--steps",
        "2000",
        "--timeout",
        "30",
        "--pin",
        "none",
        "--transport",
        "iceoryx2",
        "--zenoh-channels",
        "sensor/attacked,command",
        "--zenoh-listen",
        &hub,
        "--zenoh-connect",
        &hub,
        "--netns",
        &place,
    ];
    let run = spawn(&args);
    // The controller the launcher supervises is its own child, in the namespace: `ip netns
    // exec` entered it and exec'd the role in place.
    let mut pids = Vec::new();
    assert!(
        wait_for(Duration::from_secs(30), || {
            pids = role_pids("controller", &id);
            !pids.is_empty()
        }),
        "no controller process"
    );
    let ctl = pids[0];
    assert_eq!(
        ppid(ctl),
        run.id(),
        "the controller is the launcher's child"
    );
    assert_eq!(
        ns_id(&format!("/proc/{ctl}/ns/net")),
        ns_id(&format!("/run/netns/{}", ns.name)),
        "the controller runs in {}",
        ns.name
    );
    let mut plant = Vec::new();
    assert!(
        wait_for(Duration::from_secs(30), || {
            plant = role_pids("plant", &id);
            !plant.is_empty()
        }),
        "no plant process"
    );
    assert_ne!(
        ns_id(&format!("/proc/{}/ns/net", plant[0])),
        ns_id(&format!("/run/netns/{}", ns.name)),
        "the plant stays in the launcher's namespace"
    );
    let out = run.wait_with_output().expect("run");
    ok(&out);
    let s = summary(dir.path());
    // Every step ran and none diverged (a diverged plant fails), with the controller's
    // telemetry recorded over iceoryx2 from its namespace and its answers late or lost.
    assert_eq!(s["complete"], true, "{s}");
    let (run, missing) = (s["steps_run"].as_u64(), s["missing_steps"].as_u64());
    assert!(run.is_some_and(|n| n > 0), "{s}");
    assert_eq!(
        run.zip(missing).map(|(r, m)| r + m),
        Some(2000),
        "every step recorded or counted missing: {s}"
    );
    assert!(
        s["deadline_misses"].is_u64(),
        "deadline misses counted: {s}"
    );
    assert!(s["latency_ns"]["count"].is_u64(), "round trip: {s}");
    for hop in [
        "plant_to_attacker",
        "attacker_to_controller",
        "controller_to_attacker",
        "attacker_to_plant",
    ] {
        assert!(s["hops_ns"][hop]["p50"].is_u64(), "{hop}: {s}");
    }
    assert_eq!(
        s["netns"],
        serde_json::json!({ "controller": ns.name }),
        "the placement is recorded"
    );
    println!(
        "2000 realtime steps ({} recorded), {} deadline misses, round trip p50 {} ns over {} \
         samples",
        s["steps_run"], s["deadline_misses"], s["latency_ns"]["p50"], s["latency_ns"]["count"]
    );
}

/// `cpsloop run …` that must fail before a role starts; its stderr.
fn refused(args: &[&str]) -> String {
    let dir = tempfile::tempdir().unwrap();
    let id = loop_id("netns-refused");
    let mut all = vec!["run", "--loop", &id, "--out", dir.path().to_str().unwrap()];
    all.extend_from_slice(args);
    let out = cpsloop(&all);
    assert!(!out.status.success(), "{args:?} ran");
    assert!(
        !dir.path().join("summary.json").exists(),
        "{args:?}: refused before the loop"
    );
    String::from_utf8_lossy(&out.stderr).into_owned()
}

#[test]
fn bad_placements_are_refused_naming_the_option() {
    let e = refused(&["--netns", "plant=a", "--netns", "plant=b"]);
    assert!(
        e.contains("--netns \"plant=b\": the plant is placed in a already"),
        "{e}"
    );
    let e = refused(&["--netns", "controller=cpz-none-here"]);
    assert!(
        e.contains("--netns controller=cpz-none-here: no network namespace cpz-none-here"),
        "{e}"
    );
    let e = refused(&["--netns", "attacker=x", "--transport", "zenoh"]);
    assert!(
        e.contains(
            "--netns \"attacker=x\": the controller's sensor/attacked, command travel over Zenoh"
        ),
        "{e}"
    );
    let e = refused(&["--netns", "supervisor=x"]);
    assert!(
        e.contains("--netns \"supervisor=x\": ROLE is one of plant, attacker, controller"),
        "{e}"
    );
}
