//! Where the loop's processes run: `--pin auto|none|LIST`.
//!
//! The attacker takes part in all four hops of a step (plant → attacker → controller →
//! attacker → plant); the plant and the controller never have work at the same time. So on
//! two CPUs the attacker gets a CPU of its own and the other two share one; with four or more
//! every role gets its own. The launcher (the recorder) is kept off the attacker's CPU. Roles
//! that block on events instead share one CPU (a wake-up on the waker's CPU is far cheaper
//! than one on an idle other CPU), and the launcher gets another.
//! Placement is pure: [`Placement::resolve`] maps the option and the CPUs this process may
//! use onto one CPU per process; [`pin_this_process`] applies one.

use std::fmt;

use crate::ipc::WaitStrategy;
use crate::proc::DEFAULT_WAIT;
use crate::RoleName;

/// The `--pin` option.
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub enum PinSpec {
    /// The placement known best for the number of usable CPUs.
    #[default]
    Auto,
    /// No pinning: the scheduler places every process.
    None,
    /// The user's own: a CPU per process named (`plant=0,attacker=1,controller=0,launcher=0`).
    List(Vec<(Process, usize)>),
}

/// A process of one loop that can be placed.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Process {
    Role(RoleName),
    Launcher,
}

impl Process {
    pub const ALL: [Process; 4] = [
        Process::Role(RoleName::Plant),
        Process::Role(RoleName::Attacker),
        Process::Role(RoleName::Controller),
        Process::Launcher,
    ];

    pub fn name(self) -> &'static str {
        match self {
            Process::Role(r) => r.name(),
            Process::Launcher => "launcher",
        }
    }

    fn parse(s: &str) -> Option<Self> {
        Self::ALL.into_iter().find(|p| p.name() == s)
    }
}

/// A `--pin` value that is not `auto`, `none` or a list of `process=CPU`.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
pub enum PinError {
    #[error(
        "--pin {0:?}: expected auto, none, or process=CPU pairs such as \
         plant=0,attacker=1,controller=0,launcher=0 (processes: plant, attacker, controller, \
         launcher)"
    )]
    Syntax(String),
    #[error("--pin: {0} is named twice")]
    Twice(&'static str),
    #[error("--pin {process}={cpu}: this process may use CPUs {allowed:?} only")]
    NotAllowed {
        process: &'static str,
        cpu: usize,
        allowed: Vec<usize>,
    },
}

impl std::str::FromStr for PinSpec {
    type Err = PinError;

    fn from_str(s: &str) -> Result<Self, PinError> {
        match s.trim() {
            "auto" => return Ok(Self::Auto),
            "none" => return Ok(Self::None),
            _ => {}
        }
        let mut list: Vec<(Process, usize)> = Vec::new();
        for pair in s.split(',') {
            let syntax = || PinError::Syntax(s.to_string());
            let (name, cpu) = pair.split_once('=').ok_or_else(syntax)?;
            let process = Process::parse(name.trim()).ok_or_else(syntax)?;
            let cpu = cpu.trim().parse::<usize>().map_err(|_| syntax())?;
            if list.iter().any(|(p, _)| *p == process) {
                return Err(PinError::Twice(process.name()));
            }
            list.push((process, cpu));
        }
        Ok(Self::List(list))
    }
}

impl fmt::Display for PinSpec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Auto => f.write_str("auto"),
            Self::None => f.write_str("none"),
            Self::List(list) => {
                let pairs: Vec<String> = list
                    .iter()
                    .map(|(p, cpu)| format!("{}={cpu}", p.name()))
                    .collect();
                f.write_str(&pairs.join(","))
            }
        }
    }
}

/// One CPU (or none: unpinned) for each process of a loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
pub struct Placement {
    pub plant: Option<usize>,
    pub attacker: Option<usize>,
    pub controller: Option<usize>,
    pub launcher: Option<usize>,
}

