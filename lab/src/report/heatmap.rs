//! Heatmaps of a value over a regular 2-D grid (basin-of-attraction maps): cells coloured on
//! a linear or log10 viridis scale with a colour bar, diverged cells drawn in red and marked
//! with a white ×; or a two-colour map (converged / diverged) with a legend.

use anyhow::Result;
use plotters::coord::Shift;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use super::font::FAMILY;
use super::plot::{header, tick, tick_log10, Draw, DrawCtx, Sizes, Txt};

/// The colour of diverged cells (outside the viridis range).
pub const DIVERGED: RGBColor = RGBColor(214, 39, 40);
/// The colour of cells that did not diverge on a two-colour map.
pub const CONVERGED: RGBColor = RGBColor(31, 119, 180);
/// The colour of cells without a value.
pub const MISSING: RGBColor = RGBColor(200, 200, 200);

/// What one grid cell holds.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) enum CellValue {
    Value(f64),
    Diverged,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ColourScale {
    Linear,
    /// Colours by log10 of the value (values ≤ 0 take the lowest colour).
    Log10,
    /// Two colours: every value is a run that did not diverge, drawn in [`CONVERGED`].
    TwoColour,
}

/// A heatmap: `cells[i * ys.len() + j]` sits at (xs[i], ys[j]).
#[derive(Debug, Clone, PartialEq)]
pub struct Heatmap {
    /// File stem of the outputs.
    pub(crate) name: String,
    pub(crate) title: String,
    pub(crate) subtitle: String,
    pub(crate) x_label: String,
    pub(crate) y_label: String,
    pub(crate) xs: Vec<f64>,
    pub(crate) ys: Vec<f64>,
    pub(crate) cells: Vec<CellValue>,
    pub(crate) scale: ColourScale,
    /// Label of the colour bar (of the swatch of cells that did not diverge, two-colour map).
    pub(crate) bar_label: String,
}

/// Viridis (matplotlib's perceptually uniform map) at t ∈ [0, 1], interpolated between nine
/// of its stops.
pub fn viridis(t: f64) -> RGBColor {
    const STOPS: [(u8, u8, u8); 9] = [
        (68, 1, 84),
        (71, 44, 122),
        (59, 81, 139),
        (44, 113, 142),
        (33, 144, 141),
        (39, 173, 129),
        (92, 200, 99),
        (170, 220, 50),
        (253, 231, 37),
    ];
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.0
    };
    let h = t * (STOPS.len() - 1) as f64;
    let k = (h.floor() as usize).min(STOPS.len() - 2);
    let f = h - k as f64;
    let mix = |a: u8, b: u8| (a as f64 + f * (b as f64 - a as f64)).round() as u8;
    let (a, b) = (STOPS[k], STOPS[k + 1]);
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

impl Heatmap {
    fn scaled(&self, v: f64) -> Option<f64> {
        match self.scale {
            ColourScale::Log10 if v > 0.0 => Some(v.log10()),
            ColourScale::Log10 => None,
            _ => v.is_finite().then_some(v),
        }
    }

    /// The colour bar's range in scale units (log10 for a log scale); None when no cell has
    /// a value to colour.
    pub(crate) fn range(&self) -> Option<(f64, f64)> {
        let vals = self.cells.iter().filter_map(|c| match c {
            CellValue::Value(v) => self.scaled(*v),
            CellValue::Diverged => None,
        });
        let (lo, hi) = vals.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if lo > hi {
            return None;
        }
        if hi - lo < 1e-12 * hi.abs().max(1.0) {
            return Some((lo - 0.5, hi + 0.5));
        }
        Some((lo, hi))
    }

    /// The fill of one cell.
    pub(crate) fn colour(&self, cell: CellValue) -> RGBColor {
        match (cell, self.scale) {
            (CellValue::Diverged, _) => DIVERGED,
            (CellValue::Value(_), ColourScale::TwoColour) => CONVERGED,
            (CellValue::Value(v), _) => match (self.scaled(v), self.range()) {
                (Some(s), Some((lo, hi))) => viridis((s - lo) / (hi - lo)),
                (None, Some(_)) => viridis(0.0),
                _ => MISSING,
            },
        }
    }

