//! The scheduling policy of a role's step thread: SCHED_FIFO at a priority where the process
//! may use it (root, CAP_SYS_NICE, or an RLIMIT_RTPRIO that allows the priority), else
//! SCHED_OTHER with one warning that says how to allow it. Only the calling thread is
//! changed (Linux's `sched_setscheduler(0, …)` addresses one thread); threads it starts
//! later inherit it, so a role applies it last, right before its first step.

use std::fmt;

/// The SCHED_FIFO priority of a realtime role when none is given (ros2_control's default;
/// below the kernel's own threads at 99, above the threaded IRQs at 50 would starve them).
pub const DEFAULT_RT_PRIORITY: u8 = 49;

/// The priorities `--rt-priority` takes: 0 (SCHED_OTHER) to 98 (99 is the kernel's).
pub const RT_PRIORITY_RANGE: std::ops::RangeInclusive<u8> = 0..=98;

/// What the user asked for.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RtRequest {
    /// SCHED_FIFO at [`DEFAULT_RT_PRIORITY`] if allowed, else SCHED_OTHER with a warning.
    Auto,
    /// SCHED_FIFO at this priority (1..=98), or SCHED_OTHER for 0; a refusal is an error.
    Priority(u8),
}

impl RtRequest {
    /// `--rt-priority N` (None: [`RtRequest::Auto`]).
    pub fn from_option(p: Option<u8>) -> Result<Self, SchedError> {
        match p {
            None => Ok(Self::Auto),
            Some(p) if RT_PRIORITY_RANGE.contains(&p) => Ok(Self::Priority(p)),
            Some(p) => Err(SchedError::OutOfRange(p)),
        }
    }

    /// The FIFO priority this request tries (None: SCHED_OTHER).
    pub fn fifo_priority(self) -> Option<u8> {
        match self {
            Self::Auto => Some(DEFAULT_RT_PRIORITY),
            Self::Priority(0) => None,
            Self::Priority(p) => Some(p),
        }
    }
}

/// A thread's scheduling policy, as the kernel reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case", tag = "policy", content = "priority")]
pub enum Scheduling {
    /// SCHED_FIFO at a priority.
    Fifo(u8),
    /// SCHED_RR at a priority.
    RoundRobin(u8),
    /// SCHED_OTHER (normal scheduling).
    Other,
    /// A policy this build does not name (batch, idle, deadline), by number.
    Unknown(i32),
}

impl fmt::Display for Scheduling {
    /// `fifo:49`, `rr:10`, `other`: the form of summary.json's `scheduling`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Fifo(p) => write!(f, "fifo:{p}"),
            Self::RoundRobin(p) => write!(f, "rr:{p}"),
            Self::Other => write!(f, "other"),
            Self::Unknown(n) => write!(f, "policy{n}"),
        }
    }
}

impl Scheduling {
    /// Whether the policy is a realtime one (FIFO or round robin).
    pub fn is_realtime(self) -> bool {
        matches!(self, Self::Fifo(_) | Self::RoundRobin(_))
    }
}

/// Why a scheduling policy was not applied.
#[derive(Debug, thiserror::Error)]
pub enum SchedError {
    /// A `--rt-priority` above 98.
    #[error("--rt-priority {0}: out of range; allowed 0 (SCHED_OTHER) to 98 (SCHED_FIFO)")]
    OutOfRange(u8),
    /// The kernel refused SCHED_FIFO.
    #[error(
        "--rt-priority {priority}: SCHED_FIFO refused; allow it with \
         `setcap cap_sys_nice+ep` on the binaries, `ulimit -r {priority}` (RLIMIT_RTPRIO) or run \
         as root, or pass --rt-priority 0"
    )]
    Refused {
        /// The priority asked for.
        priority: u8,
        /// The kernel's reason.
        #[source]
        source: std::io::Error,
    },
    /// A spinning wait asked for at SCHED_FIFO (it would starve its CPU's other processes).
    #[error(
        "--wait spin with SCHED_FIFO: a spinning FIFO thread takes its CPU from every normal \
         process (only RT throttling, 5 % here, is left to them); use --wait event, or \
         --rt-priority 0 to spin at normal priority"
    )]
    SpinningFifo,
    /// The policy of a process could not be read.
    #[error("reading the scheduling policy of process {pid}: {source}")]
    Query {
        /// The process.
        pid: i32,
        /// The kernel's reason.
        #[source]
        source: std::io::Error,
    },
}

/// The warning of a role that asked for nothing and did not get SCHED_FIFO.
pub fn fallback_warning(e: &std::io::Error) -> String {
    format!(
        "realtime roles run SCHED_OTHER: SCHED_FIFO was refused ({e}), so a busy process beside \
         the loop can delay its periods. Allow it with `sudo setcap cap_sys_nice+ep` on the \
         cpsloop binaries, `ulimit -r {DEFAULT_RT_PRIORITY}` (RLIMIT_RTPRIO, e.g. in \
         /etc/security/limits.conf), or run under root; --rt-priority 0 silences this"
    )
}

