//! The lane form ([`mppi::problem`]): the same numbers as the model run on `f32`, bit for bit
//! for any chunk size and thread count, and within `mppi::math`'s error bounds of the same
//! model written as plain closures with libm.

mod common;

use common::fingerprint;
use mppi::step_single;
use mppi::{
    Backend, Batch, BatchMut, Controller, Cost, Dynamics, FnCost, FnDynamics, LaneCost, LaneDynamics, MppiConfig,
    Problem, Real, RealCost, RealDynamics, SerialBackend, SolveContext,
};
use mppi_cpu::RayonBackend;

/// A pendulum (angle, rate) with a drag that fades with a third state, a throttle integrated
/// and limited to [-3, 3]; controls (torque, throttle rate). Uses sin, exp, abs and clamp.
struct Drag;

impl RealDynamics for Drag {
    fn name(&self) -> &str {
        "drag pendulum"
    }
    fn state_dim(&self) -> usize {
        3
    }
    fn control_dim(&self) -> usize {
        2
    }
    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        let drag = (-x[2].abs()).exp() * 0.2;
        x[1] += (u[0] - x[0].sin() * 9.81 - x[1] * drag) * dt;
        x[0] += x[1] * dt;
        x[2] = (x[2] + u[1] * dt).clamp(-3.0, 3.0);
    }
}

/// Upright (angle 0) cheaply, with cos, ln, sqrt, select, min, max and floor in the terms.
struct Upright;

impl RealCost for Upright {
    fn name(&self) -> &str {
        "upright"
    }
    #[inline(always)]
    fn running<R: Real>(&self, x: &[R], u: &[R], _point: usize) -> R {
        let over = R::select(x[2].gt(R::from(1.0)), (x[2] - 1.0) * 5.0, R::from(0.0));
        let slow = x[1].min(R::from(0.0)) * x[1].min(R::from(0.0)) + x[1].max(R::from(0.0)) * 0.5;
        let turns = (x[0] / std::f32::consts::TAU).floor();
        (-x[0].cos() + 1.0) * 10.0
            + (x[1] * x[1] + 1.0).ln()
            + (x[2] * x[2] + 1.0).sqrt()
            + over
            + slow
            + turns * turns
            + u[0] * u[0] * 0.01
    }
    #[inline(always)]
    fn terminal<R: Real>(&self, x: &[R]) -> R {
        (-x[0].cos() + 1.0) * 50.0
    }
}

/// [`Drag`] and [`Upright`] as a user would write them with closures and libm.
fn closure_problem() -> Problem {
    let model = FnDynamics::new("drag pendulum", 3, 2, |x: &mut [f32], u: &[f32], dt| {
        let drag = 0.2 * (-x[2].abs()).exp();
        x[1] += (u[0] - 9.81 * x[0].sin() - drag * x[1]) * dt;
        x[0] += x[1] * dt;
        x[2] = (x[2] + u[1] * dt).clamp(-3.0, 3.0);
    })
    .unwrap();
    let cost = FnCost::new("upright", |x: &[f32], u: &[f32], _point| {
        let over = if x[2] > 1.0 { 5.0 * (x[2] - 1.0) } else { 0.0 };
        let slow = x[1].min(0.0).powi(2) + 0.5 * x[1].max(0.0);
        let turns = (x[0] / std::f32::consts::TAU).floor();
        10.0 * (1.0 - x[0].cos())
            + (1.0 + x[1] * x[1]).ln()
            + (x[2] * x[2] + 1.0).sqrt()
            + over
            + slow
            + turns * turns
            + 0.01 * u[0] * u[0]
    })
    .with_terminal(|x: &[f32]| 50.0 * (1.0 - x[0].cos()));
    Problem::new(model).with_cost(cost)
}

fn lane_problem() -> Problem {
    Problem::new(LaneDynamics::new(Drag).unwrap()).with_cost(LaneCost::new(Upright))
}

/// The generic model and cost instantiated for `f32` and run one rollout at a time.
fn f32_problem() -> Problem {
    let model = FnDynamics::new("drag pendulum", 3, 2, |x: &mut [f32], u: &[f32], dt| {
        Drag.step(x, u, dt)
    })
    .unwrap();
    let cost = FnCost::new("upright", |x: &[f32], u: &[f32], t| Upright.running(x, u, t))
        .with_terminal(|x: &[f32]| Upright.terminal(x));
    Problem::new(model).with_cost(cost)
}

/// `n` spread-out states and controls, component-major.
fn states(n: usize) -> (Vec<f32>, Vec<f32>) {
    let wave = |i: usize, scale: f32, phase: f32| scale * (i as f32 * 0.37 + phase).sin();
    let x = (0..3 * n)
        .map(|i| wave(i % n, [7.0, 6.0, 2.5][i / n], (i / n) as f32))
        .collect();
    let u = (0..2 * n)
        .map(|i| wave(i % n, [10.0, 4.0][i / n], 0.5 + (i / n) as f32))
        .collect();
    (x, u)
}

fn ulp(x: f32) -> f32 {
    f32::from_bits(x.abs().to_bits() + 1) - x.abs()
}

