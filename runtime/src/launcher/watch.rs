//! Supervising a running loop: draining telemetry into the recorder, restarting a role the
//! user allowed to restart, and naming the role that failed, hangs or falls silent.

use std::time::{Duration, Instant};

use anyhow::Result;

use super::launch::Launch;
use super::stall::{name_the_stalled, silent_role};
use super::telemetry::Drained;
use super::writer::DeferredRows;
use super::RunArgs;
use crate::ipc::cleanup::{dead_nodes, remove_dead_nodes};
use crate::proc::Mode;
use crate::recorder::Recorder;
use crate::summary::Outage;
use crate::RoleName;

/// How long the launcher sleeps between drains of the telemetry queues: long enough that its
/// wake-ups do not steal the loop's core, short enough that the queues never fill (2 ms of
/// lockstep is ≈ 20 batches of 16 frames per role, in queues of
/// [`crate::ipc::ports::TELEMETRY_BUFFER`] batches).
const IDLE_POLL: Duration = Duration::from_millis(2);
/// The same in realtime, whose roles send a batch per ≈ 20 ms of samples (a queue of
/// [`crate::ipc::ports::TELEMETRY_BUFFER`] batches lasts seconds): fewer wake-ups of a
/// launcher that must not take the loop's CPU.
const IDLE_POLL_REALTIME: Duration = Duration::from_millis(20);
/// Batches drained from one queue at once above which the launcher drains again without
/// sleeping (it fell behind: a quarter of the queue).
const BUSY_DRAIN: usize = crate::ipc::ports::TELEMETRY_BUFFER / 4;
/// Most restarts of a role in one run.
const MAX_RESTARTS: u32 = 3;
/// How often the launcher asks iceoryx2 for dead nodes of its loop.
const DEAD_NODE_CHECK: Duration = Duration::from_millis(250);
/// How long the roles may take to exit after the last step.
const EXIT_GRACE: Duration = Duration::from_secs(2);
/// How long a role whose main thread has exited may take the kernel to end it (tearing down
/// its shared-memory mappings took seconds on a loaded machine).
const EXITING_GRACE: Duration = Duration::from_secs(30);

/// A role that is down and being restarted.
struct PendingOutage {
    role: &'static str,
    since: Instant,
    misses_at_start: u64,
}

impl PendingOutage {
    fn close(&self, misses_now: u64) -> Outage {
        Outage {
            role: self.role.to_string(),
            duration_s: self.since.elapsed().as_secs_f64(),
            steps_without_fresh_data: misses_now.saturating_sub(self.misses_at_start),
        }
    }
}

/// What one check of the supervision loop decided.
enum Next {
    /// Nothing to act on: go on with the next check.
    Go,
    /// Start the next round at once.
    Again,
    /// The run failed, for this reason.
    Fail(String),
    /// The run ended well.
    Done,
}

/// The supervisor's state over one run.
pub(super) struct Watch<'a> {
    args: &'a RunArgs,
    silence: Duration,
    progress_timeout: Duration,
    startup_timeout: Duration,
    last_progress: Instant,
    last_dead_check: Instant,
    finished_at: Option<Instant>,
    outage: Option<PendingOutage>,
    /// The attacker's outages, closed when it was back (or when the run ended).
    pub outages: Vec<Outage>,
    restarts: u32,
    /// When each role's telemetry last arrived (from the loop's first telemetry on).
    seen: Option<[(RoleName, Instant); 3]>,
    /// The policy of each process's step thread, read once the loop runs.
    pub scheduling: Option<String>,
}

/// `plant=fifo:49,attacker=fifo:49,controller=fifo:49,launcher=other`: each role's main
/// thread (its step thread) as the kernel reports it, and the launcher's own.
fn scheduling_of(l: &Launch) -> String {
    use crate::rt::sched;
    let mut entries: Vec<(&str, sched::Scheduling)> = l
        .children
        .pids()
        .into_iter()
        .map(|(role, pid)| {
            let got = i32::try_from(pid)
                .ok()
                .and_then(|p| sched::of_pid(p).ok())
                .unwrap_or(sched::Scheduling::Unknown(-1));
            (role, got)
        })
        .collect();
    // In the loop's order, whatever order the roles were started or restarted in.
    let order = [RoleName::Plant, RoleName::Attacker, RoleName::Controller];
    entries.sort_by_key(|(role, _)| order.iter().position(|r| r.name() == *role));
    entries.push(("launcher", sched::this_thread()));
    sched::describe(&entries)
}

