//! One figure per family: the band (log scale; median, with p10 and p90 as thin lines), the
//! fraction of diverged runs and the median transmissions against the magnitude (or the
//! frequency, for a family swept in ω), one line per controller (and preset).

use std::path::{Path, PathBuf};

use anyhow::Result;
use cpsloop_attacker::Family;
use plotters::prelude::SeriesLabelPosition;

use super::table::Row;
use crate::report::plot::{save, Figure, Panel, Series, Style, YAxis, PALETTE};

/// Image size of the figures (pixels).
pub const SIZE: (u32, u32) = (1200, 1100);

/// Whether a family's rows are swept in ω at one magnitude (x = log10 ω) rather than in m.
fn along_omega(rows: &[&Row]) -> bool {
    let first = rows.first().map(|r| r.m);
    let one_m = rows.iter().all(|r| Some(r.m) == first);
    let mut omegas: Vec<f64> = rows.iter().filter_map(|r| r.omega).collect();
    omegas.sort_by(f64::total_cmp);
    omegas.dedup();
    one_m && omegas.len() > 1
}

/// The lines of a figure: (label, rows in x order).
fn lines<'a>(rows: &[&'a Row], by_omega: bool) -> Vec<(String, Vec<&'a Row>)> {
    let presets = distinct(rows.iter().map(|r| r.preset.clone()));
    let omegas = distinct(rows.iter().map(|r| r.omega.map(|w| w.to_string())));
    let mut out: Vec<(String, Vec<&Row>)> = Vec::new();
    for r in rows {
        let mut label = r.controller.clone();
        if presets.len() > 1 {
            label.push_str(&format!(" / {}", r.preset));
        }
        if !by_omega && omegas.len() > 1 {
            label.push_str(&format!(" ω={}", super::table::omega_cell(r.omega)));
        }
        match out.iter_mut().find(|(l, _)| *l == label) {
            Some((_, v)) => v.push(r),
            None => out.push((label, vec![r])),
        }
    }
    out
}

fn distinct<T: PartialEq>(items: impl Iterator<Item = T>) -> Vec<T> {
    let mut out = Vec::new();
    for i in items {
        if !out.contains(&i) {
            out.push(i);
        }
    }
    out
}

/// The figure of `family` from its rows (None when it has none).
pub fn family_figure(family: Family, rows: &[Row], subtitle: &str) -> Option<Figure> {
    let of: Vec<&Row> = rows.iter().filter(|r| r.family == family.name()).collect();
    if of.is_empty() {
        return None;
    }
    let by_omega = along_omega(&of);
    let x = |r: &Row| {
        if by_omega {
            r.omega.unwrap_or(1.0).log10()
        } else {
            r.m
        }
    };
    let mut band = Vec::new();
    let mut div = Vec::new();
    let mut tx = Vec::new();
    for (i, (label, rs)) in lines(&of, by_omega).into_iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let pts = |f: &dyn Fn(&Row) -> Option<f64>| -> Vec<(f64, f64)> {
            rs.iter()
                .filter_map(|r| f(r).map(|y| (x(r), y)))
                .filter(|(_, y)| y.is_finite())
                .collect()
        };
        let log = |v: Option<f64>| v.filter(|v| *v > 0.0).map(f64::log10);
        let median = pts(&|r| log(r.band_median));
        band.push(Series::new(label, color, median.clone()));
        band.push(Series::new("", color, median).styled(Style::Dots));
        band.push(Series::new("", color, pts(&|r| log(r.band_p10))).styled(Style::Thin));
        band.push(Series::new("", color, pts(&|r| log(r.band_p90))).styled(Style::Thin));
        let d = pts(&|r| Some(r.frac_diverged));
        div.push(Series::new("", color, d.clone()));
        div.push(Series::new("", color, d).styled(Style::Dots));
        let t = pts(&|r| r.tx_median);
        tx.push(Series::new("", color, t.clone()));
        tx.push(Series::new("", color, t).styled(Style::Dots));
    }
    let (lo, hi) = of
        .iter()
        .map(|r| x(r))
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
    let pad = if hi > lo { 0.03 * (hi - lo) } else { 0.5 };
    let mut band_panel = Panel::new("band max|x|, t ≥ T/2", band);
    band_panel.y_axis = YAxis::Log10;
    band_panel.legend = SeriesLabelPosition::UpperLeft;
    let mut div_panel = Panel::new("fraction diverged", div);
    div_panel.y_range = Some((-0.05, 1.05));
    let mut title = format!("{} · {subtitle}", family.name());
    if !family.in_paper_model() {
        title.push_str(" · OUTSIDE the paper's model");
    }
    Some(Figure {
        name: format!("resilience_{}", family.name()),
        title,
        subtitle: format!("{} · band: median, thin lines p10 and p90", family.form()),
        x_label: if by_omega {
            "log₁₀ ω [rad/s]".into()
        } else {
            "magnitude m".into()
        },
        x_range: (lo - pad, hi + pad),
        panels: vec![
            band_panel,
            div_panel,
            Panel::new("median transmissions", tx),
        ],
    })
}

/// Writes DIR/resilience_FAMILY.png and .svg for every family with rows; returns the paths.
pub fn figures(rows: &[Row], subtitle: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    let mut out = Vec::new();
    for family in super::table::families_of(rows) {
        if let Some(fig) = family_figure(family, rows, subtitle) {
            out.extend(save(&fig, dir, SIZE)?);
        }
    }
    Ok(out)
}
