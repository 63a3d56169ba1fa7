//! cpsloop-cli: the command-line options that the `cpsloop` command and the role binaries
//! (`cpsloop-plant`, `cpsloop-attacker`, `cpsloop-controller`) share, as clap definitions, each
//! converted into the runtime's plain option type ([`ScenarioOpts`],
//! [`RunArgs`](cpsloop_runtime::launcher::RunArgs),
//! [`RoleArgs`](cpsloop_runtime::proc::RoleArgs)), and the role binaries' `main`. The runtime crate knows no clap: embedding
//! the loop builds the plain types directly.
#![warn(missing_docs)]

mod input;
mod options;
mod role;
mod role_record;
mod run;
mod transport;

use std::path::PathBuf;

use clap::Args;
use cpsloop_common::scenario::{ControllerKind, EtmKind, GainMatchRule};
use toml::Value;

use cpsloop_runtime::ipc::WaitStrategy;
use cpsloop_runtime::load::{parse_set, ScenarioOpts};
use cpsloop_runtime::Mode;

pub use input::{parse_attack, parse_scenario_path, parse_seconds, read_input, MAX_INPUT_BYTES};
pub use options::{parse_mcap_path, RealtimeArgs, RecordArgs, TelemetryBatchArg, TrajectoryArgs};
pub use role::{init_logging, role_binary_main, role_main, RoleCli, BUILD_ID_FLAG};
pub use run::RunCli;
pub use transport::TransportArgs;

/// A clap value enum mirroring a library enum of the same variant names, and its conversion.
#[macro_export]
macro_rules! mirror_enum {
    ($(#[$meta:meta])* $name:ident => $lib:ty { $($(#[$vmeta:meta])* $variant:ident),+ $(,)? }) => {
        $(#[$meta])*
        #[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
        pub enum $name {
            // clap makes a variant's doc comment the help of its value: a variant without one
            // (documented by the library variant it mirrors) keeps `--help` listing the values
            // on one line.
            $($(#[$vmeta])* #[allow(missing_docs)] $variant),+
        }

        impl From<$name> for $lib {
            fn from(a: $name) -> Self {
                match a {
                    $($name::$variant => <$lib>::$variant),+
                }
            }
        }
    };
}

mirror_enum!(
    /// `--etm`: the event-trigger strategy, one value per [`EtmKind`] (`switching`, the paper's
    /// (73), `relative`, `fixed`, `time`, `time-regime`).
    EtmArg => EtmKind { Switching, Relative, Fixed, Time, TimeRegime }
);

mirror_enum!(
    /// `--controller`: which controller runs, one value per [`ControllerKind`].
    ControllerArg => ControllerKind {
    /// The paper's resilient scheme.
    #[value(alias = "resilient")]
    Paper,
    /// The non-resilient baseline, its gains matched to the resilient loop's.
    Baseline,
    /// The non-resilient baseline with its own searched parameter set.
    BaselineTuned,
    /// Beyond the paper: the resilient scheme with a step-n law that keeps the sign of N(Φ_n).
    Signed,
    }
);

mirror_enum!(
    /// `--gain-match`: which x(0) the gain-matched baseline's reference run starts from, one
    /// value per [`GainMatchRule`].
    GainMatchArg => GainMatchRule {
    /// The scenario's nominal x(0): one baseline (fixed c^b) for every start of an ensemble.
    Nominal,
    /// Each run's own x(0): c^b matched again for every start.
    PerStart,
    }
);

mirror_enum!(
    /// `--mode`: lockstep (one frame per channel and step, reproducible) or realtime (each role
    /// on its own clock), one value per [`Mode`].
    ModeArg => Mode { Lockstep, Realtime }
);

mirror_enum!(
    /// `--wait`: how a role waits for its next frame, one value per [`WaitStrategy`].
    WaitArg => WaitStrategy { Event, Spin, Hybrid }
);

/// Options that choose and override the scenario (shared by `sim`, `run` and the roles).
#[derive(Debug, Clone, Default, Args)]
pub struct ScenarioArgs {
    /// Scenario file (TOML, at most 1 MiB) merged over the built-in paper example.
    #[arg(long, value_name = "FILE", value_parser = parse_scenario_path)]
    pub scenario: Option<PathBuf>,
    /// Controller preset: paper (section IV verbatim), paper-free (every printed number kept,
    /// the unprinted ones searched) or tuned (anything but Φ(0) = 0 searched).
    #[arg(long, value_name = "paper|paper-free|tuned")]
    pub preset: Option<String>,
    /// Attack profile: a built-in name (see `cpsloop attack list`) or a profile file.
    #[arg(long, value_name = "NAME|FILE", value_parser = parse_attack)]
    pub attack: Option<String>,
    /// Event-trigger strategy.
    #[arg(long, value_enum)]
    pub etm: Option<EtmArg>,
    /// The resilient scheme (paper), the gain-matched baseline, the searched baseline, or the
    /// sign-keeping extension beyond the paper (signed).
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
    /// The gain-matched baseline's matching rule (default nominal: the scenario's x(0)).
    #[arg(long, value_enum)]
    pub gain_match: Option<GainMatchArg>,
    /// Number of sample steps.
    #[arg(long)]
    pub steps: Option<u64>,
    /// Sample period in seconds.
    #[arg(long)]
    pub dt: Option<f64>,
    /// Seed of every random choice (random switching, random attacks).
    #[arg(long)]
    pub seed: Option<u64>,
    /// Override any scenario key with a TOML value, e.g. `--set controller.params.c=[2,5]`
    /// or `--set plant.x0=[1,-1]` (repeatable; applied after the other options).
    #[arg(long = "set", value_name = "KEY=VALUE", value_parser = parse_set)]
    pub set: Vec<(String, Value)>,
}

impl From<ScenarioArgs> for ScenarioOpts {
    fn from(a: ScenarioArgs) -> Self {
        Self {
            scenario: a.scenario,
            preset: a.preset,
            attack: a.attack,
            etm: a.etm.map(Into::into),
            controller: a.controller.map(Into::into),
            steps: a.steps,
            dt: a.dt,
            seed: a.seed,
            set: a.set,
        }
        .with_gain_match(a.gain_match.map(Into::into))
    }
}

impl ScenarioArgs {
    /// The library's options of these arguments.
    pub fn opts(&self) -> ScenarioOpts {
        self.clone().into()
    }
}

#[cfg(test)]
mod tests;
