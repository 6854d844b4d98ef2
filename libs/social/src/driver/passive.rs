//! Passive safety: the driver's last command stage, after the planner and the filter.
//!
//! Before a command is executed, the stage grows each observed pedestrian's reachable set
//! over the step from the observation's time ([`Sighting::age`] before the step's start),
//! with the bounds of the `[passive_safety]` section ([`PassiveSafetyConfig`]) and a margin of
//! `noise_sigmas` times the configured observation noise, and checks whether the robot's
//! swept disc (its centre's straight move over the step, closer than the collision distance)
//! can meet one ([`super::reach`]). Where it can, the robot executes the fastest speed along
//! the same heading (the yaw rate is kept) that cannot, down to a stop.
//!
//! The guarantee: a robot moving at all over a step meets no pedestrian whose true position
//! stayed inside its computed set; a contact while moving is with a pedestrian the stage did
//! not see at the step's start or one outside its set ([`SetVerdict`]). Disabled (the
//! default), the stage does nothing and the config leaves the section out.
//!
//! Every mode of a multi-hypothesis predictor is a sighting of its own (the observed
//! position with that mode's velocity now, [`crate::perception::mode_sightings`]), so the
//! acceleration-bounded reach is the union of the sets grown around each mode's extrapolation;
//! the speed-bounded reach is the same for every mode (it reads the position only) and covers
//! them all already. A pedestrian is inside when inside any of its sets.

use mppi::error::{ConfigError, ensure, ensure_non_negative, ensure_positive};
use serde::{Deserialize, Serialize};

use super::PedestrianState;
use super::reach::{AccelerationBounds, GrowingDisc, acceleration_reach, fastest_safe_speed, speed_reach};

/// The last observation of one pedestrian in the planner's view, as a world reports it: the
/// pedestrian as seen then (the observed position, the velocity estimated at the
/// observation) and how long ago.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Sighting {
    /// The pedestrian at the observation: the world's id, the observed position (m) and the
    /// estimated velocity (m/s).
    #[serde(flatten)]
    pub state: PedestrianState,
    /// How long before the step's start the observation was taken (s, at least 0).
    pub age: f64,
}

/// How a pedestrian's reachable set grows.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ReachModel {
    /// Anywhere within `max_speed` times the elapsed time of the last observed position.
    #[default]
    Speed,
    /// The constant-velocity extrapolation, grown by `velocity_error` times the elapsed time
    /// plus half `max_acceleration` times its square.
    Acceleration,
}

/// The passive-safety stage's parameters (`[passive_safety]` in a benchmark config). The
/// defaults cover the largest pedestrian speed (4.37 m/s, an ETH/UCY recording), acceleration
/// (an ORCA step's at most `(4.37 + 1.5) m/s / 0.1 s`; 26.9 m/s^2 measured) and
/// velocity-estimate error (4.37 m/s, a pedestrian seen once) of the tuning sets; the
/// measurements: docs/crowds.md.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct PassiveSafetyConfig {
    /// Run the stage (default off: commands are left as they are).
    pub enabled: bool,
    /// The reach model.
    pub reach: ReachModel,
    /// A pedestrian's largest speed (m/s).
    pub max_speed: f64,
    /// A pedestrian's largest acceleration (m/s^2).
    pub max_acceleration: f64,
    /// The largest error of a velocity estimate (m/s).
    pub velocity_error: f64,
    /// The position margin in standard deviations of `perception.observation_noise` (at
    /// least 3).
    pub noise_sigmas: f64,
}

impl Default for PassiveSafetyConfig {
    fn default() -> Self {
        Self {
            enabled: false,
            reach: ReachModel::Speed,
            max_speed: 4.4,
            max_acceleration: 60.0,
            velocity_error: 4.4,
            noise_sigmas: 3.0,
        }
    }
}

impl PassiveSafetyConfig {
    /// Whether this is the default (serialised configs omit it).
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// Checks the fields; errors name them.
    pub fn validate(&self) -> Result<(), ConfigError> {
        ensure_positive("passive_safety.max_speed", self.max_speed as f32)?;
        ensure_non_negative("passive_safety.max_acceleration", self.max_acceleration as f32)?;
        ensure_non_negative("passive_safety.velocity_error", self.velocity_error as f32)?;
        ensure(
            self.noise_sigmas >= 3.0,
            "passive_safety.noise_sigmas",
            self.noise_sigmas,
            "must be at least 3",
        )
    }
}

/// Where a pedestrian in contact was, as the stage saw it over the colliding step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum SetVerdict {
    /// Not in the planner's view at the step's start.
    Unobserved,
    /// Observed, and outside its computed set at the contact.
    Outside,
    /// Observed, and inside its computed set at the contact (a robot that moved cannot meet
    /// it).
    Inside,
}

