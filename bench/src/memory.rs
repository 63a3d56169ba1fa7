//! Memory of a loop from /proc: peak RSS (VmHWM) of a process, the role processes of a loop
//! (found by `--loop <id>` on their command line), and the /dev/shm files they map.

use std::collections::{BTreeMap, BTreeSet};
use std::os::unix::fs::MetadataExt;
use std::path::PathBuf;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use anyhow::{anyhow, Context, Result};

use super::report::ShmFootprint;

/// A field of /proc/<pid>/status in KiB (`VmHWM`, `VmRSS`); `pid` None = this process.
pub(crate) fn status_kib(pid: Option<u32>, key: &str) -> Result<u64> {
    let path = match pid {
        Some(p) => format!("/proc/{p}/status"),
        None => "/proc/self/status".to_string(),
    };
    let text = std::fs::read_to_string(&path).with_context(|| format!("reading {path}"))?;
    text.lines()
        .find_map(|l| l.strip_prefix(key)?.strip_prefix(':'))
        .and_then(|rest| rest.split_whitespace().next()?.parse().ok())
        .ok_or_else(|| anyhow!("no {key} in {path}"))
}

/// Processes whose command line has `--loop <loop_id>`, with their subcommand (the role).
pub(crate) fn loop_processes(loop_id: &str) -> Vec<(u32, String)> {
    let Ok(dir) = std::fs::read_dir("/proc") else {
        return Vec::new();
    };
    let mut found = Vec::new();
    for entry in dir.flatten() {
        let Some(pid) = entry
            .file_name()
            .to_str()
            .and_then(|s| s.parse::<u32>().ok())
        else {
            continue;
        };
        let Ok(raw) = std::fs::read(format!("/proc/{pid}/cmdline")) else {
            continue;
        };
        let args: Vec<&[u8]> = raw.split(|b| *b == 0).collect();
        let has_loop = args
            .windows(2)
            .any(|w| w[0] == b"--loop" && w[1] == loop_id.as_bytes());
        if has_loop {
            let role = cpsloop_runtime::launcher::role_exe::role_of_cmdline(&args)
                .unwrap_or_default()
                .to_string();
            found.push((pid, role));
        }
    }
    found
}

/// The /dev/shm files a process maps (`pid` None = this process).
pub(crate) fn shm_mapped(pid: Option<u32>) -> BTreeSet<PathBuf> {
    let path = match pid {
        Some(p) => format!("/proc/{p}/maps"),
        None => "/proc/self/maps".to_string(),
    };
    let Ok(text) = std::fs::read_to_string(path) else {
        return BTreeSet::new();
    };
    text.lines()
        .filter_map(|l| {
            l.find("/dev/shm/")
                .map(|i| PathBuf::from(l[i..].trim_end()))
        })
        .map(|p| {
            PathBuf::from(
                p.to_string_lossy()
                    .trim_end_matches(" (deleted)")
                    .to_string(),
            )
        })
        .collect()
}

/// Peak RSS per role and the shared memory of a running loop, sampled until stopped.
pub(crate) struct Sampler {
    stop: Arc<AtomicBool>,
    handle: JoinHandle<Sampled>,
}

/// What a [`Sampler`] saw.
#[derive(Debug, Default)]
pub(crate) struct Sampled {
    pub(crate) vm_hwm_kib: BTreeMap<String, u64>,
    /// Each mapped file with the largest (apparent, allocated) size seen.
    pub(crate) shm: BTreeMap<PathBuf, (u64, u64)>,
}

impl Sampled {
    pub(crate) fn footprint(&self) -> ShmFootprint {
        ShmFootprint {
            files: self.shm.len(),
            apparent_bytes: self.shm.values().map(|v| v.0).sum(),
            allocated_bytes: self.shm.values().map(|v| v.1).sum(),
        }
    }
}

impl Sampler {
    /// Starts polling /proc every `every` for the processes of `loop_id` (and this process's
    /// own shm mappings, since the launcher runs in it).
    pub(crate) fn start(loop_id: &str, expected: usize, every: Duration) -> Self {
        let stop = Arc::new(AtomicBool::new(false));
        let flag = Arc::clone(&stop);
        let loop_id = loop_id.to_string();
        let handle = std::thread::spawn(move || {
            let mut seen = Sampled::default();
            let mut procs: Vec<(u32, String)> = Vec::new();
            while !flag.load(Ordering::Relaxed) {
                if procs.len() < expected {
                    procs = loop_processes(&loop_id);
                }
                let mut files = shm_mapped(None);
                for (pid, role) in &procs {
                    if let Ok(kib) = status_kib(Some(*pid), "VmHWM") {
                        let e = seen.vm_hwm_kib.entry(role.clone()).or_default();
                        *e = (*e).max(kib);
                    }
                    files.extend(shm_mapped(Some(*pid)));
                }
                for f in files {
                    if let Ok(m) = std::fs::metadata(&f) {
                        let e = seen.shm.entry(f).or_default();
                        e.0 = e.0.max(m.len());
                        e.1 = e.1.max(m.blocks() * 512);
                    }
                }
                std::thread::sleep(every);
            }
            seen
        });
        Self { stop, handle }
    }

    pub(crate) fn finish(self) -> Result<Sampled> {
        self.stop.store(true, Ordering::Relaxed);
        self.handle
            .join()
            .map_err(|_| anyhow!("the memory sampler thread panicked"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn reads_this_process_from_proc() {
        let hwm = status_kib(None, "VmHWM").expect("VmHWM of this process");
        let rss = status_kib(None, "VmRSS").expect("VmRSS of this process");
        assert!(hwm > 0 && rss > 0);
        assert!(status_kib(None, "NoSuchField").is_err());
        // No process carries this loop id.
        assert!(loop_processes("no-such-loop-id-for-sure").is_empty());
    }
}
