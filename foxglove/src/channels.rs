//! The channels the live view advertises: every topic of a recording, with its schema
//! (`cpsloop::record::topics`, `cpsloop::record::schema`), so a layout works on both.

use cpsloop_record::{schema, topics};

/// One advertised channel.
#[derive(Debug, Clone, PartialEq)]
pub struct Channel {
    pub(crate) id: u32,
    pub(crate) topic: &'static str,
    pub(crate) schema_name: &'static str,
    /// The JSON Schema, as text.
    pub(crate) schema: String,
}

/// The channel id of `topic` (1-based, in `topics::ALL` order; None for another topic).
pub fn id_of(topic: &str) -> Option<u32> {
    topics::ALL
        .iter()
        .position(|t| *t == topic)
        .and_then(|i| u32::try_from(i + 1).ok())
}

/// Every channel of a recording.
pub fn all() -> Vec<Channel> {
    topics::ALL
        .iter()
        .zip(1u32..)
        .map(|(topic, id)| {
            let (schema_name, schema) = schema::of(topic);
            Channel {
                id,
                topic,
                schema_name,
                schema: schema.to_string(),
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_recording_topic_has_a_channel_with_its_schema() {
        let all = all();
        assert_eq!(all.len(), topics::ALL.len());
        for c in &all {
            assert_eq!(id_of(c.topic), Some(c.id));
            let (name, s) = schema::of(c.topic);
            assert_eq!(c.schema_name, name);
            assert_eq!(
                serde_json::from_str::<serde_json::Value>(&c.schema).unwrap(),
                s
            );
        }
        assert_eq!(id_of("/nope"), None);
    }
}
