//! The built-in models of `mppi-dynamics` written again in the lane form, as a user would
//! write them from the docs ([`RealDynamics`] run by [`LaneDynamics`]), the reference the
//! `models` bench sets each built-in beside and that `tests/model_parity.rs` checks them
//! against bit for bit.
//!
//! Each copy does the built-in's `f32` operations in the built-in's order (its docs give the
//! equations), so the two must agree to the bit on every rollout.

use mppi::{Dynamics, LaneDynamics, Real, RealDynamics};
use mppi_dynamics::{CartPole, DoubleIntegrator, KinematicBicycle, Pendulum, Unicycle};

/// [`Unicycle`]: heading first, then position.
#[derive(Debug, Clone, Copy)]
pub struct LaneUnicycle;

impl RealDynamics for LaneUnicycle {
    fn name(&self) -> &str {
        "unicycle (lane form)"
    }
    fn state_dim(&self) -> usize {
        3
    }
    fn control_dim(&self) -> usize {
        2
    }
    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        x[2] += u[1] * dt;
        let (s, c) = x[2].sin_cos();
        x[0] += u[0] * c * dt;
        x[1] += u[0] * s * dt;
    }
}

/// [`KinematicBicycle`] with wheelbase `1 / inv_wheelbase`.
#[derive(Debug, Clone, Copy)]
pub struct LaneBicycle {
    /// One over the wheelbase (1/m).
    pub inv_wheelbase: f32,
}

impl RealDynamics for LaneBicycle {
    fn name(&self) -> &str {
        "kinematic bicycle (lane form)"
    }
    fn state_dim(&self) -> usize {
        4
    }
    fn control_dim(&self) -> usize {
        2
    }
    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        x[3] += u[0] * dt;
        let (sd, cd) = u[1].sin_cos();
        x[2] += x[3] * (sd / cd) * self.inv_wheelbase * dt;
        let (s, c) = x[2].sin_cos();
        x[0] += x[3] * c * dt;
        x[1] += x[3] * s * dt;
    }
}

/// [`DoubleIntegrator`].
#[derive(Debug, Clone, Copy)]
pub struct LaneDoubleIntegrator;

impl RealDynamics for LaneDoubleIntegrator {
    fn name(&self) -> &str {
        "double integrator (lane form)"
    }
    fn state_dim(&self) -> usize {
        4
    }
    fn control_dim(&self) -> usize {
        2
    }
    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        x[2] += u[0] * dt;
        x[0] += x[2] * dt;
        x[3] += u[1] * dt;
        x[1] += x[3] * dt;
    }
}

/// [`Pendulum`] with its constants folded as the built-in folds them.
#[derive(Debug, Clone, Copy)]
pub struct LanePendulum {
    /// `g / l`.
    pub gravity_over_length: f32,
    /// `1 / (m l^2)`.
    pub inv_inertia: f32,
    /// Viscous friction b.
    pub damping: f32,
}

impl RealDynamics for LanePendulum {
    fn name(&self) -> &str {
        "pendulum (lane form)"
    }
    fn state_dim(&self) -> usize {
        2
    }
    fn control_dim(&self) -> usize {
        1
    }
    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        let s = x[0].sin();
        x[1] += (s * self.gravity_over_length + (u[0] - x[1] * self.damping) * self.inv_inertia) * dt;
        x[0] += x[1] * dt;
    }
}

/// [`CartPole`]'s equations and substeps.
#[derive(Debug, Clone, Copy)]
pub struct LaneCartPole(pub CartPole);

impl RealDynamics for LaneCartPole {
    fn name(&self) -> &str {
        "cart-pole (lane form)"
    }
    fn state_dim(&self) -> usize {
        4
    }
    fn control_dim(&self) -> usize {
        1
    }
    #[inline(always)]
    fn step<R: Real>(&self, x: &mut [R], u: &[R], dt: R) {
        let p = self.0;
        let (m, l, total) = (p.pole_mass, p.half_length, p.cart_mass + p.pole_mass);
        let h = dt / p.substeps as f32;
        for _ in 0..p.substeps {
            let (sin, cos) = x[2].sin_cos();
            let push = (u[0] + x[3] * (m * l) * x[3] * sin) / total;
            let alpha = (sin * p.gravity - cos * push) / ((R::from(4.0 / 3.0) - cos * m * cos / total) * l);
            let accel = push - alpha * (m * l) * cos / total;
            x[1] += accel * h;
            x[0] += x[1] * h;
            x[3] += alpha * h;
            x[2] += x[3] * h;
        }
    }
}

/// A built-in model and its lane-form copy, by name.
pub struct ModelPair {
    /// The model's `kind`.
    pub name: &'static str,
    /// The built-in.
    pub built_in: Box<dyn Dynamics>,
    /// The lane-form copy.
    pub lane: Box<dyn Dynamics>,
}

/// Every built-in model beside its lane-form copy (default parameters; the bicycle's
/// wheelbase 2.5 m).
pub fn model_pairs() -> Vec<ModelPair> {
    let pendulum = Pendulum::default();
    vec![
        ModelPair {
            name: "unicycle",
            built_in: Box::new(Unicycle),
            lane: Box::new(LaneDynamics::new(LaneUnicycle).expect("valid dims")),
        },
        ModelPair {
            name: "kinematic_bicycle",
            built_in: Box::new(KinematicBicycle::new(2.5).expect("valid wheelbase")),
            lane: Box::new(
                LaneDynamics::new(LaneBicycle {
                    inv_wheelbase: 1.0 / 2.5,
                })
                .expect("valid dims"),
            ),
        },
        ModelPair {
            name: "double_integrator",
            built_in: Box::new(DoubleIntegrator),
            lane: Box::new(LaneDynamics::new(LaneDoubleIntegrator).expect("valid dims")),
        },
        ModelPair {
            name: "pendulum",
            built_in: Box::new(pendulum),
            lane: Box::new(
                LaneDynamics::new(LanePendulum {
                    gravity_over_length: pendulum.gravity / pendulum.length,
                    inv_inertia: 1.0 / (pendulum.mass * pendulum.length * pendulum.length),
                    damping: pendulum.damping,
                })
                .expect("valid dims"),
            ),
        },
        ModelPair {
            name: "cart_pole",
            built_in: Box::new(CartPole::default()),
            lane: Box::new(LaneDynamics::new(LaneCartPole(CartPole::default())).expect("valid dims")),
        },
    ]
}
