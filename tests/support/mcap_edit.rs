//! Crafting hostile recordings: a recording taken apart into its metadata and messages,
//! edited, and written again as a whole MCAP file (uncompressed chunks, every CRC valid), so
//! that what the readers' content checks see is the edit and not a CRC failure; and
//! [`fix_crcs`], which recomputes the CRCs of a file whose uncompressed chunks were changed
//! byte by byte.

use std::collections::BTreeMap;
use std::io::Cursor;

use mcap::records::{op, MessageHeader, Metadata, Record};

/// One message of a recording.
#[derive(Debug, Clone)]
pub struct Msg {
    /// Its topic.
    pub topic: String,
    /// Written on a second channel of the same topic (a duplicated channel).
    pub second_channel: bool,
    /// Its MCAP sequence number.
    pub sequence: u32,
    /// Its log time (ns).
    pub log_time: u64,
    /// Its JSON.
    pub json: serde_json::Value,
}

/// A recording taken apart.
#[derive(Debug, Clone, Default)]
pub struct Parts {
    /// Schema (name, data) of each topic with a channel, in file order.
    pub channels: Vec<(String, String, Vec<u8>)>,
    /// Topics that get a second channel.
    pub second_channels: Vec<String>,
    /// The metadata records, in file order.
    pub metadata: Vec<(String, BTreeMap<String, String>)>,
    /// The messages, in file order.
    pub messages: Vec<Msg>,
}

impl Parts {
    /// The parts of the MCAP file `bytes` (which must be a whole recording).
    pub fn of(bytes: &[u8]) -> Parts {
        let mut parts = Parts::default();
        for m in mcap::MessageStream::new(bytes).expect("an MCAP file") {
            let m = m.expect("a whole recording");
            let topic = m.channel.topic.clone();
            if !parts.channels.iter().any(|(t, _, _)| *t == topic) {
                let s = m.channel.schema.as_ref().expect("a schema");
                parts
                    .channels
                    .push((topic.clone(), s.name.clone(), s.data.to_vec()));
            }
            parts.messages.push(Msg {
                topic,
                second_channel: false,
                sequence: m.sequence,
                log_time: m.log_time,
                json: serde_json::from_slice(&m.data).expect("JSON"),
            });
        }
        for r in mcap::read::LinearReader::new(bytes).expect("an MCAP file") {
            if let Record::Metadata(m) = r.expect("a whole recording") {
                parts.metadata.push((m.name, m.metadata));
            }
        }
        parts
    }

    /// The metadata record `name` (created empty when missing).
    pub fn meta(&mut self, name: &str) -> &mut BTreeMap<String, String> {
        if !self.metadata.iter().any(|(n, _)| n == name) {
            self.metadata.push((name.to_string(), BTreeMap::new()));
        }
        let i = self.metadata.iter().position(|(n, _)| n == name).unwrap();
        &mut self.metadata[i].1
    }