/// Sets the calling thread to SCHED_FIFO at `priority`.
pub fn set_fifo(priority: u8) -> std::io::Result<()> {
    let param = libc::sched_param {
        sched_priority: i32::from(priority),
    };
    // SAFETY: a valid sched_param; pid 0 is the calling thread.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_FIFO, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Sets the calling thread back to SCHED_OTHER (nice unchanged). Needs no privilege.
pub fn set_other() -> std::io::Result<()> {
    let param = libc::sched_param { sched_priority: 0 };
    // SAFETY: as in set_fifo.
    let rc = unsafe { libc::sched_setscheduler(0, libc::SCHED_OTHER, &param) };
    if rc == 0 {
        Ok(())
    } else {
        Err(std::io::Error::last_os_error())
    }
}

/// Applies `request` to the calling thread; returns what it got and, for an `Auto` request
/// that fell back, the warning to give once.
pub fn apply(request: RtRequest) -> Result<(Scheduling, Option<String>), SchedError> {
    let Some(priority) = request.fifo_priority() else {
        return Ok((this_thread(), None));
    };
    match (set_fifo(priority), request) {
        (Ok(()), _) => Ok((this_thread(), None)),
        (Err(e), RtRequest::Auto) => Ok((this_thread(), Some(fallback_warning(&e)))),
        (Err(source), RtRequest::Priority(_)) => Err(SchedError::Refused { priority, source }),
    }
}

/// Whether this process may use SCHED_FIFO at `priority`: tried on a short-lived thread of
/// its own (the only sure test: capabilities, RLIMIT_RTPRIO and cgroups all decide).
pub fn fifo_allowed(priority: u8) -> std::io::Result<()> {
    std::thread::spawn(move || set_fifo(priority))
        .join()
        .unwrap_or_else(|_| Err(std::io::Error::other("probe thread panicked")))
}

/// The calling thread's policy.
pub fn this_thread() -> Scheduling {
    of_pid(0).unwrap_or(Scheduling::Unknown(-1))
}

/// The policy of thread `pid` (a process's main thread has the process's id; 0: the calling
/// thread).
pub fn of_pid(pid: i32) -> Result<Scheduling, SchedError> {
    // SAFETY: plain queries; `param` is written by the kernel.
    let policy = unsafe { libc::sched_getscheduler(pid) };
    if policy < 0 {
        return Err(SchedError::Query {
            pid,
            source: std::io::Error::last_os_error(),
        });
    }
    let mut param = libc::sched_param { sched_priority: 0 };
    // SAFETY: as above.
    if unsafe { libc::sched_getparam(pid, &mut param) } != 0 {
        return Err(SchedError::Query {
            pid,
            source: std::io::Error::last_os_error(),
        });
    }
    let p = u8::try_from(param.sched_priority).unwrap_or(0);
    Ok(match policy & !libc::SCHED_RESET_ON_FORK {
        libc::SCHED_FIFO => Scheduling::Fifo(p),
        libc::SCHED_RR => Scheduling::RoundRobin(p),
        libc::SCHED_OTHER => Scheduling::Other,
        n => Scheduling::Unknown(n),
    })
}

/// `plant=fifo:49,attacker=fifo:49,controller=fifo:49,launcher=other`.
pub fn describe(entries: &[(&str, Scheduling)]) -> String {
    entries
        .iter()
        .map(|(who, s)| format!("{who}={s}"))
        .collect::<Vec<_>>()
        .join(",")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn requests_and_their_priorities() {
        assert_eq!(RtRequest::from_option(None).expect("auto"), RtRequest::Auto);
        assert_eq!(RtRequest::Auto.fifo_priority(), Some(DEFAULT_RT_PRIORITY));
        assert_eq!(RtRequest::Priority(0).fifo_priority(), None);
        assert_eq!(RtRequest::Priority(80).fifo_priority(), Some(80));
        let e = RtRequest::from_option(Some(99)).expect_err("99 is the kernel's");
        assert!(e.to_string().contains("--rt-priority 99"), "{e}");
        assert!(e.to_string().contains("0 (SCHED_OTHER) to 98"), "{e}");
    }

    #[test]
    fn the_summary_form() {
        let s = describe(&[
            ("plant", Scheduling::Fifo(49)),
            ("attacker", Scheduling::Other),
            ("launcher", Scheduling::RoundRobin(3)),
        ]);
        assert_eq!(s, "plant=fifo:49,attacker=other,launcher=rr:3");
    }

    #[test]
    fn other_is_always_allowed_and_reported() {
        let got =
            std::thread::spawn(|| apply(RtRequest::Priority(0)).map(|(s, w)| (s, w.is_none())))
                .join()
                .expect("thread")
                .expect("SCHED_OTHER needs no privilege");
        assert_eq!(got, (Scheduling::Other, true));
    }

    #[test]
    fn fifo_is_reported_as_got_or_falls_back_with_one_warning() {
        // Whatever this machine allows, the report is what the kernel says.
        let (got, warning) = std::thread::spawn(|| apply(RtRequest::Auto))
            .join()
            .expect("thread")
            .expect("auto never fails");
        match fifo_allowed(DEFAULT_RT_PRIORITY) {
            Ok(()) => {
                assert_eq!(got, Scheduling::Fifo(DEFAULT_RT_PRIORITY));
                assert!(warning.is_none());
            }
            Err(_) => {
                assert_eq!(got, Scheduling::Other);
                let w = warning.expect("a fallback warns");
                assert!(w.contains("setcap cap_sys_nice+ep"), "{w}");
                assert!(w.contains("ulimit -r"), "{w}");
            }
        }
    }
}
