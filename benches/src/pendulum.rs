//! pytorch_mppi's README problem, the gym pendulum swing-up, in the three forms a user can
//! write it: per-sample closures ([`closure_problem`]), the lane form written once over
//! [`Real`] ([`lane_problem`]), and a hand-written batched impl ([`batched_problem`]).
//!
//! State `(theta, theta')` with `theta = 0` upright, control the torque in `[-2, 2]`, dt 0.05.
//! The model is pytorch_mppi's (`theta'` clamped to `[-8, 8]` after `theta` is integrated),
//! the running cost `wrap(theta)^2 + 0.1 theta'^2`, and the simulated plant gym's
//! `Pendulum-v1` in f64 (speed clamped before `theta` is integrated), which charges
//! `wrap(theta)^2 + 0.1 theta'^2 + 0.001 u^2` per step. [`config`] holds pytorch_mppi's
//! settings: T = 15, lambda 1, noise covariance 10, control cost `lambda U' Sigma^-1 eps`,
//! shifted nominal, one iteration per command.

use mppi::{NoiseSettings, UpdateSettings};
use std::f32::consts::{PI, TAU};
use std::time::{Duration, Instant};

use mppi::math::{clip, sin};
use mppi::{
    Backend, Batch, BatchMut, Controller, Cost, Dynamics, FnCost, FnDynamics, LaneCost, LaneDynamics, MppiConfig,
    Problem, Real, RealCost, RealDynamics, SolveContext,
};

/// Time step (s).
pub const DT: f32 = 0.05;
/// Largest torque.
pub const MAX_TORQUE: f32 = 2.0;
/// Largest angular speed (rad/s).
pub const MAX_SPEED: f32 = 8.0;
/// Angular acceleration per unit of `sin(theta + pi)`: `-3 g / (2 l)` with g = 10, l = 1.
const GRAVITY_TERM: f32 = -15.0;
/// Angular acceleration per unit torque: `3 / (m l^2)` with m = 1, l = 1.
const TORQUE_TERM: f32 = 3.0;
/// Steps of an episode (10 s).
pub const STEPS: usize = 200;
/// A step counts as upright when the wrapped angle is below this (rad).
pub const UPRIGHT: f64 = 0.3;

/// pytorch_mppi's settings for the problem with `samples` rollouts, noise seed `seed`.
pub fn config(samples: usize, seed: u64) -> MppiConfig {
    MppiConfig {
        samples,
        horizon: 15,
        dt: DT,
        temperature: 1.0,
        seed,
        noise: NoiseSettings::white(vec![10f32.sqrt()]),
        update: UpdateSettings {
            control_cost_weight: 1.0,
            ..UpdateSettings::default()
        },
        ..MppiConfig::for_bounds(&[-MAX_TORQUE], &[MAX_TORQUE])
    }
}

/// `config` with the opt-in fast noise generator (`noise_generator = "fast"`).
pub fn fast_noise(config: MppiConfig) -> MppiConfig {
    MppiConfig {
        noise: NoiseSettings {
            generator: mppi::NoiseGenerator::Fast,
            ..config.noise
        },
        ..config
    }
}

/// The forms that run with the fast noise generator too (the closures' time is their calls).
pub const FAST_FORMS: [Form; 2] = [FORMS[1], FORMS[2]];

/// `theta` wrapped to `[-pi, pi)`, as Python's `(theta + pi) % (2 pi) - pi`.
#[inline(always)]
fn wrap<R: Real>(theta: R) -> R {
    let shifted = theta + PI;
    shifted - (shifted / TAU).floor() * TAU - PI
}

/// The model and its running cost, written once over [`Real`].
#[derive(Debug, Clone, Copy)]
pub struct Pendulum;

impl RealDynamics for Pendulum {
    fn name(&self) -> &str {
        "pendulum"
    }

    fn state_dim(&self) -> usize {
        2
    }

    fn control_dim(&self) -> usize {
        1
    }

    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        let torque = u[0].clamp(-MAX_TORQUE, MAX_TORQUE);
        let speed = x[1] + ((x[0] + PI).sin() * GRAVITY_TERM + torque * TORQUE_TERM) * dt;
        x[0] += speed * dt;
        x[1] = speed.clamp(-MAX_SPEED, MAX_SPEED);
    }
}

impl RealCost for Pendulum {
    fn name(&self) -> &str {
        "swing-up"
    }

    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], _u: &[R], _point: usize) -> R {
        let theta = wrap(x[0]);
        theta * theta + x[1] * x[1] * 0.1
    }
}

/// The problem as a user writes it first: two closures, libm's `sin` and `rem_euclid`.
pub fn closure_problem() -> Problem {
    let model = FnDynamics::new("pendulum", 2, 1, |x: &mut [f32], u: &[f32], dt: f32| {
        let torque = u[0].clamp(-MAX_TORQUE, MAX_TORQUE);
        let speed = x[1] + (GRAVITY_TERM * (x[0] + PI).sin() + TORQUE_TERM * torque) * dt;
        x[0] += speed * dt;
        x[1] = speed.clamp(-MAX_SPEED, MAX_SPEED);
    })
    .expect("2 states and 1 control are valid");
    Problem::new(model).with_cost(FnCost::new("swing-up", |x: &[f32], _u: &[f32], _point| {
        let theta = (x[0] + PI).rem_euclid(TAU) - PI;
        theta * theta + 0.1 * x[1] * x[1]
    }))
}

