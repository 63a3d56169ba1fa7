//! Hostile recordings: every reader of a recording ends in a clean error naming the file, the
//! field, its value and what is allowed, or in a recording whose metadata and messages agree;
//! never a panic, an abort or a hang. A seeded mutator ([`mutants`]) runs a few thousand
//! cases per test run (`CPSLOOP_FUZZ_CASES=100000` for more; the `#[ignore]`d variant runs
//! 100000), and the crashes it and an outside tester found are named tests below it.

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::Path;
use std::sync::OnceLock;

use cpsloop_common::rng::SplitMix64;
use cpsloop_common::telemetry::write_csv_row;
use cpsloop_record::topics;
use cpsloop_record::Recording;

use crate::support::mcap_edit::{fix_crcs, Parts};
use crate::support::{cpsloop, ok};

/// A 60-step sim recording (zstd chunks, as written), made once per test binary.
fn original() -> &'static [u8] {
    static BYTES: OnceLock<Vec<u8>> = OnceLock::new();
    BYTES.get_or_init(|| {
        let dir = tempfile::tempdir().unwrap();
        let file = dir.path().join("sim.mcap");
        ok(&cpsloop(&[
            "sim",
            "--steps",
            "60",
            "--out",
            dir.path().join("sim").to_str().unwrap(),
            "--record",
            file.to_str().unwrap(),
        ]));
        std::fs::read(&file).unwrap()
    })
}

/// The original recording taken apart, and written again uncompressed.
fn parts() -> &'static (Parts, Vec<u8>) {
    static PARTS: OnceLock<(Parts, Vec<u8>)> = OnceLock::new();
    PARTS.get_or_init(|| {
        let p = Parts::of(original());
        let bytes = p.write();
        (p, bytes)
    })
}

/// Reads `path` as `report` and `replay` do and checks that what is accepted is consistent:
/// the order n in 1..=8, one joined row per recorded step carrying that n, and the replay of
/// every role ending in a verdict or an error.
fn judge(path: &Path, replay: bool) -> Result<(), String> {
    for partial in [false, true] {
        let Ok(rec) = Recording::read(path, partial) else {
            continue;
        };
        let n = rec
            .order()
            .ok_or("an accepted recording without an order")?;
        if !(1..=cpsloop_common::MAX_ORDER).contains(&n) {
            return Err(format!("accepted with order n = {n}"));
        }
        let rows = rec
            .rows()
            .map_err(|e| format!("accepted, but no rows: {e}"))?;
        if rows.len() != rec.plant_steps().count() || rows.iter().any(|r| r.plant.n as usize != n) {
            return Err("accepted with rows that do not match its steps or order".into());
        }
        let mut line = String::new();
        for r in &rows {
            write_csv_row(&mut line, n, r);
            line.clear();
        }
        if replay {
            if let Ok(loaded) = cpsloop_record::export::load_scenario(&rec, &[]) {
                let _ = cpsloop_record::replay::controller(&rec, &loaded);
                let _ = cpsloop_record::replay_plant::plant(&rec, &loaded);
                let _ = cpsloop_record::replay_attacker::attacker(&rec, &loaded);
            }
        }
    }
    Ok(())
}

const NUMBERS: [&str; 14] = [
    "0",
    "1",
    "9",
    "1000",
    "4294967295",
    "18446744073709551615",
    "-1",
    "2.5",
    "1e308",
    "\"NaN\"",
    "\"inf\"",
    "\"-inf\"",
    "null",
    "\"x\"",
];
const META_VALUES: [&str; 16] = [
    "0",
    "9",
    "1000",
    "4294967295",
    "18446744073709551615",
    "100000001",
    "-1",
    "",
    "2.5",
    "NaN",
    "inf",
    "1e308",
    "1e-320",
    "0.001",
    "300",
    "realtime",
];

fn pick<'a, T>(rng: &mut SplitMix64, from: &'a [T]) -> &'a T {
    &from[rng.below(from.len() as u64) as usize]
}

/// One structural edit of the parts (rewritten with valid CRCs afterwards).
fn edit(p: &mut Parts, rng: &mut SplitMix64) -> String {
    match rng.below(9) {
        0 => {
            let key = *pick(rng, &["n", "steps", "dt", "mode"]);
            let v = *pick(rng, &META_VALUES);
            p.meta(topics::META_RUN).insert(key.into(), v.into());
            format!("run {key} = {v}")
        }
        1 | 2 => {
            let k = rng.below(p.messages.len() as u64) as usize;
            let Some(obj) = p.messages[k].json.as_object_mut() else {
                return "none".into();
            };
            let keys: Vec<String> = obj.keys().cloned().collect();
            let key = pick(rng, &keys).clone();
            let v: serde_json::Value = match rng.below(3) {
                0 => serde_json::Value::Array(vec![0.5.into(); *pick(rng, &[0, 1, 3, 9, 1000])]),
                _ => {
                    let v: &str = NUMBERS[rng.below(NUMBERS.len() as u64) as usize];
                    serde_json::from_str(v).unwrap()
                }
            };
            obj.insert(key.clone(), v.clone());
            format!("message {k} {key} = {v:.40}")
        }
        3 => {
            let t = *pick(rng, &topics::ALL);
            p.drop_topic(t);
            format!("drop {t}")
        }
        4 => {
            let t = *pick(rng, &topics::ALL);
            p.double_topic(t);
            format!("second channel {t}")
        }
        5 => {
            let k = rng.below(p.messages.len() as u64) as usize;
            if rng.below(2) == 0 {
                p.messages.remove(k);
                format!("remove message {k}")
            } else {
                let m = p.messages[k].clone();
                p.messages.insert(k, m);
                format!("duplicate message {k}")
            }
        }
        6 => edit_summary(p, rng),
        7 => edit_scenario(p, rng),
        _ => {
            let name = *pick(
                rng,
                &[
                    topics::META_RUN,
                    topics::META_SCENARIO,
                    topics::META_SUMMARY,
                ],
            );
            p.metadata.retain(|(n, _)| n != name);
            format!("no {name}")
        }
    }
}

