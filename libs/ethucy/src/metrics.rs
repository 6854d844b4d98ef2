//! Per-episode measurements of a replay beyond social-nav's [`EpisodeResult`]: path ratio,
//! clearance, time near pedestrians and jerk.

use mppi_social::driver::{EpisodeResult, Outcome};
use serde::{Deserialize, Serialize};

/// Clearance thresholds (m) whose share of time is reported.
pub const CLEARANCE_THRESHOLDS: [f64; 2] = [0.2, 0.5];

/// Robot speed (m/s) under which a collision counts as the pedestrian walking into a
/// (nearly) standing robot.
pub const SLOW_ROBOT: f64 = 0.2;

/// Pedestrian observation time (s) under which a collision counts as with a pedestrian the
/// planner had only just seen.
pub const JUST_SEEN: f64 = 1.0;

/// How a collision happened.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CollisionInfo {
    /// Index of the pedestrian hit.
    pub pedestrian: usize,
    /// How long before the collision its first annotation was (s): how long the planner
    /// could have seen it.
    pub seen_for: f64,
    /// The robot's speed over the colliding step (m/s).
    pub robot_speed: f64,
}

/// The measurements of one replay episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayResult {
    /// Outcome, steps, path length, smallest centre distance, planning times, failed solves,
    /// yaw-rate change (social-nav's definitions).
    #[serde(flatten)]
    pub episode: EpisodeResult,
    /// Straight-line start-goal distance (m).
    pub straight_distance: f64,
    /// Path length over the straight-line distance from the start to where the robot ended
    /// (at least 1; NaN if it never moved). On success the end is within the goal tolerance,
    /// so this is the detour factor of the path actually driven.
    pub path_ratio: f64,
    /// Time to the goal (s) on success.
    pub time_to_goal: Option<f64>,
    /// Smallest clearance: centre distance minus the collision distance (m; infinite with no
    /// pedestrian ever present).
    pub min_clearance: f64,
    /// Share of the steps whose clearance was under 0.2 m.
    pub share_under_0_2: f64,
    /// Share of the steps whose clearance was under 0.5 m.
    pub share_under_0_5: f64,
    /// Mean jerk (m/s^3, see [`mean_jerk`]); `None` for fewer than four positions.
    pub mean_jerk: Option<f64>,
    /// How the collision happened, for collisions.
    pub collision: Option<CollisionInfo>,
}

impl ReplayResult {
    /// Derives the measurements from an episode's result, the robot's positions (start
    /// first, one per step after it), the nearest-pedestrian centre distance after each step,
    /// the step `dt`, the collision distance and the straight-line distance.
    pub fn new(
        episode: EpisodeResult,
        positions: &[[f64; 2]],
        nearest: &[f64],
        dt: f64,
        collision_distance: f64,
        straight_distance: f64,
    ) -> Self {
        let clearance: Vec<f64> = nearest.iter().map(|d| d - collision_distance).collect();
        let [low, high] = CLEARANCE_THRESHOLDS.map(|c| share_below(&clearance, c));
        Self {
            straight_distance,
            path_ratio: path_ratio(positions),
            time_to_goal: (episode.outcome == Outcome::Success).then_some(episode.steps as f64 * dt),
            min_clearance: clearance.iter().copied().fold(f64::INFINITY, f64::min),
            share_under_0_2: low,
            share_under_0_5: high,
            mean_jerk: mean_jerk(positions, dt),
            collision: None,
            episode,
        }
    }
}

/// Mean over `k` of `|p[k+3] - 3 p[k+2] + 3 p[k+1] - p[k]| / dt^3`: the norm of the third
/// finite difference of position, a jerk estimate at each step; `None` for fewer than four
/// positions.
pub fn mean_jerk(positions: &[[f64; 2]], dt: f64) -> Option<f64> {
    if positions.len() < 4 {
        return None;
    }
    let norms: Vec<f64> = positions
        .windows(4)
        .map(|w| {
            let d = |i: usize| w[3][i] - 3.0 * w[2][i] + 3.0 * w[1][i] - w[0][i];
            d(0).hypot(d(1)) / dt.powi(3)
        })
        .collect();
    Some(norms.iter().sum::<f64>() / norms.len() as f64)
}

