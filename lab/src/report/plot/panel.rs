//! Drawing one panel of a figure: its chart, mesh and tick labels, its series, its legend.

use anyhow::Result;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

use super::text::{tick, tick_log10, Sizes, Txt};
use super::{DrawCtx, Panel, Series, Style, YAxis};
use crate::report::font::FAMILY;

/// A panel's chart: f64 x and y.
type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// Draws `panel` on `area` over the x range (x0, x1); `x_label`: the x axis description, on
/// the last panel only.
pub(super) fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    (x0, x1): (f64, f64),
    x_label: Option<&str>,
    sz: &Sizes,
    txt: Txt,
) -> Result<()> {
    let (y0, y1) = panel.range();
    let mut chart = chart_on(area, (x0, x1), (y0, y1), x_label.is_some(), sz)?;
    draw_mesh(&mut chart, panel, (x0, x1), (y0, y1), x_label, sz, txt)?;
    for s in &panel.series {
        draw_series(&mut chart, s, y0, sz, txt)?;
    }
    if panel.series.iter().any(|s| !s.label.is_empty()) {
        chart
            .configure_series_labels()
            .position(panel.legend.clone())
            .label_font((FAMILY, sz.legend).into_font())
            .background_style(WHITE.mix(0.88))
            .border_style(RGBColor(160, 160, 160))
            .margin(8)
            .draw()
            .drawn()?;
    }
    Ok(())
}

/// The chart of a panel on `area`, with room for the tick labels (and the x axis
/// description when `x_desc`).
fn chart_on<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    x_desc: bool,
    sz: &Sizes,
) -> Result<Chart<'a, DB>> {
    let x_area = if x_desc {
        sz.tick + sz.desc + 22.0
    } else {
        sz.tick + 12.0
    };
    ChartBuilder::on(area)
        .margin_top(6)
        .margin_left(12)
        .margin_right(28)
        .margin_bottom(4)
        .x_label_area_size(x_area as u32)
        .y_label_area_size((sz.tick * 4.2 + sz.desc + 12.0) as u32)
        .build_cartesian_2d(x0..x1, y0..y1)
        .drawn()
}

/// The mesh, tick labels and axis descriptions of a panel.
fn draw_mesh<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    panel: &Panel,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    x_label: Option<&str>,
    sz: &Sizes,
    txt: Txt,
) -> Result<()> {
    // Tick values are accumulated steps: one a hair off zero is zero.
    let snap = |v: f64, span: f64| if v.abs() < 1e-9 * span { 0.0 } else { v };
    let x_fmt = |v: &f64| tick(snap(*v, x1 - x0));
    let y_fmt = |v: &f64| match panel.y_axis {
        YAxis::Linear => tick(snap(*v, y1 - y0)),
        YAxis::Log10 if (v - v.round()).abs() < 1e-9 => tick_log10(*v),
        YAxis::Log10 => String::new(),
        YAxis::Integer if (v - v.round()).abs() < 1e-9 => format!("{}", v.round()),
        YAxis::Integer => String::new(),
    };
    let tick_style = (FAMILY, sz.tick).into_font();
    let desc_style = (FAMILY, sz.desc).into_font();
    let mut mesh = chart.configure_mesh();
    mesh.x_labels(10)
        .y_labels(match panel.y_axis {
            YAxis::Integer | YAxis::Log10 => ((y1 - y0).ceil() as usize * 2 + 1).max(3),
            YAxis::Linear => 7,
        })
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(tick_style)
        .axis_desc_style(desc_style)
        .y_desc(txt.s(&panel.y_label))
        .light_line_style(WHITE)
        .bold_line_style(RGBColor(215, 215, 215));
    if let Some(xl) = x_label {
        mesh.x_desc(xl);
    }
    mesh.draw().drawn()
}

/// One series in its style (a stem reaches down to the panel's floor `y0`), with its legend
/// entry when it has a label.
fn draw_series<DB: DrawingBackend>(
    chart: &mut Chart<'_, DB>,
    s: &Series,
    y0: f64,
    sz: &Sizes,
    txt: Txt,
) -> Result<()> {
    let width = sz.line;
    let color = s.color;
    let anno = match s.style {
        Style::Line => chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(width),
            ))
            .drawn()?,
        Style::Thin => chart
            .draw_series(LineSeries::new(
                s.points.iter().copied(),
                color.stroke_width(1),
            ))
            .drawn()?,
        Style::Dashed => chart
            .draw_series(DashedLineSeries::new(
                s.points.iter().copied(),
                (6 * width) as i32,
                (4 * width) as i32,
                color.stroke_width(width),
            ))
            .drawn()?,
        Style::Stem => {
            chart
                .draw_series(s.points.iter().map(|&(x, y)| {
                    PathElement::new(vec![(x, y0), (x, y)], color.mix(0.6).stroke_width(1))
                }))
                .drawn()?;
            chart
                .draw_series(
                    s.points
                        .iter()
                        .map(|&p| Circle::new(p, width + 1, color.filled())),
                )
                .drawn()?
        }
        Style::Dots => chart
            .draw_series(
                s.points
                    .iter()
                    .map(|&p| Circle::new(p, width + 1, color.filled())),
            )
            .drawn()?,
    };
    if !s.label.is_empty() {
        let w = (sz.legend * 1.4) as i32;
        anno.label(txt.s(&s.label)).legend(move |(x, y)| {
            PathElement::new(vec![(x, y), (x + w, y)], color.stroke_width(3))
        });
    }
    Ok(())
}
