//! Reactive pedestrians: each keeps a preferred velocity (from its script or recording) and
//! ORCA (optimal reciprocal collision avoidance, van den Berg et al.; the `dodgy_2d` crate)
//! adjusts it each step to avoid the robot and the other pedestrians.
//!
//! A [`Crowd`] steps every pedestrian at once: each new velocity is chosen from the states at
//! the start of the step (so the order of the pedestrians does not matter), then every
//! position moves by `dt` times its new velocity. The robot is one more ORCA neighbour of
//! each pedestrian, with the velocity it just moved at; it is not moved by the crowd. The
//! model is deterministic: the same states and preferred velocities give the same step (the
//! crate draws a random direction only for two exactly coincident agents with exactly equal
//! velocities).
//!
//! Every parameter is in [`CrowdConfig`] (the `[crowd]` section of a benchmark config);
//! docs/crowds.md states them with the protocol.

use std::borrow::Cow;

use dodgy_2d::{Agent, AvoidanceOptions, Vec2};
use mppi::error::{ConfigError, ensure_non_negative, ensure_positive};
use serde::{Deserialize, Serialize};

use crate::driver::{PedestrianState, RobotMotion};

/// Whether pedestrians follow their script (or recording) exactly or react.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Hash, Serialize, Deserialize, clap::ValueEnum)]
#[serde(rename_all = "lowercase")]
pub enum PedestrianMode {
    /// Exactly as scripted or recorded, blind to the robot (the paper; the default).
    #[default]
    Scripted,
    /// Preferred velocities from the script, adjusted by ORCA around the robot and each other.
    Reactive,
}

/// The reactive pedestrians' mode and parameters (`[crowd]` in a benchmark config).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct CrowdConfig {
    /// Scripted (default) or reactive; the other fields are used only when reactive.
    pub mode: PedestrianMode,
    /// A pedestrian's radius (m; 0.30, the paper's collision distance less the robot's).
    pub pedestrian_radius: f64,
    /// The robot's radius as the pedestrians see it (m; 0.25).
    pub robot_radius: f64,
    /// How far ahead ORCA avoids collisions with the robot and each other (s).
    pub time_horizon: f64,
    /// A pedestrian's top speed (m/s; above every scripted speed of the paper's scenes).
    pub max_speed: f64,
    /// Replay only: the preferred velocity heads for the recorded position this long later
    /// (s).
    pub look_ahead: f64,
    /// The robot's share of avoiding a pedestrian relative to the pedestrian's 1 (ORCA's
    /// responsibility: 1 splits the avoidance evenly, 0 leaves all of it to the pedestrian).
    pub robot_responsibility: f64,
}

impl Default for CrowdConfig {
    fn default() -> Self {
        Self {
            mode: PedestrianMode::Scripted,
            pedestrian_radius: 0.30,
            robot_radius: 0.25,
            time_horizon: 2.0,
            max_speed: 1.5,
            look_ahead: 0.8,
            robot_responsibility: 1.0,
        }
    }
}

impl CrowdConfig {
    /// The default with pedestrians reacting.
    pub fn reactive() -> Self {
        Self {
            mode: PedestrianMode::Reactive,
            ..Self::default()
        }
    }

    /// Whether the pedestrians react.
    pub fn is_reactive(&self) -> bool {
        self.mode == PedestrianMode::Reactive
    }

    /// Whether this is the default (serialised configs omit it).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks the fields; errors name them.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ensure_positive("crowd.pedestrian_radius", self.pedestrian_radius as f32)?;
        ensure_non_negative("crowd.robot_radius", self.robot_radius as f32)?;
        ensure_positive("crowd.time_horizon", self.time_horizon as f32)?;
        ensure_positive("crowd.max_speed", self.max_speed as f32)?;
        ensure_positive("crowd.look_ahead", self.look_ahead as f32)?;
        ensure_non_negative("crowd.robot_responsibility", self.robot_responsibility as f32)
    }
}

