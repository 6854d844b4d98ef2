//! Sweeps split across machines: each [`Shard`] runs a contiguous part of the scene seeds and
//! writes a [`ShardOutput`]; [`merge`] puts the outputs of every shard together into the
//! records one run over all the seeds gives, in the same order and bit for bit except the
//! timings (wall-clock measurements), so the summaries and files written from them are too.
//!
//! Shard files are TOML: unlike JSON it keeps infinite distances, and its floats read back
//! exactly.
//!
//! A merge trusts no shard: every merge checks its shards with [`check_shards`] (they are
//! every shard of one run once, and each record is finite where its type says so, in the
//! part of the run its shard ran, and the only record of its episode), and an error names
//! the shard's file and the record.

use std::collections::HashMap;
use std::fmt;
use std::hash::Hash;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::benchmark::{EpisodeRecord, RunPlan};
use crate::config::BenchmarkConfig;
use crate::driver::EpisodeResult;
use crate::merge::Merge;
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

    /// The part of `plan` that a run with `--shard shard` runs: all of it without one.
    pub fn part(shard: Option<Shard>, plan: &RunPlan) -> RunPlan {
        shard.map_or_else(|| plan.clone(), |s| s.plan(plan))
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

impl Merge for ShardOutput {
    type Merged = (BenchmarkConfig, RunPlan, Vec<EpisodeRecord>);

    fn merge(outputs: &[Sourced<Self>]) -> Result<Self::Merged, String> {
        merge(outputs)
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

    /// Reads a shard file (at most [`MAX_SHARD_BYTES`]) as its output with its path; an error
    /// names it.
    fn load(path: &Path) -> Result<Sourced<Self>, String> {
        let text = mppi::files::read_text(path, MAX_SHARD_BYTES).map_err(|e| e.to_string())?;
        let source = path.display().to_string();
        Ok(Sourced::new(&source, Self::from_toml(&text, &source)?))
    }
}

/// Largest shard file read: 256 MiB (a shard of the 16,500-episode conservatism study is
/// tens of MB).
pub const MAX_SHARD_BYTES: u64 = 256 << 20;

/// A shard output and where it came from (its file's path, or `shards[2]` for a text): what
/// every merge error names.
#[derive(Debug, Clone, PartialEq)]
pub struct Sourced<T> {
    /// The file, or what stands for it.
    pub source: String,
    /// Its contents.
    pub output: T,
}

impl<T> Sourced<T> {
    /// `output`, read from `source`.
    pub fn new(source: impl Into<String>, output: T) -> Self {
        Self {
            source: source.into(),
            output,
        }
    }
}

impl<T: ShardFile> Sourced<T> {
    /// `output`, named by its shard's file name ([`Shard::file_name`], as
    /// [`ShardFile::write`] writes it).
    pub fn by_file_name(output: T) -> Self {
        Self::new(output.shard().file_name(), output)
    }
}

impl<T: ShardFile> fmt::Display for Sourced<T> {
    /// `SOURCE (shard INDEX/COUNT)`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} (shard {})", self.source, self.output.shard())
    }
}

/// A record of a shard file as a merge checks it: which episode of the run it is, and its
/// values.
pub trait ShardRecord {
    /// What makes the record one episode of its run (no two records of a run share it),
    /// printed as errors name it, e.g. `vanilla easy:3:0`.
    type Episode: Eq + Hash + fmt::Display;

    /// Its episode.
    fn episode(&self) -> Self::Episode;

    /// Every value is finite, except where the field states what a non-finite value or an
    /// absent one means; the error names the first field that is not (`result.path_length =
    /// NaN: must be finite`).
    fn check_values(&self) -> Result<(), String>;
}

/// Checks that `outputs` are every shard of one run once (see [`check_parts`]; `run` gives
/// what identifies a shard's run), and every record of each (`records`): its values
/// ([`ShardRecord::check_values`]), that its episode is in the part of the run its shard ran
/// (`in_part`), and that no other record of any shard is of its episode. An error names the
/// shard's source and the record.
pub fn check_shards<'a, T: ShardFile, I: PartialEq, R: ShardRecord + 'a>(
    outputs: &'a [Sourced<T>],
    run: impl Fn(&'a T) -> I,
    records: impl Fn(&'a T) -> &'a [R],
    in_part: impl Fn(&T, &R::Episode) -> bool,
) -> Result<(), String> {
    check_parts(outputs, run)?;
    let mut seen: HashMap<R::Episode, &str> = HashMap::new();
    for o in outputs {
        for r in records(&o.output) {
            let episode = r.episode();
            let bad = |why: String| format!("merge: {o}: episode {episode}: {why}");
            r.check_values().map_err(bad)?;
            if !in_part(&o.output, &episode) {
                return Err(bad("not in the part of the run this shard ran".into()));
            }
            if let Some(first) = seen.get(&episode) {
                return Err(bad(format!("in more than one record (also in {first})")));
            }
            seen.insert(episode, &o.source);
        }
    }
    Ok(())
}

/// Checks that `outputs`, each a shard with what identifies its run (`run`: config, plan and
/// the like), are every shard of one run once: the same run and shard count throughout, no
/// shard missing or given twice. An error names the shard's source.
pub fn check_parts<'a, T: ShardFile, I: PartialEq>(
    outputs: &'a [Sourced<T>],
    run: impl Fn(&'a T) -> I,
) -> Result<(), String> {
    let first = outputs.first().ok_or("merge: no shard outputs")?;
    let (id, count) = (run(&first.output), first.output.shard().count);
    let mut seen: Vec<Option<&str>> = vec![None; count as usize];
    for o in outputs {
        let shard = o.output.shard();
        if run(&o.output) != id || shard.count != count {
            return Err(format!(
                "merge: {o} is of another run than {first} (its options or shard count differ)"
            ));
        }
        let slot = seen
            .get_mut(shard.index as usize)
            .ok_or_else(|| format!("merge: {o}: shard {shard} is outside 0..{count}"))?;
        if let Some(other) = slot.replace(&o.source) {
            return Err(format!("merge: {o}: shard {shard} is given twice (also {other})"));
        }
    }
    if let Some(missing) = seen.iter().position(Option::is_none) {
        return Err(format!("merge: shard {missing}/{count} is missing"));
    }
    Ok(())
}

/// `value` of `field` is finite; else an error naming both.
pub fn finite(field: &str, value: f64) -> Result<(), String> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(format!("{field} = {value}: must be finite"))
    }
}

/// Every value of `values` is finite; `field[i]` names the first that is not.
pub fn all_finite(field: &str, values: impl IntoIterator<Item = f64>) -> Result<(), String> {
    values
        .into_iter()
        .enumerate()
        .try_for_each(|(i, v)| finite(&format!("{field}[{i}]"), v))
}

/// `value` of `field` is finite or absent (what `None` means is the field's to state).
pub fn finite_or_none(field: &str, value: Option<f64>) -> Result<(), String> {
    value.map_or(Ok(()), |v| finite(field, v))
}

/// `value` of `field` is finite, or +infinity: none at all (a distance to pedestrians when
/// none was ever present).
pub fn finite_or_infinite(field: &str, value: f64) -> Result<(), String> {
    if value == f64::INFINITY {
        Ok(())
    } else {
        finite(field, value)
    }
}

/// The values of a social-nav episode's result (`at`: its field, e.g. `result`): every one
/// finite, except `min_distance` (+infinity: no pedestrian ever present) and the fair metrics'
/// `min_clearance` (absent: the same).
pub fn check_result(at: &str, r: &EpisodeResult) -> Result<(), String> {
    let field = |name: &str| format!("{at}.{name}");
    finite(&field("path_length"), r.path_length)?;
    finite_or_infinite(&field("min_distance"), r.min_distance)?;
    all_finite(&field("step_ms"), r.step_ms.iter().copied())?;
    finite(&field("yaw_rate_change"), r.yaw_rate_change)?;
    finite(&field("weight_scale_mean"), r.weight_scale_mean)?;
    let m = &r.metrics;
    finite_or_none(&field("metrics.min_clearance"), m.min_clearance)?;
    finite(&field("metrics.clearance_under_0_2"), m.clearance_under_0_2)?;
    finite(&field("metrics.clearance_under_0_65"), m.clearance_under_0_65)?;
    finite(&field("metrics.freezing"), m.freezing)?;
    if let Some(c) = &m.contact {
        let contact = |name: &str| field(&format!("metrics.contact.{name}"));
        finite(&contact("time"), c.time)?;
        finite(&contact("seen_for"), c.seen_for)?;
        finite(&contact("robot_speed"), c.robot_speed)?;
        all_finite(&contact("robot_velocity"), c.robot_velocity)?;
        all_finite(&contact("pedestrian_velocity"), c.pedestrian_velocity)?;
        all_finite(&contact("offset"), c.offset)?;
    }
    Ok(())
}

/// An episode of a run over a [`RunPlan`], printed `NAME LEVEL:SEED:REPEAT`.
#[derive(Debug, Clone, PartialEq, Eq, Hash)]
pub struct PlanEpisode {
    /// The method's (or variant's) name.
    pub name: String,
    /// Scene level.
    pub level: Level,
    /// Scene seed.
    pub seed: u32,
    /// Repeat index.
    pub repeat: u32,
}

impl PlanEpisode {
    /// `name`'s episode on `level:seed:repeat`.
    pub fn new(name: &str, level: Level, seed: u32, repeat: u32) -> Self {
        Self {
            name: name.into(),
            level,
            seed,
            repeat,
        }
    }
}

impl fmt::Display for PlanEpisode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} {}:{}:{}", self.name, self.level, self.seed, self.repeat)
    }
}

