//! The conservatism study: one preset per table row (a folder of benchmark TOMLs, one method
//! each), every row run on the same scenes under each perception mode, one table per mode.
//!
//! A preset's `[perception]` section, if any, names the predictor its row uses when the
//! pedestrians are observed (the intent-aware row fits circles); the modes set the rest: the
//! oracle ignores it, the noisy modes set the observation noise and default to constant
//! velocity over the perception history.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use mppi::ConfigError;
use mppi_predictors::ConstantVelocity;
use serde::{Deserialize, Serialize};

use crate::backend::Backends;
use crate::benchmark::{EpisodeRecord, Hooks, RunPlan, Summary, run_benchmark, summarize};
use crate::config::BenchmarkConfig;
use crate::crowd::PedestrianMode;
use crate::driver::EpisodeError;
use crate::driver::metrics::FairStats;
use crate::merge::Merge;
use crate::shard::{Shard, ShardFile, ShardOutput, Sourced, check_parts};

/// How the planner sees the pedestrians in one table.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[serde(tag = "mode", rename_all = "snake_case")]
pub enum PerceptionMode {
    /// Exact predictions (the paper).
    Oracle,
    /// Observed positions with Gaussian noise of standard deviation `sigma` (m), predicted
    /// by the preset's predictor (default: constant velocity).
    Observed {
        /// Noise standard deviation per coordinate (m).
        sigma: f64,
    },
}

impl PerceptionMode {
    /// The study's three modes: the oracle, then constant velocity with 0.05 m and 0.1 m noise.
    pub const STUDY: [PerceptionMode; 3] = [
        PerceptionMode::Oracle,
        PerceptionMode::Observed { sigma: 0.05 },
        PerceptionMode::Observed { sigma: 0.1 },
    ];

    /// Short label for file names and headings (`oracle`, `cv-0.05`).
    pub fn label(self) -> String {
        match self {
            PerceptionMode::Oracle => "oracle".into(),
            PerceptionMode::Observed { sigma } => format!("cv-{sigma}"),
        }
    }

    /// Sets `config`'s perception for this mode.
    pub fn apply(self, config: &mut BenchmarkConfig) {
        let p = &mut config.perception;
        match self {
            PerceptionMode::Oracle => {
                p.predictor = None;
                p.observation_noise = 0.0;
            }
            PerceptionMode::Observed { sigma } => {
                p.observation_noise = sigma;
                if p.predictor.is_none() {
                    p.predictor = Some(Box::new(ConstantVelocity { window: p.history }));
                }
            }
        }
    }
}

impl std::fmt::Display for PerceptionMode {
    /// Its [`PerceptionMode::label`], which [`str::parse`] reads back.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.label())
    }
}

impl std::str::FromStr for PerceptionMode {
    type Err = String;

    /// Parses a [`PerceptionMode::label`]: `oracle` or `cv-SIGMA` (SIGMA in metres, >= 0).
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        if s == "oracle" {
            return Ok(PerceptionMode::Oracle);
        }
        s.strip_prefix("cv-")
            .and_then(|x| x.parse::<f64>().ok())
            .filter(|x| x.is_finite() && *x >= 0.0)
            .map(|sigma| PerceptionMode::Observed { sigma })
            .ok_or_else(|| format!("unknown perception mode `{s}`: expected `oracle` or `cv-SIGMA` (e.g. cv-0.05)"))
    }
}

/// The presets of the two rows `compare` names (the published one, then the variant) among
/// `presets`; checked before a run, so a misspelt name costs no episodes.
pub fn compared_presets<'a>(
    compare: &[String],
    presets: &'a [(PathBuf, BenchmarkConfig)],
) -> Result<[(&'a str, &'a Path); 2], String> {
    let [published, variant] = compare else {
        return Err(format!(
            "--compare needs exactly two method names, got {}",
            compare.len()
        ));
    };
    mppi_harness::lists::reject_duplicates("--compare", compare)?;
    let find = |name: &str| {
        presets
            .iter()
            .find(|(_, c)| c.methods[0].name == name)
            .map(|(path, c)| (c.methods[0].name.as_str(), path.as_path()))
            .ok_or_else(|| format!("--compare: no preset of the run has a method named `{name}`"))
    };
    Ok([find(published)?, find(variant)?])
}

