//! Where the loop's processes run: `--pin auto|none|LIST`.
//!
//! The attacker takes part in all four hops of a step (plant → attacker → controller →
//! attacker → plant); the plant and the controller never have work at the same time. So on
//! two CPUs the attacker gets a CPU of its own and the other two share one; with four or more
//! every role gets its own. The launcher (the recorder) is kept off the attacker's CPU. Roles
//! that block on events instead share one CPU (a wake-up on the waker's CPU is far cheaper
//! than one on an idle other CPU), and the launcher gets another.
//! Placement is pure: [`Placement::resolve`] maps the option and the CPUs this process may
//! use onto one CPU per process; [`pin_process`] applies one.

use std::fmt;

use crate::ipc::WaitStrategy;
use crate::proc::DEFAULT_WAIT;
use crate::RoleName;

mod pin;

pub use pin::{
    allowed_cpus, pin_process, pin_this_thread, placement_here, PinnedThread, PlaceError,
};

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
    /// One of the loop's three roles.
    Role(RoleName),
    /// The launcher (its receive loop and the recorder).
    Launcher,
}

impl Process {
    /// Every process, in the order placements are described.
    pub const ALL: [Process; 4] = [
        Process::Role(RoleName::Plant),
        Process::Role(RoleName::Attacker),
        Process::Role(RoleName::Controller),
        Process::Launcher,
    ];

    /// The process's name in `--pin` (`plant`, `attacker`, `controller`, `launcher`).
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
    /// Not `auto`, `none` or a list of `process=CPU` (the value given).
    #[error(
        "--pin {0:?}: expected auto, none, or process=CPU pairs such as \
         plant=0,attacker=1,controller=0,launcher=0 (processes: plant, attacker, controller, \
         launcher)"
    )]
    Syntax(String),
    /// A process named twice in the list.
    #[error("--pin: {0} is named twice")]
    Twice(&'static str),
    /// A CPU the process may not use.
    #[error("--pin {process}={cpu}: this process may use CPUs {allowed:?} only")]
    NotAllowed {
        /// The process named.
        process: &'static str,
        /// The CPU asked for.
        cpu: usize,
        /// The CPUs this process may use.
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
    /// The plant's CPU.
    pub plant: Option<usize>,
    /// The attacker's CPU.
    pub attacker: Option<usize>,
    /// The controller's CPU.
    pub controller: Option<usize>,
    /// The launcher's CPU.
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
}
