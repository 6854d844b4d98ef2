//! What a solve reports is consistent: terms, recorded rollouts, trajectory, weights.

mod common;

use common::{DT, GOAL, fingerprint, paper_problem, predictions, three_pedestrians};
use mppi::step_single;
use mppi::{AgentPredictions, Controller, Cost, MppiConfig, Problem, SerialBackend, SolveContext, SolveReport};
use mppi_costs::PgifConfig;
use mppi_dynamics::Unicycle;

/// The paper's PGIF kernel in f64, written from the reference's formula.
fn pgif_reference(p: [f64; 2], h: [f64; 2], v: [f64; 2]) -> f64 {
    let s = v[0].hypot(v[1]) + 1e-6;
    let u = [v[0] / s, v[1] / s];
    let d = [p[0] - h[0], p[1] - h[1]];
    let par = d[0] * u[0] + d[1] * u[1];
    let perp = -d[0] * u[1] + d[1] * u[0];
    let s_par = if par >= 0.0 { 1.2 + 0.5 * s } else { 0.5 };
    (-0.5 * ((par / s_par).powi(2) + (perp / 0.6).powi(2))).exp()
}

/// The paper's cost terms of the costed points `points` of one rollout, by name, in f64.
fn paper_term(name: &str, points: &[[f64; 2]], agents: &AgentPredictions) -> f64 {
    let goal = [f64::from(GOAL[0]), f64::from(GOAL[1])];
    let to_goal = |p: &[f64; 2]| (p[0] - goal[0]).hypot(p[1] - goal[1]);
    match name {
        "goal_distance" => 1000.0 * points.iter().map(to_goal).fold(f64::INFINITY, f64::min),
        "terminal_goal" => 1000.0 * to_goal(points.last().unwrap()).powi(2),
        // The path is the x axis with extended ends: the error is |y|.
        "path_deviation" => 5000.0 * points.iter().map(|p| p[1] * p[1]).sum::<f64>().sqrt(),
        "pgif" => {
            let mut sum = 0.0;
            for (t, p) in points.iter().enumerate() {
                for i in 0..agents.len() {
                    let a = agents.at(i, t);
                    let f = |v: [f32; 2]| [f64::from(v[0]), f64::from(v[1])];
                    sum += pgif_reference(*p, f(a.position), f(a.velocity));
                }
            }
            1e6 * sum
        }
        other => panic!("no reference for {other}"),
    }
}

fn close(got: f32, want: f64, rel: f64) -> bool {
    (f64::from(got) - want).abs() <= rel * want.abs().max(1.0)
}

/// Positions of the `k`-th recorded rollout.
fn recorded_positions(report: &SolveReport, k: usize) -> Vec<[f64; 2]> {
    let (_, points) = report.recorded_rollouts().nth(k).unwrap();
    points.map(|s| [f64::from(s[0]), f64::from(s[1])]).collect()
}

/// Runs a few solves among three pedestrians with `problem` and checks every report's terms.
fn check_terms(problem: Problem, names: &[&str]) {
    let mut ctrl = Controller::new(MppiConfig::paper(), problem, SerialBackend::default()).unwrap();
    assert_eq!(ctrl.cost_names().collect::<Vec<_>>(), names);
    ctrl.record_rollouts(1);
    let models = three_pedestrians();
    let mut x = [0.0f32, 0.0, 0.0];
    for step in 0..5 {
        let now = step as f32 * DT;
        let agents = predictions(&ctrl, &models, now);
        let report = ctrl.solve(&SolveContext::new(now, &x).with_agents(&agents)).unwrap();
        assert_eq!(report.best_terms.len(), names.len());
        let sum: f64 = report.best_terms.iter().map(|&t| f64::from(t)).sum();
        assert!(
            close(report.min_cost, sum, 1e-5),
            "terms {:?} sum to {sum}, min cost {}",
            report.best_terms,
            report.min_cost
        );
        // Each term, recomputed from the best rollout's recorded states, is at its name's place.
        let points = recorded_positions(report, report.best_rollout);
        for (name, &term) in names.iter().zip(&report.best_terms) {
            let want = paper_term(name, &points, &agents);
            assert!(close(term, want, 1e-4), "{name}: reported {term}, recomputed {want}");
        }
        // So is the nominal's cost, from its trajectory.
        let nominal: Vec<[f64; 2]> = (0..report.points())
            .map(|t| report.trajectory_point(t))
            .map(|s| [f64::from(s[0]), f64::from(s[1])])
            .collect();
        let want: f64 = names.iter().map(|name| paper_term(name, &nominal, &agents)).sum();
        assert!(
            close(report.nominal_cost, want, 1e-4),
            "nominal cost {} vs {want}",
            report.nominal_cost
        );
        let u = report.command().to_vec();
        step_single(&Unicycle, &mut x, &u, DT);
    }
}

