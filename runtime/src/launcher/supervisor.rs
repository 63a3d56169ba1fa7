//! The role children of one loop: spawn, watch, stop, reap (a zombie keeps its iceoryx2 lock).
//!
//! A child never outlives its launcher: the kernel sends it SIGTERM when the launcher dies
//! (`PR_SET_PDEATHSIG`, set between fork and exec), it watches its parent pid (passed in
//! [`LAUNCHER_PID_ENV`]), and [`RoleGroup`] stops and reaps every child when it is dropped, so
//! every return path of the launcher, `?` included, ends its roles.

use std::io::BufRead;
use std::os::unix::process::{CommandExt, ExitStatusExt};
use std::process::{Child, ChildStderr, Command, ExitStatus, Stdio};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use rustix::process::{Pid, Signal};

use super::role_exe::RoleExe;
use crate::ipc::cleanup::remove_dead_nodes;
use crate::ipc::token::{RunToken, RUN_TOKEN_ENV};
pub use crate::proc::LAUNCHER_PID_ENV;
use crate::runner::Stalled;
use crate::RoleName;

/// SIGTERM-to-SIGKILL grace when a [`RoleGroup`] or a [`RoleChild`] is dropped.
pub const STOP_GRACE: Duration = Duration::from_millis(1000);
/// How often a stop checks whether the children have exited.
const STOP_POLL: Duration = Duration::from_millis(5);
/// How long [`RoleChild::reason`] waits for an exited child's last stderr lines.
const REASON_WAIT: Duration = Duration::from_millis(500);

/// Copies a role's stderr to the launcher's, line by line, and keeps the last `error: …`
/// line: the role's own reason for failing, relayed into `summary.failure`.
struct StderrRelay {
    reason: Arc<Mutex<Option<String>>>,
    thread: Option<JoinHandle<()>>,
}

impl StderrRelay {
    fn start(role: &'static str, stderr: ChildStderr) -> Result<Self> {
        let reason = Arc::new(Mutex::new(None));
        let keep = Arc::clone(&reason);
        let thread = std::thread::Builder::new()
            .name(format!("{role}-stderr"))
            .spawn(move || {
                for line in std::io::BufReader::new(stderr).lines() {
                    let Ok(line) = line else { break };
                    eprintln!("{line}");
                    if let Some(why) = line.strip_prefix("error: ") {
                        if let Ok(mut r) = keep.lock() {
                            *r = Some(why.to_string());
                        }
                    }
                }
            })
            .with_context(|| format!("starting the {role} stderr relay"))?;
        Ok(Self {
            reason,
            thread: Some(thread),
        })
    }

    /// The last reason line, after waiting (at most `wait`) for the stream to end.
    fn reason(&mut self, wait: Duration) -> Option<String> {
        let until = Instant::now() + wait;
        if let Some(t) = &self.thread {
            while !t.is_finished() && Instant::now() < until {
                std::thread::sleep(Duration::from_millis(2));
            }
        }
        if self.thread.as_ref().is_some_and(JoinHandle::is_finished) {
            if let Some(t) = self.thread.take() {
                let _ = t.join();
            }
        }
        self.reason.lock().ok().and_then(|r| r.clone())
    }
}

/// One spawned role.
pub struct RoleChild {
    /// The role's name.
    pub role: &'static str,
    child: Child,
    /// Its exit status, once reaped.
    pub status: Option<ExitStatus>,
    /// It had to be killed with SIGKILL (its iceoryx2 resources are left behind).
    pub killed: bool,
    stderr: Option<StderrRelay>,
}

/// Why a role ended, in words (exit code or signal).
pub fn describe(status: &ExitStatus) -> String {
    match (status.code(), status.signal()) {
        (Some(c), _) => format!("exited with status {c}"),
        (None, Some(sig)) => format!(
            "was killed by signal {sig}{}",
            if sig == 9 { " (SIGKILL)" } else { "" }
        ),
        _ => "ended".to_string(),
    }
}

