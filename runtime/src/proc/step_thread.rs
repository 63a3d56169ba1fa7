//! A realtime role's step thread, made ready right before its first step: memory locked,
//! stack pre-faulted, timer slack 1 ns, and the scheduling policy asked for (SCHED_FIFO where
//! allowed). Everything the role starts before (its swap server, recorder, Zenoh threads)
//! keeps SCHED_OTHER: a Linux policy is per thread, inherited only by threads started after.

use anyhow::Result;

use super::RoleArgs;
use crate::ipc::WaitStrategy;
use crate::proc::Mode;
use crate::rt::memory::{lock_all_if_safe, prefault_stack};
use crate::rt::sched::{self, RtRequest, SchedError, Scheduling};
use crate::rt::sleep::tight_timer_slack;

/// The request a role of `mode` waiting with `wait` applies: lockstep none (SCHED_OTHER);
/// realtime `--rt-priority` or FIFO where allowed, except that a spinning wait never runs
/// SCHED_FIFO (asked for explicitly, it is refused).
pub fn request_for(
    mode: Mode,
    wait: WaitStrategy,
    rt_priority: Option<u8>,
) -> Result<Option<RtRequest>, SchedError> {
    if mode == Mode::Lockstep {
        return Ok(None);
    }
    let request = RtRequest::from_option(rt_priority)?;
    match (wait, request) {
        (WaitStrategy::Spin, RtRequest::Priority(p)) if p > 0 => Err(SchedError::SpinningFifo),
        (WaitStrategy::Spin, _) => Ok(Some(RtRequest::Priority(0))),
        (_, r) => Ok(Some(r)),
    }
}

/// Makes the calling thread (the role's step thread) ready for `args`'s loop; returns the
/// policy it runs with.
pub fn enter(args: &RoleArgs) -> Result<Scheduling> {
    let Some(request) = request_for(args.mode, args.wait, args.rt_priority)? else {
        return Ok(sched::this_thread());
    };
    if let Err(e) = lock_all_if_safe() {
        tracing::warn!("{e}");
    }
    prefault_stack();
    tight_timer_slack();
    let (got, warning) = sched::apply(request)?;
    if let Some(w) = warning {
        tracing::warn!("{w}");
    }
    tracing::debug!(scheduling = %got, "step thread ready");
    Ok(got)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lockstep_never_changes_the_policy() {
        for p in [None, Some(0), Some(50)] {
            let r = request_for(Mode::Lockstep, WaitStrategy::Hybrid, p).expect("lockstep");
            assert_eq!(r, None);
        }
    }

    #[test]
    fn realtime_asks_for_fifo_unless_spinning() {
        let r = request_for(Mode::Realtime, WaitStrategy::Event, None).expect("auto");
        assert_eq!(r, Some(RtRequest::Auto));
        let r = request_for(Mode::Realtime, WaitStrategy::Hybrid, Some(80)).expect("80");
        assert_eq!(r, Some(RtRequest::Priority(80)));
        // A spinning wait runs SCHED_OTHER by default, and is refused with an explicit FIFO.
        let r = request_for(Mode::Realtime, WaitStrategy::Spin, None).expect("spin");
        assert_eq!(r, Some(RtRequest::Priority(0)));
        let e = request_for(Mode::Realtime, WaitStrategy::Spin, Some(10)).expect_err("spin+fifo");
        assert!(e.to_string().contains("--wait spin with SCHED_FIFO"), "{e}");
        let e = request_for(Mode::Realtime, WaitStrategy::Event, Some(99)).expect_err("99");
        assert!(e.to_string().contains("--rt-priority 99"), "{e}");
    }
}
