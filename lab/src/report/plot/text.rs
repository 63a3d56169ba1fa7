//! Text on a figure: how it is prepared for a backend, its sizes for an image size, the
//! title and subtitle, and tick labels.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::DrawCtx;
use crate::report::font::FAMILY;

/// How text is prepared for a backend. plotters' bitmap text (ab_glyph) places every glyph
/// at the pen position and ignores its side bearing, so a combining mark (the hat of φ̂, the
/// caron of x̌), which has no advance, lands after its letter; drawn *before* the letter it
/// lands on it. SVG text is laid out by the viewer and keeps the normal order.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Txt {
    /// True for a bitmap backend (marks drawn before their letter), false for SVG.
    pub bitmap: bool,
}

impl Txt {
    /// `text` as this backend needs it.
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

/// Text sizes for an image of `dim` pixels (tuned at 1200×800, scaled down with the image).
#[derive(Debug, Clone, Copy)]
pub(crate) struct Sizes {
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
pub(crate) fn header<DB: DrawingBackend>(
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