/// Makes the kernel send SIGTERM to the child started by `cmd` when this process dies, and
/// refuses to start it if this process is already gone by then.
fn die_with_parent(cmd: &mut Command) {
    let parent = rustix::process::getpid();
    // SAFETY: the closure runs in the forked child before exec; it only makes two
    // async-signal-safe system calls (prctl, getppid) and allocates nothing.
    unsafe {
        cmd.pre_exec(move || {
            rustix::process::set_parent_process_death_signal(Some(Signal::TERM))?;
            // The parent may have died between fork and prctl: then no signal would come.
            if rustix::process::getppid() != Some(parent) {
                return Err(rustix::io::Errno::SRCH.into());
            }
            Ok(())
        });
    }
}

impl RoleChild {
    /// Starts `role` with `args…` and the run's `token` in its environment.
    pub fn spawn(
        role: &'static str,
        exe: &RoleExe,
        args: &[String],
        token: &RunToken,
    ) -> Result<Self> {
        let mut cmd = exe.command(role);
        cmd.args(args).env(RUN_TOKEN_ENV, token.as_str());
        Self::spawn_command(role, cmd)
    }

    /// Starts `cmd` (stdin and stdout closed, stderr relayed to this process's) as the
    /// process of `role`, bound to this process's lifetime.
    pub fn spawn_command(role: &'static str, mut cmd: Command) -> Result<Self> {
        cmd.env(LAUNCHER_PID_ENV, std::process::id().to_string());
        die_with_parent(&mut cmd);
        let child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::piped())
            .spawn()
            .with_context(|| format!("starting the {role} process"))?;
        let mut me = Self {
            role,
            stderr: None,
            child,
            status: None,
            killed: false,
        };
        // From here on a failure drops `me`, which stops and reaps the child.
        if let Some(err) = me.child.stderr.take() {
            me.stderr = Some(StderrRelay::start(role, err)?);
        }
        Ok(me)
    }

    /// The role's own reason for failing: its last `error: …` line on stderr, without the
    /// `<role> process (loop …): ` prefix every role error carries.
    pub fn reason(&mut self) -> Option<String> {
        let why = self.stderr.as_mut()?.reason(REASON_WAIT)?;
        let prefix = format!("{} process (loop ", self.role);
        Some(
            match why.strip_prefix(&prefix).and_then(|r| r.split_once("): ")) {
                Some((_, rest)) => rest.to_string(),
                None => why,
            },
        )
    }

    /// The peer this role gave up waiting on, from its exit code ([`Stalled::exit_code`]).
    pub fn stalled_peer(&self) -> Option<RoleName> {
        Stalled::peer_of_exit_code(self.status?.code()?)
    }

    /// The kernel's state of a child that has not exited, in words, unless it is plainly
    /// running or sleeping.
    pub fn proc_state(&self) -> Option<&'static str> {
        let stat = std::fs::read_to_string(format!("/proc/{}/stat", self.pid())).ok()?;
        let state = stat.rsplit_once(')')?.1.trim_start().chars().next()?;
        match state {
            'T' => Some("stopped (SIGSTOP or SIGTSTP)"),
            't' => Some("stopped by a tracer"),
            'D' => Some("in uninterruptible sleep"),
            'Z' => Some("a zombie"),
            _ => None,
        }
    }

    /// Whether the child is stopped (SIGSTOP, a tracer): it will not exit on its own.
    pub fn is_stopped(&self) -> bool {
        self.proc_state().is_some_and(|s| s.starts_with("stopped"))
    }

    /// Why the role ended, in words: its exit status and its own reason line.
    pub fn failure(&mut self) -> String {
        let status = self.status.map(|s| describe(&s)).unwrap_or_default();
        match self.reason() {
            Some(r) => format!("the {} process {status}: {r}", self.role),
            None => format!("the {} process {status}", self.role),
        }
    }

    /// The role's process id.
    pub fn pid(&self) -> u32 {
        self.child.id()
    }

    /// Non-blocking: the exit status once the child ended (reaped).
    pub fn poll(&mut self) -> Option<ExitStatus> {
        if self.status.is_none() {
            if let Ok(Some(st)) = self.child.try_wait() {
                self.status = Some(st);
            }
        }
        self.status
    }

    /// Sends SIGTERM unless the child has already been reaped, and SIGCONT so that a stopped
    /// child (SIGSTOP) handles it now instead of waiting for SIGKILL.
    fn terminate(&mut self) {
        if self.poll().is_none() {
            // Not reaped yet, so the pid is still ours (not reused).
            let pid = Pid::from_child(&self.child);
            let _ = rustix::process::kill_process(pid, Signal::TERM);
            let _ = rustix::process::kill_process(pid, Signal::CONT);
        }
    }

    /// SIGKILL unless it has exited; always reaps.
    fn kill_and_reap(&mut self) {
        if self.poll().is_some() {
            return;
        }
        self.killed = true;
        let _ = self.child.kill();
        if let Ok(st) = self.child.wait() {
            self.status = Some(st);
        }
    }

    /// SIGTERM, then SIGKILL after `grace`; always reaps.
    pub fn stop(&mut self, grace: Duration) {
        self.terminate();
        let until = Instant::now() + grace;
        while Instant::now() < until && self.poll().is_none() {
            std::thread::sleep(STOP_POLL);
        }
        self.kill_and_reap();
    }
}

