//! The scenario a recorder writes into its recording's metadata: the one the loop's plant
//! published before step 0 (roles started by hand do), else the recorder's own scenario
//! options (a launcher's loop, or one the recorder joined after step 0).

use anyhow::{Context, Result};
use cpsloop_runtime::load::{Loaded, ScenarioOpts};

use super::attach::Attached;

/// The loop's scenario (see the module's documentation); says which it took.
pub fn loop_loaded(att: &Attached, fallback: &ScenarioOpts) -> Result<Loaded> {
    let Some(text) = att.scenario.clone() else {
        tracing::warn!(
            loop_id = att.loop_id,
            "the loop's plant published no scenario (a launcher's roles do not, nor does a \
             loop past step 0): recording with this command's scenario options"
        );
        return fallback.load();
    };
    let path = std::env::temp_dir().join(format!(
        "cpsloop-record-{}-{}.toml",
        att.loop_id,
        std::process::id()
    ));
    std::fs::write(&path, &text).with_context(|| format!("writing {}", path.display()))?;
    let loaded = ScenarioOpts {
        scenario: Some(path.clone()),
        ..ScenarioOpts::default()
    }
    .load()
    .context("loading the scenario the loop's plant published");
    let _ = std::fs::remove_file(&path);
    tracing::info!(
        loop_id = att.loop_id,
        "recording the scenario the plant published"
    );
    loaded
}
