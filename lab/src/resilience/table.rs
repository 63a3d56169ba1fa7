//! The study's cells as rows: CSV (full precision), JSON, and a Markdown table per family
//! followed by the computed comparison of the resilient scheme against every baseline.

use anyhow::{Context, Result};
use cpsloop_attacker::Family;
use serde::{Deserialize, Serialize};

use super::wins::{comparisons, summary, Comparison, CRITERION, RESILIENT};
use super::Cell;

/// One cell, flat: what resilience.csv holds (band, transmissions and IAE over the runs that
/// did not diverge; empty when every run diverged).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Row {
    /// The attack family's name.
    pub family: String,
    /// Whether the family lies inside the paper's attack model.
    pub in_paper_model: bool,
    /// Magnitude m.
    pub m: f64,
    /// Frequency ω in rad/s (None: the family has none).
    pub omega: Option<f64>,
    /// The preset's name.
    pub preset: String,
    /// The controller's name.
    pub controller: String,
    /// The profile's name.
    pub profile: String,
    /// Runs in the ensemble.
    pub runs: usize,
    /// Runs that diverged.
    pub diverged: usize,
    /// diverged / runs.
    pub frac_diverged: f64,
    /// Median band max |x_i| over t ≥ T/2.
    pub band_median: Option<f64>,
    /// 10th percentile of the band.
    pub band_p10: Option<f64>,
    /// 90th percentile of the band.
    pub band_p90: Option<f64>,
    /// Median transmissions.
    pub tx_median: Option<f64>,
    /// 10th percentile of the transmissions.
    pub tx_p10: Option<f64>,
    /// 90th percentile of the transmissions.
    pub tx_p90: Option<f64>,
    /// Median IAE.
    pub iae_median: Option<f64>,
    /// The band counted as regulated.
    pub band_threshold: f64,
    /// Fraction of all runs with band ≤ `band_threshold`.
    pub frac_band_within: f64,
}

/// The header of resilience.csv.
pub const CSV_HEADER: &str = "family,in_paper_model,m,omega,preset,controller,profile,runs,\
diverged,frac_diverged,band_median,band_p10,band_p90,tx_median,tx_p10,tx_p90,iae_median,\
band_threshold,frac_band_within";

impl Row {
    /// The row of cell `c`.
    pub fn of(c: &Cell) -> Self {
        let s = &c.stats;
        Self {
            family: c.family.name().to_string(),
            in_paper_model: c.family.in_paper_model(),
            m: c.point.m,
            omega: c.point.omega,
            preset: c.preset.clone(),
            controller: c.controller.clone(),
            profile: c.profile.clone(),
            runs: s.runs,
            diverged: s.diverged,
            frac_diverged: s.frac_diverged,
            band_median: s.band.map(|d| d.median),
            band_p10: s.band.map(|d| d.p10),
            band_p90: s.band.map(|d| d.p90),
            tx_median: s.transmissions.map(|d| d.median),
            tx_p10: s.transmissions.map(|d| d.p10),
            tx_p90: s.transmissions.map(|d| d.p90),
            iae_median: s.iae.map(|d| d.median),
            band_threshold: s.band_threshold,
            frac_band_within: s.frac_band_within,
        }
    }
}

/// resilience.csv: a header and one line per row.
pub fn csv(rows: &[Row]) -> Result<String> {
    let mut w = ::csv::Writer::from_writer(Vec::new());
    for r in rows {
        w.serialize(r).context("writing a CSV row")?;
    }
    let bytes = w.into_inner().context("finishing the CSV")?;
    String::from_utf8(bytes).context("the CSV is not UTF-8")
}

/// What resilience.json holds.
#[derive(Debug, Serialize)]
pub struct Json<'a> {
    pub study: &'a serde_json::Value,
    pub rows: &'a [Row],
    pub comparisons: Vec<Comparison>,
}

/// resilience.json: `study` (the settings, as the caller describes them), the rows and the
/// comparisons the "wins" section is made of.
pub fn json(study: &serde_json::Value, rows: &[Row]) -> Result<String> {
    let doc = Json {
        study,
        rows,
        comparisons: comparisons(rows),
    };
    serde_json::to_string_pretty(&doc).context("encoding resilience.json")
}

/// A number with three significant digits, without exponent in the usual range.
pub fn sig(v: f64) -> String {
    if v == 0.0 {
        return "0".into();
    }
    if !v.is_finite() {
        return format!("{v}");
    }
    let e = v.abs().log10().floor();
    if !(-3.0..5.0).contains(&e) {
        return format!("{v:.2e}");
    }
    let decimals = (2.0 - e).max(0.0) as usize;
    format!("{v:.decimals$}")
}

fn dist(median: Option<f64>, p10: Option<f64>, p90: Option<f64>) -> String {
    match (median, p10, p90) {
        (Some(m), Some(a), Some(b)) => format!("{} [{}, {}]", sig(m), sig(a), sig(b)),
        _ => "–".into(),
    }
}

pub(super) fn omega_cell(omega: Option<f64>) -> String {
    omega.map_or_else(|| "–".into(), |w| format!("{w}"))
}

