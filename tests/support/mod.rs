//! The shared test library of the integration tests (`tests/it/`, one test binary): starting
//! `cpsloop` and its loops ([`LoopUnderTest`]), waiting for conditions ([`wait_for`] and the
//! conditions below it), and reading what a run left.
//!
//! Every test of `tests/it` runs in one process, on parallel threads (one per CPU by
//! default), so nothing here, and nothing a test does, may assume that the test is alone in
//! its process or on the machine:
//!
//! - **Loop ids.** [`loop_id`] is unique to this process (its pid) and to the tag a test gives
//!   it; a tag belongs to the first test that asks for it, and another test asking for the
//!   same tag panics, naming both (a loop shared by two tests would refuse one of them as a
//!   second launcher, or mix their frames). Tests name their tags after their module
//!   (`zenoh-kill`, `fault-sigstop`, …).
//! - **The machine.** One lock, [`sharing_the_machine`] / [`alone_on_the_machine`] (a
//!   reader-writer lock over the machine): a test that starts a loop, role processes or a
//!   recorder, or runs a study on several CPUs, holds it shared, and runs beside other such
//!   tests (two at a time on two CPUs, as the tests of one file did when each file was a
//!   binary of its own). A test that must have the machine to itself, because it loads every
//!   CPU (`--load 2`, `cpsloop bench`, the book's examples), stops a launcher or a role and
//!   bounds how long the rest takes, or runs Zenoh loops (whose thread pools starve each
//!   other on two CPUs), holds it alone: no other loop runs meanwhile. This replaces the
//!   per-file locks the launcher-fault and Zenoh tests had. Tests that start no process, or
//!   only `sim` runs and refused command lines, take neither and may run beside anything.
//!   A thread holds at most one guard at a time (taking a second one panics instead of
//!   deadlocking behind a waiting writer).
//! - **iceoryx2 files.** No test removes what another loop left: `cpsloop clean` is always
//!   given the test's own `--loop` (without it, it removes the dead nodes of every loop on
//!   the machine), and what tests count (processes, nodes, services, the token and lock
//!   files under /tmp/iceoryx2) is always filtered by their own loop id.
//! - **Process state.** No test sets environment variables or changes the current directory
//!   of the test process: children get theirs through [`std::process::Command`]. The
//!   counting allocator of the `no_alloc` module is the binary's global allocator; it counts
//!   only on a thread that armed it, so it sees no other test's allocations.
//! - **Children.** Every child started by [`spawn`] (and so by [`LoopUnderTest::spawn`]) dies
//!   with the test thread that started it (`PR_SET_PDEATHSIG`): a failed test leaves no loop
//!   running beside the next one.
//!
//! Waits are on conditions, never fixed sleeps: [`wait_for`] with [`loop_stepping`],
//! [`attacker_step`], [`rows_started`], [`recorder_attached`] or a line of a child's log
//! ([`StderrLog`]). Where a test sleeps for a fixed time, it says why: the sleep is what it
//! tests (a launcher stopped for 2 s), or (once) it gives a process a head start to a point
//! nothing outside the process shows.
#![allow(dead_code)]

pub mod mcap_edit;

use std::cell::Cell;
use std::collections::BTreeMap;
use std::io::Read;
use std::os::unix::process::CommandExt;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Output, Stdio};
use std::sync::{Arc, Mutex, RwLock, RwLockReadGuard, RwLockWriteGuard};
use std::time::{Duration, Instant};

pub fn exe() -> PathBuf {
    PathBuf::from(env!("CARGO_BIN_EXE_cpsloop"))
}

/// A loop id unique to this test process and `tag`. The tag belongs to the test that asks for
/// it first: another test asking for the same tag panics (see the module's documentation).
pub fn loop_id(tag: &str) -> String {
    claim_tag(tag);
    format!("t{}-{tag}", std::process::id())
}

/// Records that the current test uses `tag`; panics when another test does. A thread without
/// a test's name (the main thread, a thread a test spawned) is not checked.
fn claim_tag(tag: &str) {
    static OWNERS: Mutex<BTreeMap<String, String>> = Mutex::new(BTreeMap::new());
    let current = std::thread::current();
    let Some(test) = current.name().filter(|n| *n != "main") else {
        return;
    };
    let mut owners = OWNERS.lock().unwrap_or_else(|e| e.into_inner());
    match owners.get(tag) {
        Some(owner) if owner != test => panic!(
            "loop id tag `{tag}` is used by the tests `{owner}` and `{test}`: give each test \
             tags of its own"
        ),
        Some(_) => {}
        None => {
            owners.insert(tag.to_string(), test.to_string());
        }
    }
}

