//! The paper's social-navigation benchmark (the paper preset, the `pgif` method, exact
//! predictions): run `i` is scene seed `i % seeds` of level `i / seeds`, with the benchmark's
//! noise seed for it; success is the goal reached without a collision. Smoothness is the
//! benchmark's own: the executed yaw rate's mean absolute change per step.

use mppi::{MppiConfig, SerialBackend};
use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::driver::{NoFilter, Planned, Setup, StepSink, drive};
use mppi_social::episode::SceneWorld;
use mppi_social::scenario::{Level, generate};

use crate::task::{RunError, RunMeasure, Task, mean};

/// The paper benchmark's `pgif` method on seeds `0..seeds` of every level.
#[derive(Debug, Clone)]
pub struct SocialNav {
    /// Scene seeds per level.
    pub seeds: u32,
}

/// Collects the nominal's cost of each solve.
#[derive(Default)]
struct NominalCosts(Vec<f64>);

impl StepSink for NominalCosts {
    fn planned(&mut self, view: &Planned<'_>) {
        self.0.extend(view.report.map(|r| f64::from(r.nominal_cost)));
    }
}

impl SocialNav {
    fn scene(&self, index: usize) -> (Level, u32) {
        let per_level = self.seeds as usize;
        (Level::ALL[index / per_level], (index % per_level) as u32)
    }
}

impl Task for SocialNav {
    fn name(&self) -> &str {
        "social-nav"
    }

    fn base(&self) -> MppiConfig {
        MppiConfig::paper()
    }

    fn runs(&self) -> usize {
        Level::ALL.len() * self.seeds as usize
    }

    fn calibration_runs(&self) -> Vec<usize> {
        let per_level = self.seeds as usize;
        (0..Level::ALL.len())
            .flat_map(|l| (0..per_level.min(2)).map(move |s| l * per_level + s))
            .collect()
    }

    fn smoothness(&self) -> &str {
        "mean |yaw-rate change| per step (rad/s)"
    }

    fn run(&self, config: &MppiConfig, index: usize) -> Result<RunMeasure, RunError> {
        let benchmark = BenchmarkConfig {
            mppi: config.clone(),
            ..BenchmarkConfig::paper()
        };
        let method = benchmark
            .methods
            .iter()
            .find(|m| m.name == "pgif")
            .ok_or("the paper config has no pgif method")?;
        let (level, seed) = self.scene(index);
        let scene = generate(level, seed);
        let seed = noise_seed(seed, 0);
        let mut world = SceneWorld::new(&benchmark, &scene, seed)?;
        let setup = Setup {
            config: &benchmark,
            method,
            noise_seed: seed,
        };
        let mut costs = NominalCosts::default();
        let result = drive(
            &setup,
            &mut world,
            SerialBackend::default(),
            &mut NoFilter,
            &mut [&mut costs],
        )?
        .result;
        Ok(RunMeasure {
            success: result.outcome == Outcome::Success,
            mean_cost: mean(costs.0),
            smoothness: result.yaw_rate_change,
            solve_ms: result.step_ms,
        })
    }
}
