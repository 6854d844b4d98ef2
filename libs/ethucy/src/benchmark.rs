//! The replay benchmark: every (file, scenario, method) episode in parallel, and summaries
//! per (file, scenario kind, method).

use mppi::{ConfigError, SerialBackend};
use mppi_harness::sweep::run_parallel;
use mppi_safety_filter::SafetyFilterError;
use mppi_safety_filter::benchmark::EpisodeFilter;
use mppi_social::benchmark::{Hooks, OutcomeStats, noise_seed};
use mppi_social::driver::{CommandFilter, EpisodeError, NoFilter, StepSink};
use mppi_social::driver::{EpisodeResult, Outcome};
use mppi_social::stats::mean;
use serde::{Deserialize, Serialize};

use crate::Dataset;
use crate::methods::ReplayMethod;
use crate::metrics::{JUST_SEEN, ReplayResult, SLOW_ROBOT};
use crate::replay::{Perception, ReplayEpisode, run_replay};
use crate::scenarios::{Scenario, ScenarioKind};

/// One recording and its scenarios.
#[derive(Debug, Clone)]
pub struct ReplayScene<'a> {
    /// Short name for reports (the file name).
    pub name: String,
    /// The recording.
    pub data: &'a Dataset,
    /// Its scenarios.
    pub scenarios: Vec<Scenario>,
}

/// One finished episode.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayRecord {
    /// Scene name.
    pub file: String,
    /// Method label (`method@config`).
    pub method: String,
    /// The scenario.
    pub scenario: Scenario,
    /// Planner noise seed: social-nav's rule with the window as the seed.
    pub noise_seed: u64,
    /// Measurements.
    pub result: ReplayResult,
}