/// The machine, shared between the tests that start processes (see the module's
/// documentation).
static MACHINE: RwLock<()> = RwLock::new(());

thread_local! {
    /// Whether this thread holds a [`MachineGuard`] (a second one could deadlock).
    static HOLDS_MACHINE: Cell<bool> = const { Cell::new(false) };
}

/// A hold on [`MACHINE`], shared or alone; released when dropped.
pub struct MachineGuard {
    _shared: Option<RwLockReadGuard<'static, ()>>,
    _alone: Option<RwLockWriteGuard<'static, ()>>,
}

impl Drop for MachineGuard {
    fn drop(&mut self) {
        HOLDS_MACHINE.with(|h| h.set(false));
    }
}

fn hold_machine() {
    HOLDS_MACHINE.with(|h| {
        assert!(
            !h.replace(true),
            "this test holds the machine already: take one guard per test"
        );
    });
}

/// For a test that starts a loop, role processes or a recorder, or runs a study on several
/// CPUs: it runs beside other such tests, never beside one that holds
/// [`alone_on_the_machine`].
pub fn sharing_the_machine() -> MachineGuard {
    hold_machine();
    MachineGuard {
        _shared: Some(MACHINE.read().unwrap_or_else(|e| e.into_inner())),
        _alone: None,
    }
}

/// For a test that needs the machine to itself: it loads every CPU, bounds how long processes
/// take to react to a fault, or runs Zenoh loops. No test holding [`sharing_the_machine`]
/// runs meanwhile.
pub fn alone_on_the_machine() -> MachineGuard {
    hold_machine();
    MachineGuard {
        _shared: None,
        _alone: Some(MACHINE.write().unwrap_or_else(|e| e.into_inner())),
    }
}

pub fn cpsloop(args: &[&str]) -> Output {
    Command::new(exe())
        .args(args)
        .output()
        .expect("cpsloop runs")
}

/// A `cpsloop` process killed when the test thread that started it ends: a failed test
/// leaves no loop running (its roles follow their launcher).
pub fn spawn(args: &[&str]) -> Child {
    spawn_env(args, &[])
}

/// [`spawn`] with extra environment variables. The test's own `RUST_LOG` is not passed on
/// (only one given in `env` is): the child's stderr is a pipe the test reads at the end, and a
/// verbose log would fill it and block the child mid-run.
pub fn spawn_env(args: &[&str], env: &[(&str, &str)]) -> Child {
    spawn_in(None, args, env)
}

/// [`spawn_env`] with working folder `cwd` (None: the test's).
pub fn spawn_in(cwd: Option<&Path>, args: &[&str], env: &[(&str, &str)]) -> Child {
    let mut cmd = Command::new(exe());
    if let Some(dir) = cwd {
        cmd.current_dir(dir);
    }
    cmd.env_remove("RUST_LOG");
    cmd.envs(env.iter().copied());
    // SAFETY: the closure runs in the forked child before exec; it makes one
    // async-signal-safe system call (prctl) and allocates nothing.
    unsafe {
        cmd.pre_exec(|| {
            if libc::prctl(libc::PR_SET_PDEATHSIG, libc::SIGKILL) != 0 {
                return Err(std::io::Error::last_os_error());
            }
            Ok(())
        });
    }
    cmd.args(args)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("cpsloop starts")
}

/// The stdout of a process that must have succeeded (its output is in the panic otherwise).
pub fn ok(o: &Output) -> String {
    assert!(
        o.status.success(),
        "stdout: {}\nstderr: {}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8_lossy(&o.stdout).into_owned()
}

pub fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("reading {}: {e}", path.display()))
}

pub fn summary(dir: &Path) -> serde_json::Value {
    serde_json::from_slice(&read(&dir.join("summary.json"))).expect("summary.json is JSON")
}

