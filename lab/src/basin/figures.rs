//! The heatmaps of a basin map: transmissions (linear), band max|x| (t ≥ T/2) on a log
//! scale, and divergence; diverged starts are red and marked × on all three.

use super::{BasinGrid, BasinMap};
use crate::report::heatmap::{CellValue, ColourScale, Heatmap};

/// The metrics drawn, in file order.
pub const METRICS: [&str; 3] = ["transmissions", "band", "divergence"];

/// `name` safe as part of a file name: letters, digits, `-` and `_` kept, the rest `_`.
pub fn file_part(name: &str) -> String {
    name.chars()
        .map(|c| {
            if c.is_ascii_alphanumeric() || c == '-' || c == '_' {
                c
            } else {
                '_'
            }
        })
        .collect()
}

/// The three heatmaps of `map` (named `basin-PRESET-CONTROLLER-METRIC`).
pub fn heatmaps(map: &BasinMap, grid: &BasinGrid, horizon_s: f64) -> Vec<Heatmap> {
    let k = &map.key;
    let s = &map.stats;
    METRICS
        .iter()
        .map(|&metric| {
            let (what, scale, bar_label) = match metric {
                "transmissions" => ("transmissions", ColourScale::Linear, "transmissions"),
                "band" => (
                    "band max|x| (t ≥ T/2)",
                    ColourScale::Log10,
                    "max|x|, t ≥ T/2 (log scale)",
                ),
                _ => ("divergence", ColourScale::TwoColour, "did not diverge"),
            };
            let cells = map
                .runs
                .iter()
                .map(|m| match (m.diverged, metric) {
                    (true, _) => CellValue::Diverged,
                    (false, "transmissions") => CellValue::Value(m.transmissions as f64),
                    (false, "band") => m
                        .max_abs_x_last_half
                        .map_or(CellValue::Diverged, CellValue::Value),
                    (false, _) => CellValue::Value(0.0),
                })
                .collect();
            Heatmap {
                name: format!(
                    "basin-{}-{}-{metric}",
                    file_part(&k.preset),
                    file_part(&k.controller)
                ),
                title: format!(
                    "{what}: preset {}, controller {}, attack {}",
                    k.preset, k.controller, k.attack
                ),
                subtitle: format!(
                    "x(0) on a {}; {} of {} diverged (red, ×); etm {}, seed {}, T = {} s",
                    grid.describe(),
                    s.diverged,
                    s.runs,
                    k.etm,
                    k.seed,
                    horizon_s
                ),
                x_label: "x1(0)".into(),
                y_label: "x2(0)".into(),
                xs: map.x1.clone(),
                ys: map.x2.clone(),
                cells,
                scale,
                bar_label: bar_label.into(),
            }
        })
        .collect()
}
