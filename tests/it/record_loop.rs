//! `cpsloop record --loop ID`: a recorder attached to a loop whose three roles were started
//! by hand (README.md, "Recording a running loop"). Its recording reproduces the trajectory
//! `sim` computes for the same scenario, a late recorder counts exactly the steps it missed,
//! and the roll call still refuses a recorder without the loop's run token.

use std::path::Path;
use std::process::{Child, Output};
use std::time::Duration;

use crate::support::*;
use cpsloop_common::telemetry::write_csv_row;
use cpsloop_record::Recording;

/// The three roles of loop `id` started by hand, the plant last (as README.md says).
fn roles_by_hand(id: &str, steps: &str, env: &[(&str, &str)]) -> Vec<Child> {
    ["controller", "attacker", "plant"]
        .iter()
        .map(|r| spawn_env(&[r, "--loop", id, "--steps", steps, "--timeout", "20"], env))
        .collect()
}

fn wait_all(children: Vec<Child>) -> Vec<Output> {
    children
        .into_iter()
        .map(|c| c.wait_with_output().expect("a role ends"))
        .collect()
}

/// `sim`'s trajectory.csv of the default scenario with `steps` steps, without its header.
fn sim_rows(steps: &str, dir: &Path) -> Vec<String> {
    ok(&cpsloop(&[
        "sim",
        "--steps",
        steps,
        "--out",
        dir.to_str().unwrap(),
    ]));
    let csv = std::fs::read_to_string(dir.join("trajectory.csv")).unwrap();
    csv.lines().skip(1).map(str::to_string).collect()
}

/// The recording's rows as trajectory.csv lines (equal text is equal bits).
fn recorded_rows(mcap: &Path) -> (Recording, Vec<(u64, String)>) {
    let rec = Recording::read(mcap, false).expect("the recording reads");
    let n = rec.order().expect("the order is recorded");
    let rows = rec
        .rows()
        .expect("the telemetry joins into rows")
        .iter()
        .map(|row| {
            let mut s = String::new();
            write_csv_row(&mut s, n, row);
            (row.plant.step, s.trim_end().to_string())
        })
        .collect();
    (rec, rows)
}

fn summary_of(rec: &Recording) -> serde_json::Value {
    serde_json::from_str(rec.summary.as_deref().expect("a summary")).expect("summary JSON")
}

#[test]
fn a_recorder_of_a_loop_started_by_hand_reproduces_its_trajectory_and_replays() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-hand");
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("hand.mcap");
    // The recorder first: it waits for the loop's processes and joins before step 0. Its info
    // line says when it waits (its log read as it comes, so that it never fills the pipe).
    let mut recorder = spawn_env(
        &["record", "--loop", &id, "--out", mcap.to_str().unwrap()],
        &[("RUST_LOG", "warn,cpsloop_record=info")],
    );
    let log = StderrLog::of(&mut recorder);
    assert!(
        log.wait_for_line(Duration::from_secs(20), "waiting for the loop's processes"),
        "the recorder does not wait for the loop: {}",
        log.text()
    );
    for o in wait_all(roles_by_hand(&id, "3000", &[])) {
        ok(&o);
    }
    let mut recorded = recorder.wait_with_output().unwrap();
    recorded.stderr = log.finish().into_bytes();
    let out = ok(&recorded);
    assert!(out.contains("recorded 3000 steps"), "{out}");
    assert!(out.contains("missed 0 steps"), "{out}");
    let (rec, rows) = recorded_rows(&mcap);
    let sim = sim_rows("3000", &dir.path().join("sim"));
    assert_eq!(rows.len(), sim.len());
    for ((step, row), line) in rows.iter().zip(&sim) {
        assert_eq!(row, line, "step {step}");
    }
    let summary = summary_of(&rec);
    assert_eq!(summary["complete"], true, "{summary}");
    assert_eq!(summary["missing_steps"], 0);
    // Lockstep recordings of a loop started by hand replay bit for bit.
    for role in ["controller", "plant", "attacker"] {
        let o = cpsloop(&["replay", mcap.to_str().unwrap(), "--role", role]);
        assert!(ok(&o).contains("identical over 3000 steps"), "{role}");
    }
}

