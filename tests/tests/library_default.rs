//! The library default's features through the controller: shift, control cost, adaptive
//! temperature, iterations and the time budget.

use mppi::UpdateSettings;
use mppi::{AdaptiveTemperature, Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext};

/// A 2-D point with velocity control and a quadratic pull to (1, -0.5).
fn point_problem() -> Problem {
    let model = FnDynamics::new("point", 2, 2, |x: &mut [f32], u: &[f32], dt| {
        x[0] += u[0] * dt;
        x[1] += u[1] * dt;
    })
    .unwrap();
    Problem::new(model).with_cost(FnCost::new("goal", |x: &[f32], _u: &[f32], _t| {
        (x[0] - 1.0).powi(2) + (x[1] + 0.5).powi(2)
    }))
}

fn default_config() -> MppiConfig {
    MppiConfig {
        samples: 256,
        horizon: 20,
        ..MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0])
    }
}

fn controller(config: MppiConfig) -> Controller {
    Controller::new(config, point_problem(), SerialBackend::default()).unwrap()
}

#[test]
fn shift_moves_the_sequence_one_step() {
    let mut ctrl = controller(default_config());
    let optimal = ctrl
        .solve(&SolveContext::new(0.0, &[0.0, 0.0]))
        .unwrap()
        .optimal
        .clone();
    let nominal = ctrl.nominal();
    assert_eq!(&nominal[..nominal.len() - 2], &optimal[2..]);
    assert_eq!(
        &nominal[nominal.len() - 2..],
        &optimal[optimal.len() - 2..],
        "the tail repeats the last control"
    );
    let mut unshifted = controller(MppiConfig {
        shift_nominal: false,
        ..default_config()
    });
    let optimal = unshifted
        .solve(&SolveContext::new(0.0, &[0.0, 0.0]))
        .unwrap()
        .optimal
        .clone();
    assert_eq!(unshifted.nominal(), &optimal[..]);
}

#[test]
fn control_cost_is_part_of_the_rollout_cost() {
    let mut ctrl = controller(default_config());
    let ctx_state = [0.2f32, 0.1];
    ctrl.solve(&SolveContext::new(0.0, &ctx_state)).unwrap();
    // The second solve samples around a non-zero nominal, so the term is non-zero.
    let report = ctrl.solve(&SolveContext::new(0.0, &ctx_state)).unwrap();
    assert!(report.control_cost != 0.0);
    let total: f32 = report.best_terms.iter().sum::<f32>() + report.control_cost;
    assert!(
        (total - report.min_cost).abs() <= 1e-5 * report.min_cost.abs().max(1.0),
        "{total} vs {}",
        report.min_cost
    );
}

#[test]
fn adaptive_temperature_reaches_the_target_ess() {
    let adaptive = AdaptiveTemperature {
        target_ess: 0.1,
        min: 1e-6,
        max: 1e6,
    };
    let mut ctrl = controller({
        let base = default_config();
        MppiConfig {
            update: UpdateSettings {
                adaptive_temperature: Some(adaptive),
                ..base.update
            },
            ..base
        }
    });
    for _ in 0..3 {
        let report = ctrl.solve(&SolveContext::new(0.0, &[0.0, 0.0])).unwrap();
        assert!(
            (report.effective_sample_size - 25.6).abs() < 0.5,
            "ESS {}",
            report.effective_sample_size
        );
        assert!(report.temperature > 1e-6 && report.temperature < 1e6 && report.temperature != 1.0);
    }
}

#[test]
fn more_iterations_improve_the_plan_and_a_budget_stops_them() {
    let cost_after = |iterations: usize| {
        let mut ctrl = controller(MppiConfig {
            iterations,
            shift_nominal: false,
            ..default_config()
        });
        let report = ctrl.solve(&SolveContext::new(0.0, &[0.0, 0.0])).unwrap();
        assert_eq!((report.iterations, report.deadline_hit), (iterations, false));
        report.nominal_cost
    };
    let (one, five) = (cost_after(1), cost_after(5));
    assert!(five < one, "five iterations {five} vs one {one}");
    // The smallest budget rounds to a deadline at the solve's start, which every clock has
    // passed after the first iteration, however fast the machine: exactly one iteration.
    let mut hurried = controller(MppiConfig {
        iterations: 1000,
        time_budget_ms: Some(f32::MIN_POSITIVE),
        ..default_config()
    });
    let report = hurried.solve(&SolveContext::new(0.0, &[0.0, 0.0])).unwrap();
    assert!(
        report.deadline_hit && report.iterations == 1,
        "{} iterations",
        report.iterations
    );
    assert!(report.command().iter().all(|u| u.is_finite()));
}
