//! Constant-velocity prediction from an observed track.

use crate::{PredictError, Predictor, PredictorSpec, Track};
use mppi::error::ensure;
use mppi::{AgentState, ConfigError};
use serde::{Deserialize, Serialize};

/// Extrapolates the last observed position with the mean velocity over the last `window`
/// intervals of the track (fewer when the track is shorter; zero velocity for one point).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConstantVelocity {
    /// Number of observation intervals the velocity is averaged over (at least 1).
    pub window: usize,
}

impl Default for ConstantVelocity {
    fn default() -> Self {
        Self { window: 1 }
    }
}

impl ConstantVelocity {
    /// Last position, its time and the mean velocity of the track's last `window` intervals.
    pub fn estimate(&self, track: &Track<'_>) -> Result<(f32, [f32; 2], [f32; 2]), PredictError> {
        let n = track.validate()?;
        let last = n - 1;
        let first = last.saturating_sub(self.window.max(1));
        let (p1, p0) = (track.positions[last], track.positions[first]);
        let span = track.times[last] - track.times[first];
        let v = if last == first {
            [0.0, 0.0]
        } else {
            [(p1[0] - p0[0]) / span, (p1[1] - p0[1]) / span]
        };
        Ok((track.times[last], p1, v))
    }
}

impl Predictor for ConstantVelocity {
    fn name(&self) -> &str {
        "constant_velocity"
    }

    fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [AgentState]) -> Result<(), PredictError> {
        crate::check_output(track.id, times, out)?;
        let (t0, p, v) = self.estimate(track)?;
        for (o, &t) in out.iter_mut().zip(times) {
            let dt = t - t0;
            *o = AgentState::new(p[0] + v[0] * dt, p[1] + v[1] * dt, v[0], v[1]);
        }
        Ok(())
    }
}

#[typetag::serde(name = "constant_velocity")]
impl PredictorSpec for ConstantVelocity {
    fn build(&self) -> Result<Box<dyn Predictor>, ConfigError> {
        ensure(
            self.window >= 1,
            "constant_velocity.window",
            self.window,
            "must be at least 1",
        )?;
        Ok(Box::new(*self))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn straight_line_is_extrapolated_exactly() {
        let times = [0.0, 0.4, 0.8, 1.2];
        let positions = [[0.0, 1.0], [0.4, 1.2], [0.8, 1.4], [1.2, 1.6]];
        let track = Track {
            id: 3,
            times: &times,
            positions: &positions,
        };
        let mut out = [AgentState::default(); 2];
        ConstantVelocity { window: 3 }
            .predict(&track, &[1.6, 2.2], &mut out)
            .unwrap();
        for (o, t) in out.iter().zip([1.6f32, 2.2]) {
            assert!(
                (o.position[0] - t).abs() < 1e-5 && (o.position[1] - (1.0 + 0.5 * t)).abs() < 1e-5,
                "{o:?}"
            );
            assert!((o.velocity[0] - 1.0).abs() < 1e-5 && (o.velocity[1] - 0.5).abs() < 1e-5);
        }
    }

    #[test]
    fn single_observation_stands_still_and_bad_tracks_fail() {
        let track = Track {
            id: 1,
            times: &[2.0],
            positions: &[[1.0, 2.0]],
        };
        let mut out = [AgentState::default(); 1];
        ConstantVelocity::default().predict(&track, &[5.0], &mut out).unwrap();
        assert_eq!(out[0], AgentState::new(1.0, 2.0, 0.0, 0.0));
        let bad = Track {
            id: 7,
            times: &[1.0, 1.0],
            positions: &[[0.0, 0.0], [1.0, 0.0]],
        };
        assert_eq!(
            ConstantVelocity::default().predict(&bad, &[5.0], &mut out),
            Err(PredictError::BadTimes { id: 7 })
        );
        let empty = Track {
            id: 2,
            times: &[],
            positions: &[],
        };
        assert_eq!(
            ConstantVelocity::default().predict(&empty, &[5.0], &mut out),
            Err(PredictError::EmptyTrack { id: 2 })
        );
        let mut short: [AgentState; 0] = [];
        assert!(ConstantVelocity::default().predict(&track, &[5.0], &mut short).is_err());
    }
}
