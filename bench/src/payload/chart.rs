//! `bench.png` (and `.svg`): round-trip p50 and p99 of the payload sweep against the frame
//! size, both axes logarithmic, iceoryx2 against the Unix stream socket.

use std::path::{Path, PathBuf};

use anyhow::Result;
use plotters::prelude::SeriesLabelPosition;

use crate::report::{LoopResult, PayloadRow, Stats};
use cpsloop_lab::report::plot::{save, Figure, Panel, Series, Style, YAxis, PALETTE};

/// Image size (pixels).
const SIZE: (u32, u32) = (1100, 700);

/// Which transport's result of a row.
type Of = fn(&PayloadRow) -> &LoopResult;

/// (log10 bytes, log10 µs) of one transport's p50 or p99 over the sweep.
fn points(rows: &[PayloadRow], of: Of, p: fn(&Stats) -> u64) -> Vec<(f64, f64)> {
    rows.iter()
        .filter_map(|r| {
            let us = of(r).latency.as_ref().map(|s| p(s) as f64 / 1000.0)?;
            (us > 0.0).then(|| ((r.bytes as f64).log10(), us.log10()))
        })
        .collect()
}

/// The figure of a sweep (None when no size was measured).
pub(crate) fn figure(rows: &[PayloadRow], subtitle: &str) -> Option<Figure> {
    let (first, last) = (rows.first()?, rows.last()?);
    let mut series = Vec::new();
    let transports: [(&str, Of); 2] = [
        ("iceoryx2 (zero-copy)", |r| &r.iceoryx2),
        ("Unix stream socket", |r| &r.uds),
    ];
    for (i, (name, of)) in transports.into_iter().enumerate() {
        let color = PALETTE[i % PALETTE.len()];
        let p50 = points(rows, of, |s| s.p50);
        series.push(Series::new(format!("{name} p50"), color, p50.clone()));
        series.push(Series::new("", color, p50).styled(Style::Dots));
        let p99 = points(rows, of, |s| s.p99);
        series.push(Series::new(format!("{name} p99"), color, p99.clone()).styled(Style::Dashed));
        series.push(Series::new("", color, p99).styled(Style::Dots));
    }
    let mut panel = Panel::new("round trip [µs]", series);
    panel.y_axis = YAxis::Log10;
    panel.legend = SeriesLabelPosition::UpperLeft;
    let (lo, hi) = ((first.bytes as f64).log10(), (last.bytes as f64).log10());
    let pad = 0.04 * (hi - lo).max(1.0);
    Some(Figure {
        name: "bench".into(),
        title: "4-hop lockstep round trip against frame size".into(),
        subtitle: subtitle.into(),
        x_label: "log₁₀ frame size [bytes]".into(),
        x_range: (lo - pad, hi + pad),
        panels: vec![panel],
    })
}

/// Writes DIR/bench.png and DIR/bench.svg; returns their paths (none without a sweep).
pub(crate) fn write(rows: &[PayloadRow], subtitle: &str, dir: &Path) -> Result<Vec<PathBuf>> {
    match figure(rows, subtitle) {
        Some(fig) => Ok(save(&fig, dir, SIZE)?.to_vec()),
        None => Ok(Vec::new()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn result(p50: u64, p99: u64) -> LoopResult {
        LoopResult {
            latency: Some(Stats {
                count: 1,
                p50,
                p99,
                ..Default::default()
            }),
            ..Default::default()
        }
    }

    #[test]
    fn points_are_log_log_and_failed_sizes_are_left_out() {
        let row = |bytes, iox: LoopResult| PayloadRow {
            bytes,
            strategy: "hybrid".into(),
            steps: 1,
            iceoryx2: iox,
            uds: result(100_000, 200_000),
            uds_over_iceoryx2_p50: None,
            uds_over_iceoryx2_p99: None,
        };
        let rows = vec![
            row(100, result(10_000, 20_000)),
            row(1000, LoopResult::failed(1, "x".into())),
        ];
        let p = points(&rows, |r| &r.iceoryx2, |s| s.p50);
        assert_eq!(p, vec![(2.0, 1.0)]);
        let fig = figure(&rows, "t").expect("a figure");
        assert_eq!(fig.panels[0].series.len(), 8);
        assert!(figure(&[], "t").is_none());
    }
}
