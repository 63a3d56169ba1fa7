//! The role children of one loop: spawn, watch, stop, reap (a zombie keeps its iceoryx2 lock).

use std::os::unix::process::ExitStatusExt;
use std::process::{Child, Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

use anyhow::{Context, Result};

/// One spawned role.
pub struct RoleChild {
    pub role: &'static str,
    child: Child,
    pub status: Option<ExitStatus>,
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

impl RoleChild {
    pub fn spawn(role: &'static str, exe: &std::path::Path, args: &[String]) -> Result<Self> {
        let mut cmd = Command::new(exe);
        cmd.arg(role).args(args);
        Self::spawn_command(role, cmd)
    }

    /// Starts `cmd` (stdin and stdout closed, stderr shared) as the process of `role`.
    pub fn spawn_command(role: &'static str, mut cmd: Command) -> Result<Self> {
        let child = cmd
            .stdin(Stdio::null())
            .stdout(Stdio::null())
            .stderr(Stdio::inherit())
            .spawn()
            .with_context(|| format!("starting the {role} process"))?;
        Ok(Self {
            role,
            child,
            status: None,
        })
    }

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

    /// SIGTERM, then SIGKILL after `grace`; always reaps.
    pub fn stop(&mut self, grace: Duration) {
        if self.poll().is_some() {
            return;
        }
        // SAFETY: kill(2) on our own child's pid, which is not reaped yet (so not reused).
        unsafe { libc::kill(self.child.id() as libc::pid_t, libc::SIGTERM) };
        let until = Instant::now() + grace;
        while Instant::now() < until {
            if self.poll().is_some() {
                return;
            }
            std::thread::sleep(Duration::from_millis(5));
        }
        let _ = self.child.kill();
        if let Ok(st) = self.child.wait() {
            self.status = Some(st);
        }
    }
}
