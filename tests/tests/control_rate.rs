//! A control-rate term makes the closed loop's commands smoother: the double integrator, its
//! state as it is, drives to a target with and without the term on the same seed.

use mppi::step_single;
use mppi_costs::{ControlRate, StateTracking};
use mppi_dynamics::DoubleIntegrator;

/// Temperature and rate weight of the smoothed run. The term is paid mostly by the sampling
/// noise (about `2 sigma^2` per channel and point), so a weight too high for the temperature
/// makes most solves degenerate and the commands rougher, not smoother: at lambda = 1 and
/// weight 1 this loop had 57 of 60 solves degenerate and 3.7 times the roughness.
const TEMPERATURE: f32 = 10.0;
const RATE: f32 = 1.0;

/// Sum of squared command changes over 60 steps to (3, 1), the final distance to it, and the
/// number of degenerate solves.
fn run(rate_weight: f32) -> (f32, f32, usize) {
    let goal = StateTracking::to_state(vec![3.0, 1.0, 0.0, 0.0], vec![1.0, 1.0, 0.1, 0.1]);
    let problem = mppi::Problem::new(DoubleIntegrator)
        .with_cost(goal)
        .with_cost(ControlRate {
            weights: vec![rate_weight; 2],
        });
    let mut config = mppi::MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0]);
    config.temperature = TEMPERATURE;
    // No smoothing and white noise: the rate term is the only smoother.
    (config.update.smoothing, config.noise.time_correlation) = (None, 0.0);
    let mut ctrl = mppi::Controller::new(config, problem, mppi::SerialBackend::default()).unwrap();
    // Position and velocity; the command applied before the first is the initial control, 0.
    let (mut x, mut last) = ([0.0f32; 4], [0.0f32; 2]);
    let (mut roughness, mut degenerate) = (0.0, 0);
    for _ in 0..60 {
        let u = ctrl.command(&x).unwrap().to_vec();
        roughness += (u[0] - last[0]).powi(2) + (u[1] - last[1]).powi(2);
        degenerate += usize::from(ctrl.report().degenerate);
        step_single(ctrl.problem().dynamics(), &mut x, &u, 0.1);
        last.copy_from_slice(&u);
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

/// The cart-pole held upright from a 0.3 rad tilt by tracking costs,
/// K = 512, T = 25 at 0.05 s, lambda 10, sigma 2 N, 8 s: the mean |du| of the executed
/// commands (N per step) over noise seeds 1 to 5, with or without the library default's
/// Savitzky-Golay smoothing, for a rate weight (0: without the term). Panics if the pole
/// leaves +-0.31 rad.
fn cart_pole_mean_change(rate_weight: f32, savitzky_golay: bool) -> f32 {
    use mppi_dynamics::CartPole;
    let runs = (1..=5).map(|seed| {
        let tracking = StateTracking {
            angles: vec![2],
            ..StateTracking::to_state(vec![0.0; 4], vec![1.0, 0.1, 20.0, 0.5])
        };
        let problem = mppi::Problem::new(CartPole::default())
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
        let (mut x, mut last) = ([0.0, 0.0, 0.3, 0.0], 0.0);
        let mut change = 0.0;
        for step in 0..160 {
            let u = ctrl.command(&x).unwrap().to_vec();
            change += (u[0] - last).abs();
            last = u[0];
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

/// A cost that keeps the step before's controls it is given at the first point, rollout 0.
struct FirstPrevious(std::sync::Arc<std::sync::Mutex<Vec<f32>>>);

impl mppi::Cost for FirstPrevious {
    fn name(&self) -> &str {
        "first previous"
    }

    fn running(&self, point: usize, _: &mppi::Batch<'_>, control: &mppi::Batch<'_>, _: &mut [f32]) {
        let previous = control.previous().expect("a rollout's controls know the step before's");
        if point == 0 {
            *self.0.lock().unwrap() = (0..previous.dim()).map(|j| previous.get(j, 0)).collect();
        }
    }
}

/// The first step's change is against the command applied last: the initial control before
/// the first solve, then each solve's own command, one given with `set_applied_command`
/// (clipped to the bounds), and the initial control again after a reset.
#[test]
fn the_first_step_is_priced_against_the_command_applied_last() {
    let seen = std::sync::Arc::new(std::sync::Mutex::new(Vec::new()));
    let problem = mppi::Problem::new(DoubleIntegrator).with_cost(FirstPrevious(seen.clone()));
    let config = mppi::MppiConfig {
        initial_control: Some(vec![0.25, -0.5]),
        ..mppi::MppiConfig::for_bounds(&[-1.0, -1.0], &[1.0, 1.0])
    };
    let mut ctrl = mppi::Controller::new(config, problem, mppi::SerialBackend::default()).unwrap();
    let x = [0.0; 4];
    let first = ctrl.command(&x).unwrap().to_vec();
    assert_eq!(*seen.lock().unwrap(), [0.25, -0.5]);
    ctrl.command(&x).unwrap();
    assert_eq!(*seen.lock().unwrap(), first);
    ctrl.set_applied_command(&[3.0, 0.125]).unwrap();
    ctrl.command(&x).unwrap();
    assert_eq!(*seen.lock().unwrap(), [1.0, 0.125], "clipped to the bounds");
    ctrl.reset();
    ctrl.command(&x).unwrap();
    assert_eq!(*seen.lock().unwrap(), [0.25, -0.5]);
    let bad = ctrl.set_applied_command(&[f32::NAN, 0.0]).unwrap_err();
    assert!(bad.to_string().contains("applied command"), "{bad}");
}
