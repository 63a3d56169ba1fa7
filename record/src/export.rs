//! A recording as a run folder (scenario.toml, attack.toml, summary.json, trajectory.csv):
//! what `report FILE.mcap` draws from and `replay` loads its scenario from.

use std::path::Path;

use anyhow::{Context, Result};

use super::read::Recording;
use super::topics;
use cpsloop_runtime::load::{Loaded, ScenarioOpts};
use cpsloop_runtime::output::{write_atomic, TrajectoryWriter};

/// Writes the recorded scenario files into `dir`.
pub fn scenario_files(rec: &Recording, dir: &Path) -> Result<()> {
    anyhow::ensure!(
        rec.scenario.contains_key("scenario.toml"),
        "{}: no scenario in its `{}` metadata",
        rec.path.display(),
        topics::META_SCENARIO
    );
    for (name, text) in &rec.scenario {
        // Only the two file names a run folder has: a name from the file never picks a path.
        if name == "scenario.toml" || name == cpsloop_runtime::scenario_file::ATTACK_FILE {
            write_atomic(&dir.join(name), text.as_bytes())?;
        }
    }
    Ok(())
}

/// The recorded scenario (written into `dir`), with `set` overrides applied.
pub fn load_scenario(
    rec: &Recording,
    dir: &Path,
    set: Vec<(String, toml::Value)>,
) -> Result<Loaded> {
    scenario_files(rec, dir)?;
    ScenarioOpts {
        scenario: Some(dir.join("scenario.toml")),
        set,
        ..Default::default()
    }
    .load()
    .with_context(|| format!("loading the scenario recorded in {}", rec.path.display()))
}

/// Writes the run folder of `rec` into `dir`: the scenario, summary.json and trajectory.csv
/// (every recorded step).
pub fn run_folder(rec: &Recording, dir: &Path) -> Result<()> {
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
