//! `cpsloop bench --check FILE`: compares this run with a saved `bench.json`, as p50 ratios
//! against a floor of the same run (so that the machine's speed and load cancel), and flags
//! the ratios that grew beyond a tolerance. Pure: two reports in, rows out.
//!
//! The ratios compared:
//! - per lockstep strategy (pure spin, capped, is skipped: it measures the scheduler):
//!   loop / iceoryx2 floor (the loop's own overhead) and iceoryx2 floor / UDS floor (the
//!   project's ports and wait strategies against the kernel's datagrams);
//! - per payload size of the sweep: iceoryx2 / UDS round trip.

use std::fmt::Write;

use super::report::{ratio, BenchReport};

/// One compared ratio.
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRow {
    /// The ratio's name (`hybrid: loop / floor iceoryx2`).
    pub what: String,
    /// Its value in the baseline.
    pub before: Option<f64>,
    /// Its value in this run.
    pub after: Option<f64>,
    /// How it changed.
    pub verdict: Verdict,
}

/// How a ratio changed against the baseline.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// Within the tolerance.
    Ok,
    /// Smaller than before by more than the tolerance.
    Better,
    /// Larger than before by more than the tolerance.
    Regressed,
    /// Measured in only one of the two runs (or failed in one).
    Missing,
}

impl Verdict {
    /// The verdict as the table writes it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Ok => "ok",
            Self::Better => "better",
            Self::Regressed => "REGRESSED",
            Self::Missing => "missing",
        }
    }
}

/// Verdict on one ratio; `tolerance` is a fraction (0.25 = 25 %).
pub(crate) fn judge(before: Option<f64>, after: Option<f64>, tolerance: f64) -> Verdict {
    match (before, after) {
        (Some(b), Some(a)) if a > b * (1.0 + tolerance) => Verdict::Regressed,
        (Some(b), Some(a)) if a * (1.0 + tolerance) < b => Verdict::Better,
        (Some(_), Some(_)) => Verdict::Ok,
        _ => Verdict::Missing,
    }
}

/// The named p50 ratios of one report.
pub(crate) fn ratios(r: &BenchReport) -> Vec<(String, Option<f64>)> {
    let p50 = |l: &super::report::LoopResult| l.latency.map(|s| s.p50);
    let mut out = Vec::new();
    for row in r.lockstep.iter().filter(|row| !row.capped) {
        let w = &row.strategy;
        out.push((
            format!("{w}: loop / floor iceoryx2"),
            ratio(p50(&row.real_loop), p50(&row.floor_iceoryx2)),
        ));
        out.push((
            format!("{w}: floor iceoryx2 / floor UDS"),
            ratio(p50(&row.floor_iceoryx2), p50(&row.floor_uds)),
        ));
    }
    for p in &r.payload {
        out.push((
            format!("payload {} B ({}): iceoryx2 / UDS", p.bytes, p.strategy),
            ratio(p50(&p.iceoryx2), p50(&p.uds)),
        ));
    }
    out
}

/// Every ratio of either report, before against after (in the order of `after`, then those
/// only `before` has).
pub fn compare(before: &BenchReport, after: &BenchReport, tolerance: f64) -> Vec<CheckRow> {
    let b = ratios(before);
    let a = ratios(after);
    let find = |list: &[(String, Option<f64>)], what: &str| {
        list.iter().find(|(w, _)| w == what).and_then(|(_, v)| *v)
    };
    let mut rows: Vec<CheckRow> = a
        .iter()
        .map(|(what, after)| {
            let before = find(&b, what);
            CheckRow {
                what: what.clone(),
                before,
                after: *after,
                verdict: judge(before, *after, tolerance),
            }
        })
        .collect();
    for (what, before) in b.iter().filter(|(w, _)| !a.iter().any(|(x, _)| x == w)) {
        rows.push(CheckRow {
            what: what.clone(),
            before: *before,
            after: None,
            verdict: Verdict::Missing,
        });
    }
    rows
}

/// How many rows regressed.
pub fn regressions(rows: &[CheckRow]) -> usize {
    rows.iter()
        .filter(|r| r.verdict == Verdict::Regressed)
        .count()
}