/// Pids of live processes whose command line contains every one of `needles`.
pub fn pids_with(needles: &[&str]) -> Vec<i32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<i32>() else {
            continue;
        };
        let Ok(cmd) = std::fs::read(entry.path().join("cmdline")) else {
            continue;
        };
        let args: Vec<String> = cmd
            .split(|b| *b == 0)
            .map(|a| String::from_utf8_lossy(a).into_owned())
            .collect();
        if needles.iter().all(|n| args.iter().any(|a| a == n)) {
            out.push(pid);
        }
    }
    out
}

/// Waits until `cond` holds or `timeout` passes.
pub fn wait_for(timeout: Duration, mut cond: impl FnMut() -> bool) -> bool {
    let until = Instant::now() + timeout;
    while Instant::now() < until {
        if cond() {
            return true;
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    false
}

/// Files of iceoryx2 whose names mention this loop id (services are hashed, so also check the
/// iceoryx2 view through the library).
pub fn loop_leftovers(loop_id: &str) -> Vec<String> {
    let mut left = cpsloop_runtime::ipc::cleanup::loop_services(loop_id).unwrap_or_default();
    left.extend(cpsloop_runtime::ipc::cleanup::alive_nodes(loop_id).unwrap_or_default());
    left.extend(cpsloop_runtime::ipc::cleanup::dead_nodes(loop_id).unwrap_or_default());
    left
}

pub fn kill(pid: i32, sig: i32) {
    let pid = rustix::process::Pid::from_raw(pid).expect("a positive pid");
    let sig = rustix::process::Signal::from_named_raw(sig).expect("a named signal");
    // At worst the process is gone already (ESRCH).
    let _ = rustix::process::kill_process(pid, sig);
}

/// True once the launcher's trajectory temp file in `dir` holds data: rows are being written
/// (the launcher formats rows in chunks of 65536 while a long loop runs, ≈ 1 s of lockstep).
pub fn rows_started(dir: &Path) -> bool {
    std::fs::read_dir(dir)
        .into_iter()
        .flatten()
        .flatten()
        .any(|e| {
            let name = e.file_name().to_string_lossy().into_owned();
            name.starts_with("trajectory.csv")
                && name.ends_with(".tmp")
                && e.metadata().map(|m| m.len() > 0).unwrap_or(false)
        })
}

/// Whether the attacker of loop `loop_id` is past step 0, as `cpsloop attack status` reports
/// ("next step N"). Unlike [`rows_started`] it does not depend on the launcher's trajectory
/// writer, which defers rows in large batches (a slow transport fills one only after seconds).
pub fn loop_stepping(loop_id: &str) -> bool {
    let out = cpsloop(&["attack", "status", "--loop", loop_id]);
    let text = String::from_utf8_lossy(&out.stdout);
    text.split("next step ")
        .nth(1)
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse::<u64>().ok())
        .is_some_and(|n| n > 0)
}

/// The step the attacker of loop `id` is at, as `attack status` reports it (0 before it runs,
/// or when it does not answer within a second).
pub fn attacker_step(id: &str) -> u64 {
    let out = cpsloop(&["attack", "status", "--loop", id, "--timeout", "1"]);
    String::from_utf8_lossy(&out.stdout)
        .split("next step ")
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or(0)
}

/// Whether a recorder node of loop `loop_id` (`cpsloop record --loop`, or a role's own
/// `--record`) is on each of the loop's three telemetry services: it has opened them, and its
/// subscriber follows in the same call (iceoryx2's view of the services, read-only: nothing
/// is opened here).
pub fn recorder_attached(loop_id: &str) -> bool {
    use cpsloop_common::naming::{node_role, service_name, Channel, RECORDER_ROLE};
    use iceoryx2::node::NodeView;
    use iceoryx2::prelude::*;
    let wanted = [
        Channel::TelemetryPlant,
        Channel::TelemetryAttacker,
        Channel::TelemetryController,
    ]
    .map(|c| service_name(loop_id, c));
    let mut attached = 0;
    let listed = cpsloop_runtime::ipc::Ipc::list(Config::global_config(), |s| {
        if wanted.iter().any(|w| w == s.static_details.name().as_str()) {
            let recorder_there = s.dynamic_details.as_ref().is_some_and(|d| {
                d.nodes.iter().any(|n| match n {
                    NodeState::Alive(v) => v.details().as_ref().is_some_and(|d| {
                        node_role(loop_id, d.name().as_str())
                            .is_some_and(|(role, _)| role == RECORDER_ROLE)
                    }),
                    _ => false,
                })
            });
            attached += usize::from(recorder_there);
        }
        CallbackProgression::Continue
    });
    listed.is_ok() && attached == wanted.len()
}

/// Pids of the role process `role` of loop `loop_id` (`cpsloop-<role>` or `cpsloop <role>`).
pub fn role_pids(role: &str, loop_id: &str) -> Vec<i32> {
    pids_with(&[loop_id])
        .into_iter()
        .filter(|pid| {
            std::fs::read(format!("/proc/{pid}/cmdline")).is_ok_and(|c| {
                let args: Vec<&[u8]> = c.split(|b| *b == 0).collect();
                cpsloop_runtime::launcher::role_exe::role_of_cmdline(&args) == Some(role)
            })
        })
        .collect()
}

/// The stderr of a child, read on a thread of its own as it comes (so the child never blocks
/// on a full pipe), to wait for a line of its log before the child has ended.
pub struct StderrLog {
    text: Arc<Mutex<String>>,
    reader: std::thread::JoinHandle<()>,
}

impl StderrLog {
    /// Takes over `child`'s stderr (which must be piped).
    pub fn of(child: &mut Child) -> Self {
        let mut stderr = child.stderr.take().expect("a piped stderr");
        let text = Arc::new(Mutex::new(String::new()));
        let sink = text.clone();
        let reader = std::thread::spawn(move || {
            let mut buf = [0u8; 4096];
            while let Ok(n) = stderr.read(&mut buf) {
                if n == 0 {
                    break;
                }
                let mut text = sink.lock().unwrap_or_else(|e| e.into_inner());
                text.push_str(&String::from_utf8_lossy(&buf[..n]));
            }
        });
        Self { text, reader }
    }

    /// What the child wrote so far.
    pub fn text(&self) -> String {
        self.text.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Waits (at most `timeout`) until the child wrote a line containing `needle`.
    pub fn wait_for_line(&self, timeout: Duration, needle: &str) -> bool {
        wait_for(timeout, || self.text().lines().any(|l| l.contains(needle)))
    }

    /// Everything the child wrote (once it has ended, or closed its stderr).
    pub fn finish(self) -> String {
        let Self { text, reader } = self;
        let _ = reader.join();
        let text = text.lock().unwrap_or_else(|e| e.into_inner()).clone();
        text
    }
}

/// A `cpsloop run` of a loop of its own (`--loop` from [`loop_id`]), into a fresh temporary
/// folder unless [`LoopUnderTest::out`] names one:
///
/// ```ignore
/// let run = LoopUnderTest::new("tag").args(["--steps", "300"]).mode_realtime().run();
/// assert_eq!(run.summary()["complete"], true);
/// let endless = LoopUnderTest::new("tag2").steps(100_000_000).spawn().wait_stepping();
/// ```
///
/// The command line is `cpsloop run --loop ID --out DIR` and then the options given, in order.
pub struct LoopUnderTest {
    id: String,
    args: Vec<String>,
    env: Vec<(String, String)>,
    out: Option<PathBuf>,
}

impl LoopUnderTest {
    pub fn new(tag: &str) -> Self {
        Self {
            id: loop_id(tag),
            args: Vec::new(),
            env: Vec::new(),
            out: None,
        }
    }

    /// The loop's id.
    pub fn id(&self) -> &str {
        &self.id
    }

    /// More options of `cpsloop run`.
    pub fn args<I, S>(mut self, args: I) -> Self
    where
        I: IntoIterator<Item = S>,
        S: AsRef<str>,
    {
        self.args
            .extend(args.into_iter().map(|a| a.as_ref().to_string()));
        self
    }

    /// `--mode realtime`.
    pub fn mode_realtime(self) -> Self {
        self.args(["--mode", "realtime"])
    }

    /// `--steps N`.
    pub fn steps(self, n: u64) -> Self {
        self.args(["--steps", &n.to_string()])
    }

    /// `--out DIR`: this folder instead of a fresh temporary one.
    pub fn out(mut self, dir: impl Into<PathBuf>) -> Self {
        self.out = Some(dir.into());
        self
    }

    /// An environment variable of the launcher (and so of its roles).
    pub fn env(mut self, key: &str, value: &str) -> Self {
        self.env.push((key.to_string(), value.to_string()));
        self
    }

    fn command_line(&self, out: &Path) -> Vec<String> {
        let mut all = vec![
            "run".to_string(),
            "--loop".to_string(),
            self.id.clone(),
            "--out".to_string(),
            out.to_str().expect("a UTF-8 output folder").to_string(),
        ];
        all.extend(self.args.iter().cloned());
        all
    }

    fn out_dir(&self) -> (PathBuf, Option<tempfile::TempDir>) {
        match &self.out {
            Some(dir) => (dir.clone(), None),
            None => {
                let tmp = tempfile::tempdir().expect("a temporary folder");
                (tmp.path().to_path_buf(), Some(tmp))
            }
        }
    }

    /// Runs the loop to its end (as [`cpsloop`] does: the test's environment is passed on).
    pub fn run(self) -> Finished {
        let (out, tmp) = self.out_dir();
        let output = Command::new(exe())
            .args(self.command_line(&out))
            .envs(self.env.iter().map(|(k, v)| (k, v)))
            .output()
            .expect("cpsloop runs");
        Finished {
            id: self.id,
            output,
            out,
            _tmp: tmp,
        }
    }

    /// Starts the loop and returns at once (as [`spawn_env`] does: killed with the test's
    /// thread, the test's `RUST_LOG` not passed on).
    pub fn spawn(self) -> Running {
        let (out, tmp) = self.out_dir();
        let args = self.command_line(&out);
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let env: Vec<(&str, &str)> = self
            .env
            .iter()
            .map(|(k, v)| (k.as_str(), v.as_str()))
            .collect();
        let child = spawn_env(&args, &env);
        Running {
            id: self.id,
            child,
            out,
            _tmp: tmp,
        }
    }
}

/// A loop that has ended: its output folder and what the launcher printed.
pub struct Finished {
    pub id: String,
    pub output: Output,
    out: PathBuf,
    _tmp: Option<tempfile::TempDir>,
}

impl Finished {
    /// The output folder (`--out`).
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// summary.json of the run.
    pub fn summary(&self) -> serde_json::Value {
        summary(&self.out)
    }

    pub fn stdout(&self) -> String {
        String::from_utf8_lossy(&self.output.stdout).into_owned()
    }

    pub fn stderr(&self) -> String {
        String::from_utf8_lossy(&self.output.stderr).into_owned()
    }

    pub fn status(&self) -> ExitStatus {
        self.output.status
    }

    pub fn success(&self) -> bool {
        self.output.status.success()
    }

    /// The stdout of a run that must have succeeded (see [`ok`]).
    pub fn ok(&self) -> String {
        ok(&self.output)
    }
}

/// A loop still running: its launcher, a child of the test's thread.
pub struct Running {
    pub id: String,
    pub child: Child,
    out: PathBuf,
    _tmp: Option<tempfile::TempDir>,
}

impl Running {
    /// The output folder (`--out`).
    pub fn out(&self) -> &Path {
        &self.out
    }

    /// The launcher's pid.
    pub fn pid(&self) -> i32 {
        self.child.id() as i32
    }

    /// Waits (at most 30 s) until the loop steps ([`loop_stepping`]); panics otherwise, with the
    /// launcher's output when it has ended.
    pub fn wait_stepping(mut self) -> Self {
        let mut ended = false;
        let stepping = wait_for(Duration::from_secs(30), || {
            ended = self.child.try_wait().ok().flatten().is_some();
            !ended && loop_stepping(&self.id)
        });
        if !stepping {
            let why = if ended {
                let out = self.wait();
                format!("the launcher ended: {}\n{}", out.status(), out.stderr())
            } else {
                "within 30 s".to_string()
            };
            panic!("the loop never stepped: {why}");
        }
        self
    }

    /// Waits until the launcher has ended.
    pub fn wait(self) -> Finished {
        let output = self.child.wait_with_output().expect("the launcher ends");
        Finished {
            id: self.id,
            output,
            out: self.out,
            _tmp: self._tmp,
        }
    }
}
