//! Scheduling priority of the launcher's background threads: the trajectory writer (and a
//! recording's writer) run at a higher nice value than the loop, so that on a machine with
//! fewer CPUs than processes the scheduler gives the roles the CPU first (docs/PERFORMANCE.md,
//! "Telemetry off the critical path").
//!
//! Only the writing threads are lowered, never the launcher's main thread: on Linux a nice
//! value is per thread and a child inherits the one of the thread that forks it, so a role
//! the main thread restarts would run lowered too, and an unprivileged process cannot raise
//! it back.

/// Nice value of the launcher's writer threads when none is given.
pub const DEFAULT_RECORDER_NICE: i32 = 10;

/// The nice values a writer thread may be given (0: the loop's own priority; 19: lowest).
pub const RECORDER_NICE_RANGE: std::ops::RangeInclusive<i32> = 0..=19;

/// Why a nice value was not applied.
#[derive(Debug, thiserror::Error)]
pub enum PriorityError {
    /// A nice value outside [`RECORDER_NICE_RANGE`].
    #[error("--recorder-nice {0}: out of range; allowed 0 (the loop's priority) to 19 (lowest)")]
    OutOfRange(i32),
    /// The kernel refused the nice value.
    #[error("setting the nice value of this thread to {nice}: {source}")]
    Set {
        /// The nice value.
        nice: i32,
        /// The kernel's reason.
        #[source]
        source: std::io::Error,
    },
}

/// Checks `nice` is in [`RECORDER_NICE_RANGE`].
pub fn check_nice(nice: i32) -> Result<i32, PriorityError> {
    if RECORDER_NICE_RANGE.contains(&nice) {
        Ok(nice)
    } else {
        Err(PriorityError::OutOfRange(nice))
    }
}

/// Lowers the calling thread only to nice value `nice` (Linux: `setpriority(PRIO_PROCESS,
/// tid)` addresses one thread). A thread already at that value or lower in priority is left
/// as it is (raising it would need privilege).
pub fn set_this_thread_nice(nice: i32) -> Result<(), PriorityError> {
    let nice = check_nice(nice)?;
    let set_err = |e: std::io::Error| PriorityError::Set { nice, source: e };
    if this_thread_nice().map_err(set_err)? >= nice {
        return Ok(());
    }
    let tid = rustix::thread::gettid();
    rustix::process::setpriority_process(Some(tid), nice).map_err(|e| set_err(e.into()))
}

/// The nice value of the calling thread.
pub fn this_thread_nice() -> std::io::Result<i32> {
    let tid = rustix::thread::gettid();
    rustix::process::getpriority_process(Some(tid)).map_err(Into::into)
}

/// [`set_this_thread_nice`], a failure logged rather than returned (a writer that keeps the
/// loop's priority still writes everything).
pub fn lower_this_thread(nice: i32, what: &str) {
    if let Err(e) = set_this_thread_nice(nice) {
        tracing::warn!(thread = what, "{e}; it keeps the loop's priority");
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_this_thread_is_lowered() {
        let before = this_thread_nice().expect("own nice");
        let lowered = std::thread::spawn(|| {
            set_this_thread_nice(5).expect("lowering a thread needs no privilege");
            this_thread_nice().expect("own nice")
        })
        .join()
        .expect("thread");
        assert_eq!(lowered, before.max(5));
        assert_eq!(this_thread_nice().expect("own nice"), before);
    }

    #[test]
    fn out_of_range_names_the_value() {
        let e = check_nice(-1).expect_err("negative");
        assert!(e.to_string().contains("--recorder-nice -1"), "{e}");
        assert!(check_nice(20).is_err());
        assert_eq!(check_nice(19).expect("19"), 19);
    }
}
