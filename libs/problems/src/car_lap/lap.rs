//! The task and its closed loop: one lap, no contact, timed.

use std::time::Instant;

use mppi::step_single;
use mppi::{Backend, ConfigError, Controller, MppiConfig, Problem, SolveContext, SolveError, SolveLog};
use mppi_costs::ControlEffort;
use mppi_dynamics::KinematicBicycle;

use crate::car_lap::costs::{Obstacles, Progress, SpeedTracking, TrackBoundary};
use crate::car_lap::track::{Obstacle, Track};

/// Weights and shapes of the cost terms.
#[derive(Debug, Clone, PartialEq)]
pub struct Weights {
    /// Reward per metre of progress along the track.
    pub progress: f32,
    /// Weight of the squared speed error per point.
    pub speed: f32,
    /// Quadratic penalty near the edges (per m^2 and point).
    pub boundary: f32,
    /// Width of the band inside the edge limit where the boundary penalty starts (m).
    pub boundary_margin: f32,
    /// Quadratic penalty near obstacles (per m^2 and point).
    pub obstacle: f32,
    /// Gap to an obstacle below which its penalty starts (m).
    pub obstacle_margin: f32,
    /// Cost of each rollout point in contact (off the track or touching an obstacle).
    pub crash: f32,
    /// Control effort per channel (acceleration, steering angle).
    pub effort: [f32; 2],
}

/// Everything that defines the lap: track, obstacles, car, costs and controller.
#[derive(Debug, Clone, PartialEq)]
pub struct LapConfig {
    /// The track.
    pub track: Track,
    /// Static obstacles on the track.
    pub obstacles: Vec<Obstacle>,
    /// Radius of the disc around the car's reference point (rear axle) used for contact (m).
    pub robot_radius: f32,
    /// The bicycle's wheelbase (m).
    pub wheelbase: f32,
    /// Target speed (m/s).
    pub target_speed: f32,
    /// Cost weights.
    pub weights: Weights,
    /// The controller's settings; controls are (acceleration m/s^2, steering angle rad).
    pub mppi: MppiConfig,
    /// Give up after this long (s).
    pub time_limit: f32,
}

impl Default for LapConfig {
    /// A 52 m rounded-rectangle track 2 m wide with bends of 3.5 m radius, five obstacles of
    /// 0.3 m radius (on the right, top and left straights, on the centreline of the top-left
    /// bend and just before the finish), a 0.5 m wheelbase car of 0.2 m radius starting at
    /// rest, and K = 512, T = 30 (1.5 s) at 20 Hz.
    fn default() -> Self {
        let track = Track::new(5.0, 2.5, 3.5, 1.0);
        let bend = std::f32::consts::FRAC_PI_2 * track.corner_radius;
        // Arc lengths where the right, top and left straights and the top-left bend start.
        let right = track.half_x + bend;
        let top = right + 2.0 * track.half_y + bend;
        let top_left = top + 2.0 * track.half_x;
        let left = top_left + bend;
        let obstacles = [
            (right + 2.5, 0.45),
            (top + 5.0, -0.4),
            (top_left + 0.5 * bend, 0.0),
            (left + 3.0, -0.45),
            (track.length() - 3.0, 0.35),
        ]
        .map(|(s, offset)| Obstacle::on_track(&track, s, offset, 0.3))
        .to_vec();
        let mut mppi = MppiConfig::for_bounds(&[-3.0, -0.5], &[3.0, 0.5]);
        mppi.samples = 512;
        mppi.horizon = 30;
        mppi.dt = 0.05;
        mppi.temperature = 1.0;
        mppi.noise.sigma = vec![1.5, 0.2];
        mppi.seed = 7;
        Self {
            track,
            obstacles,
            robot_radius: 0.2,
            wheelbase: 0.5,
            target_speed: 3.0,
            weights: Weights {
                progress: 10.0,
                speed: 1.0,
                boundary: 200.0,
                boundary_margin: 0.3,
                obstacle: 200.0,
                obstacle_margin: 0.3,
                crash: 1000.0,
                effort: [0.01, 0.1],
            },
            mppi,
            time_limit: 40.0,
        }
    }
}

impl LapConfig {
    /// Largest |lateral offset| of the car's centre with its disc inside the edges (m).
    pub fn edge_limit(&self) -> f32 {
        self.track.half_width - self.robot_radius
    }

    /// The dynamics and the five cost terms.
    pub fn problem(&self) -> Result<Problem, ConfigError> {
        let w = &self.weights;
        Ok(Problem::new(KinematicBicycle::new(self.wheelbase)?)
            .with_cost(TrackBoundary {
                track: self.track,
                limit: self.edge_limit(),
                margin: w.boundary_margin,
                weight: w.boundary,
                crash: w.crash,
            })
            .with_cost(Progress {
                track: self.track,
                weight: w.progress,
                dt: self.mppi.dt,
            })
            .with_cost(Obstacles {
                obstacles: self.obstacles.clone(),
                robot_radius: self.robot_radius,
                margin: w.obstacle_margin,
                weight: w.obstacle,
                crash: w.crash,
            })
            .with_cost(SpeedTracking {
                target: self.target_speed,
                weight: w.speed,
            })
            .with_cost(ControlEffort {
                weights: w.effort.to_vec(),
            }))
    }