/// The comparison as a Markdown table.
pub fn markdown(rows: &[CheckRow], baseline: &str, tolerance: f64) -> String {
    let cell = |v: Option<f64>| v.map_or("–".into(), |v| format!("{v:.2}×"));
    let mut s = String::new();
    let _ = writeln!(
        s,
        "## Check against {baseline} (p50 ratios, tolerance {:.0} %)\n",
        tolerance * 100.0
    );
    let _ = writeln!(s, "| ratio | before | after | verdict |\n|---|---|---|---|");
    for r in rows {
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} |",
            r.what,
            cell(r.before),
            cell(r.after),
            r.verdict.name()
        );
    }
    let n = regressions(rows);
    let _ = writeln!(
        s,
        "\n{}",
        if n == 0 {
            "No ratio regressed beyond the tolerance.".to_string()
        } else {
            format!("{n} ratio(s) regressed beyond the tolerance.")
        }
    );
    s
}

#[cfg(test)]
mod tests {
    use super::super::report::fixture::{self, at};
    use super::super::report::{LoopResult, PayloadRow};
    use super::*;

    /// A report with one hybrid row (loop, iceoryx2 floor, UDS floor p50), a capped spin row
    /// and one payload size (iceoryx2, UDS p50).
    fn report(real: u64, iox: u64, uds: u64, big: (u64, u64)) -> BenchReport {
        let one = |p50| at(p50, 2 * p50);
        fixture::report(
            vec![
                fixture::strategy("hybrid", false, one(real), one(iox), one(uds)),
                fixture::strategy("spin", true, one(1), one(1), one(1)),
            ],
            vec![PayloadRow {
                bytes: 262_144,
                strategy: "hybrid".into(),
                steps: 10,
                iceoryx2: one(big.0),
                uds: one(big.1),
                uds_over_iceoryx2_p50: None,
                uds_over_iceoryx2_p99: None,
            }],
        )
    }

    #[test]
    fn a_slower_machine_is_no_regression_but_a_slower_loop_is() {
        let before = report(20_000, 10_000, 12_000, (20_000, 200_000));
        // Everything twice as slow (a loaded machine): every ratio stays.
        let slower = report(40_000, 20_000, 24_000, (40_000, 400_000));
        let rows = compare(&before, &slower, 0.25);
        assert_eq!(rows.len(), 3, "{rows:?}");
        assert!(rows.iter().all(|r| r.verdict == Verdict::Ok), "{rows:?}");
        assert_eq!(regressions(&rows), 0);
        // The loop alone 40 % slower against the same floor; zero-copy at 256 KiB worse too.
        let worse = report(28_000, 10_000, 12_000, (40_000, 200_000));
        let rows = compare(&before, &worse, 0.25);
        let verdict = |what: &str| rows.iter().find(|r| r.what == what).map(|r| r.verdict);
        assert_eq!(
            verdict("hybrid: loop / floor iceoryx2"),
            Some(Verdict::Regressed)
        );
        assert_eq!(
            verdict("hybrid: floor iceoryx2 / floor UDS"),
            Some(Verdict::Ok)
        );
        assert_eq!(
            verdict("payload 262144 B (hybrid): iceoryx2 / UDS"),
            Some(Verdict::Regressed)
        );
        assert_eq!(regressions(&rows), 2);
        let md = markdown(&rows, "base.json", 0.25);
        assert!(md.contains("| hybrid: loop / floor iceoryx2 | 2.00× | 2.80× | REGRESSED |"));
        assert!(md.contains("2 ratio(s) regressed"));
    }

    #[test]
    fn within_the_tolerance_is_ok_faster_is_better_and_absent_is_missing() {
        assert_eq!(judge(Some(1.0), Some(1.2), 0.25), Verdict::Ok);
        assert_eq!(judge(Some(1.0), Some(1.3), 0.25), Verdict::Regressed);
        assert_eq!(judge(Some(1.0), Some(0.7), 0.25), Verdict::Better);
        assert_eq!(judge(None, Some(0.7), 0.25), Verdict::Missing);
        let before = report(20_000, 10_000, 12_000, (20_000, 200_000));
        let mut after = before.clone();
        after.payload.clear();
        after.lockstep[0].floor_uds = LoopResult::failed(10, "x".into());
        let rows = compare(&before, &after, 0.25);
        let missing: Vec<&str> = rows
            .iter()
            .filter(|r| r.verdict == Verdict::Missing)
            .map(|r| r.what.as_str())
            .collect();
        assert_eq!(
            missing,
            [
                "hybrid: floor iceoryx2 / floor UDS",
                "payload 262144 B (hybrid): iceoryx2 / UDS"
            ]
        );
        assert_eq!(regressions(&rows), 0);
    }
}
