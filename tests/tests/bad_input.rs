//! Bad configs, config files and solve inputs give typed errors that name what is wrong.

mod common;

// The typetag registrations of the cost, dynamics and predictor kinds live in crates this
// binary would otherwise never reference; without these the linker drops them.
use mppi_costs as _;
use mppi_dynamics as _;
use mppi_predictors as _;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use common::{fingerprint, paper_problem, predictions, three_pedestrians};
use mppi::{
    ConfigError, Controller, FnCost, FnDynamics, MppiConfig, Problem, ProblemSpec, SerialBackend, SolveContext,
    SolveError,
};
use mppi_costs::{ControlEffort, GoalDistance};

fn build(config: MppiConfig, problem: Problem) -> Result<Controller, ConfigError> {
    Controller::new(config, problem, SerialBackend::default())
}

/// The error `Controller::new` gives for the paper preset changed by `mutate`.
fn config_error(mutate: impl FnOnce(&mut MppiConfig)) -> ConfigError {
    let mut config = MppiConfig::paper();
    mutate(&mut config);
    match build(config, paper_problem(true)) {
        Ok(_) => panic!("the config was accepted"),
        Err(e) => e,
    }
}

/// Asserts that `err` is an invalid-value error for `field` whose message names it.
fn assert_names(err: &ConfigError, field: &str) {
    assert_eq!(err.field(), Some(field), "{err:?}");
    let message = err.to_string();
    assert!(message.contains(field), "message {message:?} does not name {field}");
}

#[test]
fn each_bad_config_value_names_its_field() {
    assert_names(&config_error(|c| c.samples = 0), "samples");
    assert_names(&config_error(|c| c.horizon = 0), "horizon");
    // The paper's rollout points need two points (the current state and one more).
    assert_names(&config_error(|c| c.horizon = 1), "horizon");
    for dt in [0.0, -0.1, f32::NAN, f32::INFINITY] {
        assert_names(&config_error(|c| c.dt = dt), "dt");
    }
    for temperature in [0.0, -1000.0, f32::NAN] {
        assert_names(&config_error(|c| c.temperature = temperature), "temperature");
    }
    assert_names(&config_error(|c| c.noise.sigma[0] = -1.0), "noise_sigma[0]");
    assert_names(&config_error(|c| c.noise.sigma[1] = f32::NAN), "noise_sigma[1]");
    assert_names(&config_error(|c| c.quirks.update_divisor = 0.0), "update_divisor");
    assert_names(
        &config_error(|c| c.initial_control = Some(vec![0.0, f32::NAN])),
        "initial_control",
    );
    let inverted = config_error(|c| c.control_min[1] = 2.0);
    assert_names(&inverted, "control_min[1]");
    assert!(inverted.to_string().contains("control_max"), "{inverted}");
    assert_names(&config_error(|c| c.control_max[0] = f32::INFINITY), "control_max[0]");
}

#[test]
fn dimension_mismatches_name_both_sides() {
    let dim = |err: ConfigError| match err {
        ConfigError::Dimension { what, expected, got } => (what, expected, got),
        other => panic!("not a dimension error: {other:?}"),
    };
    let (what, expected, got) = dim(config_error(|c| c.noise.sigma.push(1.0)));
    let model = "vs the control channels of unicycle";
    assert_eq!((what.as_str(), expected, got), (&*format!("noise_sigma {model}"), 2, 3));
    let (what, expected, got) = dim(config_error(|c| c.control_max.truncate(1)));
    assert_eq!((what.as_str(), expected, got), (&*format!("control_max {model}"), 2, 1));
    // Three entries in control_min name control_min, not control_max.
    let (what, expected, got) = dim(config_error(|c| c.control_min.push(0.0)));
    assert_eq!((what.as_str(), expected, got), (&*format!("control_min {model}"), 2, 3));

    // A cost with one weight per control channel, checked against the model when the
    // controller is built.
    let effort = paper_problem(false).with_cost(ControlEffort {
        weights: vec![1.0, 1.0, 1.0],
    });
    let (what, expected, got) = dim(build(MppiConfig::paper(), effort).err().unwrap());
    assert_eq!((what.as_str(), expected, got), ("control_effort.weights", 2, 3));

    // Too few tracking weights for a cart-pole, with the right reference: the weights are
    // named, not the reference row they disagree with.
    let target = mppi_costs::StateTracking::to_state(vec![0.0; 4], vec![1.0, 1.0]);
    let config = MppiConfig::for_bounds(&[-10.0], &[10.0]);
    let cart_pole = Problem::new(mppi_dynamics::CartPole::default()).with_cost(target);
    let (what, expected, got) = dim(build(config, cart_pole).err().unwrap());
    assert_eq!(
        (what.as_str(), expected, got),
        ("state_tracking.weights (state components)", 4, 2)
    );

    // A model with 3 controls against a config for 2 channels.
    let model = FnDynamics::new("three-input model", 3, 3, |_x: &mut [f32], _u: &[f32], _dt| {}).unwrap();
    let err = build(MppiConfig::paper(), Problem::new(model)).err().unwrap();
    let message = err.to_string();
    let (what, expected, got) = dim(err);
    assert!(
        what.contains("three-input model") && what.contains("control channels"),
        "{what}"
    );
    assert_eq!((expected, got), (3, 2));
    assert!(message.contains("expected 3, got 2"), "{message}");

    // Planar costs need (x, y) in the state.
    let line = FnDynamics::new("line", 1, 2, |x: &mut [f32], u: &[f32], dt| x[0] += u[0] * dt).unwrap();
    let err = build(
        MppiConfig::paper(),
        Problem::new(line).with_cost(common::goal_distance()),
    )
    .err()
    .unwrap();
    assert_names(&err, "goal_distance.state_dim");

    // Closure models check their own dimensions.
    assert_names(
        &FnDynamics::new("empty", 0, 1, |_: &mut [f32], _: &[f32], _| {})
            .err()
            .unwrap(),
        "dynamics.state_dim",
    );
}

