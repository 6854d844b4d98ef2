//! Pedestrian predictors for the MPPI framework, and prediction metrics.
//!
//! - [`ConstantVelocity`]: velocity estimated from the last observations of a track.
//! - [`CircularOrbit`]: a circle fitted to the track, followed at the fitted angular rate.
//! - [`Oracle`]: handed each agent's true [`MotionModel`], it ignores the observations (the
//!   paper's setting, where predictions are exact).
//! - [`metrics`]: average and final displacement errors (ADE, FDE).
//!
//! ```
//! use mppi::{AgentState, Predictor, Track};
//! use mppi_predictors::ConstantVelocity;
//! let track = Track { id: 0, times: &[0.0, 1.0], positions: &[[0.0, 0.0], [1.0, 0.5]] };
//! let mut out = [AgentState::default(); 1];
//! ConstantVelocity::default().predict(&track, &[3.0], &mut out).unwrap();
//! assert_eq!(out[0], AgentState::new(3.0, 1.5, 1.0, 0.5));
//! ```

pub mod circular;
pub mod constant_turn_rate;
pub mod constant_velocity;
pub mod metrics;
pub mod oracle;

pub use circular::CircularOrbit;
pub use constant_turn_rate::ConstantTurnRate;
pub use constant_velocity::ConstantVelocity;
pub use oracle::{MotionModel, Oracle};

use mppi::{AgentState, PredictError};

/// Checks that `out` has one slot per requested time.
fn check_output(id: usize, times: &[f32], out: &[AgentState]) -> Result<(), PredictError> {
    if times.len() == out.len() {
        Ok(())
    } else {
        Err(PredictError::Length {
            id,
            what: format!("{} times but {} output slots", times.len(), out.len()),
        })
    }
}
