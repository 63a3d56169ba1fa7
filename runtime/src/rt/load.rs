//! A reproducible CPU load beside the loop (`--load N`): N CPU-bound threads at normal
//! priority (SCHED_OTHER, nice 0), free to run on every CPU of the process, busy until the
//! [`Load`] is dropped. Each hog publishes its own CPU time, so that a caller can subtract the
//! load from the process's CPU and keep the loop's own.
//!
//! A thread inherits the CPUs and the policy of the thread that starts it (a pinned launcher,
//! a SCHED_FIFO role): a hog resets both before it starts to burn, and [`Load::start`]
//! returns only once every hog has.

use std::sync::atomic::{AtomicBool, AtomicU64, Ordering};
use std::sync::mpsc;
use std::sync::Arc;
use std::thread::JoinHandle;
use std::time::Duration;

use rustix::thread::CpuSet;

use super::sched;

/// The most hog threads one load starts (far beyond any useful load; a typo such as
/// `--load 40000` is refused instead of exhausting the process's threads).
pub const MAX_HOGS: usize = 1024;

/// Arithmetic steps between two looks at the stop flag and the thread's CPU clock (tens of
/// µs of work: a stop takes effect at once, the clock costs well under 1 % of the hog).
const STEPS_PER_LOOK: u32 = 20_000;

/// A load that could not be started.
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// More hog threads than [`MAX_HOGS`].
    #[error("--load {requested}: too many hog threads; allowed 0 to {MAX_HOGS}")]
    TooMany {
        /// The number asked for.
        requested: usize,
    },
    /// A hog thread could not be started.
    #[error("--load: starting hog thread {index}")]
    Spawn {
        /// The hog's index.
        index: usize,
        /// The reason.
        #[source]
        source: std::io::Error,
    },
    /// A hog thread could not be given every CPU of this process.
    #[error("--load: giving hog thread {index} every CPU of this process")]
    Affinity {
        /// The hog's index.
        index: usize,
        /// The kernel's reason.
        #[source]
        source: std::io::Error,
    },
    /// A hog thread could not be set to SCHED_OTHER.
    #[error("--load: setting hog thread {index} to SCHED_OTHER")]
    Policy {
        /// The hog's index.
        index: usize,
        /// The kernel's reason.
        #[source]
        source: std::io::Error,
    },
    /// A hog thread ended before it ran.
    #[error("--load: hog thread {index} ended before it started to run")]
    Vanished {
        /// The hog's index.
        index: usize,
    },
}

/// CPU-bound threads running until this is dropped (or [`Load::stop`]ped).
pub struct Load {
    stop: Arc<AtomicBool>,
    /// The CPU time of each hog in ns, as it last published it (finally when it stopped).
    cpu_ns: Arc<[AtomicU64]>,
    hogs: Vec<JoinHandle<()>>,
    /// The kernel's thread id of each hog.
    tids: Vec<i32>,
}

impl Load {
    /// Starts `n` hog threads (0: an empty load), each free to run on every CPU the kernel
    /// lets this process use (its cgroup's cpuset; a `taskset` of the process is not kept:
    /// use [`Load::start_on`] with [`crate::placement::allowed_cpus`] read before pinning).
    pub fn start(n: usize) -> Result<Load, LoadError> {
        Self::spawn(n, None)
    }

    /// As [`Load::start`], with the hogs on `cpus` (the kernel drops CPUs the process may
    /// not use; an empty list means every CPU).
    pub fn start_on(n: usize, cpus: &[usize]) -> Result<Load, LoadError> {
        Self::spawn(n, Some(cpus).filter(|c| !c.is_empty()))
    }

    fn spawn(n: usize, cpus: Option<&[usize]>) -> Result<Load, LoadError> {
        if n > MAX_HOGS {
            return Err(LoadError::TooMany { requested: n });
        }
        let set = cpu_set(cpus);
        let mut load = Load {
            stop: Arc::new(AtomicBool::new(false)),
            cpu_ns: (0..n).map(|_| AtomicU64::new(0)).collect(),
            hogs: Vec::with_capacity(n),
            tids: Vec::with_capacity(n),
        };
        let (ready_tx, ready) = mpsc::channel();
        for index in 0..n {
            let (stop, cpu_ns, ready_tx) =
                (load.stop.clone(), load.cpu_ns.clone(), ready_tx.clone());
            let hog = std::thread::Builder::new()
                .name(format!("rt-hog-{index}"))
                .spawn(move || {
                    let setup = prepare(index, &set);
                    let ok = setup.is_ok();
                    // The receiver waits for every hog; a send fails only once it gave up.
                    let _ = ready_tx.send((index, setup));
                    if ok {
                        burn(&stop, &cpu_ns[index]);
                    }
                })
                .map_err(|source| LoadError::Spawn { index, source });
            // On an error the hogs started so far are stopped by `load`'s drop.
            load.hogs.push(hog?);
        }
        drop(ready_tx);
        let mut tids = vec![0; n];
        for _ in 0..n {
            let (index, setup) = ready.recv().map_err(|_| LoadError::Vanished {
                index: tids.iter().position(|&t| t == 0).unwrap_or(0),
            })?;
            tids[index] = setup?;
        }
        load.tids = tids;
        tracing::debug!(threads = n, "load started");
        Ok(load)
    }

    /// How many hog threads this load started.
    pub fn threads(&self) -> usize {
        self.cpu_ns.len()
    }

    /// The CPU time the hogs have used so far (each hog publishes its clock every few tens
    /// of µs, and a last time when it stops: exact after [`Load::stop`]).
    pub fn cpu_time(&self) -> Duration {
        let ns: u64 = self
            .cpu_ns
            .iter()
            .map(|c| c.load(Ordering::Acquire))
            .fold(0, u64::saturating_add);
        Duration::from_nanos(ns)
    }