    fn bar_tick(&self, v: f64) -> String {
        match self.scale {
            ColourScale::Log10 => tick_log10(v),
            _ => tick(v),
        }
    }
}

/// The half-width of a cell around each of `v` (evenly spaced) and the padded axis range.
fn axis(v: &[f64]) -> (f64, (f64, f64)) {
    let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let half = if v.len() > 1 && hi > lo {
        0.5 * (hi - lo) / (v.len() - 1) as f64
    } else {
        0.5
    };
    (half, (lo - half, hi + half))
}

impl Draw for Heatmap {
    fn name(&self) -> &str {
        &self.name
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>, txt: Txt) -> Result<()> {
        let sz = Sizes::for_dim(root.dim_in_pixel());
        let body = header(root, &self.title, &self.subtitle, &sz, txt)?;
        let (w, _) = body.dim_in_pixel();
        let bar_w = (sz.tick * 5.0 + sz.desc + 60.0) as u32;
        let (main, bar) = body.split_horizontally(w.saturating_sub(bar_w));
        let x_area = (sz.tick + sz.desc + 22.0) as u32;
        let (hx, (x0, x1)) = axis(&self.xs);
        let (hy, (y0, y1)) = axis(&self.ys);
        let mut chart = ChartBuilder::on(&main)
            .margin_top(10)
            .margin_left(12)
            .margin_right(16)
            .margin_bottom(4)
            .x_label_area_size(x_area)
            .y_label_area_size((sz.tick * 4.0 + sz.desc + 12.0) as u32)
            .build_cartesian_2d(x0..x1, y0..y1)
            .drawn()?;
        let fmt = |v: &f64| tick(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(9)
            .y_labels(9)
            .x_label_formatter(&fmt)
            .y_label_formatter(&fmt)
            .label_style((FAMILY, sz.tick).into_font())
            .axis_desc_style((FAMILY, sz.desc).into_font())
            .x_desc(txt.s(&self.x_label))
            .y_desc(txt.s(&self.y_label))
            .draw()
            .drawn()?;
        let ny = self.ys.len();
        let at = |k: usize| (self.xs[k / ny], self.ys[k % ny]);
        chart
            .draw_series(self.cells.iter().enumerate().map(|(k, &c)| {
                let (x, y) = at(k);
                Rectangle::new(
                    [(x - hx, y - hy), (x + hx, y + hy)],
                    self.colour(c).filled(),
                )
            }))
            .drawn()?;
        // The cross spans about half a cell.
        let (pw, _) = chart.plotting_area().dim_in_pixel();
        let cell_px = pw as f64 / self.xs.len().max(1) as f64;
        let cross = ((cell_px * 0.25) as i32).clamp(2, 40);
        let stroke = ((cell_px / 18.0) as u32).clamp(1, 5);
        chart
            .draw_series(
                self.cells
                    .iter()
                    .enumerate()
                    .filter(|(_, c)| matches!(c, CellValue::Diverged))
                    .map(|(k, _)| Cross::new(at(k), cross, WHITE.stroke_width(stroke))),
            )
            .drawn()?;
        match self.scale {
            ColourScale::TwoColour => self.draw_legend(&bar, &sz, txt),
            _ => self.draw_bar(&bar, &sz, txt, x_area),
        }
    }
}

impl Heatmap {
    fn draw_bar<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        sz: &Sizes,
        txt: Txt,
        x_area: u32,
    ) -> Result<()> {
        let Some((lo, hi)) = self.range() else {
            return self.draw_legend(area, sz, txt);
        };
        let mut chart = ChartBuilder::on(area)
            .margin_top(10)
            .margin_bottom(4 + x_area as i32)
            .margin_right(4)
            .right_y_label_area_size((sz.tick * 3.6 + sz.desc + 10.0) as u32)
            .build_cartesian_2d(0.0..1.0, lo..hi)
            .drawn()?;
        let fmt = |v: &f64| self.bar_tick(*v);
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(0)
            .y_labels(7)
            .y_label_formatter(&fmt)
            .label_style((FAMILY, sz.tick).into_font())
            .axis_desc_style((FAMILY, sz.desc).into_font())
            .y_desc(txt.s(&self.bar_label))
            .draw()
            .drawn()?;
        const STEPS: usize = 128;
        let dv = (hi - lo) / STEPS as f64;
        chart
            .draw_series((0..STEPS).map(|k| {
                let v = lo + k as f64 * dv;
                Rectangle::new(
                    [(0.0, v), (1.0, v + dv)],
                    viridis(k as f64 / (STEPS - 1) as f64).filled(),
                )
            }))
            .drawn()?;
        Ok(())
    }

