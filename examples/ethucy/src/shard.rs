//! Replay runs split across machines: each [`Shard`] (social-nav's) runs a contiguous range
//! of the replay windows of every scene and kind and writes a [`ReplayShardOutput`];
//! [`merge`] puts the outputs of every shard of one run together into the records one run
//! over all the windows gives, in the same order and bit for bit except the timings. The
//! shard files are TOML, written and read by social-nav's [`social_nav::shard`] helpers ([`social_nav::shard::ShardFile`]).

use serde::{Deserialize, Serialize};
use social_nav::shard::{Shard, ShardFile, check_parts};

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

/// The records of every shard of one run, in the order one run over all the windows gives
/// them (scene, kind, window, method). Fails, saying why, when the outputs come from
/// different runs, when a shard is missing or given twice, or when a record is of a scene,
/// kind or window outside its shard.
pub fn merge(outputs: &[ReplayShardOutput]) -> Result<Vec<ReplayRecord>, String> {
    let parts: Vec<_> = outputs
        .iter()
        .map(|o| (o.shard, (&o.run, &o.files, &o.kinds, o.windows)))
        .collect();
    check_parts(&parts)?;
    let mut keyed = Vec::new();
    for o in outputs {
        let range = o.shard.range(o.windows);
        for r in &o.records {
            let file = o.files.iter().position(|f| *f == r.file);
            let kind = o.kinds.iter().position(|&k| k == r.scenario.kind);
            let (Some(file), Some(kind), true) = (file, kind, range.contains(&r.scenario.window)) else {
                return Err(format!(
                    "merge: shard {}: episode {} {} {}:{} is outside the shard",
                    o.shard,
                    r.method,
                    r.file,
                    r.scenario.kind.as_str(),
                    r.scenario.window
                ));
            };
            keyed.push(((file, kind, o.shard.index), r));
        }
    }
    // Within a (scene, kind) the windows run in order, so shard by shard; the sort is stable
    // and keeps each shard's own (window, method) order.
    keyed.sort_by_key(|(key, _)| *key);
    Ok(keyed.into_iter().map(|(_, r)| r.clone()).collect())
}
