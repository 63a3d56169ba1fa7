//! Where `--pin auto` puts a realtime loop, chosen from what is free when it starts: with
//! SCHED_FIFO roles, the three roles together on the least busy CPU (a wake-up on the
//! waker's own CPU costs no inter-processor interrupt, and a FIFO role pre-empts whatever
//! normal work shares its CPU) and the launcher on the next least busy; with SCHED_OTHER roles
//! no pinning at all (a pinned normal task cannot leave a CPU a busy neighbour holds). A CPU
//! where another loop's SCHED_FIFO roles already run counts as taken before any busy share
//! (two loops at once go to different CPUs). The measurements behind it:
//! docs/PERFORMANCE.md, "Realtime".

use std::time::Duration;

use crate::placement::{PinSpec, Process};
use crate::RoleName;

/// How long the CPUs are watched before choosing.
pub const SAMPLE: Duration = Duration::from_millis(50);

/// (busy, total) jiffies of each CPU since boot, from the `cpuN` lines of /proc/stat.
pub fn parse_proc_stat(text: &str) -> Vec<(usize, u64, u64)> {
    text.lines()
        .filter_map(|l| {
            let rest = l.strip_prefix("cpu")?;
            let (id, fields) = rest.split_once(' ')?;
            let cpu: usize = id.parse().ok()?;
            let v: Vec<u64> = fields
                .split_whitespace()
                .filter_map(|f| f.parse().ok())
                .collect();
            // user nice system idle iowait irq softirq steal …
            let idle = v.get(3).copied().unwrap_or(0) + v.get(4).copied().unwrap_or(0);
            let total: u64 = v.iter().take(8).sum();
            Some((cpu, total.saturating_sub(idle), total))
        })
        .collect()
}

/// The CPU a thread last ran on, if it runs SCHED_FIFO or SCHED_RR, from its
/// `/proc/PID/task/TID/stat` line (fields 39 and 41, counted after the command's parenthesis).
pub fn rt_thread_cpu(stat: &str) -> Option<usize> {
    let after = &stat[stat.rfind(')')? + 1..];
    // Field 3 (state) is the first after the parenthesis.
    let fields: Vec<&str> = after.split_whitespace().collect();
    let processor: usize = fields.get(39 - 3)?.parse().ok()?;
    let policy: u32 = fields.get(41 - 3)?.parse().ok()?;
    matches!(policy, 1 | 2).then_some(processor)
}

/// SCHED_FIFO/RR threads of other cpsloop processes, by the CPU they last ran on.
fn cpsloop_rt_threads() -> Vec<usize> {
    let me = std::process::id().to_string();
    let Ok(procs) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let mut cpus = Vec::new();
    for p in procs.flatten() {
        let pid = p.file_name();
        let pid = pid.to_string_lossy();
        if pid == me || !pid.bytes().all(|b| b.is_ascii_digit()) {
            continue;
        }
        let comm = std::fs::read_to_string(p.path().join("comm")).unwrap_or_default();
        if !comm.starts_with("cpsloop") {
            continue;
        }
        let Ok(tasks) = std::fs::read_dir(p.path().join("task")) else {
            continue;
        };
        for t in tasks.flatten() {
            if let Some(cpu) = std::fs::read_to_string(t.path().join("stat"))
                .ok()
                .and_then(|s| rt_thread_cpu(&s))
            {
                cpus.push(cpu);
            }
        }
    }
    cpus
}

/// The CPUs of `allowed`, freest first: fewest realtime threads of other loops (`rt`, one
/// entry per thread), then least busy between two readings of /proc/stat (ties keep the
/// lower number first); a CPU missing from the readings counts as busy.
pub fn least_busy(
    before: &[(usize, u64, u64)],
    after: &[(usize, u64, u64)],
    rt: &[usize],
    allowed: &[usize],
) -> Vec<usize> {
    let share = |cpu: usize| -> f64 {
        let b = before.iter().find(|c| c.0 == cpu);
        let a = after.iter().find(|c| c.0 == cpu);
        match (b, a) {
            (Some(b), Some(a)) if a.2 > b.2 => (a.1 - b.1.min(a.1)) as f64 / (a.2 - b.2) as f64,
            _ => 1.0,
        }
    };
    let taken = |cpu: usize| rt.iter().filter(|&&c| c == cpu).count();
    let mut cpus: Vec<(usize, usize, f64)> =
        allowed.iter().map(|&c| (c, taken(c), share(c))).collect();
    cpus.sort_by(|x, y| x.1.cmp(&y.1).then(x.2.total_cmp(&y.2)).then(x.0.cmp(&y.0)));
    cpus.into_iter().map(|(c, _, _)| c).collect()
}

