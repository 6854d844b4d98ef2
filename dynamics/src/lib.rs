//! Dynamics models for the MPPI framework.
//!
//! - [`Unicycle`]: the paper's model, state (x, y, heading), controls (speed, yaw rate).
//! - [`KinematicBicycle`]: a car-like model, state (x, y, heading, speed), controls
//!   (acceleration, steering angle).
//!
//! Each model has a serialisable spec (`kind = "unicycle"`, `kind = "kinematic_bicycle"`).
//!
//! ```
//! use mppi::dynamics::step_single;
//! use mppi_dynamics::Unicycle;
//! let mut x = [0.0, 0.0, 0.0];
//! step_single(&Unicycle, &mut x, &[1.0, 0.0], 0.1);
//! assert!((x[0] - 0.1).abs() < 1e-7);
//! ```

pub mod bicycle;
pub mod unicycle;

pub use bicycle::KinematicBicycle;
pub use unicycle::Unicycle;

use mppi::{ConfigError, Dynamics};

/// Boxes a copy of `model` once its [`Dynamics::validate`] passes: every spec builds through
/// here, so a config file and a struct literal meet the same checks.
fn validated<D: Dynamics + Clone + 'static>(model: &D) -> Result<Box<dyn Dynamics>, ConfigError> {
    model.validate()?;
    Ok(Box::new(model.clone()))
}
