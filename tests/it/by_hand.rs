//! The three roles started by hand (three terminals): they run when they agree on the
//! scenario, and refuse each other, naming the keys, when they do not.

use std::process::Output;

use crate::support::*;

/// Starts the three roles of loop `id`, each with its own extra options, and waits for all.
fn by_hand(id: &str, plant: &[&str], attacker: &[&str], controller: &[&str]) -> [Output; 3] {
    let start = |role: &str, extra: &[&str]| {
        let mut a = vec![role, "--loop", id, "--timeout", "10"];
        a.extend_from_slice(extra);
        spawn(&a)
    };
    let c = start("controller", controller);
    let a = start("attacker", attacker);
    let p = start("plant", plant);
    [p, a, c].map(|child| child.wait_with_output().unwrap())
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).to_string()
}

#[test]
fn roles_that_agree_run_and_roles_that_differ_refuse_naming_the_keys() {
    let _machine = sharing_the_machine();
    let id = loop_id("hand-agree");
    let same = ["--steps", "500"];
    let outs = by_hand(&id, &same, &same, &same);
    for o in &outs {
        assert!(o.status.success(), "{}", stderr(o));
    }
    assert!(loop_leftovers(&id).is_empty());

    let id = loop_id("hand-differ");
    let outs = by_hand(
        &id,
        &["--steps", "500"],
        &["--steps", "500"],
        &["--steps", "700", "--preset", "paper"],
    );
    for o in &outs {
        assert!(
            !o.status.success(),
            "a role ran against a different scenario"
        );
    }
    let all: String = outs.iter().map(stderr).collect();
    // Whichever role compares first names the other and every key that differs.
    assert!(all.contains("loaded another scenario than this"), "{all}");
    assert!(
        all.contains("`steps` = 700 vs 500") || all.contains("`steps` = 500 vs 700"),
        "{all}"
    );
    assert!(all.contains("`controller.preset` ="), "{all}");
    assert!(loop_leftovers(&id).is_empty(), "{:?}", loop_leftovers(&id));
}