/// The presets of `dir` (every `*.toml`, in file-name order), each with exactly one method
/// whose name is unique across the folder.
pub fn load_presets(dir: &Path) -> Result<Vec<(PathBuf, BenchmarkConfig)>, ConfigError> {
    let read = std::fs::read_dir(dir).map_err(|e| ConfigError::Parse {
        source_name: dir.display().to_string(),
        message: e.to_string(),
    })?;
    let mut paths: Vec<PathBuf> = read
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x == "toml"))
        .collect();
    paths.sort();
    let mut out: Vec<(PathBuf, BenchmarkConfig)> = Vec::new();
    for path in paths {
        let config = BenchmarkConfig::load(&path)?;
        let name = path.display().to_string();
        if config.methods.len() != 1 {
            return Err(ConfigError::Parse {
                source_name: name,
                message: format!("a preset has one method, this one has {}", config.methods.len()),
            });
        }
        let method = &config.methods[0].name;
        if out.iter().any(|(_, c)| &c.methods[0].name == method) {
            return Err(ConfigError::Parse {
                source_name: name,
                message: format!("method name `{method}` is already used by another preset"),
            });
        }
        out.push((path, config));
    }
    if out.is_empty() {
        return Err(ConfigError::Parse {
            source_name: dir.display().to_string(),
            message: "no *.toml presets in this folder".into(),
        });
    }
    Ok(out)
}

/// Keeps the presets whose method `rows` names (all when `rows` is empty); a name no preset
/// of `dir` has, or a name given twice, is an error.
pub fn select_rows(presets: &mut Vec<(PathBuf, BenchmarkConfig)>, rows: &[String], dir: &Path) -> Result<(), String> {
    mppi_harness::lists::reject_duplicates("--rows", rows)?;
    if rows.is_empty() {
        return Ok(());
    }
    if let Some(missing) = rows
        .iter()
        .find(|r| !presets.iter().any(|(_, c)| &c.methods[0].name == *r))
    {
        return Err(format!(
            "--rows: no preset in {} has a method named `{missing}`",
            dir.display()
        ));
    }
    presets.retain(|(_, c)| rows.contains(&c.methods[0].name));
    Ok(())
}

/// One row of a study table: a preset's summary on one level under one mode.
#[derive(Debug, Clone, Serialize)]
pub struct AblationRow {
    /// Perception mode.
    pub perception: PerceptionMode,
    /// The preset's file.
    pub preset: String,
    /// Mean over episodes of the mean adaptive weight scale (1 with fixed weights).
    pub weight_scale_mean: f64,
    /// The summary (method, level, rates with intervals, path, distances, timings).
    #[serde(flatten)]
    pub summary: Summary,
}

impl AblationRow {
    /// The row of `summary`, with the weight scale averaged over its `records`.
    pub fn new(perception: PerceptionMode, preset: String, summary: Summary, records: &[EpisodeRecord]) -> Self {
        let mine: Vec<f64> = records
            .iter()
            .filter(|r| r.method == summary.method && r.level == summary.level)
            .map(|r| r.result.weight_scale_mean)
            .collect();
        Self {
            perception,
            preset,
            weight_scale_mean: crate::stats::mean(&mine),
            summary,
        }
    }
}

/// One (mode, preset) of a study: the preset's config under the mode and its episodes.
#[derive(Debug)]
pub struct StudyPart {
    /// Perception mode.
    pub mode: PerceptionMode,
    /// The preset's file.
    pub preset: PathBuf,
    /// The preset's config with the mode applied.
    pub config: BenchmarkConfig,
    /// Its episodes, in the order of [`run_benchmark`].
    pub records: Vec<EpisodeRecord>,
}

