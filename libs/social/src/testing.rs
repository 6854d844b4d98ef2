//! Plain episode results for the merges' tests (no episode is run): social-nav's, the
//! safety filter's and the replay's shard tests build their records from these.

use crate::benchmark::{EpisodeRecord, RunPlan, noise_seed};
use crate::driver::{EpisodeResult, Outcome};
use crate::scenario::Level;

/// A run over `seeds` of `level`, one repeat each.
pub fn plan(level: Level, seeds: &[u32]) -> RunPlan {
    RunPlan {
        levels: vec![level],
        seeds: seeds.to_vec(),
        noise_seeds: 1,
    }
}

/// A successful episode's result with plain values: finite everywhere, no pedestrian seen
/// (an infinite `min_distance`, no `min_clearance`).
pub fn result() -> EpisodeResult {
    EpisodeResult {
        outcome: Outcome::Success,
        steps: 3,
        path_length: 2.5,
        min_distance: f64::INFINITY,
        step_ms: vec![1.0, 2.0, 3.0],
        failed_solves: 0,
        yaw_rate_change: 0.1,
        weight_scale_mean: 1.0,
        metrics: Default::default(),
    }
}

/// A record of `method` on `level:seed:repeat` with [`result`].
pub fn record(method: &str, level: Level, seed: u32, repeat: u32) -> EpisodeRecord {
    EpisodeRecord {
        method: method.into(),
        level,
        seed,
        repeat,
        noise_seed: noise_seed(seed, repeat),
        result: result(),
    }
}
