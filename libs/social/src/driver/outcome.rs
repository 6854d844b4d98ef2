//! What the driver measures of an episode: how it ended ([`Outcome`]), its measurements
//! ([`EpisodeResult`]) and the meter that sums them while it runs ([`EpisodeMeter`]).

use std::time::Instant;

use serde::{Deserialize, Serialize};

use super::metrics::EpisodeMetrics;

/// How an episode ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome {
    /// Within the goal tolerance without a collision.
    Success,
    /// A pedestrian centre came within the collision distance.
    Collision,
    /// Neither within the step limit.
    Timeout,
}

impl Outcome {
    /// All outcomes, in report order.
    pub const ALL: [Outcome; 3] = [Outcome::Success, Outcome::Collision, Outcome::Timeout];

    /// Lowercase name.
    pub fn as_str(self) -> &'static str {
        match self {
            Outcome::Success => "success",
            Outcome::Collision => "collision",
            Outcome::Timeout => "timeout",
        }
    }
}

/// The measurements of one episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeResult {
    /// How it ended.
    pub outcome: Outcome,
    /// Planning steps taken.
    pub steps: usize,
    /// Sum of the robot's step-to-step distances (m).
    pub path_length: f64,
    /// Smallest robot-to-pedestrian centre distance seen after any step (m; infinite with no
    /// pedestrians).
    pub min_distance: f64,
    /// Planning wall time of each step (ms): prediction and solve.
    pub step_ms: Vec<f64>,
    /// Solves whose every rollout cost was non-finite (the previous plan was kept).
    pub failed_solves: usize,
    /// Control smoothness: mean absolute change of the executed yaw rate per step (rad/s).
    pub yaw_rate_change: f64,
    /// Mean over steps of the adaptive human-weight scale (1 with fixed weights).
    #[serde(default = "one")]
    pub weight_scale_mean: f64,
    /// The fair collision and comfort metrics ([`crate::driver::metrics`]).
    #[serde(default)]
    pub metrics: EpisodeMetrics,
}

fn one() -> f64 {
    1.0
}

impl EpisodeResult {
    /// Mean planning time per step (ms).
    pub fn mean_ms(&self) -> f64 {
        self.step_ms.iter().sum::<f64>() / self.step_ms.len().max(1) as f64
    }
}

/// Measures an episode while the driver ([`crate::driver::drive`]) runs it: planning times,
/// path length and yaw-rate changes of the moves, the adaptive weight's scale;
/// [`EpisodeMeter::finish`] turns the sums into the result's means.
#[derive(Debug, Clone)]
pub struct EpisodeMeter {
    /// The measurements so far (outcome, distances and fair metrics are the driver's to set).
    pub result: EpisodeResult,
    last_yaw_rate: Option<f64>,
    scale_sum: f64,
    adaptive: bool,
}

impl EpisodeMeter {
    /// A meter for up to `max_steps` steps; `adaptive` when the method adapts a weight. The
    /// outcome is a timeout until the loop says otherwise.
    pub fn new(max_steps: usize, adaptive: bool) -> Self {
        Self {
            result: EpisodeResult {
                outcome: Outcome::Timeout,
                steps: 0,
                path_length: 0.0,
                min_distance: f64::INFINITY,
                step_ms: Vec::with_capacity(max_steps),
                failed_solves: 0,
                yaw_rate_change: 0.0,
                weight_scale_mean: 1.0,
                metrics: EpisodeMetrics::default(),
            },
            last_yaw_rate: None,
            scale_sum: 0.0,
            adaptive,
        }
    }

    /// Step `step` planned, starting at `started`; `scale` is the adaptive weight's scale its
    /// solve used (see [`crate::adaptive::adapt`]).
    pub fn planned(&mut self, step: usize, started: Instant, scale: Option<f32>) {
        self.result.step_ms.push(started.elapsed().as_secs_f64() * 1e3);
        self.result.steps = step + 1;
        if let Some(s) = scale {
            self.scale_sum += f64::from(s);
        }
    }

    /// The robot moved from `from` to `to` (x, y, heading) in `dt`.
    pub fn moved(&mut self, from: [f64; 3], to: [f64; 3], dt: f64) {
        self.result.path_length += (to[0] - from[0]).hypot(to[1] - from[1]);
        let yaw_rate = (to[2] - from[2]) / dt;
        if let Some(last) = self.last_yaw_rate.replace(yaw_rate) {
            self.result.yaw_rate_change += (yaw_rate - last).abs();
        }
    }

    /// The finished measurements: mean yaw-rate change per step and mean weight scale.
    pub fn finish(mut self) -> EpisodeResult {
        let r = &mut self.result;
        r.yaw_rate_change /= r.steps.saturating_sub(1).max(1) as f64;
        if self.adaptive {
            r.weight_scale_mean = self.scale_sum / r.steps.max(1) as f64;
        }
        self.result
    }
}
