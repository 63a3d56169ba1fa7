//! The recording path beside the trajectory writer: the recorder's [`Tap`] copies each joined
//! step into a batch and hands batches to a writer thread, which builds the messages, writes
//! the MCAP file and `latency.csv`. Nothing of it runs in a role, and the thread draining the
//! telemetry only copies frames.

use std::path::PathBuf;
use std::sync::mpsc::{sync_channel, Receiver, SyncSender};
use std::thread::JoinHandle;

use anyhow::{anyhow, bail, Context, Result};
use cpsloop_common::frames::{AttackerTelemetry, ControllerTelemetry, PlantTelemetry};
use cpsloop_runtime::tap::Tap;

use super::info::RunInfo;
use super::latency_csv::LatencyCsv;
use super::mcap_out::McapOut;
use super::messages::{plant_msg, step_messages, ProfileMsg};
use super::num::Num;
use super::topics;

/// Steps copied before a batch goes to the writer thread (≈ 3.5 MB).
const BATCH_STEPS: usize = 4096;
/// Batches queued for the writer thread before the tap waits for it.
const QUEUED_BATCHES: usize = 4;

type Parts = (PlantTelemetry, AttackerTelemetry, ControllerTelemetry);

/// A metadata record: its name and its fields.
pub type Meta = (&'static str, std::collections::BTreeMap<String, String>);

enum Msg {
    Steps(Vec<Parts>),
    Last(PlantTelemetry),
    /// The run ended: its `summary.json` text and further metadata, then finish the files.
    Finish(Option<String>, Vec<Meta>),
}

/// What to write.
pub struct Outputs {
    /// The MCAP file to write (None: none).
    pub mcap: Option<PathBuf>,
    /// The `latency.csv` to write (None: none).
    pub latency_csv: Option<PathBuf>,
    /// Nice value of the writer thread (`run --recorder-nice`; see
    /// `cpsloop_runtime::priority`).
    pub writer_nice: i32,
}

/// What a finished recording wrote.
#[derive(Debug, Clone)]
pub struct Written {
    /// The MCAP file written and its size in bytes.
    pub mcap: Option<(PathBuf, u64)>,
    /// Messages written into it.
    pub messages: u64,
    /// The `latency.csv` written.
    pub latency_csv: Option<PathBuf>,
}

/// The writer thread and the sending side the taps share.
pub struct Recording {
    tx: Option<SyncSender<Msg>>,
    thread: Option<JoinHandle<Result<Written>>>,
}

/// The recorder's tap: copies steps into batches for the writer thread.
struct BatchTap {
    tx: SyncSender<Msg>,
    batch: Vec<Parts>,
}

impl BatchTap {
    fn flush(&mut self) {
        if !self.batch.is_empty() {
            let batch = std::mem::replace(&mut self.batch, Vec::with_capacity(BATCH_STEPS));
            // A writer that stopped reports its error when the recording is finished.
            let _ = self.tx.send(Msg::Steps(batch));
        }
    }
}

impl Tap for BatchTap {
    fn step(&mut self, p: &PlantTelemetry, a: &AttackerTelemetry, c: &ControllerTelemetry) {
        self.batch.push((*p, *a, *c));
        if self.batch.len() >= BATCH_STEPS {
            self.flush();
        }
    }

    fn last(&mut self, p: &PlantTelemetry) {
        self.flush();
        let _ = self.tx.send(Msg::Last(*p));
    }
}

impl Drop for BatchTap {
    fn drop(&mut self) {
        self.flush();
    }
}

impl Recording {
    /// Opens the outputs and starts the writer thread; returns it and the tap to give the
    /// recorder. Fails before the loop starts when an output cannot be created.
    pub fn start(outputs: Outputs, info: RunInfo) -> Result<(Self, Box<dyn Tap>)> {
        let mut w = Writing {
            mcap: outputs.mcap.as_deref().map(McapOut::create).transpose()?,
            latency: outputs
                .latency_csv
                .as_deref()
                .map(LatencyCsv::create)
                .transpose()?,
            latency_path: outputs.latency_csv.clone(),
            info,
            profile: None,
        };
        w.begin()?;
        let (tx, rx) = sync_channel(QUEUED_BATCHES);
        let nice = outputs.writer_nice;
        let thread = std::thread::Builder::new()
            .name("recording-writer".into())
            .spawn(move || {
                cpsloop_runtime::priority::lower_this_thread(nice, "recording-writer");
                w.run(rx)
            })
            .context("starting the recording writer thread")?;
        let tap = BatchTap {
            tx: tx.clone(),
            batch: Vec::with_capacity(BATCH_STEPS),
        };
        Ok((
            Self {
                tx: Some(tx),
                thread: Some(thread),
            },
            Box::new(tap),
        ))
    }

    /// Writes the summary, finishes the files (renamed into place) and says what was written.
    /// Call after the recorder (and so its tap) was dropped, which sends its last steps.
    pub fn finish(self, summary_json: Option<String>) -> Result<Written> {
        self.finish_with(summary_json, Vec::new())
    }

    /// [`Self::finish`] with further metadata records (a recorder's `cpsloop.recorder`).
    pub fn finish_with(mut self, summary_json: Option<String>, meta: Vec<Meta>) -> Result<Written> {
        if let Some(tx) = self.tx.take() {
            let _ = tx.send(Msg::Finish(summary_json, meta));
        }
        self.join()
    }

    fn join(&mut self) -> Result<Written> {
        self.tx = None;
        let thread = self
            .thread
            .take()
            .ok_or_else(|| anyhow!("the recording writer was already joined"))?;
        thread
            .join()
            .map_err(|_| anyhow!("the recording writer thread panicked"))?
    }
}

impl Drop for Recording {
    fn drop(&mut self) {
        // Not finished: the thread sees the channel close and removes its temporaries.
        if self.thread.is_some() {
            let _ = self.join();
        }
    }
}

/// The writer thread's state.
struct Writing {
    mcap: Option<McapOut>,
    latency: Option<LatencyCsv>,
    latency_path: Option<PathBuf>,
    info: RunInfo,
    /// The profile index in force at the last step written.
    profile: Option<u32>,
}

/// Loop time t (s) as MCAP log time (ns); the live view stamps its messages the same way.
pub fn log_ns(t: f64) -> u64 {
    if t.is_finite() && t > 0.0 {
        (t * 1e9).round() as u64
    } else {
        0
    }
}

impl Writing {
    fn begin(&mut self) -> Result<()> {
        let (run, scenario) = (self.info.run.clone(), self.info.scenario.clone());
        if let Some(m) = self.mcap.as_mut() {
            m.metadata(topics::META_RUN, run)?;
            m.metadata(topics::META_SCENARIO, scenario)?;
        }
        Ok(())
    }

    fn run(mut self, rx: Receiver<Msg>) -> Result<Written> {
        for msg in rx {
            match msg {
                Msg::Steps(steps) => {
                    for (p, a, c) in &steps {
                        self.step(p, a, c)?;
                    }
                }
                Msg::Last(p) => {
                    if let Some(m) = self.mcap.as_mut() {
                        let t = log_ns(p.record.t);
                        m.write(topics::TELEMETRY_PLANT, t, t, &plant_msg(&p))?;
                    }
                }
                Msg::Finish(summary, meta) => return self.finish(summary, meta),
            }
        }
        bail!("the recording was abandoned before the run ended")
    }

    fn step(
        &mut self,
        p: &PlantTelemetry,
        a: &AttackerTelemetry,
        c: &ControllerTelemetry,
    ) -> Result<()> {
        let lockstep = self.info.mode == "lockstep";
        let m = step_messages(p, a, c, &self.info.clock, lockstep);
        if let Some(csv) = self.latency.as_mut() {
            csv.write(&m.latency)?;
        }
        let Some(out) = self.mcap.as_mut() else {
            return Ok(());
        };
        let t = log_ns(p.record.t);
        let clock = &self.info.clock;
        let at = |send: u64| clock.wall_ns(send).unwrap_or(t);
        let s = &p.stamps;
        if self.profile != Some(a.record.profile) {
            self.profile = Some(a.record.profile);
            let profile = ProfileMsg {
                step: p.record.step,
                t: Num(p.record.t),
                index: a.record.profile,
                name: m.attacker.profile_name.clone(),
                sender: m.attacker.sender.clone(),
                text: self.info.profiles.text(a.record.profile),
            };
            if profile.text.is_none() {
                tracing::warn!(
                    index = profile.index,
                    "the text of profile `{}` was not found; recorded without it",
                    profile.name
                );
            }
            out.write(topics::PROFILE, t, t, &profile)?;
        }
        out.write(topics::SENSOR_TRUE, t, at(s.plant_send), &m.sensor_true)?;
        out.write(
            topics::SENSOR_ATTACKED,
            t,
            at(s.attacker_sensor),
            &m.sensor_attacked,
        )?;
        if let Some(cmd) = &m.command {
            out.write(topics::COMMAND, t, at(s.controller_send), cmd)?;
        }
        for a in &m.actuator {
            let sent = a.send.map_or(t, |s| clock.wall_ns(s.mono_ns).unwrap_or(t));
            out.write(topics::ACTUATOR, t, sent, a)?;
        }
        out.write(topics::TELEMETRY_PLANT, t, t, &m.plant)?;
        out.write(topics::TELEMETRY_ATTACKER, t, t, &m.attacker)?;
        out.write(topics::TELEMETRY_CONTROLLER, t, t, &m.controller)?;
        out.write(topics::LATENCY, t, t, &m.latency)?;
        Ok(())
    }

    fn finish(mut self, summary: Option<String>, meta: Vec<Meta>) -> Result<Written> {
        let mut written = Written {
            mcap: None,
            messages: 0,
            latency_csv: None,
        };
        if let Some(csv) = self.latency.take() {
            csv.finish()?;
            written.latency_csv = self.latency_path.clone();
        }
        if let Some(mut m) = self.mcap.take() {
            if let Some(s) = summary {
                let mut meta = std::collections::BTreeMap::new();
                meta.insert("summary.json".to_string(), s);
                m.metadata(topics::META_SUMMARY, meta)?;
            }
            for (name, fields) in meta {
                m.metadata(name, fields)?;
            }
            written.messages = m.messages;
            let path = m.path().to_path_buf();
            let size = m.finish()?;
            written.mcap = Some((path, size));
        }
        if let Some(id) = &self.info.loop_id {
            tracing::debug!(
                loop_id = id,
                command = self.info.command,
                "recording finished"
            );
        }
        Ok(written)
    }
}
