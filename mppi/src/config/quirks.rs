//! The reference code's departures from textbook MPPI, grouped so that the paper preset is
//! one value and every other config leaves them at their textbook defaults.

use serde::{Deserialize, Serialize};

use crate::error::{ConfigError, ensure, ensure_positive};

/// Which rollout states are costed.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RolloutPoints {
    /// The `horizon` states reached after each control (textbook MPPI).
    #[default]
    AfterEachControl,
    /// The current state and the next `horizon - 1` states: only `horizon - 1` transitions
    /// are integrated and the last control is never applied (the paper's reference code).
    FromCurrent,
}

impl RolloutPoints {
    /// Time of costed point `t` relative to the solve (s).
    pub fn offset(self, t: usize, dt: f32) -> f32 {
        match self {
            Self::AfterEachControl => (t + 1) as f32 * dt,
            Self::FromCurrent => t as f32 * dt,
        }
    }
}

/// Where the paper's reference code departs from textbook MPPI ([`MppiConfig::quirks`]).
/// The default is textbook MPPI; [`ReferenceQuirks::paper`] is the reference's.
///
/// In a config table these are the top-level keys `rollout_points`, `prediction_lead_steps`
/// and `update_divisor`.
///
/// [`MppiConfig::quirks`]: crate::MppiConfig::quirks
///
/// ```
/// let paper = mppi::ReferenceQuirks::paper();
/// assert_eq!(paper.prediction_lead_steps, 1);
/// assert!(paper.check(40).is_ok());
/// assert_eq!(paper.check(1).unwrap_err().field(), Some("horizon"));
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ReferenceQuirks {
    /// Which rollout states are costed.
    pub rollout_points: RolloutPoints,
    /// Predictions for costed point `t` are taken this many steps later than the point's own
    /// time (the paper's reference compares point t with the agent at (t + 1) dt).
    pub prediction_lead_steps: u32,
    /// Divisor of the weighted average (the reference divides by 1.0001).
    pub update_divisor: f32,
}

impl Default for ReferenceQuirks {
    /// Textbook MPPI: every state after a control costed, no prediction lead, divisor 1.
    fn default() -> Self {
        Self {
            rollout_points: RolloutPoints::AfterEachControl,
            prediction_lead_steps: 0,
            update_divisor: 1.0,
        }
    }
}

impl ReferenceQuirks {
    /// The reference code's: costed from the current state, predictions one step ahead, the
    /// update divided by 1.0001.
    pub fn paper() -> Self {
        Self {
            rollout_points: RolloutPoints::FromCurrent,
            prediction_lead_steps: 1,
            update_divisor: 1.0001,
        }
    }

    /// Checks the quirks for a nominal of `horizon` controls, naming the first bad key.
    pub fn check(&self, horizon: usize) -> Result<(), ConfigError> {
        ensure(
            self.rollout_points != RolloutPoints::FromCurrent || horizon >= 2,
            "horizon",
            horizon,
            "must be at least 2 with rollout_points = from_current",
        )?;
        ensure_positive("update_divisor", self.update_divisor)
    }
}
