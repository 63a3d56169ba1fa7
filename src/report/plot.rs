//! A small figure model (stacked panels of line, stem and dot series over a shared time axis)
//! and its drawing with plotters, saved as PNG and SVG, each written atomically.

use std::path::{Path, PathBuf};

use anyhow::{anyhow, Context, Result};
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font::{self, FAMILY};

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
    Line,
    /// A thin line (for dense or background signals).
    Thin,
    /// A dashed line (to tell apart signals that overlap).
    Dashed,
    /// A vertical stem from the panel's floor to each point, with a dot on top.
    Stem,
    Dots,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend text (empty: not in the legend).
    pub label: String,
    pub color: RGBColor,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

impl Series {
    pub fn new(label: impl Into<String>, color: RGBColor, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            color,
            points,
            style: Style::Line,
        }
    }

    pub fn styled(mut self, style: Style) -> Self {
        self.style = style;
        self
    }
}

/// How the y values of a panel are labelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum YAxis {
    Linear,
    /// The points hold log10 of the value; ticks are labelled with the value.
    Log10,
    /// Only integer ticks are labelled (a mode index).
    Integer,
}

/// One chart of a figure.
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    pub y_label: String,
    pub series: Vec<Series>,
    pub y_axis: YAxis,
    /// Fixed y range; by default the padded range of the data.
    pub y_range: Option<(f64, f64)>,
    pub legend: SeriesLabelPosition,
}

impl Panel {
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
    pub title: String,
    pub subtitle: String,
    pub x_label: String,
    pub x_range: (f64, f64),
    pub panels: Vec<Panel>,
}

/// How text is prepared for a backend. plotters' bitmap text (ab_glyph) places every glyph
/// at the pen position and ignores its side bearing, so a combining mark (the hat of φ̂, the
/// caron of x̌), which has no advance, lands after its letter; drawn *before* the letter it
/// lands on it. SVG text is laid out by the viewer and keeps the normal order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Txt {
    pub bitmap: bool,
}

impl Txt {
    pub fn s(&self, text: &str) -> String {
        if self.bitmap {
            marks_first(text)
        } else {
            text.to_string()
        }
    }
}

/// Moves each combining diacritical mark (U+0300–U+036F) before the character it follows.
pub fn marks_first(text: &str) -> String {
    let mut out: Vec<char> = Vec::with_capacity(text.len());
    for c in text.chars() {
        if ('\u{300}'..='\u{36f}').contains(&c) && !out.is_empty() {
            let at = out.len() - 1;
            out.insert(at, c);
        } else {
            out.push(c);
        }
    }
    out.into_iter().collect()
}

/// Something that draws itself on a plotters drawing area of any backend.
pub trait Draw {
    fn name(&self) -> &str;
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, txt: Txt) -> Result<()>;
}

/// Maps a plotters error (generic over the backend, and not `'static`, so it cannot be an
/// anyhow source) into anyhow with its message.
pub trait DrawCtx<T> {
    fn drawn(self) -> Result<T>;
}

impl<T, E: std::fmt::Display> DrawCtx<T> for std::result::Result<T, E> {
    fn drawn(self) -> Result<T> {
        self.map_err(|e| anyhow!("drawing failed: {e}"))
    }
}

/// Text sizes for an image of `dim` pixels (tuned at 1200×800, scaled down with the image).
#[derive(Debug, Clone, Copy)]
pub struct Sizes {
    pub title: f64,
    pub subtitle: f64,
    pub desc: f64,
    pub tick: f64,
    pub legend: f64,
    pub line: u32,
}

impl Sizes {
    pub fn for_dim(dim: (u32, u32)) -> Self {
        let s = (dim.0 as f64 / 1200.0)
            .min(dim.1 as f64 / 800.0)
            .clamp(0.4, 3.0);
        Self {
            title: 28.0 * s,
            subtitle: 17.0 * s,
            desc: 20.0 * s,
            tick: 17.0 * s,
            legend: 18.5 * s,
            line: ((2.0 * s).round() as u32).max(1),
        }
    }

    /// Pixels taken by the title and subtitle.
    pub fn header(&self) -> u32 {
        (self.title + self.subtitle + 26.0) as u32
    }
}

/// Draws the title and subtitle; returns the area below them.
pub fn header<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    title: &str,
    subtitle: &str,
    sz: &Sizes,
    txt: Txt,
) -> Result<DrawingArea<DB, Shift>> {
    root.fill(&WHITE).drawn()?;
    let (w, _) = root.dim_in_pixel();
    let centre = Pos::new(HPos::Center, VPos::Top);
    let style = |px: f64, c: &RGBColor| (FAMILY, px).into_font().color(c).pos(centre);
    root.draw(&Text::new(
        txt.s(title),
        (w as i32 / 2, 8),
        style(sz.title, &BLACK),
    ))
    .drawn()?;
    root.draw(&Text::new(
        txt.s(subtitle),
        (w as i32 / 2, (sz.title + 14.0) as i32),
        style(sz.subtitle, &RGBColor(70, 70, 70)),
    ))
    .drawn()?;
    Ok(root.margin(sz.header(), 0, 0, 0))
}

/// A tick label: short, without float noise.
pub fn tick(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e6).contains(&a) {
        return format!("{v:.1e}");
    }
    let s = format!("{v:.4}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" {
        "0".into()
    } else {
        s.to_string()
    }
}

/// A tick label of a log10 axis: the value 10^v.
pub fn tick_log10(v: f64) -> String {
    tick(10f64.powf(v))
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

fn draw_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    panel: &Panel,
    (x0, x1): (f64, f64),
    x_label: Option<&str>,
    sz: &Sizes,
    txt: Txt,
) -> Result<()> {
    let (y0, y1) = panel.range();
    let x_area = if x_label.is_some() {
        sz.tick + sz.desc + 22.0
    } else {
        sz.tick + 12.0
    };
    let mut chart = ChartBuilder::on(area)
        .margin_top(6)
        .margin_left(12)
        .margin_right(28)
        .margin_bottom(4)
        .x_label_area_size(x_area as u32)
        .y_label_area_size((sz.tick * 4.2 + sz.desc + 12.0) as u32)
        .build_cartesian_2d(x0..x1, y0..y1)
        .drawn()?;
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
    mesh.draw().drawn()?;

    let width = sz.line;
    for s in &panel.series {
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
    crate::output::write_atomic(&svg, text.as_bytes())?;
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
mod tests {
    use super::*;

    #[test]
    fn ticks_are_short() {
        assert_eq!(tick(0.30000000000000004), "0.3");
        assert_eq!(tick(-2.0), "-2");
        assert_eq!(tick(-0.00001), "-1.0e-5");
        assert_eq!(tick(2500000.0), "2.5e6");
        assert_eq!(tick(100000.0), "100000");
        assert_eq!(tick_log10(-3.0), "0.001");
        assert_eq!(tick_log10(1.0), "10");
    }

    #[test]
    fn combining_marks_move_before_their_letter_for_bitmaps_only() {
        assert_eq!(marks_first("x\u{30c}₁ φ\u{302}"), "\u{30c}x₁ \u{302}φ");
        assert_eq!(Txt { bitmap: false }.s("φ\u{302}"), "φ\u{302}");
        assert_eq!(Txt { bitmap: true }.s("φ\u{302}₁"), "\u{302}φ₁");
    }
}
