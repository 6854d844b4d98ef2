//! Replay runs split across machines: each [`Shard`] (social-nav's) runs a contiguous range
//! of the replay windows of every scene and kind and writes a [`ReplayShardOutput`];
//! [`merge`] puts the outputs of every shard of one run together into the records one run
//! over all the windows gives, in the same order and bit for bit except the timings, after
//! checking every record (social-nav's [`mppi_social::shard::check_shards`]). The
//! shard files are TOML, written and read by social-nav's [`mppi_social::shard`] helpers ([`mppi_social::shard::ShardFile`]).

use mppi_social::merge::Merge;
use mppi_social::shard::{
    Shard, ShardFile, ShardRecord, Sourced, all_finite, check_result, check_shards, finite_or_infinite, finite_or_none,
};
use serde::{Deserialize, Serialize};

use crate::benchmark::{ReplayRecord, ReplayScene};
use crate::scenarios::ScenarioKind;

/// Keeps the scenarios of `scenes` whose window is in `shard`'s part of `0..windows`.
pub fn restrict(scenes: &mut [ReplayScene<'_>], shard: Shard, windows: usize) {
    let range = shard.range(windows);
    for scene in scenes {
        scene.scenarios.retain(|s| range.contains(&s.window));
    }
}

/// What a replay shard writes: what identifies the whole run, which part, and the records of
/// its episodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ReplayShardOutput {
    /// The run's options as the runner writes them (e.g. JSON): equal for every shard of a
    /// run, never interpreted.
    pub run: String,
    /// Scene names, in the run's order.
    pub files: Vec<String>,
    /// Scenario kinds, in the run's order.
    pub kinds: Vec<ScenarioKind>,
    /// Windows per scene and kind of the whole run.
    pub windows: usize,
    /// Method labels (`method@config`), in the run's order.
    pub methods: Vec<String>,
    /// Which part this is.
    pub shard: Shard,
    /// This part's records, in the order of [`crate::benchmark::run_replays`].
    pub records: Vec<ReplayRecord>,
}

impl ShardFile for ReplayShardOutput {
    fn shard(&self) -> Shard {
        self.shard
    }
}

impl Merge for ReplayShardOutput {
    /// The run's options as the shards hold them ([`ReplayShardOutput::run`]), and the
    /// records of [`merge`].
    type Merged = (String, Vec<ReplayRecord>);

    fn merge(outputs: &[Sourced<Self>]) -> Result<Self::Merged, String> {
        let records = merge(outputs)?;
        Ok((outputs[0].output.run.clone(), records))
    }
}

/// An episode of a replay run, printed `METHOD FILE KIND:WINDOW`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct ReplayEpisode {
    /// Method label.
    pub method: String,
    /// Scene name.
    pub file: String,
    /// Scenario kind.
    pub kind: ScenarioKind,
    /// Window index.
    pub window: usize,
}

impl std::fmt::Display for ReplayEpisode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} {} {}:{}",
            self.method,
            self.file,
            self.kind.as_str(),
            self.window
        )
    }
}

impl ShardRecord for ReplayRecord {
    type Episode = ReplayEpisode;

    fn episode(&self) -> ReplayEpisode {
        ReplayEpisode {
            method: self.method.clone(),
            file: self.file.clone(),
            kind: self.scenario.kind,
            window: self.scenario.window,
        }
    }

    /// social-nav's result ([`check_result`]), the scenario and the replay's measurements:
    /// every value finite, except `path_ratio` (NaN: the robot ended where it started),
    /// `min_clearance` (+infinity: no pedestrian ever present), `time_to_goal` (absent: no
    /// success) and `mean_jerk` (absent: fewer than four positions).
    fn check_values(&self) -> Result<(), String> {
        let (s, r) = (&self.scenario, &self.result);
        check_result("result", &r.episode)?;
        all_finite("scenario.start", s.start)?;
        all_finite("scenario.goal", s.goal)?;
        let collision = r.collision.as_ref();
        // Each finite where present; `None` where the field states what absent means.
        let fields = [
            ("scenario.start_time", Some(s.start_time)),
            ("result.straight_distance", Some(r.straight_distance)),
            ("result.path_ratio", Some(r.path_ratio).filter(|x| !x.is_nan())),
            ("result.time_to_goal", r.time_to_goal),
            ("result.share_under_0_2", Some(r.share_under_0_2)),
            ("result.share_under_0_5", Some(r.share_under_0_5)),
            ("result.mean_jerk", r.mean_jerk),
            ("result.collision.seen_for", collision.map(|c| c.seen_for)),
            ("result.collision.robot_speed", collision.map(|c| c.robot_speed)),
        ];
        for (field, value) in fields {
            finite_or_none(field, value)?;
        }
        finite_or_infinite("result.min_clearance", r.min_clearance)
    }
}

/// The records of every shard of one run, in the order one run over all the windows gives
/// them (scene, kind, window, method). Fails, naming the shard's file and the record, when
/// the outputs come from different runs, when a shard is missing or given twice, or when a
/// record is not finite where its type says so, of a scene, kind, window or method outside
/// its shard, or repeated (social-nav's [`check_shards`]).
pub fn merge(outputs: &[Sourced<ReplayShardOutput>]) -> Result<Vec<ReplayRecord>, String> {
    // Where a record's scene and kind are in the run's order.
    let at = |o: &ReplayShardOutput, file: &str, kind: ScenarioKind| {
        Some((
            o.files.iter().position(|f| f == file)?,
            o.kinds.iter().position(|&k| k == kind)?,
        ))
    };
    check_shards(
        outputs,
        |o| (&o.run, &o.files, &o.kinds, o.windows, &o.methods),
        |o| &o.records,
        |o, e| {
            at(o, &e.file, e.kind).is_some()
                && o.shard.range(o.windows).contains(&e.window)
                && o.methods.contains(&e.method)
        },
    )?;
    // Within a (scene, kind) the windows run in order, so shard by shard; the sort is stable
    // and keeps each shard's own (window, method) order.
    let mut keyed: Vec<_> = outputs
        .iter()
        .flat_map(|o| {
            o.output
                .records
                .iter()
                .map(|r| ((at(&o.output, &r.file, r.scenario.kind), o.output.shard.index), r))
        })
        .collect();
    keyed.sort_by_key(|(key, _)| *key);
    Ok(keyed.into_iter().map(|(_, r)| r.clone()).collect())
}
