//! The paper world's calibration of the predictor's errors ([`mppi_predictors::conformal`]):
//! `social-nav --calibrate ALPHA` prints the `[perception.calibration.paper]` table of the
//! run's scenes (the tuning seeds 100..199), `social-nav --coverage` the share of the
//! config's table's discs that hold the later observation and the true position (the report
//! seeds 0..99).
//!
//! The residuals are collected around the stand-in robot of [`crate::bounds`] (the planner is
//! not run: the predictor's errors are of the pedestrians and the perception), at every step of
//! the step limit, for each of the horizon's steps: what the config's predictor predicted `k`
//! steps ahead against the noisy observation `k` steps later (what a robot can calibrate on),
//! and against the true position (what the simulator knows). Without `--pedestrians` both
//! pedestrian modes are pooled, scripted and reactive.

use mppi_predictors::{Calibration, CalibrationError, ResidualLog};
use serde::Serialize;

use crate::benchmark::{RunPlan, noise_seed, scenes};
use crate::bounds::stand_in_walk;
use crate::config::BenchmarkConfig;
use crate::crowd::PedestrianMode;
use crate::driver::EpisodeError;

/// A predictor's residuals per horizon step, against the later observations and the truth.
#[derive(Debug, Clone)]
pub struct PaperResiduals {
    /// Against the noisy observation `k` steps later.
    pub observed: ResidualLog,
    /// Against the true position `k` steps later.
    pub truth: ResidualLog,
}

impl PaperResiduals {
    fn new(horizon: usize) -> Self {
        Self {
            observed: ResidualLog::new(horizon),
            truth: ResidualLog::new(horizon),
        }
    }

    fn extend(&mut self, other: &Self) {
        self.observed.extend(&other.observed);
        self.truth.extend(&other.truth);
    }
}

/// The residuals of every scene and noise seed of `plan` under `config`'s perception, for
/// each of `modes` (the pedestrians), over the horizon's steps.
pub fn plan_residuals(
    config: &mut BenchmarkConfig,
    plan: &RunPlan,
    modes: &[PedestrianMode],
) -> Result<PaperResiduals, EpisodeError> {
    let horizon = config.mppi.horizon;
    let mut all = PaperResiduals::new(horizon);
    for &mode in modes {
        config.crowd.mode = mode;
        for scene in scenes(plan) {
            for repeat in 0..plan.noise_seeds {
                let mut one = PaperResiduals::new(horizon);
                stand_in_walk(config, &scene, noise_seed(scene.seed, repeat), horizon, |w| {
                    for (i, _) in w.agents.current().iter().enumerate() {
                        let predicted: Vec<[f32; 2]> = w.agents.agent(i).iter().map(|a| a.position).collect();
                        one.observed.predicted(w.step, i, &predicted);
                        one.truth.predicted(w.step, i, &predicted);
                    }
                    for s in w.sightings {
                        one.observed
                            .observed(w.step, s.state.id, s.state.position.map(|v| v as f32));
                    }
                    for p in w.pedestrians {
                        one.truth.observed(w.step, p.id, p.position.map(|v| v as f32));
                    }
                })?;
                all.extend(&one);
            }
        }
    }
    Ok(all)
}

/// The split-conformal table at miscoverage `alpha` of `residuals` against the later
/// observations, steps of `dt`.
pub fn calibrate(residuals: &PaperResiduals, alpha: f64, dt: f64) -> Result<Calibration, CalibrationError> {
    Calibration::split(residuals.observed.residuals(), alpha, dt)
}

/// How often a table's discs hold the later observation and the true position.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoverageReport {
    /// The table's miscoverage level.
    pub alpha: f64,
    /// Per horizon step: radius, share against the observations, share against the truth.
    pub steps: Vec<StepCoverage>,
    /// Share over every step's residuals, against the observations.
    pub observed: f64,
    /// Share over every step's residuals, against the truth.
    pub truth: f64,
    /// Residuals per step.
    pub samples: usize,
}

/// One horizon step's coverage.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct StepCoverage {
    /// Horizon step (1: one step ahead).
    pub step: usize,
    /// The table's radius (m).
    pub radius: f64,
    /// Share of the later observations within it.
    pub observed: f64,
    /// Share of the true positions within it.
    pub truth: f64,
}

/// The coverage of `table` on `residuals`.
pub fn coverage(table: &Calibration, residuals: &PaperResiduals) -> CoverageReport {
    let (observed, truth) = (residuals.observed.residuals(), residuals.truth.residuals());
    let steps = (table.coverage(observed).into_iter())
        .zip(table.coverage(truth))
        .zip(&table.radii)
        .enumerate()
        .map(|(k, ((o, t), &radius))| StepCoverage {
            step: k + 1,
            radius,
            observed: o,
            truth: t,
        })
        .collect();
    CoverageReport {
        alpha: table.alpha,
        steps,
        observed: table.pooled_coverage(observed),
        truth: table.pooled_coverage(truth),
        samples: observed.first().map_or(0, Vec::len),
    }
}

/// `table` as the TOML table `[perception.calibration.<world>]` to store in a config.
pub fn toml_table(world: &str, table: &Calibration) -> String {
    let mut out = format!("[perception.calibration.{world}]\n");
    out.push_str(&toml::to_string(table).expect("calibrations serialise"));
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::scenario::Level;
    use mppi_predictors::ConstantVelocity;

    fn noisy(sigma: f64) -> BenchmarkConfig {
        let mut config = BenchmarkConfig::paper();
        config.perception.predictor = Some(Box::new(ConstantVelocity { window: 3 }));
        config.perception.observation_noise = sigma;
        config
    }

    fn plan(first: u32) -> RunPlan {
        RunPlan {
            levels: vec![Level::Medium],
            seeds: (first..first + 2).collect(),
            noise_seeds: 1,
        }
    }

    #[test]
    fn calibrated_on_some_scenes_it_covers_others_and_grows_with_lookahead_and_noise() {
        let mut config = noisy(0.1);
        let modes = [PedestrianMode::Scripted, PedestrianMode::Reactive];
        let tuning = plan_residuals(&mut config, &plan(100), &modes).unwrap();
        let table = calibrate(&tuning, 0.1, 0.1).unwrap();
        assert_eq!(table.radii.len(), config.mppi.horizon);
        assert!(table.radii.windows(2).all(|w| w[1] >= w[0] * 0.9), "{:?}", table.radii);
        assert!(
            table.radii[config.mppi.horizon - 1] > 2.0 * table.radii[0],
            "{:?}",
            table.radii
        );
        let report = coverage(&table, &plan_residuals(&mut config, &plan(0), &modes).unwrap());
        assert!((report.observed - 0.9).abs() < 0.05, "{report:?}");
        let quieter = calibrate(&plan_residuals(&mut noisy(0.05), &plan(100), &modes).unwrap(), 0.1, 0.1).unwrap();
        assert!(
            quieter.radii[0] < table.radii[0],
            "{:?} vs {:?}",
            quieter.radii,
            table.radii
        );
        // The printed table loads back as a config's.
        let text = format!("{}{}", config.to_toml(), toml_table("paper", &table));
        let loaded = BenchmarkConfig::from_toml(&text, "t.toml").unwrap();
        assert_eq!(loaded.perception.calibration.paper, Some(table));
    }
}
