//! Many episodes: every (level, scene seed, noise seed, method), in parallel, then summaries
//! per (method, level).

use mppi_harness::output::{pct, pct_interval};
use mppi_harness::sweep::run_parallel;
use serde::{Deserialize, Serialize};

use crate::backend::Backends;
use crate::config::BenchmarkConfig;
use crate::driver::EpisodeError;
use crate::driver::metrics::FairStats;
use crate::driver::{EpisodeResult, Outcome};
use crate::episode::{Recording, run_episode};
use crate::paper::{PaperRow, published};
use crate::scenario::{Level, Scene, generate};
use crate::stats;

/// Which episodes to run.
#[derive(Debug, Clone, PartialEq, Eq, Serialize, Deserialize)]
pub struct RunPlan {
    /// Levels, in order.
    pub levels: Vec<Level>,
    /// Scene seeds (the paper: 0..100).
    pub seeds: Vec<u32>,
    /// Planner noise seeds per scene (repeats); see [`noise_seed`].
    pub noise_seeds: u32,
}

impl RunPlan {
    /// The paper's run: all levels, seeds 0..100, one noise seed.
    pub fn paper() -> Self {
        Self {
            levels: Level::ALL.to_vec(),
            seeds: (0..100).collect(),
            noise_seeds: 1,
        }
    }
}

/// The planner's noise seed for scene seed `seed` and repeat `repeat`: `1000 * seed + repeat`.
/// Fixed before any run; both methods share it (common random numbers).
pub fn noise_seed(seed: u32, repeat: u32) -> u64 {
    1000 * u64::from(seed) + u64::from(repeat)
}

/// One finished episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Method name.
    pub method: String,
    /// Scene level.
    pub level: Level,
    /// Scene seed.
    pub seed: u32,
    /// Repeat index (0-based).
    pub repeat: u32,
    /// Planner noise seed.
    pub noise_seed: u64,
    /// Measurements.
    pub result: EpisodeResult,
}

/// The scenes of `plan`, level-major.
pub fn scenes(plan: &RunPlan) -> Vec<Scene> {
    plan.levels
        .iter()
        .flat_map(|&l| plan.seeds.iter().map(move |&s| generate(l, s)))
        .collect()
}

/// What a multi-episode runner calls between its episodes (every runner of the examples takes
/// one): `done` after each episode (a progress bar), `stop` before each. Once `stop` says
/// true, the episodes not yet begun are not run and the run fails with
/// [`EpisodeError::Stopped`]; those under way finish first (e.g. Ctrl-C from Python).
#[derive(Clone, Copy)]
pub struct Hooks<'a> {
    /// Called after each episode.
    pub done: &'a (dyn Fn() + Sync),
    /// Asked before each episode whether the run should stop.
    pub stop: &'a (dyn Fn() -> bool + Sync),
}

fn nothing() {}

fn never() -> bool {
    false
}

impl Hooks<'static> {
    /// No progress, no stop.
    pub const NONE: Self = Self {
        done: &nothing,
        stop: &never,
    };
}

impl<'a> Hooks<'a> {
    /// `done` after each episode, no stop.
    pub fn done(done: &'a (dyn Fn() + Sync)) -> Self {
        Self { done, stop: &never }
    }

    /// Runs one episode (`run`) unless the run should stop, then calls `done`.
    pub fn episode<T, E: From<EpisodeError>>(&self, run: impl FnOnce() -> Result<T, E>) -> Result<T, E> {
        if (self.stop)() {
            return Err(EpisodeError::Stopped.into());
        }
        let out = run()?;
        (self.done)();
        Ok(out)
    }
}