fn diverged(r: &Row) -> String {
    if r.diverged > 0 {
        format!("**{}/{}**", r.diverged, r.runs)
    } else {
        format!("0/{}", r.runs)
    }
}

/// The families the rows hold, in the order they first appear.
pub fn families_of(rows: &[Row]) -> Vec<Family> {
    let mut out: Vec<Family> = Vec::new();
    for f in rows.iter().filter_map(|r| Family::parse(&r.family).ok()) {
        if !out.contains(&f) {
            out.push(f);
        }
    }
    out
}

fn family_table(out: &mut String, family: Family, rows: &[&Row]) {
    out.push_str(&format!("## `{}`\n\n", family.name()));
    if !family.in_paper_model() {
        out.push_str("**Outside the paper's attack model.** ");
    }
    out.push_str(family.form());
    out.push_str("\n\n| m | ω [rad/s] | preset | controller | diverged | band median [p10, p90] | transmissions median [p10, p90] |\n|---:|---:|---|---|---:|---|---|\n");
    for r in rows {
        let ctl = if r.controller == RESILIENT {
            format!("**{}**", r.controller)
        } else {
            r.controller.clone()
        };
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            r.m,
            omega_cell(r.omega),
            r.preset,
            ctl,
            diverged(r),
            dist(r.band_median, r.band_p10, r.band_p90),
            dist(r.tx_median, r.tx_p10, r.tx_p90),
        ));
    }
    out.push('\n');
}

fn side(r: &Row) -> String {
    format!(
        "{}: {}/{} diverged, band {}",
        r.controller,
        r.diverged,
        r.runs,
        r.band_median.map_or_else(|| "–".into(), sig)
    )
}

fn comparison_table(out: &mut String, list: &[&Comparison]) {
    out.push_str("| family | m | ω [rad/s] | preset | resilient | baselines | why |\n|---|---:|---:|---|---|---|---|\n");
    for c in list {
        let bases: Vec<String> = c.baselines.iter().map(side).collect();
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} | {} |\n",
            c.family,
            c.m,
            omega_cell(c.omega),
            c.preset,
            side(&c.resilient),
            bases.join("; "),
            c.why.join("; ")
        ));
    }
    out.push('\n');
}

/// resilience.md: `intro` (the study's settings), a table per family, then the computed
/// "where the resilient scheme wins" section and its converse.
pub fn markdown(intro: &str, rows: &[Row]) -> String {
    let mut out = format!("# Where resilience matters\n\n{intro}\n\n");
    for family in families_of(rows) {
        let of: Vec<&Row> = rows.iter().filter(|r| r.family == family.name()).collect();
        family_table(&mut out, family, &of);
    }
    let comps = comparisons(rows);
    out.push_str(&format!(
        "## Where the resilient scheme wins\n\nA cell counts as a win when {CRITERION} \
         Fractions of diverged runs are counts out of the cell's starts: a difference of one or \
         two runs is within sampling noise (with 25 starts, a 95 % interval around a fraction \
         near 1/2 is about ±0.2); rerun such cells with a larger `--samples`.\n\n"
    ));
    let wins: Vec<&Comparison> = comps.iter().filter(|c| c.resilient_wins).collect();
    if comps.is_empty() {
        out.push_str(&format!(
            "Nothing to compare: the study needs the resilient controller `{RESILIENT}` and at \
             least one baseline.\n\n"
        ));
    } else if wins.is_empty() {
        out.push_str(&format!(
            "**None.** In none of the {} compared cells does the resilient scheme beat every \
             baseline variant by this criterion.\n\n",
            comps.len()
        ));
    } else {
        out.push_str(&format!(
            "{} of {} compared cells:\n\n",
            wins.len(),
            comps.len()
        ));
        comparison_table(&mut out, &wins);
    }
    let lost: Vec<&Comparison> = comps.iter().filter(|c| !c.beaten_by.is_empty()).collect();
    out.push_str(&format!(
        "## Where a baseline variant beats the resilient scheme\n\nThe same criterion the other \
         way round (some baseline variant diverges less, or has a median band ≥ 2× smaller \
         without diverging more): {} of {} compared cells.\n\n",
        lost.len(),
        comps.len()
    ));
    if !lost.is_empty() {
        comparison_table(&mut out, &lost);
    }
    if !comps.is_empty() {
        out.push_str("## Per family\n\n| family | cells | resilient wins | a baseline wins | neither |\n|---|---:|---:|---:|---:|\n");
        for s in summary(&comps) {
            out.push_str(&format!(
                "| {} | {} | {} | {} | {} |\n",
                s.family, s.cells, s.resilient_wins, s.baseline_wins, s.neither
            ));
        }
        out.push('\n');
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_keep_three_significant_digits() {
        assert_eq!(sig(0.0072), "0.00720");
        assert_eq!(sig(158.0), "158");
        assert_eq!(sig(7.8234), "7.82");
        assert_eq!(sig(12345.6), "12346");
        assert_eq!(sig(2.5e-5), "2.50e-5");
        assert_eq!(sig(0.0), "0");
    }
}
