//! The runner: the per-step protocol of each role over any transport, written once.
//!
//! Each role's runner ([`PlantRunner`], [`AttackerRunner`], [`ControllerRunner`]) is a state
//! machine that handles one frame per [`Step::poll`] and says what it waits for next. It owns
//! the sequence protocol (one frame per hop per step, sequence numbers checked, the stop frame
//! forwarded), the realtime timing (the plant's sample deadlines, the attacker's forwarding)
//! and the telemetry (sent one step late, off the loop's critical path). Who waits, and how,
//! is the driver's: [`drive`] waits with a [`WaitStrategy`] in a role process, with a timeout
//! naming what it waited for and a shutdown check before every frame; [`memory::InProcess`]
//! polls the three runners in turn over in-memory queues (`sim`), so `sim` executes the same
//! per-step code as the three processes and lockstep reproduces it byte for byte.

mod attacker;
mod command_gaps;
mod controller;
mod late;
pub mod memory;
mod plant;
mod sequence;
pub mod waits;

use std::time::{Duration, Instant};

use anyhow::Result;

use crate::ipc::shutdown::Shutdown;
use crate::ipc::{WaitError, WaitStrategy};
use crate::rt::deadline::{pause, Pause};
use crate::rt::sleep::sleep_until;
use crate::wait::{FrameWait, EVENT_SLICE, IDLE_SLEEP, YIELDS};
use crate::{Mode, RoleName};

pub use attacker::{AttackerPorts, AttackerRunner, NoSwaps, SwapRequests};
pub use controller::ControllerRunner;
pub use plant::PlantRunner;

/// What a runner waits for after a poll that could not go on.
#[derive(Debug, Clone, Copy)]
pub enum Wait {
    /// The next frame on receive port `port` (the runner's own numbering) from `peer`; the
    /// wait fails after the timeout with [`Stalled`], naming `what` and the peer.
    Frame {
        /// The receive port.
        port: usize,
        /// What the frame is, for the timeout's message.
        what: &'static str,
        /// The role that sends it.
        peer: RoleName,
    },
    /// Frames on `port` until the wall clock passes `deadline` (the plant's sample period,
    /// the realtime attacker's wait for an event between two samples).
    Deadline {
        /// The receive port.
        port: usize,
        /// When the wait ends.
        deadline: Instant,
    },
}

/// The outcome of one poll.
#[derive(Debug, Clone, Copy)]
pub enum Poll {
    /// A frame was handled: poll again.
    Progress,
    /// Nothing to do until [`Wait`].
    Pending(Wait),
    /// The role's part of the loop is over.
    Done,
}

/// One role's runner, driven by [`drive`] or by [`memory::InProcess`].
pub trait Step {
    /// Handles at most one frame.
    fn poll(&mut self) -> Result<Poll>;
    /// Blocks until receive port `port` may have a frame or `slice` passed (false: it cannot).
    fn block(&self, port: usize, slice: Duration) -> Result<bool>;
    /// Termination was requested: tells the peers what they are owed (the plant's stop frame)
    /// and returns the error the role ends with.
    fn interrupted(&mut self) -> anyhow::Error;
    /// Where the role is, for error context (`plant at step 17`).
    fn whereabouts(&self) -> String;
}

/// A role gave up waiting for a frame: `peer` made no progress for `after`. A role process
/// that ends with it exits with [`Stalled::exit_code`], so its launcher knows whom it waited
/// on without parsing messages.
#[derive(Debug, thiserror::Error)]
#[error("nothing arrived on {what} for {after:?} (waiting on the {})", peer.name())]
pub struct Stalled {
    /// The role whose frames did not come.
    pub peer: RoleName,
    /// What was waited for ("commands from the controller").
    pub what: &'static str,
    /// How long the role waited.
    pub after: Duration,
}

/// Exit code of a role that gave up waiting on the plant; +1 the attacker, +2 the controller.
pub const STALLED_EXIT_BASE: u8 = 20;

impl Stalled {
    /// The exit code that names the peer waited on ([`STALLED_EXIT_BASE`] + 0, 1, 2).
    pub fn exit_code(&self) -> u8 {
        STALLED_EXIT_BASE
            + match self.peer {
                RoleName::Plant => 0,
                RoleName::Attacker => 1,
                RoleName::Controller => 2,
            }
    }