/// Runs every episode of `plan` on `threads` threads (0: one per core), one single-threaded
/// controller per episode, with `hooks` between episodes. Records come back in a fixed order
/// (level, seed, repeat, method) whatever the scheduling.
pub fn run_benchmark(
    config: &BenchmarkConfig,
    plan: &RunPlan,
    backends: &Backends,
    threads: usize,
    hooks: Hooks<'_>,
) -> Result<Vec<EpisodeRecord>, EpisodeError> {
    config.validate()?;
    let scenes = scenes(plan);
    let mut jobs = Vec::new();
    for scene in &scenes {
        for repeat in 0..plan.noise_seeds {
            for method in &config.methods {
                jobs.push((scene, repeat, method));
            }
        }
    }
    run_parallel(&jobs, threads, |&(scene, repeat, method)| {
        let seed = noise_seed(scene.seed, repeat);
        let episode =
            hooks.episode(|| run_episode(config, method, scene, seed, backends.make(), Recording::default()))?;
        Ok(EpisodeRecord {
            method: method.name.clone(),
            level: scene.level,
            seed: scene.seed,
            repeat,
            noise_seed: seed,
            result: episode.result,
        })
    })
}

/// Outcome statistics of a group of episodes (one method and level, or any other grouping)
/// with the 95 % intervals of its rates: what every runner's summary reports of its episodes
/// (social-nav's [`Summary`], the safety filter's and the replay's, each flattening it).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OutcomeStats {
    /// Episodes in the group.
    pub episodes: usize,
    /// Share of successes (0..1).
    pub success_rate: f64,
    /// Share of collisions (0..1).
    pub collision_rate: f64,
    /// Share of timeouts (0..1).
    pub timeout_rate: f64,
    /// Mean path length over all episodes, failures included (the paper's figure; m).
    pub path_length_mean: f64,
    /// Mean path length over successful episodes (m), if any.
    pub path_length_success_mean: Option<f64>,
    /// Mean over episodes of the smallest robot-pedestrian distance (m).
    pub min_distance_mean: f64,
    /// Smallest robot-pedestrian distance over all episodes (m).
    pub min_distance_min: f64,
    /// Mean planning time per step (ms), over all steps.
    pub ms_per_step_mean: f64,
    /// 95th percentile of the planning time per step (ms).
    pub ms_per_step_p95: f64,
    /// Mean number of steps per episode.
    pub steps_mean: f64,
    /// Solves with no finite rollout cost, summed over episodes.
    pub failed_solves: usize,
    /// Mean absolute change of the executed yaw rate per step (rad/s), over episodes.
    pub yaw_rate_change_mean: f64,
    /// The fair collision and comfort metrics beside the raw rates.
    pub fair: FairStats,
    /// 95 % interval of the success rate.
    pub success_rate_ci95: [f64; 2],
    /// 95 % interval of the collision rate.
    pub collision_rate_ci95: [f64; 2],
    /// 95 % interval of the timeout rate; absent from the summaries that leave it out (the
    /// safety filter's).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub timeout_rate_ci95: Option<[f64; 2]>,
}

impl OutcomeStats {
    /// The success, collision and timeout cells of a markdown table, each `rate [interval]`
    /// (the timeout's rate alone in a summary without its interval).
    pub fn rate_cells(&self) -> [String; 3] {
        let cell = |rate: f64, ci: Option<[f64; 2]>| match ci {
            Some(ci) => format!("{} {}", pct(rate), pct_interval(ci)),
            None => pct(rate),
        };
        [
            cell(self.success_rate, Some(self.success_rate_ci95)),
            cell(self.collision_rate, Some(self.collision_rate_ci95)),
            cell(self.timeout_rate, self.timeout_rate_ci95),
        ]
    }

    /// Statistics of `results` (at least one) with Wilson score intervals over the episodes,
    /// the timeout rate's only `with_timeout`.
    pub fn wilson(results: &[&EpisodeResult], with_timeout: bool) -> Self {
        let interval = |o: Outcome| stats::wilson_interval(Self::count(results, o), results.len());
        Self::of(results, interval, with_timeout)
    }

