//! The CPU a loop uses: user + system time of the launcher (without the `--load` hogs it
//! runs) and of its reaped roles, per second of wall clock.

use std::time::{Duration, Instant};

/// CPU use of a run, in seconds and as a share of one core (summary.json's `cpu`).
#[derive(Debug, Clone, Copy, Default, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct CpuUse {
    /// The three roles together (every child the launcher reaped meanwhile).
    pub roles_s: f64,
    /// The launcher itself (its receive loop, writers and recorder), the hogs left out.
    pub launcher_s: f64,
    /// Wall-clock time of the run.
    pub wall_s: f64,
    /// (roles + launcher) / wall, in percent of one core.
    pub percent_of_one_core: f64,
}

/// User + system time of this process and of its reaped children, at one moment.
#[derive(Debug, Clone, Copy)]
pub struct CpuMark {
    at: Instant,
    own: Duration,
    children: Duration,
}

fn rusage(who: i32) -> Duration {
    // SAFETY: `ru` is written by the kernel; RUSAGE_SELF/CHILDREN are valid selectors.
    let mut ru: libc::rusage = unsafe { std::mem::zeroed() };
    if unsafe { libc::getrusage(who, &mut ru) } != 0 {
        return Duration::ZERO;
    }
    let tv = |t: libc::timeval| {
        Duration::from_secs(t.tv_sec.max(0) as u64) + Duration::from_micros(t.tv_usec.max(0) as u64)
    };
    tv(ru.ru_utime) + tv(ru.ru_stime)
}

impl CpuMark {
    /// The CPU time used so far, taken now.
    pub fn now() -> Self {
        Self {
            at: Instant::now(),
            own: rusage(libc::RUSAGE_SELF),
            children: rusage(libc::RUSAGE_CHILDREN),
        }
    }

    /// The CPU used since this mark, `other` (the hogs' time, say) taken off this process's
    /// own. Children count once reaped.
    pub fn since(&self, other: Duration) -> CpuUse {
        let now = Self::now();
        let roles = now.children.saturating_sub(self.children).as_secs_f64();
        let launcher = now
            .own
            .saturating_sub(self.own)
            .saturating_sub(other)
            .as_secs_f64();
        let wall = now.at.duration_since(self.at).as_secs_f64();
        CpuUse {
            roles_s: roles,
            launcher_s: launcher,
            wall_s: wall,
            percent_of_one_core: if wall > 0.0 {
                100.0 * (roles + launcher) / wall
            } else {
                0.0
            },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_reaped_child_counts_and_other_time_is_taken_off() {
        let mark = CpuMark::now();
        // A child that burns some CPU, reaped.
        let st = std::process::Command::new("sh")
            .args(["-c", "i=0; while [ $i -lt 20000 ]; do i=$((i+1)); done"])
            .status()
            .expect("sh");
        assert!(st.success());
        let used = mark.since(Duration::ZERO);
        assert!(used.roles_s > 0.0, "{used:?}");
        let less = mark.since(Duration::from_secs(3600));
        assert_eq!(less.launcher_s, 0.0, "saturates, never negative");
        assert!(used.wall_s > 0.0 && used.percent_of_one_core >= 0.0);
    }
}
