//! Where the resilient scheme wins: per cell (family, m, ω, preset), the resilient
//! controller's row against every baseline variant's row.

use serde::Serialize;

use super::table::Row;

/// The controller the comparison is about (the paper's resilient scheme).
pub const RESILIENT: &str = "paper";

/// The criterion, as the report states it.
pub const CRITERION: &str = "the resilient scheme's fraction of diverged runs is lower than \
that of EVERY baseline variant, or, against each variant it does not diverge less than, its \
median band (max|x|, t ≥ T/2, over the runs that did not diverge) is at least 2× smaller with no \
more divergence.";

/// Why `a` beats `b`, if it does: it diverges less, or it diverges no more and its median
/// band is at least 2× smaller (both need a band: some runs that did not diverge).
pub fn basis(a: &Row, b: &Row) -> Option<String> {
    if a.frac_diverged < b.frac_diverged {
        return Some(format!(
            "{} diverges less than {} ({}/{} vs {}/{})",
            a.controller, b.controller, a.diverged, a.runs, b.diverged, b.runs
        ));
    }
    match (a.band_median, b.band_median) {
        (Some(x), Some(y)) if a.frac_diverged <= b.frac_diverged && 2.0 * x <= y => Some(format!(
            "{}'s band {:.1}× smaller than {}'s",
            a.controller,
            y / x,
            b.controller
        )),
        _ => None,
    }
}

/// Whether `a` beats `b` (see [`basis`]).
pub fn beats(a: &Row, b: &Row) -> bool {
    basis(a, b).is_some()
}

/// One compared cell.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Comparison {
    /// The attack family's name.
    pub family: String,
    /// Magnitude m.
    pub m: f64,
    /// Frequency ω in rad/s (None: the family has none).
    pub omega: Option<f64>,
    /// The preset's name.
    pub preset: String,
    /// The resilient scheme's row.
    pub resilient: Row,
    /// The rows of the baseline variants.
    pub baselines: Vec<Row>,
    /// The resilient scheme beats every baseline variant.
    pub resilient_wins: bool,
    /// The baseline variants that beat the resilient scheme.
    pub beaten_by: Vec<String>,
    /// Why: one line per baseline when the resilient scheme wins, else one per variant that
    /// beats it.
    pub why: Vec<String>,
}

fn same_cell(a: &Row, b: &Row) -> bool {
    a.family == b.family && a.m == b.m && a.omega == b.omega && a.preset == b.preset
}

/// Every cell that has a resilient row and at least one baseline row, in the rows' order.
pub fn comparisons(rows: &[Row]) -> Vec<Comparison> {
    rows.iter()
        .filter(|r| r.controller == RESILIENT)
        .filter_map(|r| {
            let baselines: Vec<Row> = rows
                .iter()
                .filter(|b| b.controller != RESILIENT && same_cell(r, b))
                .cloned()
                .collect();
            if baselines.is_empty() {
                return None;
            }
            let resilient_wins = baselines.iter().all(|b| beats(r, b));
            let why = if resilient_wins {
                baselines.iter().filter_map(|b| basis(r, b)).collect()
            } else {
                baselines.iter().filter_map(|b| basis(b, r)).collect()
            };
            Some(Comparison {
                family: r.family.clone(),
                m: r.m,
                omega: r.omega,
                preset: r.preset.clone(),
                resilient_wins,
                why,
                beaten_by: baselines
                    .iter()
                    .filter(|b| beats(b, r))
                    .map(|b| b.controller.clone())
                    .collect(),
                resilient: r.clone(),
                baselines,
            })
        })
        .collect()
}

/// Counts of one family.
#[derive(Debug, Clone, PartialEq, Eq, Serialize)]
pub struct FamilySummary {
    pub family: String,
    pub cells: usize,
    pub resilient_wins: usize,
    pub baseline_wins: usize,
    pub neither: usize,
}

/// Per family (in order of first appearance): cells, resilient wins, cells some baseline
/// wins, and neither.
pub fn summary(comps: &[Comparison]) -> Vec<FamilySummary> {
    let mut out: Vec<FamilySummary> = Vec::new();
    for c in comps {
        let i = match out.iter().position(|s| s.family == c.family) {
            Some(i) => i,
            None => {
                out.push(FamilySummary {
                    family: c.family.clone(),
                    cells: 0,
                    resilient_wins: 0,
                    baseline_wins: 0,
                    neither: 0,
                });
                out.len() - 1
            }
        };
        let s = &mut out[i];
        s.cells += 1;
        let lost = !c.beaten_by.is_empty();
        s.resilient_wins += usize::from(c.resilient_wins);
        s.baseline_wins += usize::from(lost);
        s.neither += usize::from(!c.resilient_wins && !lost);
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(controller: &str, frac: f64, band: Option<f64>) -> Row {
        Row {
            family: "bias".into(),
            in_paper_model: true,
            m: 0.1,
            omega: None,
            preset: "tuned".into(),
            controller: controller.into(),
            profile: "bias-m0.1".into(),
            runs: 4,
            diverged: (frac * 4.0) as usize,
            frac_diverged: frac,
            band_median: band,
            band_p10: band,
            band_p90: band,
            tx_median: Some(100.0),
            tx_p10: Some(90.0),
            tx_p90: Some(110.0),
            iae_median: Some(0.4),
            band_threshold: 0.05,
            frac_band_within: 1.0,
        }
    }

    #[test]
    fn a_win_needs_less_divergence_or_half_the_band_against_every_baseline() {
        let r = row(RESILIENT, 0.0, Some(0.01));
        assert!(beats(&r, &row("b", 0.25, Some(0.001))));
        assert!(beats(&r, &row("b", 0.0, Some(0.02))));
        assert!(!beats(&r, &row("b", 0.0, Some(0.019))));
        assert!(!beats(
            &row(RESILIENT, 0.5, Some(0.001)),
            &row("b", 0.25, Some(1.0))
        ));
        assert!(!beats(&row(RESILIENT, 1.0, None), &row("b", 1.0, None)));

        let rows = [
            r.clone(),
            row("b1", 0.0, Some(0.05)),
            row("b2", 0.0, Some(0.015)),
        ];
        let c = comparisons(&rows);
        assert_eq!(c.len(), 1);
        assert!(!c[0].resilient_wins);
        assert!(c[0].beaten_by.is_empty());
        let rows = [r, row("b1", 0.0, Some(0.05)), row("b2", 0.0, Some(0.004))];
        let c = comparisons(&rows);
        assert_eq!(c[0].beaten_by, vec!["b2".to_string()]);
        assert_eq!(
            c[0].why,
            vec!["b2's band 2.5× smaller than paper's".to_string()]
        );
        let s = summary(&c);
        assert_eq!(
            (s[0].cells, s[0].resilient_wins, s[0].baseline_wins),
            (1, 0, 1)
        );
        assert!(comparisons(&[row(RESILIENT, 0.0, Some(0.1))]).is_empty());
    }
}
