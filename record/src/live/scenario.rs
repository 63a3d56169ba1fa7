//! The scenario a recorder writes into its recording's metadata: the scenario files the
//! loop's plant published (its resolved scenario and its profiles' texts, so that nothing is
//! resolved in the recorder's folder), else, from a plant that published none, the recorder's
//! own scenario options.

use anyhow::{Context, Result};
use cpsloop_runtime::load::{Loaded, ScenarioOpts};
use cpsloop_runtime::scenario_file::ScenarioFiles;

use super::attach::Attached;

/// The loop's scenario (see the module's documentation); says which it took.
pub fn loop_loaded(att: &Attached, fallback: &ScenarioOpts) -> Result<Loaded> {
    let Some(text) = att.scenario.as_deref() else {
        tracing::warn!(
            loop_id = att.loop_id,
            "the loop's plant published no scenario: recording with this command's scenario \
             options"
        );
        return fallback.load();
    };
    let loaded = ScenarioFiles::from_text(text)
        .and_then(|files| files.load(&[]))
        .context("loading the scenario the loop's plant published")?;
    tracing::info!(
        loop_id = att.loop_id,
        "recording the scenario the plant published"
    );
    Ok(loaded)
}
