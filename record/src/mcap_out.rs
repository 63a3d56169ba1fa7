//! Writes a recording's messages into an MCAP file (a temporary renamed into place when the
//! run ended; a killed recorder leaves a temporary readable up to its last complete chunk).

use std::collections::BTreeMap;
use std::fs::File;
use std::io::BufWriter;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use mcap::records::{MessageHeader, Metadata};
use mcap::{WriteOptions, Writer};
use serde::Serialize;

use super::topics;

/// An MCAP file being written.
pub struct McapOut {
    path: PathBuf,
    tmp: PathBuf,
    writer: Option<Writer<BufWriter<File>>>,
    /// Channel id and next sequence number per topic, in [`topics::ALL`] order.
    channels: Vec<(u16, u32)>,
    json: Vec<u8>,
    pub(crate) messages: u64,
}

/// The chunks' zstd level. On a 40000-step lockstep run (320002 messages, 87 MB of JSON) the
/// default level 3 gives 21.1 MB, 6 gives 20.3 MB, 8 to 12 give 19.9 MB; about 8 MB of any of
/// them is the per-message record headers and message indexes, which do not compress. Level 9
/// costs the writer thread about three times the CPU time of level 3 (docs/PERFORMANCE.md).
pub const ZSTD_LEVEL: u32 = 9;

impl McapOut {
    /// Creates the temporary of `path` and the channels of every topic.
    pub fn create(path: &Path) -> Result<Self> {
        let tmp = cpsloop_runtime::output::temporary_for(path);
        let file = File::create(&tmp).with_context(|| format!("creating {}", tmp.display()))?;
        let opts = WriteOptions::new()
            .profile("")
            .library(format!("cpsloop {}", super::info::VERSION))
            // The loop's two cores are the roles': compress on the writer thread only.
            .compression_threads(0)
            .compression_level(ZSTD_LEVEL);
        let mut writer = opts
            .create(BufWriter::with_capacity(1 << 20, file))
            .with_context(|| format!("starting the MCAP file {}", tmp.display()))?;
        let mut channels = Vec::new();
        for topic in topics::ALL {
            let (name, schema) = super::schema::of(topic);
            let data = serde_json::to_vec(&schema).context("serialising a JSON schema")?;
            let schema_id = writer.add_schema(name, "jsonschema", &data)?;
            let id = writer.add_channel(schema_id, topic, "json", &BTreeMap::new())?;
            channels.push((id, 0));
        }
        Ok(Self {
            path: path.to_path_buf(),
            tmp,
            writer: Some(writer),
            channels,
            json: Vec::with_capacity(4096),
            messages: 0,
        })
    }

    /// The final name of the file.
    pub fn path(&self) -> &Path {
        &self.path
    }

    fn writer(&mut self) -> Result<&mut Writer<BufWriter<File>>> {
        self.writer
            .as_mut()
            .ok_or_else(|| anyhow::anyhow!("the recording {} is finished", self.path.display()))
    }

    /// Writes `msg` on `topic` at loop time `log_ns`, published at `publish_ns`.
    pub fn write(
        &mut self,
        topic: &str,
        log_ns: u64,
        publish_ns: u64,
        msg: &impl Serialize,
    ) -> Result<()> {
        let i = topics::ALL
            .iter()
            .position(|t| *t == topic)
            .with_context(|| format!("no channel {topic} in a recording"))?;
        let mut json = std::mem::take(&mut self.json);
        json.clear();
        serde_json::to_writer(&mut json, msg).context("serialising a message")?;
        let (channel_id, sequence) = self.channels[i];
        self.channels[i].1 = sequence.wrapping_add(1);
        let header = MessageHeader {
            channel_id,
            sequence,
            log_time: log_ns,
            publish_time: publish_ns,
        };
        let r = self
            .writer()?
            .write_to_known_channel(&header, &json)
            .with_context(|| format!("writing {}", self.tmp.display()));
        self.json = json;
        self.messages += 1;
        r
    }

    pub(crate) fn metadata(
        &mut self,
        name: &str,
        metadata: BTreeMap<String, String>,
    ) -> Result<()> {
        let m = Metadata {
            name: name.into(),
            metadata,
        };
        self.writer()?
            .write_metadata(&m)
            .with_context(|| format!("writing metadata {name}"))
    }

    /// Writes the summary section and renames the file into place; returns its size.
    pub fn finish(mut self) -> Result<u64> {
        let mut writer = self
            .writer
            .take()
            .with_context(|| format!("the recording {} is finished", self.path.display()))?;
        writer
            .finish()
            .with_context(|| format!("finishing {}", self.tmp.display()))?;
        let file = writer
            .into_inner()
            .into_inner()
            .map_err(|e| e.into_error())
            .with_context(|| format!("flushing {}", self.tmp.display()))?;
        cpsloop_runtime::output::sync_file(&file)
            .with_context(|| format!("syncing {}", self.tmp.display()))?;
        let size = file.metadata().map(|m| m.len()).unwrap_or(0);
        cpsloop_runtime::output::rename_into_place(&self.tmp, &self.path)?;
        Ok(size)
    }
}

impl Drop for McapOut {
    fn drop(&mut self) {
        // Not finished (an error, an abandoned run): no half file under the final name. The
        // temporary goes too; `cpsloop clean` removes one a killed process left.
        if let Some(w) = self.writer.take() {
            drop(w);
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}
