//! One replay episode: the robot drives from a scenario's start to its goal among the
//! recorded pedestrians, who move as recorded and do not react to it, or (the method
//! config's `[crowd] mode = "reactive"`, `--pedestrians reactive`) react to it and to each
//! other ([`crate::reactive`]).
//!
//! The scenario is a social-nav driver [`World`] ([`ReplayWorld`]): each robot step
//! (`mppi.dt`, 0.1 s in both presets) the planner sees the [`Observation`] at the current
//! time, every observed pedestrian predicted with the given predictor from its observed track
//! only (the current state too: the prediction at the current time); the driver solves,
//! filters the command if a filter is given, moves the robot with social-nav's
//! [`mppi_social::driver::robot_step`] (the config's heading rule), then checks the
//! [`GroundTruth`] positions at the new time: collision first (centres closer than
//! `episode.collision_distance`), then the goal (`episode.goal_tolerance`). The step limit is
//! the scenario's.

use mppi::{AgentPredictions, AgentState, Backend};
use mppi_predictors::{Calibrated, PredictError, Predictor};
use mppi_social::crowd::CrowdConfig;
use mppi_social::driver::{
    CommandFilter, EpisodeError, PedestrianState, RobotMotion, Setup, Sighting, StepSink, World, drive,
};
use mppi_social::perception::{CalibrationWorld, mode_sightings, states_now};
use serde::Serialize;

use crate::Dataset;
use crate::ground_truth::GroundTruth;
use crate::methods::{ReplayMethod, retarget};
use crate::metrics::{CollisionInfo, ReplayResult};
use crate::observation::Observation;
use crate::reactive::ReactiveReplay;
use crate::scenarios::Scenario;

/// What the planner is given besides the method.
#[derive(Clone, Copy)]
pub struct Perception<'a> {
    /// Predicts each observed pedestrian from its observed track.
    pub predictor: &'a dyn Predictor,
    /// Annotations kept per observed pedestrian (at least 1).
    pub history: usize,
}

/// A scenario of a recording as a driver world, its pedestrians as recorded or reactive.
pub struct ReplayWorld<'a> {
    data: &'a Dataset,
    truth: GroundTruth<'a>,
    scenario: &'a Scenario,
    perception: Perception<'a>,
    current: Vec<AgentState>,
    /// Every mode's state of each observed pedestrian now.
    now: AgentPredictions,
    sightings: Vec<Sighting>,
    reactive: Option<ReactiveReplay<'a>>,
}

impl<'a> ReplayWorld<'a> {
    /// The world of `scenario` in `data`, seen through `perception`, its pedestrians moving
    /// as `crowd` says with a robot step of `dt` (s).
    pub fn new(
        data: &'a Dataset,
        scenario: &'a Scenario,
        perception: Perception<'a>,
        crowd: &CrowdConfig,
        dt: f64,
    ) -> Self {
        let stride = (data.frame_step / dt).round().max(1.0) as usize;
        Self {
            data,
            truth: GroundTruth::new(data),
            scenario,
            perception,
            current: Vec::new(),
            now: AgentPredictions::new(),
            sightings: Vec::new(),
            reactive: crowd
                .is_reactive()
                .then(|| ReactiveReplay::new(data, crowd, scenario.start_time, stride)),
        }
    }
}

