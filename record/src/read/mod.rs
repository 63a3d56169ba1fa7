//! Reads a recording back: its metadata and the messages of every channel, decoded with the
//! `mcap` crate's reader. A file that is not MCAP, or is corrupt or truncated, is refused
//! with the file, what is wrong and how far it could be read.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use cpsloop_common::telemetry::{AttackRecord, ControllerRecord, PlantRecord, TrajectoryRow};
use cpsloop_common::MAX_ORDER;
use mcap::records::Record;
use serde::de::DeserializeOwned;

mod checks;
mod error;

pub use checks::{MAX_DT, MAX_STEPS};
pub use error::ReadError;

use super::messages::{
    ActuatorMsg, AttackerMsg, CommandMsg, ControllerMsg, LatencyMsg, PlantMsg, ProfileMsg,
    SensorMsg,
};
use super::num::array;
use super::topics;

/// A recording, decoded.
#[derive(Debug, Default)]
pub struct Recording {
    /// The file read.
    pub path: PathBuf,
    /// The `cpsloop.run` metadata record (mode, version, order n, …).
    pub run: BTreeMap<String, String>,
    /// `scenario.toml` (and `attack.toml`) of the run.
    pub scenario: BTreeMap<String, String>,
    /// `summary.json` of the run (absent in a partial recording).
    pub summary: Option<String>,
    /// Messages of sensor/true, in order.
    pub sensor_true: Vec<SensorMsg>,
    /// Messages of sensor/attacked, in order.
    pub sensor_attacked: Vec<SensorMsg>,
    /// Messages of command, in order.
    pub command: Vec<CommandMsg>,
    /// Messages of actuator, in order.
    pub actuator: Vec<ActuatorMsg>,
    /// The plant's telemetry, its final frame (flags & 1) included.
    pub plant: Vec<PlantMsg>,
    /// The attacker's telemetry.
    pub attacker: Vec<AttackerMsg>,
    /// The controller's telemetry.
    pub controller: Vec<ControllerMsg>,
    /// The profiles that came into force.
    pub profiles: Vec<ProfileMsg>,
    /// The latency of each step.
    pub latency: Vec<LatencyMsg>,
    /// Set when the file ended early and `partial` reading was asked for: why.
    pub truncated: Option<String>,
}

/// A partial read ends where the whole chunks end, without the closing magic bytes.
fn reading_options(partial: bool) -> enumset::EnumSet<mcap::read::Options> {
    if partial {
        mcap::read::Options::IgnoreEndMagic.into()
    } else {
        enumset::EnumSet::empty()
    }
}

fn decode<T: DeserializeOwned>(
    path: &Path,
    topic: &str,
    sequence: u32,
    data: &[u8],
) -> Result<T, ReadError> {
    serde_json::from_slice(data).map_err(|error| ReadError::Message {
        path: path.to_path_buf(),
        topic: topic.to_string(),
        sequence,
        error,
    })
}

impl Recording {
    /// Reads `path`; `partial`: a file that ends early (its writer killed) is read up to its
    /// last complete record instead of refused.
    pub fn read(path: &Path, partial: bool) -> Result<Self, ReadError> {
        let bytes = std::fs::read(path).map_err(|error| ReadError::Io {
            path: path.to_path_buf(),
            error,
        })?;
        if !bytes.starts_with(mcap::MAGIC) {
            return Err(ReadError::NotMcap {
                path: path.to_path_buf(),
            });
        }
        let mut rec = Recording {
            path: path.to_path_buf(),
            ..Default::default()
        };
        // Nothing is decoded from a file whose CRCs fail; a partial read decodes only the
        // whole chunks before the damage.
        let whole = match super::integrity::check(&bytes) {
            Ok(()) => &bytes[..],
            Err(damage) if partial => {
                rec.truncated = Some(damage.to_string());
                let end = usize::try_from(damage.whole_until).unwrap_or(bytes.len());
                &bytes[..end.min(bytes.len())]
            }
            Err(damage) => {
                return Err(ReadError::Damaged {
                    path: path.to_path_buf(),
                    damage,
                })
            }
        };
        let cut = rec.truncated.is_some();
        rec.read_messages(whole, cut)?;
        rec.read_metadata(whole, cut)?;
        if cut {
            rec.keep_whole_steps();
            if rec.attacker.is_empty() {
                return Err(ReadError::NothingWhole {
                    path: path.to_path_buf(),
                    why: rec.truncated.unwrap_or_default(),
                });
            }
        }
        if rec.run.is_empty() {
            return Err(ReadError::NoMetadata {
                path: path.to_path_buf(),
                name: topics::META_RUN,
            });
        }
        checks::check(&rec, cut)?;
        Ok(rec)
    }

