//! A launcher killed with SIGKILL: its roles follow it at once, even with CPU hogs beside
//! them, writing nothing durably on their way out; and `clean` removes the lock and token
//! files it left, never those of a launcher that is alive.

use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

use crate::support::*;
use cpsloop_runtime::ipc::token::token_path;
use cpsloop_runtime::launcher::lock::lock_path;

/// Two busy processes, killed when dropped.
struct Hogs(Vec<Child>);

impl Hogs {
    fn start() -> Self {
        let hog = || {
            Command::new("sh")
                .args(["-c", "while :; do :; done"])
                .stdout(Stdio::null())
                .spawn()
                .expect("a CPU hog starts")
        };
        Self(vec![hog(), hog()])
    }
}

impl Drop for Hogs {
    fn drop(&mut self) {
        for h in &mut self.0 {
            let _ = h.kill();
            let _ = h.wait();
        }
    }
}

fn all_roles(id: &str) -> Vec<i32> {
    ["plant", "attacker", "controller"]
        .iter()
        .flat_map(|r| role_pids(r, id))
        .collect()
}

/// A realtime loop that steps for a long time, its three roles up.
fn stepping(tag: &str) -> Running {
    let run = LoopUnderTest::new(tag)
        .mode_realtime()
        .steps(100_000_000)
        .spawn()
        .wait_stepping();
    assert_eq!(all_roles(&run.id).len(), 3, "three role processes");
    run
}

#[test]
fn roles_exit_at_once_after_a_sigkill_of_their_launcher_beside_cpu_hogs() {
    let _machine = alone_on_the_machine();
    for round in 0..2 {
        let mut run = stepping(&format!("death-{round}"));
        let id = run.id.clone();
        let hogs = Hogs::start();
        let killed = Instant::now();
        kill(run.pid(), libc::SIGKILL);
        let _ = run.child.wait();
        // Generous: only a role that hangs on its way out (or waits on the disk for
        // seconds) misses it; the parent-death watch alone takes 50 ms.
        let gone = wait_for(Duration::from_secs(10), || all_roles(&id).is_empty());
        let took = killed.elapsed();
        drop(hogs);
        assert!(
            gone,
            "round {round}: roles {:?} still there after {took:?}",
            all_roles(&id)
        );
    }
}

/// Every fsync of the workspace goes through the one function that skips it in a role that
/// is ending, so a role ended by a signal or its launcher's death never syncs.
#[test]
fn every_sync_goes_through_the_gate_that_an_ending_role_skips() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut offenders = Vec::new();
    let mut stack = vec![root.to_path_buf()];
    while let Some(dir) = stack.pop() {
        for entry in std::fs::read_dir(&dir).expect("a source folder").flatten() {
            let path = entry.path();
            let name = entry.file_name();
            if path.is_dir() {
                if !matches!(name.to_str(), Some("target" | ".git" | "tests")) {
                    stack.push(path);
                }
                continue;
            }
            if path.extension().is_none_or(|e| e != "rs") {
                continue;
            }
            let text = std::fs::read_to_string(&path).expect("a source file");
            // Test modules may sync what they like.
            let text = text.split("#[cfg(test)]").next().unwrap_or_default();
            for (i, line) in text.lines().enumerate() {
                let code = line.split("//").next().unwrap_or_default();
                let syncs = ["sync_all(", "sync_data(", "fsync(", "fdatasync(", "syncfs("];
                if syncs.iter().any(|s| code.contains(s)) {
                    offenders.push(format!("{}:{}: {}", path.display(), i + 1, line.trim()));
                }
            }
        }
    }
    let gate = root.join("runtime/src/output.rs").display().to_string();
    offenders.retain(|o| !(o.starts_with(&gate) && o.ends_with("file.sync_all()")));
    assert!(
        offenders.is_empty(),
        "syncs outside the gate: {offenders:#?}"
    );
}

#[test]
fn clean_removes_the_lock_and_token_of_a_killed_launcher_only() {
    let _machine = sharing_the_machine();
    let mut dead = stepping("stale-dead");
    let live = stepping("stale-live");
    let (dead_id, live_id) = (dead.id.clone(), live.id.clone());
    kill(dead.pid(), libc::SIGKILL);
    let _ = dead.child.wait();
    assert!(
        wait_for(Duration::from_secs(20), || all_roles(&dead_id).is_empty()),
        "the dead launcher's roles exit"
    );
    assert!(lock_path(&dead_id).exists() && token_path(&dead_id).exists());

    // The live launcher's files stay, asked by id or with every loop.
    for args in [vec!["clean", "--loop", &live_id], vec!["clean"]] {
        let out = cpsloop(&args);
        let stdout = ok(&out);
        assert!(lock_path(&live_id).exists(), "{args:?}: {stdout}");
        assert!(token_path(&live_id).exists(), "{args:?}: {stdout}");
    }
    assert!(
        !lock_path(&dead_id).exists(),
        "the dead launcher's lock is gone"
    );
    assert!(
        !token_path(&dead_id).exists(),
        "the dead launcher's token is gone"
    );

    // And by id: the dead one's files are reported, then there is nothing left to remove.
    let out = cpsloop(&["clean", "--loop", &dead_id]);
    assert!(ok(&out).contains("nothing to remove"), "{}", ok(&out));
    kill(live.pid(), libc::SIGINT);
    let _ = live.wait();
}

#[test]
fn clean_names_the_stale_files_it_removes() {
    let _machine = sharing_the_machine();
    let mut dead = stepping("stale-named");
    let id = dead.id.clone();
    kill(dead.pid(), libc::SIGKILL);
    let _ = dead.child.wait();
    assert!(wait_for(Duration::from_secs(20), || all_roles(&id).is_empty()));
    let out = cpsloop(&["clean", "--loop", &id]);
    let stdout = ok(&out);
    for path in [lock_path(&id), token_path(&id)] {
        assert!(
            stdout.contains(&format!(
                "removed {} (its launcher is gone)",
                path.display()
            )),
            "{stdout}"
        );
        assert!(!path.exists());
    }
    assert!(!stdout.contains("nothing to remove"), "{stdout}");
}