/// One step of the lane form is within the error of `mppi::math` of the closures' step:
/// `exp` (3e-7 relative) enters `x1` as `0.2 |x1| 3e-7 dt` and `sin` (3e-7 absolute) as
/// `9.81 * 3e-7 * dt`; `x0` inherits `x1`'s error times dt; `x2` has no transcendental. Plus
/// two ulps of the result for the roundings after the differing operation.
#[test]
fn lane_step_agrees_with_closures_within_math_bounds() {
    let n = 1000;
    let dt = 0.05;
    let (x0, u) = states(n);
    let (mut lanes, mut closures) = (x0.clone(), x0.clone());
    let (lane_model, closure_problem) = (LaneDynamics::new(Drag).unwrap(), closure_problem());
    lane_model.step(&mut BatchMut::new(&mut lanes, n), &Batch::new(&u, n), dt);
    closure_problem
        .dynamics()
        .step(&mut BatchMut::new(&mut closures, n), &Batch::new(&u, n), dt);
    let mut worst = 0.0f32;
    for k in 0..n {
        let rate_bound = (0.2 * x0[n + k].abs() * 3e-7 + 9.81 * 3e-7) * dt;
        let bounds = [rate_bound * dt, rate_bound, 0.0];
        for i in 0..3 {
            let (a, b) = (lanes[i * n + k], closures[i * n + k]);
            let bound = bounds[i] + 2.0 * ulp(b);
            assert!((a - b).abs() <= bound, "rollout {k} component {i}: {a} vs {b}");
            worst = worst.max((a - b).abs());
        }
    }
    // The test compares different math: it would not notice if both ran the same code.
    assert!(worst > 0.0);
}

/// The cost of one point is within the error of `mppi::math`: `cos` 3e-7 absolute times 10,
/// `ln` 2e-7 max(1, |ln y|), sqrt exact; plus the roundings of the sum (a few ulps of it).
#[test]
fn lane_cost_agrees_with_closures_within_math_bounds() {
    let n = 1000;
    let (x, u) = states(n);
    let (mut lanes, mut closures) = (vec![0.0; n], vec![0.0; n]);
    let (xs, us) = (Batch::new(&x, n), Batch::new(&u, n));
    LaneCost::new(Upright).running(0, &xs, &us, &mut lanes);
    closure_problem().costs()[0].running(0, &xs, &us, &mut closures);
    for k in 0..n {
        let ln_arg = 1.0 + x[n + k] * x[n + k];
        let bound = 10.0 * 3e-7 + 2e-7 * ln_arg.ln().max(1.0) + 8.0 * ulp(closures[k]);
        assert!(
            (lanes[k] - closures[k]).abs() <= bound,
            "rollout {k}: {} vs {}",
            lanes[k],
            closures[k]
        );
    }
}

fn config(samples: usize) -> MppiConfig {
    MppiConfig {
        samples,
        horizon: 20,
        dt: 0.05,
        temperature: 2.0,
        ..MppiConfig::for_bounds(&[-15.0, -2.0], &[15.0, 2.0])
    }
}

/// A solve's rollout costs (20 steps of compounding error, then 21 cost points) agree within
/// 1e-4 relative, and so do the commands.
#[test]
fn lane_solve_agrees_with_closures() {
    let state = [3.0f32, 0.0, 0.5];
    let mut lanes = Controller::new(config(256), lane_problem(), SerialBackend::default()).unwrap();
    let mut closures = Controller::new(config(256), closure_problem(), SerialBackend::default()).unwrap();
    for _ in 0..3 {
        let a = lanes.solve(&SolveContext::new(0.0, &state)).unwrap().command().to_vec();
        let b = closures
            .solve(&SolveContext::new(0.0, &state))
            .unwrap()
            .command()
            .to_vec();
        for (ca, cb) in lanes.rollout_costs().iter().zip(closures.rollout_costs()) {
            assert!((ca - cb).abs() <= 1e-4 * cb.abs().max(1.0), "{ca} vs {cb}");
        }
        for (ua, ub) in a.iter().zip(&b) {
            assert!((ua - ub).abs() <= 1e-3, "command {a:?} vs {b:?}");
        }
    }
}

/// Six closed-loop solves (rollouts recorded), as bits: the report and every rollout cost.
fn run<B: Backend>(problem: Problem, backend: B) -> Vec<Vec<u64>> {
    let mut ctrl = Controller::new(config(203), problem, backend).unwrap();
    ctrl.record_rollouts(37);
    let mut x = [3.0f32, 0.0, 0.5];
    (0..6)
        .map(|_| {
            let report = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap();
            let mut bits = fingerprint(report);
            let u = report.command().to_vec();
            bits.extend(ctrl.rollout_costs().iter().map(|c| u64::from(c.to_bits())));
            step_single(ctrl.problem().dynamics(), &mut x, &u, 0.05);
            bits
        })
        .collect()
}

/// Fails naming the first solve and value where `runs` differs from `reference`.
fn assert_same(runs: &[Vec<u64>], reference: &[Vec<u64>], what: &str) {
    for (solve, (a, b)) in runs.iter().zip(reference).enumerate() {
        let first = a.iter().zip(b).position(|(x, y)| x != y);
        assert!(
            first.is_none() && a.len() == b.len(),
            "{what}: solve {solve} differs first at value {first:?}"
        );
    }
}

/// K = 203 is no multiple of the 16 lanes: every chunking leaves a padded group (chunk 1 and 7
/// only padded groups), and the generic code on `f32`, one rollout at a time, gives the same
/// bits.
#[test]
fn lane_form_is_bit_identical_across_chunks_threads_and_f32() {
    let reference = run(lane_problem(), SerialBackend::new(64));
    assert!(reference.windows(2).all(|w| w[0] != w[1]));
    assert_same(
        &run(f32_problem(), SerialBackend::new(64)),
        &reference,
        "f32 per sample",
    );
    for chunk in [1, 7, 64, 203] {
        let what = format!("serial, chunk {chunk}");
        assert_same(&run(lane_problem(), SerialBackend::new(chunk)), &reference, &what);
    }
    for threads in [1, 2, 3] {
        for chunk in [7, 64] {
            let backend = RayonBackend::new(threads, chunk).unwrap();
            let what = format!("rayon, {threads} threads, chunk {chunk}");
            assert_same(&run(lane_problem(), backend), &reference, &what);
        }
    }
}