impl Placement {
    /// The placement of `spec` for a process that may use `cpus` (sorted, as the kernel
    /// reports them), for roles that wait on events (`events`) or poll.
    pub fn resolve(spec: &PinSpec, cpus: &[usize], events: bool) -> Result<Self, PinError> {
        match spec {
            PinSpec::None => Ok(Self::default()),
            PinSpec::Auto if events => Ok(Self::auto_events(cpus)),
            PinSpec::Auto => Ok(Self::auto(cpus)),
            PinSpec::List(list) => {
                let mut p = Self::default();
                for &(process, cpu) in list {
                    if !cpus.contains(&cpu) {
                        return Err(PinError::NotAllowed {
                            process: process.name(),
                            cpu,
                            allowed: cpus.to_vec(),
                        });
                    }
                    *p.slot(process) = Some(cpu);
                }
                Ok(p)
            }
        }
    }

    /// One CPU: nothing to place. Two: the attacker alone on the second, the plant, the
    /// controller and the launcher on the first. Three: the launcher gets the third. Four or
    /// more: a CPU per process.
    fn auto(cpus: &[usize]) -> Self {
        match *cpus {
            [] | [_] => Self::default(),
            [a, b] => Self {
                plant: Some(a),
                attacker: Some(b),
                controller: Some(a),
                launcher: Some(a),
            },
            [a, b, c] => Self {
                plant: Some(a),
                attacker: Some(b),
                controller: Some(a),
                launcher: Some(c),
            },
            [a, b, c, d, ..] => Self {
                plant: Some(a),
                attacker: Some(b),
                controller: Some(c),
                launcher: Some(d),
            },
        }
    }

    /// Roles that block on events: each hop wakes a sleeping peer, which takes a few µs on
    /// the waker's own CPU and tens of µs on an idle other one (measured: 16–21 µs round trip
    /// with the three roles on one CPU against 95–160 µs unpinned or spread). So the roles
    /// share the first CPU and the launcher gets the second.
    fn auto_events(cpus: &[usize]) -> Self {
        match *cpus {
            [] | [_] => Self::default(),
            [a, b, ..] => Self {
                plant: Some(a),
                attacker: Some(a),
                controller: Some(a),
                launcher: Some(b),
            },
        }
    }

    fn slot(&mut self, process: Process) -> &mut Option<usize> {
        match process {
            Process::Role(RoleName::Plant) => &mut self.plant,
            Process::Role(RoleName::Attacker) => &mut self.attacker,
            Process::Role(RoleName::Controller) => &mut self.controller,
            Process::Launcher => &mut self.launcher,
        }
    }

    /// The CPU of `process` (None: unpinned).
    pub fn cpu(&self, process: Process) -> Option<usize> {
        match process {
            Process::Role(RoleName::Plant) => self.plant,
            Process::Role(RoleName::Attacker) => self.attacker,
            Process::Role(RoleName::Controller) => self.controller,
            Process::Launcher => self.launcher,
        }
    }

    /// Whether `role` shares its CPU with another role of the loop.
    pub fn shares_cpu(&self, role: RoleName) -> bool {
        let Some(mine) = self.cpu(Process::Role(role)) else {
            return true;
        };
        RoleName::ALL
            .into_iter()
            .filter(|r| *r != role)
            .any(|r| self.cpu(Process::Role(r)).is_none_or(|c| c == mine))
    }

    /// The wait strategy of `role`: the one the user asked for, else spinning for a role
    /// alone on its CPU (it has the CPU to itself) and [`DEFAULT_WAIT`] (yielding) for roles
    /// that share one.
    pub fn wait_for(&self, role: RoleName, requested: Option<WaitStrategy>) -> WaitStrategy {
        match requested {
            Some(w) => w,
            None if !self.shares_cpu(role) => WaitStrategy::Spin,
            None => DEFAULT_WAIT,
        }
    }

    /// `plant=hybrid,attacker=spin,controller=hybrid`, or one name when all roles wait alike.
    pub fn describe_waits(&self, requested: Option<WaitStrategy>) -> String {
        let waits = [RoleName::Plant, RoleName::Attacker, RoleName::Controller]
            .map(|r| (r, self.wait_for(r, requested)));
        if waits.iter().all(|(_, w)| *w == waits[0].1) {
            return waits[0].1.name().into();
        }
        let pairs: Vec<String> = waits
            .iter()
            .map(|(r, w)| format!("{}={}", r.name(), w.name()))
            .collect();
        pairs.join(",")
    }

