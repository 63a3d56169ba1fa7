//! `replay FILE.mcap` without `--role`: the recording's telemetry published again on a loop's
//! iceoryx2 telemetry services, at the recorded pace (`speed` 1), faster, or as fast as the
//! subscribers take it (`speed` 0), so that `cpsloop record --loop ID` or iceoryx2's own tools
//! consume it as they would a running loop. Its node is `cpsloop/<id>/replay`; it also
//! publishes the recorded scenario as the plant's configuration, which a recorder reads.

mod frames;

use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{
    AttackerTelemetryBatch, ConfigFrame, ControllerTelemetryBatch, PlantTelemetryBatch,
    TELEMETRY_BATCH, TELEMETRY_LAST,
};
use cpsloop_common::naming::Channel;
use cpsloop_runtime::ipc::ports::Delivery;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{create_node, Ipc, Tx};
use cpsloop_runtime::proc::config_check;
use cpsloop_runtime::proc::connect::wait_until;
use cpsloop_runtime::scenario_file::SCENARIO_FILE;
use cpsloop_runtime::transport::batch::BatchTx;
use cpsloop_runtime::transport::FrameTx;
use cpsloop_runtime::RoleName;
use iceoryx2::port::publisher::Publisher;
use iceoryx2::port::update_connections::UpdateConnections;
use iceoryx2::prelude::Node;

use crate::read::Recording;
use frames::{attacker_frame, controller_frame, plant_frame, StepFrames};

/// Node role of a replay.
pub const REPLAY_ROLE: &str = "replay";

/// How to republish.
pub struct Republish {
    /// The loop to publish on.
    pub loop_id: String,
    /// 1: the recorded pace (step k at k·dt), 2: twice as fast, 0: as fast as possible.
    pub speed: f64,
    /// Longest wait for subscribers, and for room in a subscriber's queue.
    pub timeout: Duration,
}

/// The replay's ports: the three telemetry publishers (batched) and the scenario's.
struct Ports {
    plant: BatchTx<PlantTelemetryBatch, Tx<PlantTelemetryBatch>>,
    attacker: BatchTx<AttackerTelemetryBatch, Tx<AttackerTelemetryBatch>>,
    controller: BatchTx<ControllerTelemetryBatch, Tx<ControllerTelemetryBatch>>,
    scenario: Publisher<Ipc, ConfigFrame, ()>,
    _config: config_check::Factory,
    _node: Node<Ipc>,
}

impl Ports {
    /// Opens the ports and publishes the recorded scenario.
    fn open(rec: &Recording, r: &Republish, shutdown: &Shutdown) -> Result<Self> {
        let node = create_node(&r.loop_id, REPLAY_ROLE, None)?;
        let id = &r.loop_id;
        let delivery = Delivery::WaitForAll {
            timeout: r.timeout,
            shutdown: shutdown.clone(),
        };
        let (plant, attacker, controller) = (
            Tx::telemetry(&node, id, Channel::TelemetryPlant, delivery.clone())?,
            Tx::telemetry(&node, id, Channel::TelemetryAttacker, delivery.clone())?,
            Tx::telemetry(&node, id, Channel::TelemetryController, delivery.clone())?,
        );
        let config = config_check::open(&node, id, RoleName::Plant)?;
        let scenario = config
            .publisher_builder()
            .create()
            .context("publisher of the scenario")?;
        if rec.scenario.contains_key(SCENARIO_FILE) {
            // The recorded files as the plant publishes them: a recorder resolves no path.
            let text = crate::export::recorded_files(rec)?.to_text()?;
            let frame = ConfigFrame::new(&text, config_check::digest(&text))
                .with_context(|| format!("the recorded scenario is {} bytes long", text.len()))?;
            scenario
                .send_copy(frame)
                .context("publishing the recorded scenario")?;
        }
        Ok(Self {
            plant: BatchTx::new(plant, TELEMETRY_BATCH),
            attacker: BatchTx::new(attacker, TELEMETRY_BATCH),
            controller: BatchTx::new(controller, TELEMETRY_BATCH),
            scenario,
            _config: config,
            _node: node,
        })
    }

    fn subscribed(&self) -> bool {
        self.plant.inner().subscribers() >= 1
            && self.attacker.inner().subscribers() >= 1
            && self.controller.inner().subscribers() >= 1
    }

    /// Connects new subscribers (a scenario subscriber gets the history now).
    fn update(&self) -> Result<()> {
        self.plant.inner().update_connections()?;
        self.attacker.inner().update_connections()?;
        self.controller.inner().update_connections()?;
        self.scenario
            .update_connections()
            .context("update_connections of the scenario")
    }