    /// The start: middle of the bottom straight, heading along the track, at rest.
    pub fn start(&self) -> [f32; 4] {
        let [x, y] = self.track.point_at(0.0, 0.0);
        [x, y, 0.0, 0.0]
    }

    /// The first contact at state `(x, y)`, if any.
    pub fn contact(&self, x: f32, y: f32) -> Option<Contact> {
        if !self.track.contains(x, y, self.robot_radius) {
            return Some(Contact::OffTrack);
        }
        self.obstacles
            .iter()
            .position(|o| o.clearance(x, y) < self.robot_radius)
            .map(Contact::Obstacle)
    }
}

/// What the car touched.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contact {
    /// The car's disc crossed a track edge.
    OffTrack,
    /// The car's disc touched obstacle `i`.
    Obstacle(usize),
}

/// The outcome of one lap attempt.
#[derive(Debug, Clone, PartialEq)]
pub struct LapResult {
    /// The lap was completed without contact.
    pub achieved: bool,
    /// Time to complete the lap (s), interpolated at the finish line; `None` if not completed.
    pub lap_time: Option<f32>,
    /// First contact and its time (s); the run stops there.
    pub contact: Option<(Contact, f32)>,
    /// Car states `(x, y, psi, v)`, one per control step from t = 0.
    pub states: Vec<[f32; 4]>,
    /// The controls applied (acceleration, steering angle), one per step.
    pub controls: Vec<[f32; 2]>,
    /// Nominal cost and wall time of each solve.
    pub solves: SolveLog,
    /// Smallest gap between the car's disc and any obstacle (m).
    pub min_obstacle_gap: f32,
    /// Smallest gap between the car's disc and a track edge (m).
    pub min_edge_gap: f32,
}

/// Drives one lap: solve, apply the first control through the same bicycle, repeat until the
/// lap is complete, the car touches something, or the time limit passes.
pub fn run_lap<B: Backend>(config: &LapConfig, backend: B) -> Result<LapResult, LapError> {
    let mut controller = Controller::new(config.mppi.clone(), config.problem()?, backend)?;
    let dt = config.mppi.dt;
    let track = &config.track;
    let mut x = config.start();
    let mut result = LapResult {
        achieved: false,
        lap_time: None,
        contact: None,
        states: vec![x],
        controls: Vec::new(),
        solves: SolveLog::default(),
        min_obstacle_gap: f32::INFINITY,
        min_edge_gap: f32::INFINITY,
    };
    let mut angle = track.angle(x[0], x[1]);
    let mut turned = 0.0f64;
    let steps = (config.time_limit / dt).ceil() as usize;
    for step in 0..steps {
        let started = Instant::now();
        let report = controller.solve(&SolveContext::new(step as f32 * dt, &x))?;
        result.solves.record(report.nominal_cost, started.elapsed());
        let u = [report.command()[0], report.command()[1]];
        step_single(controller.problem().dynamics(), &mut x, &u, dt);
        result.states.push(x);
        result.controls.push(u);
        let t = (step + 1) as f32 * dt;

        let edge_gap = config.track.half_width - track.lateral(x[0], x[1]).abs() - config.robot_radius;
        result.min_edge_gap = result.min_edge_gap.min(edge_gap);
        for o in &config.obstacles {
            result.min_obstacle_gap = result
                .min_obstacle_gap
                .min(o.clearance(x[0], x[1]) - config.robot_radius);
        }
        if let Some(contact) = config.contact(x[0], x[1]) {
            result.contact = Some((contact, t));
            break;
        }
        let next = track.angle(x[0], x[1]);
        let delta = (next - angle + std::f64::consts::PI).rem_euclid(std::f64::consts::TAU) - std::f64::consts::PI;
        angle = next;
        let before = turned;
        turned += delta;
        if turned >= std::f64::consts::TAU {
            // Linear interpolation of the crossing within the last step.
            let fraction = ((std::f64::consts::TAU - before) / delta) as f32;
            result.lap_time = Some(t - dt + fraction * dt);
            result.achieved = true;
            break;
        }
    }
    Ok(result)
}

/// Why a lap could not be run.
#[derive(Debug, Clone, PartialEq)]
pub enum LapError {
    /// The configuration is invalid.
    Config(ConfigError),
    /// A solve failed.
    Solve(SolveError),
}

impl std::fmt::Display for LapError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Self::Config(e) => write!(f, "{e}"),
            Self::Solve(e) => write!(f, "{e}"),
        }
    }
}

impl std::error::Error for LapError {}

impl From<ConfigError> for LapError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<SolveError> for LapError {
    fn from(e: SolveError) -> Self {
        Self::Solve(e)
    }
}