/// Whether `episode` is in `shard`'s part of `plan`, its name one of `names`.
pub fn in_plan_part(plan: &RunPlan, shard: Shard, names: &[String], episode: &PlanEpisode) -> bool {
    plan.levels.contains(&episode.level)
        && shard.seeds(&plan.seeds).contains(&episode.seed)
        && episode.repeat < plan.noise_seeds
        && names.contains(&episode.name)
}

/// `records`, checked by [`check_shards`] with [`in_plan_part`] (none outside `plan`, none
/// twice), in the order a run over `plan` gives them: level, seed, repeat, then `names`
/// (methods or variants) in order. Fails, saying which, when an episode is missing.
pub fn in_plan_order<'a, R: ShardRecord<Episode = PlanEpisode> + Clone + 'a>(
    plan: &RunPlan,
    names: &[String],
    records: impl IntoIterator<Item = &'a R>,
) -> Result<Vec<R>, String> {
    let mut by_episode: HashMap<PlanEpisode, &R> = records.into_iter().map(|r| (r.episode(), r)).collect();
    let mut out = Vec::with_capacity(by_episode.len());
    for &level in &plan.levels {
        for &seed in &plan.seeds {
            for repeat in 0..plan.noise_seeds {
                for name in names {
                    let episode = PlanEpisode::new(name, level, seed, repeat);
                    let r = by_episode
                        .remove(&episode)
                        .ok_or_else(|| format!("merge: episode {episode} is missing"))?;
                    out.push(r.clone());
                }
            }
        }
    }
    Ok(out)
}

