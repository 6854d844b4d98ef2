//! One replay episode: the robot drives from a scenario's start to its goal among the
//! recorded pedestrians, who move as recorded and do not react to it.
//!
//! Each robot step (`mppi.dt`, 0.1 s in both presets): build the [`Observation`] at the
//! current time, predict every observed pedestrian with the given predictor from its observed
//! track only (the current state too: the prediction at the current time), solve, move the
//! robot with social-nav's [`robot_step`] (the config's heading rule), then check the
//! [`GroundTruth`] positions at the new time: collision first (centres closer than
//! `episode.collision_distance`), then the goal (`episode.goal_tolerance`). The step limit is
//! the scenario's.

use std::time::Instant;

use mppi::{AgentPredictions, AgentState, Backend, ConfigError, Controller, Predictor, SolveContext, SolveError};
use serde::Serialize;
use social_nav::adaptive::adapt;
use social_nav::episode::{EpisodeMeter, Outcome, robot_step};

use crate::Dataset;
use crate::ground_truth::GroundTruth;
use crate::methods::{ReplayMethod, retarget};
use crate::metrics::{CollisionInfo, ReplayResult};
use crate::observation::Observation;
use crate::scenarios::Scenario;

/// What the planner is given besides the method.
#[derive(Clone, Copy)]
pub struct Perception<'a> {
    /// Predicts each observed pedestrian from its observed track.
    pub predictor: &'a dyn Predictor,
    /// Annotations kept per observed pedestrian (at least 1).
    pub history: usize,
}

/// An episode's measurements and the robot's positions (start first, one per step).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayEpisode {
    /// The measurements.
    pub result: ReplayResult,
    /// The robot's positions (m).
    pub trajectory: Vec<[f64; 2]>,
}

/// Runs `method` on `scenario` of `data` with planner noise seed `noise_seed`.
pub fn run_replay<B: Backend>(
    method: &ReplayMethod<'_>,
    data: &Dataset,
    scenario: &Scenario,
    perception: Perception<'_>,
    noise_seed: u64,
    backend: B,
) -> Result<ReplayEpisode, ConfigError> {
    let config = method.config;
    let rules = &config.episode;
    let mut mppi_config = config.mppi.clone();
    mppi_config.seed = noise_seed;
    let dt = f64::from(mppi_config.dt);
    let retargeted = retarget(method.method, scenario.start, scenario.goal)?;
    let built = retargeted.build()?;
    let mut controller = Controller::new(mppi_config, built.problem, backend)?;
    let truth = GroundTruth::new(data);
    let goal = scenario.goal;
    let heading = (goal[1] - scenario.start[1]).atan2(goal[0] - scenario.start[0]);
    let mut pose = [scenario.start[0], scenario.start[1], heading];

    let mut meter = EpisodeMeter::new(scenario.max_steps, built.scaled.is_some());
    let mut trajectory = vec![scenario.start];
    let mut nearest_after = Vec::with_capacity(scenario.max_steps);
    let mut agents = AgentPredictions::new();
    let mut current: Vec<AgentState> = Vec::new();
    let mut times: Vec<f32> = Vec::with_capacity(config.mppi.horizon);
    let mut optimal = controller.nominal().to_vec();
    let mut collision = None;

    for step in 0..scenario.max_steps {
        let now = scenario.start_time + step as f64 * dt;
        let started = Instant::now();
        let observation = Observation::at(data, now, perception.history);
        let tracks: Vec<mppi::Track<'_>> = observation.tracks().iter().map(|t| t.track()).collect();
        current.clear();
        for track in &tracks {
            let mut state = [AgentState::default()];
            perception
                .predictor
                .predict(track, &[now as f32], &mut state)
                .map_err(|e| ConfigError::invalid("predictor", perception.predictor.name(), e.to_string()))?;
            current.push(state[0]);
        }
        times.clear();
        times.extend(controller.prediction_offsets().map(|o| (now + f64::from(o)) as f32));
        agents.reset(&times, &current);
        agents
            .predict_with(perception.predictor, &tracks)
            .map_err(|e| ConfigError::invalid("predictor", perception.predictor.name(), e.to_string()))?;
        let state = [pose[0] as f32, pose[1] as f32, pose[2] as f32];
        let mut scale = None;
        match controller.solve(&SolveContext::new(now as f32, &state).with_agents(&agents)) {
            Ok(report) => {
                optimal.copy_from_slice(&report.optimal);
                scale = adapt(retargeted.adaptive_weight.as_ref(), built.scaled.as_ref(), report);
            }
            // Keep executing the previous plan, as a robot would, and count it.
            Err(SolveError::AllNonFinite { .. }) => meter.result.failed_solves += 1,
            Err(e) => unreachable!("state and predictions are well-formed: {e}"),
        }
        meter.planned(step, started, scale);

        let next = robot_step(pose, &optimal, dt, rules.heading_yaw_rates);
        meter.moved(pose, next, dt);
        pose = next;
        trajectory.push([pose[0], pose[1]]);
        let closest = truth.closest(now + dt, [pose[0], pose[1]]);
        let nearest = closest.map_or(f64::INFINITY, |c| c.1);
        nearest_after.push(nearest);
        let result = &mut meter.result;
        result.min_distance = result.min_distance.min(nearest);
        if let Some((pedestrian, d)) = closest
            && d < rules.collision_distance
        {
            result.outcome = Outcome::Collision;
            let [a, b] = [trajectory[trajectory.len() - 2], trajectory[trajectory.len() - 1]];
            collision = Some(CollisionInfo {
                pedestrian,
                seen_for: now + dt - truth.first_seen(pedestrian).unwrap_or(now + dt),
                robot_speed: (b[0] - a[0]).hypot(b[1] - a[1]) / dt,
            });
            break;
        }
        if (pose[0] - goal[0]).hypot(pose[1] - goal[1]) < rules.goal_tolerance {
            result.outcome = Outcome::Success;
            break;
        }
    }
    let result = meter.finish();
    let mut result = ReplayResult::new(
        result,
        &trajectory,
        &nearest_after,
        dt,
        rules.collision_distance,
        scenario.distance(),
    );
    result.collision = collision;
    Ok(ReplayEpisode { result, trajectory })
}