impl StudyPart {
    /// The table rows of this part: one per level of `plan`.
    pub fn rows(&self, plan: &RunPlan) -> Vec<AblationRow> {
        summarize(&self.config, plan, &self.records)
            .into_iter()
            .map(|s| AblationRow::new(self.mode, self.preset.display().to_string(), s, &self.records))
            .collect()
    }
}

/// `preset`'s config with `mode` applied, and `pedestrians` for every config if given.
pub fn study_config(
    preset: &Path,
    mode: PerceptionMode,
    pedestrians: Option<PedestrianMode>,
) -> Result<BenchmarkConfig, ConfigError> {
    let mut config = BenchmarkConfig::load(preset)?;
    mode.apply(&mut config);
    if let Some(p) = pedestrians {
        config.crowd.mode = p;
    }
    Ok(config)
}

/// Runs every preset (by path) under every mode on `plan`, on `threads` threads (0: one per
/// core), with `hooks` between episodes; the parts in (mode, preset) order.
pub fn run_study(
    presets: &[PathBuf],
    modes: &[PerceptionMode],
    pedestrians: Option<PedestrianMode>,
    plan: &RunPlan,
    backends: &Backends,
    threads: usize,
    hooks: Hooks<'_>,
) -> Result<Vec<StudyPart>, EpisodeError> {
    let mut parts = Vec::new();
    for &mode in modes {
        for preset in presets {
            let config = study_config(preset, mode, pedestrians)?;
            let records = run_benchmark(&config, plan, backends, threads, hooks)?;
            parts.push(StudyPart {
                mode,
                preset: preset.clone(),
                config,
                records,
            });
        }
    }
    Ok(parts)
}

/// What a shard of a study writes: one social-nav shard output per (mode, preset), in that
/// order, each with the config as the mode set it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct AblationShardOutput {
    /// The modes' labels ([`PerceptionMode::label`]), in run order.
    pub modes: Vec<String>,
    /// The presets' files, in run order.
    pub presets: Vec<PathBuf>,
    /// Which part this is.
    pub shard: Shard,
    /// One output per (mode, preset).
    pub parts: Vec<ShardOutput>,
}

impl AblationShardOutput {
    /// The output of running `shard` of `whole` (the whole run's plan), giving `parts`.
    pub fn new(whole: &RunPlan, shard: Shard, parts: Vec<StudyPart>) -> Self {
        let mut modes: Vec<String> = parts.iter().map(|p| p.mode.label()).collect();
        modes.dedup();
        let presets = parts
            .iter()
            .take(parts.len() / modes.len().max(1))
            .map(|p| p.preset.clone());
        Self {
            presets: presets.collect(),
            modes,
            shard,
            parts: parts
                .into_iter()
                .map(|p| ShardOutput::new(&p.config, whole, shard, p.records))
                .collect(),
        }
    }
}

impl ShardFile for AblationShardOutput {
    fn shard(&self) -> Shard {
        self.shard
    }
}

impl Merge for AblationShardOutput {
    type Merged = (RunPlan, Vec<StudyPart>);

    fn merge(outputs: &[Sourced<Self>]) -> Result<Self::Merged, String> {
        merge(outputs)
    }
}

/// The outputs of every shard of one study as that study's plan and parts, each part's
/// episodes in the order one run gives them. Fails, naming the shard's file (and the part and
/// record), when the outputs come from different studies or runs, when a shard is missing or
/// given twice, or when a part's records fail [`crate::shard::merge`]'s checks (a value not
/// finite where its type says so, an episode outside the plan, repeated or missing).
pub fn merge(outputs: &[Sourced<AblationShardOutput>]) -> Result<(RunPlan, Vec<StudyPart>), String> {
    check_parts(outputs, |o| (&o.modes, &o.presets, o.parts.len()))?;
    let first = &outputs[0].output;
    if first.parts.len() != first.modes.len() * first.presets.len() {
        return Err(format!(
            "merge: {} has {} parts for its modes and presets",
            outputs[0],
            first.parts.len()
        ));
    }
    let mut plan = None;
    let mut parts = Vec::new();
    for (i, (label, preset)) in first
        .modes
        .iter()
        .flat_map(|m| first.presets.iter().map(move |p| (m, p)))
        .enumerate()
    {
        let mine: Vec<Sourced<ShardOutput>> = outputs
            .iter()
            .map(|o| {
                Sourced::new(
                    format!("{}: part {label} {}", o.source, preset.display()),
                    o.output.parts[i].clone(),
                )
            })
            .collect();
        let (config, whole, records) = crate::shard::merge(&mine)?;
        plan = Some(whole);
        parts.push(StudyPart {
            mode: label.parse()?,
            preset: preset.clone(),
            config,
            records,
        });
    }
    Ok((plan.ok_or("merge: the shards hold no modes or presets")?, parts))
}

