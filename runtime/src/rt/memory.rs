//! Memory of a realtime role: locked (`mlockall(MCL_CURRENT | MCL_FUTURE | MCL_ONFAULT)`: a
//! page once used stays in memory, so a period never waits on the disk for it) and its stack
//! pre-faulted (the first deep call of a period does not fault a fresh page in).
//!
//! `MCL_ONFAULT` locks pages as they are first touched instead of reading every mapped page
//! at once: without it each role read its whole 190 MB binary (debug info included) from
//! disk when it locked, the three together for hundreds of milliseconds, and a role that
//! touched a new page of code meanwhile waited behind them (docs/PERFORMANCE.md, "Realtime").

/// Stack the step thread touches before its first step (the role's deepest step uses far
/// less; the main thread's stack limit is 8 MiB).
pub const PREFAULT_STACK: usize = 256 * 1024;

/// Locks this process's memory, now and in future; a refusal (RLIMIT_MEMLOCK, no
/// CAP_IPC_LOCK) is returned for the caller to warn about: the loop still runs.
pub fn lock_all() -> std::io::Result<()> {
    // SAFETY: mlockall takes flags only.
    let rc = unsafe { libc::mlockall(libc::MCL_CURRENT | libc::MCL_FUTURE | libc::MCL_ONFAULT) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Why memory was not locked.
#[derive(Debug, thiserror::Error)]
pub enum LockError {
    /// RLIMIT_MEMLOCK (bytes) is below what a role maps.
    #[error(
        "memory not locked: RLIMIT_MEMLOCK is {0} bytes, less than a role maps (`ulimit -l \
         unlimited`, or CAP_IPC_LOCK, allows it); its pages may be faulted in during a period"
    )]
    Limit(u64),
    /// `mlockall` failed.
    #[error("memory not locked: mlockall: {0}")]
    Refused(#[source] std::io::Error),
}

/// [`lock_all`] where it cannot make later mappings fail: as root (CAP_IPC_LOCK) or with an
/// unlimited RLIMIT_MEMLOCK. Under a finite limit, MCL_FUTURE would make every mapping
/// beyond it fail (iceoryx2 maps its shared memory as ports connect), so memory is left
/// unlocked and the reason returned.
pub fn lock_all_if_safe() -> Result<(), LockError> {
    // SAFETY: plain queries.
    let root = unsafe { libc::geteuid() } == 0;
    let mut lim = libc::rlimit {
        rlim_cur: 0,
        rlim_max: 0,
    };
    // SAFETY: `lim` is written by the kernel.
    let unlimited = unsafe { libc::getrlimit(libc::RLIMIT_MEMLOCK, &mut lim) } == 0
        && lim.rlim_cur == libc::RLIM_INFINITY;
    if !root && !unlimited {
        return Err(LockError::Limit(lim.rlim_cur));
    }
    lock_all().map_err(LockError::Refused)
}

/// Touches [`PREFAULT_STACK`] bytes of the calling thread's stack, so that its pages are
/// mapped (and, after [`lock_all`], locked) before the first period.
#[inline(never)]
pub fn prefault_stack() {
    let mut buf = [0u8; PREFAULT_STACK];
    for i in (0..PREFAULT_STACK).step_by(4096) {
        // A volatile write per page: the optimiser cannot drop it.
        // SAFETY: `i` is within `buf`.
        unsafe { std::ptr::write_volatile(buf.as_mut_ptr().add(i), 1) };
    }
    std::hint::black_box(&buf);
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_stack_is_touched_on_a_thread_with_room_for_it() {
        // A thread with a stack just big enough: prefaulting must not overflow it.
        std::thread::Builder::new()
            .stack_size(PREFAULT_STACK + 256 * 1024)
            .spawn(prefault_stack)
            .expect("spawn")
            .join()
            .expect("prefault within the stack");
    }
}
