//! `replay FILE.mcap` without `--role`: the recording's telemetry published again on a loop's
//! iceoryx2 telemetry services, at the recorded pace (`speed` 1), faster, or as fast as the
//! subscribers take it (`speed` 0), so that `cpsloop record --loop ID` or iceoryx2's own tools
//! consume it as they would a running loop. Its node is `cpsloop/<id>/replay`; it also
//! publishes the recorded scenario as the plant's configuration, which a recorder reads.

pub mod frames;

use std::time::{Duration, Instant};

use anyhow::{bail, Context, Result};
use cpsloop_common::frames::{
    AttackerTelemetryBatch, ConfigFrame, ControllerTelemetryBatch, PlantTelemetryBatch,
    TELEMETRY_BATCH,
};
use cpsloop_common::naming::Channel;
use cpsloop_runtime::ipc::ports::Delivery;
use cpsloop_runtime::ipc::shutdown::Shutdown;
use cpsloop_runtime::ipc::{create_node, Tx};
use cpsloop_runtime::proc::config_check;
use cpsloop_runtime::proc::connect::wait_until;
use cpsloop_runtime::runtime::transport::batch::BatchTx;
use cpsloop_runtime::runtime::transport::FrameTx;
use cpsloop_runtime::runtime::RoleName;

use crate::read::Recording;
use frames::{attacker_frame, controller_frame, plant_frame};

/// Node role of a replay.
pub const REPLAY_ROLE: &str = "replay";

/// How to republish.
pub struct Republish {
    pub loop_id: String,
    /// 1: the recorded pace (step k at k·dt), 2: twice as fast, 0: as fast as possible.
    pub speed: f64,
    /// Longest wait for subscribers, and for room in a subscriber's queue.
    pub timeout: Duration,
}

/// Publishes the steps of `rec` on loop `r.loop_id`; returns the number of steps published.
pub fn republish(rec: &Recording, r: &Republish, shutdown: &Shutdown) -> Result<u64> {
    cpsloop_common::naming::validate_loop_id(&r.loop_id)?;
    if !(r.speed.is_finite() && r.speed >= 0.0) {
        bail!(
            "--speed {}: a finite number ≥ 0 (0: as fast as possible)",
            r.speed
        );
    }
    let steps: Vec<_> = rec.plant_steps().collect();
    let last = rec
        .plant
        .iter()
        .find(|p| p.flags & cpsloop_common::frames::TELEMETRY_LAST != 0);
    if steps.len() != rec.attacker.len() || steps.len() != rec.controller.len() {
        bail!(
            "{}: the telemetry does not join into whole steps",
            rec.path.display()
        );
    }
    let node = create_node(&r.loop_id, REPLAY_ROLE, None)?;
    let id = &r.loop_id;
    let delivery = Delivery::WaitForAll {
        timeout: r.timeout,
        shutdown: shutdown.clone(),
    };
    let plant =
        Tx::<PlantTelemetryBatch>::telemetry(&node, id, Channel::TelemetryPlant, delivery.clone())?;
    let attacker = Tx::<AttackerTelemetryBatch>::telemetry(
        &node,
        id,
        Channel::TelemetryAttacker,
        delivery.clone(),
    )?;
    let controller = Tx::<ControllerTelemetryBatch>::telemetry(
        &node,
        id,
        Channel::TelemetryController,
        delivery,
    )?;
    let config = config_check::open(&node, id, RoleName::Plant)?;
    let config_tx = config
        .publisher_builder()
        .create()
        .context("publisher of the scenario")?;
    if let Some(text) = rec.scenario.get("scenario.toml") {
        let frame = ConfigFrame::new(text, config_check::digest(text))
            .with_context(|| format!("the recorded scenario is {} bytes long", text.len()))?;
        config_tx
            .send_copy(frame)
            .context("publishing the recorded scenario")?;
    }
    wait_until(
        "a subscriber on each telemetry channel",
        r.timeout,
        shutdown,
        || plant.subscribers() >= 1 && attacker.subscribers() >= 1 && controller.subscribers() >= 1,
    )?;
    for tx in [
        plant.update_connections(),
        attacker.update_connections(),
        controller.update_connections(),
    ] {
        tx?;
    }
    // A subscriber of the scenario gets it (the history) at the publisher's next update.
    let offer_scenario = || {
        iceoryx2::port::update_connections::UpdateConnections::update_connections(&config_tx)
            .context("update_connections of the scenario")
    };
    offer_scenario()?;
    let (p_tx, a_tx, c_tx) = (
        BatchTx::new(plant, TELEMETRY_BATCH),
        BatchTx::new(attacker, TELEMETRY_BATCH),
        BatchTx::new(controller, TELEMETRY_BATCH),
    );
    let flush = || -> Result<()> {
        offer_scenario()?;
        p_tx.flush()?;
        a_tx.flush()?;
        c_tx.flush()
    };
    let started = Instant::now();
    for ((p, a), c) in steps.iter().zip(&rec.attacker).zip(&rec.controller) {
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
                flush()?;
                std::thread::sleep(due - Instant::now());
            }
        }
        if shutdown.requested() {
            bail!("termination requested at step {}", p.step);
        }
        p_tx.send(&plant_frame(p)?)?;
        a_tx.send(&attacker_frame(a)?)?;
        c_tx.send(&controller_frame(c)?)?;
    }
    if let Some(l) = last {
        p_tx.send(&plant_frame(l)?)?;
    }
    flush()?;
    // Samples stay readable while this publisher lives: let the subscribers take them (a
    // recorder leaves at the final frame), at most `LINGER`.
    let until = Instant::now() + LINGER;
    while p_tx.inner().subscribers() > 0 && Instant::now() < until && !shutdown.requested() {
        offer_scenario()?;
        std::thread::sleep(Duration::from_millis(5));
    }
    Ok(steps.len() as u64)
}

/// Longest a replay waits, after its last step, for its subscribers to take the frames.
const LINGER: Duration = Duration::from_secs(3);