/// The problem in the lane form: [`Pendulum`] through [`LaneDynamics`] and [`LaneCost`].
pub fn lane_problem() -> Problem {
    let model = LaneDynamics::new(Pendulum).expect("2 states and 1 control are valid");
    Problem::new(model).with_cost(LaneCost::new(Pendulum))
}

/// The model as a hand-written batched [`Dynamics`]: one loop over a chunk's columns.
#[derive(Debug, Clone, Copy)]
pub struct BatchedPendulum;

impl Dynamics for BatchedPendulum {
    fn name(&self) -> &str {
        "pendulum"
    }

    fn state_dim(&self) -> usize {
        2
    }

    fn control_dim(&self) -> usize {
        1
    }

    fn step(&self, state: &mut BatchMut<'_>, control: &Batch<'_>, dt: f32) {
        let [theta, speed] = state.columns_mut();
        let torque = control.column(0);
        mppi::vectorize!(
            for ((theta, speed), &torque) in theta.iter_mut().zip(speed.iter_mut()).zip(torque) {
                let torque = clip(torque, -MAX_TORQUE, MAX_TORQUE);
                let new_speed = *speed + (sin(*theta + PI) * GRAVITY_TERM + torque * TORQUE_TERM) * dt;
                *theta += new_speed * dt;
                *speed = clip(new_speed, -MAX_SPEED, MAX_SPEED);
            }
        );
    }
}

/// The running cost as a hand-written batched [`Cost`].
#[derive(Debug, Clone, Copy)]
pub struct BatchedSwingUp;

impl Cost for BatchedSwingUp {
    fn name(&self) -> &str {
        "swing-up"
    }

    fn running(&self, _point: usize, state: &Batch<'_>, _control: &Batch<'_>, acc: &mut [f32]) {
        let [theta, speed] = state.columns();
        mppi::vectorize!(for ((acc, &theta), &speed) in acc.iter_mut().zip(theta).zip(speed) {
            let shifted = theta + PI;
            let wrapped = shifted - (shifted / TAU).floor() * TAU - PI;
            *acc += wrapped * wrapped + speed * speed * 0.1;
        });
    }
}

/// The problem with the hand-written batched model and cost.
pub fn batched_problem() -> Problem {
    Problem::new(BatchedPendulum).with_cost(BatchedSwingUp)
}

/// One step of gym's `Pendulum-v1` (f64) from `(theta, theta')` under `torque`; returns the
/// step's cost, charged on the state before the step.
pub fn plant_step(state: &mut [f64; 2], torque: f32) -> f64 {
    let [theta, speed] = *state;
    let u = f64::from(torque).clamp(-2.0, 2.0);
    let wrapped = (theta + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
    let cost = wrapped * wrapped + 0.1 * speed * speed + 0.001 * u * u;
    let new_speed = (speed + (15.0 * theta.sin() + 3.0 * u) * 0.05).clamp(-8.0, 8.0);
    *state = [theta + new_speed * 0.05, new_speed];
    cost
}

/// What an episode did and how long its commands took.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Episode {
    /// The plant's cost summed over the episode.
    pub total_cost: f64,
    /// Steps that started upright (wrapped angle below [`UPRIGHT`]).
    pub upright: usize,
    /// Mean wall time of a command (solve), ms.
    pub ms_per_command: f64,
}

/// Runs [`STEPS`] commands from hanging at rest `(pi, 0)` on the gym plant.
pub fn run_episode<B: Backend>(problem: Problem, config: MppiConfig, backend: B) -> Episode {
    let mut controller = Controller::new(config, problem, backend).expect("valid pendulum problem");
    let mut state = [std::f64::consts::PI, 0.0];
    let (mut total_cost, mut upright, mut spent) = (0.0, 0, Duration::ZERO);
    for step in 0..STEPS {
        let x = [state[0] as f32, state[1] as f32];
        let started = Instant::now();
        let report = controller
            .solve(&SolveContext::new(step as f32 * DT, &x))
            .expect("finite pendulum solve");
        let torque = report.command()[0];
        spent += started.elapsed();
        let wrapped = (state[0] + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        upright += usize::from(wrapped.abs() < UPRIGHT);
        total_cost += plant_step(&mut state, torque);
    }
    Episode {
        total_cost,
        upright,
        ms_per_command: spent.as_secs_f64() * 1e3 / STEPS as f64,
    }
}

/// A form's name and its problem.
pub type Form = (&'static str, fn() -> Problem);

/// The three forms, by name, for tables.
pub const FORMS: [Form; 3] = [
    ("closures", closure_problem),
    ("lanes", lane_problem),
    ("batched", batched_problem),
];
