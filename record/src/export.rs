//! A recording as a run folder (scenario.toml, attack.toml, summary.json, trajectory.csv):
//! what `report FILE.mcap` draws from and `replay` loads its scenario from.

use std::path::Path;

use anyhow::{Context, Result};

use super::read::Recording;
use super::topics;
use cpsloop_runtime::load::Loaded;
use cpsloop_runtime::output::{write_atomic, TrajectoryWriter};
use cpsloop_runtime::scenario_file::ScenarioFiles;

/// The recorded scenario's files (each name one a scenario file may have: a name from the
/// file never picks a path).
pub fn recorded_files(rec: &Recording) -> Result<ScenarioFiles> {
    ScenarioFiles::checked(rec.scenario.clone()).with_context(|| {
        format!(
            "{}: its `{}` metadata",
            rec.path.display(),
            topics::META_SCENARIO
        )
    })
}

/// Writes the recorded scenario files into `dir`.
pub fn scenario_files(rec: &Recording, dir: &Path) -> Result<()> {
    recorded_files(rec)?.write(dir)?;
    Ok(())
}

/// Checks that the recorded scenario (before any `--set`) is the run the metadata and the
/// messages describe: the same order n, step count and sample period.
pub fn check_scenario(rec: &Recording) -> Result<()> {
    let path = rec.path.display();
    let text = rec.scenario.get("scenario.toml").with_context(|| {
        format!(
            "{path}: no scenario in its `{}` metadata",
            topics::META_SCENARIO
        )
    })?;
    let s = cpsloop_common::scenario::Scenario::from_toml(text, &[])
        .with_context(|| format!("{path}: the recorded scenario.toml"))?;
    let meta = |key: &str| {
        rec.run
            .get(key)
            .map_or("missing", String::as_str)
            .to_string()
    };
    let pairs = [
        ("plant.order", s.plant.order.to_string(), "n", meta("n")),
        ("steps", s.steps.to_string(), "steps", meta("steps")),
        ("dt", s.dt.to_string(), "dt", meta("dt")),
    ];
    for (key, got, meta_key, want) in pairs {
        anyhow::ensure!(
            got == want,
            "{path}: `{key}` of the recorded scenario.toml is {got}; allowed: {want}, the `{meta_key}` \
             of the {} metadata",
            topics::META_RUN
        );
    }
    Ok(())
}

/// The recorded scenario, from the recording's texts alone (no file is read or written),
/// with `set` overrides applied; the recorded scenario is first checked against the metadata
/// ([`check_scenario`]).
pub fn load_scenario(rec: &Recording, set: &[(String, toml::Value)]) -> Result<Loaded> {
    check_scenario(rec)?;
    recorded_files(rec)?
        .load(set)
        .with_context(|| format!("loading the scenario recorded in {}", rec.path.display()))
}

/// Writes the run folder of `rec` into `dir`: the scenario, summary.json and trajectory.csv
/// (every recorded step).
pub fn run_folder(rec: &Recording, dir: &Path) -> Result<()> {
    check_scenario(rec)?;
    scenario_files(rec, dir)?;
    let summary = rec.summary.as_deref().with_context(|| {
        format!(
            "{}: no summary (the recording did not finish)",
            rec.path.display()
        )
    })?;
    write_atomic(&dir.join("summary.json"), summary.as_bytes())?;
    let n = rec
        .order()
        .with_context(|| format!("{}: no plant order in its metadata", rec.path.display()))?;
    let mut w = TrajectoryWriter::create(&dir.join("trajectory.csv"), n)?;
    for row in rec.rows()? {
        w.write(&row)?;
    }
    w.finish()?;
    Ok(())
}