#[test]
fn best_terms_sum_to_the_min_cost_in_cost_name_order() {
    check_terms(
        paper_problem(true),
        &["goal_distance", "terminal_goal", "path_deviation", "pgif"],
    );
    // The other way round.
    let reversed = Problem::new(Unicycle)
        .with_cost(PgifConfig::paper().build().unwrap())
        .with_cost(common::path_deviation())
        .with_cost(common::terminal_goal())
        .with_cost(common::goal_distance());
    check_terms(reversed, &["pgif", "path_deviation", "terminal_goal", "goal_distance"]);
}

#[test]
fn pedestrians_show_in_the_pgif_term() {
    let mut ctrl = Controller::new(MppiConfig::paper(), paper_problem(true), SerialBackend::default()).unwrap();
    let x = [0.0f32; 3];
    let empty = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap().best_terms[3];
    assert_eq!(empty, 0.0);
    ctrl.reset();
    let agents = predictions(&ctrl, &three_pedestrians(), 0.0);
    let crowded = ctrl
        .solve(&SolveContext::new(0.0, &x).with_agents(&agents))
        .unwrap()
        .best_terms[3];
    assert!(crowded > 0.0);
}

#[test]
fn recorded_rollouts_have_the_requested_count_and_shape() {
    for config in [MppiConfig::paper(), MppiConfig::for_bounds(&[0.0, -1.5], &[2.0, 1.5])] {
        let (k, horizon) = (config.samples, config.horizon);
        let x = [0.5f32, -0.2, 0.1];
        let mut plain = Controller::new(config.clone(), paper_problem(false), SerialBackend::default()).unwrap();
        let unrecorded = fingerprint(plain.solve(&SolveContext::new(0.0, &x)).unwrap());
        for stride in [1, 2, 3, 7, 100, 511, 512, 1000] {
            let mut ctrl = Controller::new(config.clone(), paper_problem(false), SerialBackend::default()).unwrap();
            ctrl.record_rollouts(stride);
            let report = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap();
            let count = k.div_ceil(stride);
            assert_eq!(
                report.rollout_indices,
                (0..k).step_by(stride).collect::<Vec<_>>(),
                "stride {stride}"
            );
            assert_eq!(report.rollouts.len(), count * horizon * 3);
            assert_eq!(report.recorded_rollouts().count(), count);
            for (index, points) in report.recorded_rollouts() {
                let points: Vec<&[f32]> = points.collect();
                assert_eq!(points.len(), horizon, "rollout {index}");
                assert!(points.iter().all(|p| p.len() == 3 && p.iter().all(|v| v.is_finite())));
                if config.quirks.rollout_points == mppi::RolloutPoints::FromCurrent {
                    assert_eq!(points[0], x, "rollout {index} starts at the current state");
                }
            }
            // Recording changes nothing else.
            let mut without = report.clone();
            without.rollouts.clear();
            without.rollout_indices.clear();
            assert_eq!(fingerprint(&without), unrecorded, "stride {stride}");
        }
        let mut ctrl = Controller::new(config.clone(), paper_problem(false), SerialBackend::default()).unwrap();
        ctrl.record_rollouts(0);
        let report = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap();
        assert!(report.rollouts.is_empty() && report.rollout_indices.is_empty());
        assert_eq!(report.recorded_rollouts().count(), 0);
    }
}

