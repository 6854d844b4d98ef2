//! The prediction contract: observed tracks in, predicted states at the controller's times out.

use std::fmt::Debug;

use mppi::{AgentPredictions, AgentState, ConfigError};

/// The observed history of one agent: positions at strictly increasing times.
#[derive(Debug, Clone, Copy)]
pub struct Track<'a> {
    /// Identifier of the agent (an oracle uses it to look up the true model).
    pub id: usize,
    /// Observation times (s), strictly increasing.
    pub times: &'a [f32],
    /// Observed positions (m), one per time.
    pub positions: &'a [[f32; 2]],
}

impl Track<'_> {
    /// Checks lengths and times; returns the number of observations.
    pub fn validate(&self) -> Result<usize, PredictError> {
        let id = self.id;
        if self.times.len() != self.positions.len() {
            return Err(PredictError::Length {
                id,
                what: format!("{} times but {} positions", self.times.len(), self.positions.len()),
            });
        }
        if self.times.is_empty() {
            return Err(PredictError::EmptyTrack { id });
        }
        let ordered = self.times.iter().all(|t| t.is_finite())
            && self.times.windows(2).all(|w| w[1] > w[0])
            && self.positions.iter().flatten().all(|p| p.is_finite());
        if ordered {
            Ok(self.times.len())
        } else {
            Err(PredictError::BadTimes { id })
        }
    }
}

/// Turns an agent's observed track into predicted states at given times.
///
/// Implement this for your own predictor; this crate has constant velocity, constant turn
/// rate, circular-orbit fitting and the oracle of the paper's setting.
pub trait Predictor: Send + Sync {
    /// A short name for reports.
    fn name(&self) -> &str;

    /// Writes the predicted state at each of `times` (absolute seconds) into `out`.
    fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [AgentState]) -> Result<(), PredictError>;

    /// Fills every agent's predictions in `agents` (at its times) from its track, in order.
    fn predict_all(&self, tracks: &[Track<'_>], agents: &mut AgentPredictions) -> Result<(), PredictError> {
        check_tracks(tracks, agents)?;
        for (i, track) in tracks.iter().enumerate() {
            let (times, out) = agents.times_and_agent_mut(i);
            self.predict(track, times, out)?;
        }
        Ok(())
    }
}

/// Checks that there is one track per agent.
pub(crate) fn check_tracks(tracks: &[Track<'_>], agents: &AgentPredictions) -> Result<(), PredictError> {
    if tracks.len() == agents.len() {
        return Ok(());
    }
    let id = tracks.get(agents.len()).map_or(tracks.len(), |t| t.id);
    Err(PredictError::Length {
        id,
        what: format!("{} tracks for {} agents", tracks.len(), agents.len()),
    })
}

/// Forwards every call to the predictor behind a pointer (a box or a reference), so that
/// wrappers such as [`crate::Calibrated`] take either.
macro_rules! forward_predictor {
    ($($ty:ty),*) => {$(
        impl<P: Predictor + ?Sized> Predictor for $ty {
            fn name(&self) -> &str {
                (**self).name()
            }

            fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [AgentState]) -> Result<(), PredictError> {
                (**self).predict(track, times, out)
            }

            fn predict_all(&self, tracks: &[Track<'_>], agents: &mut AgentPredictions) -> Result<(), PredictError> {
                (**self).predict_all(tracks, agents)
            }
        }
    )*};
}

forward_predictor!(Box<P>, &P);

/// Config of a predictor, tagged by `kind`.
#[typetag::serde(tag = "kind")]
pub trait PredictorSpec: Debug + Send + Sync {
    /// Validates the config and builds the predictor.
    fn build(&self) -> Result<Box<dyn Predictor>, ConfigError>;
}

/// A prediction that could not be made from the given track.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum PredictError {
    /// The track has no observations.
    #[error("track {id} has no observations")]
    EmptyTrack {
        /// The track's id.
        id: usize,
    },
    /// Observation times are not strictly increasing or not finite.
    #[error("track {id}: observation times must be finite and strictly increasing")]
    BadTimes {
        /// The track's id.
        id: usize,
    },
    /// Times and positions differ in length, or the output slice has the wrong length.
    #[error("track {id}: {what}")]
    Length {
        /// The track's id.
        id: usize,
        /// Which lengths disagree.
        what: String,
    },
    /// An oracle was asked about an agent it has no model for.
    #[error("no motion model for agent {id}")]
    UnknownAgent {
        /// The agent's id.
        id: usize,
    },
}
