//! Plain episode results for the merges' record checks (no episode is run), and the check
//! that a merge refuses a record with a non-finite value, naming the shard's file and the
//! record (social-nav's merges and, through `#[path]`, the safety filter's and the replay's).

#![allow(dead_code, reason = "each test crate uses its part")]

use social_nav::benchmark::{EpisodeRecord, RunPlan, noise_seed};
use social_nav::episode::{EpisodeResult, Outcome};
use social_nav::scenario::Level;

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

/// The non-finite values a shard's record may hold, and how an error prints each.
pub const NON_FINITE: [(f64, &str); 3] = [(f64::NAN, "NaN"), (f64::INFINITY, "inf"), (f64::NEG_INFINITY, "-inf")];

/// Sets one value of a record ([`NON_FINITE`]'s) through `set` on a copy of `outputs` and
/// checks that `merge` refuses it, naming `source` (`FILE (shard I/N)`), `episode` and
/// `field`.
pub fn refuses_non_finite<T: Clone, M>(
    outputs: &[T],
    set: impl Fn(&mut [T], f64),
    merge: impl Fn(&[T]) -> Result<M, String>,
    (source, episode, field): (&str, &str, &str),
) {
    for (value, shown) in NON_FINITE {
        let mut bad = outputs.to_vec();
        set(&mut bad, value);
        let Err(err) = merge(&bad) else {
            panic!("{field} = {shown} merged");
        };
        let expected = format!("merge: {source}: episode {episode}: {field} = {shown}: must be finite");
        assert!(err.contains(&expected), "{err}\nexpected: {expected}");
    }
}