/// Reactive pedestrians' states, stepped by ORCA.
#[derive(Debug, Clone)]
pub struct Crowd {
    config: CrowdConfig,
    pedestrians: Vec<PedestrianState>,
}

impl Crowd {
    /// A crowd of `pedestrians` (in id order) moving under `config`.
    pub fn new(config: &CrowdConfig, pedestrians: Vec<PedestrianState>) -> Self {
        Self {
            config: config.clone(),
            pedestrians,
        }
    }

    /// The pedestrians now, in the order given.
    pub fn pedestrians(&self) -> &[PedestrianState] {
        &self.pedestrians
    }

    /// Keeps the pedestrians for which `keep` holds.
    pub fn retain(&mut self, keep: impl FnMut(&PedestrianState) -> bool) {
        self.pedestrians.retain(keep);
    }

    /// Adds `pedestrian`, keeping id order.
    pub fn insert(&mut self, pedestrian: PedestrianState) {
        let at = self.pedestrians.partition_point(|p| p.id < pedestrian.id);
        self.pedestrians.insert(at, pedestrian);
    }

    /// Moves every pedestrian by `dt`: each one's `preferred` velocity (given its state),
    /// adjusted by ORCA against `robot` and the others.
    pub fn step(&mut self, robot: &RobotMotion, dt: f64, preferred: impl Fn(&PedestrianState) -> [f64; 2]) {
        let c = &self.config;
        let agent = |position: [f64; 2], velocity: [f64; 2], radius: f64, responsibility: f64| Agent {
            position: vec2(position),
            velocity: vec2(velocity),
            radius: radius as f32,
            avoidance_responsibility: responsibility as f32,
        };
        let robot = agent(robot.position, robot.velocity, c.robot_radius, c.robot_responsibility);
        let agents: Vec<Agent> = self
            .pedestrians
            .iter()
            .map(|p| agent(p.position, p.velocity, c.pedestrian_radius, 1.0))
            .collect();
        let options = AvoidanceOptions {
            obstacle_margin: 0.0,
            time_horizon: c.time_horizon as f32,
            obstacle_time_horizon: c.time_horizon as f32,
        };
        let velocities: Vec<[f64; 2]> = (0..agents.len())
            .map(|i| {
                let neighbours: Vec<Cow<'_, Agent>> = agents
                    .iter()
                    .enumerate()
                    .filter(|&(j, _)| j != i)
                    .map(|(_, a)| Cow::Borrowed(a))
                    .chain(std::iter::once(Cow::Borrowed(&robot)))
                    .collect();
                let wanted = vec2(preferred(&self.pedestrians[i]));
                let v = agents[i].compute_avoiding_velocity(
                    &neighbours,
                    &[],
                    wanted,
                    c.max_speed as f32,
                    dt as f32,
                    &options,
                );
                [f64::from(v.x), f64::from(v.y)]
            })
            .collect();
        for (p, v) in self.pedestrians.iter_mut().zip(velocities) {
            p.velocity = v;
            p.position = [p.position[0] + v[0] * dt, p.position[1] + v[1] * dt];
        }
    }
}

