//! The shipped run files load and achieve their checks; bad files fail with errors that name
//! the file and the unknown kind or field.

use std::path::PathBuf;

use mppi::ConfigError;
use mppi_problems::config_run::{BackendSpec, load, parse, run};

fn shipped(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("configs").join(name)
}

fn shipped_text(name: &str) -> String {
    std::fs::read_to_string(shipped(name)).unwrap()
}

/// The parse error for `name`'s text with `from` replaced by `to`.
fn parse_error(name: &str, from: &str, to: &str) -> String {
    let text = shipped_text(name);
    assert!(text.contains(from), "{from:?} is not in {name}");
    match parse(&text.replacen(from, to, 1), name) {
        Err(e @ ConfigError::Parse { .. }) => e.to_string(),
        Err(other) => panic!("not a parse error: {other}"),
        Ok(_) => panic!("{to:?} was accepted"),
    }
}

#[test]
fn unicycle_file_reaches_its_goal_without_contact() {
    let spec = load(&shipped("unicycle_obstacles.toml")).unwrap();
    let mut steps = 0;
    let result = run(&spec, |_| steps += 1).unwrap();
    assert_eq!(result.succeeded(&spec), Some(true), "{result:?}");
    assert_eq!(steps, result.solves.len());
    assert_eq!(result.backend, "rayon");
    assert_eq!(
        result.cost_names,
        [
            "goal_distance",
            "terminal_goal",
            "path_deviation",
            "agent_clearance",
            "control_effort"
        ]
    );
    assert!(result.min_obstacle_distance > 0.4, "{}", result.min_obstacle_distance);
}

#[test]
fn double_integrator_file_reaches_its_goal_past_fixed_discs() {
    let spec = load(&shipped("double_integrator_discs.toml")).unwrap();
    let result = run(&spec, |_| {}).unwrap();
    assert_eq!(result.succeeded(&spec), Some(true), "{result:?}");
    assert_eq!(result.cost_names, ["state_tracking", "fixed_obstacles", "state_limits"]);
    // Touching a disc is a distance of 0.5 m to its centre.
    assert!(result.min_obstacle_distance > 0.5, "{}", result.min_obstacle_distance);
}

#[test]
fn bicycle_file_reaches_its_goal_and_threads_do_not_change_it() {
    let mut spec = load(&shipped("bicycle_parking.toml")).unwrap();
    let serial = run(&spec, |_| {}).unwrap();
    assert_eq!(serial.succeeded(&spec), Some(true), "{serial:?}");
    assert_eq!(serial.backend, "serial");
    assert_eq!(serial.states[0].len(), 4);
    spec.backend = BackendSpec::Rayon { threads: 2, chunk: 32 };
    let parallel = run(&spec, |_| {}).unwrap();
    assert_eq!(serial.states, parallel.states);
    spec.backend = BackendSpec::Spin { threads: 2, chunk: 32 };
    let spin = run(&spec, |_| {}).unwrap();
    assert_eq!(spin.backend, "spin");
    assert_eq!(serial.states, spin.states);
}

#[test]
fn unknown_kinds_are_named() {
    let file = "unicycle_obstacles.toml";
    let err = parse_error(file, "kind = \"unicycle\"", "kind = \"unicyle\"");
    assert!(err.contains("unknown variant `unicyle`") && err.contains(file), "{err}");
    let err = parse_error(file, "kind = \"terminal_goal\"", "kind = \"terminal_gaol\"");
    assert!(err.contains("unknown variant `terminal_gaol`"), "{err}");
    let err = parse_error(file, "kind = \"rayon\"", "kind = \"gpu\"");
    assert!(err.contains("unknown variant `gpu`"), "{err}");
}

#[test]
fn misspelt_fields_are_named() {
    let file = "bicycle_parking.toml";
    for (from, to, named) in [
        ("weight = 5.0", "wieght = 5.0", "unknown field `wieght`"),
        ("wheelbase = 0.5", "wheel_base = 0.5", "unknown field `wheel_base`"),
        ("temperature = 1.0", "temprature = 1.0", "unknown field `temprature`"),
        ("chunk = 64", "chunks = 64", "unknown field `chunks`"),
        ("steps = 200", "step = 200", "unknown field `step`"),
        ("goal_tolerance = 0.3", "goal_tol = 0.3", "unknown field `goal_tol`"),
        (
            "form = \"sum_of_squares\"",
            "form = \"squares\"",
            "unknown variant `squares`",
        ),
    ] {
        let err = parse_error(file, from, to);
        assert!(err.contains(named) && err.contains(file), "{to}: {err}");
    }
    let err = parse_error(file, "weight = 5.0", "");
    assert!(err.contains("missing field `weight`"), "{err}");
    let err = parse_error(file, "samples = 512", "samples = \"many\"");
    assert!(err.contains("samples") || err.contains("line"), "{err}");
}

