//! Sweeps split across machines: each [`Shard`] runs a contiguous part of the scene seeds and
//! writes a [`ShardOutput`]; [`merge`] puts the outputs of every shard together into the
//! records one run over all the seeds gives, in the same order and bit for bit except the
//! timings (wall-clock measurements), so the summaries and files written from them are too.
//!
//! Shard files are TOML: unlike JSON it keeps infinite distances, and its floats read back
//! exactly.

use std::collections::HashMap;
use std::fmt;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::benchmark::{EpisodeRecord, RunPlan};
use crate::config::BenchmarkConfig;
use crate::scenario::Level;

/// Part `index` (0-based) of `count` parts of a run's scene seeds (`--shard INDEX/COUNT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// Which part, below `count`.
    pub index: u32,
    /// How many parts.
    pub count: u32,
}

impl Shard {
    /// A shard, checked: `index < count`.
    pub fn new(index: u32, count: u32) -> Result<Self, String> {
        if index >= count {
            return Err(format!("--shard {index}/{count}: the index must be below the count"));
        }
        Ok(Self { index, count })
    }

    /// This shard's part of `0..len`: contiguous, the first `len % count` parts one longer;
    /// empty when `len` is below the count. The parts of all shards cover `0..len` in order.
    pub fn range(&self, len: usize) -> std::ops::Range<usize> {
        let (count, index) = (self.count as usize, self.index as usize);
        let (base, extra) = (len / count, len % count);
        let start = index * base + index.min(extra);
        start..start + base + usize::from(index < extra)
    }

    /// This shard's part of `seeds` (see [`Shard::range`]).
    pub fn seeds<'a>(&self, seeds: &'a [u32]) -> &'a [u32] {
        &seeds[self.range(seeds.len())]
    }

    /// The part of `plan` this shard runs.
    pub fn plan(&self, plan: &RunPlan) -> RunPlan {
        RunPlan {
            seeds: self.seeds(&plan.seeds).to_vec(),
            ..plan.clone()
        }
    }

    /// The shard file's name: `shard-INDEX-of-COUNT.toml`.
    pub fn file_name(&self) -> String {
        format!("shard-{}-of-{}.toml", self.index, self.count)
    }
}

impl fmt::Display for Shard {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}/{}", self.index, self.count)
    }
}

impl FromStr for Shard {
    type Err = String;

    /// Parses `INDEX/COUNT`, e.g. `0/4`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("--shard {s}: expected INDEX/COUNT, e.g. 0/4");
        let (index, count) = s.split_once('/').ok_or_else(bad)?;
        Self::new(index.parse().map_err(|_| bad())?, count.parse().map_err(|_| bad())?)
    }
}

/// What a shard's run writes: the whole run it is part of (config and plan), which part, and
/// the records of its episodes.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ShardOutput {
    /// The benchmark config, as TOML ([`BenchmarkConfig::to_toml`]).
    pub config: String,
    /// The whole run's plan, every shard's seeds.
    pub plan: RunPlan,
    /// Which part this is.
    pub shard: Shard,
    /// This part's records, in the order of [`crate::benchmark::run_benchmark`].
    pub records: Vec<EpisodeRecord>,
}

impl ShardOutput {
    /// The output of running `shard` of `plan` with `config`, giving `records`.
    pub fn new(config: &BenchmarkConfig, plan: &RunPlan, shard: Shard, records: Vec<EpisodeRecord>) -> Self {
        Self {
            config: config.to_toml(),
            plan: plan.clone(),
            shard,
            records,
        }
    }
}

impl ShardFile for ShardOutput {
    fn shard(&self) -> Shard {
        self.shard
    }
}

/// A runner's shard output as a file: TOML (which reads every float back exactly), named
/// [`Shard::file_name`]. Every runner's shard writes one and its merge reads them.
pub trait ShardFile: Serialize + DeserializeOwned {
    /// Which part of its run this is.
    fn shard(&self) -> Shard;

    /// The shard file's text.
    fn to_toml(&self) -> String {
        toml::to_string(self).expect("shard outputs serialise")
    }

