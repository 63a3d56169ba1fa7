//! Applying a placement: the CPUs this process may use, and pinning the calling thread.

use super::{PinError, PinSpec, Placement, Process};

/// Placing this process failed.
#[derive(Debug, thiserror::Error)]
pub enum PlaceError {
    /// The CPUs this process may use could not be read.
    #[error("reading this process's CPUs")]
    Cpus(#[source] std::io::Error),
    /// A `--pin` value that cannot be placed.
    #[error(transparent)]
    Pin(#[from] PinError),
    /// The kernel refused a CPU the user named.
    #[error("--pin: pinning the {process} to CPU {cpu}")]
    Refused {
        /// The process.
        process: &'static str,
        /// The CPU.
        cpu: usize,
        /// The kernel's reason.
        #[source]
        source: std::io::Error,
    },
}

/// The placement of `spec` on the CPUs this process may use, for roles that wait on events
/// (`events`) or poll.
pub fn placement_here(spec: &PinSpec, events: bool) -> Result<Placement, PlaceError> {
    let cpus = allowed_cpus().map_err(PlaceError::Cpus)?;
    Ok(Placement::resolve(spec, &cpus, events)?)
}

/// Pins the calling thread where `placement` puts `process` (None: unpinned). A CPU the
/// kernel refuses (a container's CPU set, say) only warns under `--pin auto`, and fails a
/// placement the user named.
pub fn pin_process(
    placement: &Placement,
    process: Process,
    spec: &PinSpec,
) -> Result<Option<PinnedThread>, PlaceError> {
    let Some(cpu) = placement.cpu(process) else {
        return Ok(None);
    };
    match PinnedThread::pin(cpu) {
        Ok(p) => {
            tracing::debug!(process = process.name(), cpu, "pinned");
            Ok(Some(p))
        }
        Err(e) if *spec == PinSpec::Auto => {
            tracing::warn!(process = process.name(), cpu, "not pinned: {e}");
            Ok(None)
        }
        Err(source) => Err(PlaceError::Refused {
            process: process.name(),
            cpu,
            source,
        }),
    }
}

/// The CPUs this process may run on, sorted.
pub fn allowed_cpus() -> std::io::Result<Vec<usize>> {
    let set = rustix::thread::sched_getaffinity(None)?;
    Ok((0..rustix::thread::CpuSet::MAX_CPU)
        .filter(|&c| set.is_set(c))
        .collect())
}

/// The calling thread pinned to a CPU until this is dropped, when it gets its CPUs back (a
/// program that embeds the launcher is not left pinned after a run).
pub struct PinnedThread {
    before: rustix::thread::CpuSet,
}

impl PinnedThread {
    /// Pins the calling thread (and the threads it starts meanwhile) to `cpu`.
    pub fn pin(cpu: usize) -> std::io::Result<Self> {
        let before = rustix::thread::sched_getaffinity(None)?;
        pin_this_thread(cpu)?;
        Ok(Self { before })
    }
}

impl Drop for PinnedThread {
    fn drop(&mut self) {
        if let Err(e) = rustix::thread::sched_setaffinity(None, &self.before) {
            tracing::warn!("restoring this thread's CPUs: {e}");
        }
    }
}

/// Pins the calling thread, and so every thread it starts afterwards, to `cpu`.
pub fn pin_this_thread(cpu: usize) -> std::io::Result<()> {
    let mut set = rustix::thread::CpuSet::new();
    set.set(cpu);
    rustix::thread::sched_setaffinity(None, &set)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pinned_thread_gets_its_cpus_back() {
        let (first, all) = std::thread::spawn(|| {
            let all = allowed_cpus().expect("cpus");
            let pinned = PinnedThread::pin(all[0]).expect("pin");
            let first = allowed_cpus().expect("cpus");
            drop(pinned);
            (first, (all, allowed_cpus().expect("cpus")))
        })
        .join()
        .expect("thread");
        assert_eq!(first.len(), 1);
        assert_eq!(all.0, all.1);
    }

    #[test]
    fn this_process_can_read_and_set_its_cpus() {
        let cpus = allowed_cpus().expect("sched_getaffinity");
        assert!(!cpus.is_empty());
        // Pinning a helper thread leaves the test harness's threads alone.
        let first = cpus[0];
        let seen = std::thread::spawn(move || pin_this_thread(first).and_then(|()| allowed_cpus()))
            .join()
            .expect("thread")
            .expect("pinned");
        assert_eq!(seen, vec![first]);
    }
}