/// What the stage did during one episode.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct PassiveStats {
    /// Steps whose speed it lowered without stopping.
    pub slowed: usize,
    /// Steps it stopped the robot.
    pub stopped: usize,
}

/// The stage of one episode: its parameters and the sets of the latest step.
#[derive(Debug, Clone)]
pub struct PassiveSafety {
    config: PassiveSafetyConfig,
    margin: f64,
    distance: f64,
    ids: Vec<usize>,
    sets: Vec<GrowingDisc>,
    duration: f64,
    stats: PassiveStats,
}

impl PassiveSafety {
    /// The stage of `config` with a margin of `noise_sigmas` times `observation_noise` and
    /// the world's `collision_distance`; `None` when disabled.
    pub fn new(config: &PassiveSafetyConfig, observation_noise: f64, collision_distance: f64) -> Option<Self> {
        config.enabled.then(|| Self {
            config: config.clone(),
            margin: config.noise_sigmas * observation_noise,
            distance: collision_distance,
            ids: Vec::new(),
            sets: Vec::new(),
            duration: 0.0,
            stats: PassiveStats::default(),
        })
    }

    /// The speed to execute instead of `speed` with the yaw rate `yaw_rate` from `pose` over a
    /// step of `dt` among `sightings` (rounded towards zero to the controls' `f32`), or `None`
    /// when `speed` cannot meet any set. The robot's move is the driver's: straight along the
    /// heading `pose[2] + yaw_rate * dt`.
    pub fn secure(
        &mut self,
        pose: [f64; 3],
        speed: f32,
        yaw_rate: f32,
        dt: f64,
        sightings: &[Sighting],
    ) -> Option<f32> {
        self.compute_sets(sightings, dt);
        let heading = pose[2] + f64::from(yaw_rate) * dt;
        let direction = [heading.cos(), heading.sin()];
        let wanted = f64::from(speed);
        let safe = fastest_safe_speed([pose[0], pose[1]], direction, wanted, dt, &self.sets, self.distance);
        if safe == wanted {
            return None;
        }
        let mut out = safe as f32;
        if f64::from(out).abs() > safe.abs() {
            out = if safe > 0.0 { out.next_down() } else { out.next_up() };
        }
        if out == 0.0 {
            self.stats.stopped += 1;
        } else {
            self.stats.slowed += 1;
        }
        Some(out)
    }

    /// Fills the step's sets from `sightings` for a step of `dt`.
    fn compute_sets(&mut self, sightings: &[Sighting], dt: f64) {
        let c = &self.config;
        self.duration = dt;
        self.ids.clear();
        self.sets.clear();
        for s in sightings {
            let age = s.age.max(0.0);
            self.ids.push(s.state.id);
            self.sets.push(match c.reach {
                ReachModel::Speed => speed_reach(s.state.position, age, c.max_speed, self.margin),
                ReachModel::Acceleration => {
                    let bounds = AccelerationBounds {
                        max_acceleration: c.max_acceleration,
                        velocity_error: c.velocity_error,
                        margin: self.margin,
                    };
                    acceleration_reach(s.state.position, s.state.velocity, age, dt, bounds)
                }
            });
        }
    }

    /// Where pedestrian `id`, at `position` at the end of the latest step, stood against the
    /// sets the stage computed for it (inside: inside any, one per sighting, i.e. per mode).
    pub fn verdict(&self, id: usize, position: [f64; 2]) -> SetVerdict {
        let mut sets = self.ids.iter().zip(&self.sets).filter(|(i, _)| **i == id).peekable();
        if sets.peek().is_none() {
            SetVerdict::Unobserved
        } else if sets.any(|(_, set)| set.contains(self.duration, position)) {
            SetVerdict::Inside
        } else {
            SetVerdict::Outside
        }
    }