/// The placement of a realtime loop from the CPUs least busy first: the roles together on the
/// first, the launcher on the second (unpinned with one CPU); none for SCHED_OTHER roles.
pub fn choose(fifo: bool, least_busy_first: &[usize]) -> PinSpec {
    match (fifo, least_busy_first) {
        (true, [roles, launcher, ..]) => PinSpec::List(vec![
            (Process::Role(RoleName::Plant), *roles),
            (Process::Role(RoleName::Attacker), *roles),
            (Process::Role(RoleName::Controller), *roles),
            (Process::Launcher, *launcher),
        ]),
        _ => PinSpec::None,
    }
}

/// [`choose`] on this machine now: /proc/stat read [`SAMPLE`] apart (unreadable: no pinning).
pub fn choose_now(fifo: bool, allowed: &[usize]) -> PinSpec {
    if !fifo {
        return PinSpec::None;
    }
    let read = || std::fs::read_to_string("/proc/stat").map(|t| parse_proc_stat(&t));
    let Ok(before) = read() else {
        return PinSpec::None;
    };
    std::thread::sleep(SAMPLE);
    let Ok(after) = read() else {
        return PinSpec::None;
    };
    choose(
        true,
        &least_busy(&before, &after, &cpsloop_rt_threads(), allowed),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const STAT: &str = "cpu  10 0 10 100 0 0 0 0 0 0\n\
                        cpu0 5 0 5 50 0 0 0 0 0 0\n\
                        cpu1 5 0 5 50 0 0 0 0 0 0\n\
                        intr 1 2 3\n";

    #[test]
    fn proc_stat_lines_of_each_cpu() {
        assert_eq!(parse_proc_stat(STAT), vec![(0, 10, 60), (1, 10, 60)]);
    }

    #[test]
    fn the_least_busy_cpu_comes_first() {
        let before = [(0, 10, 60), (1, 10, 60), (2, 0, 0)];
        // CPU 0 busy 90 of 100 jiffies, CPU 1 busy 5 of 100; CPU 2 not read again.
        let after = [(0, 100, 160), (1, 15, 160)];
        assert_eq!(least_busy(&before, &after, &[], &[0, 1, 2]), vec![1, 0, 2]);
        // Equal shares keep the lower number first; only allowed CPUs are placed.
        assert_eq!(least_busy(&before, &before, &[], &[1, 0]), vec![0, 1]);
        assert_eq!(least_busy(&before, &after, &[], &[0]), vec![0]);
        // Another loop's FIFO roles on CPU 1 make it taken, however idle it looks.
        assert_eq!(least_busy(&before, &after, &[1, 1, 1], &[0, 1]), vec![0, 1]);
    }

    #[test]
    fn a_realtime_thread_is_told_from_its_stat_line() {
        // pid (comm with ") " inside) state, then fields 4.. ; 39 = processor, 41 = policy.
        let mut fields: Vec<String> = (4..=52).map(|i| i.to_string()).collect();
        fields[39 - 4] = "1".into();
        fields[41 - 4] = "1".into();
        let line = format!("123 (cpsloop-pl) nt) S {}", fields.join(" "));
        assert_eq!(rt_thread_cpu(&line), Some(1));
        fields[41 - 4] = "0".into();
        let line = format!("123 (cpsloop-plant) S {}", fields.join(" "));
        assert_eq!(rt_thread_cpu(&line), None, "SCHED_OTHER");
        assert_eq!(rt_thread_cpu("garbage"), None);
    }

    #[test]
    fn fifo_roles_share_the_freest_cpu_and_normal_ones_are_left_free() {
        let p = choose(true, &[1, 0]);
        assert_eq!(
            p.to_string(),
            "plant=1,attacker=1,controller=1,launcher=0",
            "{p:?}"
        );
        assert_eq!(choose(true, &[0]), PinSpec::None);
        assert_eq!(choose(false, &[1, 0]), PinSpec::None);
    }
}
