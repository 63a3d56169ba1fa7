//! A small figure model (stacked panels of line, stem and dot series over a shared time axis)
//! and its drawing with plotters, saved as PNG and SVG, each written atomically.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;

use super::font;

mod panel;
mod text;

use panel::draw_panel;
pub(crate) use text::{header, Sizes};
pub use text::{marks_first, tick, tick_log10, Txt};

/// Tableau-like palette: distinct, readable on white, colour-blind tolerant.
pub const PALETTE: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
];

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Style {
    /// A line of the panel's stroke width.
    Line,
    /// A thin line (for dense or background signals).
    Thin,
    /// A dashed line (to tell apart signals that overlap).
    Dashed,
    /// A vertical stem from the panel's floor to each point, with a dot on top.
    Stem,
    /// A dot at each point.
    Dots,
}

/// One data series of a panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    /// Its colour.
    pub color: RGBColor,
    /// Its (x, y) points, in x order.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub style: Style,
}

impl Series {
    /// A line series (`Style::Line`) labelled `label` (empty: not in the legend).
    pub fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            color,
            points,
            style: Style::Line,
        }
    }

    /// The series drawn in `style`.
    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }
}

/// How the y values of a panel are labelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum YAxis {
    /// Linear ticks.
    Linear,
    /// The points hold log10 of the value; ticks are labelled with the value.
    Log10,
    /// Only integer ticks are labelled (a mode index).
    Integer,
}

/// One chart of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// The y axis description.
    pub y_label: String,
    /// The series, drawn in order (the last on top).
    pub series: Vec<Series>,
    /// How the y values are labelled.
    pub y_axis: YAxis,
    /// Fixed y range; by default the padded range of the data.
    pub y_range: Option<(f64, f64)>,
    /// Where the legend goes (when some series has a label).
    pub legend: SeriesLabelPosition,
}

impl Panel {
    /// A panel of `series` with a linear y axis, the data's range and the legend upper right.
    pub fn new(y_label: impl Into<String>, series: Vec<Series>) -> Self {
        Self {
            y_label: y_label.into(),
            series,
            y_axis: YAxis::Linear,
            y_range: None,
            legend: SeriesLabelPosition::UpperRight,
        }
    }

    /// The y range: fixed, or the padded data range with headroom for an upper legend.
    fn range(&self) -> (f64, f64) {
        if let Some(r) = self.y_range {
            return r;
        }
        let (lo, hi) =
            super::decimate::padded_range(self.series.iter().map(|s| s.points.as_slice()));
        let entries = self.series.iter().filter(|s| !s.label.is_empty()).count();
        let upper = matches!(
            self.legend,
            SeriesLabelPosition::UpperRight
                | SeriesLabelPosition::UpperLeft
                | SeriesLabelPosition::UpperMiddle
        );
        if upper && entries > 0 {
            (lo, hi + (hi - lo) * (0.04 + 0.07 * entries as f64))
        } else {
            (lo, hi)
        }
    }
}

/// A figure: a title, a subtitle naming the run, and panels stacked over one x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    /// File stem of the outputs (`NAME.png`, `NAME.svg`).
    pub name: String,
    /// The figure's title.
    pub title: String,
    /// The subtitle (the run it shows).
    pub subtitle: String,
    /// The x axis description (under the last panel).
    pub x_label: String,
    /// The x range shared by every panel.
    pub x_range: (f64, f64),
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
}

/// Something that draws itself on a plotters drawing area of any backend.
pub trait Draw {
    /// File stem of the outputs.
    fn name(&self) -> &str;
    /// Draws the whole figure on `root`, its text prepared with `txt`.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, txt: Txt) -> Result<()>;
}

/// Maps a plotters error (generic over the backend, and not `'static`, so it cannot be an
/// anyhow source) into anyhow with its message.
pub trait DrawCtx<T> {
    /// The result, a drawing error turned into an anyhow error with its message.
    fn drawn(self) -> Result<T>;
}

impl<T, E: std::fmt::Display> DrawCtx<T> for std::result::Result<T, E> {
    fn drawn(self) -> Result<T> {
        self.map_err(|e| anyhow!("drawing failed: {e}"))
    }
}

impl Draw for Figure {
    fn name(&self) -> &str {
        &self.name
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, txt: Txt) -> Result<()> {
        let sz = Sizes::for_dim(root.dim_in_pixel());
        let body = header(root, &self.title, &self.subtitle, &sz, txt)?;
        let areas = body.split_evenly((self.panels.len().max(1), 1));
        let last = self.panels.len().saturating_sub(1);
        for (i, (area, panel)) in areas.iter().zip(&self.panels).enumerate() {
            let x_label = (i == last).then_some(self.x_label.as_str());
            draw_panel(area, panel, self.x_range, x_label, &sz, txt)?;
        }
        Ok(())
    }
}

/// Saves `fig` as DIR/NAME.png and DIR/NAME.svg (each atomically); returns both paths.
pub fn save<F: Draw>(fig: &F, dir: &Path, dim: (u32, u32)) -> Result<[PathBuf; 2]> {
    font::ensure_registered()?;
    let png = dir.join(format!("{}.png", fig.name()));
    let svg = dir.join(format!("{}.svg", fig.name()));
    save_png(fig, &png, dim).with_context(|| format!("writing {}", png.display()))?;
    let mut text = String::new();
    {
        let root = SVGBackend::with_string(&mut text, dim).into_drawing_area();
        fig.draw(&root, Txt { bitmap: false })?;
        root.present().drawn()?;
    }
    cpsloop_runtime::output::write_atomic(&svg, text.as_bytes())?;
    Ok([png, svg])
}

fn save_png<F: Draw>(fig: &F, path: &Path, dim: (u32, u32)) -> Result<()> {
    // The encoder picks the format by extension, so the temporary ends in `.png` too.
    let tmp = path.with_file_name(format!(".{}.{}.tmp.png", fig.name(), std::process::id()));
    let res = (|| -> Result<()> {
        {
            let root = BitMapBackend::new(&tmp, dim).into_drawing_area();
            fig.draw(&root, Txt { bitmap: true })?;
            root.present().drawn()?;
        }
        std::fs::rename(&tmp, path)
            .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
    })();
    if res.is_err() {
        let _ = std::fs::remove_file(&tmp);
    }
    res
}

#[cfg(test)]
mod tests;
