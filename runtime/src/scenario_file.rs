//! A resolved scenario as files ([`ScenarioFiles`]): `scenario.toml` and, for each profile
//! that is not built in, its text under the name `scenario.toml` gives it (`attack.toml` for
//! the launch profile, `timeline-J.toml` for timeline entry J, counted from 1). The same files
//! go beside a run's outputs (`report` re-creates the run from them, `--scenario
//! DIR/scenario.toml` runs it again), into a recording's metadata, and from a loop's plant to
//! a recorder; [`ScenarioFiles::load`] builds the scenario from the texts alone, so a recorder
//! or a replay never resolves a path of its own.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

use anyhow::{bail, Context, Result};
use cpsloop_attacker::{builtin, builtin_profile, parse_profile};
use cpsloop_common::scenario::Scenario;
use toml::Value;

use crate::load::Loaded;
use crate::output::write_atomic;

/// The name of the launch profile's file beside `scenario.toml`.
pub const ATTACK_FILE: &str = "attack.toml";
/// The name of the scenario's file.
pub const SCENARIO_FILE: &str = "scenario.toml";

/// The name of timeline entry `j`'s profile file (j from 0; the name counts from 1).
pub fn timeline_file(j: usize) -> String {
    format!("timeline-{}.toml", j + 1)
}

/// Whether `name` is one of the file names a scenario's files may have (a name read from a
/// recording or a peer never picks a path).
pub fn is_file_name(name: &str) -> bool {
    name == SCENARIO_FILE
        || name == ATTACK_FILE
        || name
            .strip_prefix("timeline-")
            .and_then(|r| r.strip_suffix(".toml"))
            .is_some_and(|d| !d.is_empty() && d.len() <= 6 && d.bytes().all(|b| b.is_ascii_digit()))
}

/// A resolved scenario and the texts of its profiles, by file name (see the module).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct ScenarioFiles(pub BTreeMap<String, String>);

impl ScenarioFiles {
    /// The files of `loaded`: its scenario with every profile that is not built in named by
    /// its file, and those files' texts.
    pub fn of(loaded: &Loaded) -> Result<Self> {
        let mut s = loaded.scenario.clone();
        let mut files = BTreeMap::new();
        if builtin::builtin_toml(&s.attack).is_none() {
            files.insert(ATTACK_FILE.to_string(), loaded.profile.to_toml());
            s.attack = ATTACK_FILE.into();
        }
        for (j, (entry, spec)) in s.timeline.iter_mut().zip(&loaded.timeline).enumerate() {
            if builtin::builtin_toml(&entry.attack).is_none() {
                let name = timeline_file(j);
                files.insert(name.clone(), spec.to_toml());
                entry.attack = name;
            }
        }
        let text = toml::to_string(&s).context("serialising the scenario")?;
        files.insert(SCENARIO_FILE.to_string(), text);
        Ok(Self(files))
    }

    /// The text of `scenario.toml`.
    pub fn scenario(&self) -> Option<&str> {
        self.0.get(SCENARIO_FILE).map(String::as_str)
    }

    /// Builds the scenario from the texts alone, with `set` overrides (dotted keys) applied:
    /// a profile is a built-in or one of these files, never a path.
    pub fn load(&self, set: &[(String, Value)]) -> Result<Loaded> {
        let Some(text) = self.scenario() else {
            bail!("no {SCENARIO_FILE} among the scenario's files");
        };
        let overrides: Vec<(&str, Value)> =
            set.iter().map(|(k, v)| (k.as_str(), v.clone())).collect();
        let scenario = Scenario::from_toml(text, &overrides).context(SCENARIO_FILE)?;
        crate::load::assemble(scenario, |attack| {
            if builtin::builtin_toml(attack).is_some() {
                return Ok((builtin_profile(attack)?, None));
            }
            match self.0.get(attack).filter(|_| is_file_name(attack)) {
                Some(text) => Ok((parse_profile(text, attack)?, None)),
                None => bail!(
                    "attack = {attack:?}: neither a built-in profile ({}) nor one of the \
                     scenario's files ({})",
                    builtin::builtin_names().join(", "),
                    self.0.keys().cloned().collect::<Vec<_>>().join(", ")
                ),
            }
        })
    }