/// The rows of one mode as a markdown table, grouped by level.
pub fn markdown(rows: &[AblationRow]) -> String {
    let mut s = format!(
        "| row | level | success % | collision % | timeout % | path (successes), m | min dist mean / min, m | weight scale | ms/step | {} |\n|---|---|---|---|---|---|---|---|---|{}|\n",
        FairStats::HEADER,
        FairStats::SEPARATOR
    );
    let mut sorted: Vec<&AblationRow> = rows.iter().collect();
    sorted.sort_by_key(|r| crate::scenario::Level::ALL.iter().position(|&l| l == r.summary.level));
    for r in sorted {
        let x = &r.summary;
        let [success, collision, timeout] = x.stats.rate_cells();
        writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} | {:.2} / {:.2} | {:.2} | {:.3} | {} |",
            x.method,
            x.level,
            success,
            collision,
            timeout,
            x.stats
                .path_length_success_mean
                .map_or("-".into(), |v| format!("{v:.2}")),
            x.stats.min_distance_mean,
            x.stats.min_distance_min,
            r.weight_scale_mean,
            x.stats.ms_per_step_mean,
            x.stats.fair.cells(),
        )
        .expect("writing to a String");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir() -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/social-nav/configs/ablation")
    }

    #[test]
    fn shipped_presets_load_with_unique_single_methods() {
        let presets = load_presets(&dir()).unwrap();
        assert!(presets.len() >= 8, "{}", presets.len());
        for (path, c) in &presets {
            assert_eq!(c.mppi.samples, 512, "{}", path.display());
            assert_eq!(c.mppi.horizon, 40, "{}", path.display());
            assert_eq!(c.episode, crate::config::EpisodeConfig::paper(), "{}", path.display());
        }
    }

    #[test]
    fn modes_set_the_perception() {
        let mut c = BenchmarkConfig::paper();
        PerceptionMode::Observed { sigma: 0.1 }.apply(&mut c);
        assert_eq!(c.perception.observation_noise, 0.1);
        assert!(!c.perception.is_oracle());
        PerceptionMode::Oracle.apply(&mut c);
        assert!(c.perception.is_oracle() && c.perception.observation_noise == 0.0);
        assert_eq!(PerceptionMode::Observed { sigma: 0.05 }.label(), "cv-0.05");
        for m in PerceptionMode::STUDY {
            assert_eq!(m.label().parse::<PerceptionMode>(), Ok(m));
        }
        let err = "cv-x".parse::<PerceptionMode>().unwrap_err();
        assert!(err.contains("cv-x"), "{err}");
        assert!("cv--1".parse::<PerceptionMode>().is_err());
    }

    #[test]
    fn a_folder_without_presets_or_with_two_methods_is_an_error() {
        let tmp = std::env::temp_dir().join(format!("ablation-test-{}", std::process::id()));
        std::fs::create_dir_all(&tmp).unwrap();
        assert!(load_presets(&tmp).unwrap_err().to_string().contains("no *.toml"));
        std::fs::write(tmp.join("two.toml"), BenchmarkConfig::paper().to_toml()).unwrap();
        let err = load_presets(&tmp).unwrap_err().to_string();
        assert!(err.contains("two.toml") && err.contains("one method"), "{err}");
        std::fs::remove_dir_all(&tmp).unwrap();
    }
}
