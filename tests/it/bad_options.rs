//! Bad options and inputs are refused before anything of a run starts: exit status non-zero,
//! one line naming the option, the value and what is allowed, no panic, no role started and
//! no output folder left behind.

use std::net::TcpListener;
use std::os::unix::process::CommandExt;
use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::time::{Duration, Instant};

use crate::support::{exe, loop_id};

/// Runs `cmd` for at most 30 s (an input read forever is a failure, not a hung test).
fn bounded(mut cmd: Command) -> Output {
    let mut child = cmd
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let start = Instant::now();
    while child.try_wait().expect("waits").is_none() {
        if start.elapsed() > Duration::from_secs(30) {
            let _ = child.kill();
            let out = child.wait_with_output().expect("reaped");
            panic!(
                "still running after 30 s: {}",
                String::from_utf8_lossy(&out.stderr)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    child.wait_with_output().expect("output")
}

/// The one line of a refusal (clap's "For more information" tip aside); fails on a success,
/// a panic or more than one line.
fn one_line(out: &Output) -> String {
    let err = String::from_utf8_lossy(&out.stderr).into_owned();
    assert!(!out.status.success(), "accepted:\n{err}");
    assert!(
        !err.contains("panicked") && !err.contains("backtrace"),
        "a panic:\n{err}"
    );
    let lines: Vec<&str> = err
        .lines()
        .filter(|l| !l.trim().is_empty() && !l.starts_with("For more information"))
        .collect();
    assert_eq!(lines.len(), 1, "one line:\n{err}");
    assert!(lines[0].starts_with("error: "), "{err}");
    lines[0].to_string()
}

/// `cpsloop run --loop ID --out DIR/out ARGS` that must be refused before the run: its line,
/// after checking that DIR/out was not created.
fn refused_run(tag: &str, args: &[&str]) -> String {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let id = loop_id(tag);
    let mut cmd = Command::new(exe());
    cmd.args(["run", "--loop", &id, "--steps", "50", "--out"])
        .arg(&out)
        .args(args);
    let o = bounded(cmd);
    let line = one_line(&o);
    assert!(!out.exists(), "{args:?}: {} left behind", out.display());
    line
}

/// A free loopback TCP port (nothing listens on it once this returns).
#[cfg(feature = "zenoh")]
fn free_port() -> u16 {
    let l = TcpListener::bind("127.0.0.1:0").unwrap();
    l.local_addr().unwrap().port()
}

#[test]
fn a_recording_into_a_missing_folder_is_refused_before_the_run() {
    let tmp = tempfile::tempdir().unwrap();
    let mcap = tmp.path().join("missing/x.mcap");
    let line = refused_run("bad-record-missing", &["--record", mcap.to_str().unwrap()]);
    assert!(
        line.contains("--record") && line.contains("missing/x.mcap") && line.contains("allowed"),
        "{line}"
    );
    assert!(line.contains("does not exist"), "{line}");
}

#[test]
fn a_recording_into_a_read_only_folder_is_refused_before_the_run() {
    use std::os::unix::fs::PermissionsExt;
    let tmp = tempfile::tempdir().unwrap();
    std::fs::set_permissions(tmp.path(), std::fs::Permissions::from_mode(0o777)).unwrap();
    let ro = tmp.path().join("ro");
    std::fs::create_dir(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    let out = tmp.path().join("out");
    let mut cmd = Command::new(exe());
    cmd.args(["run", "--loop", &loop_id("bad-record-ro"), "--out"])
        .arg(&out)
        .arg("--record")
        .arg(ro.join("x.mcap"));
    // Root may write anywhere: the command runs as nobody then.
    // SAFETY: geteuid has no preconditions.
    if unsafe { libc::geteuid() } == 0 {
        cmd.uid(65534).gid(65534).env("HOME", tmp.path());
    }
    let line = one_line(&bounded(cmd));
    assert!(
        line.contains("--record") && line.contains("not writable") && line.contains("allowed"),
        "{line}"
    );
    assert!(!out.exists() && !ro.join("x.mcap").exists());
}

#[cfg(feature = "zenoh")]
#[test]
fn endpoints_with_a_bad_port_or_nobody_there_are_refused() {
    let line = refused_run(
        "bad-connect-port",
        &[
            "--transport",
            "zenoh",
            "--zenoh-connect",
            "tcp/127.0.0.1:99999",
        ],
    );
    assert!(
        line.contains("--zenoh-connect") && line.contains("99999") && line.contains("65535"),
        "{line}"
    );
    let line = refused_run(
        "bad-listen-port",
        &[
            "--transport",
            "zenoh",
            "--zenoh-listen",
            "tcp/127.0.0.1:70000",
        ],
    );
    assert!(
        line.contains("--zenoh-listen") && line.contains("70000"),
        "{line}"
    );
    let nobody = format!("tcp/127.0.0.1:{}", free_port());
    let line = refused_run(
        "bad-connect-nobody",
        &["--transport", "zenoh", "--zenoh-connect", &nobody],
    );
    assert!(
        line.contains("--zenoh-connect") && line.contains(&nobody) && line.contains("accepts"),
        "{line}"
    );
}

#[cfg(feature = "zenoh")]
#[test]
fn a_zenoh_config_missing_or_invalid_is_refused_before_the_roles() {
    let tmp = tempfile::tempdir().unwrap();
    let missing = tmp.path().join("none.json5");
    let line = refused_run(
        "bad-config-missing",
        &[
            "--transport",
            "zenoh",
            "--zenoh-config",
            missing.to_str().unwrap(),
        ],
    );
    assert!(
        line.contains("--zenoh-config") && line.contains("none.json5"),
        "{line}"
    );
    let bad = tmp.path().join("bad.json5");
    std::fs::write(&bad, "{ mode: \"peer\", bogus\n").unwrap();
    let line = refused_run(
        "bad-config-invalid",
        &[
            "--transport",
            "zenoh",
            "--zenoh-config",
            bad.to_str().unwrap(),
        ],
    );
    assert!(
        line.contains("--zenoh-config") && line.contains("bad.json5") && line.contains("line 1"),
        "{line}"
    );
    assert!(!line.contains(".rs:"), "{line}");
}

#[cfg(feature = "zenoh")]
#[test]
fn a_listen_port_in_use_is_refused_before_the_roles_saying_so_once() {
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", taken.local_addr().unwrap().port());
    let line = refused_run(
        "bad-listen-busy",
        &["--transport", "zenoh", "--zenoh-listen", &endpoint],
    );
    assert!(
        line.contains("--zenoh-listen") && line.contains(&endpoint),
        "{line}"
    );
    assert_eq!(line.matches("Address already in use").count(), 1, "{line}");
}

#[cfg(feature = "zenoh")]
#[test]
fn a_role_by_hand_names_zenoh_errors_without_source_paths() {
    let _machine = crate::support::sharing_the_machine();
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let endpoint = format!("tcp/127.0.0.1:{}", taken.local_addr().unwrap().port());
    // A role by hand needs a key file for its Zenoh channels (else that is its error).
    let keys = tempfile::tempdir().unwrap();
    let key = keys.path().join("loop.key");
    cpsloop_runtime::transport::key_file::generate(&key).unwrap();
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_cpsloop-attacker"));
    cmd.args([
        "--loop",
        &loop_id("bad-role-listen"),
        "--transport",
        "zenoh",
        "--key-file",
        key.to_str().unwrap(),
    ])
    .args(["--zenoh-listen", &endpoint, "--timeout", "1"]);
    let out = bounded(cmd);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(!out.status.success(), "{err}");
    // The role's own error line (Zenoh's own WARN log lines are Zenoh's).
    let ours: Vec<&str> = err.lines().filter(|l| l.starts_with("error: ")).collect();
    assert_eq!(ours.len(), 1, "{err}");
    assert!(ours[0].contains("Address already in use"), "{err}");
    assert!(
        !ours[0].contains(".rs:") && !ours[0].contains("/.cargo/"),
        "{err}"
    );
    assert_eq!(
        ours[0].matches("Address already in use").count(),
        1,
        "{err}"
    );
}

#[test]
fn a_foxglove_port_in_use_says_so_once() {
    let taken = TcpListener::bind("127.0.0.1:0").unwrap();
    let addr = taken.local_addr().unwrap().to_string();
    let line = refused_run("bad-foxglove-busy", &["--foxglove", &addr]);
    assert!(
        line.contains("--foxglove") && line.contains(&addr),
        "{line}"
    );
    assert_eq!(line.matches("Address already in use").count(), 1, "{line}");
}

#[cfg(feature = "zenoh")]
#[test]
fn a_link_fault_key_given_twice_is_refused() {
    let line = refused_run(
        "bad-fault-twice",
        &[
            "--mode",
            "realtime",
            "--transport",
            "zenoh",
            "--link-fault",
            "command:loss=0.1,loss=0.2",
        ],
    );
    assert!(
        line.contains("--link-fault") && line.contains("loss=0.1,loss=0.2"),
        "{line}"
    );
    assert!(line.contains("loss given twice"), "{line}");
}

#[test]
fn timeouts_that_are_not_finite_are_refused_everywhere() {
    for t in ["nan", "inf", "-1", "0"] {
        let given = format!("--timeout={t}");
        let line = refused_run(&format!("bad-timeout-{t}"), &[&given]);
        assert!(
            line.contains("--timeout") && line.contains(t) && line.contains("finite positive"),
            "{line}"
        );
        let role = |exe: &str, args: &[&str]| {
            let mut cmd = Command::new(exe);
            cmd.args(args);
            one_line(&bounded(cmd))
        };
        let id = loop_id(&format!("bad-role-timeout-{t}"));
        let line = role(
            env!("CARGO_BIN_EXE_cpsloop-controller"),
            &["--loop", &id, &given],
        );
        assert!(
            line.contains("--timeout") && line.contains("finite"),
            "{line}"
        );
        let exe = exe();
        let line = role(
            exe.to_str().unwrap(),
            &["attack", "set", "paper", "--loop", &id, &given],
        );
        assert!(
            line.contains("--timeout") && line.contains("finite"),
            "{line}"
        );
    }
}

/// `cpsloop ARGS` refused: its line.
fn refused(args: &[&str], dir: &Path) -> String {
    let mut cmd = Command::new(exe());
    cmd.args(args).current_dir(dir);
    one_line(&bounded(cmd))
}

#[test]
fn endless_or_huge_scenario_files_are_refused_naming_them() {
    let tmp = tempfile::tempdir().unwrap();
    let line = refused(
        &["sim", "--scenario", "/dev/zero", "--out", "o"],
        tmp.path(),
    );
    assert!(
        line.contains("/dev/zero") && line.contains("1 MiB") && line.contains("--scenario"),
        "{line}"
    );
    let big = tmp.path().join("big.toml");
    std::fs::write(&big, vec![b'#'; (1 << 20) + 1]).unwrap();
    let b = big.to_str().unwrap();
    for args in [
        &["sim", "--scenario", b, "--out", "o"][..],
        &["run", "--scenario", b, "--out", "o"],
        &["attack", "check", "paper", "--scenario", b],
        &["sim", "--attack", b, "--out", "o"],
    ] {
        let line = refused(args, tmp.path());
        assert!(
            line.contains("big.toml: larger than 1 MiB"),
            "{args:?}: {line}"
        );
    }
    assert!(!tmp.path().join("o").exists());
}

#[test]
fn the_tuned_baseline_is_one_row_per_attack_not_per_preset() {
    let _machine = crate::support::sharing_the_machine();
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("sw");
    let mut cmd = Command::new(exe());
    cmd.args([
        "sweep",
        "--preset",
        "paper,tuned",
        "--controller",
        "paper,baseline-tuned",
    ])
    .args([
        "--attack",
        "none,paper",
        "--steps",
        "200",
        "--jobs",
        "2",
        "--out",
    ])
    .arg(&out);
    let o = bounded(cmd);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let csv = std::fs::read_to_string(out.join("sweep.csv")).unwrap();
    let rows: Vec<&str> = csv.lines().skip(1).collect();
    assert_eq!(rows.len(), 2 * 2 + 2, "{csv}");
    let tuned: Vec<&str> = rows
        .iter()
        .copied()
        .filter(|r| r.starts_with("baseline-tuned,baseline-tuned,"))
        .collect();
    assert_eq!(tuned.len(), 2, "{csv}");
    assert!(
        tuned[0].contains(",none,") && tuned[1].contains(",paper,"),
        "{csv}"
    );
}
