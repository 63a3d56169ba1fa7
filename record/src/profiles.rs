//! The text of each attack profile a run can put in force, by its index in the trajectory's
//! `profile` column: 0 the launch profile, then the scenario's timeline (strictly increasing
//! times, so in its order), then the hot swaps the attacker logged in `swaps.jsonl`.

use std::path::PathBuf;

use cpsloop_runtime::load::Loaded;

use crate::live::attach::Announced;

/// Where the profile texts of one run come from.
pub struct ProfileTexts {
    known: Vec<String>,
    /// The attacker's swap log (a `run`; `sim` has no hot swaps).
    swap_log: Option<PathBuf>,
    /// The swaps the attacker announced (`record --loop`).
    announced: Option<Announced>,
}

impl ProfileTexts {
    /// The texts of `loaded`'s launch profile and timeline; hot swaps are read from `swap_log` when
    /// asked for.
    pub fn of(loaded: &Loaded, swap_log: Option<PathBuf>) -> Self {
        let mut known = vec![loaded.profile.to_toml()];
        known.extend(loaded.timeline.iter().map(|p| p.to_toml()));
        Self {
            known,
            swap_log,
            announced: None,
        }
    }

    /// These texts, and those of the swaps in `announced` (filled as the attacker announces
    /// them).
    pub fn with_announced(mut self, announced: Announced) -> Self {
        self.announced = Some(announced);
        self
    }

    /// The text of profile `index` (None: a hot swap the log does not hold).
    pub fn text(&self, index: u32) -> Option<String> {
        if let Some(t) = self.known.get(index as usize) {
            return Some(t.clone());
        }
        if let Some(a) = &self.announced {
            let map = a.lock().unwrap_or_else(|e| e.into_inner());
            if let Some(t) = map.get(&index) {
                return Some(t.clone());
            }
        }
        // The attacker logs a swap when it accepts it, before it takes effect: by the time a
        // row carries the new index the log has it.
        let log = cpsloop_runtime::swap::log::read(self.swap_log.as_ref()?).ok()?;
        log.into_iter().find(|s| s.index == index).map(|s| s.text)
    }
}
