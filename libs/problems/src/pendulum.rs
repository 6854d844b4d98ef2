//! Cart-pole swing-up, written as a user would: the built-in model
//! ([`mppi_dynamics::CartPole`], state `(x, x', theta, theta')` with `theta = 0` upright, 5
//! Euler substeps per control step), a cost written once over [`mppi::Real`]
//! ([`SwingUpCost`], run 16 rollouts side by side by [`mppi::LaneCost`]) in this
//! one file, the closed loop and its check.
//!
//! - [`SwingUpCost`]: `20 (1 - cos theta) + 0.5 x^2 + 0.1 x'^2 + 0.05 theta'^2 + 1e-3 F^2`,
//!   plus 1000 per point with the cart off its rail.
//! - [`run_swing_up`]: from hanging at rest, swing the pole up and hold it: the task is
//!   achieved once `|theta| < 0.3 rad` (17 degrees) for 2 s without a break, the cart never
//!   having left its rail (`|x| <= 2 m`). From another start ([`SwingUp::start`], e.g. tilted
//!   0.3 rad from upright) the same settings hold the pole: it stays within `+-0.3 rad`,
//!   never turning over (`tests/swing_up.rs`, 5 seeds each).
//!
//! ```
//! use mppi_problems::pendulum::{SwingUp, run_swing_up};
//! let settings = SwingUp { stop_when_achieved: true, ..SwingUp::default() };
//! let run = run_swing_up(&settings, mppi::SerialBackend::default()).unwrap();
//! assert!(run.achieved_at.is_some(), "pole not held upright");
//! ```

use std::time::Instant;

use mppi::step_single;
use mppi::{Backend, ConfigError, Controller, LaneCost, MppiConfig, Problem, Real, RealCost, SolveContext, SolveLog};
use mppi_dynamics::CartPole;

/// Largest force on the cart (N).
pub const MAX_FORCE: f32 = 10.0;
/// The cart must stay within this distance of the middle of its rail (m).
pub const RAIL: f32 = 2.0;
/// Upright means `|theta|` below this (rad).
pub const UPRIGHT_TOLERANCE: f32 = 0.3;
/// ... for this long without a break (s).
pub const HOLD_TIME: f32 = 2.0;

/// The swing-up cost (see the crate docs), for state `(x, x', theta, theta')` and force `F`.
#[derive(Debug, Clone, Copy, Default)]
pub struct SwingUpCost;

impl RealCost for SwingUpCost {
    fn name(&self) -> &str {
        "swing-up"
    }

    fn check_dims(&self, state_dim: usize, control_dim: usize) -> Result<(), ConfigError> {
        mppi::error::ensure(
            (state_dim, control_dim) == (4, 1),
            "cost.swing-up.dims",
            (state_dim, control_dim),
            "needs state (x, x', theta, theta') and one force",
        )
    }

    #[inline(always)]
    fn running<R: Real>(&self, s: &[R], u: &[R], _point: usize) -> R {
        let off_rail = R::select(s[0].abs().gt(R::from(RAIL)), R::from(1000.0), R::from(0.0));
        (R::from(1.0) - s[2].cos()) * 20.0
            + s[0] * s[0] * 0.5
            + s[1] * s[1] * 0.1
            + s[3] * s[3] * 0.05
            + u[0] * u[0] * 1e-3
            + off_rail
    }
}

/// The run's settings.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingUp {
    /// The controller; control is the force on the cart in `[-MAX_FORCE, MAX_FORCE]`.
    pub mppi: MppiConfig,
    /// Simulated time (s).
    pub duration: f32,
    /// Stop as soon as the task is achieved.
    pub stop_when_achieved: bool,
    /// The state at t = 0, `(x, x', theta, theta')`; hanging at rest by default.
    pub start: [f32; 4],
    /// Solves on the start state before the first step, as a controller switched on before
    /// the pole is let go. A pole tilted 0.3 rad falls further unless the first force is above
    /// about `(M + m) g tan(0.3)` = 3.4 N; one solve from the zero plan gives 1.8 to 3.8 N
    /// (seeds 1 to 5), so the first steps tipped it up to 0.008 rad past the band, five solves
    /// give 6 to 8 N.
    pub settle_solves: usize,
}

