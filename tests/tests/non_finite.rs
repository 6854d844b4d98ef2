//! The solve's invariant: a rollout whose states, controls or cost are not finite is excluded
//! and counted whatever the costs make of it, and the nominal, its trajectory and the command
//! are always finite (or the solve is an error and the nominal is kept).

use mppi::{
    AgentPredictions, AgentState, Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext,
    SolveError,
};
use mppi::{NoiseSettings, UpdateSettings};
use mppi_costs::GoalDistance;
use mppi_cpu::RayonBackend;

/// A point in the plane driven by its velocity that falls off a cliff at `x > 1`: past it,
/// its position is NaN.
fn cliff() -> Problem {
    let model = FnDynamics::new("cliff", 2, 2, |x: &mut [f32], u: &[f32], dt| {
        x[0] += u[0] * dt;
        x[1] += u[1] * dt;
        if x[0] > 1.0 {
            x[1] = f32::NAN;
        }
    })
    .unwrap();
    // The min over the horizon ignores NaN: alone, this cost hides the fall.
    Problem::new(model).with_cost(GoalDistance {
        goal: [3.0, 0.0],
        weight: 1.0,
    })
}

fn cliff_config() -> MppiConfig {
    let mut config = MppiConfig::for_bounds(&[-2.0, -2.0], &[2.0, 2.0]);
    (config.samples, config.horizon, config.noise.sigma) = (256, 20, vec![1.5, 0.5]);
    config
}

#[test]
fn rollouts_with_non_finite_states_are_excluded_and_counted_whatever_the_costs() {
    for threads in [1, 2] {
        let backend = RayonBackend::new(threads, 16).unwrap();
        let mut ctrl = Controller::new(cliff_config(), cliff(), backend).unwrap();
        ctrl.record_rollouts(1);
        let report = ctrl.solve(&SolveContext::new(0.0, &[0.0, 0.0])).unwrap().clone();
        let fell: Vec<usize> = report
            .recorded_rollouts()
            .filter_map(|(k, mut points)| points.any(|p| p.iter().any(|v| !v.is_finite())).then_some(k))
            .collect();
        assert!(fell.len() > 10, "the test needs rollouts that fall: {}", fell.len());
        assert_eq!(report.non_finite, fell.len());
        for &k in &fell {
            assert!(ctrl.rollout_costs()[k].is_nan(), "rollout {k}");
            assert_eq!(ctrl.weights()[k], 0.0, "rollout {k}");
        }
        assert!(report.optimal.iter().chain(&report.trajectory).all(|v| v.is_finite()));
        assert!(report.nominal_cost.is_finite() && report.command().iter().all(|u| u.is_finite()));
    }
}

#[test]
fn a_nominal_whose_own_rollout_is_not_finite_is_an_error_and_is_not_kept() {
    // NaN wherever a control is near 0: symmetric rollouts that avoid it average into it.
    let model = FnDynamics::new("hole", 1, 1, |x: &mut [f32], u: &[f32], dt| {
        x[0] = if u[0].abs() < 0.2 { f32::NAN } else { x[0] + u[0] * dt };
    })
    .unwrap();
    let problem = Problem::new(model).with_cost(FnCost::new("flat", |_: &[f32], _: &[f32], _| 0.0));
    let config = {
        let base = MppiConfig::for_bounds(&[-1.0], &[1.0]);
        MppiConfig {
            samples: 512,
            horizon: 2,
            noise: NoiseSettings {
                sigma: vec![1.0],
                time_correlation: 0.0,
                ..base.noise
            },
            update: UpdateSettings {
                control_cost_weight: 0.0,
                smoothing: None,
                ..base.update
            },
            ..base
        }
    };
    let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
    let nominal = ctrl.nominal().to_vec();
    match ctrl.solve(&SolveContext::new(0.0, &[0.0])) {
        Err(e @ SolveError::NonFiniteNominal { .. }) => assert!(e.is_non_finite()),
        other => panic!("{other:?}"),
    }
    assert_eq!(ctrl.nominal(), nominal);
    assert!(ctrl.report().trajectory.iter().all(|v| v.is_finite()));
}

#[test]
fn a_non_finite_time_or_agent_is_an_input_error_naming_it() {
    let mut ctrl = Controller::new(cliff_config(), cliff(), SerialBackend::default()).unwrap();
    let nominal = ctrl.nominal().to_vec();
    let input = |ctrl: &mut Controller, time: f32, agents: &AgentPredictions| match ctrl
        .solve(&SolveContext::new(time, &[0.0, 0.0]).with_agents(agents))
    {
        Err(SolveError::Input { input, .. }) => input,
        other => panic!("{other:?}"),
    };
    let none = AgentPredictions::new();
    assert_eq!(input(&mut ctrl, f32::NAN, &none), "time");
    assert_eq!(input(&mut ctrl, f32::INFINITY, &none), "time");
    let times: Vec<f32> = ctrl.prediction_times(0.0).collect();
    let walker = AgentState::new(1.0, 0.0, 0.5, 0.0);
    let mut agents = AgentPredictions::from_fn(&times, &[walker; 2], |_, _| walker);
    agents.agent_mut(1)[5].position[0] = f32::NAN;
    assert_eq!(input(&mut ctrl, 0.0, &agents), "agents.predicted[1][5]");
    let lost = AgentState::new(f32::NAN, 0.0, 0.0, 0.0);
    let agents = AgentPredictions::from_fn(&times, &[walker, lost], |_, _| walker);
    assert_eq!(input(&mut ctrl, 0.0, &agents), "agents.current[1]");
    let mut bad_times = times.clone();
    bad_times[3] = f32::NAN;
    let agents = AgentPredictions::from_fn(&bad_times, &[walker], |_, _| walker);
    assert_eq!(input(&mut ctrl, 0.0, &agents), "agents.times[3]");
    assert_eq!(ctrl.nominal(), nominal);
}
