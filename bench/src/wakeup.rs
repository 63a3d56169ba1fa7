//! The wake-up floor of a realtime row: `cpsloop rtcheck`'s probe ([`cpsloop_runtime::rt::probe`]) run
//! in the bench process while the loop steps, at the loop's rate and policy, one thread per
//! CPU. The loop's own hogs (`--load`) are the launcher's: the probe starts none.
//!
//! The probe's threads live in the bench process, which is also the launcher's, so their CPU
//! would count as the launcher's: [`measure`] samples it (from `/proc/self/task`) so that the
//! row can take it off.

use std::collections::BTreeMap;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result};

use super::report::FloorRow;
use cpsloop_runtime::rt::probe::{self, ProbeOpts, ProbeReport};
use cpsloop_runtime::rt::sched::RtRequest;

/// The thread names of the probe (`rt-probe-<index>`).
const PROBE_THREAD: &str = "rt-probe-";

/// How often the probe's threads' CPU is read (the last read before a thread ends misses at
/// most this much of a mostly sleeping thread).
const SAMPLE_EVERY: Duration = Duration::from_millis(20);

/// Probes `periods` periods at `rate_hz` with `rt`, one thread per CPU; the floor and the
/// CPU the probe used.
pub(crate) fn measure(rate_hz: f64, periods: u64, rt: RtRequest) -> Result<FloorRow> {
    let opts = ProbeOpts {
        rate_hz,
        seconds: periods.max(1) as f64 / rate_hz,
        rt,
        threads: None,
        work: probe::DEFAULT_WORK,
    };
    let stop = Arc::new(AtomicBool::new(false));
    let sampler = {
        let stop = stop.clone();
        std::thread::Builder::new()
            .name("bench-floor-cpu".into())
            .spawn(move || sample_probe_cpu(&stop))
            .context("starting the floor's CPU sampler")?
    };
    let report = probe::run(&opts);
    stop.store(true, Ordering::Release);
    let sampled = sampler.join().unwrap_or_default();
    let report = report.with_context(|| format!("the wake-up probe at {rate_hz} Hz"))?;
    let cpu = sampled + thread_cpu();
    Ok(row(&report, cpu))
}

/// The floor row of a probe's report.
pub(crate) fn row(r: &ProbeReport, cpu: Duration) -> FloorRow {
    FloorRow {
        over_budget: r.over_budget,
        periods: r.periods,
        p50_ns: r.p50_ns,
        p99_ns: r.p99_ns,
        max_ns: r.max_ns,
        scheduling: r.scheduling.clone(),
        threads: r.threads,
        work_ns: r.work_ns,
        cpu_s: cpu.as_secs_f64(),
    }
}

/// Until `stop`: the CPU of every probe thread, as last seen, summed; plus the sampler's own.
fn sample_probe_cpu(stop: &AtomicBool) -> Duration {
    let mut seen: BTreeMap<u64, u64> = BTreeMap::new();
    loop {
        let last = stop.load(Ordering::Acquire);
        for (tid, ns) in probe_threads_cpu_ns() {
            let e = seen.entry(tid).or_default();
            *e = (*e).max(ns);
        }
        if last {
            break;
        }
        std::thread::sleep(SAMPLE_EVERY);
    }
    Duration::from_nanos(seen.values().sum::<u64>()) + thread_cpu()
}

/// The CPU time (ns) of each live thread of this process named `rt-probe-*`, by thread id.
fn probe_threads_cpu_ns() -> Vec<(u64, u64)> {
    let Ok(tasks) = std::fs::read_dir("/proc/self/task") else {
        return Vec::new();
    };
    tasks
        .flatten()
        .filter_map(|t| {
            let tid: u64 = t.file_name().to_str()?.parse().ok()?;
            let comm = std::fs::read_to_string(t.path().join("comm")).ok()?;
            if !comm.starts_with(PROBE_THREAD) {
                return None;
            }
            Some((tid, task_cpu_ns(&t.path())?))
        })
        .collect()
}

/// A thread's time on a CPU: `schedstat`'s first field (ns), else `stat`'s utime + stime.
fn task_cpu_ns(task: &std::path::Path) -> Option<u64> {
    if let Some(ns) = std::fs::read_to_string(task.join("schedstat"))
        .ok()
        .and_then(|t| t.split_whitespace().next()?.parse().ok())
    {
        return Some(ns);
    }
    let stat = std::fs::read_to_string(task.join("stat")).ok()?;
    let (_, rest) = stat.rsplit_once(')')?;
    let fields: Vec<&str> = rest.split_whitespace().collect();
    // After the command: state (field 3), …, utime (14), stime (15).
    let ticks: u64 = fields.get(11)?.parse::<u64>().ok()? + fields.get(12)?.parse::<u64>().ok()?;
    // SAFETY: sysconf has no preconditions.
    let hz = u64::try_from(unsafe { libc::sysconf(libc::_SC_CLK_TCK) })
        .ok()
        .filter(|&h| h > 0)?;
    Some(ticks.saturating_mul(1_000_000_000) / hz)
}

/// The calling thread's CPU time.
fn thread_cpu() -> Duration {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    Duration::new(
        t.tv_sec.max(0) as u64,
        t.tv_nsec.clamp(0, 999_999_999) as u32,
    )
}

/// The scheduling of a summary in short: `fifo:49` when every process got it, `fifo:49,
/// launcher other` when only the launcher differs, else each process by its initial.
pub(crate) fn short_scheduling(s: &str) -> String {
    let entries: Vec<(&str, &str)> = s.split(',').filter_map(|e| e.split_once('=')).collect();
    let (launcher, roles): (Vec<_>, Vec<_>) = entries.iter().partition(|(w, _)| *w == "launcher");
    let first = roles.first().map(|(_, p)| *p);
    let same = first.is_some() && roles.iter().all(|(_, p)| Some(*p) == first);
    match (same, first, launcher.first()) {
        (true, Some(p), None) => p.to_string(),
        (true, Some(p), Some((_, l))) if *l == p => p.to_string(),
        (true, Some(p), Some((_, l))) => format!("{p}, launcher {l}"),
        _ if entries.is_empty() => s.to_string(),
        _ => entries
            .iter()
            .map(|(w, p)| format!("{}={p}", w.chars().next().unwrap_or('?')))
            .collect::<Vec<_>>()
            .join(" "),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn scheduling_in_short() {
        let all = "plant=fifo:49,attacker=fifo:49,controller=fifo:49,launcher=other";
        assert_eq!(short_scheduling(all), "fifo:49, launcher other");
        let same = "plant=other,attacker=other,controller=other,launcher=other";
        assert_eq!(short_scheduling(same), "other");
        let mixed = "plant=fifo:49,attacker=other,controller=fifo:49,launcher=other";
        assert_eq!(
            short_scheduling(mixed),
            "p=fifo:49 a=other c=fifo:49 l=other"
        );
        assert_eq!(short_scheduling("none"), "none");
    }

    #[test]
    fn a_short_floor_counts_its_periods_and_its_cpu() {
        let f = measure(1000.0, 50, RtRequest::Priority(0)).expect("a probe at SCHED_OTHER");
        let cpus = cpsloop_runtime::placement::allowed_cpus()
            .expect("cpus")
            .len();
        assert_eq!(f.threads, cpus);
        assert_eq!(f.periods, 50 * cpus as u64);
        assert_eq!(f.scheduling, "other");
        assert!(f.p50_ns <= f.p99_ns && f.p99_ns <= f.max_ns, "{f:?}");
        assert!(f.cpu_s > 0.0 && f.cpu_s < 1.0, "{f:?}");
    }
}
