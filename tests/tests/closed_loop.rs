//! Closed-loop behaviour on the paper's scenario: reach the goal, avoid a crossing pedestrian.

mod common;

use common::{DT, GOAL, distance, paper_problem};
use mppi::step_single;
use mppi::{AgentPredictions, Controller, FnCost, FnDynamics, MppiConfig, Problem, SerialBackend, SolveContext};
use mppi_dynamics::Unicycle;
use mppi_predictors::{MotionModel, Oracle, Predictor, Track};

const MAX_STEPS: usize = 200;
const GOAL_TOLERANCE: f32 = 0.5;
const COLLISION_DISTANCE: f32 = 0.55;

#[derive(Debug)]
struct Episode {
    /// Step after which the robot was within the goal tolerance, if it got there.
    reached: Option<usize>,
    /// Smallest robot-pedestrian distance after any step (infinite without pedestrians).
    closest: f32,
    /// Step of the first collision, if any.
    collided: Option<usize>,
    path_length: f32,
}

/// The reference's episode loop: predict, plan, move the robot with `u[0]`, move the
/// pedestrians, check collision, then the goal.
fn episode(pedestrians: &[MotionModel], pgif: bool) -> Episode {
    let mut ctrl = Controller::new(MppiConfig::paper(), paper_problem(pgif), SerialBackend::default()).unwrap();
    let oracle = Oracle::new(pedestrians.to_vec());
    let mut agents = AgentPredictions::new();
    let mut x = [0.0f32, 0.0, 0.0];
    let mut result = Episode {
        reached: None,
        closest: f32::INFINITY,
        collided: None,
        path_length: 0.0,
    };
    for step in 0..MAX_STEPS {
        let now = step as f32 * DT;
        let times: Vec<f32> = ctrl.prediction_times(now).collect();
        let current: Vec<_> = pedestrians.iter().map(|m| m.agent_state(f64::from(now))).collect();
        agents.reset(&times, &current);
        // The oracle ignores the observations; each track only carries the agent's id.
        let positions: Vec<[f32; 2]> = current.iter().map(|s| s.position).collect();
        let tracks: Vec<Track<'_>> = (0..pedestrians.len())
            .map(|id| Track {
                id,
                times: std::slice::from_ref(&now),
                positions: &positions[id..id + 1],
            })
            .collect();
        oracle.predict_all(&tracks, &mut agents).unwrap();
        let report = ctrl.solve(&SolveContext::new(now, &x).with_agents(&agents)).unwrap();
        let u = report.command().to_vec();
        let before = [x[0], x[1]];
        step_single(&Unicycle, &mut x, &u, DT);
        assert!(x.iter().all(|v| v.is_finite()), "state {x:?} at step {step}");
        result.path_length += distance(before, [x[0], x[1]]);
        let later = f64::from(now + DT);
        for m in pedestrians {
            let d = distance([x[0], x[1]], m.agent_state(later).position);
            result.closest = result.closest.min(d);
            if d < COLLISION_DISTANCE && result.collided.is_none() {
                result.collided = Some(step);
            }
        }
        if result.collided.is_some() {
            break;
        }
        if distance([x[0], x[1]], GOAL) < GOAL_TOLERANCE {
            result.reached = Some(step);
            break;
        }
    }
    result
}

/// A pedestrian crossing the reference path from below at 0.75 m/s (the paper's generator
/// draws y0 in [-4, -2.5] and vy in [0.5, 1.2]), timed to meet a robot that ignores it.
/// Neighbouring start points and speeds collide as well, so the scenario does not hinge on
/// one exact trajectory.
fn crossing_pedestrian() -> MotionModel {
    MotionModel::Linear {
        position: [7.0, -4.2],
        velocity: [0.0, 0.75],
    }
}

