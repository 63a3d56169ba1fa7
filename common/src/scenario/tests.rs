//! Scenario resolution and validation tests.
use super::*;

fn errors_of(toml_text: &str) -> ConfigErrors {
    Scenario::from_toml(toml_text, &[]).expect_err("should be rejected")
}

#[test]
fn default_scenario_is_valid_and_round_trips() {
    let s = Scenario::resolve(None, &[]).unwrap();
    assert_eq!(s, Scenario::paper_example());
    let text = toml::to_string(&s).unwrap();
    assert_eq!(Scenario::from_toml(&text, &[]).unwrap(), s);
}

#[test]
fn cli_overrides_and_preset_resolution() {
    let s = Scenario::from_toml(
        "[controller.params]\nc = [1.0, 2.0]\n",
        &[
            ("controller.preset", Value::String("paper".into())),
            ("steps", Value::Integer(10)),
        ],
    )
    .unwrap();
    assert_eq!(s.steps, 10);
    assert_eq!(s.controller.preset, "paper");
    assert_eq!(s.controller.params.c, vec![1.0, 2.0]);
    assert_eq!(s.controller.params.sigma, ControllerParams::paper().sigma);
}

#[test]
fn rejects_each_bad_field_by_name() {
    let cases: &[(&str, &str)] = &[
        ("dt = -0.001", "dt"),
        ("dt = 0.5", "dt"),
        ("steps = 0", "steps"),
        ("attack = \"\"", "attack"),
        (
            "[[timeline]]\nt = 5.0\nattack = \"none\"\n[[timeline]]\nt = 5.0\nattack = \"paper\"",
            "timeline[1].t",
        ),
        ("[[timeline]]\nt = 99.0\nattack = \"none\"", "timeline[0].t"),
        ("[[timeline]]\nt = 1.0\nattack = \"\"", "timeline[0].attack"),
        ("divergence_bound = 0.0", "divergence_bound"),
        ("input_bound = -1.0", "input_bound"),
        ("[plant]\norder = 1", "plant.order"),
        ("[plant]\nx0 = [1.0]", "plant.x0"),
        ("[plant]\nsubsteps = 0", "plant.substeps"),
        ("[plant.hysteresis]\nomega = -2.0", "plant.hysteresis.omega"),
        ("[plant.hysteresis]\nphi = 0.0", "plant.hysteresis.phi"),
        (
            "[plant.switching]\nkind = \"periodic\"\ndwell = [1.0]",
            "plant.switching.dwell",
        ),
        (
            "[plant.switching]\nkind = \"periodic\"\ndwell = [1.0, -1.0]",
            "plant.switching.dwell[1]",
        ),
        (
            "[plant.switching]\nkind = \"schedule\"\ntimes = [0.0, 1.0]\nmodes = [1, 3]",
            "plant.switching.modes[1]",
        ),
        (
            "[plant.switching]\nkind = \"schedule\"\ntimes = [0.0, 0.0]\nmodes = [1, 2]",
            "plant.switching.times[1]",
        ),
        (
            "[plant.switching]\nkind = \"random\"\nmin_dwell = 1.0\nmax_dwell = 0.5",
            "plant.switching.max_dwell",
        ),
        (
            "[plant.model]\nkind = \"expr\"\nmodes = [[\"x1\", \"x1 + q\"]]",
            "plant.model.modes[0][1]",
        ),
        (
            "[plant.model]\nkind = \"expr\"\nmodes = [[\"x2\", \"x1\"]]",
            "plant.model.modes[0][0]",
        ),
        (
            "[plant.model]\nkind = \"expr\"\nmodes = [[\"x1\"]]",
            "plant.model.modes[0]",
        ),
        (
            "[plant.disturbance]\nkind = \"expr\"\nd = \"sin(\"",
            "plant.disturbance.d",
        ),
        ("[controller]\npreset = \"fancy\"", "controller.preset"),
        ("[controller.params]\nc = [1.0]", "controller.params.c"),
        (
            "[controller.params]\nc = [1.0, -3.0]",
            "controller.params.c[1]",
        ),
        (
            "[controller.params]\np_bar = 1.0",
            "controller.params.p_bar",
        ),
        (
            "[controller.params]\ngamma1 = 0.0",
            "controller.params.gamma1",
        ),
        (
            "[controller.params]\neta0 = [5.0, 1.0]",
            "controller.params.eta0",
        ),
        (
            "[controller.params.etm]\ndelta1 = 1.5",
            "controller.params.etm.delta1",
        ),
        (
            "[controller.params.fuzzy]\ncentres = []",
            "controller.params.fuzzy.centres",
        ),
        (
            "[controller.params.fuzzy]\nwidth = -1.0",
            "controller.params.fuzzy.width",
        ),
    ];
    for (text, key) in cases {
        let errs = errors_of(text);
        assert!(errs.has_key(key), "{text:?} should name {key}, got: {errs}");
    }
}

#[test]
fn unknown_keys_and_wrong_types_name_their_path() {
    let errs = errors_of("[plant.hysteresis]\nomgea = 2.0");
    assert_eq!(errs.0[0].key, "plant.hysteresis.omgea");
    assert!(errs.0[0].allowed.contains("omgea"), "{errs}");
    let errs = errors_of("etm = \"sometimes\"");
    assert_eq!(errs.0[0].key, "etm");
    let errs = errors_of("steps = \"many\"");
    assert_eq!(errs.0[0].key, "steps");
}

#[test]
fn reports_all_errors_at_once() {
    let errs = errors_of("dt = -1.0\nsteps = 0\n[plant.hysteresis]\nomega = 0.0");
    assert!(errs.0.len() >= 3, "{errs}");
}
