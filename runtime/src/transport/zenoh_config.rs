//! The Zenoh session's configuration from the transport options (`--zenoh-config`,
//! `--zenoh-connect`, `--zenoh-listen`; docs/zenoh.md).

use super::opts::{zenoh_why, TransportOptError, TransportOpts};

/// How a session retries a connect endpoint that does not answer yet (ms).
const CONNECT_RETRY: &str =
    "{ period_init_ms: 100, period_max_ms: 1000, period_increase_factor: 2 }";

impl TransportOpts {
    /// The Zenoh configuration: the file's (or Zenoh's defaults in peer mode without
    /// multicast scouting, without listening, with the low-latency transport and QoS off and
    /// a quick connect retry), with the endpoints of the command line.
    pub fn zenoh_config(&self) -> Result<zenoh::Config, TransportOptError> {
        let mut c = match &self.config {
            Some(p) => zenoh::Config::from_file(p).map_err(|e| TransportOptError::ConfigFile {
                path: p.display().to_string(),
                why: zenoh_why(&e),
            })?,
            None => {
                let mut c = zenoh::Config::default();
                insert(&mut c, "scouting/multicast/enabled", "false")?;
                insert(&mut c, "listen/endpoints", "[]")?;
                // A frame is written to the socket by the sending thread, not handed to
                // Zenoh's TX thread (docs/PERFORMANCE.md "Zenoh"); it needs QoS off.
                insert(&mut c, "transport/unicast/lowlatency", "true")?;
                insert(&mut c, "transport/unicast/qos/enabled", "false")?;
                // A role that starts before the attacker listens retries within 0.1 s,
                // not Zenoh's 1 s and then 2 s (a realtime plant runs on meanwhile).
                insert(&mut c, "connect/retry", CONNECT_RETRY)?;
                c
            }
        };
        if !self.listen.is_empty() {
            insert(&mut c, "listen/endpoints", &json_list(&self.listen))?;
        }
        if !self.connect.is_empty() {
            insert(&mut c, "connect/endpoints", &json_list(&self.connect))?;
        }
        Ok(c)
    }
}

fn json_list(items: &[String]) -> String {
    serde_json::to_string(items).unwrap_or_else(|_| "[]".into())
}

fn insert(c: &mut zenoh::Config, key: &'static str, json5: &str) -> Result<(), TransportOptError> {
    c.insert_json5(key, json5)
        .map_err(|e| TransportOptError::ConfigKey {
            key,
            why: zenoh_why(&e),
        })
}