impl Drop for RoleChild {
    fn drop(&mut self) {
        self.stop(STOP_GRACE);
    }
}

/// The roles of one loop; dropping it stops and reaps them all (see [`RoleGroup::stop_all`]).
pub struct RoleGroup {
    loop_id: String,
    token: RunToken,
    children: Vec<RoleChild>,
}

impl RoleGroup {
    /// The roles of loop `loop_id`, started with the run's `token`.
    pub fn new(loop_id: &str, token: &RunToken) -> Self {
        Self {
            loop_id: loop_id.to_string(),
            token: token.clone(),
            children: Vec::new(),
        }
    }

    /// Starts `role` and adds it to the group.
    pub fn spawn(&mut self, role: &'static str, exe: &RoleExe, args: &[String]) -> Result<()> {
        self.children
            .push(RoleChild::spawn(role, exe, args, &self.token)?);
        Ok(())
    }

    /// Starts `role` again in place of child `index` (which has exited).
    pub fn respawn(&mut self, index: usize, exe: &RoleExe, args: &[String]) -> Result<()> {
        let role = self.children[index].role;
        self.children[index] = RoleChild::spawn(role, exe, args, &self.token)?;
        Ok(())
    }

    /// (role, pid) of every child.
    pub fn pids(&self) -> Vec<(&'static str, u32)> {
        self.children.iter().map(|c| (c.role, c.pid())).collect()
    }

    /// SIGTERM to every child at once, SIGKILL to those still running after `grace`; reaps
    /// all. Removes the iceoryx2 resources of any it had to kill.
    pub fn stop_all(&mut self, grace: Duration) {
        self.children.iter_mut().for_each(RoleChild::terminate);
        let until = Instant::now() + grace;
        while Instant::now() < until && self.children.iter_mut().any(|c| c.poll().is_none()) {
            std::thread::sleep(STOP_POLL);
        }
        self.children.iter_mut().for_each(RoleChild::kill_and_reap);
        if self.children.iter().any(|c| c.killed) {
            match remove_dead_nodes(Some(&self.loop_id)) {
                Ok(removed) => tracing::info!(?removed, "removed the killed roles' resources"),
                Err(e) => {
                    tracing::warn!(error = %e, "could not remove the killed roles' resources")
                }
            }
        }
    }
}

impl std::ops::Deref for RoleGroup {
    type Target = [RoleChild];
    fn deref(&self) -> &[RoleChild] {
        &self.children
    }
}

impl std::ops::DerefMut for RoleGroup {
    fn deref_mut(&mut self) -> &mut [RoleChild] {
        &mut self.children
    }
}

impl Drop for RoleGroup {
    fn drop(&mut self) {
        self.stop_all(STOP_GRACE);
    }
}