#[test]
fn a_late_recorder_counts_exactly_the_steps_it_missed() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-late");
    let dir = tempfile::tempdir().unwrap();
    let mcap = dir.path().join("late.mcap");
    let steps = "150000";
    let roles = roles_by_hand(&id, steps, &[]);
    assert!(
        wait_for(Duration::from_secs(20), || {
            cpsloop_runtime::ipc::cleanup::alive_nodes(&id).is_ok_and(|n| n.len() >= 3)
        }),
        "the roles started"
    );
    // The recorder starts once the attacker is past step PAST. A subscriber gets only what is
    // sent after it subscribes, and by then every role has sent its telemetry batches of the
    // first steps (a batch is at most TELEMETRY_BATCH steps, and the plant's telemetry is one
    // step late), so the recorder misses those steps however slowly the loop or the recorder
    // runs on a busy machine (a lockstep loop beside other loops may crawl at a few hundred
    // steps a second, slower than a recorder starts).
    const PAST: u64 = 4 * cpsloop_common::frames::TELEMETRY_BATCH as u64;
    assert!(
        wait_for(Duration::from_secs(20), || attacker_step(&id) > PAST),
        "the loop did not step past step {PAST}"
    );
    let recorder = spawn(&["record", "--loop", &id, "--out", mcap.to_str().unwrap()]);
    for o in wait_all(roles) {
        ok(&o);
    }
    let out = ok(&recorder.wait_with_output().unwrap());
    let (rec, rows) = recorded_rows(&mcap);
    let first = rows.first().expect("steps were recorded").0;
    assert!(first > 0, "the recorder joined late: {out}");
    // Every missed step is counted: before the join, in gaps (a recorder that fell behind on
    // a busy machine is dropped to), after; together exactly the steps not recorded.
    let number = |label: &str| -> u64 {
        let at = out
            .find(label)
            .unwrap_or_else(|| panic!("no {label:?} in {out}"))
            + label.len();
        let digits: String = out[at..].chars().take_while(char::is_ascii_digit).collect();
        digits.parse().unwrap()
    };
    let missed = number("missed ");
    assert_eq!(missed, 150_000 - rows.len() as u64, "{out}");
    assert!(
        out.contains(&format!("steps: {first} before the recorder joined")),
        "{out}"
    );
    assert!(out.contains(" 0 after the last recorded step"), "{out}");
    let summary = summary_of(&rec);
    assert_eq!(summary["complete"], false);
    assert_eq!(summary["missing_steps"], missed);
    assert_eq!(
        summary["missing_ranges"][0],
        serde_json::json!([0, first - 1])
    );
    // Every step from the first recorded one on, each equal to the sim's.
    let sim = sim_rows(steps, &dir.path().join("sim"));
    assert!(rows.windows(2).all(|w| w[0].0 < w[1].0), "steps in order");
    for (step, row) in &rows {
        assert_eq!(row, &sim[*step as usize], "step {step}");
    }
}

fn write_token(path: &Path, token: &str) {
    use std::os::unix::fs::PermissionsExt;
    std::fs::write(path, format!("{token}\n")).unwrap();
    std::fs::set_permissions(path, std::fs::Permissions::from_mode(0o600)).unwrap();
}

/// Roles that carry run token `token` (as a launcher starts them), and a recorder given
/// `token_file`, started while the plant waits for its peers.
fn tokened_loop(id: &str, token: &str, token_file: &Path, mcap: &Path) -> (Vec<Output>, Output) {
    let env = [("CPSLOOP_RUN_TOKEN", token)];
    let args = |r: &'static str| vec![r, "--loop", id, "--steps", "2000", "--timeout", "5"];
    let plant = spawn_env(&args("plant"), &env);
    let recorder = spawn(&[
        "record",
        "--loop",
        id,
        "--out",
        mcap.to_str().unwrap(),
        "--token-file",
        token_file.to_str().unwrap(),
        "--steps",
        "2000",
    ]);
    // The recorder joins while the plant waits for the attacker.
    assert!(
        wait_for(Duration::from_secs(20), || recorder_attached(id)),
        "the recorder of {id} did not attach"
    );
    let others = ["attacker", "controller"].map(|r| spawn_env(&args(r), &env));
    let mut roles = vec![plant];
    roles.extend(others);
    (wait_all(roles), recorder.wait_with_output().unwrap())
}

