//! The paper's figures, built from one run's trajectory (and, for Fig. 7, a baseline run).

use plotters::prelude::SeriesLabelPosition;

use super::baseline::Baseline;
use super::csv::Trajectory;
use super::decimate::{inter_event, min_max, one_per_cell, staircase};
use super::plot::{Figure, Panel, Series, Style, YAxis, PALETTE};
use cpsloop_runtime::summary::Summary;

/// Points kept per series (min/max pairs): far more than a figure has pixel columns.
const BUCKETS: usize = 1500;
const T_LABEL: &str = "time t [s]";
/// Up to this many inter-event times are drawn as stems, more as a scatter.
const STEMS_MAX: usize = 600;

fn sub(i: usize) -> String {
    const DIGITS: [char; 10] = ['₀', '₁', '₂', '₃', '₄', '₅', '₆', '₇', '₈', '₉'];
    i.to_string()
        .chars()
        .map(|c| c.to_digit(10).map_or(c, |d| DIGITS[d as usize]))
        .collect()
}

fn color(i: usize) -> plotters::style::RGBColor {
    PALETTE[i % PALETTE.len()]
}

fn x_range(t: &[f64]) -> (f64, f64) {
    let a = t.first().copied().unwrap_or(0.0);
    let b = t.last().copied().unwrap_or(1.0);
    if b > a {
        (a, b)
    } else {
        (a, a + 1.0)
    }
}

fn figure(
    name: &str,
    title: String,
    info: &Summary,
    tr: &Trajectory,
    panels: Vec<Panel>,
) -> Figure {
    Figure {
        name: name.into(),
        title,
        subtitle: info.describe(),
        x_label: T_LABEL.into(),
        x_range: x_range(&tr.t),
        panels,
    }
}

/// Fig. 1: the states x_i(t).
pub fn states(info: &Summary, tr: &Trajectory) -> Figure {
    let series = (0..tr.n)
        .map(|i| {
            Series::new(
                format!("x{}", sub(i + 1)),
                color(i),
                min_max(&tr.t, &tr.x[i], BUCKETS),
            )
        })
        .collect();
    figure(
        "fig1_states",
        "Fig. 1 — System states xᵢ(t)".into(),
        info,
        tr,
        vec![Panel::new("state xᵢ [–]", series)],
    )
}

/// Fig. 2: the attacked measurements x̌_i(t) the controller receives.
pub fn attacked(info: &Summary, tr: &Trajectory) -> Figure {
    let series = (0..tr.n)
        .map(|i| {
            Series::new(
                format!("x̌{}", sub(i + 1)),
                color(i),
                min_max(&tr.t, &tr.xa[i], BUCKETS),
            )
        })
        .collect();
    figure(
        "fig2_attacked_states",
        format!(
            "Fig. 2 — States under the sensor attack, x̌ᵢ(t) = (1 + aᵢ(t)) xᵢ(t)  (attack: {})",
            info.attack
        ),
        info,
        tr,
        vec![Panel::new("attacked measurement x̌ᵢ [–]", series)],
    )
}

/// Fig. 3: the adaptive laws φ̂_1 and Θ̂_i.
pub fn adaptive(info: &Summary, tr: &Trajectory) -> Figure {
    let mut series: Vec<Series> = (0..tr.n)
        .map(|i| {
            Series::new(
                format!("Θ̂{} (20)(80)", sub(i + 1)),
                color(i + 1),
                min_max(&tr.t, &tr.theta[i], BUCKETS),
            )
        })
        .collect();
    // φ̂_1 last, so that it stays visible where it overlaps a Θ̂_i.
    series.push(
        Series::new("φ̂₁ (55)", color(0), min_max(&tr.t, &tr.phi_hat1, BUCKETS))
            .styled(Style::Dashed),
    );
    figure(
        "fig3_adaptive_laws",
        "Fig. 3 — Adaptive laws φ̂₁(t) and Θ̂ᵢ(t)".into(),
        info,
        tr,
        vec![Panel::new("estimate [–]", series)],
    )
}

/// Fig. 4: the transmitted command v (held), the actuator output u_s, and the inter-event
/// times t_{k+1} − t_k at each event t_k (log scale).
pub fn control(info: &Summary, tr: &Trajectory) -> Figure {
    let (sx, sy) = staircase(&tr.t, &tr.v);
    let top = Panel::new(
        "control [actuator units]",
        vec![
            Series::new(
                "v(t) (transmitted, held)",
                color(0),
                min_max(&sx, &sy, BUCKETS),
            ),
            Series::new(
                "uₛ(t) (hysteresis output)",
                color(1),
                min_max(&tr.t, &tr.u_s, BUCKETS),
            ),
        ],
    );
    let events = tr.event_times();
    let gaps: Vec<(f64, f64)> = inter_event(&events)
        .into_iter()
        .filter(|&(_, g)| g > 0.0)
        .map(|(t, g)| (t, g.log10()))
        .collect();
    let gaps_range = gaps
        .iter()
        .map(|p| p.1)
        .fold((f64::MAX, f64::MIN), |(a, b), v| (a.min(v), b.max(v)));
    // Stems while they stay apart; a scatter (one mark per pixel cell) when events are dense.
    let marks = if gaps.len() <= STEMS_MAX {
        Series::new("tₖ₊₁ − tₖ at each event tₖ", color(2), gaps).styled(Style::Stem)
    } else {
        Series::new(
            "tₖ₊₁ − tₖ at each event tₖ",
            color(2),
            one_per_cell(&gaps, 1200, 400),
        )
        .styled(Style::Dots)
    };
    let mut bottom = Panel::new("inter-event time [s] (log)", vec![marks]);
    bottom.y_axis = YAxis::Log10;
    bottom.y_range = Some(log_range(&gaps_range));
    let steps = tr.len();
    figure(
        "fig4_control_and_events",
        format!(
            "Fig. 4 — Control input and inter-event times ({} transmissions in {} steps, {:.2} %)",
            events.len(),
            steps,
            100.0 * events.len() as f64 / steps.max(1) as f64
        ),
        info,
        tr,
        vec![top, bottom],
    )
}

