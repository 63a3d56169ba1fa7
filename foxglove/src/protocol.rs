//! The Foxglove WebSocket protocol messages the live view speaks (subprotocol
//! `foxglove.websocket.v1`): server info, advertise and status as JSON text, message data as
//! binary frames; the client's subscribe and unsubscribe. Pure: text and bytes in and out.

use serde::Deserialize;
use serde_json::{json, Value};

use super::channels::Channel;

/// The WebSocket subprotocol a client must offer.
pub const SUBPROTOCOL: &str = "foxglove.websocket.v1";
/// Opcode of a binary message-data frame.
pub const OP_MESSAGE_DATA: u8 = 0x01;

/// Level of a status message.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Informational.
    Info = 0,
    /// A warning.
    Warning = 1,
    /// An error.
    Error = 2,
}

/// The `serverInfo` message (no optional capabilities: the server only publishes).
pub fn server_info(name: &str, session_id: &str) -> String {
    json!({
        "op": "serverInfo",
        "name": name,
        "capabilities": [],
        "sessionId": session_id,
    })
    .to_string()
}

/// The `advertise` message of `channels` (JSON messages, JSON Schemas).
pub fn advertise(channels: &[Channel]) -> String {
    let channels: Vec<Value> = channels
        .iter()
        .map(|c| {
            json!({
                "id": c.id,
                "topic": c.topic,
                "encoding": "json",
                "schemaName": c.schema_name,
                "schema": c.schema,
                "schemaEncoding": "jsonschema",
            })
        })
        .collect();
    json!({"op": "advertise", "channels": channels}).to_string()
}

/// A `status` message.
pub fn status(level: Level, message: &str) -> String {
    json!({"op": "status", "level": level as u8, "message": message}).to_string()
}

/// A message-data frame: opcode, subscription id (u32 LE), timestamp ns (u64 LE), payload.
pub fn message_data(subscription: u32, timestamp_ns: u64, payload: &[u8]) -> Vec<u8> {
    let mut out = Vec::with_capacity(13 + payload.len());
    out.push(OP_MESSAGE_DATA);
    out.extend_from_slice(&subscription.to_le_bytes());
    out.extend_from_slice(&timestamp_ns.to_le_bytes());
    out.extend_from_slice(payload);
    out
}

/// A message-data frame read back: (subscription id, timestamp ns, payload).
pub fn decode_message_data(frame: &[u8]) -> Option<(u32, u64, &[u8])> {
    let (&op, rest) = frame.split_first()?;
    if op != OP_MESSAGE_DATA || rest.len() < 12 {
        return None;
    }
    let sub = u32::from_le_bytes(rest[..4].try_into().ok()?);
    let ts = u64::from_le_bytes(rest[4..12].try_into().ok()?);
    Some((sub, ts, &rest[12..]))
}

/// One subscription a client asks for.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "camelCase")]
pub struct Subscribe {
    pub(crate) id: u32,
    pub(crate) channel_id: u32,
}

/// A request of a client this server understands.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum ClientOp {
    /// Subscribe to channels.
    Subscribe(Vec<Subscribe>),
    /// End subscriptions, by subscription id.
    Unsubscribe(Vec<u32>),
}

/// Why a client's text message was not understood.
#[derive(Debug, thiserror::Error, PartialEq, Eq)]
pub enum ProtocolError {
    /// The text is not a JSON object with an `op` field.
    #[error("not a JSON object with an `op` field: {0}")]
    NotAnOp(String),
    /// The `op` is not one this server understands.
    #[error("unsupported op `{0}` (this server only publishes: subscribe, unsubscribe)")]
    Unsupported(String),
    /// A known `op` whose fields are malformed.
    #[error("malformed `{op}`: {reason}")]
    Malformed {
        /// The `op`.
        op: String,
        /// What is wrong with it.
        reason: String,
    },
}

#[derive(Deserialize)]
struct SubscribeMsg {
    subscriptions: Vec<Subscribe>,
}

#[derive(Deserialize)]
#[serde(rename_all = "camelCase")]
struct UnsubscribeMsg {
    subscription_ids: Vec<u32>,
}

/// Parses a client's text message.
pub fn parse_client(text: &str) -> Result<ClientOp, ProtocolError> {
    let v: Value = serde_json::from_str(text).map_err(|e| ProtocolError::NotAnOp(e.to_string()))?;
    let op = v
        .get("op")
        .and_then(Value::as_str)
        .ok_or_else(|| ProtocolError::NotAnOp("no string field `op`".into()))?
        .to_string();
    let malformed = |e: serde_json::Error| ProtocolError::Malformed {
        op: op.clone(),
        reason: e.to_string(),
    };
    match op.as_str() {
        "subscribe" => serde_json::from_value::<SubscribeMsg>(v)
            .map(|m| ClientOp::Subscribe(m.subscriptions))
            .map_err(malformed),
        "unsubscribe" => serde_json::from_value::<UnsubscribeMsg>(v)
            .map(|m| ClientOp::Unsubscribe(m.subscription_ids))
            .map_err(malformed),
        _ => Err(ProtocolError::Unsupported(op)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_message_data_frame_is_opcode_subscription_timestamp_payload() {
        let f = message_data(0x0102_0304, 0x1122_3344_5566_7788, b"{}");
        assert_eq!(
            f,
            [1, 4, 3, 2, 1, 0x88, 0x77, 0x66, 0x55, 0x44, 0x33, 0x22, 0x11, b'{', b'}']
        );
        assert_eq!(
            decode_message_data(&f),
            Some((0x0102_0304, 0x1122_3344_5566_7788, &b"{}"[..]))
        );
        assert_eq!(decode_message_data(&f[..12]), None);
        assert_eq!(decode_message_data(&[2; 20]), None);
    }

    #[test]
    fn server_messages_carry_the_protocol_fields() {
        let ch = super::super::channels::all();
        let adv: Value = serde_json::from_str(&advertise(&ch)).unwrap();
        assert_eq!(adv["op"], "advertise");
        let first = &adv["channels"][0];
        assert_eq!(first["encoding"], "json");
        assert_eq!(first["schemaEncoding"], "jsonschema");
        assert!(first["schema"].as_str().unwrap().contains("\"properties\""));
        let s: Value = serde_json::from_str(&status(Level::Error, "no")).unwrap();
        assert_eq!(
            (s["op"].as_str(), s["level"].as_u64()),
            (Some("status"), Some(2))
        );
        let i: Value = serde_json::from_str(&server_info("cpsloop", "1")).unwrap();
        assert_eq!(i["capabilities"], json!([]));
    }

    #[test]
    fn client_requests_parse_and_anything_else_is_an_error() {
        assert_eq!(
            parse_client(r#"{"op":"subscribe","subscriptions":[{"id":7,"channelId":2}]}"#),
            Ok(ClientOp::Subscribe(vec![Subscribe {
                id: 7,
                channel_id: 2
            }]))
        );
        assert_eq!(
            parse_client(r#"{"op":"unsubscribe","subscriptionIds":[7]}"#),
            Ok(ClientOp::Unsubscribe(vec![7]))
        );
        assert!(matches!(
            parse_client("garbage"),
            Err(ProtocolError::NotAnOp(_))
        ));
        assert!(matches!(parse_client("{}"), Err(ProtocolError::NotAnOp(_))));
        assert!(matches!(
            parse_client(r#"{"op":"getParameters"}"#),
            Err(ProtocolError::Unsupported(_))
        ));
        assert!(matches!(
            parse_client(r#"{"op":"subscribe","subscriptions":[{"id":-1}]}"#),
            Err(ProtocolError::Malformed { .. })
        ));
    }
}