/// Path length of `positions` over the distance from the first to the last (NaN for a
/// path that ends where it started).
pub fn path_ratio(positions: &[[f64; 2]]) -> f64 {
    let (Some(a), Some(b)) = (positions.first(), positions.last()) else {
        return f64::NAN;
    };
    let length: f64 = positions
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum();
    let straight = (b[0] - a[0]).hypot(b[1] - a[1]);
    if straight > 0.0 { length / straight } else { f64::NAN }
}

/// Share of `values` strictly below `threshold` (0 when empty).
pub fn share_below(values: &[f64], threshold: f64) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.iter().filter(|&&v| v < threshold).count() as f64 / values.len() as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn jerk_is_the_third_difference_over_dt_cubed() {
        // x = t^3 has jerk 6 everywhere; the third difference is exact for a cubic.
        let dt = 0.1;
        let cubic: Vec<[f64; 2]> = (0..8).map(|k| [(k as f64 * dt).powi(3), 1.0]).collect();
        assert!((mean_jerk(&cubic, dt).unwrap() - 6.0).abs() < 1e-9);
        // By hand: p3 - 3 p2 + 3 p1 - p0 = (0, 1) - 3 (1, 1) + 3 (1, 0) - (0, 0) = (0, -2).
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(mean_jerk(&square, 1.0), Some(2.0));
        assert_eq!(mean_jerk(&square, 2.0), Some(0.25));
        assert_eq!(mean_jerk(&square[..3], 1.0), None);
    }

    #[test]
    fn path_ratio_and_clearance_shares_by_hand() {
        // 3 m then 4 m at a right angle: 7 m for 5 m straight.
        assert!((path_ratio(&[[0.0, 0.0], [3.0, 0.0], [3.0, 4.0]]) - 1.4).abs() < 1e-12);
        assert!(path_ratio(&[[1.0, 1.0], [2.0, 1.0], [1.0, 1.0]]).is_nan());
        assert_eq!(share_below(&[0.1, 0.3, 0.6, -0.2], 0.2), 0.5);
        assert_eq!(share_below(&[], 0.2), 0.0);
        let episode = EpisodeResult {
            outcome: Outcome::Success,
            steps: 4,
            path_length: 7.0,
            min_distance: 0.35,
            step_ms: vec![1.0; 4],
            failed_solves: 0,
            yaw_rate_change: 0.0,
            weight_scale_mean: 1.0,
            metrics: Default::default(),
        };
        let positions = [[0.0, 0.0], [3.0, 0.0], [3.0, 2.0], [3.0, 4.0], [3.0, 4.0]];
        let r = ReplayResult::new(episode, &positions, &[0.65, 0.85, 1.15, 0.35], 0.1, 0.55, 5.5);
        // Clearances 0.1, 0.3, 0.6, -0.2.
        assert!((r.min_clearance + 0.2).abs() < 1e-12);
        assert_eq!((r.share_under_0_2, r.share_under_0_5), (0.5, 0.75));
        assert!((r.path_ratio - 1.4).abs() < 1e-12 && r.straight_distance == 5.5);
        assert!((r.time_to_goal.unwrap() - 0.4).abs() < 1e-12 && r.collision.is_none());
        // Third differences: (3, 4) - (9, 6) + (9, 0) - (0, 0) = (3, -2), then
        // (3, 4) - (9, 12) + (9, 6) - (3, 0) = (0, -2).
        let expected = (2.0 + 13f64.sqrt()) / 2.0 / 0.1f64.powi(3);
        assert!((r.mean_jerk.unwrap() - expected).abs() < 1e-6, "{:?}", r.mean_jerk);
    }
}