    /// What the stage did so far.
    pub fn stats(&self) -> PassiveStats {
        self.stats
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn enabled(reach: ReachModel) -> PassiveSafetyConfig {
        PassiveSafetyConfig {
            enabled: true,
            reach,
            ..PassiveSafetyConfig::default()
        }
    }

    fn seen(id: usize, position: [f64; 2], velocity: [f64; 2], age: f64) -> Sighting {
        Sighting {
            state: PedestrianState { id, position, velocity },
            age,
        }
    }

    #[test]
    fn disabled_is_no_stage_and_bad_fields_are_named() {
        assert!(PassiveSafety::new(&PassiveSafetyConfig::default(), 0.1, 0.55).is_none());
        let bad = PassiveSafetyConfig {
            noise_sigmas: 2.0,
            ..PassiveSafetyConfig::default()
        };
        assert_eq!(bad.validate().unwrap_err().field(), Some("passive_safety.noise_sigmas"));
        let bad = PassiveSafetyConfig {
            max_speed: 0.0,
            ..PassiveSafetyConfig::default()
        };
        assert_eq!(bad.validate().unwrap_err().field(), Some("passive_safety.max_speed"));
    }

    #[test]
    fn a_pedestrian_ahead_slows_the_robot_to_the_gap_it_leaves() {
        // Speed reach 2 m/s, noise 0.1 m (margin 0.3), distance 0.55, observed 0.1 s ago at
        // x = 2: radius 0.5 + 2 tau, so the robot keeps x <= 2 - 1.05 - 2 tau, tightest at the
        // step's end (0.1 s): x <= 0.75, 7.5 m/s.
        let config = PassiveSafetyConfig {
            max_speed: 2.0,
            ..enabled(ReachModel::Speed)
        };
        let mut stage = PassiveSafety::new(&config, 0.1, 0.55).unwrap();
        let ahead = [seen(4, [2.0, 0.0], [0.0; 2], 0.1)];
        assert_eq!(stage.secure([0.0, 0.0, 0.0], 7.0, 0.0, 0.1, &ahead), None);
        let v = stage.secure([0.0, 0.0, 0.0], 8.0, 0.0, 0.1, &ahead).unwrap();
        assert!(v <= 7.5 && v > 7.499, "{v}");
        // Turned away by the yaw rate (heading pi/2 after the step's turn), no need to slow.
        let turn = std::f64::consts::FRAC_PI_2 / 0.1;
        assert_eq!(stage.secure([0.0, 0.0, 0.0], 10.0, turn as f32, 0.1, &ahead), None);
        assert_eq!(stage.stats(), PassiveStats { slowed: 1, stopped: 0 });
        // Verdicts at the step's end: inside the grown radius 0.7, outside, not seen.
        assert_eq!(stage.verdict(4, [1.35, 0.0]), SetVerdict::Inside);
        assert_eq!(stage.verdict(4, [1.25, 0.0]), SetVerdict::Outside);
        assert_eq!(stage.verdict(5, [1.35, 0.0]), SetVerdict::Unobserved);
    }

    #[test]
    fn every_mode_s_set_is_checked_and_inside_any_is_inside() {
        // Two modes of one pedestrian 2 m ahead: standing, or walking at the robot at 5 m/s.
        // Acceleration reach with no bound beyond the noise margin (0.3 m): the walking mode's
        // disc is at x = 1.5 after 0.1 s, so the robot keeps x <= 1.5 - 0.85 at the step's
        // end: 6.5 m/s; the standing mode alone would allow 11.5 m/s.
        let config = PassiveSafetyConfig {
            max_acceleration: 0.0,
            velocity_error: 0.0,
            ..enabled(ReachModel::Acceleration)
        };
        let mut stage = PassiveSafety::new(&config, 0.1, 0.55).unwrap();
        let standing = seen(2, [2.0, 0.0], [0.0; 2], 0.0);
        let walking = seen(2, [2.0, 0.0], [-5.0, 0.0], 0.0);
        assert_eq!(stage.secure([0.0; 3], 11.0, 0.0, 0.1, &[standing]), None);
        let v = stage.secure([0.0; 3], 11.0, 0.0, 0.1, &[standing, walking]).unwrap();
        assert!(v <= 6.5 && v > 6.499, "{v}");
        assert_eq!(stage.verdict(2, [1.4, 0.0]), SetVerdict::Inside);
        assert_eq!(stage.verdict(2, [2.2, 0.0]), SetVerdict::Inside);
        assert_eq!(stage.verdict(2, [1.75, 0.5]), SetVerdict::Outside);
    }

    #[test]
    fn a_pedestrian_whose_set_reaches_the_robot_stops_it() {
        let config = PassiveSafetyConfig {
            max_acceleration: 30.0,
            velocity_error: 3.0,
            ..enabled(ReachModel::Acceleration)
        };
        let mut stage = PassiveSafety::new(&config, 0.0, 0.55).unwrap();
        // Walking at the robot from 0.8 m at 1.5 m/s, seen 0.1 s ago: extrapolated to 0.65 m,
        // radius 3 * 0.1 + 15 * 0.01 = 0.45 m: within 0.55 m of the robot already at the start.
        let walker = [seen(0, [0.8, 0.0], [-1.5, 0.0], 0.1)];
        assert_eq!(stage.secure([0.0, 0.0, 0.0], 1.0, 0.0, 0.1, &walker), Some(0.0));
        assert_eq!(stage.stats(), PassiveStats { slowed: 0, stopped: 1 });
    }
}
