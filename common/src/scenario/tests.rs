//! Scenario resolution and validation tests.
use super::*;

fn errors_of(toml_text: &str) -> ConfigErrors {
    Scenario::from_toml(toml_text, &[]).expect_err("should be rejected")
}

#[test]
fn default_scenario_is_valid_and_round_trips() {
    let s = Scenario::resolve(None, &[]).unwrap();
    assert_eq!(s, Scenario::default_scenario());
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

#[test]
fn reports_type_errors_and_value_errors_together_one_line_each() {
    let text = "dt = \"fast\"\nsteps = 0\netm = \"sometimes\"\ndivergence_bound = -1.0\n\
                [plant.hysteresis]\nomega = -2.0\nomgea = 2.0\n[controller.params]\nc = [1.0, \"x\"]\n";
    let errs = errors_of(text);
    for key in [
        "dt",
        "steps",
        "etm",
        "divergence_bound",
        "plant.hysteresis.omega",
        "plant.hysteresis.omgea",
        "controller.params.c[1]",
    ] {
        assert!(errs.has_key(key), "{key}: {errs}");
    }
    assert_eq!(errs.0.len(), 7, "each once: {errs}");
    let shown = errs.to_string();
    assert!(!shown.contains("as written"), "{shown}");
    assert!(!shown.lines().any(|l| l.trim().is_empty()), "{shown}");
    assert_eq!(shown.lines().count(), 8, "{shown}");
    assert!(
        shown.contains("\n  - dt = \"fast\": invalid type"),
        "{shown}"
    );
    assert!(
        shown.contains("plant.hysteresis.omega = -2: a finite number > 0"),
        "{shown}"
    );
    let errs = errors_of("[plant.switching]\nkind = \"random\"\nmin_dwell = 1.0\n");
    assert!(errs.has_key("plant.switching.max_dwell"), "{errs}");
    let errs = errors_of("steps = 10\n[plant\n");
    assert!(errs.to_string().contains("line 2, column"), "{errs}");
}

#[test]
fn numbers_in_messages_are_short_and_x0_is_inside_the_bound() {
    let errs = errors_of("dt = 1e300");
    assert!(errs.to_string().contains("dt = 1e300: "), "{errs}");
    let errs = errors_of("[plant]\nx0 = [5000.0, 0.0]");
    assert!(errs.has_key("plant.x0[0]"), "{errs}");
    assert!(
        errs.to_string().contains("divergence_bound = 1000"),
        "{errs}"
    );
    assert!(
        Scenario::from_toml("divergence_bound = 1e4\n[plant]\nx0 = [5000.0, 0.0]", &[]).is_ok()
    );
}

#[test]
fn plant_expressions_must_be_finite_on_the_probe_box() {
    let errs = errors_of(
        "[plant.model]\nkind = \"expr\"\nmodes = [[\"x1\", \"0/0\"], [\"sqrt(x1)\", \"x2\"]]",
    );
    let shown = errs.to_string();
    assert!(errs.has_key("plant.model.modes[0][1]"), "{shown}");
    assert!(errs.has_key("plant.model.modes[1][0]"), "{shown}");
    assert!(
        shown.contains("plant f_{1,2} = `0/0` is not finite (NaN) at t = 0, x = (0, 1)"),
        "{shown}"
    );
    assert!(
        shown.contains("f_{2,1} = `sqrt(x1)` is not finite (NaN) at t = 0, x = (-1)"),
        "{shown}"
    );
    let errs = errors_of("[plant.disturbance]\nkind = \"expr\"\nd = \"1/x2\"");
    assert!(errs.has_key("plant.disturbance.d"), "{errs}");
}

#[test]
fn kinds_parse_their_names_and_display_them() {
    for e in EtmKind::ALL {
        assert_eq!(e.name().parse::<EtmKind>(), Ok(e));
        assert_eq!(e.to_string(), e.name());
    }
    for c in ControllerKind::ALL {
        assert_eq!(c.name().parse::<ControllerKind>(), Ok(c));
        assert_eq!(c.to_string(), c.name());
    }
    assert_eq!(
        "Resilient".parse::<ControllerKind>(),
        Ok(ControllerKind::Paper)
    );
    let e = "nope".parse::<EtmKind>().unwrap_err();
    assert_eq!(
        e.to_string(),
        "`nope` is not one of switching, relative, fixed, time, time-regime"
    );
}

#[test]
fn steps_of_times() {
    assert_eq!(step_at_time(5.0, 0.001), 5000);
    assert_eq!(step_at_time(0.0, 0.001), 0);
    assert_eq!(step_at_time(0.0015, 0.001), 2);
    assert_eq!(step_at_time(20.0, 0.001), 20000);
}
