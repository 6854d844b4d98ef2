//! The `ethucy` runners' options (the predictor evaluation and `--replay`, and Python's
//! `evaluate_predictors` and `run_replay`): structs that the command line and Python's
//! keyword arguments both read, their [`Default`] the command line's.

use std::path::PathBuf;

use clap::Args;
use mppi::ConfigError;
use mppi_safety_filter::options::load_filter_config;
use mppi_social::cli::SweepArgs;
use serde::{Deserialize, Serialize};

use crate::scenarios::ScenarioKind;
use crate::setup::{DEFAULT_METHODS, DEFAULT_STEPS_PER_METRE, ReplayOptions};
use crate::split::Split;

/// The recordings and their frame step.
#[derive(Debug, Clone, PartialEq, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct DataArgs {
    /// Data files in the `frame id x y` format (repeatable or space separated).
    #[arg(long, num_args = 1.., required = true)]
    pub data: Vec<PathBuf>,
    /// Seconds per annotated frame (0.4: the benchmark convention; ETH's true step is about
    /// 0.667 s).
    #[arg(long, default_value_t = 0.4)]
    pub frame_step: f64,
}

impl Default for DataArgs {
    /// No file, the benchmark's frame step.
    fn default() -> Self {
        Self {
            data: Vec::new(),
            frame_step: 0.4,
        }
    }
}

/// Options of the replay benchmark (in the `ethucy` binary each needs `--replay`, where it
/// would do nothing otherwise: its group `ReplayArgs` requires it).
#[derive(Debug, Clone, PartialEq, Args, Serialize, Deserialize)]
#[command(next_help_heading = "Replay (with --replay)")]
#[serde(default)]
pub struct ReplayArgs {
    /// Start times (windows) per scene and scenario kind.
    #[arg(long, default_value_t = 100)]
    pub windows: usize,
    /// Scenario kinds, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "crossing,along")]
    pub kinds: Vec<ScenarioKind>,
    /// Methods as `method@config`; configs: `paper` (built-in preset), `library-default`
    /// (social-nav's configs/library-default.toml) and the file stem of each --config.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "vanilla@paper,pgif@paper,pgif@library-default"
    )]
    pub methods: Vec<String>,
    /// More benchmark configs (social-nav TOML), named by file stem (repeatable).
    #[arg(long = "config", value_name = "CONFIG")]
    pub configs: Vec<PathBuf>,
    /// Step limit per metre of start-goal distance (default: the paper's 200 steps for 14 m).
    #[arg(long, default_value_t = DEFAULT_STEPS_PER_METRE)]
    pub steps_per_metre: f64,
    /// Observation intervals the constant-velocity prediction averages over.
    #[arg(long, default_value_t = 1)]
    pub cv_window: usize,
    /// Predict every pedestrian with three weighted modes (constant velocity over
    /// --cv-window, constant turn rate, stopping: the hypotheses predictor at its defaults)
    /// instead of constant velocity alone; PGIF, the filter and the passive-safety stage read
    /// every mode. A config whose `[perception]` predictor is `hypotheses` does the same for
    /// its methods (every selected method's config must then name it).
    #[arg(long)]
    pub hypotheses: bool,
    /// Annotations kept per observed pedestrian.
    #[arg(long, default_value_t = 8)]
    pub history: usize,
    /// Also run every method through the CBF-QP safety filter (rows `LABEL+cbf`).
    #[arg(long)]
    pub filter: bool,
    /// Safety filter config (TOML) for --filter; default: the safety-filter crate's built-in
    /// parameters.
    #[arg(long, requires = "filter")]
    pub filter_config: Option<PathBuf>,
    /// Keep only the windows of one half of each recording's timeline (the fixed protocol:
    /// `tuning` the first, `report` the second; windows across the midpoint are in neither).
    #[arg(long, value_enum)]
    pub split: Option<Split>,
}

impl Default for ReplayArgs {
    /// The command line's defaults.
    fn default() -> Self {
        Self {
            windows: 100,
            kinds: ScenarioKind::ALL.to_vec(),
            methods: DEFAULT_METHODS.iter().map(|m| m.to_string()).collect(),
            configs: Vec::new(),
            steps_per_metre: DEFAULT_STEPS_PER_METRE,
            cv_window: 1,
            hypotheses: false,
            history: 8,
            filter: false,
            filter_config: None,
            split: None,
        }
    }
}

/// A replay run's options: the recordings and the replay's own.
#[derive(Debug, Clone, Default, PartialEq, Args, Serialize, Deserialize)]
#[group(skip)]
#[serde(default)]
pub struct ReplayRun {
    /// The recordings.
    #[command(flatten)]
    #[serde(flatten)]
    pub data: DataArgs,
    /// The replay's options.
    #[command(flatten)]
    #[serde(flatten)]
    pub replay: ReplayArgs,
    /// Its threads, pedestrians and shard.
    #[command(flatten)]
    #[serde(flatten)]
    pub sweep: SweepArgs,
}

impl ReplayRun {
    /// The library's options of the run (the filter config read).
    pub fn options(&self) -> Result<ReplayOptions, ConfigError> {
        let r = &self.replay;
        Ok(ReplayOptions {
            data: self.data.data.clone(),
            frame_step: self.data.frame_step,
            windows: r.windows,
            kinds: r.kinds.clone(),
            methods: r.methods.clone(),
            configs: r.configs.clone(),
            steps_per_metre: r.steps_per_metre,
            cv_window: r.cv_window,
            hypotheses: r.hypotheses,
            history: r.history,
            filter: r
                .filter
                .then(|| load_filter_config(r.filter_config.as_deref(), &[]))
                .transpose()?,
            pedestrians: self.sweep.pedestrians,
            split: r.split,
        })
    }
}
