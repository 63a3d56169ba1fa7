//! The Monte Carlo sweep's outputs: one row of ensemble statistics per grid cell (Markdown
//! for reading, CSV and JSON with full precision), and every run's raw metrics (runs.csv).

use serde::Serialize;

use super::csv_out::CsvTable;
use super::mc::{CellKey, CellRuns};
use super::table::{md_cell, num, opt, significant};
use crate::ensemble::{Dist, EnsembleStats};

/// One cell's ensemble statistics.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CellStats {
    /// What names the cell.
    #[serde(flatten)]
    pub key: CellKey,
    /// Its ensemble's statistics.
    pub stats: EnsembleStats,
}

/// The statistics of every cell, in cell order.
pub fn cell_stats(cells: &[CellRuns], band_threshold: f64) -> Vec<CellStats> {
    cells
        .iter()
        .map(|c| CellStats {
            key: c.key.clone(),
            stats: EnsembleStats::of(&c.runs, band_threshold),
        })
        .collect()
}

/// Columns of the statistics CSV.
pub fn stats_csv_header() -> Vec<String> {
    let mut h: Vec<String> = ["preset", "controller", "attack", "etm", "seed", "runs"]
        .map(String::from)
        .into();
    h.extend(["diverged", "frac_diverged"].map(String::from));
    for m in ["transmissions", "band", "iae"] {
        for q in ["median", "p10", "p90"] {
            h.push(format!("{m}_{q}"));
        }
    }
    h.extend(["band_threshold", "frac_band_within"].map(String::from));
    h
}

fn key_fields(k: &CellKey) -> [String; 5] {
    [
        k.preset.clone(),
        k.controller.clone(),
        k.attack.clone(),
        k.etm.clone(),
        k.seed.to_string(),
    ]
}

/// The statistics CSV; an undefined statistic (every run diverged) is an empty cell.
pub fn stats_csv(rows: &[CellStats]) -> String {
    let mut t = CsvTable::new(stats_csv_header());
    for r in rows {
        let s = &r.stats;
        let mut f: Vec<String> = key_fields(&r.key).into();
        f.extend([
            s.runs.to_string(),
            s.diverged.to_string(),
            s.frac_diverged.to_string(),
        ]);
        for d in [&s.transmissions, &s.band, &s.iae] {
            f.extend([
                opt(d.map(|d| d.median)),
                opt(d.map(|d| d.p10)),
                opt(d.map(|d| d.p90)),
            ]);
        }
        f.extend([s.band_threshold.to_string(), s.frac_band_within.to_string()]);
        t.row(f);
    }
    t.finish()
}

/// 4 significant digits without trailing zeros (`483`, `0.0099`, `1.5e-7`).
fn short(v: f64) -> String {
    let s = significant(v, 4);
    match s.split_once('e') {
        Some((m, e)) if m.contains('.') => {
            format!("{}e{e}", m.trim_end_matches('0').trim_end_matches('.'))
        }
        None if s.contains('.') => s.trim_end_matches('0').trim_end_matches('.').to_string(),
        _ => s,
    }
}

/// `median [p10, p90]` with 4 significant digits, or `–` when undefined.
fn dist_cell(d: &Option<Dist>) -> String {
    match d {
        Some(d) => format!("{} [{}, {}]", short(d.median), short(d.p10), short(d.p90)),
        None => "–".into(),
    }
}

/// The Markdown table: one row per cell; `title` (the ensemble) is printed above it.
pub fn stats_markdown(rows: &[CellStats], title: &str) -> String {
    let thr = rows.first().map_or(0.0, |r| r.stats.band_threshold);
    let mut out = format!(
        "{title}. Distributions are median [p10, p90] over the runs that did not diverge.\n\n\
         | preset | controller | attack | etm | seed | runs | diverged | transmissions \
         | max\\|x\\| (t ≥ T/2) | IAE | max\\|x\\| ≤ {} |\n\
         |---|---|---|---|---:|---:|---:|---:|---:|---:|---:|\n",
        short(thr)
    );
    for r in rows {
        let s = &r.stats;
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {} ({:.3}) | {} | {} | {} | {:.3} |\n",
            md_cell(&r.key.preset),
            md_cell(&r.key.controller),
            md_cell(&r.key.attack),
            md_cell(&r.key.etm),
            r.key.seed,
            s.runs,
            s.diverged,
            s.frac_diverged,
            dist_cell(&s.transmissions),
            dist_cell(&s.band),
            dist_cell(&s.iae),
            s.frac_band_within
        );
    }
    for r in rows {
        if let Some(g) = &r.key.gain_match {
            out += &format!(
                "\nGain-matched baseline ({} {} {}): {g}.\n",
                r.key.preset, r.key.attack, r.key.etm
            );
        }
    }
    out
}

/// `sweep.json`: the ensemble and every cell's statistics.
#[derive(Debug, Serialize)]
pub struct StatsJson<'a> {
    /// How the initial states were chosen.
    pub x0: &'a str,
    /// The band counted as regulated.
    pub band_threshold: f64,
    /// Every cell's statistics, in cell order.
    pub cells: &'a [CellStats],
}

