//! The latency chart of a multi-process run: summary.json keeps only the histogram
//! percentiles, so this is a grouped bar chart (p50, p90, p99, p99.9, max) of the loop round
//! trip and of each hop, on a log scale in microseconds.

use anyhow::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font::FAMILY;
use super::plot::{header, tick_log10, Draw, DrawCtx, Sizes, Txt, PALETTE};
use super::run_info::{Percentiles, Summary};

/// Grouped bars: one group per histogram, one bar per percentile.
#[derive(Debug, Clone, PartialEq)]
pub struct LatencyChart {
    pub(crate) title: String,
    pub(crate) subtitle: String,
    pub(crate) groups: Vec<(String, Percentiles)>,
}

impl LatencyChart {
    /// The chart of a run, when it recorded latencies.
    pub fn of(info: &Summary) -> Option<Self> {
        let groups = info.latency_groups()?;
        let count = groups.first().map_or(0, |g| g.1.count);
        Some(Self {
            title: format!("Loop and hop latency ({count} samples)"),
            subtitle: info.describe(),
            groups: groups
                .into_iter()
                .map(|(n, p)| (n.to_string(), p))
                .collect(),
        })
    }

    /// log10 of the bar heights in µs: (lowest, highest) decade.
    fn decades(&self) -> (f64, f64) {
        let us = self
            .groups
            .iter()
            .flat_map(|(_, p)| p.labelled().map(|(_, v)| v as f64 / 1e3))
            .filter(|&v| v > 0.0);
        let (lo, hi) = us.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
            (a.min(v), b.max(v))
        });
        if !lo.is_finite() {
            return (-1.0, 3.0);
        }
        let lo = (lo.log10() - 0.3).floor();
        let hi = (hi.log10() + 0.6).ceil().max(lo + 1.0);
        (lo, hi)
    }
}

/// A bar's value in µs, short enough to print above the bar.
pub fn short_us(us: f64) -> String {
    if us >= 1e4 {
        format!("{:.0}ms", us / 1e3)
    } else if us >= 1e3 {
        format!("{:.1}ms", us / 1e3)
    } else if us >= 100.0 {
        format!("{us:.0}")
    } else if us >= 10.0 {
        format!("{us:.1}")
    } else {
        format!("{us:.2}")
    }
}

impl Draw for LatencyChart {
    fn name(&self) -> &str {
        "latency"
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, txt: Txt) -> Result<()> {
        let sz = Sizes::for_dim(root.dim_in_pixel());
        let body = header(root, &self.title, &self.subtitle, &sz, txt)?;
        let g = self.groups.len().max(1) as f64;
        let (y0, y1) = self.decades();
        let mut chart = ChartBuilder::on(&body)
            .margin(12)
            .margin_right(28)
            .x_label_area_size((sz.tick * 2.0 + 14.0) as u32)
            .y_label_area_size((sz.tick * 4.2 + sz.desc + 12.0) as u32)
            .build_cartesian_2d(0.0..g, y0..y1)
            .drawn()?;
        self.draw_mesh(&mut chart, (y0, y1), &sz)?;
        for j in 0..5 {
            self.draw_bars(&mut chart, j, y0, &sz)?;
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .label_font((FAMILY, sz.legend).into_font())
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(160, 160, 160))
            .margin(8)
            .draw()
            .drawn()?;
        Ok(())
    }
}

/// The chart of the bars: groups along x, log10 of µs along y.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

impl LatencyChart {
    /// The mesh: a group name under each group, decades of µs on the y axis.
    fn draw_mesh<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        (y0, y1): (f64, f64),
        sz: &Sizes,
    ) -> Result<()> {
        let names: Vec<&str> = self.groups.iter().map(|(n, _)| n.as_str()).collect();
        let x_fmt = |v: &f64| {
            let i = v.floor();
            if (v - i - 0.5).abs() < 1e-6 && (i as usize) < names.len() {
                names[i as usize].to_string()
            } else {
                String::new()
            }
        };
        let y_fmt = |v: &f64| {
            if (v - v.round()).abs() < 1e-9 {
                tick_log10(*v)
            } else {
                String::new()
            }
        };
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(2 * self.groups.len() + 1)
            .y_labels(((y1 - y0) as usize * 4).max(4))
            .x_label_formatter(&x_fmt)
            .y_label_formatter(&y_fmt)
            .label_style((FAMILY, sz.tick).into_font())
            .axis_desc_style((FAMILY, sz.desc).into_font())
            .y_desc("latency [µs] (log scale)")
            .light_line_style(WHITE)
            .bold_line_style(RGBColor(215, 215, 215))
            .draw()
            .drawn()
    }

    /// The bars of percentile `j` (of five) in every group, each with its value above it,
    /// and their legend entry; a bar stands on the chart's floor `y0`.
    fn draw_bars<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
        j: usize,
        y0: f64,
        sz: &Sizes,
    ) -> Result<()> {
        let per = 5.0;
        let width = 0.8 / per;
        let value_style = TextStyle::from((FAMILY, sz.tick * 0.8).into_font())
            .pos(Pos::new(HPos::Center, VPos::Bottom));
        let color = PALETTE[j % PALETTE.len()];
        let mut label = "";
        let mut bars = Vec::new();
        let mut texts = Vec::new();
        for (gi, (_, p)) in self.groups.iter().enumerate() {
            let (name, ns) = p.labelled()[j];
            label = name;
            let us = ns as f64 / 1e3;
            if us <= 0.0 {
                continue;
            }
            let x = gi as f64 + 0.1 + j as f64 * width;
            let top = us.log10();
            bars.push(Rectangle::new(
                [(x + 0.01, y0), (x + width - 0.01, top)],
                color.filled(),
            ));
            texts.push(Text::new(
                short_us(us),
                (x + width / 2.0, top),
                value_style.clone(),
            ));
        }
        let w = (sz.legend * 1.2) as i32;
        chart
            .draw_series(bars)
            .drawn()?
            .label(label)
            .legend(move |(x, y)| Rectangle::new([(x, y - 6), (x + w, y + 6)], color.filled()));
        chart.draw_series(texts).drawn()?;
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values_and_decades() {
        assert_eq!(short_us(74.04), "74.0");
        assert_eq!(short_us(7.5), "7.50");
        assert_eq!(short_us(1234.0), "1.2ms");
        let p = Percentiles {
            count: 10,
            p50: 7_000,
            p90: 9_000,
            p99: 20_000,
            p999: 80_000,
            max: 2_000_000,
        };
        let c = LatencyChart {
            title: String::new(),
            subtitle: String::new(),
            groups: vec![("loop".into(), p)],
        };
        let (lo, hi) = c.decades();
        assert!(lo <= 7f64.log10() && hi >= 2000f64.log10() && lo.fract() == 0.0);
    }
}
