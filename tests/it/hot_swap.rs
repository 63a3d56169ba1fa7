//! Hot swap across real processes: `cpsloop attack set` talks to the attacker of a running
//! loop through the request-response service cpsloop/<id>/control/profile.

use std::path::Path;
use std::process::Output;
use std::time::{Duration, Instant};

use crate::support::*;

/// `attack set` against loop `id`, retried until the attacker serves it (it starts with the
/// loop). Returns the first answer (accepted or refused).
fn attack_set(id: &str, args: &[&str]) -> Output {
    let started = Instant::now();
    loop {
        let mut a = vec!["attack", "set", "--loop", id];
        a.extend_from_slice(args);
        let out = cpsloop(&a);
        let err = String::from_utf8_lossy(&out.stderr);
        if out.status.success() || err.contains("refused") {
            return out;
        }
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "no attacker on loop {id}: {err}; loop processes: {:?}",
            pids_with(&["--loop", id])
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).to_string()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

/// The `profile` column and the steps of a trajectory.
fn profile_column(dir: &Path) -> Vec<(u64, u32)> {
    let text = String::from_utf8(read(&dir.join("trajectory.csv"))).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let col = header.iter().position(|c| *c == "profile").unwrap();
    lines
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[0].parse().unwrap(), f[col].parse().unwrap())
        })
        .collect()
}

