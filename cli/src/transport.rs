//! The transport options of `cpsloop run` and of every role (README "Beyond one machine").

use std::path::PathBuf;

use clap::Args;
use cpsloop_common::naming::Channel;
use cpsloop_runtime::transport::link_fault::{parse_link_fault, LinkFault};
use cpsloop_runtime::transport::opts::{
    parse_data_channel, parse_endpoint, TransportKind, TransportOptError, TransportOpts,
};

crate::mirror_enum!(TransportArg => TransportKind { Iceoryx2, Zenoh });

/// Which transport carries the data channels, and the Zenoh session's options.
#[derive(Debug, Clone, Args)]
pub struct TransportArgs {
    /// Transport of the data channels (telemetry to the launcher stays on iceoryx2).
    #[arg(long, value_enum, default_value = "iceoryx2")]
    pub transport: TransportArg,
    /// With --transport iceoryx2: these data channels go over Zenoh instead (comma list of
    /// sensor/true, sensor/attacked, command, actuator).
    #[arg(long, value_name = "CHANNELS", value_delimiter = ',', value_parser = channel)]
    pub zenoh_channels: Vec<Channel>,
    /// A Zenoh endpoint to connect to (repeatable), e.g. tcp/192.0.2.10:7447.
    #[arg(long, value_name = "ENDPOINT", value_parser = connect)]
    pub zenoh_connect: Vec<String>,
    /// A Zenoh endpoint to listen on (repeatable; `run`: the attacker's), e.g. tcp/0.0.0.0:7447.
    #[arg(long, value_name = "ENDPOINT", value_parser = listen)]
    pub zenoh_listen: Vec<String>,
    /// Zenoh's own JSON5 configuration (mode, scouting, access control, TLS); the endpoint
    /// options above replace its connect/listen endpoints.
    #[arg(long, value_name = "FILE")]
    pub zenoh_config: Option<PathBuf>,
    /// Loss and delay injected where a Zenoh channel is sent (repeatable), e.g.
    /// command:loss=0.01,delay=5ms[,seed=N] or all:loss=0.01; loss needs --mode realtime.
    /// It emulates netem per frame: a dropped frame is gone (over TCP a lost packet would be
    /// retransmitted and arrive late).
    #[arg(long, value_name = "CHANNEL:FAULT", value_parser = link_fault)]
    pub link_fault: Vec<FaultArg>,
    /// The key of the network channels' frame tags: a file made by `cpsloop keygen PATH`
    /// (mode 0600). Needed by a role started by hand; a role `run` starts uses its run token.
    #[arg(long, value_name = "PATH")]
    pub key_file: Option<PathBuf>,
}

/// One `--link-fault`: the fault of each channel it names.
#[derive(Debug, Clone)]
pub struct FaultArg(Vec<(Channel, LinkFault)>);

fn link_fault(s: &str) -> Result<FaultArg, String> {
    once_each_key(s).map_err(|e| e.to_string())?;
    parse_link_fault(s).map(FaultArg).map_err(|e| e.to_string())
}

/// Fails when `--link-fault CHANNEL:K=V,…` gives a key twice (`loss=0.1,loss=0.2`: which
/// one was meant is not for the parser to guess).
fn once_each_key(s: &str) -> Result<(), TransportOptError> {
    let spec = s.split_once(':').map_or("", |(_, spec)| spec);
    let keys: Vec<&str> = spec
        .split(',')
        .filter_map(|item| item.split_once('=').map(|(k, _)| k))
        .collect();
    match keys
        .iter()
        .enumerate()
        .find(|(i, k)| keys[..*i].contains(k))
    {
        Some((_, key)) => Err(TransportOptError::Value {
            option: "--link-fault",
            value: s.into(),
            allowed: format!("{key} given twice: each of loss, delay, seed at most once"),
        }),
        None => Ok(()),
    }
}

fn channel(s: &str) -> Result<Channel, String> {
    parse_data_channel(s).map_err(|e| e.to_string())
}

fn connect(s: &str) -> Result<String, String> {
    parse_endpoint("--zenoh-connect", s).map_err(|e| e.to_string())
}

fn listen(s: &str) -> Result<String, String> {
    parse_endpoint("--zenoh-listen", s).map_err(|e| e.to_string())
}

impl From<TransportArgs> for TransportOpts {
    fn from(a: TransportArgs) -> Self {
        Self {
            kind: a.transport.into(),
            zenoh_channels: a.zenoh_channels,
            connect: a.zenoh_connect,
            listen: a.zenoh_listen,
            config: a.zenoh_config,
            faults: a.link_fault.into_iter().flat_map(|f| f.0).collect(),
            key_file: a.key_file,
        }
    }
}