impl<'a> Watch<'a> {
    pub fn new(args: &'a RunArgs) -> Self {
        let silence = Duration::from_secs_f64(args.timeout.max(0.1));
        let progress_timeout = silence + Duration::from_secs(2);
        // Before the first telemetry the roles are still connecting (at least 5 s allowed).
        let startup_timeout =
            progress_timeout.max(crate::proc::CONNECT_TIMEOUT_MIN + Duration::from_secs(2));
        Self {
            args,
            silence,
            progress_timeout,
            startup_timeout,
            last_progress: Instant::now(),
            last_dead_check: Instant::now(),
            finished_at: None,
            outage: None,
            outages: Vec::new(),
            restarts: 0,
            seen: None,
            scheduling: None,
        }
    }

    /// Supervises the loop until it ends; returns why it failed (None: it ended well).
    pub fn supervise(
        &mut self,
        l: &mut Launch,
        progress: &dyn Fn(u64, u64),
    ) -> Result<Option<String>> {
        macro_rules! check {
            ($next:expr) => {
                match $next {
                    Next::Go => {}
                    Next::Again => continue,
                    Next::Fail(why) => break Some(why),
                    Next::Done => break None,
                }
            };
        }
        let steps = l.loaded.scenario.steps;
        let failure = loop {
            let drained = l.ports.drain(&mut l.rec)?;
            progress(l.rec.rows, steps);
            self.note(&drained, &l.rec);
            if l.shutdown.requested() {
                let cause = l.shutdown.cause().unwrap_or("a termination signal");
                break Some(format!("interrupted by {cause}"));
            }
            check!(self.failed_role(l)?);
            check!(self.silent_role(l));
            check!(self.dead_node(l)?);
            check!(self.end_of_run(l)?);
            check!(self.no_progress());
            // Between drains the launcher sleeps unless a queue was filling up: spinning here
            // would take the CPU it shares with the plant and the controller.
            if self.scheduling.is_none() && l.rec.rows > 0 {
                // A row means every role is past its first step, its policy applied.
                self.scheduling = Some(scheduling_of(l));
            }
            if drained.most < BUSY_DRAIN {
                std::thread::sleep(match self.args.mode {
                    Mode::Lockstep => IDLE_POLL,
                    Mode::Realtime => IDLE_POLL_REALTIME,
                });
            }
        };
        if let Some(o) = self.outage.take() {
            self.outages.push(o.close(l.rec.counters().deadline_misses));
        }
        Ok(failure)
    }

    /// Notes which roles were heard from, and closes an outage when the attacker is back.
    fn note(&mut self, drained: &Drained, rec: &Recorder<DeferredRows>) {
        if drained.any {
            let now = Instant::now();
            self.last_progress = now;
            let seen = self
                .seen
                .get_or_insert_with(|| RoleName::ALL.map(|r| (r, now)));
            for (role, at) in seen.iter_mut() {
                let heard = match role {
                    RoleName::Plant => drained.plant,
                    RoleName::Attacker => drained.attacker,
                    RoleName::Controller => drained.controller,
                };
                if heard {
                    *at = now;
                }
            }
        }
        if let (true, Some(o)) = (drained.attacker, self.outage.as_ref()) {
            self.outages.push(o.close(rec.counters().deadline_misses));
            tracing::info!(outage = ?self.outages.last(), "attacker is back");
            self.outage = None;
            // Silence during the outage was the outage's, not a hang.
            if let Some(seen) = self.seen.as_mut() {
                seen.iter_mut().for_each(|(_, at)| *at = Instant::now());
            }
        }
    }

    /// A role that exited with an error: restarted if the user allowed it, else the failure.
    fn failed_role(&mut self, l: &mut Launch) -> Result<Next> {
        for c in l.children.iter_mut() {
            c.poll();
        }
        let Some(idx) = l
            .children
            .iter()
            .position(|c| c.status.is_some_and(|st| !st.success()))
        else {
            return Ok(Next::Go);
        };
        let c = &mut l.children[idx];
        let why = c.failure();
        let restartable = self.args.restart.iter().any(|r| r == c.role);
        if restartable && !l.rec.finished && self.restarts < MAX_RESTARTS {
            return self.restart(l, idx, why);
        }
        Ok(Next::Fail(if c.stalled_peer().is_some() {
            name_the_stalled(&mut l.children, idx)
        } else {
            why
        }))
    }

