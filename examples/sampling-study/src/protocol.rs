//! The whole study in the order its protocol fixes (see [`crate::study`]): singles at equal
//! K, the pairs chosen from their ranks, then every variant at equal time.

use serde::Serialize;

use crate::factors::Factor;
use crate::study::{
    Budget, LIBRARY_DEFAULT, Row, Summary, Variant, best_pairs, equal_time_samples, mean_ranks, measure, summarise,
};
use crate::task::{RunError, Task};

/// Pairs of factors run beside the singles.
pub const PAIRS: usize = 3;

/// A task as the report names it.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct TaskInfo {
    /// Its name.
    pub name: String,
    /// Runs per variant.
    pub runs: usize,
    /// The baseline's samples K.
    pub samples: usize,
    /// What its smoothness column measures.
    pub smoothness: String,
}

/// Everything the study measured.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct StudyResult {
    /// The tasks, in order.
    pub tasks: Vec<TaskInfo>,
    /// The factors (key and name), in file order.
    pub factors: Vec<(String, String)>,
    /// The single factors' keys by mean rank at equal K, best first.
    pub singles_ranked: Vec<String>,
    /// The variants run besides the baseline and the singles: the best pairs, then today's
    /// library-default sampling (unless it is one of the pairs).
    pub combined: Vec<String>,
    /// Every task, variant and budget.
    pub rows: Vec<Row>,
}

impl StudyResult {
    /// Every variant's key: the baseline, the singles in file order, the combined ones.
    pub fn variants(&self) -> Vec<&str> {
        let singles = self.factors.iter().map(|(k, _)| k.as_str());
        std::iter::once("baseline")
            .chain(singles)
            .chain(self.combined.iter().map(String::as_str))
            .collect()
    }

    /// The row of `task`, `variant` and `budget`, if run.
    pub fn row(&self, task: &str, variant: &str, budget: Budget) -> Option<&Row> {
        self.rows
            .iter()
            .find(|r| r.task == task && r.variant == variant && r.budget == budget)
    }
}

/// Runs the study of `factors` on `tasks` on `pool`, telling `log` each row.
pub fn run_study(
    tasks: &[&dyn Task],
    factors: &[Factor],
    pool: &rayon::ThreadPool,
    log: &dyn Fn(&Row),
) -> Result<StudyResult, RunError> {
    let names: Vec<&str> = tasks.iter().map(|t| t.name()).collect();
    let baseline = Variant::of(Vec::new(), factors);
    let singles: Vec<Variant> = (0..factors.len()).map(|i| Variant::of(vec![i], factors)).collect();
    // Every single's settings on every task first, so a bad factor fails before any run.
    for &task in tasks {
        for variant in &singles {
            variant.config(task, factors)?;
        }
    }
    let mut rows = Vec::new();
    let run = |task: &dyn Task, variant: &Variant, budget: Budget, rows: &mut Vec<Row>| {
        let mut config = variant.config(task, factors)?;
        if budget == Budget::EqualTime {
            let base = baseline.config(task, factors)?;
            let target = Summary::of(&measure(task, &base, &task.calibration_runs(), pool)?).median_ms;
            config.samples = equal_time_samples(task, &config, target, pool)?;
        }
        let row = Row {
            task: task.name().into(),
            variant: variant.key.clone(),
            budget,
            samples: config.samples,
            summary: summarise(task, &config, pool)?,
        };
        log(&row);
        rows.push(row);
        Ok::<_, RunError>(())
    };
    for &task in tasks {
        for variant in std::iter::once(&baseline).chain(&singles) {
            run(task, variant, Budget::EqualSamples, &mut rows)?;
        }
    }
    let keys: Vec<&str> = singles.iter().map(|v| v.key.as_str()).collect();
    let ranks = mean_ranks(&rows, &names, &keys, Budget::EqualSamples);
    let mut ranked: Vec<usize> = (0..singles.len()).collect();
    ranked.sort_by(|&a, &b| ranks[a].total_cmp(&ranks[b]));
    let mut combined = best_pairs(&ranked, PAIRS, factors, tasks);
    let default: Vec<usize> = LIBRARY_DEFAULT
        .iter()
        .filter_map(|k| factors.iter().position(|f| f.key == *k))
        .collect();
    let sorted = |v: &[usize]| {
        let mut v = v.to_vec();
        v.sort_unstable();
        v
    };
    if default.len() == LIBRARY_DEFAULT.len() && !combined.iter().any(|p| sorted(&p.factors) == sorted(&default)) {
        combined.push(Variant::of(default, factors));
    }
    for &task in tasks {
        for variant in &combined {
            run(task, variant, Budget::EqualSamples, &mut rows)?;
        }
        for variant in singles.iter().chain(&combined) {
            run(task, variant, Budget::EqualTime, &mut rows)?;
        }
        // The baseline's equal-time run is its equal-K run.
        let base = rows
            .iter()
            .find(|r| r.task == task.name() && r.variant == baseline.key)
            .cloned()
            .expect("the baseline ran first");
        rows.push(Row {
            budget: Budget::EqualTime,
            ..base
        });
    }
    Ok(StudyResult {
        tasks: tasks
            .iter()
            .map(|t| TaskInfo {
                name: t.name().into(),
                runs: t.runs(),
                samples: t.base().samples,
                smoothness: t.smoothness().into(),
            })
            .collect(),
        factors: factors.iter().map(|f| (f.key.clone(), f.name.clone())).collect(),
        singles_ranked: ranked.iter().map(|&i| singles[i].key.clone()).collect(),
        combined: combined.into_iter().map(|v| v.key).collect(),
        rows,
    })
}
