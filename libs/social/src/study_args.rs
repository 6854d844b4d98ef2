//! The conservatism study's options (`ablation`, and Python's `run_ablation`): one struct
//! that the command line and Python's keyword arguments both read, its [`Default`] the
//! command line's.

use std::path::PathBuf;

use clap::Args;
use mppi_harness::lists::reject_duplicates;
use serde::{Deserialize, Serialize};

use crate::ablation::PerceptionMode;
use crate::benchmark::RunPlan;
use crate::cli::RunArgs;

/// The study's presets and perception modes, and the run over them.
#[derive(Debug, Clone, PartialEq, Args, Serialize, Deserialize)]
#[serde(default)]
pub struct StudyArgs {
    /// The run: config, scenes, seeds, threads, shard.
    #[command(flatten)]
    #[serde(flatten)]
    pub run: RunArgs,
    /// Folder of presets, one table row each, in file-name order.
    #[arg(long, default_value = "examples/social-nav/configs/ablation")]
    pub presets: PathBuf,
    /// Perception modes, comma-separated: `oracle` or `cv-SIGMA`.
    #[arg(long, value_delimiter = ',', default_value = "oracle,cv-0.05,cv-0.1")]
    #[serde(with = "mppi_harness::text::list")]
    pub modes: Vec<PerceptionMode>,
    /// Run only these rows (method names, comma-separated); default: every preset.
    #[arg(long, value_delimiter = ',')]
    pub rows: Vec<String>,
}

impl Default for StudyArgs {
    /// The command line's defaults.
    fn default() -> Self {
        Self {
            run: RunArgs::default(),
            presets: "examples/social-nav/configs/ablation".into(),
            modes: PerceptionMode::STUDY.to_vec(),
            rows: Vec::new(),
        }
    }
}

impl StudyArgs {
    /// The whole run's plan, with the study's own checks: its configs come from the presets
    /// (no `--config`), at least one mode, none twice.
    pub fn plan(&self) -> Result<RunPlan, String> {
        if self.run.config.is_some() {
            return Err("ablation takes its configs from --presets, not --config".into());
        }
        if self.modes.is_empty() {
            return Err("--modes needs at least one mode".into());
        }
        reject_duplicates("--modes", &self.modes.iter().map(|m| m.label()).collect::<Vec<_>>())?;
        self.run.plan()
    }
}