    /// Parses a shard file's text; `source` names it in errors.
    fn from_toml(text: &str, source: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| format!("{source}: not a shard file: {e}"))
    }

    /// Writes the shard file into `dir`, created if needed.
    fn write(&self, dir: &Path) -> std::io::Result<PathBuf> {
        mppi::files::create_dir(dir)?;
        let path = dir.join(self.shard().file_name());
        mppi::files::write_file(&path, self.to_toml())?;
        Ok(path)
    }

    /// Reads a shard file (at most [`MAX_SHARD_BYTES`]); an error names it.
    fn load(path: &Path) -> Result<Self, String> {
        let text = mppi::files::read_text(path, MAX_SHARD_BYTES).map_err(|e| e.to_string())?;
        Self::from_toml(&text, &path.display().to_string())
    }
}

/// Largest shard file read: 256 MiB (a shard of the 16,500-episode conservatism study is
/// tens of MB).
pub const MAX_SHARD_BYTES: u64 = 256 << 20;

/// Checks that `parts`, each a shard with what identifies its run (config, plan and the
/// like), are every shard of one run once: the same run and shard count throughout, no shard
/// missing or given twice.
pub fn check_parts<R: PartialEq>(parts: &[(Shard, R)]) -> Result<(), String> {
    let (first, run) = parts.first().ok_or("merge: no shard outputs")?;
    let count = first.count;
    let mut seen = vec![false; count as usize];
    for (shard, r) in parts {
        if r != run || shard.count != count {
            return Err(format!(
                "merge: shard {shard} is of another run than shard {first} (its options or shard count differ)"
            ));
        }
        let slot = seen
            .get_mut(shard.index as usize)
            .ok_or_else(|| format!("merge: shard {shard} is outside 0..{count}"))?;
        if std::mem::replace(slot, true) {
            return Err(format!("merge: shard {shard} is given twice"));
        }
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        return Err(format!("merge: shard {missing}/{count} is missing"));
    }
    Ok(())
}

/// The outputs of every shard of one run as that run's config, plan and records, in the order
/// one run over the whole plan gives them (level, seed, repeat, method). Fails, saying why,
/// when the outputs come from different runs (config, plan or shard count), when a shard is
/// missing or given twice, or when an episode is missing, repeated or outside the plan.
pub fn merge(outputs: &[ShardOutput]) -> Result<(BenchmarkConfig, RunPlan, Vec<EpisodeRecord>), String> {
    let parts: Vec<_> = outputs.iter().map(|o| (o.shard, (&o.config, &o.plan))).collect();
    check_parts(&parts)?;
    let first = &outputs[0];
    let config = BenchmarkConfig::from_toml(&first.config, "the shards' config").map_err(|e| e.to_string())?;
    let plan = first.plan.clone();
    let names: Vec<String> = config.methods.iter().map(|m| m.name.clone()).collect();
    let all = outputs.iter().flat_map(|o| &o.records);
    let records = in_plan_order(&plan, &names, all, |r| (r.level, r.seed, r.repeat, r.method.as_str()))?;
    Ok((config, plan, records))
}

/// `records` (each keyed by `key` as (level, seed, repeat, name)) in the order a run over
/// `plan` gives them: level, seed, repeat, then `names` (methods or variants) in order. Fails,
/// saying why, when an episode is missing, in more than one record or outside the plan.
pub fn in_plan_order<'a, R: Clone + 'a>(
    plan: &RunPlan,
    names: &[String],
    records: impl IntoIterator<Item = &'a R>,
    key: impl Fn(&R) -> (Level, u32, u32, &str),
) -> Result<Vec<R>, String> {
    type Key = (Level, u32, u32, String);
    let mut by_key: HashMap<Key, R> = HashMap::new();
    for r in records {
        let (level, seed, repeat, name) = key(r);
        if by_key
            .insert((level, seed, repeat, name.to_string()), r.clone())
            .is_some()
        {
            return Err(format!(
                "merge: episode {name} {level}:{seed}:{repeat} is in more than one record"
            ));
        }
    }
    let mut out = Vec::with_capacity(by_key.len());
    for &level in &plan.levels {
        for &seed in &plan.seeds {
            for repeat in 0..plan.noise_seeds {
                for name in names {
                    let r = by_key
                        .remove(&(level, seed, repeat, name.clone()))
                        .ok_or_else(|| format!("merge: episode {name} {level}:{seed}:{repeat} is missing"))?;
                    out.push(r);
                }
            }
        }
    }
    if let Some((level, seed, repeat, name)) = by_key.into_keys().next() {
        return Err(format!(
            "merge: episode {name} {level}:{seed}:{repeat} is not in the run's plan"
        ));
    }
    Ok(out)
}
