//! Why an episode could not be run to its end.

use mppi::{ConfigError, SolveError};
use mppi_predictors::PredictError;

/// An episode that stopped before its outcome: a bad config, a failed prediction or a failed
/// solve (a solve whose every rollout cost is non-finite is not an error: the robot keeps its
/// previous plan and the result counts it). The source is kept.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EpisodeError {
    /// The method, planner or perception config cannot be built.
    #[error(transparent)]
    Config(#[from] ConfigError),
    /// The pedestrians could not be predicted at a step.
    #[error("step {step}: prediction failed: {source}")]
    Predict {
        /// Planning step (0-based).
        step: usize,
        /// What the predictor said.
        source: PredictError,
    },
    /// The controller could not solve at a step (e.g. the backend lost its device).
    #[error("step {step}: solve failed: {source}")]
    Solve {
        /// Planning step (0-based).
        step: usize,
        /// What the controller said.
        source: SolveError,
    },
    /// Not run: the run was asked to stop before it ([`crate::benchmark::Hooks::stop`]).
    #[error("the run was stopped before this episode")]
    Stopped,
}
