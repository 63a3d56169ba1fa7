//! The machine a bench ran on and its load before and after, from /proc.

use crate::report::Machine;

fn first_line_with(path: &str, key: &str) -> String {
    std::fs::read_to_string(path)
        .ok()
        .and_then(|t| {
            t.lines()
                .find(|l| l.starts_with(key))
                .and_then(|l| l.split_once(':'))
                .map(|(_, v)| v.trim().to_string())
        })
        .unwrap_or_else(|| "unknown".into())
}

/// The load average over 1, 5 and 15 minutes (`unknown` where /proc cannot say).
pub(crate) fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|t| t.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "unknown".into())
}

/// This machine, its load average before the run (`loadavg_before`) and now.
pub(crate) fn machine(loadavg_before: String) -> Machine {
    Machine {
        cpu_model: first_line_with("/proc/cpuinfo", "model name"),
        cpus: std::thread::available_parallelism().map_or(0, |n| n.get()),
        kernel: std::fs::read_to_string("/proc/sys/kernel/osrelease")
            .map(|s| format!("Linux {}", s.trim()))
            .unwrap_or_else(|_| "unknown".into()),
        loadavg_before,
        loadavg_after: loadavg(),
    }
}