impl ShardRecord for EpisodeRecord {
    type Episode = PlanEpisode;

    fn episode(&self) -> PlanEpisode {
        PlanEpisode::new(&self.method, self.level, self.seed, self.repeat)
    }

    fn check_values(&self) -> Result<(), String> {
        check_result("result", &self.result)
    }
}

/// The outputs of every shard of one run as that run's config, plan and records, in the order
/// one run over the whole plan gives them (level, seed, repeat, method). Fails, naming the
/// shard's file and the record, when the outputs come from different runs (config, plan or
/// shard count), when a shard is missing or given twice, or when a record is not finite
/// where its type says so ([`ShardRecord::check_values`]), outside its shard's part of the
/// plan, repeated or missing.
pub fn merge(outputs: &[Sourced<ShardOutput>]) -> Result<(BenchmarkConfig, RunPlan, Vec<EpisodeRecord>), String> {
    let config = outputs
        .first()
        .map(|o| BenchmarkConfig::from_toml(&o.output.config, "the shards' config").map_err(|e| e.to_string()))
        .transpose()?;
    let names: Vec<String> = config.iter().flat_map(|c| &c.methods).map(|m| m.name.clone()).collect();
    check_shards(
        outputs,
        |o| (&o.config, &o.plan),
        |o| &o.records,
        |o, episode| in_plan_part(&o.plan, o.shard, &names, episode),
    )?;
    let (config, plan) = (
        config.expect("check_shards refuses no shards"),
        outputs[0].output.plan.clone(),
    );
    let records = in_plan_order(&plan, &names, outputs.iter().flat_map(|o| &o.output.records))?;
    Ok((config, plan, records))
}
