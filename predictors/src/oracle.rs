//! The oracle of the paper's setting: exact predictions from each agent's true motion model.

use crate::{PredictError, Predictor, Track};
use mppi::AgentState;
use serde::{Deserialize, Serialize};

/// A pedestrian's true motion, as the paper's scenarios define it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum MotionModel {
    /// Constant velocity from `position` at time 0.
    Linear {
        /// Position at time 0 (m).
        position: [f64; 2],
        /// Velocity (m/s).
        velocity: [f64; 2],
    },
    /// Circular orbit: angle `theta0 + omega t` around `center` at `radius`.
    Circular {
        /// Orbit centre (m).
        center: [f64; 2],
        /// Orbit radius (m).
        radius: f64,
        /// Angular rate (rad/s, sign gives the direction).
        omega: f64,
        /// Angle at time 0 (rad).
        theta0: f64,
    },
}

impl MotionModel {
    /// Exact state at time `t` (s), in f64.
    pub fn state_at(&self, t: f64) -> ([f64; 2], [f64; 2]) {
        match *self {
            Self::Linear {
                position: p,
                velocity: v,
            } => ([p[0] + v[0] * t, p[1] + v[1] * t], v),
            Self::Circular {
                center: c,
                radius: r,
                omega,
                theta0,
            } => {
                let (s, co) = (theta0 + omega * t).sin_cos();
                ([c[0] + r * co, c[1] + r * s], [-r * omega * s, r * omega * co])
            }
        }
    }

    /// [`MotionModel::state_at`] as an f32 [`AgentState`].
    pub fn agent_state(&self, t: f64) -> AgentState {
        let (p, v) = self.state_at(t);
        AgentState::new(p[0] as f32, p[1] as f32, v[0] as f32, v[1] as f32)
    }
}

/// Exact predictions: agent `track.id` follows `models[track.id]`. The observed history is
/// ignored, which is what makes it an oracle, not a predictor one could deploy.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Oracle {
    /// True model of each agent, indexed by track id.
    pub models: Vec<MotionModel>,
}

impl Oracle {
    /// An oracle over `models`.
    pub fn new(models: Vec<MotionModel>) -> Self {
        Self { models }
    }
}

impl Predictor for Oracle {
    fn name(&self) -> &str {
        "oracle"
    }

    fn predict(&self, track: &Track<'_>, times: &[f32], out: &mut [AgentState]) -> Result<(), PredictError> {
        crate::check_output(track.id, times, out)?;
        let model = self
            .models
            .get(track.id)
            .ok_or(PredictError::UnknownAgent { id: track.id })?;
        for (o, &t) in out.iter_mut().zip(times) {
            *o = model.agent_state(f64::from(t));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn circular_orbit_closed_form() {
        let m = MotionModel::Circular {
            center: [5.0, 0.5],
            radius: 1.5,
            omega: -0.5,
            theta0: 1.0,
        };
        let (p, v) = m.state_at(2.0);
        // theta = 1 - 0.5 * 2 = 0: on the +x side, moving in -y (clockwise).
        assert!((p[0] - 6.5).abs() < 1e-12 && (p[1] - 0.5).abs() < 1e-12);
        assert!(v[0].abs() < 1e-12 && (v[1] + 0.75).abs() < 1e-12);
    }

    #[test]
    fn oracle_ignores_history_and_rejects_unknown_agents() {
        let oracle = Oracle::new(vec![MotionModel::Linear {
            position: [1.0, 2.0],
            velocity: [0.5, -1.0],
        }]);
        let track = Track {
            id: 0,
            times: &[],
            positions: &[],
        };
        let mut out = [AgentState::default(); 2];
        oracle.predict(&track, &[0.0, 2.0], &mut out).unwrap();
        assert_eq!(
            out,
            [
                AgentState::new(1.0, 2.0, 0.5, -1.0),
                AgentState::new(2.0, 0.0, 0.5, -1.0)
            ]
        );
        let other = Track { id: 1, ..track };
        assert_eq!(
            oracle.predict(&other, &[0.0, 1.0], &mut out),
            Err(PredictError::UnknownAgent { id: 1 })
        );
    }
}