    fn corrupt(&self, messages: u64, error: mcap::McapError) -> ReadError {
        ReadError::Corrupt {
            path: self.path.clone(),
            messages,
            error,
        }
    }

    fn read_messages(&mut self, bytes: &[u8], partial: bool) -> Result<(), ReadError> {
        let stream = mcap::MessageStream::new_with_options(bytes, reading_options(partial))
            .map_err(|e| self.corrupt(0, e))?;
        let mut channels: BTreeMap<String, u16> = BTreeMap::new();
        for (count, m) in (0u64..).zip(stream) {
            let m = match m {
                Ok(m) => m,
                // The cut end of a partial read: the whole chunks before it are read.
                Err(mcap::McapError::UnexpectedEof) if partial => break,
                Err(e) => return Err(self.corrupt(count, e)),
            };
            let topic = m.channel.topic.as_str();
            let id = *channels.entry(topic.to_string()).or_insert(m.channel.id);
            if id != m.channel.id && topics::ALL.contains(&topic) {
                return Err(ReadError::refused(
                    &self.path,
                    format!("the channels of topic {topic}"),
                    format!("ids {id} and {}", m.channel.id),
                    "one channel per topic",
                ));
            }
            let (p, s, d) = (self.path.clone(), m.sequence, &m.data[..]);
            match topic {
                topics::SENSOR_TRUE => self.sensor_true.push(decode(&p, topic, s, d)?),
                topics::SENSOR_ATTACKED => self.sensor_attacked.push(decode(&p, topic, s, d)?),
                topics::COMMAND => self.command.push(decode(&p, topic, s, d)?),
                topics::ACTUATOR => self.actuator.push(decode(&p, topic, s, d)?),
                topics::TELEMETRY_PLANT => self.plant.push(decode(&p, topic, s, d)?),
                topics::TELEMETRY_ATTACKER => self.attacker.push(decode(&p, topic, s, d)?),
                topics::TELEMETRY_CONTROLLER => self.controller.push(decode(&p, topic, s, d)?),
                topics::PROFILE => self.profiles.push(decode(&p, topic, s, d)?),
                topics::LATENCY => self.latency.push(decode(&p, topic, s, d)?),
                // Channels a later version may add are not this reader's.
                _ => {}
            }
        }
        Ok(())
    }

    fn read_metadata(&mut self, bytes: &[u8], partial: bool) -> Result<(), ReadError> {
        let reader = mcap::read::LinearReader::new_with_options(bytes, reading_options(partial))
            .map_err(|e| self.corrupt(0, e))?;
        for r in reader {
            let r = match r {
                Ok(r) => r,
                Err(mcap::McapError::UnexpectedEof) if partial => break,
                Err(e) => return Err(self.corrupt(0, e)),
            };
            if let Record::Metadata(m) = r {
                match m.name.as_str() {
                    topics::META_RUN => self.run = m.metadata,
                    topics::META_SCENARIO => self.scenario = m.metadata,
                    topics::META_SUMMARY => self.summary = m.metadata.get("summary.json").cloned(),
                    _ => {}
                }
            }
        }
        Ok(())
    }

    /// A partial read keeps the steps every role's telemetry reached, from step 0 on, and
    /// of the other channels the messages of those steps; `truncated` says how many.
    fn keep_whole_steps(&mut self) {
        let plant: Vec<u64> = self.plant_steps().map(|p| p.step).collect();
        let whole = plant
            .iter()
            .zip(&self.attacker)
            .zip(&self.controller)
            .take_while(|((p, a), c)| **p == a.step && **p == c.step)
            .count();
        let last = whole.checked_sub(1).map(|i| plant[i]);
        let keep = |step: u64| last.is_some_and(|l| step <= l);
        self.plant
            .retain(|p| keep(p.step) || p.flags & cpsloop_common::frames::TELEMETRY_LAST != 0);
        self.attacker.truncate(whole);
        self.controller.truncate(whole);
        self.sensor_true.retain(|m| keep(m.step));
        self.sensor_attacked.retain(|m| keep(m.step));
        self.command.retain(|m| keep(m.step));
        self.actuator.retain(|m| keep(m.step));
        self.latency.retain(|m| keep(m.step));
        self.profiles.retain(|m| keep(m.step));
        if let Some(why) = self.truncated.take() {
            self.truncated = Some(format!("{why}; {whole} whole steps kept"));
        }
    }

