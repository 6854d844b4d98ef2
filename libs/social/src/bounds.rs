//! What the passive-safety stage's bounds ([`crate::driver::passive`]) must cover: the largest
//! pedestrian speed, acceleration and velocity-estimate error of a set of pedestrians.
//!
//! [`PedestrianBounds`] collects samples from any world; [`plan_bounds`] measures the paper's
//! scenes of a run plan under a config's perception and pedestrian mode (`social-nav
//! --pedestrian-bounds`). Reactive pedestrians react to the robot, so a stand-in robot drives
//! straight from the start to the goal at [`STAND_IN_SPEED`] and stands there (the planner is
//! not run: the measurement is of the pedestrians and the perception).

use mppi::AgentPredictions;
use serde::Serialize;

use crate::benchmark::{RunPlan, noise_seed, scenes};
use crate::config::BenchmarkConfig;
use crate::driver::{EpisodeError, PedestrianState, RobotMotion, Sighting, World};
use crate::episode::SceneWorld;
use crate::scenario::Scene;

/// The stand-in robot's speed (m/s): about the planner's mean speed on the paper's scenes.
pub const STAND_IN_SPEED: f64 = 1.0;

/// The largest speed, acceleration and velocity-estimate error of the samples seen.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct PedestrianBounds {
    /// Largest speed (m/s).
    pub max_speed: f64,
    /// Largest change of velocity per time between consecutive samples (m/s^2).
    pub max_acceleration: f64,
    /// Largest distance between an estimated velocity and the true one (m/s).
    pub max_velocity_error: f64,
    /// Samples seen.
    pub samples: usize,
}

impl PedestrianBounds {
    /// One pedestrian's true `velocity`, its velocity `dt` earlier if known, and the velocity
    /// the perception estimated for it if it was observed.
    pub fn add(&mut self, velocity: [f64; 2], earlier: Option<([f64; 2], f64)>, estimate: Option<[f64; 2]>) {
        let norm = |a: [f64; 2], b: [f64; 2]| (a[0] - b[0]).hypot(a[1] - b[1]);
        self.samples += 1;
        self.max_speed = self.max_speed.max(norm(velocity, [0.0; 2]));
        if let Some((before, dt)) = earlier {
            self.max_acceleration = self.max_acceleration.max(norm(velocity, before) / dt);
        }
        if let Some(e) = estimate {
            self.max_velocity_error = self.max_velocity_error.max(norm(velocity, e));
        }
    }

    /// The larger of each bound of `self` and `other`, their samples summed.
    pub fn merge(self, other: Self) -> Self {
        Self {
            max_speed: self.max_speed.max(other.max_speed),
            max_acceleration: self.max_acceleration.max(other.max_acceleration),
            max_velocity_error: self.max_velocity_error.max(other.max_velocity_error),
            samples: self.samples + other.samples,
        }
    }
}

/// What the stand-in walk shows at one step: the planner's view after observing and the truth.
pub struct WalkStep<'a> {
    /// The step (from 0).
    pub step: usize,
    /// The predictions made at this step, at the `ahead` steps after it.
    pub agents: &'a AgentPredictions,
    /// The latest observation of every observed pedestrian.
    pub sightings: &'a [Sighting],
    /// The true pedestrians now.
    pub pedestrians: &'a [PedestrianState],
}