    /// `plant=0,attacker=1,controller=0,launcher=0` (unpinned processes left out; `none`
    /// when nothing is pinned).
    pub fn describe(&self) -> String {
        let pairs: Vec<String> = Process::ALL
            .into_iter()
            .filter_map(|p| self.cpu(p).map(|c| format!("{}={c}", p.name())))
            .collect();
        if pairs.is_empty() {
            "none".into()
        } else {
            pairs.join(",")
        }
    }
}

/// Placing this process failed.
#[derive(Debug, thiserror::Error)]
pub enum PlaceError {
    #[error("reading this process's CPUs")]
    Cpus(#[source] std::io::Error),
    #[error(transparent)]
    Pin(#[from] PinError),
    #[error("--pin: pinning the {process} to CPU {cpu}")]
    Refused {
        process: &'static str,
        cpu: usize,
        #[source]
        source: std::io::Error,
    },
}

/// The placement of `spec` on the CPUs this process may use, for roles that wait on events
/// (`events`) or poll.
pub fn placement_here(spec: &PinSpec, events: bool) -> Result<Placement, PlaceError> {
    let cpus = allowed_cpus().map_err(PlaceError::Cpus)?;
    Ok(Placement::resolve(spec, &cpus, events)?)
}

/// Pins the calling thread where `placement` puts `process` (None: unpinned). A CPU the
/// kernel refuses (a container's CPU set, say) only warns under `--pin auto`, and fails a
/// placement the user named.
pub fn pin_process(
    placement: &Placement,
    process: Process,
    spec: &PinSpec,
) -> Result<Option<PinnedThread>, PlaceError> {
    let Some(cpu) = placement.cpu(process) else {
        return Ok(None);
    };
    match PinnedThread::pin(cpu) {
        Ok(p) => {
            tracing::debug!(process = process.name(), cpu, "pinned");
            Ok(Some(p))
        }
        Err(e) if *spec == PinSpec::Auto => {
            tracing::warn!(process = process.name(), cpu, "not pinned: {e}");
            Ok(None)
        }
        Err(source) => Err(PlaceError::Refused {
            process: process.name(),
            cpu,
            source,
        }),
    }
}

/// The CPUs this process may run on, sorted.
pub fn allowed_cpus() -> std::io::Result<Vec<usize>> {
    let set = rustix::thread::sched_getaffinity(None)?;
    Ok((0..rustix::thread::CpuSet::MAX_CPU)
        .filter(|&c| set.is_set(c))
        .collect())
}

/// The calling thread pinned to a CPU until this is dropped, when it gets its CPUs back (a
/// program that embeds the launcher is not left pinned after a run).
pub struct PinnedThread {
    before: rustix::thread::CpuSet,
}

impl PinnedThread {
    /// Pins the calling thread (and the threads it starts meanwhile) to `cpu`.
    pub fn pin(cpu: usize) -> std::io::Result<Self> {
        let before = rustix::thread::sched_getaffinity(None)?;
        pin_this_thread(cpu)?;
        Ok(Self { before })
    }
}

impl Drop for PinnedThread {
    fn drop(&mut self) {
        if let Err(e) = rustix::thread::sched_setaffinity(None, &self.before) {
            tracing::warn!("restoring this thread's CPUs: {e}");
        }
    }
}

/// Pins the calling thread, and so every thread it starts afterwards, to `cpu`.
pub fn pin_this_thread(cpu: usize) -> std::io::Result<()> {
    let mut set = rustix::thread::CpuSet::new();
    set.set(cpu);
    rustix::thread::sched_setaffinity(None, &set)?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(s: &str) -> Result<PinSpec, PinError> {
        s.parse()
    }

    #[test]
    fn auto_gives_the_attacker_a_cpu_of_its_own() {
        let two = Placement::resolve(&PinSpec::Auto, &[0, 1], false).expect("two CPUs");
        assert_eq!(two.describe(), "plant=0,attacker=1,controller=0,launcher=0");
        assert!(!two.shares_cpu(RoleName::Attacker));
        assert!(two.shares_cpu(RoleName::Plant) && two.shares_cpu(RoleName::Controller));
        let four = Placement::resolve(&PinSpec::Auto, &[2, 3, 5, 7, 8], false).expect("five CPUs");
        assert_eq!(
            four.describe(),
            "plant=2,attacker=3,controller=5,launcher=7"
        );
        assert!(RoleName::ALL.iter().all(|r| !four.shares_cpu(*r)));
        let events = Placement::resolve(&PinSpec::Auto, &[0, 1, 2], true).expect("events");
        assert_eq!(
            events.describe(),
            "plant=0,attacker=0,controller=0,launcher=1"
        );
        let one = Placement::resolve(&PinSpec::Auto, &[4], false).expect("one CPU");
        assert_eq!(one.describe(), "none");
        assert_eq!(
            Placement::resolve(&PinSpec::None, &[0, 1], false).map(|p| p.describe()),
            Ok("none".into())
        );
    }

    #[test]
    fn a_role_alone_on_its_cpu_spins_and_roles_that_share_one_yield() {
        let two = Placement::resolve(&PinSpec::Auto, &[0, 1], false).expect("two CPUs");
        assert_eq!(two.wait_for(RoleName::Attacker, None), WaitStrategy::Spin);
        assert_eq!(two.wait_for(RoleName::Plant, None), WaitStrategy::Hybrid);
        assert_eq!(
            two.describe_waits(None),
            "plant=hybrid,attacker=spin,controller=hybrid"
        );
        // Asked for, one strategy for all (event needs every sender to notify).
        let event = Some(WaitStrategy::Event);
        assert_eq!(two.wait_for(RoleName::Attacker, event), WaitStrategy::Event);
        assert_eq!(two.describe_waits(event), "event");
        assert_eq!(Placement::default().describe_waits(None), "hybrid");
        let four = Placement::resolve(&PinSpec::Auto, &[0, 1, 2, 3], false).expect("four CPUs");
        assert_eq!(four.describe_waits(None), "spin");
    }

    #[test]
    fn a_list_names_processes_and_allowed_cpus_only() {
        let spec = parse("attacker=1, plant=0").expect("a list");
        assert_eq!(spec.to_string(), "attacker=1,plant=0");
        let p = Placement::resolve(&spec, &[0, 1], false).expect("allowed");
        assert_eq!(p.describe(), "plant=0,attacker=1");
        assert!(
            p.shares_cpu(RoleName::Attacker),
            "the controller is unpinned"
        );
        assert_eq!(
            Placement::resolve(&spec, &[0, 2], false),
            Err(PinError::NotAllowed {
                process: "attacker",
                cpu: 1,
                allowed: vec![0, 2]
            })
        );
        assert_eq!(parse("plant=0,plant=1"), Err(PinError::Twice("plant")));
        for bad in ["", "fast", "plant", "plant=x", "recorder=0", "plant=-1"] {
            let e = parse(bad).expect_err(bad).to_string();
            assert!(
                e.contains("expected auto, none, or process=CPU"),
                "{bad}: {e}"
            );
        }
        assert_eq!(parse(" auto "), Ok(PinSpec::Auto));
        assert_eq!(parse("none"), Ok(PinSpec::None));
    }

    #[test]
    fn a_pinned_thread_gets_its_cpus_back() {
        let (first, all) = std::thread::spawn(|| {
            let all = allowed_cpus().expect("cpus");
            let pinned = PinnedThread::pin(all[0]).expect("pin");
            let first = allowed_cpus().expect("cpus");
            drop(pinned);
            (first, (all, allowed_cpus().expect("cpus")))
        })
        .join()
        .expect("thread");
        assert_eq!(first.len(), 1);
        assert_eq!(all.0, all.1);
    }

    #[test]
    fn this_process_can_read_and_set_its_cpus() {
        let cpus = allowed_cpus().expect("sched_getaffinity");
        assert!(!cpus.is_empty());
        // Pinning a helper thread leaves the test harness's threads alone.
        let first = cpus[0];
        let seen = std::thread::spawn(move || pin_this_thread(first).and_then(|()| allowed_cpus()))
            .join()
            .expect("thread")
            .expect("pinned");
        assert_eq!(seen, vec![first]);
    }
}