    fn flush(&self) -> Result<()> {
        self.update()?;
        self.plant.flush()?;
        self.attacker.flush()?;
        self.controller.flush()
    }
}

/// Checks the options and that the telemetry joins into whole steps.
fn check(rec: &Recording, r: &Republish) -> Result<()> {
    cpsloop_common::naming::validate_loop_id(&r.loop_id)?;
    if !(r.speed.is_finite() && r.speed >= 0.0) {
        bail!(
            "--speed {}: a finite number ≥ 0 (0: as fast as possible)",
            r.speed
        );
    }
    let steps = rec.plant_steps().count();
    if steps != rec.attacker.len() || steps != rec.controller.len() {
        bail!(
            "{}: the telemetry does not join into whole steps",
            rec.path.display()
        );
    }
    Ok(())
}

/// Publishes the steps of `rec` on loop `r.loop_id`; returns the number of steps published.
pub fn republish(rec: &Recording, r: &Republish, shutdown: &Shutdown) -> Result<u64> {
    check(rec, r)?;
    let ports = Ports::open(rec, r, shutdown)?;
    wait_until(
        "a subscriber on each telemetry channel",
        r.timeout,
        shutdown,
        || {
            // A recorder reads the scenario before it subscribes to the telemetry.
            let offered = ports.scenario.update_connections().is_ok();
            offered && ports.subscribed()
        },
    )?;
    ports.update()?;
    let started = Instant::now();
    let steps = rec.plant_steps().zip(&rec.attacker).zip(&rec.controller);
    let mut published = 0;
    let (mut sensors, mut attacked, mut actuator, mut commands) = (
        StepCursor::new(&rec.sensor_true, |m| m.step),
        StepCursor::new(&rec.sensor_attacked, |m| m.step),
        StepCursor::new(&rec.actuator, |m| m.step),
        StepCursor::new(&rec.command, |m| m.step),
    );
    for ((p, a), c) in steps {
        if p.step != a.step || p.step != c.step {
            bail!(
                "{}: telemetry out of step at step {}",
                rec.path.display(),
                p.step
            );
        }
        if r.speed > 0.0 {
            let due = started + Duration::from_secs_f64((p.t.0 / r.speed).clamp(0.0, 1e9));
            if due > Instant::now() {
                ports.flush()?;
                std::thread::sleep(due.saturating_duration_since(Instant::now()));
            }
        }
        if shutdown.requested() {
            bail!("termination requested at step {}", p.step);
        }
        ports.plant.send(&plant_frame(p)?)?;
        let frames = StepFrames {
            sensor_true: sensors.take(p.step).first(),
            sensor_attacked: attacked.take(p.step).first(),
            actuator: actuator.take(p.step),
            command: commands.take(p.step).first(),
        };
        ports.attacker.send(&attacker_frame(a, &frames)?)?;
        ports.controller.send(&controller_frame(c, &frames)?)?;
        published += 1;
    }
    let last = rec.plant.iter().find(|p| p.flags & TELEMETRY_LAST != 0);
    if let Some(l) = last {
        ports.plant.send(&plant_frame(l)?)?;
    }
    ports.flush()?;
    linger(&ports, shutdown)?;
    Ok(published)
}

/// Samples stay readable while their publisher lives: lets the subscribers take them (a
/// recorder leaves at the final frame), at most [`LINGER`].
fn linger(ports: &Ports, shutdown: &Shutdown) -> Result<()> {
    let until = Instant::now() + LINGER;
    while ports.plant.inner().subscribers() > 0 && Instant::now() < until && !shutdown.requested() {
        ports.update()?;
        std::thread::sleep(Duration::from_millis(5));
    }
    Ok(())
}

/// The messages of one topic, taken step by step (they are recorded in step order).
struct StepCursor<'a, T> {
    items: &'a [T],
    step_of: fn(&T) -> u64,
}

impl<'a, T> StepCursor<'a, T> {
    fn new(items: &'a [T], step_of: fn(&T) -> u64) -> Self {
        Self { items, step_of }
    }

    /// The messages of `step` (those of earlier steps are passed over).
    fn take(&mut self, step: u64) -> &'a [T] {
        let skip = self
            .items
            .iter()
            .take_while(|m| (self.step_of)(m) < step)
            .count();
        self.items = &self.items[skip..];
        let n = self
            .items
            .iter()
            .take_while(|m| (self.step_of)(m) == step)
            .count();
        let (now, rest) = self.items.split_at(n);
        self.items = rest;
        now
    }
}

/// Longest a replay waits, after its last step, for its subscribers to take the frames.
const LINGER: Duration = Duration::from_secs(3);