/// Walks `scene` under `config` with observation noise seed `noise_seed` around the stand-in
/// robot, every step of the step limit, predicting `ahead` steps (at least 1) and showing
/// each step to `visit`.
pub fn stand_in_walk(
    config: &BenchmarkConfig,
    scene: &Scene,
    noise_seed: u64,
    ahead: usize,
    mut visit: impl FnMut(WalkStep<'_>),
) -> Result<(), EpisodeError> {
    let mut world = SceneWorld::new(config, scene, noise_seed)?;
    let dt = f64::from(config.mppi.dt);
    let mut robot = RobotMotion {
        position: [scene.robot_start[0], scene.robot_start[1]],
        velocity: [0.0; 2],
    };
    let (mut agents, mut sightings, mut pedestrians) = (AgentPredictions::new(), Vec::new(), Vec::new());
    for step in 0..world.max_steps() {
        let time = step as f64 * dt;
        let times: Vec<f32> = (1..=ahead.max(1)).map(|k| (time + k as f64 * dt) as f32).collect();
        world
            .observe(step, time, &times, &mut agents)
            .map_err(|source| EpisodeError::Predict { step, source })?;
        world.sightings(&mut sightings);
        world.pedestrians(time, &mut pedestrians);
        visit(WalkStep {
            step,
            agents: &agents,
            sightings: &sightings,
            pedestrians: &pedestrians,
        });
        robot = stand_in_step(robot, scene.goal, dt);
        world.advance(time + dt, &robot);
    }
    Ok(())
}

/// The bounds of `scene`'s pedestrians under `config` with observation noise seed
/// `noise_seed`, every step of the step limit, around the stand-in robot.
pub fn scene_bounds(
    config: &BenchmarkConfig,
    scene: &Scene,
    noise_seed: u64,
) -> Result<PedestrianBounds, EpisodeError> {
    let dt = f64::from(config.mppi.dt);
    let mut earlier = Vec::<PedestrianState>::new();
    let mut bounds = PedestrianBounds::default();
    stand_in_walk(config, scene, noise_seed, 1, |w| {
        for p in w.pedestrians {
            let before = earlier.iter().find(|e| e.id == p.id).map(|e| (e.velocity, dt));
            bounds.add(p.velocity, before, estimate(w.sightings, p.id));
        }
        earlier.clear();
        earlier.extend_from_slice(w.pedestrians);
    })?;
    Ok(bounds)
}

/// The velocity estimated for pedestrian `id`, if observed.
fn estimate(sightings: &[Sighting], id: usize) -> Option<[f64; 2]> {
    sightings.iter().find(|s| s.state.id == id).map(|s| s.state.velocity)
}

/// The stand-in robot after one step of `dt` towards `goal` at [`STAND_IN_SPEED`], stopping
/// on it.
fn stand_in_step(robot: RobotMotion, goal: [f64; 2], dt: f64) -> RobotMotion {
    let [x, y] = robot.position;
    let left = (goal[0] - x).hypot(goal[1] - y);
    let travel = (STAND_IN_SPEED * dt).min(left);
    if travel <= 0.0 {
        return RobotMotion {
            position: robot.position,
            velocity: [0.0; 2],
        };
    }
    let direction = [(goal[0] - x) / left, (goal[1] - y) / left];
    RobotMotion {
        position: [x + direction[0] * travel, y + direction[1] * travel],
        velocity: [direction[0] * travel / dt, direction[1] * travel / dt],
    }
}

/// The bounds over every scene and noise seed of `plan` under `config`.
pub fn plan_bounds(config: &BenchmarkConfig, plan: &RunPlan) -> Result<PedestrianBounds, EpisodeError> {
    let mut bounds = PedestrianBounds::default();
    for scene in scenes(plan) {
        for repeat in 0..plan.noise_seeds {
            bounds = bounds.merge(scene_bounds(config, &scene, noise_seed(scene.seed, repeat))?);
        }
    }
    Ok(bounds)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crowd::CrowdConfig;
    use crate::scenario::{CircularPedestrian, Level, LinearPedestrian, PedestrianMotion};
    use mppi_predictors::ConstantVelocity;

    #[test]
    fn samples_give_the_largest_speed_change_and_error() {
        let mut b = PedestrianBounds::default();
        b.add([3.0, 4.0], None, None);
        b.add([0.0, 1.0], Some(([0.0, 0.0], 0.5)), Some([0.0, 3.0]));
        assert_eq!(
            b,
            PedestrianBounds {
                max_speed: 5.0,
                max_acceleration: 2.0,
                max_velocity_error: 2.0,
                samples: 2,
            }
        );
        let other = PedestrianBounds {
            max_speed: 6.0,
            samples: 1,
            ..PedestrianBounds::default()
        };
        assert_eq!(b.merge(other).max_speed, 6.0);
        assert_eq!(b.merge(other).samples, 3);
    }

    /// A walker at 1.2 m/s and an orbiter of radius 2 at 0.5 rad/s (1 m/s, 0.5 m/s^2).
    fn scene() -> Scene {
        Scene::on_course(
            Level::Easy,
            0,
            vec![
                PedestrianMotion::Linear(LinearPedestrian {
                    x0: 5.0,
                    y0: 20.0,
                    vx: 0.0,
                    vy: -1.2,
                }),
                PedestrianMotion::Circular(CircularPedestrian {
                    cx: 7.0,
                    cy: 30.0,
                    radius: 2.0,
                    omega: 0.5,
                    theta0: 0.0,
                }),
            ],
        )
    }

    #[test]
    fn the_oracle_sees_scripted_pedestrians_exactly() {
        let b = scene_bounds(&BenchmarkConfig::paper(), &scene(), 0).unwrap();
        assert_eq!(b.samples, 2 * 200);
        assert!((b.max_speed - 1.2).abs() < 1e-9, "{b:?}");
        // The orbit's velocity turns by 0.05 rad a step: 2 sin(0.025) / 0.1 s = 0.49998 m/s^2.
        assert!((b.max_acceleration - 20.0 * 0.025f64.sin()).abs() < 1e-9, "{b:?}");
        assert!(b.max_velocity_error < 1e-6, "{b:?}");
    }

    #[test]
    fn noisy_perception_errs_on_the_velocity_and_reactive_walkers_keep_the_top_speed() {
        let mut config = BenchmarkConfig::paper();
        config.perception.predictor = Some(Box::new(ConstantVelocity { window: 3 }));
        config.perception.observation_noise = 0.1;
        let noisy = scene_bounds(&config, &scene(), 0).unwrap();
        // Two noisy positions 0.3 s apart: errors of a few tenths of a m/s per axis.
        assert!(noisy.max_velocity_error > 0.3, "{noisy:?}");
        config.crowd = CrowdConfig::reactive();
        let reactive = scene_bounds(&config, &scene(), 0).unwrap();
        assert!(reactive.max_speed <= config.crowd.max_speed + 1e-6, "{reactive:?}");
    }
}
