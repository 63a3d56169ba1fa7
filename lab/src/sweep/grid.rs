//! The sweep grid: comma-separated lists of presets, controllers, attacks, ETM strategies and
//! seeds, and their expansion into grid points in a fixed order.

use thiserror::Error;

use cpsloop_common::preset::BASELINE_TUNED_PRESET;
use cpsloop_runtime::load::{ControllerKind, EtmKind, ScenarioOpts};

/// Why a sweep list cannot be used.
#[derive(Debug, Clone, PartialEq, Eq, Error)]
pub enum GridError {
    /// A list has an empty item.
    #[error("--{option}: empty item in `{list}`")]
    EmptyItem {
        /// The option.
        option: &'static str,
        /// The list as given.
        list: String,
    },
    /// An item is not one of the accepted names.
    #[error("--{option}: `{item}` is not one of {allowed}")]
    BadItem {
        /// The option.
        option: &'static str,
        /// The item.
        item: String,
        /// The accepted names.
        allowed: String,
    },
    /// An item is listed twice.
    #[error("--{option}: `{item}` listed twice")]
    Duplicate {
        /// The option.
        option: &'static str,
        /// The item.
        item: String,
    },
}

/// The lists of a sweep; an absent list keeps the scenario's own value (one grid value).
#[derive(Debug, Clone, Default, PartialEq, Eq)]
pub struct Grid {
    /// Controller presets (`--preset`).
    pub presets: Vec<String>,
    /// Controllers (`--controller`).
    pub controllers: Vec<ControllerKind>,
    /// Attack profiles (`--attack`).
    pub attacks: Vec<String>,
    /// Event-trigger strategies (`--etm`).
    pub etms: Vec<EtmKind>,
    /// Scenario seeds (`--seeds`).
    pub seeds: Vec<u64>,
}

/// One grid point: the overrides of one run (None: the scenario's value).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct GridPoint {
    /// The controller preset.
    pub preset: Option<String>,
    /// The controller.
    pub controller: Option<ControllerKind>,
    /// The attack profile.
    pub attack: Option<String>,
    /// The event-trigger strategy.
    pub etm: Option<EtmKind>,
    /// The scenario seed.
    pub seed: Option<u64>,
}

impl GridPoint {
    /// The options of this point's run: `base` with the point's overrides.
    pub fn opts(&self, base: &ScenarioOpts) -> ScenarioOpts {
        let mut o = base.clone();
        if let Some(p) = &self.preset {
            o.preset = Some(p.clone());
        }
        if let Some(c) = self.controller {
            o.controller = Some(c);
        }
        if let Some(a) = &self.attack {
            o.attack = Some(a.clone());
        }
        if let Some(e) = self.etm {
            o.etm = Some(e);
        }
        if let Some(s) = self.seed {
            o.seed = Some(s);
        }
        o
    }
}

/// Splits `a,b,c` (spaces around items ignored); an item may not be empty or repeated.
pub fn split_list(option: &'static str, list: &str) -> Result<Vec<String>, GridError> {
    let mut out: Vec<String> = Vec::new();
    for item in list.split(',').map(str::trim) {
        if item.is_empty() {
            return Err(GridError::EmptyItem {
                option,
                list: list.to_string(),
            });
        }
        if out.iter().any(|o| o == item) {
            return Err(GridError::Duplicate {
                option,
                item: item.to_string(),
            });
        }
        out.push(item.to_string());
    }
    Ok(out)
}

/// `--etm` list: switching, relative, fixed, time.
pub fn parse_etms(list: &str) -> Result<Vec<EtmKind>, GridError> {
    let mut out = Vec::new();
    for item in split_list("etm", list)? {
        let etm = item.parse::<EtmKind>().map_err(|e| GridError::BadItem {
            option: "etm",
            allowed: e.allowed,
            item: item.clone(),
        })?;
        if out.contains(&etm) {
            return Err(GridError::Duplicate {
                option: "etm",
                item,
            });
        }
        out.push(etm);
    }
    Ok(out)
}

/// `--controller` list: the controller kinds of [`ControllerKind`].
pub fn parse_controllers(list: &str) -> Result<Vec<ControllerKind>, GridError> {
    let mut out = Vec::new();
    for item in split_list("controller", list)? {
        let c = item
            .parse::<ControllerKind>()
            .map_err(|e| GridError::BadItem {
                option: "controller",
                allowed: e.allowed,
                item: item.clone(),
            })?;
        if out.contains(&c) {
            return Err(GridError::Duplicate {
                option: "controller",
                item,
            });
        }
        out.push(c);
    }
    Ok(out)
}

/// `--seeds` list of non-negative integers.
pub fn parse_seeds(list: &str) -> Result<Vec<u64>, GridError> {
    split_list("seeds", list)?
        .into_iter()
        .map(|item| {
            item.parse::<u64>().map_err(|_| GridError::BadItem {
                option: "seeds",
                allowed: "non-negative integers".into(),
                item,
            })
        })
        .collect()
}

fn or_keep<T: Clone>(v: &[T]) -> Vec<Option<T>> {
    if v.is_empty() {
        vec![None]
    } else {
        v.iter().cloned().map(Some).collect()
    }
}

