//! What may change between solves without a rebuild: the temperature, the noise sigma and the
//! control bounds, each validated by name and equal to a controller built with the new value.

use mppi::NoiseSettings;
use mppi::{Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext};

fn problem() -> Problem {
    let model = FnDynamics::new("integrator", 2, 2, |x: &mut [f32], u: &[f32], dt| {
        x[0] += u[0] * dt;
        x[1] += u[1] * dt;
    })
    .unwrap();
    Problem::new(model).with_cost(FnCost::new("to (1, 1)", |x: &[f32], _, _| {
        (x[0] - 1.0).powi(2) + (x[1] - 1.0).powi(2)
    }))
}

fn config() -> MppiConfig {
    MppiConfig {
        samples: 64,
        horizon: 10,
        ..MppiConfig::for_bounds(&[-1.0; 2], &[1.0; 2])
    }
}

/// Three solves' commands of a controller.
fn commands(ctrl: &mut Controller<SerialBackend>) -> Vec<Vec<f32>> {
    (0..3)
        .map(|i| {
            ctrl.solve(&SolveContext::new(i as f32 * 0.1, &[0.0, 0.0]))
                .unwrap()
                .command()
                .to_vec()
        })
        .collect()
}

#[test]
fn a_changed_setting_equals_a_controller_built_with_it() {
    let changed = {
        let base = config();
        MppiConfig {
            temperature: 0.2,
            control_min: vec![-0.5, -0.25],
            control_max: vec![0.5, 0.25],
            noise: NoiseSettings {
                sigma: vec![0.1, 0.3],
                ..base.noise
            },
            ..base
        }
    };
    let mut built = Controller::new(changed, problem(), SerialBackend::default()).unwrap();
    let mut set = Controller::new(config(), problem(), SerialBackend::default()).unwrap();
    set.set_temperature(0.2).unwrap();
    set.set_noise_sigma(&[0.1, 0.3]).unwrap();
    set.set_control_bounds(&[-0.5, -0.25], &[0.5, 0.25]).unwrap();
    assert_eq!(commands(&mut set), commands(&mut built));
    assert_eq!(set.config(), built.config());
}

#[test]
fn bad_values_are_refused_by_name_and_change_nothing() {
    let mut ctrl = Controller::new(config(), problem(), SerialBackend::default()).unwrap();
    let field = |e: mppi::ConfigError| e.field().map(str::to_string);
    assert_eq!(
        field(ctrl.set_temperature(0.0).unwrap_err()).as_deref(),
        Some("temperature")
    );
    assert_eq!(
        field(ctrl.set_temperature(f32::NAN).unwrap_err()).as_deref(),
        Some("temperature")
    );
    assert!(ctrl.set_noise_sigma(&[0.1]).is_err(), "one channel of two");
    assert!(ctrl.set_noise_sigma(&[f32::INFINITY, 0.1]).is_err());
    assert!(
        ctrl.set_control_bounds(&[1.0, 1.0], &[-1.0, -1.0]).is_err(),
        "min above max"
    );
    assert_eq!(ctrl.config(), &config());
    // Narrower bounds clip the nominal at once.
    ctrl.set_nominal(&[0.9; 20]).unwrap();
    ctrl.set_control_bounds(&[-0.5; 2], &[0.5; 2]).unwrap();
    assert!(ctrl.nominal().iter().all(|&u| u == 0.5), "{:?}", ctrl.nominal());
    // With a covariance, sigma is its diagonal: refused.
    let covariance = {
        let base = config();
        MppiConfig {
            noise: NoiseSettings {
                sigma: vec![1.0, 1.0],
                covariance: Some(vec![vec![1.0, 0.5], vec![0.5, 1.0]]),
                ..base.noise
            },
            ..base
        }
    };
    let mut ctrl = Controller::new(covariance, problem(), SerialBackend::default()).unwrap();
    assert_eq!(
        field(ctrl.set_noise_sigma(&[0.5, 0.5]).unwrap_err()).as_deref(),
        Some("noise_sigma")
    );
}