    /// Starts role `idx` again and opens its outage.
    fn restart(&mut self, l: &mut Launch, idx: usize, why: String) -> Result<Next> {
        self.restarts += 1;
        tracing::warn!("{why}; restarting it ({}/{MAX_RESTARTS})", self.restarts);
        let removed = remove_dead_nodes(Some(&l.loop_id))?;
        tracing::info!(?removed, "removed the dead role's resources");
        let role = l.children[idx].role;
        let misses_at_start = l.rec.counters().deadline_misses;
        self.outage.get_or_insert(PendingOutage {
            role,
            since: Instant::now(),
            misses_at_start,
        });
        let args = RoleName::ALL
            .into_iter()
            .find(|r| r.name() == role)
            .map(|r| l.args_of(r))
            .unwrap_or_default();
        if let Err(e) = l.children.respawn(idx, &l.exe, &args) {
            return Ok(Next::Fail(format!("{why}; restarting it failed: {e:#}")));
        }
        self.last_progress = Instant::now();
        self.seen = None;
        Ok(Next::Again)
    }

    /// Realtime: a role whose telemetry stopped while the plant ran on.
    fn silent_role(&self, l: &Launch) -> Next {
        let (Mode::Realtime, false, None, Some(seen)) = (
            self.args.mode,
            l.rec.finished,
            self.outage.as_ref(),
            self.seen.as_ref(),
        ) else {
            return Next::Go;
        };
        let child = |role: RoleName| l.children.iter().find(|c| c.role == role.name());
        let stopped = |role: RoleName| child(role).is_some_and(|c| c.is_stopped());
        let Some((role, quiet)) = silent_role(seen, self.silence, stopped) else {
            return Next::Go;
        };
        let state = child(role)
            .and_then(|c| c.proc_state())
            .map(|s| format!(" (its process is {s})"))
            .unwrap_or_default();
        Next::Fail(format!(
            "the {} stopped making progress{state}: no telemetry from it for {quiet:.1?} \
             while the plant ran on",
            role.name()
        ))
    }

    /// A role whose node iceoryx2 reports dead (its process is gone without us seeing the
    /// exit, e.g. a grandchild) is a failure too.
    fn dead_node(&mut self, l: &mut Launch) -> Result<Next> {
        if self.last_dead_check.elapsed() <= DEAD_NODE_CHECK {
            return Ok(Next::Go);
        }
        self.last_dead_check = Instant::now();
        let dead = dead_nodes(&l.loop_id)?;
        let restarting = self.outage.is_some();
        let Some(name) = dead
            .iter()
            .find(|n| !restarting || !n.ends_with("/attacker"))
        else {
            return Ok(Next::Go);
        };
        // Usually the role's process just exited: let the next round name it with its exit
        // status; a node dead without its process having exited fails now.
        std::thread::sleep(Duration::from_millis(20));
        if !l.children.iter_mut().any(|c| c.poll().is_some()) {
            return Ok(Next::Fail(format!("iceoryx2 reports the node {name} dead")));
        }
        Ok(Next::Again)
    }

    /// The plant's last step recorded and every role exited, or one of the two without the
    /// other.
    fn end_of_run(&mut self, l: &mut Launch) -> Result<Next> {
        let all_done = l.children.iter_mut().all(|c| c.poll().is_some());
        if l.rec.finished && all_done {
            return Ok(Next::Done);
        }
        if l.rec.finished {
            let at = *self.finished_at.get_or_insert_with(Instant::now);
            if at.elapsed() > EXIT_GRACE {
                let running: Vec<_> = l.children.iter().filter(|c| c.status.is_none()).collect();
                let all_exiting = running.iter().all(|c| super::threads::exiting(c.pid()));
                if all_exiting && at.elapsed() <= EXITING_GRACE {
                    tracing::debug!("the roles' processes are exiting: waiting for them");
                    return Ok(Next::Go);
                }
                let grace = if all_exiting {
                    EXITING_GRACE
                } else {
                    EXIT_GRACE
                };
                let names: Vec<_> = running.iter().map(|c| c.role).collect();
                let doing: Vec<_> = running
                    .iter()
                    .map(|c| format!("{}: {}", c.role, super::threads::describe(c.pid())))
                    .collect();
                return Ok(Next::Fail(format!(
                    "{names:?} did not exit within {grace:?} after the last step \
                     (threads: {})",
                    doing.join("; ")
                )));
            }
        } else if all_done {
            // The plant's last telemetry may have arrived after this round's drain, just
            // before the roles exited: look once more before calling it a failure.
            l.ports.drain(&mut l.rec)?;
            if !l.rec.finished {
                return Ok(Next::Fail(
                    "every role exited before the plant reported its last step".into(),
                ));
            }
            return Ok(Next::Again);
        }
        Ok(Next::Go)
    }

    /// No telemetry at all for longer than the loop's timeout allows.
    fn no_progress(&self) -> Next {
        let allowed = if self.seen.is_none() {
            self.startup_timeout
        } else {
            self.progress_timeout
        };
        if self.last_progress.elapsed() > allowed {
            return Next::Fail(format!("no telemetry from the loop for {allowed:?}"));
        }
        Next::Go
    }
}