impl Default for SwingUp {
    /// K = 512, T = 25 (1.25 s at 20 Hz), lambda 10, noise sigma 2 N, seed 1, 8 s from
    /// hanging at rest, 5 settling solves.
    fn default() -> Self {
        let mut mppi = MppiConfig::for_bounds(&[-MAX_FORCE], &[MAX_FORCE]);
        mppi.samples = 512;
        mppi.horizon = 25;
        mppi.dt = 0.05;
        mppi.temperature = 10.0;
        mppi.noise.sigma = vec![2.0];
        mppi.seed = 1;
        Self {
            mppi,
            duration: 8.0,
            stop_when_achieved: false,
            start: [0.0, 0.0, std::f32::consts::PI, 0.0],
            settle_solves: 5,
        }
    }
}

/// What a run did.
#[derive(Debug, Clone, PartialEq)]
pub struct SwingUpRun {
    /// Time (s) at which the pole had been upright for [`HOLD_TIME`]; `None`: not achieved.
    pub achieved_at: Option<f32>,
    /// The cart left its rail.
    pub left_rail: bool,
    /// States `(x, x', theta, theta')`, one per control step from t = 0, `theta` wrapped to
    /// `(-pi, pi]`.
    pub states: Vec<[f32; 4]>,
    /// The force applied at each step (N).
    pub forces: Vec<f32>,
    /// Nominal cost and wall time of each solve.
    pub solves: SolveLog,
    /// Control step (s).
    pub dt: f32,
}

/// Wraps an angle to `(-pi, pi]`.
pub fn wrap(theta: f32) -> f32 {
    let (s, c) = theta.sin_cos();
    s.atan2(c)
}

/// Runs the closed loop from [`SwingUp::start`] (hanging at rest: the swing-up) and checks the
/// task.
pub fn run_swing_up<B: Backend>(settings: &SwingUp, backend: B) -> Result<SwingUpRun, Box<dyn std::error::Error>> {
    let problem = Problem::new(CartPole::default()).with_cost(LaneCost::new(SwingUpCost));
    let mut controller = Controller::new(settings.mppi.clone(), problem, backend)?;
    let dt = settings.mppi.dt;
    let mut s = settings.start;
    for _ in 0..settings.settle_solves {
        controller.solve(&SolveContext::new(0.0, &s))?;
    }
    let mut run = SwingUpRun {
        achieved_at: None,
        left_rail: false,
        states: vec![[s[0], s[1], wrap(s[2]), s[3]]],
        forces: Vec::new(),
        solves: SolveLog::default(),
        dt,
    };
    let mut upright_since = None;
    for step in 0..(settings.duration / dt).round() as usize {
        let started = Instant::now();
        let report = controller.solve(&SolveContext::new(step as f32 * dt, &s))?;
        run.solves.record(report.nominal_cost, started.elapsed());
        let force = report.command()[0];
        step_single(controller.problem().dynamics(), &mut s, &[force], dt);
        run.forces.push(force);
        run.states.push([s[0], s[1], wrap(s[2]), s[3]]);
        let t = (step + 1) as f32 * dt;
        run.left_rail |= s[0].abs() > RAIL;
        if wrap(s[2]).abs() < UPRIGHT_TOLERANCE {
            let since = *upright_since.get_or_insert(t);
            // Half a step of slack so that 2 s measured on the 0.05 s grid is not lost to rounding.
            if run.achieved_at.is_none() && !run.left_rail && t - since >= HOLD_TIME - 0.5 * dt {
                run.achieved_at = Some(t);
                if settings.stop_when_achieved {
                    break;
                }
            }
        } else {
            upright_since = None;
        }
    }
    Ok(run)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cost_is_lowest_upright_and_rail_is_enforced() {
        let cost = LaneCost::new(SwingUpCost);
        let at = |s: [f32; 4]| {
            let mut acc = [0.0];
            mppi::Cost::running(
                &cost,
                0,
                &mppi::Batch::new(&s, 1),
                &mppi::Batch::new(&[0.0], 1),
                &mut acc,
            );
            acc[0]
        };
        assert_eq!(at([0.0; 4]), 0.0);
        assert!((at([0.0, 0.0, std::f32::consts::PI, 0.0]) - 40.0).abs() < 1e-4);
        assert!(at([2.1, 0.0, 0.0, 0.0]) > 1000.0);
        assert!((wrap(3.0 * std::f32::consts::PI).abs() - std::f32::consts::PI).abs() < 1e-5);
        assert!((wrap(-0.5 - std::f32::consts::TAU) + 0.5).abs() < 1e-5);
    }
}
