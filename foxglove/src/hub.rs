//! The hub thread: turns the frames the tap admitted into the recording's JSON messages
//! (`cpsloop::record::messages`) and hands each to every client's queue.

use std::path::PathBuf;
use std::sync::mpsc::Receiver;
use std::sync::Arc;

use cpsloop_common::frames::{AttackerTelemetry, ControllerTelemetry, PlantTelemetry};
use serde::Serialize;

use super::channels::id_of;
use super::registry::{Outgoing, Registry};
use cpsloop_record::info::wall_offset;
use cpsloop_record::messages::{plant_msg, step_messages, ProfileMsg, StepMessages, WallOffset};
use cpsloop_record::profiles::ProfileTexts;
use cpsloop_record::topics;
use cpsloop_runtime::load::Loaded;

/// What the tap hands the hub.
pub enum Feed {
    /// An admitted step; `all`: every topic of the step, else only its command (an ETM
    /// event between two displayed steps).
    Step {
        /// The step's three telemetry frames.
        parts: Box<(PlantTelemetry, AttackerTelemetry, ControllerTelemetry)>,
        /// True: every topic of the step; false: only its command.
        all: bool,
    },
    /// The plant's final frame.
    Last(Box<PlantTelemetry>),
}

/// What the hub needs of the run besides the telemetry.
pub struct LiveInfo {
    /// Lockstep: every step carries a command frame.
    pub lockstep: bool,
    /// Maps the roles' CLOCK_MONOTONIC stamps to wall time.
    pub clock: WallOffset,
    /// The text of every profile the run may put in force.
    pub profiles: ProfileTexts,
}

impl LiveInfo {
    /// The live view of a run of `loaded` (lockstep or not) whose attacker logs its hot swaps
    /// into `swap_log` (a run folder's `swaps.jsonl`), its clocks mapped as of now.
    pub fn now(lockstep: bool, loaded: &Loaded, swap_log: Option<PathBuf>) -> Self {
        Self {
            lockstep,
            clock: wall_offset(),
            profiles: ProfileTexts::of(loaded, swap_log),
        }
    }
}

// Loop time t (s) as a message timestamp (ns): a recording's log time.
use cpsloop_record::sink::log_ns as stamp_ns;

/// The hub's state.
pub struct Hub {
    pub(crate) info: LiveInfo,
    pub(crate) registry: Arc<Registry>,
    /// The profile index of the last profile message.
    profile: Option<u32>,
}

impl Hub {
    pub(crate) fn new(info: LiveInfo, registry: Arc<Registry>) -> Self {
        Self {
            info,
            registry,
            profile: None,
        }
    }

    /// Serves every feed until the tap is dropped, then closes the clients.
    pub fn run(mut self, rx: Receiver<Feed>) {
        for feed in rx {
            match feed {
                Feed::Step { parts, all } => self.step(&parts.0, &parts.1, &parts.2, all),
                Feed::Last(p) => {
                    let t = stamp_ns(p.record.t);
                    if self.registry.has_clients() {
                        self.publish(topics::TELEMETRY_PLANT, t, &plant_msg(&p));
                    }
                }
            }
        }
        self.registry.close();
    }

    fn step(
        &mut self,
        p: &PlantTelemetry,
        a: &AttackerTelemetry,
        c: &ControllerTelemetry,
        all: bool,
    ) {
        let swap = self.profile != Some(a.record.profile);
        if !swap && !self.registry.has_clients() {
            return;
        }
        let t = stamp_ns(p.record.t);
        let m = step_messages(p, a, c, &self.info.clock, self.info.lockstep);
        if swap {
            self.profile = Some(a.record.profile);
            self.profile_changed(&m, t);
        }
        if let Some(cmd) = &m.command {
            self.publish(topics::COMMAND, t, cmd);
        }
        if !all {
            return;
        }
        self.publish(topics::SENSOR_TRUE, t, &m.sensor_true);
        self.publish(topics::SENSOR_ATTACKED, t, &m.sensor_attacked);
        for frame in &m.actuator {
            self.publish(topics::ACTUATOR, t, frame);
        }
        self.publish(topics::TELEMETRY_PLANT, t, &m.plant);
        self.publish(topics::TELEMETRY_ATTACKER, t, &m.attacker);
        self.publish(topics::TELEMETRY_CONTROLLER, t, &m.controller);
        self.publish(topics::LATENCY, t, &m.latency);
    }

    /// Latches and sends the profile now in force (its text read here, off the loop).
    fn profile_changed(&mut self, m: &StepMessages, t: u64) {
        let msg = ProfileMsg {
            step: m.plant.step,
            t: m.plant.t,
            index: m.attacker.profile,
            name: m.attacker.profile_name.clone(),
            sender: m.attacker.sender.clone(),
            text: self.info.profiles.text(m.attacker.profile),
        };
        tracing::info!(
            index = msg.index,
            profile = msg.name,
            "foxglove: profile in force"
        );
        if let Some(out) = outgoing(topics::PROFILE, t, &msg) {
            let latched = self.registry.latch(out);
            self.registry.broadcast(latched);
        }
    }

    fn publish(&self, topic: &str, t: u64, msg: &impl Serialize) {
        if let Some(m) = outgoing(topic, t, msg) {
            self.registry.broadcast(Arc::new(m));
        }
    }
}

/// `msg` serialised for `topic` (None, logged, if it cannot be).
fn outgoing(topic: &str, log_ns: u64, msg: &impl Serialize) -> Option<Outgoing> {
    let channel = id_of(topic)?;
    match serde_json::to_vec(msg) {
        Ok(payload) => Some(Outgoing {
            channel,
            log_ns,
            payload,
        }),
        Err(e) => {
            tracing::warn!(topic, "foxglove: a message did not serialise: {e}");
            None
        }
    }
}
