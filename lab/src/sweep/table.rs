//! The sweep's outputs: one row per grid point, as a Markdown table (for reading) and a CSV
//! (for scripts: floats in Rust's shortest round-trip form, so they parse back exactly).

use cpsloop_common::metrics::RunMetrics;

use super::csv_out::CsvTable;

/// One grid point's run: the resolved scenario values and its metrics.
#[derive(Debug, Clone, PartialEq)]
pub struct SweepRow {
    /// The controller preset.
    pub preset: String,
    /// The controller.
    pub controller: String,
    /// The attack profile.
    pub attack: String,
    /// The event-trigger strategy.
    pub etm: String,
    /// The scenario seed.
    pub seed: u64,
    /// The run's metrics.
    pub metrics: RunMetrics,
}

/// The CSV header (also the order of every row's fields).
pub const CSV_HEADER: &str = "preset,controller,attack,etm,seed,steps_run,transmissions,\
min_inter_event_s,mean_inter_event_s,iae,ise,control_effort,max_abs_x_last_half,diverged";

/// A float in Rust's shortest round-trip form, in exponent form when very large or small
/// (a diverged run's effort is `6.6e66`, not 67 digits); it parses back to the same f64.
pub fn num(v: f64) -> String {
    cpsloop_common::error::Num(v).to_string()
}

/// [`num`]; None is an empty cell.
pub fn opt(v: Option<f64>) -> String {
    v.map_or(String::new(), num)
}

/// The CSV file: header and one line per row, in the given order.
pub fn csv(rows: &[SweepRow]) -> String {
    let mut t = CsvTable::new(CSV_HEADER.split(','));
    for r in rows {
        let m = &r.metrics;
        t.row([
            r.preset.clone(),
            r.controller.clone(),
            r.attack.clone(),
            r.etm.clone(),
            r.seed.to_string(),
            m.steps_run.to_string(),
            m.transmissions.to_string(),
            opt(m.min_inter_event_s),
            opt(m.mean_inter_event_s),
            num(m.iae),
            num(m.ise),
            num(m.control_effort),
            opt(m.max_abs_x_last_half),
            m.diverged.to_string(),
        ]);
    }
    t.finish()
}

/// `v` with `sig` significant digits, without exponent for ordinary magnitudes.
pub fn significant(v: f64, sig: usize) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let mag = v.abs().log10().floor() as i64;
    if !(-4..=6).contains(&mag) {
        return format!("{:.*e}", sig.saturating_sub(1), v);
    }
    let decimals = (sig as i64 - 1 - mag).max(0) as usize;
    format!("{v:.decimals$}")
}

/// A Markdown table cell: `|` escaped.
pub fn md_cell(s: &str) -> String {
    s.replace('|', "\\|")
}

/// The Markdown table.
pub fn markdown(rows: &[SweepRow]) -> String {
    let mut out = String::from(
        "| preset | controller | attack | etm | seed | steps run | transmissions \
         | min inter-event [s] | mean inter-event [s] | IAE | ISE | control effort \
         | max\\|x\\| (t ≥ T/2) | diverged |\n\
         |---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n",
    );
    let sec = |v: Option<f64>| v.map_or("–".to_string(), |x| format!("{x:.4}"));
    for r in rows {
        let m = &r.metrics;
        let diverged = match (m.diverged, m.diverged_t) {
            (true, Some(t)) => format!("**yes** (t = {t:.3} s)"),
            (true, None) => "**yes**".into(),
            (false, _) => "no".into(),
        };
        out += &format!(
            "| {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |\n",
            md_cell(&r.preset),
            md_cell(&r.controller),
            md_cell(&r.attack),
            md_cell(&r.etm),
            r.seed,
            m.steps_run,
            m.transmissions,
            sec(m.min_inter_event_s),
            sec(m.mean_inter_event_s),
            significant(m.iae, 4),
            significant(m.ise, 4),
            significant(m.control_effort, 4),
            // A diverged run, or one stopped before T/2, has no band.
            m.max_abs_x_last_half
                .map_or("–".to_string(), |b| significant(b, 4)),
            diverged
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(attack: &str, diverged: bool) -> SweepRow {
        SweepRow {
            preset: "paper".into(),
            controller: "paper".into(),
            attack: attack.into(),
            etm: "switching".into(),
            seed: 7,
            metrics: RunMetrics {
                steps_run: 100,
                transmissions: 12,
                iae: 0.123456789,
                ise: 1.5e-7,
                control_effort: 1234.5678,
                max_abs_x_last_half: (!diverged).then_some(0.37712),
                min_inter_event_s: Some(0.001),
                mean_inter_event_s: None,
                diverged,
                diverged_step: diverged.then_some(99),
                diverged_t: diverged.then_some(0.099),
                ..RunMetrics::default()
            },
        }
    }

    #[test]
    fn csv_has_one_line_per_row_and_round_trips_floats() {
        let text = csv(&[row("paper", false), row("a,b.toml", true)]);
        let lines: Vec<&str> = text.lines().collect();
        assert_eq!(lines.len(), 3);
        assert_eq!(lines[0], CSV_HEADER);
        assert_eq!(
            lines[1],
            "paper,paper,paper,switching,7,100,12,0.001,,0.123456789,1.5e-7,1234.5678,0.37712,false"
        );
        assert!(lines[2].starts_with("paper,paper,\"a,b.toml\",switching,"));
        // A diverged run has no band: an empty cell.
        assert!(lines[2].ends_with(",,true"), "{}", lines[2]);
        let iae: f64 = lines[1].split(',').nth(9).unwrap().parse().unwrap();
        assert_eq!(iae, 0.123456789);
        for v in [6.627450882752484e66, 1.5e-7, 0.1 + 0.2] {
            assert_eq!(num(v).parse::<f64>().unwrap(), v);
        }
        assert_eq!(num(6.627450882752484e66), "6.627450882752484e66");
    }

    #[test]
    fn markdown_rows_are_aligned_with_the_header() {
        let md = markdown(&[row("paper", false), row("x|y", true)]);
        let lines: Vec<&str> = md.lines().collect();
        assert_eq!(lines.len(), 4);
        let cells = |l: &str| l.replace("\\|", "").matches('|').count();
        assert!(lines.iter().all(|l| cells(l) == cells(lines[0])));
        assert!(lines[2].contains("| 0.1235 | 1.500e-7 | 1235 | 0.3771 | no |"));
        assert!(lines[3].contains("**yes** (t = 0.099 s)"));
        assert!(lines[3].contains("| – | **yes**"), "{}", lines[3]);
        assert!(lines[3].contains("x\\|y"));
    }

    #[test]
    fn significant_digits() {
        assert_eq!(significant(0.000123456, 3), "0.000123");
        assert_eq!(significant(264.0, 4), "264.0");
        assert_eq!(significant(40000.0, 4), "40000");
        assert_eq!(significant(1.5e-7, 4), "1.500e-7");
        assert_eq!(significant(0.0, 4), "0");
    }
}