#[test]
fn reaches_the_goal_in_an_empty_scene() {
    let e = episode(&[], true);
    let step = e
        .reached
        .unwrap_or_else(|| panic!("no goal within {MAX_STEPS} steps: {e:?}"));
    // At most 2 m/s: 14 m (less the tolerance) needs at least 68 steps of 0.1 s.
    assert!(step >= 67, "{e:?}");
    // The path stays near the straight line.
    assert!(e.path_length < 16.0, "{e:?}");
}

#[test]
fn pgif_avoids_a_crossing_pedestrian() {
    let e = episode(&[crossing_pedestrian()], true);
    assert!(e.collided.is_none(), "collision: {e:?}");
    assert!(e.closest >= COLLISION_DISTANCE, "{e:?}");
    assert!(e.reached.is_some(), "no goal within {MAX_STEPS} steps: {e:?}");
}

#[test]
fn without_pgif_the_crossing_pedestrian_is_hit() {
    // The scenario is a real test of avoidance: ignoring the pedestrian collides.
    let e = episode(&[crossing_pedestrian()], false);
    assert!(e.collided.is_some(), "{e:?}");
}

#[test]
fn closure_defined_problem_reaches_its_goal() {
    // The unicycle and a quadratic goal cost written as per-sample closures.
    let model = FnDynamics::new("closure unicycle", 3, 2, |x: &mut [f32], u: &[f32], dt| {
        x[2] += u[1] * dt;
        x[0] += u[0] * x[2].cos() * dt;
        x[1] += u[0] * x[2].sin() * dt;
    })
    .unwrap();
    let goal = [3.0f32, 2.0];
    let to_goal = move |x: &[f32]| (x[0] - goal[0]).powi(2) + (x[1] - goal[1]).powi(2);
    let cost =
        FnCost::new("to goal", move |x: &[f32], _u: &[f32], _t| to_goal(x)).with_terminal(move |x| 10.0 * to_goal(x));
    let problem = Problem::new(model).with_cost(cost);
    let mut config = MppiConfig::for_bounds(&[0.0, -1.5], &[2.0, 1.5]);
    config.seed = 7;
    let mut ctrl = Controller::new(config, problem, SerialBackend::default()).unwrap();
    assert_eq!(ctrl.cost_names().collect::<Vec<_>>(), ["to goal"]);
    let mut x = [0.0f32, 0.0, 0.0];
    let mut reached = None;
    for step in 0..MAX_STEPS {
        let report = ctrl.solve(&SolveContext::new(step as f32 * DT, &x)).unwrap();
        assert!(report.min_cost.is_finite());
        let u = report.command().to_vec();
        step_single(ctrl.problem().dynamics(), &mut x, &u, DT);
        if distance([x[0], x[1]], goal) < GOAL_TOLERANCE {
            reached = Some(step);
            break;
        }
    }
    assert!(reached.is_some(), "closure unicycle ended at {x:?}");
}

#[test]
fn oracle_predictions_are_the_motion_model_at_the_prediction_times() {
    let ctrl = Controller::new(MppiConfig::paper(), paper_problem(true), SerialBackend::default()).unwrap();
    let models = [
        crossing_pedestrian(),
        MotionModel::Circular {
            center: [6.0, 0.5],
            radius: 1.5,
            omega: -0.6,
            theta0: 1.0,
        },
    ];
    let now = 2.5;
    let expected = common::predictions(&ctrl, &models, now);
    let mut agents = AgentPredictions::new();
    let times: Vec<f32> = ctrl.prediction_times(now).collect();
    // The paper preset costs the current state first and looks one step ahead.
    assert_eq!(times.len(), 40);
    assert!(
        (times[0] - (now + DT)).abs() < 1e-6 && (times[39] - (now + 40.0 * DT)).abs() < 1e-5,
        "{times:?}"
    );
    agents.reset(&times, expected.current());
    let tracks: Vec<Track<'_>> = (0..models.len())
        .map(|id| Track {
            id,
            times: &[],
            positions: &[],
        })
        .collect();
    Oracle::new(models.to_vec()).predict_all(&tracks, &mut agents).unwrap();
    assert_eq!(agents, expected);
}