    /// The files as one TOML text (file name = text), as a loop's plant publishes them.
    pub fn to_text(&self) -> Result<String> {
        toml::to_string(&self.0).context("serialising the scenario's files")
    }

    /// The files from [`ScenarioFiles::to_text`]'s text; a name that is not a scenario file
    /// name is refused.
    pub fn from_text(text: &str) -> Result<Self> {
        let files: BTreeMap<String, String> =
            toml::from_str(text).context("the scenario's files do not parse")?;
        Self::checked(files)
    }

    /// `files` as a scenario's files (a recording's metadata, a peer's text): each name one a
    /// scenario file may have, and `scenario.toml` among them.
    pub fn checked(files: BTreeMap<String, String>) -> Result<Self> {
        if let Some(bad) = files.keys().find(|n| !is_file_name(n)) {
            bail!(
                "file name {bad:?} among the scenario's files: allowed are {SCENARIO_FILE}, \
                 {ATTACK_FILE} and timeline-J.toml"
            );
        }
        if !files.contains_key(SCENARIO_FILE) {
            bail!("no {SCENARIO_FILE} among the scenario's files");
        }
        Ok(Self(files))
    }

    /// Writes every file into `dir`; returns the absolute path of the launch profile's file,
    /// None for a built-in profile.
    pub fn write(&self, dir: &Path) -> Result<Option<PathBuf>> {
        let mut attack_file = None;
        for (name, text) in self.0.iter().filter(|(n, _)| *n != SCENARIO_FILE) {
            let path = dir.join(name);
            write_atomic(&path, text.as_bytes())?;
            if name == ATTACK_FILE {
                attack_file = Some(
                    std::fs::canonicalize(&path)
                        .with_context(|| format!("resolving {}", path.display()))?,
                );
            }
        }
        // Last: a folder with scenario.toml has every file it names.
        if let Some(text) = self.scenario() {
            write_atomic(&dir.join(SCENARIO_FILE), text.as_bytes())?;
        }
        Ok(attack_file)
    }
}

/// Writes DIR/scenario.toml and its profile files ([`ScenarioFiles`]); returns the absolute
/// path of the launch profile's file, None for a built-in profile.
pub fn write_scenario(loaded: &Loaded, dir: &Path) -> Result<Option<PathBuf>> {
    ScenarioFiles::of(loaded)?.write(dir)
}

/// The written scenario of a run folder and its profile file (absolute, so it does not depend
/// on the working folder), if the folder has them.
pub fn read_back(dir: &Path) -> Option<(PathBuf, Option<PathBuf>)> {
    let scenario = dir.join(SCENARIO_FILE);
    if !scenario.is_file() {
        return None;
    }
    let attack = dir.join(ATTACK_FILE);
    Some((scenario, attack.is_file().then_some(attack)))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn only_the_scenario_file_names_are_names_of_its_files() {
        for ok in [
            "scenario.toml",
            "attack.toml",
            "timeline-1.toml",
            "timeline-12.toml",
        ] {
            assert!(is_file_name(ok), "{ok}");
        }
        for bad in [
            "../attack.toml",
            "/etc/passwd",
            "timeline-.toml",
            "timeline-1a.toml",
            "timeline-1.toml/x",
            "my.toml",
        ] {
            assert!(!is_file_name(bad), "{bad}");
        }
    }

    #[test]
    fn a_name_that_is_no_file_name_is_refused() {
        let mut files = BTreeMap::new();
        files.insert("scenario.toml".into(), String::new());
        files.insert("../x.toml".into(), String::new());
        let e = ScenarioFiles::checked(files).unwrap_err().to_string();
        assert!(e.contains("\"../x.toml\""), "{e}");
    }
}
