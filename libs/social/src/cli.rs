//! Command-line options shared by the binaries that run the paper's scenes (`social-nav`,
//! `ablation`, `safety-filter`, and `ethucy`'s recordings): which config, scenes, noise seeds
//! and threads, the episodes to record and how (and the `--record` loop every runner shares),
//! and the figures' scene.
//!
//! The options are serde structs too: Python's runners read their keyword arguments into the
//! same struct (a missing one takes its [`Default`], the command line's default).

use std::error::Error;
use std::num::NonZeroUsize;
use std::path::{Path, PathBuf};
use std::str::FromStr;

use clap::Args;
use mppi_harness::lists::reject_duplicates;
use serde::{Deserialize, Serialize};

use crate::backend::BackendKind;
use crate::benchmark::{RunPlan, noise_seed};
use crate::config::BenchmarkConfig;
use crate::crowd::PedestrianMode;
use crate::driver::Outcome;
use crate::driver::record::EpisodeRecording;
use crate::episode::{Episode, Recording};
use crate::scenario::{Level, Scene, generate};
use crate::shard::Shard;
use crate::viewer::write_recording;

/// The benchmark config and the episodes to run.
#[derive(Debug, Clone, PartialEq, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct RunArgs {
    /// Benchmark config (TOML); default: the paper preset (examples/social-nav/configs/paper.toml).
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Number of scene seeds per level, starting at --first-seed.
    #[arg(long, default_value_t = 100)]
    pub seeds: u32,
    /// First scene seed.
    #[arg(long, default_value_t = 0)]
    pub first_seed: u32,
    /// Levels to run, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "easy,medium,hard")]
    pub levels: Vec<Level>,
    /// Planner noise seeds per scene, 1 to 1000 (noise seed 1000 * seed + repeat); rates get
    /// 95 % intervals over them when >= 2.
    #[arg(long, default_value_t = 1)]
    pub noise_seeds: u32,
    /// Threads, pedestrians and shard.
    #[command(flatten)]
    #[serde(flatten)]
    pub sweep: SweepArgs,
    /// Backend of the rollouts: `cpu`, or `wgpu` (a build with `--features wgpu`).
    #[arg(long, value_enum, default_value_t = BackendKind::Cpu)]
    pub backend: BackendKind,
}

impl Default for RunArgs {
    /// The command line's defaults.
    fn default() -> Self {
        Self {
            config: None,
            seeds: 100,
            first_seed: 0,
            levels: Level::ALL.to_vec(),
            noise_seeds: 1,
            sweep: SweepArgs::default(),
            backend: BackendKind::Cpu,
        }
    }
}

/// How a sweep of episodes runs: its worker threads, its pedestrians and which part of it (the
/// paper's scenes and the recordings' replay alike).
#[derive(Debug, Clone, Default, PartialEq, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct SweepArgs {
    /// Worker threads for episodes (0: one per core).
    #[arg(long, default_value_t = 0)]
    pub threads: usize,
    /// Pedestrians `scripted` (as scripted or recorded: the paper) or `reactive` (ORCA around
    /// the robot and each other, heading for their scripted or recorded positions; the paper's
    /// scenes need a `[perception]` predictor for it); default: each config's `[crowd] mode`.
    #[arg(long, value_enum)]
    pub pedestrians: Option<PedestrianMode>,
    /// Run only part INDEX (from 0) of COUNT contiguous parts of the run (the scene seeds, or
    /// the replay's windows of every scene and kind), e.g. `0/4`, and write its episodes to
    /// `shard-INDEX-of-COUNT.toml` in --out for the binary's `merge` (no other files, figures
    /// or recordings).
    #[arg(long, value_name = "INDEX/COUNT")]
    #[serde(with = "mppi_harness::text::option")]
    pub shard: Option<Shard>,
}

impl RunArgs {
    /// The config file's contents, or the paper preset, with the `--pedestrians` mode.
    pub fn benchmark_config(&self) -> Result<BenchmarkConfig, mppi::ConfigError> {
        let mut config = self
            .config
            .as_deref()
            .map_or_else(|| Ok(BenchmarkConfig::paper()), BenchmarkConfig::load)?;
        self.apply_pedestrians(&mut config);
        Ok(config)
    }

    /// Sets `config`'s pedestrian mode to `--pedestrians`, if given.
    pub fn apply_pedestrians(&self, config: &mut BenchmarkConfig) {
        if let Some(mode) = self.sweep.pedestrians {
            config.crowd.mode = mode;
        }
    }

    /// The scene seeds, in order; fails when the last would pass `u32::MAX`.
    pub fn seed_range(&self) -> Result<std::ops::Range<u32>, String> {
        let end = self.first_seed.checked_add(self.seeds).ok_or_else(|| {
            format!(
                "--first-seed {} + --seeds {} passes the largest seed, {}",
                self.first_seed,
                self.seeds,
                u32::MAX
            )
        })?;
        Ok(self.first_seed..end)
    }

