//! What a recording says about the run it holds (MCAP metadata): the build, the command, the
//! resolved scenario.

use std::collections::BTreeMap;

use anyhow::Result;

use super::messages::WallOffset;
use super::profiles::ProfileTexts;
use cpsloop_runtime::load::Loaded;

/// The git commit the binary was built from ("unknown" outside a git checkout).
pub const GIT_COMMIT: &str = env!("CPSLOOP_GIT_COMMIT");
/// The package version.
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// Everything the writer thread needs besides the telemetry.
pub struct RunInfo {
    /// `run` or `sim`.
    pub command: &'static str,
    /// `lockstep` or `realtime`: in lockstep every step carries a command frame.
    pub mode: &'static str,
    /// The loop id (`run --loop`); None for `sim` and a loop without one.
    pub loop_id: Option<String>,
    /// Maps the roles' CLOCK_MONOTONIC stamps to wall time.
    pub clock: WallOffset,
    /// The `cpsloop.run` metadata record.
    pub run: BTreeMap<String, String>,
    /// The `cpsloop.scenario` metadata record.
    pub scenario: BTreeMap<String, String>,
    /// The text of every profile the run may put in force.
    pub profiles: ProfileTexts,
}

impl RunInfo {
    /// The run information of `loaded`, with the metadata records built from it and the build.
    pub fn new(
        command: &'static str,
        mode: &'static str,
        loop_id: Option<String>,
        loaded: &Loaded,
        profiles: ProfileTexts,
        clock: WallOffset,
    ) -> Result<Self> {
        let mut run = BTreeMap::new();
        run.insert("command".into(), command.into());
        run.insert("mode".into(), mode.into());
        run.insert("version".into(), VERSION.into());
        run.insert("git_commit".into(), GIT_COMMIT.into());
        run.insert("n".into(), loaded.scenario.plant.order.to_string());
        run.insert("dt".into(), loaded.scenario.dt.to_string());
        run.insert("steps".into(), loaded.scenario.steps.to_string());
        run.insert(
            "wall_minus_mono_ns".into(),
            clock.wall_minus_mono_ns.to_string(),
        );
        run.insert(
            "not_stamped".into(),
            "the arrival stamp of an actuator frame the plant passed over (realtime: a held \
             command an ETM event overtook) and of a realtime ETM event that came after the \
             next sample"
                .into(),
        );
        if let Some(id) = &loop_id {
            run.insert("loop_id".into(), id.clone());
        }
        Ok(Self {
            command,
            mode,
            loop_id,
            clock,
            run,
            scenario: scenario_files(loaded)?,
            profiles,
        })
    }
}

/// `scenario.toml` (and `attack.toml` for a profile that is not built in) as `sim` and `run`
/// write them beside their outputs.
fn scenario_files(loaded: &Loaded) -> Result<BTreeMap<String, String>> {
    Ok(cpsloop_runtime::scenario_file::ScenarioFiles::of(loaded)?.0)
}

/// CLOCK_REALTIME − CLOCK_MONOTONIC now.
pub fn wall_offset() -> WallOffset {
    let mono = cpsloop_runtime::ipc::clock::now_ns();
    let wall = std::time::SystemTime::now()
        .duration_since(std::time::UNIX_EPOCH)
        .map(|d| d.as_nanos() as i128)
        .unwrap_or(0);
    WallOffset {
        wall_minus_mono_ns: wall - i128::from(mono),
    }
}