/// An edit of the recorded summary.json's n, steps or dt.
fn edit_summary(p: &mut Parts, rng: &mut SplitMix64) -> String {
    let key = *pick(rng, &["n", "steps", "dt"]);
    let v = *pick(rng, &NUMBERS);
    let summary = p.meta(topics::META_SUMMARY);
    let text = summary.get("summary.json").cloned().unwrap_or_default();
    let mut json: serde_json::Value = serde_json::from_str(&text).unwrap_or_default();
    if let Some(o) = json.as_object_mut() {
        o.insert(key.into(), serde_json::from_str(v).unwrap());
    }
    summary.insert("summary.json".into(), json.to_string());
    format!("summary {key} = {v}")
}

/// An edit of the recorded scenario.toml.
fn edit_scenario(p: &mut Parts, rng: &mut SplitMix64) -> String {
    let (from, to) = *pick(
        rng,
        &[
            ("order = 2", "order = 9"),
            ("steps = 60", "steps = 100000000"),
            ("attack = \"paper\"", "attack = \"/dev/zero\""),
            ("dt = 0.001", "dt = 0.002"),
        ],
    );
    let s = p.meta(topics::META_SCENARIO);
    let text = s.get("scenario.toml").cloned().unwrap_or_default();
    s.insert("scenario.toml".into(), text.replacen(from, to, 1));
    format!("scenario {from} -> {to}")
}

/// One byte-level damage: a cut, flipped bits, or a run of bytes overwritten.
fn damage(b: &mut Vec<u8>, rng: &mut SplitMix64) -> String {
    let len = b.len() as u64;
    let at = rng.below(len) as usize;
    match rng.below(3) {
        0 => {
            b.truncate(at);
            format!("cut at {at}")
        }
        1 => {
            b[at] ^= 1 << rng.below(8);
            format!("flip at {at}")
        }
        _ => {
            let with = *pick(
                rng,
                &[
                    &b"0"[..],
                    b"9",
                    b"1e308",
                    b"\xff\xff\xff\xff",
                    b"\0\0\0\0",
                    b"]",
                ],
            );
            for (i, x) in with.iter().enumerate() {
                if let Some(y) = b.get_mut(at + i) {
                    *y = *x;
                }
            }
            format!("overwrite at {at}")
        }
    }
}

/// Case `seed`: the file's bytes and what was done to them.
fn mutant(seed: u64) -> (Vec<u8>, String) {
    let mut rng = SplitMix64::new(seed);
    match rng.below(4) {
        // The file as written (zstd chunks): the CRC checks meet the damage first.
        0 => {
            let mut b = original().to_vec();
            let what = damage(&mut b, &mut rng);
            (b, what)
        }
        // Uncompressed chunks with the CRCs recomputed after the damage: the MCAP parser
        // and the content checks meet it.
        1 => {
            let mut b = parts().1.clone();
            let what = damage(&mut b, &mut rng);
            fix_crcs(&mut b);
            (b, format!("{what}, CRCs recomputed"))
        }
        // Structural edits, written again whole.
        _ => {
            let mut p = parts().0.clone();
            let what: Vec<String> = (0..=rng.below(3)).map(|_| edit(&mut p, &mut rng)).collect();
            (p.write(), what.join("; "))
        }
    }
}

/// Runs `cases` mutants from seed `first`; a panic or an inconsistent acceptance names the
/// seed and the mutation.
fn mutants(first: u64, cases: u64) {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("case.mcap");
    for seed in first..first + cases {
        let (bytes, what) = mutant(seed);
        std::fs::write(&file, &bytes).unwrap();
        let judged = catch_unwind(AssertUnwindSafe(|| judge(&file, seed % 8 == 0)));
        match judged {
            Ok(Ok(())) => {}
            Ok(Err(e)) => panic!("case {seed} ({what}): {e}"),
            Err(_) => panic!("case {seed} ({what}): a reader panicked"),
        }
    }
}

fn fuzz_cases(default: u64) -> u64 {
    std::env::var("CPSLOOP_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}

#[test]
fn mutated_recordings_are_refused_or_read_consistently() {
    mutants(0, fuzz_cases(3000));
}

/// `cargo test --release --test it hostile_files:: -- --ignored`: 100000 cases.
#[test]
#[ignore]
fn a_hundred_thousand_mutated_recordings() {
    mutants(1 << 32, fuzz_cases(100_000));
}

#[path = "hostile_files/cases.rs"]
mod cases;
