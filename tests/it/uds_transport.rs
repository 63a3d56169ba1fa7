//! The Unix datagram transport carries the runner's loop like the in-memory queues do: the
//! same lockstep loop, polled in one thread over socket pairs instead of queues, gives the
//! same trajectory byte for byte.

use std::path::PathBuf;

use anyhow::Result;
use cpsloop_common::frames::{ActuatorFrame, CommandFrame, SensorFrame};
use cpsloop_common::telemetry::write_csv_row;
use cpsloop_runtime::load::ScenarioOpts;
use cpsloop_runtime::recorder::RowFn;
use cpsloop_runtime::runner::memory::{Hops, InProcess};
use cpsloop_runtime::transport::uds::{pair, UdsRx, UdsTx};
use cpsloop_runtime::Loaded;

/// The loop's hops as Unix datagram socket pairs.
struct SocketPairs;

impl Hops for SocketPairs {
    type SensorTx = UdsTx;
    type SensorRx = UdsRx<SensorFrame>;
    type CommandTx = UdsTx;
    type CommandRx = UdsRx<CommandFrame>;
    type ActuatorTx = UdsTx;
    type ActuatorRx = UdsRx<ActuatorFrame>;
    fn sensor(&mut self) -> Result<(UdsTx, UdsRx<SensorFrame>)> {
        pair("sensor")
    }
    fn command(&mut self) -> Result<(UdsTx, UdsRx<CommandFrame>)> {
        pair("command")
    }
    fn actuator(&mut self) -> Result<(UdsTx, UdsRx<ActuatorFrame>)> {
        pair("actuator")
    }
}

/// The loop's rows as CSV text.
fn trajectory<H: Hops>(loaded: &Loaded, hops: H) -> String {
    let n = loaded.scenario.plant.order;
    let mut csv = String::new();
    let mut lp = InProcess::over(
        loaded,
        RowFn(|row: &_| {
            write_csv_row(&mut csv, n, row);
            Ok(())
        }),
        hops,
    )
    .expect("building the loop");
    lp.run().expect("running the loop");
    drop(lp);
    csv
}

fn loaded(attack: Option<&str>, scenario: Option<&str>) -> Loaded {
    ScenarioOpts {
        attack: attack.map(str::to_string),
        scenario: scenario.map(|s| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join(s)),
        steps: Some(3000),
        ..ScenarioOpts::default()
    }
    .load()
    .expect("loading the scenario")
}

#[test]
fn lockstep_over_socket_pairs_equals_the_memory_transport() {
    for attack in ["paper", "random", "delay", "replay", "dos", "sign-flip"] {
        let l = loaded(Some(attack), None);
        let memory = trajectory(&l, cpsloop_runtime::runner::memory::Memory);
        let sockets = trajectory(&l, SocketPairs);
        assert_eq!(memory.lines().count(), 3000, "{attack}");
        assert!(
            memory == sockets,
            "attack {attack}: the trajectories differ"
        );
    }
    // The n = 3 example with its own attack.
    let l = loaded(None, Some("scenarios/order3.toml"));
    assert_eq!(
        trajectory(&l, cpsloop_runtime::runner::memory::Memory),
        trajectory(&l, SocketPairs)
    );
}