    /// Statistics of `results` (at least one) with `interval(outcome)` as each rate's 95 %
    /// interval, the timeout rate's only `with_timeout`.
    pub fn of(results: &[&EpisodeResult], interval: impl Fn(Outcome) -> [f64; 2], with_timeout: bool) -> Self {
        let n = results.len();
        let rate = |o: Outcome| Self::count(results, o) as f64 / n as f64;
        let paths: Vec<f64> = results.iter().map(|r| r.path_length).collect();
        let success_paths: Vec<f64> = results
            .iter()
            .filter(|r| r.outcome == Outcome::Success)
            .map(|r| r.path_length)
            .collect();
        let min_d: Vec<f64> = results.iter().map(|r| r.min_distance).collect();
        let ms: Vec<f64> = results.iter().flat_map(|r| r.step_ms.iter().copied()).collect();
        Self {
            episodes: n,
            success_rate: rate(Outcome::Success),
            collision_rate: rate(Outcome::Collision),
            timeout_rate: rate(Outcome::Timeout),
            path_length_mean: stats::mean(&paths),
            path_length_success_mean: (!success_paths.is_empty()).then(|| stats::mean(&success_paths)),
            min_distance_mean: stats::mean(&min_d),
            min_distance_min: min_d.iter().copied().fold(f64::INFINITY, f64::min),
            ms_per_step_mean: stats::mean(&ms),
            ms_per_step_p95: stats::quantile(&ms, 0.95),
            steps_mean: results.iter().map(|r| r.steps as f64).sum::<f64>() / n as f64,
            failed_solves: results.iter().map(|r| r.failed_solves).sum(),
            yaw_rate_change_mean: results.iter().map(|r| r.yaw_rate_change).sum::<f64>() / n as f64,
            fair: FairStats::of(results),
            success_rate_ci95: interval(Outcome::Success),
            collision_rate_ci95: interval(Outcome::Collision),
            timeout_rate_ci95: with_timeout.then(|| interval(Outcome::Timeout)),
        }
    }

    /// Number of `results` that ended in `outcome`.
    pub fn count(results: &[&EpisodeResult], outcome: Outcome) -> usize {
        results.iter().filter(|r| r.outcome == outcome).count()
    }
}

/// Results of one (method, level).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Method name.
    pub method: String,
    /// Level.
    pub level: Level,
    /// Noise seeds per scene.
    pub noise_seeds: u32,
    /// Rates with their intervals (Student t over the noise seeds' rates with two or more,
    /// else Wilson over the episodes), path lengths, distances, timings.
    #[serde(flatten)]
    pub stats: OutcomeStats,
    /// How the intervals were computed.
    pub interval_method: &'static str,
    /// The paper's published row, where there is one.
    pub paper: Option<PaperRow>,
}

/// One summary per (method, level), methods in config order, levels in plan order.
pub fn summarize(config: &BenchmarkConfig, plan: &RunPlan, records: &[EpisodeRecord]) -> Vec<Summary> {
    let mut out = Vec::new();
    for method in &config.methods {
        for &level in &plan.levels {
            let rs: Vec<&EpisodeRecord> = records
                .iter()
                .filter(|r| r.method == method.name && r.level == level)
                .collect();
            if rs.is_empty() {
                continue;
            }
            out.push(summary_of(&method.name, level, plan.noise_seeds, &rs));
        }
    }
    out
}

fn summary_of(method: &str, level: Level, noise_seeds: u32, rs: &[&EpisodeRecord]) -> Summary {
    let results: Vec<&EpisodeResult> = rs.iter().map(|r| &r.result).collect();
    let per_repeat = |o: Outcome| -> Vec<f64> {
        (0..noise_seeds)
            .map(|rep| {
                let of: Vec<&EpisodeResult> = rs.iter().filter(|r| r.repeat == rep).map(|r| &r.result).collect();
                OutcomeStats::count(&of, o) as f64 / of.len().max(1) as f64
            })
            .collect()
    };
    let interval = |o: Outcome| {
        stats::t_interval(&per_repeat(o))
            .unwrap_or_else(|| stats::wilson_interval(OutcomeStats::count(&results, o), results.len()))
    };
    Summary {
        method: method.into(),
        level,
        noise_seeds,
        stats: OutcomeStats::of(&results, interval, true),
        interval_method: if noise_seeds >= 2 {
            "student t over noise seeds"
        } else {
            "wilson score over episodes"
        },
        paper: published(method, level),
    }
}
