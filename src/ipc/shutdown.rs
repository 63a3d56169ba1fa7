//! SIGINT/SIGTERM: a process-wide flag every wait loop checks, so Ctrl-C stops a loop cleanly
//! (ports and nodes are dropped, iceoryx2 removes their files).

use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;

use anyhow::{Context, Result};

/// Set once a termination signal arrived.
#[derive(Clone)]
pub struct Shutdown(Arc<AtomicBool>);

impl Shutdown {
    /// Installs the handlers (idempotent per process).
    pub fn install() -> Result<Self> {
        let flag = Arc::new(AtomicBool::new(false));
        for sig in [signal_hook::consts::SIGINT, signal_hook::consts::SIGTERM] {
            signal_hook::flag::register(sig, Arc::clone(&flag))
                .context("installing signal handlers")?;
        }
        Ok(Self(flag))
    }

    /// A flag no signal sets (tests, benches).
    pub fn never() -> Self {
        Self(Arc::new(AtomicBool::new(false)))
    }

    pub fn requested(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}
