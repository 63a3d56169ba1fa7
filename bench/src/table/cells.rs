//! The cells and rows every table of `bench.md` is made of (latencies in µs).

use std::fmt::Write;

use crate::report::{Hops, LoopResult, Stats};

/// Nanoseconds as µs with one decimal.
pub(super) fn us(ns: u64) -> String {
    format!("{:.1}", ns as f64 / 1000.0)
}

/// A ratio as `1.23×` (– when there is none).
pub(super) fn x(r: Option<f64>) -> String {
    r.map_or("–".into(), |v| format!("{v:.2}×"))
}

fn stats_cells(s: &Stats) -> String {
    format!(
        "{} | {} | {} | {} | {} | {}",
        s.count,
        us(s.p50),
        us(s.p90),
        us(s.p99),
        us(s.p999),
        us(s.max)
    )
}

/// One loop's round-trip row (or why it has none).
pub(super) fn loop_row(out: &mut String, strategy: &str, what: &str, r: &LoopResult) {
    let cells = match (&r.latency, &r.failure) {
        (Some(s), _) => stats_cells(s),
        (None, Some(f)) => format!("failed: {f} | | | | |"),
        (None, None) => "– | | | | |".into(),
    };
    let _ = writeln!(out, "| {strategy} | {what} | {cells} |");
}

/// One loop's hops row, p50 / p99 (none without hops).
pub(super) fn hop_row(out: &mut String, strategy: &str, what: &str, h: &Option<Hops>) {
    let Some(h) = h else { return };
    let c = |s: &Stats| format!("{} / {}", us(s.p50), us(s.p99));
    let _ = writeln!(
        out,
        "| {strategy} | {what} | {} | {} | {} | {} |",
        c(&h.plant_to_attacker),
        c(&h.attacker_to_controller),
        c(&h.controller_to_attacker),
        c(&h.attacker_to_plant)
    );
}

/// KiB as MiB with one decimal.
pub(super) fn kib(k: u64) -> String {
    format!("{:.1} MiB", k as f64 / 1024.0)
}