fn vec2(v: [f64; 2]) -> Vec2 {
    Vec2::new(v[0] as f32, v[1] as f32)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn walker(id: usize, position: [f64; 2], velocity: [f64; 2]) -> PedestrianState {
        PedestrianState { id, position, velocity }
    }

    /// 5 cm off the walker's line: ORCA stalls in an exactly symmetric head-on meeting.
    const STANDING: RobotMotion = RobotMotion {
        position: [0.0, 0.05],
        velocity: [0.0, 0.0],
    };

    #[test]
    fn a_walker_steps_around_a_robot_standing_in_its_path() {
        // Heading at the robot along x from 3 m away, at 1 m/s.
        let start = walker(0, [-3.0, 0.0], [1.0, 0.0]);
        let mut crowd = Crowd::new(&CrowdConfig::reactive(), vec![start]);
        let mut closest = f64::INFINITY;
        let mut sideways: f64 = 0.0;
        for _ in 0..60 {
            crowd.step(&STANDING, 0.1, |_| [1.0, 0.0]);
            let p = crowd.pedestrians()[0].position;
            closest = closest.min(p[0].hypot(p[1] - 0.05));
            sideways = sideways.max(p[1].abs());
        }
        let p = crowd.pedestrians()[0].position;
        assert!(closest >= 0.55 - 1e-3, "came within {closest} m");
        assert!(sideways > 0.3 && p[0] > 1.0, "sideways {sideways}, ended at {p:?}");
    }

    /// Eight walkers heading through the centre from a ring (a little uneven: ORCA stalls in
    /// exact symmetry), and the robot at rest off it.
    fn ring() -> (Crowd, Vec<[f64; 2]>) {
        let goals: Vec<[f64; 2]> = (0..8)
            .map(|k| {
                let a = std::f64::consts::TAU * f64::from(k) / 8.0 + 0.03 * f64::from(k * k % 5);
                [-4.0 * a.cos(), -4.0 * a.sin()]
            })
            .collect();
        let walkers = goals
            .iter()
            .enumerate()
            .map(|(id, g)| walker(id, [-g[0], -g[1]], [0.0; 2]));
        (Crowd::new(&CrowdConfig::reactive(), walkers.collect()), goals)
    }

    fn run_ring() -> Vec<Vec<PedestrianState>> {
        let (mut crowd, goals) = ring();
        let robot = RobotMotion {
            position: [0.0, 6.0],
            velocity: [0.0; 2],
        };
        (0..400)
            .map(|_| {
                crowd.step(&robot, 0.1, |p| {
                    let g = goals[p.id];
                    let d = [g[0] - p.position[0], g[1] - p.position[1]];
                    let n = d[0].hypot(d[1]).max(1e-9);
                    let speed = n.min(1.2);
                    [d[0] / n * speed, d[1] / n * speed]
                });
                crowd.pedestrians().to_vec()
            })
            .collect()
    }

    #[test]
    fn walkers_crossing_through_one_point_never_overlap_and_arrive() {
        let steps = run_ring();
        let rule = 2.0 * CrowdConfig::default().pedestrian_radius - 1e-3;
        for (k, states) in steps.iter().enumerate() {
            for (i, a) in states.iter().enumerate() {
                for b in &states[i + 1..] {
                    let d = (a.position[0] - b.position[0]).hypot(a.position[1] - b.position[1]);
                    assert!(d >= rule, "step {k}: {} and {} {d} m apart", a.id, b.id);
                }
            }
        }
        let (_, goals) = ring();
        let last = steps.last().unwrap();
        let worst = last
            .iter()
            .map(|p| (p.position[0] - goals[p.id][0]).hypot(p.position[1] - goals[p.id][1]))
            .fold(0.0, f64::max);
        assert!(worst < 0.5, "a walker is still {worst} m from its goal");
    }

    #[test]
    fn the_same_start_gives_the_same_trajectories() {
        assert_eq!(run_ring(), run_ring());
    }

    #[test]
    fn insert_keeps_id_order_and_bad_fields_are_named() {
        let mut crowd = Crowd::new(&CrowdConfig::reactive(), vec![walker(1, [0.0; 2], [0.0; 2])]);
        crowd.insert(walker(3, [1.0, 0.0], [0.0; 2]));
        crowd.insert(walker(0, [2.0, 0.0], [0.0; 2]));
        let ids: Vec<usize> = crowd.pedestrians().iter().map(|p| p.id).collect();
        assert_eq!(ids, [0, 1, 3]);
        let bad = CrowdConfig {
            time_horizon: 0.0,
            ..CrowdConfig::default()
        };
        assert_eq!(bad.validate().unwrap_err().field(), Some("crowd.time_horizon"));
    }
}