/// A problem file with the paper's costs plus every other kind, on `dynamics`.
fn problem_toml(dynamics: &str) -> String {
    format!(
        r#"
[dynamics]
{dynamics}

[[costs]]
kind = "goal_distance"
goal = [14.0, 0.0]
weight = 1000.0

[[costs]]
kind = "terminal_goal"
goal = [14.0, 0.0]
weight = 1000.0

[[costs]]
kind = "path_deviation"
path = [[0.0, 0.0], [15.0, 0.0]]
weight = 5000.0
form = "norm"
extend_ends = true

[[costs]]
kind = "pgif"
weight = 1e6
sigma_perp = 0.6
standing = {{ mode = "isotropic", blend_speed = 0.2, sigma = 0.6 }}

[[costs]]
kind = "agent_clearance"
weight = 1e6
radius = 0.5

[[costs]]
kind = "control_effort"
weights = [0.5, 0.25]
"#
    )
}

const UNICYCLE: &str = r#"kind = "unicycle""#;
const BICYCLE: &str = "kind = \"kinematic_bicycle\"\nwheelbase = 0.5";

fn parse(text: &str) -> Result<ProblemSpec, String> {
    toml::from_str::<ProblemSpec>(text).map_err(|e| e.to_string())
}

/// The build error of `problem_toml(UNICYCLE)` with `from` replaced by `to`.
fn build_error(from: &str, to: &str) -> ConfigError {
    let text = problem_toml(UNICYCLE);
    assert!(text.contains(from), "{from} is not in the file");
    parse(&text.replacen(from, to, 1)).unwrap().build().err().unwrap()
}

#[test]
fn bad_weights_in_cost_specs_name_the_field() {
    for weight in ["nan", "-1.0", "inf"] {
        assert_names(
            &build_error("weight = 1000.0", &format!("weight = {weight}")),
            "goal_distance.weight",
        );
        assert_names(
            &build_error("weight = 5000.0", &format!("weight = {weight}")),
            "path_deviation.weight",
        );
        assert_names(
            &build_error("weight = 1e6", &format!("weight = {weight}")),
            "pgif.weight",
        );
        assert_names(
            &build_error("weight = 1e6\nradius", &format!("weight = {weight}\nradius")),
            "agent_clearance.weight",
        );
        assert_names(
            &build_error("weights = [0.5, 0.25]", &format!("weights = [0.5, {weight}]")),
            "control_effort.weights[1]",
        );
    }
    // The second `weight = 1000.0` is the terminal goal's.
    let text = problem_toml(UNICYCLE);
    let at = text.match_indices("weight = 1000.0").nth(1).unwrap().0;
    let terminal = format!("{}weight = nan{}", &text[..at], &text[at + "weight = 1000.0".len()..]);
    assert_names(
        &parse(&terminal).unwrap().build().err().unwrap(),
        "terminal_goal.weight",
    );
    // Other bad values are named the same way.
    assert_names(&build_error("sigma_perp = 0.6", "sigma_perp = 0.0"), "pgif.sigma_perp");
    assert_names(&build_error("radius = 0.5", "radius = -0.5"), "agent_clearance.radius");
    assert_names(
        &build_error("path = [[0.0, 0.0], [15.0, 0.0]]", "path = [[0.0, 0.0]]"),
        "path_deviation.path",
    );
    assert_names(
        &build_error("goal = [14.0, 0.0]", "goal = [nan, 0.0]"),
        "goal_distance.goal",
    );
    let bicycle = problem_toml(BICYCLE).replace("wheelbase = 0.5", "wheelbase = 0.0");
    assert_names(
        &parse(&bicycle).unwrap().build().err().unwrap(),
        "kinematic_bicycle.wheelbase",
    );
    // A NaN weight built in code is caught at build time too.
    let spec: &dyn mppi::CostSpec = &GoalDistance {
        goal: [1.0, 2.0],
        weight: f32::NAN,
    };
    assert_names(&spec.build().err().unwrap(), "goal_distance.weight");
}