    /// Swatches naming the colours (two-colour maps, or a map whose every cell diverged).
    fn draw_legend<DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, Shift>,
        sz: &Sizes,
        txt: Txt,
    ) -> Result<()> {
        let box_px = (sz.legend * 1.2) as i32;
        let style = (FAMILY, sz.legend)
            .into_font()
            .color(&BLACK)
            .pos(Pos::new(HPos::Left, VPos::Center));
        let entries = [
            (CONVERGED, self.bar_label.as_str()),
            (DIVERGED, "diverged ×"),
        ];
        for (k, (colour, label)) in entries.iter().enumerate() {
            let y = 30 + k as i32 * (box_px + 16);
            area.draw(&Rectangle::new(
                [(6, y), (6 + box_px, y + box_px)],
                colour.filled(),
            ))
            .drawn()?;
            area.draw(&Text::new(
                txt.s(label),
                (14 + box_px, y + box_px / 2),
                style.clone(),
            ))
            .drawn()?;
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(cells: Vec<CellValue>, scale: ColourScale) -> Heatmap {
        Heatmap {
            name: "t".into(),
            title: "t".into(),
            subtitle: String::new(),
            x_label: "x1".into(),
            y_label: "x2".into(),
            xs: vec![0.0, 1.0],
            ys: vec![0.0, 1.0],
            cells,
            scale,
            bar_label: "v".into(),
        }
    }

    #[test]
    fn viridis_runs_from_purple_to_yellow() {
        assert_eq!(viridis(0.0), RGBColor(68, 1, 84));
        assert_eq!(viridis(1.0), RGBColor(253, 231, 37));
        assert_eq!(viridis(0.5), RGBColor(33, 144, 141));
        assert_eq!(viridis(f64::NAN), viridis(0.0));
        assert_eq!(viridis(2.0), viridis(1.0));
    }

    #[test]
    fn log_scale_ranges_over_positive_values_and_diverged_cells_are_red() {
        use CellValue::*;
        let h = map(
            vec![Value(0.001), Value(0.1), Value(0.0), Diverged],
            ColourScale::Log10,
        );
        let (lo, hi) = h.range().unwrap();
        assert!((lo + 3.0).abs() < 1e-12 && (hi + 1.0).abs() < 1e-12);
        assert_eq!(h.colour(Value(0.001)), viridis(0.0));
        assert_eq!(h.colour(Value(0.1)), viridis(1.0));
        assert_eq!(h.colour(Value(0.0)), viridis(0.0));
        assert_eq!(h.colour(Diverged), DIVERGED);
        let all = map(vec![Diverged; 4], ColourScale::Linear);
        assert_eq!(all.range(), None);
        let flat = map(vec![Value(5.0); 4], ColourScale::Linear);
        assert_eq!(flat.range(), Some((4.5, 5.5)));
        assert_eq!(
            map(vec![Value(5.0); 4], ColourScale::TwoColour).colour(Value(5.0)),
            CONVERGED
        );
    }
}
