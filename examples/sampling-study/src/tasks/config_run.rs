//! A config-run problem (by default the shipped `unicycle_obstacles.toml`: a unicycle past
//! three obstacles to a goal 10 m away), on the serial backend; success is the file's check
//! (goal reached without contact), run `i` uses MPPI seed `i`.

use mppi::MppiConfig;
use mppi_problems::config_run::{BackendSpec, RunSpec};

use crate::task::{RunError, RunMeasure, Task, control_change};

/// The shipped unicycle-among-obstacles problem.
pub const UNICYCLE_OBSTACLES: &str = include_str!("../../../config-run/configs/unicycle_obstacles.toml");

/// A config-run problem file, `runs` noise seeds.
#[derive(Debug, Clone)]
pub struct ConfigRun {
    text: String,
    source_name: String,
    runs: usize,
    base: MppiConfig,
}

impl ConfigRun {
    /// The problem in `text` (a config-run file with a `check`, named `source_name` in errors
    /// and tables), `runs` noise seeds.
    pub fn new(text: &str, source_name: &str, runs: usize) -> Result<Self, RunError> {
        let mut task = Self {
            text: text.into(),
            source_name: source_name.into(),
            runs,
            base: MppiConfig::paper(),
        };
        task.base = task.spec()?.mppi;
        Ok(task)
    }

    fn spec(&self) -> Result<RunSpec, RunError> {
        let mut spec = mppi_problems::config_run::parse(&self.text, &self.source_name)?;
        spec.backend = BackendSpec::Serial { chunk: 64 };
        if spec.check.is_none() {
            return Err(format!("{} has no check, so no success to compare", self.source_name).into());
        }
        Ok(spec)
    }
}

impl Task for ConfigRun {
    fn name(&self) -> &str {
        &self.source_name
    }

    fn base(&self) -> MppiConfig {
        self.base.clone()
    }

    fn runs(&self) -> usize {
        self.runs
    }

    fn smoothness(&self) -> &str {
        "mean |du| per step / control range, both channels"
    }

    fn run(&self, config: &MppiConfig, index: usize) -> Result<RunMeasure, RunError> {
        let mut spec = self.spec()?;
        spec.mppi = MppiConfig {
            seed: index as u64,
            ..config.clone()
        };
        let mut controls = Vec::new();
        let result = mppi_problems::config_run::run(&spec, |step| controls.extend_from_slice(step.command))?;
        let success = result.succeeded(&spec) == Some(true);
        Ok(RunMeasure::from_log(
            success,
            &result.solves,
            control_change(&controls, config),
        ))
    }
}