impl World for ReplayWorld<'_> {
    fn start_time(&self) -> f64 {
        self.scenario.start_time
    }

    /// At the start, heading for the goal.
    fn start_pose(&self) -> [f64; 3] {
        let (start, goal) = (self.scenario.start, self.scenario.goal);
        [start[0], start[1], (goal[1] - start[1]).atan2(goal[0] - start[0])]
    }

    fn goal(&self) -> [f64; 2] {
        self.scenario.goal
    }

    fn max_steps(&self) -> usize {
        self.scenario.max_steps
    }

    /// The recorded annotations, or with reactive pedestrians their simulated samples.
    fn observe(
        &mut self,
        _step: usize,
        now: f64,
        times: &[f32],
        agents: &mut AgentPredictions,
    ) -> Result<(), PredictError> {
        let history = self.perception.history;
        let tracks: Vec<mppi_predictors::Track<'_>> = match &self.reactive {
            Some(r) => r
                .observed(history)
                .map(|(id, times, positions)| mppi_predictors::Track { id, times, positions })
                .collect(),
            None => Observation::at(self.data, now, history)
                .tracks()
                .iter()
                .map(|t| t.track())
                .collect(),
        };
        let predictor = self.perception.predictor;
        states_now(predictor, &tracks, now, &mut self.now, &mut self.current)?;
        self.sightings.clear();
        for (i, track) in tracks.iter().enumerate() {
            if let (Some(&t), Some(&p)) = (track.times.last(), track.positions.last()) {
                let position = [f64::from(p[0]), f64::from(p[1])];
                let age = (now - f64::from(t)).max(0.0);
                self.sightings
                    .extend(mode_sightings(&self.now, i, track.id, position, age));
            }
        }
        agents.reset(times, &self.current);
        predictor.predict_all(&tracks, agents)
    }

    fn advance(&mut self, time: f64, robot: &RobotMotion) {
        if let Some(r) = &mut self.reactive {
            r.advance(time, robot);
        }
    }

    fn pedestrians(&self, time: f64, out: &mut Vec<PedestrianState>) {
        out.clear();
        match &self.reactive {
            Some(r) => out.extend_from_slice(r.pedestrians()),
            None => out.extend((0..self.data.pedestrians.len()).filter_map(|id| {
                let (position, velocity) = self.truth.state(id, time)?;
                Some(PedestrianState { id, position, velocity })
            })),
        }
    }

    fn first_seen(&self, id: usize) -> Option<f64> {
        self.truth.first_seen(id)
    }

    fn sightings(&self, out: &mut Vec<Sighting>) {
        out.clone_from(&self.sightings);
    }
}

/// An episode's measurements and the robot's positions (start first, one per step).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ReplayEpisode {
    /// The measurements.
    pub result: ReplayResult,
    /// The robot's positions (m).
    pub trajectory: Vec<[f64; 2]>,
}

/// Runs `method` (retargeted to the scenario) on `scenario` of `data` with planner noise
/// seed `noise_seed`, `filter` between planning and moving and `sinks` watching.
#[allow(clippy::too_many_arguments)] // One episode's inputs; grouping them would only rename them.
pub fn run_replay<B: Backend>(
    method: &ReplayMethod<'_>,
    data: &Dataset,
    scenario: &Scenario,
    perception: Perception<'_>,
    noise_seed: u64,
    backend: B,
    filter: &mut dyn CommandFilter,
    sinks: &mut [&mut dyn StepSink],
) -> Result<ReplayEpisode, EpisodeError> {
    let config = method.config;
    // With calibration on, the predictions carry the replay table's spread.
    let calibrated = (config.perception.calibration)
        .for_world(CalibrationWorld::Replay)?
        .map(|c| Calibrated {
            predictor: perception.predictor,
            calibration: c.clone(),
        });
    let perception = match &calibrated {
        Some(c) => Perception {
            predictor: c,
            ..perception
        },
        None => perception,
    };
    let retargeted = retarget(method.method, scenario.start, scenario.goal)?;
    let setup = Setup {
        config,
        method: &retargeted,
        noise_seed,
    };
    let mut world = ReplayWorld::new(data, scenario, perception, &config.crowd, f64::from(config.mppi.dt));
    let driven = drive(&setup, &mut world, backend, filter, sinks)?;
    let contact = driven.result.metrics.contact;
    let mut result = ReplayResult::new(
        driven.result,
        &driven.trajectory,
        &driven.nearest,
        f64::from(config.mppi.dt),
        config.episode.collision_distance,
        scenario.distance(),
    );
    result.collision = contact.map(|c| CollisionInfo {
        pedestrian: c.pedestrian,
        seen_for: c.seen_for,
        robot_speed: c.robot_speed,
    });
    Ok(ReplayEpisode {
        result,
        trajectory: driven.trajectory,
    })
}
