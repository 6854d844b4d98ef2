//! Shared fixtures of the integration tests: the paper's problem and pedestrians.
#![allow(dead_code)]

use mppi::{AgentPredictions, Backend, Controller, MppiConfig, Problem, SolveReport};
use mppi_costs::{GoalDistance, PathDeviation, PathForm, PgifConfig, TerminalGoal};
use mppi_dynamics::Unicycle;
use mppi_predictors::MotionModel;

pub const GOAL: [f32; 2] = [14.0, 0.0];
pub const DT: f32 = 0.1;

pub fn goal_distance() -> GoalDistance {
    GoalDistance {
        goal: GOAL,
        weight: 1000.0,
    }
}

pub fn terminal_goal() -> TerminalGoal {
    TerminalGoal {
        goal: GOAL,
        weight: 1000.0,
    }
}

pub fn path_deviation() -> PathDeviation {
    PathDeviation {
        path: vec![[0.0, 0.0], [15.0, 0.0]],
        weight: 5000.0,
        form: PathForm::Norm,
        extend_ends: true,
    }
}

/// The paper's cost set on the unicycle: goal, terminal, path and (optionally) PGIF.
pub fn paper_problem(pgif: bool) -> Problem {
    let problem = Problem::new(Unicycle)
        .with_cost(goal_distance())
        .with_cost(terminal_goal())
        .with_cost(path_deviation());
    if pgif {
        problem.with_cost(PgifConfig::paper().build().unwrap())
    } else {
        problem
    }
}

/// Three linear pedestrians crossing the reference path, as the paper's generator draws them.
pub fn three_pedestrians() -> Vec<MotionModel> {
    vec![
        MotionModel::Linear {
            position: [5.0, -3.0],
            velocity: [0.05, 0.9],
        },
        MotionModel::Linear {
            position: [8.5, 3.2],
            velocity: [-0.08, -0.7],
        },
        MotionModel::Linear {
            position: [11.0, -2.6],
            velocity: [0.0, 1.1],
        },
    ]
}

/// Exact predictions of `models` for a solve of `controller` at time `now`.
pub fn predictions<B: Backend>(controller: &Controller<B>, models: &[MotionModel], now: f32) -> AgentPredictions {
    let times: Vec<f32> = controller.prediction_times(now).collect();
    let current: Vec<_> = models.iter().map(|m| m.agent_state(f64::from(now))).collect();
    AgentPredictions::from_fn(&times, &current, |i, t| models[i].agent_state(f64::from(times[t])))
}

pub fn paper_config() -> MppiConfig {
    MppiConfig::paper()
}

/// Every number of a report, as bits, in a fixed order (NaN-safe, distinguishes -0).
pub fn fingerprint(r: &SolveReport) -> Vec<u64> {
    let mut bits = vec![
        r.solve_index,
        r.min_cost.to_bits().into(),
        r.mean_cost.to_bits().into(),
        r.effective_sample_size.to_bits().into(),
        r.non_finite as u64,
        r.best_rollout as u64,
        r.temperature.to_bits().into(),
        r.nominal_cost.to_bits().into(),
    ];
    for v in [&r.best_terms, &r.optimal, &r.trajectory, &r.rollouts] {
        bits.push(v.len() as u64);
        bits.extend(v.iter().map(|x| u64::from(x.to_bits())));
    }
    bits.extend(r.rollout_indices.iter().map(|&k| k as u64));
    bits
}

pub fn distance(a: [f32; 2], b: [f32; 2]) -> f32 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}
