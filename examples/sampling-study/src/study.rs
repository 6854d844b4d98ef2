//! The study's protocol: every task runs the baseline (per-step white-noise MPPI), each factor
//! alone and then the three best pairs of factors and today's library-default sampling, at
//! the baseline's samples K and at equal time (K chosen so the variant's median solve time
//! matches the baseline's).

use rayon::prelude::*;
use serde::Serialize;

use crate::factors::{Factor, apply, white};
use crate::task::{RunError, RunMeasure, Task, mean};

/// The factor keys of today's library-default sampling (`MppiConfig::for_bounds`).
pub const LIBRARY_DEFAULT: [&str; 2] = ["ar1", "savgol"];

/// Equal time means a median solve time within this fraction of the baseline's.
pub const TIME_TOLERANCE: f64 = 0.1;

/// Most rounds of choosing K for equal time.
const CALIBRATION_ROUNDS: usize = 5;

/// Which budget a row was run at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Budget {
    /// The baseline's samples K.
    EqualSamples,
    /// K chosen for the baseline's median solve time.
    EqualTime,
}

/// A variant: the baseline plus zero, one or two factors.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Variant {
    /// `baseline` or the factors' keys joined by `+`.
    pub key: String,
    /// Indices of its factors.
    #[serde(skip)]
    pub factors: Vec<usize>,
}

impl Variant {
    /// The variant of `factors` (indices into the factor list).
    pub fn of(factors: Vec<usize>, all: &[Factor]) -> Self {
        let key = if factors.is_empty() {
            "baseline".into()
        } else {
            factors
                .iter()
                .map(|&i| all[i].key.as_str())
                .collect::<Vec<_>>()
                .join("+")
        };
        Self { key, factors }
    }

    /// The variant's settings on top of `task`'s white-noise baseline.
    pub fn config(&self, task: &dyn Task, all: &[Factor]) -> Result<mppi::MppiConfig, mppi::ConfigError> {
        let chosen: Vec<&Factor> = self.factors.iter().map(|&i| &all[i]).collect();
        apply(&white(&task.base()), &chosen)
    }
}

/// What a group of runs measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Summary {
    /// Runs made.
    pub runs: usize,
    /// Share of runs that achieved the task.
    pub success_rate: f64,
    /// Mean over runs of [`RunMeasure::mean_cost`].
    pub mean_cost: f64,
    /// Mean over runs of [`RunMeasure::smoothness`].
    pub smoothness: f64,
    /// Median solve time over every solve of every run (ms).
    pub median_ms: f64,
}

impl Summary {
    /// The summary of `measures`.
    pub fn of(measures: &[RunMeasure]) -> Self {
        let mut times: Vec<f64> = measures.iter().flat_map(|m| m.solve_ms.iter().copied()).collect();
        Self {
            runs: measures.len(),
            success_rate: mean(measures.iter().map(|m| f64::from(u8::from(m.success)))),
            mean_cost: mean(measures.iter().map(|m| m.mean_cost)),
            smoothness: mean(measures.iter().map(|m| m.smoothness)),
            median_ms: median(&mut times),
        }
    }
}

/// The median of `values` (0 when empty), sorting them.
pub fn median(values: &mut [f64]) -> f64 {
    if values.is_empty() {
        return 0.0;
    }
    values.sort_by(f64::total_cmp);
    let n = values.len();
    if n % 2 == 1 {
        values[n / 2]
    } else {
        0.5 * (values[n / 2 - 1] + values[n / 2])
    }
}

/// One task, variant and budget.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Row {
    /// The task's name.
    pub task: String,
    /// The variant's key.
    pub variant: String,
    /// The budget.
    pub budget: Budget,
    /// Samples K per solve.
    pub samples: usize,
    /// What the runs measured.
    pub summary: Summary,
}

/// Runs `config` on `task`'s runs `indices` on `pool`, in index order.
pub fn measure(
    task: &dyn Task,
    config: &mppi::MppiConfig,
    indices: &[usize],
    pool: &rayon::ThreadPool,
) -> Result<Vec<RunMeasure>, RunError> {
    pool.install(|| indices.par_iter().map(|&i| task.run(config, i)).collect())
}

/// Runs every run of `task` with `config` and summarises them.
pub fn summarise(task: &dyn Task, config: &mppi::MppiConfig, pool: &rayon::ThreadPool) -> Result<Summary, RunError> {
    let indices: Vec<usize> = (0..task.runs()).collect();
    Ok(Summary::of(&measure(task, config, &indices, pool)?))
}