    /// The figures' scene seed (`--figure-seed`): `chosen`, else the first seed of the run
    /// where the method `worse` ends as `expected` and `better` succeeds (`outcome(method,
    /// seed)` of repeat 0), else the run's first seed.
    pub fn figure_seed(
        &self,
        chosen: Option<u32>,
        (worse, expected): (&str, Outcome),
        better: &str,
        outcome: impl Fn(&str, u32) -> Option<Outcome>,
    ) -> Result<u32, String> {
        let mut seeds = self.seed_range()?;
        Ok(chosen.unwrap_or_else(|| {
            seeds
                .find(|&s| outcome(worse, s) == Some(expected) && outcome(better, s) == Some(Outcome::Success))
                .unwrap_or(self.first_seed)
        }))
    }

    /// The episodes to run: at least one seed, 1 to [`MAX_NOISE_SEEDS`] noise seeds (more would
    /// repeat the next scene's: the noise seed is `1000 * seed + repeat`), distinct levels.
    pub fn plan(&self) -> Result<RunPlan, String> {
        if self.seeds == 0 || self.noise_seeds == 0 {
            return Err("--seeds and --noise-seeds must be at least 1".into());
        }
        if self.noise_seeds > MAX_NOISE_SEEDS {
            return Err(format!(
                "--noise-seeds {} is above {MAX_NOISE_SEEDS}: noise seed 1000 * seed + repeat would repeat the next scene's",
                self.noise_seeds
            ));
        }
        reject_duplicates("--levels", &self.levels)?;
        Ok(RunPlan {
            levels: self.levels.clone(),
            seeds: self.seed_range()?.collect(),
            noise_seeds: self.noise_seeds,
        })
    }
}

/// Most noise seeds per scene: the noise seed `1000 * seed + repeat` is unique below it.
pub const MAX_NOISE_SEEDS: u32 = 1000;

/// How a runner's `--record` files are written: the rollouts kept and the viewer pages.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Args)]
pub struct RecordArgs {
    /// Stride of the rollouts kept in --record's files (at least 1: every rollout).
    #[arg(long, default_value = "16", requires = "record")]
    pub record_stride: NonZeroUsize,
    /// Also write each --record file as a viewer page (`.html` beside it; docs/viewer.md).
    #[arg(long, requires = "record")]
    pub viewer: bool,
}

impl RecordArgs {
    /// A runner's `--record`: for each `(file name, variant)` of `variants`, in order,
    /// `record(variant, stride)` runs the variant's episode with a step recorder that keeps
    /// every `stride`-th rollout (`--record-stride`), and the recording is written to
    /// `out/NAME`, with `--viewer` its page beside it ([`write_recording`]). Returns the files
    /// written.
    pub fn write_each<V, E>(
        &self,
        out: &Path,
        variants: impl IntoIterator<Item = (String, V)>,
        mut record: impl FnMut(V, usize) -> Result<EpisodeRecording, E>,
    ) -> Result<Vec<PathBuf>, Box<dyn Error>>
    where
        Box<dyn Error>: From<E>,
    {
        let mut files = Vec::new();
        for (name, variant) in variants {
            let recording = record(variant, self.record_stride.get())?;
            files.extend(write_recording(&out.join(name), &recording, self.viewer)?);
        }
        Ok(files)
    }
}

/// One episode of a run to record step by step (`--record LEVEL:SEED:REPEAT`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RecordTarget {
    /// Scene level.
    pub level: Level,
    /// Scene seed.
    pub seed: u32,
    /// Repeat (noise seed index).
    pub repeat: u32,
}

impl RecordTarget {
    /// The recording's file name for the variant `label`: `record_LABEL_LEVEL_SEED_REPEAT.json`
    /// (`+` in the label becomes `_`).
    pub fn file_name(&self, label: &str) -> String {
        format!(
            "record_{}_{}_{}_{}.json",
            label.replace('+', "_"),
            self.level,
            self.seed,
            self.repeat
        )
    }

    /// A scene runner's `--record` of this episode: for each `(label, variant)` of
    /// `variants`, `run(variant, scene, noise_seed, recording)` runs the variant on the
    /// target's scene with its noise seed ([`noise_seed`]) and `recording` (every step), and
    /// the recording goes to `out` as [`RecordTarget::file_name`] ([`RecordArgs::write_each`]).
    pub fn record<V, E>(
        &self,
        args: &RecordArgs,
        out: &Path,
        variants: impl IntoIterator<Item = (String, V)>,
        mut run: impl FnMut(V, &Scene, u64, Recording) -> Result<Episode, E>,
    ) -> Result<Vec<PathBuf>, Box<dyn Error>>
    where
        Box<dyn Error>: From<E>,
    {
        let scene = generate(self.level, self.seed);
        let seed = noise_seed(self.seed, self.repeat);
        let named = variants.into_iter().map(|(label, v)| (self.file_name(&label), v));
        args.write_each(out, named, |variant, stride| {
            let episode = run(variant, &scene, seed, Recording::every_step(stride))?;
            Ok::<_, E>(episode.recording.expect("recorded every step"))
        })
    }
}

impl FromStr for RecordTarget {
    type Err = String;

    /// Parses `LEVEL:SEED:REPEAT`, e.g. `medium:3:0`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let bad = || format!("--record {s}: expected LEVEL:SEED:REPEAT, e.g. medium:3:0");
        let [level, seed, repeat] = s.split(':').collect::<Vec<_>>()[..] else {
            return Err(bad());
        };
        Ok(Self {
            level: level.parse().map_err(|_| bad())?,
            seed: seed.parse().map_err(|_| bad())?,
            repeat: repeat.parse().map_err(|_| bad())?,
        })
    }
}
