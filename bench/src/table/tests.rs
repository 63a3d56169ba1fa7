//! `bench.md` rendered from made-up reports.

use super::markdown;
use crate::report::{fixture, LoopResult, PayloadRow, Stats};

#[test]
fn renders_rows_ratios_and_failures() {
    let ok = LoopResult {
        steps: 10,
        latency: Some(Stats {
            count: 10,
            p50: 18_400,
            p90: 20_000,
            p99: 30_000,
            p999: 40_000,
            max: 50_000,
        }),
        ..Default::default()
    };
    let mut row = fixture::strategy(
        "hybrid",
        false,
        ok.clone(),
        ok,
        LoopResult::failed(10, "peer silent".into()),
    );
    row.loop_over_floor_p50 = Some(1.0);
    row.loop_over_floor_p99 = Some(1.0);
    let md = markdown(&fixture::report(vec![row], Vec::new()));
    assert!(md.contains(
        "| hybrid | loop (3 roles + recorder) | 10 | 18.4 | 20.0 | 30.0 | 40.0 | 50.0 |"
    ));
    assert!(md.contains("| hybrid | floor Unix datagram | failed: peer silent"));
    assert!(md.contains("| hybrid | 1.00× | 1.00× | – | – |"));
    assert!(!md.contains("Payload sweep"));
}

#[test]
fn renders_the_payload_sweep_with_its_ratios() {
    let row = PayloadRow {
        bytes: 256 * 1024,
        strategy: "hybrid".into(),
        steps: 10,
        iceoryx2: fixture::at(30_000, 90_000),
        uds: fixture::at(150_000, 300_000),
        uds_over_iceoryx2_p50: Some(5.0),
        uds_over_iceoryx2_p99: Some(3.33),
    };
    let md = markdown(&fixture::report(Vec::new(), vec![row]));
    assert!(md.contains("| 256 KiB | iceoryx2 (zero-copy) | 10 | 30.0 | 30.0 | 90.0 |"));
    assert!(md.contains("| 256 KiB | 5.00× | 3.33× |"), "{md}");
}

#[test]
fn renders_realtime_rows_with_their_floor_and_failures() {
    use crate::report::{FloorRow, RealtimeRow};
    let ok = RealtimeRow {
        strategy: "event".into(),
        dt: 0.0005,
        steps: 100,
        steps_run: 99,
        complete: true,
        deadline_misses: Some(3),
        lost_frames: 2,
        latency: fixture::at(40_000, 90_000).latency,
        rate_hz: 2000.0,
        load: 2,
        scheduling: Some("plant=fifo:49,attacker=fifo:49,controller=fifo:49,launcher=other".into()),
        missing_steps: 1,
        cpu_percent: Some(41.25),
        floor: Some(FloorRow {
            over_budget: 4,
            periods: 200,
            p50_ns: 5_000,
            p99_ns: 60_000,
            max_ns: 250_000,
            scheduling: "fifo:49".into(),
            threads: 2,
            work_ns: 100_000,
            cpu_s: 0.01,
        }),
        ..RealtimeRow::default()
    };
    // A row of a bench.json from before the grid: its rate is its dt's.
    let old: RealtimeRow = serde_json::from_str(
        r#"{"strategy":"hybrid","dt":0.001,"steps":100,"steps_run":0,"complete":false,
            "diverged":false,"deadline_misses":null,"lost_frames":0,"rejected_frames":0,
            "latency":null,"failure":"peer silent"}"#,
    )
    .expect("an old realtime row");
    let mut report = fixture::report(Vec::new(), Vec::new());
    report.realtime = vec![ok, old];
    let md = markdown(&report);
    assert!(
        md.contains(
            "| 2000 Hz | 2 | event | 3/100 | 1 | 2 | 41.2 | fifo:49, launcher other | \
             40.0 / 90.0 / 90.0 | 4/200 | 60.0 | 250.0 | complete |"
        ),
        "{md}"
    );
    assert!(
        md.contains(
            "| 1000 Hz | 0 | hybrid | –/0 | 0 | 0 | – | – | – | – | – | – | failed: peer silent |"
        ),
        "{md}"
    );
    assert!(md.contains("(2 threads, one pinned per CPU"), "{md}");
    assert!(
        !md.contains("## Lockstep") && md.contains("No lockstep rows."),
        "{md}"
    );
}