/// A log10 y range around (min, max) of log values: 0.2 decade of padding, headroom for the
/// legend, and at least one whole decade inside so that one tick is labelled.
fn log_range(&(lo, hi): &(f64, f64)) -> (f64, f64) {
    if lo > hi {
        return (-4.0, 0.0);
    }
    let (mut lo, hi) = (lo - 0.2, hi + 0.2);
    if hi.floor() < lo {
        lo = lo.floor();
    }
    (lo, hi + 0.25 * (hi - lo))
}

/// Fig. 5: the disturbance observer Υ̂_1 and the auxiliary variable h_1.
pub fn observer(info: &Summary, tr: &Trajectory) -> Figure {
    let p1 = Panel::new(
        "Υ̂₁ [–]",
        vec![Series::new(
            "Υ̂₁ (observer (56))",
            color(4),
            min_max(&tr.t, &tr.upsilon1, BUCKETS),
        )],
    );
    let p2 = Panel::new(
        "h₁ [–]",
        vec![Series::new(
            "h₁ = žₙ − ξ₁ (48)",
            color(5),
            min_max(&tr.t, &tr.h1, BUCKETS),
        )],
    );
    figure(
        "fig5_observer",
        "Fig. 5 — Disturbance observer Υ̂₁(t) and auxiliary variable h₁(t)".into(),
        info,
        tr,
        vec![p1, p2],
    )
}

/// Fig. 6: the switching signal σ(t).
pub fn switching(info: &Summary, tr: &Trajectory) -> Figure {
    let (sx, sy) = staircase(&tr.t, &tr.sigma);
    let modes = tr.sigma.iter().copied().fold(1.0f64, f64::max);
    let mut p = Panel::new(
        "mode σ(t)",
        vec![Series::new(
            "σ(t)",
            color(0),
            sx.into_iter().zip(sy).collect(),
        )],
    );
    p.y_axis = YAxis::Integer;
    p.y_range = Some((0.5, modes + 0.5));
    figure(
        "fig6_switching_signal",
        "Fig. 6 — Switching signal σ(t)".into(),
        info,
        tr,
        vec![p],
    )
}

/// Fig. 7: the states under attack with the resilient controller and with the non-resilient
/// baseline, one panel per state.
pub fn versus_baseline(info: &Summary, tr: &Trajectory, base: &Baseline) -> Figure {
    let mut base_label = format!("baseline, non-resilient ({})", base.source);
    if let Some(t) = base.diverged_t {
        base_label += &format!(" — diverged at t = {t:.3} s");
    }
    let panels = (0..tr.n)
        .map(|i| {
            let mut series = vec![Series::new(
                format!("x{} resilient (this run)", sub(i + 1)),
                color(0),
                min_max(&tr.t, &tr.x[i], BUCKETS),
            )];
            if let Some(bx) = base.traj.x.get(i) {
                series.push(Series::new(
                    format!("x{} {base_label}", sub(i + 1)),
                    color(1),
                    min_max(&base.traj.t, bx, BUCKETS),
                ));
            }
            let mut p = Panel::new(format!("x{} [–]", sub(i + 1)), series);
            p.legend = SeriesLabelPosition::UpperRight;
            p
        })
        .collect();
    let (a0, a1) = x_range(&tr.t);
    let (b0, b1) = x_range(&base.traj.t);
    let mut fig = figure(
        "fig7_resilient_vs_baseline",
        format!(
            "Fig. 7 — States under attack: resilient scheme vs non-resilient baseline (attack: {})",
            info.attack
        ),
        info,
        tr,
        panels,
    );
    fig.x_range = (a0.min(b0), a1.max(b1));
    fig
}

/// Figs. 1–6 of a run.
pub fn run_figures(info: &Summary, tr: &Trajectory) -> Vec<Figure> {
    vec![
        states(info, tr),
        attacked(info, tr),
        adaptive(info, tr),
        control(info, tr),
        observer(info, tr),
        switching(info, tr),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn subscripts() {
        assert_eq!(sub(1), "₁");
        assert_eq!(sub(12), "₁₂");
    }
}
