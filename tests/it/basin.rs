//! `cpsloop basin`: maps on a 3×3 grid — files, CSV rows and the counts in basin.md.

use std::collections::BTreeSet;
use std::path::Path;
use std::process::{Command, Output};

fn basin(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_cpsloop"))
        .arg("basin")
        .args(args)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap()
}

#[test]
fn a_three_by_three_map_per_controller() {
    // Two jobs: both CPUs.
    let _machine = crate::support::sharing_the_machine();
    let tmp = tempfile::TempDir::new().unwrap();
    let out = tmp.path().join("b");
    // 5 s: long enough for x(0) = (2, 0) to diverge under the paper attack with the paper gains.
    let o = basin(
        &[
            "--preset",
            "paper",
            "--controller",
            "paper,baseline",
            "--attack",
            "paper",
            "--steps",
            "5000",
            "--grid",
            "3",
            "--x1",
            "0:2",
            "--x2=-1:0",
            "--jobs",
            "2",
        ],
        &out,
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));

    let csv = std::fs::read_to_string(out.join("basin.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "x1,x2,preset,controller,diverged,transmissions,band,iae"
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    assert_eq!(rows.len(), 18);
    let md = std::fs::read_to_string(out.join("basin.md")).unwrap();
    for controller in ["paper", "baseline"] {
        let map: Vec<&Vec<&str>> = rows.iter().filter(|r| r[3] == controller).collect();
        assert_eq!(map.len(), 9, "{controller}");
        assert!(map.iter().all(|r| r[2] == "paper"));
        let xs: BTreeSet<(String, String)> = map
            .iter()
            .map(|r| (r[0].to_string(), r[1].to_string()))
            .collect();
        let mut expect = BTreeSet::new();
        for x1 in ["0", "1", "2"] {
            for x2 in ["-1", "-0.5", "0"] {
                expect.insert((x1.to_string(), x2.to_string()));
            }
        }
        assert_eq!(xs, expect, "{controller}");
        let diverged = map.iter().filter(|r| r[4] == "true").count();
        let line = format!("- paper / {controller}: {diverged} of 9 starts diverged;");
        assert!(md.contains(&line), "{line} not in\n{md}");
        let row = format!("| paper | {controller} | paper | switching | 1 | 9 | {diverged} (");
        assert!(md.contains(&row), "{row} not in\n{md}");
        for metric in ["transmissions", "band", "divergence"] {
            let stem = out.join(format!("basin-paper-{controller}-{metric}"));
            let png = std::fs::read(stem.with_extension("png")).unwrap();
            assert!(png.len() > 1000 && png.starts_with(b"\x89PNG\r\n\x1a\n"));
            let svg = std::fs::read_to_string(stem.with_extension("svg")).unwrap();
            assert!(svg.trim_start().starts_with("<svg"), "{metric}");
            assert!(svg.trim_end().ends_with("</svg>"));
            assert!(svg.contains(&format!("controller {controller}, attack paper")));
            assert!(svg.contains(&format!("{diverged} of 9 diverged")));
            assert!(svg.contains("3×3 grid"));
        }
    }
    // (2, 0) diverges with the paper controller, (0, −0.5) does not.
    let paper = |x1: &str, x2: &str| {
        rows.iter()
            .find(|r| r[3] == "paper" && r[0] == x1 && r[1] == x2)
            .unwrap()[4]
    };
    assert_eq!(paper("2", "0"), "true");
    assert_eq!(paper("0", "-0.5"), "false");
}

#[test]
fn other_orders_and_bad_ranges_are_refused_by_name() {
    let tmp = tempfile::TempDir::new().unwrap();
    let out = tmp.path().join("b");
    let scenario = concat!(env!("CARGO_MANIFEST_DIR"), "/scenarios/order3.toml");
    for (args, needle) in [
        (
            &["--scenario", scenario][..],
            "plant of order 2; this scenario has order 3",
        ),
        (&["--x1", "2:-2"][..], "--x1 \"2:-2\": expected LO:HI"),
        (&["--grid", "1"][..], "--grid 1: from 2 to 1000"),
        (
            &["--controller", "paper,none"][..],
            "--controller: `none` is not one of",
        ),
    ] {
        let o = basin(args, &out);
        assert!(!o.status.success(), "{args:?}");
        let err = String::from_utf8_lossy(&o.stderr);
        assert!(err.contains(needle), "{args:?}: {err}");
    }
    assert!(!out.exists(), "nothing is written for refused options");
}