#[test]
fn trajectory_is_the_optimal_sequence_rolled_out() {
    for config in [MppiConfig::paper(), MppiConfig::for_bounds(&[0.0, -1.5], &[2.0, 1.5])] {
        let (horizon, shift) = (config.horizon, config.shift_nominal);
        let from_current = config.quirks.rollout_points == mppi::RolloutPoints::FromCurrent;
        let mut ctrl = Controller::new(config, paper_problem(false), SerialBackend::default()).unwrap();
        let mut x = [0.0f32, 0.1, -0.2];
        for step in 0..4 {
            let report = ctrl.solve(&SolveContext::new(0.0, &x)).unwrap();
            assert_eq!(report.solve_index, step);
            assert_eq!(report.trajectory.len(), horizon * 3);
            assert_eq!(report.points(), horizon);
            assert_eq!(report.optimal.len(), horizon * 2);
            assert_eq!(report.command(), &report.optimal[..2]);
            // Replay the optimal sequence with the model.
            let mut s = x;
            let mut replay = Vec::new();
            for t in 0..horizon {
                let u = &report.optimal[2 * t..2 * t + 2];
                if from_current {
                    replay.extend_from_slice(&s);
                    step_single(&Unicycle, &mut s, u, DT);
                } else {
                    step_single(&Unicycle, &mut s, u, DT);
                    replay.extend_from_slice(&s);
                }
            }
            assert_eq!(report.trajectory, replay);
            let optimal = report.optimal.clone();
            let u = report.command().to_vec();
            // The next solve starts from the optimal sequence, shifted by one step if asked.
            let next: Vec<f32> = if shift {
                optimal[2..]
                    .iter()
                    .chain(&optimal[optimal.len() - 2..])
                    .copied()
                    .collect()
            } else {
                optimal
            };
            assert_eq!(ctrl.nominal(), next);
            step_single(&Unicycle, &mut x, &u, DT);
        }
    }
}

#[test]
fn effective_sample_size_is_between_one_and_k() {
    let k = MppiConfig::paper().samples;
    let ess_at = |temperature: f32| {
        let config = MppiConfig {
            temperature,
            ..MppiConfig::paper()
        };
        let mut ctrl = Controller::new(config, paper_problem(false), SerialBackend::default()).unwrap();
        let report = ctrl.solve(&SolveContext::new(0.0, &[0.0; 3])).unwrap();
        assert_eq!(report.temperature, temperature);
        assert!(report.min_cost <= report.mean_cost);
        report.effective_sample_size
    };
    // 1e-40 is subnormal: 1 / temperature overflows to infinity.
    for temperature in [1e-40, 1e-3, 1.0, 1000.0, 1e6, 1e12] {
        let ess = ess_at(temperature);
        assert!((1.0..=k as f32).contains(&ess), "temperature {temperature}: ESS {ess}");
    }
    // A cold softmin picks one rollout, a hot one weighs all alike.
    assert_eq!(ess_at(1e-3), 1.0);
    assert_eq!(ess_at(1e-40), 1.0);
    // Both cold limits follow the best rollout alone.
    let cold = |temperature: f32| {
        let config = MppiConfig {
            temperature,
            ..MppiConfig::paper()
        };
        let mut ctrl = Controller::new(config, paper_problem(false), SerialBackend::default()).unwrap();
        ctrl.solve(&SolveContext::new(0.0, &[0.0; 3])).unwrap().optimal.clone()
    };
    assert_eq!(cold(1e-40), cold(1e-3));
    assert!(ess_at(1e12) > 0.999 * k as f32);
    assert!(ess_at(1.0) <= ess_at(1000.0) && ess_at(1000.0) <= ess_at(1e6));
}

#[test]
fn a_report_only_costs_what_the_problem_has() {
    // A problem with no costs: every rollout costs 0, the weights are uniform.
    let mut ctrl = Controller::new(MppiConfig::paper(), Problem::new(Unicycle), SerialBackend::default()).unwrap();
    let report = ctrl.solve(&SolveContext::new(0.0, &[0.0; 3])).unwrap();
    assert!(report.best_terms.is_empty());
    assert_eq!(
        (report.min_cost, report.mean_cost, report.nominal_cost),
        (0.0, 0.0, 0.0)
    );
    assert!(
        (report.effective_sample_size - 512.0).abs() < 1e-2,
        "{}",
        report.effective_sample_size
    );
    // A boxed cost counts like any other.
    let boxed: Box<dyn Cost> = Box::new(common::goal_distance());
    let mut problem = Problem::new(Unicycle);
    problem.push_cost(boxed);
    let mut ctrl = Controller::new(MppiConfig::paper(), problem, SerialBackend::default()).unwrap();
    let report = ctrl.solve(&SolveContext::new(0.0, &[0.0; 3])).unwrap();
    assert_eq!(report.best_terms, [report.min_cost]);
}
