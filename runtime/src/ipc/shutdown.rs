//! SIGINT/SIGTERM: a process-wide flag every wait loop checks, so Ctrl-C stops a loop cleanly
//! (ports and nodes are dropped, iceoryx2 removes their files). A role started by the launcher
//! also sets it when its parent changes (the launcher died), see [`Shutdown::watch_parent`].

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::{Arc, OnceLock};
use std::time::Duration;

use anyhow::{Context, Result};

/// How often a role compares its parent pid with the launcher's.
const PARENT_CHECK: Duration = Duration::from_millis(50);

/// What [`Shutdown::request`] stores (no signal has this number).
const REQUESTED: usize = usize::MAX;

/// The shutdown flag of this process when it is a role ([`Shutdown::mark_role`]).
static ROLE: OnceLock<Shutdown> = OnceLock::new();

/// True in a role process whose end was asked for (a signal, or its launcher died): it
/// writes nothing durably on its way out ([`crate::output::sync_file`] skips its syncs).
/// What must survive a role's death is already durable, or is the launcher's to write.
pub fn role_is_ending() -> bool {
    ROLE.get().is_some_and(Shutdown::requested)
}

/// Set once a termination signal arrived: 0 until then, else the signal's number (or
/// [`REQUESTED`]).
#[derive(Clone)]
pub struct Shutdown(Arc<AtomicUsize>);

impl Shutdown {
    /// Installs the handlers (idempotent per process).
    pub fn install() -> Result<Self> {
        let flag = Arc::new(AtomicUsize::new(0));
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register_usize(sig, Arc::clone(&flag), sig as usize)
                .context("installing signal handlers")?;
        }
        Ok(Self(flag))
    }

    /// Makes this the flag of a role process: once it is set, [`role_is_ending`] is true
    /// (the first call in a process wins).
    pub fn mark_role(&self) {
        let _ = ROLE.set(self.clone());
    }

    /// A flag no signal sets (tests, benches).
    pub fn never() -> Self {
        Self(Arc::new(AtomicUsize::new(0)))
    }

    /// True once termination was requested.
    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed) != 0
    }

    /// What asked this process to stop, in words (None: nothing yet).
    pub fn cause(&self) -> Option<&'static str> {
        match self.0.load(Ordering::Relaxed) {
            0 => None,
            s if s == signal_hook::consts::SIGINT as usize => Some("SIGINT (Ctrl-C)"),
            s if s == signal_hook::consts::SIGTERM as usize => Some("SIGTERM"),
            _ => Some("a shutdown request"),
        }
    }

    /// Asks every wait of this process to stop, as a termination signal does.
    pub fn request(&self) {
        // A signal that came first stays the cause.
        let _ = self
            .0
            .compare_exchange(0, REQUESTED, Ordering::Relaxed, Ordering::Relaxed);
    }

    /// Requests shutdown as soon as this process's parent is no longer `parent` (it died and
    /// the process was re-parented). Checks now, then every [`PARENT_CHECK`] on a thread of
    /// its own, so the role's loop does no extra work per step.
    pub fn watch_parent(&self, parent: rustix::process::Pid) -> Result<()> {
        if parent_is_gone(parent) {
            self.request();
            return Ok(());
        }
        let flag = self.clone();
        std::thread::Builder::new()
            .name("parent-watch".into())
            .spawn(move || {
                while !flag.requested() {
                    if parent_is_gone(parent) {
                        tracing::warn!(?parent, "the launcher is gone: stopping");
                        flag.request();
                        return;
                    }
                    std::thread::sleep(PARENT_CHECK);
                }
            })
            .context("starting the parent-watch thread")?;
        Ok(())
    }
}

fn parent_is_gone(parent: rustix::process::Pid) -> bool {
    rustix::process::getppid() != Some(parent)
}
