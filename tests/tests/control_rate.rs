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

/// The cart-pole held upright from a 0.3 rad tilt by tracking costs (as a user of issue 37
/// wrote it: `StateTracking` with two zero weights for the carried control and its change),
/// K = 512, T = 25 at 0.05 s, lambda 10, sigma 2 N, 8 s: the mean |du| of the executed
/// commands (N per step) over noise seeds 1 to 5, with or without the library default's
/// Savitzky-Golay smoothing, for a rate weight (0: without the term). Panics if the pole
/// leaves +-0.31 rad.
fn cart_pole_mean_change(rate_weight: f32, savitzky_golay: bool) -> f32 {
    use mppi_dynamics::CartPole;
    let runs = (1..=5).map(|seed| {
        let tracking = StateTracking {
            angles: vec![2],
            ..StateTracking::to_state(vec![0.0; 6], vec![1.0, 0.1, 20.0, 0.5, 0.0, 0.0])
        };
        let problem = mppi::Problem::new(WithControlChange::new(CartPole::default()))
            .with_cost(tracking)
            .with_cost(ControlRate {
                weights: vec![rate_weight],
            });
        let mut config = mppi::MppiConfig::for_bounds(&[-10.0], &[10.0]);
        (
            config.samples,
            config.horizon,
            config.dt,
            config.temperature,
            config.seed,
        ) = (512, 25, 0.05, 10.0, seed);
        config.noise.sigma = vec![2.0];
        if !savitzky_golay {
            config.update.smoothing = None;
        }
        let mut ctrl = mppi::Controller::new(config, problem, mppi::SerialBackend::default()).unwrap();
        let mut x = [0.0, 0.0, 0.3, 0.0, 0.0, 0.0];
        let mut change = 0.0;
        for step in 0..160 {
            let u = ctrl.command(&x).unwrap().to_vec();
            change += (u[0] - x[4]).abs();
            step_single(ctrl.problem().dynamics(), &mut x, &u, 0.05);
            assert!(x[2].abs() < 0.31, "seed {seed} step {step}: theta {}", x[2]);
        }
        change / 160.0
    });
    runs.sum::<f32>() / 5.0
}

/// The numbers of `ControlRate`'s docs: the term smooths the executed commands where nothing
/// else does, and adds little to the Savitzky-Golay smoothing of the library default.
#[test]
fn on_the_cart_pole_the_rate_term_smooths_without_savitzky_golay_and_adds_little_to_it() {
    let (raw, rate) = (cart_pole_mean_change(0.0, false), cart_pole_mean_change(0.2, false));
    let (sg, sg_rate) = (cart_pole_mean_change(0.0, true), cart_pole_mean_change(0.2, true));
    eprintln!(
        "mean |du| (N per step, seeds 1-5): {raw:.3} plain, {rate:.3} with ControlRate 0.2, \
         {sg:.3} with Savitzky-Golay, {sg_rate:.3} with both"
    );
    assert!(rate < 0.5 * raw, "{rate} vs {raw}");
    assert!(sg < rate, "Savitzky-Golay alone {sg} vs the rate term alone {rate}");
    assert!(
        sg_rate > 0.9 * sg && sg_rate < sg,
        "both {sg_rate} vs Savitzky-Golay {sg}"
    );
}