    /// The ranges of steps before `step` of which no plant telemetry was recorded (before a
    /// late recorder joined, or a gap of a realtime recording), first to last, inclusive.
    pub fn unrecorded_before(&self, step: u64) -> Vec<(u64, u64)> {
        let mut gaps = Vec::new();
        let mut next = 0;
        for p in self.plant_steps().take_while(|p| p.step < step) {
            if p.step > next {
                gaps.push((next, p.step - 1));
            }
            next = p.step + 1;
        }
        if step > next {
            gaps.push((next, step - 1));
        }
        gaps
    }

    /// The plant's telemetry of the steps (its final frame left out).
    pub fn plant_steps(&self) -> impl Iterator<Item = &PlantMsg> {
        self.plant
            .iter()
            .filter(|p| p.flags & cpsloop_common::frames::TELEMETRY_LAST == 0)
    }

    /// `mode` of the run (`lockstep` or `realtime`).
    pub fn mode(&self) -> &str {
        self.run.get("mode").map_or("lockstep", String::as_str)
    }

    /// The trajectory rows the recorded telemetry joins into (the rows of trajectory.csv).
    pub fn rows(&self) -> Result<Vec<TrajectoryRow>, ReadError> {
        let plant: Vec<_> = self.plant_steps().collect();
        if plant.len() != self.attacker.len() || plant.len() != self.controller.len() {
            return Err(ReadError::Inconsistent {
                path: self.path.clone(),
                what: format!(
                    "{} plant, {} attacker and {} controller telemetry messages: one of each \
                     per step expected",
                    plant.len(),
                    self.attacker.len(),
                    self.controller.len()
                ),
            });
        }
        let mut rows = Vec::with_capacity(plant.len());
        for ((p, a), c) in plant.iter().zip(&self.attacker).zip(&self.controller) {
            if p.step != a.step || p.step != c.step {
                return Err(ReadError::Inconsistent {
                    path: self.path.clone(),
                    what: format!(
                        "telemetry out of step: plant {}, attacker {}, controller {}",
                        p.step, a.step, c.step
                    ),
                });
            }
            rows.push(TrajectoryRow {
                plant: plant_record(p),
                attack: AttackRecord {
                    step: a.step,
                    x_attacked: array::<MAX_ORDER>(&a.x_attacked),
                    v: a.v.0,
                    rho_u: a.rho_u.0,
                    profile: a.profile,
                },
                controller: controller_record(c),
            });
        }
        Ok(rows)
    }

    /// The order n of the plant.
    pub fn order(&self) -> Option<usize> {
        self.run.get("n").and_then(|n| n.parse().ok())
    }
}

pub(crate) fn plant_record(p: &PlantMsg) -> PlantRecord {
    PlantRecord {
        step: p.step,
        t: p.t.0,
        mode: p.mode,
        n: p.n,
        x: array::<MAX_ORDER>(&p.x),
        u_s: p.u_s.0,
        d: p.d.0,
    }
}

pub(crate) fn controller_record(c: &ControllerMsg) -> ControllerRecord {
    ControllerRecord {
        step: c.step,
        nu: c.nu.0,
        v: c.v.0,
        event: u32::from(c.event),
        z: array::<MAX_ORDER>(&c.z),
        theta: array::<MAX_ORDER>(&c.theta),
        big_phi: array::<MAX_ORDER>(&c.big_phi),
        lambda: array::<MAX_ORDER>(&c.lambda),
        alpha_f: array::<MAX_ORDER>(&c.alpha_f),
        phi_hat: c.phi_hat.0,
        upsilon: c.upsilon.0,
        h1: c.h1.0,
    }
}