#[test]
fn swap_at_a_step_equals_the_timeline_sim_byte_for_byte() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let steps = "60000";
    let run = LoopUnderTest::new("swap-at-step")
        .args(["--steps", steps, "--attack", "none"])
        .out(&run_dir)
        .spawn();
    let (id, mut child) = (run.id, run.child);
    // Refused swaps leave the running profile in force (the byte comparison shows it).
    let bad = dir.path().join("bad.toml");
    std::fs::write(
        &bad,
        "name = \"bad\"\n[[component]]\nkind = \"sensor_scale\"\na = [\"-1.5\", \"0\"]\n",
    )
    .unwrap();
    let out = attack_set(&id, &[bad.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("Assumption 1"), "{}", stderr(&out));
    assert!(stderr(&out).contains("running profile stays in force"));
    let syntax = dir.path().join("syntax.toml");
    std::fs::write(
        &syntax,
        "name = \"s\"\n[[component]]\nkind = \"actuator_inject\"\nrho = \"x1 * * t\"\n",
    )
    .unwrap();
    let out = attack_set(&id, &[syntax.to_str().unwrap()]);
    assert!(!out.status.success());
    assert!(stderr(&out).contains("at character 6"), "{}", stderr(&out));
    let out = attack_set(&id, &["paper", "--at-step", "999999"]);
    assert!(
        stderr(&out).contains("past the end of the run"),
        "{}",
        stderr(&out)
    );
    // The swap itself, at a definite step.
    let out = attack_set(&id, &["paper", "--at-step", "45000"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(stdout(&out).contains("from step 45000"), "{}", stdout(&out));
    // Too late for step 10 by now.
    let out = attack_set(&id, &["bias", "--at-step", "10"]);
    assert!(stderr(&out).contains("already past"), "{}", stderr(&out));
    let status = child.wait().unwrap();
    assert!(status.success());

    let scenario = dir.path().join("timeline.toml");
    std::fs::write(
        &scenario,
        format!("steps = {steps}\nattack = \"none\"\n[[timeline]]\nt = 45.0\nattack = \"paper\"\n"),
    )
    .unwrap();
    let sim_dir = dir.path().join("sim");
    let out = cpsloop(&[
        "sim",
        "--scenario",
        scenario.to_str().unwrap(),
        "--out",
        sim_dir.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        read(&run_dir.join("trajectory.csv")) == read(&sim_dir.join("trajectory.csv")),
        "the hot-swapped run differs from the sim with the same swap in its timeline"
    );
    let (rs, ss) = (summary(&run_dir), summary(&sim_dir));
    let sender = rs["swaps"][0]["sender"]
        .as_str()
        .unwrap_or_default()
        .to_string();
    assert_eq!(
        sender.len(),
        32,
        "the hot swap names its client's node: {sender:?}"
    );
    let want = serde_json::json!([{"step": 45000, "t": 45.0, "profile": "paper", "index": 1,
        "sender": sender}]);
    assert_eq!(rs["swaps"], want);
    let want = serde_json::json!([{"step": 45000, "t": 45.0, "profile": "paper", "index": 1,
        "sender": null}]);
    assert_eq!(ss["swaps"], want);
    assert_eq!(rs["lost_frames"], 0);
    assert_eq!(rs["steps_run"], 60000);
    assert!(loop_leftovers(&id).is_empty(), "{:?}", loop_leftovers(&id));
}

#[test]
fn swap_at_the_next_step_is_reported_and_loses_no_frame() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let run = LoopUnderTest::new("swap-next")
        .args(["--steps", "40000", "--attack", "none"])
        .out(&run_dir)
        .spawn();
    let (id, mut child) = (run.id, run.child);
    let out = attack_set(&id, &["bias"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let said = stdout(&out);
    let k: u64 = said
        .split("from step ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap_or_else(|| panic!("no step in {said:?}"));
    assert!(child.wait().unwrap().success());
    let col = profile_column(&run_dir);
    assert_eq!(col.len(), 40000);
    for (i, (step, profile)) in col.iter().enumerate() {
        assert_eq!(*step, i as u64, "no frame lost or duplicated");
        assert_eq!(*profile, u32::from(*step >= k), "step {step} (swap at {k})");
    }
    let s = summary(&run_dir);
    assert_eq!(s["swaps"][0]["step"], k);
    assert_eq!(s["swaps"][0]["profile"], "bias");
    assert_eq!(s["swaps"].as_array().map(Vec::len), Some(1));
    assert_eq!(s["lost_frames"], 0);
}

/// One `attack set` sent as soon as the loop's token file exists (the attacker may still be
/// starting) waits for the attacker's server and is answered: no retry by the caller.
#[test]
fn attack_set_right_after_the_start_waits_for_the_attacker() {
    let _machine = sharing_the_machine();
    let run = LoopUnderTest::new("swap-early")
        .args(["--steps", "100000", "--attack", "none"])
        .spawn();
    let token = std::path::PathBuf::from(format!("/tmp/iceoryx2/cpsloop-{}.token", run.id));
    assert!(
        crate::support::wait_for(Duration::from_secs(20), || token.exists()),
        "no token file {}",
        token.display()
    );
    let out = cpsloop(&[
        "attack",
        "set",
        "paper",
        "--loop",
        &run.id,
        "--timeout",
        "10",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let s = run.wait().summary();
    assert_eq!(s["swaps"][0]["profile"], "paper", "{s}");
}

#[test]
fn attack_set_without_a_loop_says_so() {
    let out = cpsloop(&["attack", "set", "paper", "--loop", &loop_id("swap-absent")]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("is the loop running?"),
        "{}",
        stderr(&out)
    );
    let out = cpsloop(&["attack", "set", "nosuch", "--loop", &loop_id("swap-absent")]);
    assert!(
        stderr(&out).contains("neither a built-in profile"),
        "{}",
        stderr(&out)
    );
}

#[test]
fn two_swaps_at_one_step_keep_the_books_straight() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let run = LoopUnderTest::new("swap-same-step")
        .args(["--steps", "60000", "--attack", "none"])
        .out(&run_dir)
        .spawn();
    let (id, mut child) = (run.id, run.child);
    let first = attack_set(&id, &["bias", "--at-step", "50000"]);
    assert!(first.status.success(), "{}", stderr(&first));
    assert!(
        stdout(&first).contains("profile index 1"),
        "{}",
        stdout(&first)
    );
    let later = attack_set(&id, &["paper", "--at-step", "55000"]);
    assert!(
        stdout(&later).contains("profile index 2"),
        "{}",
        stdout(&later)
    );
    let second = attack_set(&id, &["sign-flip", "--at-step", "50000"]);
    let said = stdout(&second);
    assert!(said.contains("profile index 3"), "{said}");
    assert!(
        said.contains("replaces the swap to `bias` (profile index 1)"),
        "{said}"
    );
    let status = cpsloop(&["attack", "status", "--loop", &id]);
    let shown = stdout(&status);
    assert!(status.status.success(), "{}", stderr(&status));
    assert!(
        shown.contains("in force: `none` (profile index 0)"),
        "{shown}"
    );
    assert!(
        shown.contains("pending: `sign-flip` (profile index 3) from step 50000"),
        "{shown}"
    );
    assert!(
        shown.contains("pending: `paper` (profile index 2) from step 55000"),
        "{shown}"
    );
    assert!(
        !shown.contains("bias"),
        "the replaced swap is not pending: {shown}"
    );
    assert!(child.wait().unwrap().success());
    let s = summary(&run_dir);
    let swaps: Vec<(u64, u64, String)> = s["swaps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| {
            (
                w["step"].as_u64().unwrap(),
                w["index"].as_u64().unwrap(),
                w["profile"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    // Each swap that took effect is listed once, with the index its answer gave, and that
    // index is what trajectory.csv carries from its step on.
    assert_eq!(
        swaps,
        vec![
            (50000, 3, "sign-flip".to_string()),
            (55000, 2, "paper".to_string())
        ]
    );
    for (step, profile) in profile_column(&run_dir) {
        let want = match step {
            0..50000 => 0,
            50000..55000 => 3,
            _ => 2,
        };
        assert_eq!(profile, want, "step {step}");
    }
}

#[test]
fn a_swap_without_the_run_token_is_refused() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let run = LoopUnderTest::new("swap-no-token")
        .args(["--steps", "30000", "--attack", "none"])
        .out(&run_dir)
        .spawn();
    let (id, mut child) = (run.id, run.child);
    // Wait until the loop serves swaps (its token file appears with it).
    let ok = attack_set(&id, &["none"]);
    assert!(ok.status.success(), "{}", stderr(&ok));
    // A token file with another token: `attack set` itself sees that the server is not the
    // one of that token and sends nothing.
    let forged = dir.path().join("forged.token");
    std::fs::write(&forged, "0".repeat(32)).unwrap();
    use std::os::unix::fs::PermissionsExt;
    std::fs::set_permissions(&forged, std::fs::Permissions::from_mode(0o600)).unwrap();
    let out = cpsloop(&[
        "attack",
        "set",
        "sign-flip",
        "--loop",
        &id,
        "--token-file",
        forged.to_str().unwrap(),
    ]);
    assert!(!out.status.success());
    assert!(
        stderr(&out).contains("is not this loop's attacker"),
        "{}",
        stderr(&out)
    );
    // A rogue client built from the frame types, with a wrong token: the attacker refuses.
    let answer = rogue_swap(&id, "sign-flip");
    assert_eq!(answer.accepted, 0);
    assert!(
        answer.message().contains("does not carry this run's token"),
        "{}",
        answer.message()
    );
    assert!(child.wait().unwrap().success());
    let s = summary(&run_dir);
    let profiles: Vec<&str> = s["swaps"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|w| w["profile"].as_str())
        .collect();
    assert!(!profiles.contains(&"sign-flip"), "{profiles:?}");
}

/// Sends a swap request with a zero token straight through iceoryx2 and returns the answer.
fn rogue_swap(id: &str, profile: &str) -> cpsloop_common::frames::ProfileResponse {
    use cpsloop_common::frames::{ProfileRequest, ProfileResponse, SWAP_AT_NEXT, TOKEN_BYTES};
    use iceoryx2::prelude::*;
    let text = cpsloop_attacker::builtin::builtin_toml(profile).unwrap();
    let node = NodeBuilder::new()
        .signal_handling_mode(SignalHandlingMode::Disabled)
        .create::<ipc::Service>()
        .unwrap();
    let name = ServiceName::new(&format!("cpsloop/{id}/control/profile")).unwrap();
    let service = node
        .service_builder(&name)
        .request_response::<ProfileRequest, ProfileResponse>()
        .open()
        .unwrap();
    let client = service.client_builder().create().unwrap();
    let req = ProfileRequest::new(text, SWAP_AT_NEXT, 0, 0.0, [b'0'; TOKEN_BYTES]).unwrap();
    let pending = client.send_copy(req).unwrap();
    let started = Instant::now();
    loop {
        if let Some(r) = pending.receive().unwrap() {
            return *r.payload();
        }
        assert!(started.elapsed() < Duration::from_secs(10), "no answer");
        std::thread::sleep(Duration::from_millis(1));
    }
}

#[test]
fn a_swap_flood_is_rate_limited_and_does_not_stall_the_loop() {
    let _machine = sharing_the_machine();
    use cpsloop_common::frames::{ProfileRequest, ProfileResponse, SWAP_AT_NEXT};
    use iceoryx2::prelude::*;
    use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};
    use std::sync::Arc;

    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let run = LoopUnderTest::new("swap-flood")
        .args(["--steps", "150000", "--attack", "none", "--timeout", "2"])
        .out(&run_dir)
        .spawn();
    let (id, mut child) = (run.id, run.child);
    let token_file = format!("/tmp/iceoryx2/cpsloop-{id}.token");
    let up = wait_for(Duration::from_secs(20), || {
        std::path::Path::new(&token_file).exists() || child.try_wait().ok().flatten().is_some()
    });
    assert!(
        up && std::path::Path::new(&token_file).exists(),
        "the loop did not start: {:?}",
        {
            let _ = child.kill();
            child.wait_with_output().map(|o| stderr(&o))
        }
    );
    let token = std::fs::read_to_string(&token_file).unwrap();
    let mut token_bytes = [0u8; cpsloop_common::frames::TOKEN_BYTES];
    token_bytes.copy_from_slice(token.trim().as_bytes());
    let text = cpsloop_attacker::builtin::builtin_toml("paper").unwrap();
    let stop = Arc::new(AtomicBool::new(false));
    let answered = Arc::new(AtomicUsize::new(0));
    let started = Instant::now();
    let flooders: Vec<_> = (0..4)
        .map(|_| {
            let (stop, answered, id) = (stop.clone(), answered.clone(), id.clone());
            std::thread::spawn(move || {
                let node = NodeBuilder::new()
                    .signal_handling_mode(SignalHandlingMode::Disabled)
                    .create::<ipc::Service>()
                    .unwrap();
                let name = ServiceName::new(&format!("cpsloop/{id}/control/profile")).unwrap();
                // The attacker creates the service moments after the token file appears.
                let service = loop {
                    match node
                        .service_builder(&name)
                        .request_response::<ProfileRequest, ProfileResponse>()
                        .open()
                    {
                        Ok(s) => break s,
                        Err(_) if !stop.load(Ordering::Relaxed) => {
                            std::thread::sleep(Duration::from_millis(5))
                        }
                        Err(_) => return,
                    }
                };
                let Ok(client) = service.client_builder().create() else {
                    return;
                };
                while !stop.load(Ordering::Relaxed) {
                    let req = ProfileRequest::new(text, SWAP_AT_NEXT, 0, 0.0, token_bytes).unwrap();
                    let Ok(pending) = client.send_copy(req) else {
                        break;
                    };
                    let sent = Instant::now();
                    while !stop.load(Ordering::Relaxed) && sent.elapsed() < Duration::from_secs(1) {
                        if let Ok(Some(_)) = pending.receive() {
                            answered.fetch_add(1, Ordering::Relaxed);
                            break;
                        }
                        std::thread::sleep(Duration::from_micros(200));
                    }
                }
            })
        })
        .collect();
    let out = child.wait_with_output().unwrap();
    let flood_s = started.elapsed().as_secs_f64();
    stop.store(true, Ordering::Relaxed);
    flooders.into_iter().for_each(|t| t.join().unwrap());
    assert!(
        out.status.success(),
        "the flood stalled the loop: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let s = summary(&run_dir);
    assert_eq!(s["complete"], true);
    assert_eq!(s["lost_frames"], 0);
    let n = answered.load(Ordering::Relaxed);
    // The attacker takes at most 20 requests a second (and 20 at once).
    let most = (20.0 * flood_s + 20.0 + 1.0) as usize;
    println!("flood: {n} answers in {flood_s:.2} s (at most {most})");
    assert!(n <= most, "{n} answers in {flood_s:.2} s");
    assert!(n > 0, "the attacker still answers");
}

#[test]
fn a_restarted_attacker_keeps_the_profile_in_force_and_the_pending_swaps() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let run = LoopUnderTest::new("swap-restart-swaps")
        .args([
            "--mode",
            "realtime",
            "--restart",
            "attacker",
            "--steps",
            "8000",
            "--attack",
            "none",
        ])
        .out(&run_dir)
        .spawn();
    let (id, child) = (run.id, run.child);
    let now = attack_set(&id, &["bias"]);
    assert!(now.status.success(), "{}", stderr(&now));
    let pending = attack_set(&id, &["sign-flip", "--at-step", "7000"]);
    assert!(pending.status.success(), "{}", stderr(&pending));
    let k: u64 = stdout(&now)
        .split("from step ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|s| s.parse().ok())
        .unwrap();
    assert!(k < 5000, "the swap came too late for the test: step {k}");
    // Kill the attacker after the swap, before the pending one.
    assert!(wait_for(Duration::from_secs(10), || {
        std::fs::read_to_string(run_dir.join("swaps.jsonl")).is_ok_and(|t| t.lines().count() == 2)
    }));
    // Both swaps are logged; the first is in force once the attacker is at its step.
    assert!(
        wait_for(Duration::from_secs(10), || stdout(&cpsloop(&[
            "attack", "status", "--loop", &id
        ]))
        .contains("in force: `bias`")),
        "the swap to bias did not take effect"
    );
    for pid in role_pids("attacker", &id) {
        kill(pid, libc::SIGKILL);
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success(), "{}", stderr(&out));
    let s = summary(&run_dir);
    assert_eq!(s["outages"].as_array().map(Vec::len), Some(1), "{s}");
    let swaps: Vec<(u64, String)> = s["swaps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|w| {
            (
                w["index"].as_u64().unwrap(),
                w["profile"].as_str().unwrap().to_string(),
            )
        })
        .collect();
    assert_eq!(
        swaps,
        vec![(1, "bias".to_string()), (2, "sign-flip".to_string())],
        "the restart is not a swap, and the pending swap still took effect"
    );
    for (step, profile) in profile_column(&run_dir) {
        let want = if step < k {
            0
        } else if step < 7000 {
            1
        } else {
            2
        };
        assert_eq!(profile, want, "step {step}");
    }
}

#[test]
fn a_swap_whose_windows_are_over_is_accepted_with_a_warning() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let run = LoopUnderTest::new("swap-late-window")
        .args(["--steps", "30000", "--attack", "none"])
        .out(&run_dir)
        .spawn();
    let (id, child) = (run.id, run.child);
    // `replay` records 10–14 s: swapped in at step 20000 (t = 20 s) its record window is over.
    let out = attack_set(&id, &["replay", "--at-step", "20000"]);
    assert!(out.status.success(), "{}", stderr(&out));
    assert!(
        stderr(&out)
            .contains("warning: component 1 (replay): record = [10, 14) s is over at t = 20 s"),
        "{}",
        stderr(&out)
    );
    assert!(
        stdout(&out).contains("profile `replay` in force from step 20000"),
        "{}",
        stdout(&out)
    );
    assert!(child.wait_with_output().unwrap().status.success());
}