/// Columns of runs.csv for states of order n.
pub fn runs_csv_header(n: usize) -> Vec<String> {
    let mut h: Vec<String> = ["preset", "controller", "attack", "etm", "seed", "run"]
        .map(String::from)
        .into();
    h.extend((1..=n).map(|i| format!("x0_{i}")));
    h.extend(
        super::table::CSV_HEADER
            .split(',')
            .skip(5)
            .map(String::from),
    );
    h.push("diverged_t".into());
    h
}

/// runs.csv: one line per run (cell keys, the run's index in its cell, x(0), its metrics).
/// `n` is the widest state; shorter states leave their last x0 cells empty.
pub fn runs_csv(cells: &[CellRuns]) -> String {
    let n = cells
        .iter()
        .flat_map(|c| c.states.iter().map(Vec::len))
        .max()
        .unwrap_or(0);
    let mut t = CsvTable::new(runs_csv_header(n));
    for c in cells {
        for (j, (x0, m)) in c.states.iter().zip(&c.runs).enumerate() {
            let mut f: Vec<String> = key_fields(&c.key).into();
            f.push(j.to_string());
            f.extend((0..n).map(|i| opt(x0.get(i).copied())));
            f.extend([
                m.steps_run.to_string(),
                m.transmissions.to_string(),
                opt(m.min_inter_event_s),
                opt(m.mean_inter_event_s),
                num(m.iae),
                num(m.ise),
                num(m.control_effort),
                opt(m.max_abs_x_last_half),
                m.diverged.to_string(),
                opt(m.diverged_t),
            ]);
            t.row(f);
        }
    }
    t.finish()
}

#[cfg(test)]
mod tests {
    use super::*;
    use cpsloop_common::metrics::RunMetrics;

    fn run(tx: u64, band: f64, iae: f64, diverged: bool) -> RunMetrics {
        RunMetrics {
            steps_run: 10,
            transmissions: tx,
            iae,
            ise: 0.0,
            control_effort: 0.0,
            max_abs_x_last_half: (!diverged).then_some(band),
            min_inter_event_s: None,
            mean_inter_event_s: Some(0.5),
            diverged,
            diverged_step: diverged.then_some(9),
            diverged_t: diverged.then_some(0.009),
            ..RunMetrics::default()
        }
    }

    fn cell(attack: &str, runs: Vec<RunMetrics>) -> CellRuns {
        CellRuns {
            key: CellKey {
                preset: "tuned".into(),
                controller: "paper".into(),
                attack: attack.into(),
                etm: "switching".into(),
                seed: 1,
                gain_match: None,
            },
            states: (0..runs.len()).map(|j| vec![j as f64, -0.5]).collect(),
            runs,
        }
    }

    #[test]
    fn undefined_statistics_are_empty_in_csv_and_a_dash_in_markdown() {
        let cells = [
            cell(
                "paper",
                vec![run(10, 0.0, 1.0, false), run(30, 1.0, 3.0, false)],
            ),
            cell("a,b", vec![run(5, 0.0, 9.0, true)]),
        ];
        let stats = cell_stats(&cells, 0.02);
        let csv = stats_csv(&stats);
        let lines: Vec<&str> = csv.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0].split(',').count(), stats_csv_header().len());
        assert_eq!(
            lines[1],
            "tuned,paper,paper,switching,1,2,0,0,20,12,28,0.5,0.1,0.9,2,1.2,2.8,0.02,0.5"
        );
        assert_eq!(
            lines[2],
            "tuned,paper,\"a,b\",switching,1,1,1,1,,,,,,,,,,0.02,0"
        );
        let md = stats_markdown(&stats, "2 starts");
        let rows: Vec<&str> = md.lines().filter(|l| l.starts_with("| tuned")).collect();
        assert!(
            rows[0].contains("| 20 [12, 28] | 0.5 [0.1, 0.9] |"),
            "{}",
            rows[0]
        );
        assert!(
            rows[1].contains("| 1 (1.000) | – | – | – | 0.000 |"),
            "{}",
            rows[1]
        );
    }

    #[test]
    fn short_numbers_drop_trailing_zeros() {
        assert_eq!(short(483.0), "483");
        assert_eq!(short(71.2), "71.2");
        assert_eq!(short(1158.4), "1158");
        assert_eq!(short(0.009923711), "0.009924");
        assert_eq!(short(1.5e-7), "1.5e-7");
        assert_eq!(short(0.0), "0");
    }

    #[test]
    fn runs_csv_has_one_line_per_run_with_its_state() {
        let cells = [cell(
            "paper",
            vec![run(10, 0.01, 1.0, false), run(5, 0.0, 9.0, true)],
        )];
        let text = runs_csv(&cells);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert!(lines[0].starts_with("preset,controller,attack,etm,seed,run,x0_1,x0_2,steps_run,"));
        assert!(lines[0].ends_with(",diverged,diverged_t"));
        assert_eq!(
            lines[2],
            "tuned,paper,paper,switching,1,1,1,-0.5,10,5,,0.5,9,0,0,,true,0.009"
        );
    }
}
