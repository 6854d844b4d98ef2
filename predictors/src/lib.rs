//! Predictors of other agents for the MPPI framework, and prediction metrics.
//!
//! - [`Predictor`] turns an agent's observed [`Track`] into predicted states at the times the
//!   controller asks for ([`Predictor::predict_all`] fills a solve's
//!   [`AgentPredictions`](mppi::AgentPredictions)); [`PredictorSpec`] builds one from a config
//!   (`kind = "constant_velocity"`, ...); [`PredictError`] says why a prediction failed.
//! - [`ConstantVelocity`]: velocity estimated from the last observations of a track.
//! - [`CircularOrbit`]: a circle fitted to the track, followed at the fitted angular rate.
//! - [`Hypotheses`]: three modes per agent (constant velocity, constant turn rate, stopping),
//!   each a weighted prediction ([`mppi::AgentPredictions::modes`]).
//! - [`Oracle`]: handed each agent's true [`MotionModel`], it ignores the observations (the
//!   paper's setting, where predictions are exact).
//! - [`conformal`]: split-conformal radii per horizon step from a predictor's residuals, and
//!   [`Calibrated`], a predictor whose predictions carry the calibrated spread;
//!   [`AdaptiveConformal`], the online form.
//! - [`metrics`]: average and final displacement errors (ADE, FDE).
//!
//! ```
//! use mppi::AgentState;
//! use mppi_predictors::{ConstantVelocity, Predictor, Track};
//! let track = Track { id: 0, times: &[0.0, 1.0], positions: &[[0.0, 0.0], [1.0, 0.5]] };
//! let mut out = [AgentState::default(); 1];
//! ConstantVelocity::default().predict(&track, &[3.0], &mut out).unwrap();
//! assert_eq!(out[0], AgentState::new(3.0, 1.5, 1.0, 0.5));
//! ```

pub mod circular;
pub mod conformal;
pub mod constant_turn_rate;
pub mod constant_velocity;
pub mod hypotheses;
pub mod metrics;
pub mod oracle;
mod predictor;

pub use circular::CircularOrbit;
pub use conformal::{AdaptiveConformal, Calibrated, Calibration, CalibrationError, ResidualLog};
pub use constant_turn_rate::ConstantTurnRate;
pub use constant_velocity::ConstantVelocity;
pub use hypotheses::{Hypotheses, Mode, ModeLikelihood, ModeWeights};
pub use oracle::{MotionModel, Oracle};
pub use predictor::{PredictError, Predictor, PredictorSpec, Track};

use mppi::AgentState;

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
