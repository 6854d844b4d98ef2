//! A control-rate term makes the closed loop's commands smoother: the double integrator,
//! carrying its last control and its change, drives to a target with and without the term on
//! the same seed.

use mppi::step_single;
use mppi_costs::{ControlRate, StateTracking};
use mppi_dynamics::{DoubleIntegrator, WithControlChange};

/// Temperature and rate weight of the smoothed run. The term is paid mostly by the sampling
/// noise (about `2 sigma^2` per channel and point), so a weight too high for the temperature
/// makes most solves degenerate and the commands rougher, not smoother: at lambda = 1 and
/// weight 1 this loop had 57 of 60 solves degenerate and 3.7 times the roughness.
const TEMPERATURE: f32 = 10.0;
const RATE: f32 = 1.0;

/// Sum of squared command changes over 60 steps to (3, 1), the final distance to it, and the
/// number of degenerate solves.
fn run(rate_weight: f32) -> (f32, f32, usize) {
    let goal = StateTracking::to_state(
        [3.0, 1.0].into_iter().chain([0.0; 6]).collect(),
        [1.0, 1.0, 0.1, 0.1].into_iter().chain([0.0; 4]).collect(),
    );
    let problem = mppi::Problem::new(WithControlChange::new(DoubleIntegrator))
        .with_cost(goal)
        .with_cost(ControlRate {
            weights: vec![rate_weight; 2],
        });
    let mut config = mppi::MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0]);
    config.temperature = TEMPERATURE;
    // No smoothing and white noise: the rate term is the only smoother.
    (config.update.smoothing, config.noise.time_correlation) = (None, 0.0);
    let mut ctrl = mppi::Controller::new(config, problem, mppi::SerialBackend::default()).unwrap();
    // Position, velocity, the command applied last and its change (none yet).
    let mut x = [0.0f32; 8];
    let (mut roughness, mut degenerate) = (0.0, 0);
    for _ in 0..60 {
        let u = ctrl.command(&x).unwrap().to_vec();
        roughness += (u[0] - x[4]).powi(2) + (u[1] - x[5]).powi(2);
        degenerate += usize::from(ctrl.report().degenerate);
        step_single(ctrl.problem().dynamics(), &mut x, &u, 0.1);
        assert_eq!(&x[4..6], &u[..], "the state carries the command applied last");
    }
    (roughness, (x[0] - 3.0).hypot(x[1] - 1.0), degenerate)
}

#[test]
fn the_rate_term_smooths_the_commands() {
    let (rough, rough_miss, rough_degenerate) = run(0.0);
    let (smooth, smooth_miss, smooth_degenerate) = run(RATE);
    eprintln!(
        "sum of squared command changes: {rough} without, {smooth} with; misses {rough_miss}, {smooth_miss}; \
         degenerate solves {rough_degenerate}, {smooth_degenerate}"
    );
    assert!(smooth < 0.6 * rough, "{smooth} vs {rough}");
    assert!(smooth_degenerate <= 3, "{smooth_degenerate} degenerate solves");
    assert!(rough_miss < 0.2 && smooth_miss < 0.2, "{rough_miss} {smooth_miss}");
}