#[test]
fn a_recorder_without_the_run_token_is_refused_and_one_with_it_records() {
    let _machine = sharing_the_machine();
    let dir = tempfile::tempdir().unwrap();
    let (right, wrong) = ("ab".repeat(16), "cd".repeat(16));
    let (right_file, wrong_file) = (
        dir.path().join("right.token"),
        dir.path().join("wrong.token"),
    );
    write_token(&right_file, &right);
    write_token(&wrong_file, &wrong);

    let id = loop_id("rec-squat");
    let (roles, _) = tokened_loop(&id, &right, &wrong_file, &dir.path().join("no.mcap"));
    // Whichever role sees the squatting recorder first refuses; the others then miss it.
    let stderrs: Vec<String> = roles
        .iter()
        .map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
        .collect();
    assert!(!roles[0].status.success(), "{}", stderrs[0]);
    assert!(
        stderrs.iter().any(|e| e.contains("refusing to start")
            && e.contains(&format!("cpsloop/{id}/recorder@{wrong}"))
            && e.contains("another run token")),
        "{stderrs:#?}"
    );

    let id = loop_id("rec-token");
    let mcap = dir.path().join("token.mcap");
    let (roles, recorder) = tokened_loop(&id, &right, &right_file, &mcap);
    roles.iter().for_each(|o| {
        ok(o);
    });
    let out = ok(&recorder);
    assert!(
        out.contains("recorded 2000 steps") && out.contains("missed 0 steps"),
        "{out}"
    );
    let (_, rows) = recorded_rows(&mcap);
    assert_eq!(rows, {
        let sim = sim_rows("2000", &dir.path().join("sim"));
        sim.into_iter()
            .enumerate()
            .map(|(k, l)| (k as u64, l))
            .collect::<Vec<_>>()
    });
}

#[test]
fn a_recorder_finding_every_subscriber_slot_taken_says_so() {
    let _machine = sharing_the_machine();
    let id = loop_id("rec-full");
    let dir = tempfile::tempdir().unwrap();
    let roles = roles_by_hand(&id, "100000000", &[]);
    assert!(
        wait_for(Duration::from_secs(20), || {
            cpsloop_runtime::ipc::cleanup::alive_nodes(&id).is_ok_and(|n| n.len() >= 3)
        }),
        "the roles started"
    );
    // One recorder more than the telemetry channels take (no launcher holds one here). Each
    // holds its slot longer than any of them waits for one, so exactly one is left out.
    let slots = cpsloop_runtime::ipc::MAX_SUBSCRIBERS;
    let recorders: Vec<Child> = (0..=slots)
        .map(|k| {
            let mcap = dir.path().join(format!("r{k}.mcap"));
            spawn(&[
                "record",
                "--loop",
                &id,
                "--out",
                mcap.to_str().unwrap(),
                "--timeout",
                "4",
                "--duration",
                "8",
            ])
        })
        .collect();
    let outs: Vec<Output> = recorders
        .into_iter()
        .map(|c| c.wait_with_output().unwrap())
        .collect();
    for mut role in roles {
        let _ = role.kill();
        let _ = role.wait();
    }
    let refused: Vec<String> = outs
        .iter()
        .filter(|o| !o.status.success())
        .map(|o| String::from_utf8_lossy(&o.stderr).into_owned())
        .collect();
    assert_eq!(refused.len(), 1, "{refused:?}");
    let expected = format!("a channel of loop {id} has all the {slots} subscribers it allows");
    assert!(refused[0].contains(&expected), "{}", refused[0]);
    assert!(refused[0].contains("stop one of them"), "{}", refused[0]);
    let recorded = outs.iter().filter(|o| o.status.success()).count();
    assert_eq!(recorded, slots);
}