#[test]
fn bad_values_and_dimensions_name_the_field() {
    let file = "unicycle_obstacles.toml";
    let text = shipped_text(file);
    let build = |from: &str, to: &str| {
        let spec = parse(&text.replacen(from, to, 1), file).unwrap();
        match run(&spec, |_| {}) {
            Err(mppi_problems::config_run::RunError::Config(e)) => e,
            other => panic!("{to}: {other:?}"),
        }
    };
    assert_eq!(
        build("temperature = 1.0", "temperature = -1.0").field(),
        Some("temperature")
    );
    assert_eq!(
        build("radius = 0.7", "radius = 0.0").field(),
        Some("agent_clearance.radius")
    );
    assert_eq!(
        build("weight = 20.0", "weight = -20.0").field(),
        Some("goal_distance.weight")
    );
    let err = build("state = [0.0, 0.0, 0.0]", "state = [0.0, 0.0]");
    assert!(
        matches!(&err, ConfigError::Dimension { what, expected: 3, got: 2 } if what.contains("state")),
        "{err}"
    );
    let err = build("weights = [0.0, 0.05]", "weights = [0.05]");
    assert!(err.to_string().contains("control_effort.weights"), "{err}");
    let err = build("threads = 2, chunk = 64", "threads = 2, chunk = 0");
    assert_eq!(err.field(), Some("backend.chunk"));
    // Threads past the cap are refused before any is spawned.
    let err = build("threads = 2, chunk = 64", "threads = 100000, chunk = 64");
    assert_eq!(err.field(), Some("backend.threads"));
    // Without the `wgpu` feature the kind parses and building it says how to get it.
    if cfg!(not(feature = "wgpu")) {
        let err = build(r#"kind = "rayon", threads = 2, chunk = 64"#, r#"kind = "wgpu""#);
        assert!(err.to_string().contains("--features wgpu"), "{err}");
    }
}

#[test]
fn a_missing_file_is_a_parse_error_naming_it() {
    let err = load(&shipped("no_such_file.toml")).unwrap_err();
    assert!(
        matches!(&err, ConfigError::Parse { source_name, .. } if source_name.ends_with("no_such_file.toml")),
        "{err}"
    );
}

/// Every kind of `mppi-dynamics` and `mppi-costs` is registered in a binary that names only
/// this crate (the typetag impls are linked through its `use ... as _`).
#[test]
fn every_library_kind_is_linked() {
    let text = shipped_text("unicycle_obstacles.toml");
    let head = &text[..text.find("[problem.dynamics]").unwrap()];
    for (dynamics, nx) in [
        ("{ kind = \"unicycle\" }", 3),
        ("{ kind = \"kinematic_bicycle\", wheelbase = 1.0 }", 4),
        ("{ kind = \"double_integrator\" }", 4),
        ("{ kind = \"with_control_change\", model = { kind = \"unicycle\" } }", 7),
    ] {
        // The control-rate term needs the state that carries the control's change.
        let wrapped = dynamics.contains("with_control_change");
        let zeros = format!("[{}]", vec!["0.0"; nx].join(", "));
        let ones = format!("[{}]", vec!["1.0"; nx].join(", "));
        let file = format!(
            "{}\n[problem]\ndynamics = {dynamics}\ncosts = [\n{}\n]\n",
            head.replacen("state = [0.0, 0.0, 0.0]", &format!("state = {zeros}"), 1),
            [
                "{ kind = \"goal_distance\", goal = [1.0, 0.0], weight = 1.0 }".to_string(),
                "{ kind = \"terminal_goal\", goal = [1.0, 0.0], weight = 1.0 }".into(),
                "{ kind = \"path_deviation\", path = [[0.0, 0.0], [1.0, 0.0]], weight = 1.0 }".into(),
                "{ kind = \"control_effort\", weights = [0.1, 0.1] }".into(),
                "{ kind = \"agent_clearance\", weight = 1.0, radius = 0.5 }".into(),
                "{ kind = \"pgif\" }".into(),
                "{ kind = \"fixed_obstacles\", weight = 1.0, margin = 0.2, discs = [[2.0, 0.0, 0.5]] }".into(),
                format!("{{ kind = \"state_tracking\", reference = [{ones}], weights = {ones} }}"),
                format!("{{ kind = \"state_limits\", min = {zeros}, max = {ones}, weight = 1.0 }}"),
                "{ kind = \"control_tracking\", target = [1.0, 0.0], weights = [0.1, 0.1] }".into(),
            ]
            .into_iter()
            .chain(wrapped.then(|| "{ kind = \"control_rate\", weights = [0.1, 0.1] }".into()))
            .collect::<Vec<_>>()
            .join(",\n")
        );
        let mut spec = parse(&file, "all kinds").unwrap_or_else(|e| panic!("{e}"));
        spec.steps = 2;
        let result = run(&spec, |_| {}).unwrap();
        assert_eq!(result.cost_names.len(), 10 + usize::from(wrapped));
    }
}

#[test]
fn a_bad_option_value_names_the_option() {
    let run = |args: &[&str]| {
        let out = std::process::Command::new(env!("CARGO_BIN_EXE_config-run"))
            .args(args)
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        String::from_utf8_lossy(&out.stderr).into_owned()
    };
    let err = run(&["--every", "x"]);
    assert!(err.contains("invalid value 'x' for '--every <N>'"), "{err}");
    let err = run(&["--evry", "3"]);
    assert!(err.contains("unexpected argument '--evry'"), "{err}");
}

#[test]
fn a_non_finite_check_goal_is_named() {
    let text = shipped_text("unicycle_obstacles.toml");
    let from = "check = { goal = [10.0, 0.0],";
    assert!(text.contains(from));
    let spec = parse(&text.replacen(from, "check = { goal = [nan, 0.0],", 1), "nan-goal.toml").unwrap();
    let Err(e) = mppi_problems::config_run::build(&spec) else {
        panic!("a NaN goal was accepted");
    };
    let e = e.to_string();
    assert!(e.contains("invalid check.goal = [NaN, 0.0]: must be finite"), "{e}");
}