impl Grid {
    /// All points, in grid order: preset (outermost), then controller, then attack, then ETM,
    /// then seed (innermost) — the order of the table's columns. `baseline-tuned` has a
    /// parameter set of its own whatever the preset: its points come once, with the first
    /// preset, named by its own preset (`baseline-tuned`), not once per preset.
    pub fn points(&self) -> Vec<GridPoint> {
        let mut out = Vec::new();
        for (i, preset) in or_keep(&self.presets).into_iter().enumerate() {
            for controller in or_keep(&self.controllers) {
                let own_set = controller == Some(ControllerKind::BaselineTuned);
                if own_set && i > 0 {
                    continue;
                }
                let preset = if own_set && preset.is_some() {
                    Some(BASELINE_TUNED_PRESET.to_string())
                } else {
                    preset.clone()
                };
                for attack in or_keep(&self.attacks) {
                    for etm in or_keep(&self.etms) {
                        for seed in or_keep(&self.seeds) {
                            out.push(GridPoint {
                                preset: preset.clone(),
                                controller,
                                attack: attack.clone(),
                                etm,
                                seed,
                            });
                        }
                    }
                }
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn expansion_is_the_product_in_column_order() {
        let g = Grid {
            presets: split_list("preset", "paper,tuned").unwrap(),
            attacks: split_list("attack", "none, paper").unwrap(),
            etms: parse_etms("switching,time").unwrap(),
            seeds: parse_seeds("1,2").unwrap(),
            ..Grid::default()
        };
        let p = g.points();
        assert_eq!(p.len(), 16);
        let key = |q: &GridPoint| {
            (
                q.preset.clone().unwrap(),
                q.attack.clone().unwrap(),
                q.etm.unwrap(),
                q.seed.unwrap(),
            )
        };
        assert_eq!(
            key(&p[0]),
            ("paper".into(), "none".into(), EtmKind::Switching, 1)
        );
        assert_eq!(
            key(&p[1]),
            ("paper".into(), "none".into(), EtmKind::Switching, 2)
        );
        assert_eq!(
            key(&p[2]),
            ("paper".into(), "none".into(), EtmKind::Time, 1)
        );
        assert_eq!(
            key(&p[4]),
            ("paper".into(), "paper".into(), EtmKind::Switching, 1)
        );
        assert_eq!(
            key(&p[15]),
            ("tuned".into(), "paper".into(), EtmKind::Time, 2)
        );
    }

    #[test]
    fn controllers_are_an_axis_inside_presets() {
        let g = Grid {
            presets: split_list("preset", "paper,tuned").unwrap(),
            controllers: parse_controllers("Baseline, paper").unwrap(),
            ..Grid::default()
        };
        let p = g.points();
        let keys: Vec<_> = p
            .iter()
            .map(|q| (q.preset.clone().unwrap(), q.controller.unwrap()))
            .collect();
        assert_eq!(
            keys,
            [
                ("paper".to_string(), ControllerKind::Baseline),
                ("paper".to_string(), ControllerKind::Paper),
                ("tuned".to_string(), ControllerKind::Baseline),
                ("tuned".to_string(), ControllerKind::Paper),
            ]
        );
        let o = p[0].opts(&ScenarioOpts::default());
        assert_eq!(o.controller, Some(ControllerKind::Baseline));
    }

    #[test]
    fn the_tuned_baseline_is_one_cell_per_attack_and_etm_not_per_preset() {
        let g = Grid {
            presets: split_list("preset", "paper,paper-free,tuned").unwrap(),
            controllers: parse_controllers("paper,baseline-tuned").unwrap(),
            attacks: split_list("attack", "none,paper").unwrap(),
            etms: parse_etms("switching,time").unwrap(),
            ..Grid::default()
        };
        let p = g.points();
        let tuned: Vec<_> = p
            .iter()
            .filter(|q| q.controller == Some(ControllerKind::BaselineTuned))
            .collect();
        assert_eq!(tuned.len(), 2 * 2, "one per attack × etm");
        assert!(tuned
            .iter()
            .all(|q| q.preset.as_deref() == Some(BASELINE_TUNED_PRESET)));
        assert_eq!(p.len(), 3 * 2 * 2 + 2 * 2);
        let mut keys: Vec<_> = p.iter().map(|q| format!("{q:?}")).collect();
        keys.sort();
        keys.dedup();
        assert_eq!(keys.len(), p.len(), "no point twice");
    }

    #[test]
    fn absent_lists_keep_the_scenario_value() {
        let g = Grid {
            etms: vec![EtmKind::Fixed],
            ..Grid::default()
        };
        let p = g.points();
        assert_eq!(p.len(), 1);
        assert_eq!(p[0].preset, None);
        let base = ScenarioOpts {
            steps: Some(10),
            preset: Some("tuned".into()),
            ..ScenarioOpts::default()
        };
        let o = p[0].opts(&base);
        assert_eq!(o.etm, Some(EtmKind::Fixed));
        assert_eq!(o.preset.as_deref(), Some("tuned"));
        assert_eq!(o.steps, Some(10));
    }

    #[test]
    fn bad_lists_are_refused_with_the_option_named() {
        let e = parse_etms("switching,,time").unwrap_err();
        assert!(e.to_string().starts_with("--etm: empty item"), "{e}");
        let e = parse_etms("switching,sometimes").unwrap_err();
        assert!(e.to_string().contains("`sometimes` is not one of"), "{e}");
        let e = parse_etms("time,switching,time").unwrap_err();
        assert!(
            matches!(e, GridError::Duplicate { option: "etm", .. }),
            "{e}"
        );
        let e = parse_controllers("paper,nope").unwrap_err();
        let msg = e.to_string();
        assert!(
            msg.starts_with("--controller: `nope` is not one of"),
            "{msg}"
        );
        assert!(msg.contains("paper") && msg.contains("baseline"), "{msg}");
        let e = parse_controllers("paper,Paper").unwrap_err();
        assert!(matches!(e, GridError::Duplicate { .. }));
        let e = parse_seeds("1,x").unwrap_err();
        assert!(e.to_string().contains("--seeds: `x`"), "{e}");
        let e = parse_seeds("1,1").unwrap_err();
        assert!(matches!(e, GridError::Duplicate { .. }));
    }
}
