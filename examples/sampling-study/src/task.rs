//! What the study runs: a [`Task`] is a closed-loop problem with its own MPPI settings, run
//! once per index (a noise seed or a scene) with a variant's settings, measured the same way
//! for every variant ([`RunMeasure`]).

use mppi::{MppiConfig, SolveLog};

/// Why a run could not be made (a bad config, a failed solve).
pub type RunError = Box<dyn std::error::Error + Send + Sync>;

/// The measurements of one closed-loop run.
#[derive(Debug, Clone, PartialEq)]
pub struct RunMeasure {
    /// The task was achieved.
    pub success: bool,
    /// Mean over the solves of the updated nominal's cost (the planner's own objective).
    pub mean_cost: f64,
    /// Mean absolute change of the executed control per step (see [`Task::smoothness`]).
    pub smoothness: f64,
    /// Wall time of each solve (ms).
    pub solve_ms: Vec<f64>,
}

impl RunMeasure {
    /// The measures of a run whose solves `log` recorded (the nominal's cost and wall time of
    /// each).
    pub fn from_log(success: bool, log: &SolveLog, smoothness: f64) -> Self {
        Self {
            success,
            mean_cost: mean(log.costs.iter().map(|&c| f64::from(c))),
            smoothness,
            solve_ms: log.times.iter().map(|t| t.as_secs_f64() * 1e3).collect(),
        }
    }
}

/// A problem the study runs every variant on.
pub trait Task: Sync {
    /// Short name used in tables.
    fn name(&self) -> &str;
    /// The problem's own MPPI settings, before the sampling fields are reset.
    fn base(&self) -> MppiConfig;
    /// Number of runs (indices `0..runs`).
    fn runs(&self) -> usize;
    /// The runs that time a variant when its samples are chosen for equal time: the first
    /// two unless the task says otherwise.
    fn calibration_runs(&self) -> Vec<usize> {
        (0..self.runs().min(2)).collect()
    }
    /// What [`RunMeasure::smoothness`] measures, in words with its unit.
    fn smoothness(&self) -> &str;
    /// Runs index `index` with `config` (the task sets its seed).
    fn run(&self, config: &MppiConfig, index: usize) -> Result<RunMeasure, RunError>;
}

/// Mean over steps and channels of `|u_t - u_(t-1)|` divided by the channel's range
/// (`control_max - control_min`): the executed controls' step-to-step change as a fraction
/// of the range (0 for fewer than two controls).
pub fn control_change(controls: &[f32], config: &MppiConfig) -> f64 {
    let nu = config.control_dim();
    let steps = controls.len() / nu;
    if steps < 2 {
        return 0.0;
    }
    let total: f64 = controls
        .chunks_exact(nu)
        .zip(controls.chunks_exact(nu).skip(1))
        .map(|(a, b)| {
            (0..nu)
                .map(|i| f64::from((b[i] - a[i]).abs() / (config.control_max[i] - config.control_min[i])))
                .sum::<f64>()
        })
        .sum();
    total / ((steps - 1) * nu) as f64
}

/// The mean of `values` (0 when empty).
pub fn mean(values: impl IntoIterator<Item = f64>) -> f64 {
    let (sum, n) = values.into_iter().fold((0.0, 0usize), |(s, n), v| (s + v, n + 1));
    if n == 0 { 0.0 } else { sum / n as f64 }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn control_change_by_hand() {
        let config = MppiConfig::for_bounds(&[-1.0, 0.0], &[1.0, 4.0]);
        // Steps: (0, 0) -> (1, 2) -> (0, 2): changes 1/2 + 2/4, then 1/2 + 0.
        let u = [0.0, 0.0, 1.0, 2.0, 0.0, 2.0];
        assert!((control_change(&u, &config) - 1.5 / 4.0).abs() < 1e-12);
        assert_eq!(control_change(&u[..2], &config), 0.0);
    }

    #[test]
    fn mean_of_nothing_is_zero() {
        assert_eq!(mean([]), 0.0);
        assert_eq!(mean([1.0, 2.0]), 1.5);
    }
}
