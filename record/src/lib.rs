//! Recordings of a loop as MCAP files (`--record FILE.mcap` on `run` and `sim`), read back by
//! `report` and `replay`. One channel per loop channel (sensor/true, sensor/attacked, command,
//! actuator), rebuilt from the telemetry the launcher receives ([`messages`] says what it
//! carries of each frame), the three telemetry channels, the profiles in force with their
//! text, each step's latency; the resolved scenario, the build and the summary as metadata.
//! Messages are JSON with a JSON Schema each. The writing runs on a thread of the recording
//! process (the launcher, `sim`, `cpsloop record --loop`), or on a low-priority thread of a
//! role started with `--record FILE.mcap` ([`live`]), never on a role's step path.
#![warn(missing_docs)]

pub mod export;
pub mod info;
pub mod integrity;
pub mod latency_csv;
pub mod launched;
pub mod live;
pub mod mcap_out;
pub mod messages;
pub mod num;
pub mod profiles;
pub mod read;
pub mod replay;
pub mod replay_attacker;
pub mod replay_plant;
pub mod republish;
pub mod schema;
pub mod sink;
pub mod topics;

pub use read::{ReadError, Recording};
pub use sink::{Outputs, Written};