/// Why a replay run stopped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ReplayError {
    /// An episode stopped (a bad config, a failed prediction or solve).
    #[error(transparent)]
    Episode(#[from] EpisodeError),
    /// A method's safety filter could not be built.
    #[error(transparent)]
    Filter(#[from] SafetyFilterError),
}

impl From<ConfigError> for ReplayError {
    fn from(e: ConfigError) -> Self {
        Self::Episode(e.into())
    }
}

/// One episode of `method` on `scenario` with the serial CPU backend, through the method's
/// safety filter if it has one, `sinks` watching.
pub fn run_one(
    method: &ReplayMethod<'_>,
    data: &crate::Dataset,
    scenario: &Scenario,
    perception: Perception<'_>,
    noise_seed: u64,
    sinks: &mut [&mut dyn StepSink],
) -> Result<ReplayEpisode, ReplayError> {
    let mut filter: Box<dyn CommandFilter> = match method.filter {
        Some(config) => Box::new(EpisodeFilter::new(config)?),
        None => Box::new(NoFilter),
    };
    let backend = SerialBackend::default();
    Ok(run_replay(
        method,
        data,
        scenario,
        perception,
        noise_seed,
        backend,
        filter.as_mut(),
        sinks,
    )?)
}

/// Runs every method on every scenario of every scene on `threads` threads (0: one per
/// core), one single-threaded controller (and filter, for filtered methods) per episode,
/// with `hooks` between episodes. Records come back in a fixed order (scene, scenario, method)
/// whatever the scheduling; all methods share a scenario's noise seed.
pub fn run_replays(
    scenes: &[ReplayScene<'_>],
    methods: &[ReplayMethod<'_>],
    perception: Perception<'_>,
    threads: usize,
    hooks: Hooks<'_>,
) -> Result<Vec<ReplayRecord>, ReplayError> {
    let jobs: Vec<(&ReplayScene<'_>, &Scenario, &ReplayMethod<'_>)> = scenes
        .iter()
        .flat_map(|s| {
            s.scenarios
                .iter()
                .flat_map(move |c| methods.iter().map(move |m| (s, c, m)))
        })
        .collect();
    run_parallel(&jobs, threads, |&(scene, scenario, method)| {
        let seed = noise_seed(scenario.window as u32, 0);
        let episode = hooks.episode(|| run_one(method, scene.data, scenario, perception, seed, &mut []))?;
        Ok(ReplayRecord {
            file: scene.name.clone(),
            method: method.label(),
            scenario: *scenario,
            noise_seed: seed,
            result: episode.result,
        })
    })
}

/// Results of one (file, kind, method).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplaySummary {
    /// Scene name.
    pub file: String,
    /// Scenario kind.
    pub kind: ScenarioKind,
    /// Method label.
    pub method: String,
    /// Rates with Wilson intervals, path lengths, centre distances, planning times
    /// (social-nav's statistics).
    #[serde(flatten)]
    pub stats: OutcomeStats,
    /// Mean time to goal over successes (s).
    pub time_to_goal_mean: Option<f64>,
    /// Mean path length ratio over successes.
    pub path_ratio_success_mean: Option<f64>,
    /// Mean over episodes of the smallest clearance (m), episodes that never had a
    /// pedestrian present left out; `None` (`null` in JSON, "none" in the table) when no
    /// episode had one.
    pub min_clearance_mean: Option<f64>,
    /// Episodes that never had a pedestrian present.
    pub episodes_without_pedestrians: usize,
    /// Mean over episodes of the share of steps with clearance under 0.2 m.
    pub share_under_0_2_mean: f64,
    /// Mean over episodes of the share of steps with clearance under 0.5 m.
    pub share_under_0_5_mean: f64,
    /// Mean over the episodes long enough to have one (four positions) of the mean jerk
    /// (m/s^3); `None` (`null` in JSON, "-" in the table) when no episode is.
    pub mean_jerk_mean: Option<f64>,
    /// Collisions in which the robot moved slower than [`SLOW_ROBOT`] (the pedestrian walked
    /// into it).
    pub collisions_robot_slow: usize,
    /// Collisions with a pedestrian first annotated less than [`JUST_SEEN`] before.
    pub collisions_just_seen: usize,
    /// Mean start-goal distance (m).
    pub straight_distance_mean: f64,
}

/// Mean of `xs`, `None` when empty.
fn mean_of(xs: &[f64]) -> Option<f64> {
    (!xs.is_empty()).then(|| mean(xs))
}

/// Summaries per (file, kind, method), files and methods in the order first seen in
/// `records`, kinds in [`ScenarioKind::ALL`] order; empty groups are left out.
pub fn summarize(records: &[ReplayRecord]) -> Vec<ReplaySummary> {
    let mut files: Vec<&str> = Vec::new();
    let mut methods: Vec<&str> = Vec::new();
    for r in records {
        if !files.contains(&r.file.as_str()) {
            files.push(&r.file);
        }
        if !methods.contains(&r.method.as_str()) {
            methods.push(&r.method);
        }
    }
    let mut out = Vec::new();
    for &file in &files {
        for kind in ScenarioKind::ALL {
            for &method in &methods {
                let group: Vec<&ReplayResult> = records
                    .iter()
                    .filter(|r| r.file == file && r.scenario.kind == kind && r.method == method)
                    .map(|r| &r.result)
                    .collect();
                if !group.is_empty() {
                    out.push(summary_of(file, kind, method, &group));
                }
            }
        }
    }
    out
}

fn summary_of(file: &str, kind: ScenarioKind, method: &str, group: &[&ReplayResult]) -> ReplaySummary {
    let episodes: Vec<&EpisodeResult> = group.iter().map(|r| &r.episode).collect();
    let n = group.len();
    let all = |f: fn(&ReplayResult) -> f64| mean(&group.iter().map(|r| f(r)).collect::<Vec<_>>());
    let successes: Vec<&&ReplayResult> = group.iter().filter(|r| r.episode.outcome == Outcome::Success).collect();
    let finite_clearances: Vec<f64> = group
        .iter()
        .map(|r| r.min_clearance)
        .filter(|c| c.is_finite())
        .collect();
    let collisions: Vec<_> = group.iter().filter_map(|r| r.collision).collect();
    let jerks: Vec<f64> = group.iter().filter_map(|r| r.mean_jerk).collect();
    ReplaySummary {
        file: file.into(),
        kind,
        method: method.into(),
        stats: OutcomeStats::wilson(&episodes, true),
        time_to_goal_mean: mean_of(&successes.iter().filter_map(|r| r.time_to_goal).collect::<Vec<_>>()),
        path_ratio_success_mean: mean_of(&successes.iter().map(|r| r.path_ratio).collect::<Vec<_>>()),
        min_clearance_mean: mean_of(&finite_clearances),
        episodes_without_pedestrians: n - finite_clearances.len(),
        share_under_0_2_mean: all(|r| r.share_under_0_2),
        share_under_0_5_mean: all(|r| r.share_under_0_5),
        mean_jerk_mean: mean_of(&jerks),
        collisions_robot_slow: collisions.iter().filter(|c| c.robot_speed < SLOW_ROBOT).count(),
        collisions_just_seen: collisions.iter().filter(|c| c.seen_for < JUST_SEEN).count(),
        straight_distance_mean: all(|r| r.straight_distance),
    }
}
