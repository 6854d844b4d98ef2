//! Dynamics models for the MPPI framework.
//!
//! - [`Unicycle`]: the paper's model, state (x, y, heading), controls (speed, yaw rate).
//! - [`KinematicBicycle`]: a car-like model, state (x, y, heading, speed), controls
//!   (acceleration, steering angle).
//!
//! - [`DoubleIntegrator`]: a planar point mass, state (x, y, vx, vy), controls (ax, ay).
//! - [`Pendulum`]: state (theta, omega) from upright, control the torque.
//! - [`CartPole`]: state (x, x', theta, theta') from upright, control the force on the cart.
//! - [`WithControlChange`]: any of them with the control applied last and its change
//!   appended to the state, for parts that read them from the state (`ControlRate` reads the
//!   change from the rollout and needs no wrapper).
//!
//! Each model has a WGSL twin and a serialisable spec, its `kind` the model's name
//! (`unicycle`, `kinematic_bicycle`, `double_integrator`, `pendulum`, `cart_pole`,
//! `with_control_change`); every
//! parameter is checked by [`mppi::Dynamics::validate`] however the model is built.
//!
//! ```
//! use mppi::step_single;
//! use mppi_dynamics::Unicycle;
//! let mut x = [0.0, 0.0, 0.0];
//! step_single(&Unicycle, &mut x, &[1.0, 0.0], 0.1);
//! assert!((x[0] - 0.1).abs() < 1e-7);
//! ```

pub mod bicycle;
pub mod cart_pole;
pub mod control_change;
pub mod double_integrator;
pub mod pendulum;
pub mod unicycle;

pub use bicycle::KinematicBicycle;
pub use cart_pole::CartPole;
pub use control_change::{WithControlChange, WithControlChangeSpec};
pub use double_integrator::DoubleIntegrator;
pub use pendulum::Pendulum;
pub use unicycle::Unicycle;

/// Makes sure this crate is linked into the program, so that a config file can name its
/// models' kinds (listed in [`mppi::problem::BUILT_IN_DYNAMICS_KINDS`]); the line the
/// unknown-kind error of a [`mppi::ProblemSpec`] asks for. Why a call, and why its place does
/// not matter: see `mppi_costs::link`, its twin for the cost kinds.
///
/// ```
/// mppi_dynamics::link();
/// let spec: Box<dyn mppi::DynamicsSpec> = serde_json::from_str(r#"{"kind": "cart_pole"}"#).unwrap();
/// assert_eq!(spec.build().unwrap().state_dim(), 4);
/// ```
pub fn link() {}

use mppi::{ConfigError, Dynamics};

/// Boxes a copy of `model` once its [`Dynamics::validate`] passes: every spec builds through
/// here, so a config file and a struct literal meet the same checks.
fn validated<D: Dynamics + Clone + 'static>(model: &D) -> Result<Box<dyn Dynamics>, ConfigError> {
    model.validate()?;
    Ok(Box::new(model.clone()))
}
