//! Built-in parts swing a pendulum up once the angle is tracked as an angle: the gym pendulum
//! (pytorch_mppi's README problem: g / l = 15, 1 / (m l^2) = 3, torque in [-2, 2], T = 15,
//! lambda 1, noise variance 10) from hanging at rest, with `state_tracking` to upright.

use mppi::step_single;
use mppi::{Controller, MppiConfig, Problem, SerialBackend};
use mppi::{NoiseSettings, UpdateSettings};
use mppi_costs::StateTracking;
use mppi_costs::terms::wrap_angle;
use mppi_dynamics::Pendulum;

const DT: f32 = 0.05;
const STEPS: usize = 200;

/// Steps (of 200, 10 s) that start with the pendulum within 0.3 rad of upright.
fn upright_steps(angles: Vec<usize>) -> usize {
    let model = Pendulum {
        mass: 1.0 / 3.0,
        length: 1.0,
        gravity: 15.0,
        damping: 0.0,
    };
    let cost = StateTracking::to_state(vec![0.0, 0.0], vec![1.0, 0.1]).with_angles(angles);
    let config = {
        let base = MppiConfig::for_bounds(&[-2.0], &[2.0]);
        MppiConfig {
            samples: 512,
            horizon: 15,
            dt: DT,
            temperature: 1.0,
            seed: 3,
            noise: NoiseSettings {
                sigma: vec![10f32.sqrt()],
                time_correlation: 0.0,
                ..base.noise
            },
            update: UpdateSettings {
                control_cost_weight: 1.0,
                smoothing: None,
                ..base.update
            },
            ..base
        }
    };
    let mut ctrl = Controller::new(config, Problem::new(model).with_cost(cost), SerialBackend::default()).unwrap();
    let mut x = [std::f32::consts::PI, 0.0];
    let mut upright = 0;
    for _ in 0..STEPS {
        upright += usize::from(wrap_angle(x[0]).abs() < 0.3);
        let u = ctrl.command(&x).unwrap()[0];
        step_single(&model, &mut x, &[u], DT);
    }
    upright
}

#[test]
fn only_a_wrapped_angle_swings_the_pendulum_up_and_holds_it() {
    // pytorch_mppi's own controller holds it upright for 136-137 of the 200 steps.
    let wrapped = upright_steps(vec![0]);
    assert!(wrapped >= 120, "upright for {wrapped} of {STEPS} steps");
    // Unwrapped, `theta^2` is not the task: a turn past upright costs (2 pi)^2.
    let unwrapped = upright_steps(vec![]);
    assert!(unwrapped < wrapped / 4, "unwrapped: {unwrapped}, wrapped: {wrapped}");
}