    /// Every message on `topic`.
    pub fn on<'a>(&'a mut self, topic: &'a str) -> impl Iterator<Item = &'a mut Msg> + 'a {
        self.messages.iter_mut().filter(move |m| m.topic == topic)
    }

    /// Removes the channel of `topic` and its messages.
    pub fn drop_topic(&mut self, topic: &str) {
        self.channels.retain(|(t, _, _)| t != topic);
        self.messages.retain(|m| m.topic != topic);
    }

    /// Gives `topic` a second channel carrying a copy of each of its messages.
    pub fn double_topic(&mut self, topic: &str) {
        self.second_channels.push(topic.to_string());
        let copies: Vec<Msg> = self
            .messages
            .iter()
            .filter(|m| m.topic == topic)
            .map(|m| Msg {
                second_channel: true,
                ..m.clone()
            })
            .collect();
        self.messages.extend(copies);
    }

    /// Writes the parts as an MCAP file with uncompressed chunks and valid CRCs.
    pub fn write(&self) -> Vec<u8> {
        let opts = mcap::WriteOptions::new()
            .compression(None)
            .profile("")
            .chunk_size(Some(64 << 10));
        let mut w = opts.create(Cursor::new(Vec::new())).expect("a writer");
        let mut ids = BTreeMap::new();
        for (topic, name, data) in &self.channels {
            let schema = w.add_schema(name, "jsonschema", data).expect("a schema");
            let id = w
                .add_channel(schema, topic, "json", &BTreeMap::new())
                .expect("a channel");
            ids.insert((topic.clone(), false), id);
            if self.second_channels.contains(topic) {
                let mut meta = BTreeMap::new();
                meta.insert("second".to_string(), "1".to_string());
                let id = w
                    .add_channel(schema, topic, "json", &meta)
                    .expect("a channel");
                ids.insert((topic.clone(), true), id);
            }
        }
        let (summary, before): (Vec<_>, Vec<_>) = self
            .metadata
            .iter()
            .partition(|(name, _)| name == "cpsloop.summary");
        for (name, metadata) in before {
            write_meta(&mut w, name, metadata);
        }
        for m in &self.messages {
            let Some(&channel_id) = ids.get(&(m.topic.clone(), m.second_channel)) else {
                continue;
            };
            let header = MessageHeader {
                channel_id,
                sequence: m.sequence,
                log_time: m.log_time,
                publish_time: m.log_time,
            };
            let data = serde_json::to_vec(&m.json).expect("JSON");
            w.write_to_known_channel(&header, &data).expect("a message");
        }
        for (name, metadata) in summary {
            write_meta(&mut w, name, metadata);
        }
        w.finish().expect("finished");
        w.into_inner().into_inner()
    }
}

fn write_meta<W: std::io::Write + std::io::Seek>(
    w: &mut mcap::Writer<W>,
    name: &str,
    metadata: &BTreeMap<String, String>,
) {
    w.write_metadata(&Metadata {
        name: name.to_string(),
        metadata: metadata.clone(),
    })
    .expect("metadata");
}

fn le_u64(b: &[u8], at: usize) -> Option<u64> {
    Some(u64::from_le_bytes(b.get(at..at + 8)?.try_into().ok()?))
}

fn le_u32(b: &[u8], at: usize) -> Option<u32> {
    Some(u32::from_le_bytes(b.get(at..at + 4)?.try_into().ok()?))
}

/// Recomputes, in place, the CRC of every uncompressed chunk, of the data section and of the
/// summary section of `b`, as far as its records can be walked: a file changed inside its
/// chunks then passes the CRC checks and reaches the content checks.
pub fn fix_crcs(b: &mut [u8]) {
    let mut at = mcap::MAGIC.len();
    while let (Some(&opcode), Some(len)) = (b.get(at), le_u64(b, at + 1)) {
        let body = at + 9;
        let Some(end) = usize::try_from(len).ok().and_then(|l| body.checked_add(l)) else {
            return;
        };
        if end > b.len() {
            return;
        }
        match opcode {
            op::CHUNK => fix_chunk(&mut b[body..end]),
            op::DATA_END if end >= body + 4 => {
                let crc = crc32fast::hash(&b[..at]);
                b[body..body + 4].copy_from_slice(&crc.to_le_bytes());
            }
            op::FOOTER if end >= body + 20 => {
                let start = le_u64(b, body).and_then(|s| usize::try_from(s).ok());
                if let Some(start) = start.filter(|&s| s > 0 && s <= at) {
                    let crc = crc32fast::hash(&b[start..body + 16]);
                    b[body + 16..body + 20].copy_from_slice(&crc.to_le_bytes());
                }
                return;
            }
            _ => {}
        }
        at = end;
    }
}

/// A chunk body: start and end times, uncompressed size, CRC, compression, records length,
/// records. Only an uncompressed chunk's CRC is recomputed.
fn fix_chunk(c: &mut [u8]) {
    let Some(clen) = le_u32(c, 28).map(|l| l as usize) else {
        return;
    };
    if clen != 0 {
        return;
    }
    let records: usize = 32 + 8;
    if let Some(rlen) = le_u64(c, 32).and_then(|l| usize::try_from(l).ok()) {
        if let Some(r) = c.get(records..records.saturating_add(rlen)) {
            let crc = crc32fast::hash(r);
            c[24..28].copy_from_slice(&crc.to_le_bytes());
        }
    }
}
