//! basin.csv (one line per start of every map) and basin.md (each map's ensemble statistics).

use super::{BasinGrid, BasinMap};
use crate::sweep::csv_out::CsvTable;
use crate::sweep::table::{num, opt};
use crate::sweep::{stats_markdown, CellStats};

pub(crate) const BASIN_CSV_HEADER: [&str; 8] = [
    "x1",
    "x2",
    "preset",
    "controller",
    "diverged",
    "transmissions",
    "band",
    "iae",
];

/// basin.csv: the metrics as measured (a diverged run's count, band and IAE describe a run
/// cut short; `diverged` says which).
pub fn basin_csv(maps: &[BasinMap]) -> String {
    let mut t = CsvTable::new(BASIN_CSV_HEADER);
    for map in maps {
        for (x1, x2, m) in map.points() {
            t.row([
                x1.to_string(),
                x2.to_string(),
                map.key.preset.clone(),
                map.key.controller.clone(),
                m.diverged.to_string(),
                m.transmissions.to_string(),
                opt(m.max_abs_x_last_half),
                num(m.iae),
            ]);
        }
    }
    t.finish()
}

/// basin.md: what was mapped, the statistics table and the figures of each map.
pub fn basin_md(maps: &[BasinMap], grid: &BasinGrid, figures: &[Vec<String>]) -> String {
    let stats: Vec<CellStats> = maps
        .iter()
        .map(|m| CellStats {
            key: m.key.clone(),
            stats: m.stats.clone(),
        })
        .collect();
    let mut out = String::from("# Basins of attraction\n\n");
    out += &stats_markdown(&stats, &format!("x(0) on a {}", grid.describe()));
    out += "\n";
    for (map, files) in maps.iter().zip(figures) {
        out += &format!(
            "- {} / {}: {} of {} starts diverged; {}\n",
            map.key.preset,
            map.key.controller,
            map.stats.diverged,
            map.stats.runs,
            files
                .iter()
                .map(|f| format!("[{f}]({f})"))
                .collect::<Vec<_>>()
                .join(", ")
        );
    }
    out
}
