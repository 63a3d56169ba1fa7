//! Property tests: random bytes and mutated valid files never panic the scenario and profile
//! parsers; they are accepted or refused with a message.

use cpsloop_attacker::profile::CompileContext;
use cpsloop_attacker::{builtin, builtin_profile, parse_profile, CompiledProfile};
use cpsloop_common::scenario::Scenario;
use proptest::prelude::*;

fn valid_scenarios() -> Vec<String> {
    let order3 = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/order3.toml"
    ))
    .unwrap();
    let default = toml::to_string(&Scenario::default_scenario()).unwrap();
    vec![order3, default]
}

fn valid_profiles() -> Vec<String> {
    builtin::builtin_names()
        .iter()
        .filter_map(|n| builtin::builtin_toml(n))
        .map(str::to_string)
        .collect()
}

/// Applies byte edits (replace, insert, delete) at positions scaled into the text.
fn mutate(text: &str, edits: &[(u8, f64, u8)]) -> String {
    let mut bytes = text.as_bytes().to_vec();
    for &(op, pos, byte) in edits {
        let at = ((bytes.len() as f64) * pos) as usize;
        match op % 3 {
            0 if at < bytes.len() => bytes[at] = byte,
            1 => bytes.insert(at.min(bytes.len()), byte),
            _ if at < bytes.len() => {
                bytes.remove(at);
            }
            _ => {}
        }
    }
    String::from_utf8_lossy(&bytes).into_owned()
}

fn check_scenario(text: &str) {
    match Scenario::from_toml(text, &[]) {
        Ok(s) => assert!(s.validate().is_ok()),
        Err(e) => {
            assert!(!e.0.is_empty());
            assert!(
                e.0.iter()
                    .all(|x| !x.key.is_empty() && !x.allowed.is_empty()),
                "{e}"
            );
        }
    }
}

fn check_profile(text: &str) {
    match parse_profile(text, "fuzz") {
        Ok(spec) => {
            for n in [2, 3] {
                let ctx = CompileContext {
                    n,
                    dt: 0.001,
                    horizon: 2.0,
                    seed: 1,
                };
                if let Err(e) = CompiledProfile::compile(&spec, &ctx) {
                    assert!(!e.to_string().is_empty());
                }
            }
        }
        Err(e) => assert!(!e.to_string().is_empty()),
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 256, ..ProptestConfig::default() })]

    #[test]
    fn random_bytes_never_panic(bytes in proptest::collection::vec(any::<u8>(), 0..512)) {
        let text = String::from_utf8_lossy(&bytes);
        check_scenario(&text);
        check_profile(&text);
    }

    #[test]
    fn mutated_scenarios_never_panic(which in 0usize..2, edits in proptest::collection::vec((any::<u8>(), 0.0f64..1.0, any::<u8>()), 1..8)) {
        let base = &valid_scenarios()[which];
        check_scenario(&mutate(base, &edits));
    }

    #[test]
    fn mutated_profiles_never_panic(which in 0usize..16, edits in proptest::collection::vec((any::<u8>(), 0.0f64..1.0, any::<u8>()), 1..8)) {
        let profiles = valid_profiles();
        let base = &profiles[which % profiles.len()];
        check_profile(&mutate(base, &edits));
    }

    #[test]
    fn random_expressions_never_panic(expr in "[a-z0-9+*/^(). -]{0,40}") {
        let text = format!("name = \"e\"\n[[component]]\nkind = \"actuator_inject\"\nrho = \"{expr}\"\n");
        check_profile(&text);
    }
}

#[test]
fn every_builtin_profile_still_parses() {
    for name in builtin::builtin_names() {
        assert!(builtin_profile(name).is_ok(), "{name}");
    }
}
