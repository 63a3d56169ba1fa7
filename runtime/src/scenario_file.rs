//! The resolved scenario written beside a run's outputs (`scenario.toml`), so the folder says
//! what ran: `report` re-creates the run from it, and `--scenario DIR/scenario.toml` runs it
//! again. A profile that is not built in goes to `attack.toml` beside it, named relatively.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use cpsloop_attacker::builtin;

use crate::load::Loaded;
use crate::output::write_atomic;

/// The name of the profile file written beside `scenario.toml`.
pub const ATTACK_FILE: &str = "attack.toml";

/// The texts of `scenario.toml` and, for a profile that is not built in, of `attack.toml`
/// (which `scenario.toml` then names).
pub fn scenario_texts(loaded: &Loaded) -> Result<(String, Option<String>)> {
    let mut s = loaded.scenario.clone();
    let mut attack = None;
    if builtin::builtin_toml(&s.attack).is_none() {
        attack = Some(loaded.profile.to_toml());
        s.attack = ATTACK_FILE.into();
    }
    let text = toml::to_string(&s).context("serialising the scenario")?;
    Ok((text, attack))
}

/// Writes DIR/scenario.toml (and DIR/attack.toml for a profile file); returns the absolute
/// path of the profile file, None for a built-in profile.
pub fn write_scenario(loaded: &Loaded, dir: &Path) -> Result<Option<PathBuf>> {
    let (scenario, attack) = scenario_texts(loaded)?;
    let mut attack_file = None;
    if let Some(text) = attack {
        let path = dir.join(ATTACK_FILE);
        write_atomic(&path, text.as_bytes())?;
        attack_file = Some(
            std::fs::canonicalize(&path)
                .with_context(|| format!("resolving {}", path.display()))?,
        );
    }
    write_atomic(&dir.join("scenario.toml"), scenario.as_bytes())?;
    Ok(attack_file)
}

/// The written scenario of a run folder and its profile file (absolute, so it does not depend
/// on the working folder), if the folder has them.
pub fn read_back(dir: &Path) -> Option<(PathBuf, Option<PathBuf>)> {
    let scenario = dir.join("scenario.toml");
    if !scenario.is_file() {
        return None;
    }
    let attack = dir.join(ATTACK_FILE);
    Some((scenario, attack.is_file().then_some(attack)))
}