    /// Stops the hogs and waits until every one has ended (what drop does; again: nothing).
    pub fn stop(&mut self) {
        self.stop.store(true, Ordering::Release);
        for hog in self.hogs.drain(..) {
            if hog.join().is_err() {
                tracing::warn!("a hog thread of the load panicked");
            }
        }
    }

    /// The kernel's thread ids of the hogs (for tests that look at `/proc/self/task`).
    #[cfg(test)]
    fn tids(&self) -> &[i32] {
        &self.tids
    }
}

impl Drop for Load {
    fn drop(&mut self) {
        self.stop();
    }
}

impl std::fmt::Debug for Load {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Load")
            .field("threads", &self.threads())
            .field("running", &self.hogs.len())
            .field("cpu_time", &self.cpu_time())
            .finish()
    }
}

/// The affinity of the hogs: `cpus`, or every CPU (the kernel keeps those of the cpuset).
fn cpu_set(cpus: Option<&[usize]>) -> CpuSet {
    let mut set = CpuSet::new();
    match cpus {
        Some(cpus) => cpus
            .iter()
            .filter(|&&c| c < CpuSet::MAX_CPU)
            .for_each(|&c| set.set(c)),
        None => (0..CpuSet::MAX_CPU).for_each(|c| set.set(c)),
    }
    set
}

/// Gives the calling hog its CPUs, SCHED_OTHER and nice 0; returns its thread id.
fn prepare(index: usize, set: &CpuSet) -> Result<i32, LoadError> {
    rustix::thread::sched_setaffinity(None, set).map_err(|e| LoadError::Affinity {
        index,
        source: e.into(),
    })?;
    sched::set_other().map_err(|source| LoadError::Policy { index, source })?;
    let tid = rustix::thread::gettid();
    // Nice 0 from a higher nice needs privilege: a niced process gets niced hogs, as its
    // loop is too.
    if let Err(e) = rustix::process::setpriority_process(Some(tid), 0) {
        tracing::warn!(index, "hog thread keeps the nice value it inherited: {e}");
    }
    Ok(tid.as_raw_nonzero().get())
}

/// Busy arithmetic until `stop`, publishing the thread's CPU time into `cpu_ns`.
fn burn(stop: &AtomicBool, cpu_ns: &AtomicU64) {
    let mut x: u64 = 0x9E37_79B9_7F4A_7C15;
    loop {
        for _ in 0..STEPS_PER_LOOK {
            // A xorshift step the optimiser cannot see through.
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            x = std::hint::black_box(x);
        }
        cpu_ns.store(thread_cpu_ns(), Ordering::Release);
        if stop.load(Ordering::Acquire) {
            return;
        }
    }
}

/// The calling thread's CPU time in ns (CLOCK_THREAD_CPUTIME_ID).
fn thread_cpu_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::ThreadCPUTime);
    let ns = i128::from(t.tv_sec) * 1_000_000_000 + i128::from(t.tv_nsec);
    u64::try_from(ns).unwrap_or(0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn alive(tid: i32) -> bool {
        std::path::Path::new(&format!("/proc/self/task/{tid}")).exists()
    }

    #[test]
    fn hogs_use_cpu_and_are_gone_after_drop() {
        let load = Load::start(2).expect("two hogs");
        assert_eq!(load.threads(), 2);
        let tids = load.tids().to_vec();
        assert!(tids.iter().all(|&t| t > 0 && alive(t)), "{tids:?}");
        let mut waited = Duration::ZERO;
        while load.cpu_time().is_zero() && waited < Duration::from_secs(10) {
            std::thread::sleep(Duration::from_millis(5));
            waited += Duration::from_millis(5);
        }
        assert!(!load.cpu_time().is_zero(), "{load:?}");
        drop(load);
        assert!(
            tids.iter().all(|&t| !alive(t)),
            "hogs still running: {tids:?}"
        );
    }

    #[test]
    fn the_cpu_time_is_final_after_a_stop() {
        let mut load = Load::start(1).expect("one hog");
        std::thread::sleep(Duration::from_millis(20));
        load.stop();
        let after = load.cpu_time();
        assert!(!after.is_zero());
        std::thread::sleep(Duration::from_millis(10));
        assert_eq!(load.cpu_time(), after);
        load.stop();
    }

    #[test]
    fn hogs_leave_a_pinned_starter_behind() {
        // A starter pinned to one CPU: the hog runs where the process may, at SCHED_OTHER.
        let seen = std::thread::spawn(|| {
            let cpus = crate::placement::allowed_cpus().expect("cpus");
            let _pinned = crate::placement::PinnedThread::pin(cpus[0]).expect("pin");
            let load = Load::start(1).expect("one hog");
            let tid = load.tids()[0];
            let policy = sched::of_pid(tid).expect("the hog's policy");
            let set = rustix::thread::sched_getaffinity(rustix::thread::Pid::from_raw(tid))
                .expect("the hog's CPUs");
            let hog_cpus: Vec<usize> = cpus.iter().copied().filter(|&c| set.is_set(c)).collect();
            (cpus, hog_cpus, policy)
        })
        .join()
        .expect("thread");
        assert_eq!(seen.0, seen.1);
        assert_eq!(seen.2, sched::Scheduling::Other);
    }

    #[test]
    fn no_hogs_is_an_empty_load() {
        let load = Load::start(0).expect("empty");
        assert_eq!(load.threads(), 0);
        assert_eq!(load.cpu_time(), Duration::ZERO);
        let e = Load::start(MAX_HOGS + 1).expect_err("too many");
        assert!(e.to_string().contains("--load 1025"), "{e}");
    }
}