#[test]
fn struct_literals_are_checked_when_the_controller_is_built() {
    let bad = paper_problem(false).with_cost(mppi_costs::TerminalGoal {
        goal: [14.0, 0.0],
        weight: -1.0,
    });
    assert_names(&build(MppiConfig::paper(), bad).err().unwrap(), "terminal_goal.weight");
    let car = Problem::new(mppi_dynamics::KinematicBicycle { wheelbase: 0.0 });
    let config = MppiConfig::for_bounds(&[-1.0, -0.5], &[1.0, 0.5]);
    assert_names(&build(config, car).err().unwrap(), "kinematic_bicycle.wheelbase");
}

#[test]
fn the_retired_static_obstacles_kind_names_its_successors() {
    let text = problem_toml(UNICYCLE).replace("\"agent_clearance\"", "\"static_obstacles\"");
    let err = parse(&text).unwrap_err();
    assert!(
        err.contains("agent_clearance") && err.contains("fixed_obstacles"),
        "{err}"
    );
}

#[test]
fn unknown_kinds_are_named() {
    let text = problem_toml(UNICYCLE);
    let err = parse(&text.replace("\"agent_clearance\"", "\"agent_clearanc\"")).unwrap_err();
    assert!(err.contains("unknown variant `agent_clearanc`"), "{err}");
    // The message lists the kinds this binary knows.
    assert!(err.contains("agent_clearance") && err.contains("pgif"), "{err}");
    let err = parse(&problem_toml(r#"kind = "hovercraft""#)).unwrap_err();
    assert!(err.contains("hovercraft") && err.contains("unicycle"), "{err}");
    let err = toml::from_str::<Box<dyn mppi_predictors::PredictorSpec>>("kind = \"crystal_ball\"")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("crystal_ball") && err.contains("constant_velocity"),
        "{err}"
    );
}

#[test]
fn misspelt_fields_are_named() {
    let text = problem_toml(UNICYCLE);
    let named = |from: &str, to: &str, misspelt: &str| {
        assert!(text.contains(from), "{from} is not in the file");
        let err = parse(&text.replacen(from, to, 1)).unwrap_err();
        assert!(err.contains(&format!("unknown field `{misspelt}`")), "{err}");
    };
    named("weight = 1000.0", "wieght = 1000.0", "wieght");
    named("extend_ends", "extend_end", "extend_end");
    named("blend_speed", "blend_sped", "blend_sped");
    named("radius", "raduis", "raduis");
    named("[[costs]]", "[[cost]]", "cost");
    // The kind need not come first.
    named(
        "kind = \"goal_distance\"\ngoal = [14.0, 0.0]",
        "goal = [14.0, 0.0]\ngoal_wieght = 1.0\nkind = \"goal_distance\"",
        "goal_wieght",
    );
    // Bicycle parameters too.
    let err = parse(&problem_toml("kind = \"kinematic_bicycle\"\nwheel_base = 0.5")).unwrap_err();
    assert!(err.contains("unknown field `wheel_base`"), "{err}");

    // The controller's config, from TOML.
    let config = toml::to_string(&MppiConfig::paper()).unwrap();
    assert_eq!(toml::from_str::<MppiConfig>(&config).unwrap(), MppiConfig::paper());
    for (field, misspelt) in [
        ("temperature", "temprature"),
        ("noise_sigma", "noise_sigmas"),
        ("shift_nominal", "shift"),
    ] {
        let err = toml::from_str::<MppiConfig>(&config.replacen(field, misspelt, 1))
            .unwrap_err()
            .to_string();
        assert!(err.contains(&format!("unknown field `{misspelt}`")), "{err}");
    }
    let err = toml::from_str::<MppiConfig>(&config.replacen(
        "rollout_points = \"from_current\"",
        "rollout_points = \"from_now\"",
        1,
    ))
    .unwrap_err()
    .to_string();
    assert!(err.contains("from_now"), "{err}");
}

#[test]
fn problem_spec_with_every_kind_loads_builds_and_round_trips() {
    for (dynamics, config) in [
        (UNICYCLE, MppiConfig::paper()),
        (
            BICYCLE,
            // Acceleration and steering angle.
            MppiConfig::for_bounds(&[-2.0, -0.5], &[2.0, 0.5]),
        ),
    ] {
        let spec = parse(&problem_toml(dynamics)).unwrap();
        let problem = spec.build().unwrap();
        let names = [
            "goal_distance",
            "terminal_goal",
            "path_deviation",
            "pgif",
            "agent_clearance",
            "control_effort",
        ];
        assert_eq!(problem.cost_names().collect::<Vec<_>>(), names);
        let nx = problem.dynamics().state_dim();

        // Written back and read again, the spec is the same and solves the same.
        let toml_text = toml::to_string(&spec).unwrap();
        let again = parse(&toml_text).unwrap();
        assert_eq!(toml::to_string(&again).unwrap(), toml_text);
        let json = serde_json::to_string(&spec).unwrap();
        assert_eq!(
            serde_json::to_string(&serde_json::from_str::<ProblemSpec>(&json).unwrap()).unwrap(),
            json
        );

        let solve = |problem: Problem| {
            let mut ctrl = build(config.clone(), problem).unwrap();
            let agents = predictions(&ctrl, &three_pedestrians(), 0.0);
            let state = vec![0.0f32; nx];
            let report = ctrl
                .solve(&SolveContext::new(0.0, &state).with_agents(&agents))
                .unwrap();
            assert!(report.min_cost.is_finite() && report.non_finite == 0);
            assert!(
                report.best_terms.iter().all(|t| t.is_finite() && *t >= 0.0),
                "{:?}",
                report.best_terms
            );
            fingerprint(report)
        };
        assert_eq!(solve(problem), solve(again.build().unwrap()), "{dynamics}");
    }
    // Predictor specs load and build too.
    for text in [
        "kind = \"constant_velocity\"\nwindow = 3",
        "kind = \"circular_orbit\"\nwindow = 8\nmax_radius = 50.0",
    ] {
        let spec: Box<dyn mppi_predictors::PredictorSpec> = toml::from_str(text).unwrap();
        spec.build().unwrap();
    }
}

#[test]
fn bad_states_are_solve_errors_and_leave_the_controller_as_it_was() {
    let mut ctrl = build(MppiConfig::paper(), paper_problem(true)).unwrap();
    let nominal = ctrl.nominal().to_vec();
    for state in [
        &[0.0f32, 0.0][..],
        &[0.0, 0.0, 0.0, 0.0],
        &[f32::NAN, 0.0, 0.0],
        &[0.0, f32::INFINITY, 0.0],
    ] {
        match ctrl.solve(&SolveContext::new(0.0, state)) {
            Err(SolveError::State(message)) => assert!(!message.is_empty()),
            other => panic!("state {state:?}: {other:?}"),
        }
        assert_eq!(ctrl.nominal(), nominal);
    }
    // Failed solves consumed no noise: the next solve is the one a fresh controller makes.
    let after = fingerprint(ctrl.solve(&SolveContext::new(0.0, &[0.0; 3])).unwrap());
    let mut fresh = build(MppiConfig::paper(), paper_problem(true)).unwrap();
    assert_eq!(
        after,
        fingerprint(fresh.solve(&SolveContext::new(0.0, &[0.0; 3])).unwrap())
    );
}

#[test]
fn predictions_shorter_than_the_horizon_are_a_context_error() {
    let mut ctrl = build(MppiConfig::paper(), paper_problem(true)).unwrap();
    let nominal = ctrl.nominal().to_vec();
    let short = mppi::AgentPredictions::from_fn(&[0.1, 0.2], &[mppi::AgentState::new(3.0, 0.0, 0.0, 1.0)], |_, _| {
        mppi::AgentState::new(3.0, 0.0, 0.0, 1.0)
    });
    match ctrl.solve(&SolveContext::new(0.0, &[0.0; 3]).with_agents(&short)) {
        Err(SolveError::Context { cost, message }) => {
            assert!(
                cost == "pgif" && message.contains("2 steps") && message.contains("40"),
                "{cost}: {message}"
            )
        }
        other => panic!("{other:?}"),
    }
    assert_eq!(ctrl.nominal(), nominal);
}

const TRAP_Y: f32 = 0.3;

/// The paper's problem plus a term that is `bad` for rollouts ending above `y = TRAP_Y`.
fn trapped_problem(bad: f32) -> Problem {
    paper_problem(false).with_cost(
        FnCost::new("trap", |_: &[f32], _: &[f32], _| 0.0)
            .with_terminal(move |x: &[f32]| if x[1] > TRAP_Y { bad } else { 0.0 }),
    )
}

#[test]
fn non_finite_rollouts_are_counted_and_get_no_weight() {
    let config = MppiConfig::paper();
    let k = config.samples;
    let x = [0.0f32, 0.0, 0.0];
    let mut nan = build(config.clone(), trapped_problem(f32::NAN)).unwrap();
    nan.record_rollouts(1);
    // The same problem with a huge but finite cost instead, whose weights underflow to zero.
    let mut huge = build(config.clone(), trapped_problem(1e30)).unwrap();
    let (lo, hi) = (config.control_min.clone(), config.control_max.clone());
    for _ in 0..3 {
        let report = nan.solve(&SolveContext::new(0.0, &x)).unwrap();
        // Exactly the rollouts whose last costed point is above the trap are non-finite.
        let trapped = report
            .recorded_rollouts()
            .filter_map(|(_, points)| points.last())
            .filter(|last| last[1] > TRAP_Y)
            .count();
        assert!(trapped > 0 && trapped < k, "{trapped} of {k} trapped: adjust TRAP_Y");
        assert_eq!(report.non_finite, trapped);
        assert!(report.min_cost.is_finite() && report.mean_cost.is_finite());
        assert!(
            (1.0..=k as f32).contains(&report.effective_sample_size),
            "{}",
            report.effective_sample_size
        );
        for (i, u) in report.optimal.iter().enumerate() {
            assert!(
                u.is_finite() && (lo[i % 2]..=hi[i % 2]).contains(u),
                "optimal[{i}] = {u}"
            );
        }
        let best = report.best_rollout;
        let (best_index, best_points) = report.recorded_rollouts().nth(best).unwrap();
        assert_eq!(best_index, best);
        assert!(
            best_points.last().unwrap()[1] <= TRAP_Y,
            "the best rollout is a trapped one"
        );
        let (optimal, ess, min) = (report.optimal.clone(), report.effective_sample_size, report.min_cost);

        // Non-finite costs are weighted exactly like costs too large to matter.
        let other = huge.solve(&SolveContext::new(0.0, &x)).unwrap();
        assert_eq!(other.non_finite, 0);
        assert_eq!(
            (
                other.best_rollout,
                other.min_cost.to_bits(),
                other.effective_sample_size.to_bits()
            ),
            (best, min.to_bits(), ess.to_bits())
        );
        assert_eq!(
            other.optimal.iter().map(|u| u.to_bits()).collect::<Vec<_>>(),
            optimal.iter().map(|u| u.to_bits()).collect::<Vec<_>>()
        );
    }
}

#[test]
fn all_non_finite_is_an_error_and_keeps_the_nominal() {
    let broken = Arc::new(AtomicBool::new(false));
    let flag = Arc::clone(&broken);
    let problem = paper_problem(false).with_cost(FnCost::new("sometimes broken", move |_: &[f32], _: &[f32], _| {
        if flag.load(Ordering::Relaxed) { f32::NAN } else { 0.0 }
    }));
    // The library default shifts the nominal after each solve: a failed one must not.
    let config = MppiConfig::for_bounds(&[0.0, -1.5], &[2.0, 1.5]);
    let k = config.samples;
    let mut ctrl = build(config, problem).unwrap();
    let x = [0.0f32, 0.0, 0.0];
    for _ in 0..2 {
        ctrl.solve(&SolveContext::new(0.0, &x)).unwrap();
    }
    let nominal = ctrl.nominal().to_vec();
    assert!(
        nominal.iter().any(|u| *u != 0.0),
        "the nominal should have moved away from its start"
    );
    broken.store(true, Ordering::Relaxed);
    for _ in 0..2 {
        assert_eq!(
            ctrl.solve(&SolveContext::new(0.0, &x)).unwrap_err(),
            SolveError::AllNonFinite { samples: k }
        );
        assert_eq!(ctrl.nominal(), nominal);
    }
    broken.store(false, Ordering::Relaxed);
    let report = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap();
    assert_eq!(report.non_finite, 0);
}