/// The samples K at which `config` solves `task`'s calibration runs in `target_ms` (median),
/// within half the tolerance where a few rounds of `K *= target / measured` reach it; else
/// the K of the closest round.
pub fn equal_time_samples(
    task: &dyn Task,
    config: &mppi::MppiConfig,
    target_ms: f64,
    pool: &rayon::ThreadPool,
) -> Result<usize, RunError> {
    let runs = task.calibration_runs();
    let mut samples = config.samples;
    let mut best = (f64::INFINITY, samples);
    for _ in 0..CALIBRATION_ROUNDS {
        let trial = mppi::MppiConfig {
            samples,
            ..config.clone()
        };
        let ms = Summary::of(&measure(task, &trial, &runs, pool)?).median_ms;
        let miss = (ms / target_ms - 1.0).abs();
        if miss < best.0 {
            best = (miss, samples);
        }
        if miss <= 0.5 * TIME_TOLERANCE {
            break;
        }
        // Time grows about linearly in K; keep K a multiple of 8 and at least 16.
        samples = (((samples as f64 * target_ms / ms) / 8.0).round() as usize * 8).max(16);
    }
    Ok(best.1)
}

/// Each variant's position (1 best) within `rows` of one task and budget: by success rate,
/// then mean cost.
pub fn positions(rows: &[&Row]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..rows.len()).collect();
    order.sort_by(|&a, &b| {
        let (x, y) = (&rows[a].summary, &rows[b].summary);
        y.success_rate
            .total_cmp(&x.success_rate)
            .then(x.mean_cost.total_cmp(&y.mean_cost))
    });
    let mut position = vec![0; rows.len()];
    for (p, &i) in order.iter().enumerate() {
        position[i] = p + 1;
    }
    position
}

/// Mean over tasks of each variant's position at `budget` among `variants` (in their order).
pub fn mean_ranks(rows: &[Row], tasks: &[&str], variants: &[&str], budget: Budget) -> Vec<f64> {
    let mut sums = vec![0.0; variants.len()];
    for task in tasks {
        let of_task: Vec<&Row> = variants
            .iter()
            .filter_map(|v| {
                rows.iter()
                    .find(|r| r.task == *task && r.variant == *v && r.budget == budget)
            })
            .collect();
        if of_task.len() != variants.len() {
            continue;
        }
        for (s, p) in sums.iter_mut().zip(positions(&of_task)) {
            *s += p as f64;
        }
    }
    sums.iter().map(|s| s / tasks.len() as f64).collect()
}

/// The first `count` pairs of the singles ranked `ranked` (best first) that every task
/// accepts: (1, 2), (1, 3), (2, 3), (1, 4), ... in positions.
pub fn best_pairs(ranked: &[usize], count: usize, factors: &[Factor], tasks: &[&dyn Task]) -> Vec<Variant> {
    let mut pairs = Vec::new();
    for second in 1..ranked.len() {
        for first in 0..second {
            let pair = Variant::of(vec![ranked[first], ranked[second]], factors);
            if pairs.len() < count && tasks.iter().all(|t| pair.config(*t, factors).is_ok()) {
                pairs.push(pair);
            }
        }
    }
    pairs
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(variant: &str, success_rate: f64, mean_cost: f64) -> Row {
        Row {
            task: "t".into(),
            variant: variant.into(),
            budget: Budget::EqualSamples,
            samples: 8,
            summary: Summary {
                runs: 1,
                success_rate,
                mean_cost,
                smoothness: 0.0,
                median_ms: 1.0,
            },
        }
    }

    #[test]
    fn positions_order_by_success_then_cost() {
        let rows = [row("a", 0.5, 1.0), row("b", 1.0, 9.0), row("c", 1.0, 2.0)];
        let refs: Vec<&Row> = rows.iter().collect();
        assert_eq!(positions(&refs), vec![3, 2, 1]);
        assert_eq!(
            mean_ranks(&rows, &["t"], &["c", "a"], Budget::EqualSamples),
            vec![1.0, 2.0]
        );
    }

    #[test]
    fn medians_by_hand() {
        assert_eq!(median(&mut [3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&mut [4.0, 1.0, 2.0, 3.0]), 2.5);
        assert_eq!(median(&mut []), 0.0);
    }
}