    /// The peer a role exiting with `code` waited on.
    pub fn peer_of_exit_code(code: i32) -> Option<RoleName> {
        match code - i32::from(STALLED_EXIT_BASE) {
            0 => Some(RoleName::Plant),
            1 => Some(RoleName::Attacker),
            2 => Some(RoleName::Controller),
            _ => None,
        }
    }

    /// The stall somewhere in `e`'s chain of causes.
    pub fn find(e: &anyhow::Error) -> Option<&Stalled> {
        e.chain().find_map(|c| c.downcast_ref::<Stalled>())
    }
}

/// How a role process waits.
#[derive(Debug, Clone, Copy)]
pub struct Timing {
    /// Lockstep or realtime.
    pub mode: Mode,
    /// How frame waits wait.
    pub wait: WaitStrategy,
    /// Longest wait for any one frame.
    pub timeout: Duration,
}

/// How long before a deadline a waiting role stops sleeping and polls. Zero: a role sleeps
/// to the deadline itself. A miss is an answer later than a whole period, and the wake-up
/// latency of a FIFO thread here is tens of µs at p99 when the host runs the VM
/// (docs/PERFORMANCE.md, "Realtime"): a spin would buy sampling jitter, not periods, for
/// the price of a core. No spinning variant was measured.
const DEADLINE_SPIN: Duration = Duration::ZERO;

/// Runs `step` to its end in this process, waiting with `timing`'s strategy; stops at once
/// (within one frame or one wait slice) when `shutdown` is requested.
pub fn drive(step: &mut impl Step, timing: &Timing, shutdown: &Shutdown) -> Result<()> {
    let mut waiting: Option<FrameWait<'_>> = None;
    loop {
        // Checked before every frame, not only when a wait gets long: a loop that never waits
        // (lockstep at full speed) still stops at once on SIGTERM.
        if shutdown.requested() {
            return Err(step.interrupted());
        }
        match step.poll()? {
            Poll::Done => return Ok(()),
            Poll::Progress => waiting = None,
            Poll::Pending(w) => {
                let state = waiting.get_or_insert_with(|| {
                    let what = match w {
                        Wait::Frame { what, .. } => what,
                        Wait::Deadline { .. } => "the sample deadline",
                    };
                    // Hybrid yields only in lockstep: a realtime role sleeps between polls.
                    let yields = match timing.mode {
                        Mode::Lockstep => YIELDS,
                        Mode::Realtime => 0,
                    };
                    FrameWait::new(what, timing.timeout, yields)
                });
                if let Err(e) = idle(step, w, state, timing) {
                    let at = step.whereabouts();
                    let e = match (e, w) {
                        (WaitError::Timeout { what, after }, Wait::Frame { peer, .. }) => {
                            anyhow::Error::new(Stalled { peer, what, after })
                        }
                        (e, _) => anyhow::Error::new(e),
                    };
                    return Err(e.context(at));
                }
            }
        }
    }
}

/// One pause of a wait, by strategy; fails when a frame wait passes the timeout. Only
/// `spin` busy-waits; `event` blocks in the kernel (on the channel's futex, or sleeps to an
/// absolute deadline) and `hybrid` yields (lockstep, at first) or sleeps between polls.
fn idle(
    step: &impl Step,
    w: Wait,
    s: &mut FrameWait<'_>,
    timing: &Timing,
) -> Result<(), WaitError> {
    match (w, timing.wait) {
        (Wait::Frame { port, .. }, strategy) => s.pause(strategy, |slice| step.block(port, slice)),
        (Wait::Deadline { .. }, WaitStrategy::Spin) => {
            s.spin();
            Ok(())
        }
        (Wait::Deadline { port, deadline }, strategy) => {
            let slice = match strategy {
                WaitStrategy::Event => EVENT_SLICE,
                _ => IDLE_SLEEP,
            };
            match pause(Instant::now(), deadline, DEADLINE_SPIN, slice) {
                Pause::Due => {}
                Pause::Spin => std::hint::spin_loop(),
                Pause::Sleep(d) => {
                    // Woken by a frame (the runner takes it and waits again) or at the end
                    // of the slice; without an event source, a sleep to the same instant.
                    let blocked = strategy == WaitStrategy::Event && step.block(port, d)?;
                    if !blocked {
                        sleep_until(Instant::now() + d);
                    }
                }
            }
            Ok(())
        }
    }
}
