//! One episode loop for every world: observe, predict and solve, fall back on a solve with no
//! finite rollout cost, adapt the weight, filter the command (optional stage), slow it where
//! it could meet a pedestrian's reachable set ([`passive`], the config's `[passive_safety]`,
//! off by default), move the robot, move the pedestrians, then check collision and goal,
//! measuring as it goes.
//!
//! A [`World`] says what the robot observes now, where the pedestrians really are and when
//! each became observable; the paper's synthetic scenes
//! ([`crate::episode::SceneWorld`]) and the ETH/UCY replay are worlds. [`StepSink`]s see
//! every step (figure traces, planning snapshots, the JSON [`record`], which also asks for the
//! human cost [`field`] around the robot). Backend and prediction failures come back as an
//! [`EpisodeError`]; a solve whose every rollout cost is non-finite keeps the previous plan
//! and is counted. Every result carries the fair [`metrics`].

mod error;
pub mod field;
mod filter;
pub mod metrics;
mod motion;
mod outcome;
pub mod passive;
pub mod reach;
pub mod record;

use std::time::Instant;

use mppi::{AgentPredictions, Backend, Controller, SolveContext, SolveReport};
use mppi_predictors::PredictError;
use serde::{Deserialize, Serialize};

pub use error::EpisodeError;
use field::{CostField, FieldGrid};
pub use filter::{CommandFilter, FilterInput, NoFilter};
use metrics::{Contact, MetricsMeter};
pub use motion::{applied_yaw_rate, robot_step};
pub use outcome::{EpisodeMeter, EpisodeResult, Outcome};
pub use passive::{PassiveSafety, PassiveSafetyConfig, Sighting};

use crate::adaptive::{ScaledTerm, adapt};
use crate::config::{BenchmarkConfig, MethodConfig};

/// A pedestrian at an instant: the one type of every world, crowd and recording. A world's
/// [`World::pedestrians`] are the true states; a [`Sighting`] holds one as the planner last
/// saw it (observed position, estimated velocity).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PedestrianState {
    /// The world's id of the pedestrian.
    pub id: usize,
    /// Centre (m).
    pub position: [f64; 2],
    /// Velocity (m/s).
    pub velocity: [f64; 2],
}

/// The robot after a move, as a world's pedestrians may see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RobotMotion {
    /// Centre (m).
    pub position: [f64; 2],
    /// The velocity of its last move (m/s).
    pub velocity: [f64; 2],
}

/// Where an episode happens: the robot's task, the planner's view and the pedestrians' truth.
pub trait World {
    /// Time of the first step (s).
    fn start_time(&self) -> f64 {
        0.0
    }
    /// The robot's pose at the start (x, y, heading).
    fn start_pose(&self) -> [f64; 3];
    /// The goal (m).
    fn goal(&self) -> [f64; 2];
    /// The step limit.
    fn max_steps(&self) -> usize;
    /// Fills `agents` with the planner's view at step `step`, time `now`: current states and
    /// predictions at `times` (s).
    fn observe(
        &mut self,
        step: usize,
        now: f64,
        times: &[f32],
        agents: &mut AgentPredictions,
    ) -> Result<(), PredictError>;
    /// Moves the pedestrians to `time`, the end of a step, after the robot moved to `robot`;
    /// called once per step before [`World::pedestrians`] at `time`. The default does
    /// nothing: pedestrians that are a function of time alone (scripted or recorded).
    fn advance(&mut self, _time: f64, _robot: &RobotMotion) {}
    /// Writes every pedestrian present at `time` into `out`, in id order (a world whose
    /// pedestrians react knows them at the start and at the time of its last
    /// [`World::advance`] only).
    fn pedestrians(&self, time: f64, out: &mut Vec<PedestrianState>);
    /// When pedestrian `id` first became observable (s), if known.
    fn first_seen(&self, id: usize) -> Option<f64>;
    /// Writes the last observation of every pedestrian in the planner's view of the latest
    /// [`World::observe`] into `out`: its position, estimated velocity and age at that
    /// observe's time (what the passive-safety stage grows the reachable sets from).
    fn sightings(&self, out: &mut Vec<Sighting>);
}

/// The planner of an episode: a config's MPPI settings and episode rules, one of its methods
/// (retargeted to the world's goal where needed) and the planner noise seed.
#[derive(Debug, Clone, Copy)]
pub struct Setup<'a> {
    /// MPPI settings (`mppi.dt` is the robot's step) and episode rules.
    pub config: &'a BenchmarkConfig,
    /// The method's costs.
    pub method: &'a MethodConfig,
    /// Planner noise seed.
    pub noise_seed: u64,
}

/// A step after its solve, before the filter.
#[derive(Debug, Clone, Copy)]
pub struct Planned<'a> {
    /// Planning step (0-based).
    pub step: usize,
    /// Time (s).
    pub time: f64,
    /// Robot pose (x, y, heading).
    pub pose: [f64; 3],
    /// The planner's view of the pedestrians.
    pub agents: &'a AgentPredictions,
    /// The solve's report; `None` when every rollout cost was non-finite.
    pub report: Option<&'a SolveReport>,
    /// The cost of every rollout of the solve's last iteration, by rollout index.
    pub rollout_costs: &'a [f32],
    /// The adaptive weight's scale the solve used; `None` with fixed weights.
    pub weight_scale: Option<f32>,
    /// The human cost around the robot, when a sink asked for it.
    pub cost_field: Option<&'a CostField>,
}

/// A step after the robot and the pedestrians moved.
#[derive(Debug, Clone, Copy)]
pub struct Moved<'a> {
    /// Planning step (0-based).
    pub step: usize,
    /// Time at the end of the step (s).
    pub time: f64,
    /// The executed command: speed and the yaw rate applied to the heading.
    pub command: [f64; 2],
    /// The command came from the filter.
    pub filtered: bool,
    /// Robot pose at the end of the step.
    pub pose: [f64; 3],
    /// The pedestrians present at the end of the step.
    pub pedestrians: &'a [PedestrianState],
}

/// An observer of the driven steps (figures, recordings); every method defaults to nothing.
pub trait StepSink {
    /// Stride of the rollouts the solve reports should record, if any.
    fn rollout_stride(&self) -> Option<usize> {
        None
    }
    /// The grid of the [`Planned::cost_field`] the sink wants, if any.
    fn cost_field(&self) -> Option<FieldGrid> {
        None
    }
    /// Before the first step: time, robot pose and pedestrians.
    fn start(&mut self, _time: f64, _pose: [f64; 3], _pedestrians: &[PedestrianState]) {}
    /// After each solve.
    fn planned(&mut self, _view: &Planned<'_>) {}
    /// After each move.
    fn moved(&mut self, _view: &Moved<'_>) {}
}

/// A driven episode: the measurements, the robot's positions (start first, one per step)
/// and the nearest pedestrian's centre distance after each step (infinite with none).
#[derive(Debug, Clone, PartialEq)]
pub struct Driven {
    /// The measurements, fair metrics included.
    pub result: EpisodeResult,
    /// Robot positions (m).
    pub trajectory: Vec<[f64; 2]>,
    /// Nearest centre distance after each step (m).
    pub nearest: Vec<f64>,
}

/// Runs one episode of `setup` in `world` with `backend`, `filter` between planning and
/// moving (its time counts as planning time) and `sinks` watching.
pub fn drive<B: Backend, W: World + ?Sized>(
    setup: &Setup<'_>,
    world: &mut W,
    backend: B,
    filter: &mut dyn CommandFilter,
    sinks: &mut [&mut dyn StepSink],
) -> Result<Driven, EpisodeError> {
    let mut run = Run::new(setup, world, backend, sinks)?;
    for step in 0..run.world.max_steps() {
        let started = Instant::now();
        let scale = run.plan(step)?;
        let filtered = run.filter(step, filter)?;
        run.secure()?;
        run.meter.planned(step, started, scale);
        if let Some(outcome) = run.advance(step, filtered) {
            run.meter.result.outcome = outcome;
            break;
        }
    }
    Ok(run.finish())
}

/// The state of a running episode.
struct Run<'a, 's, B: Backend, W: World + ?Sized> {
    setup: Setup<'a>,
    world: &'a mut W,
    sinks: &'a mut [&'s mut dyn StepSink],
    controller: Controller<B>,
    scaled: Option<ScaledTerm>,
    field: Option<FieldGrid>,
    dt: f64,
    agents: AgentPredictions,
    times: Vec<f32>,
    optimal: Vec<f32>,
    pose: [f64; 3],
    meter: EpisodeMeter,
    metrics: MetricsMeter,
    passive: Option<PassiveSafety>,
    sightings: Vec<Sighting>,
    pedestrians: Vec<PedestrianState>,
    trajectory: Vec<[f64; 2]>,
    nearest: Vec<f64>,
}

impl<'a, 's, B: Backend, W: World + ?Sized> Run<'a, 's, B, W> {
    fn new(
        setup: &Setup<'a>,
        world: &'a mut W,
        backend: B,
        sinks: &'a mut [&'s mut dyn StepSink],
    ) -> Result<Self, EpisodeError> {
        let config = setup.config;
        let mut mppi_config = config.mppi.clone();
        mppi_config.seed = setup.noise_seed;
        let dt = f64::from(mppi_config.dt);
        let built = setup.method.build()?;
        let mut controller = Controller::new(mppi_config, built.problem, backend)?;
        if let Some(stride) = sinks.iter().filter_map(|s| s.rollout_stride()).max() {
            controller.record_rollouts(stride.max(1));
        }
        let field = sinks.iter().find_map(|s| s.cost_field());
        let pose = world.start_pose();
        let max_steps = world.max_steps();
        let mut pedestrians = Vec::new();
        world.pedestrians(world.start_time(), &mut pedestrians);
        for s in sinks.iter_mut() {
            s.start(world.start_time(), pose, &pedestrians);
        }
        Ok(Self {
            setup: *setup,
            optimal: controller.nominal().to_vec(),
            controller,
            meter: EpisodeMeter::new(max_steps, built.scaled.is_some()),
            scaled: built.scaled,
            field,
            dt,
            agents: AgentPredictions::new(),
            times: Vec::with_capacity(config.mppi.horizon),
            pose,
            metrics: MetricsMeter::new(dt, config.episode.collision_distance),
            passive: PassiveSafety::new(
                &config.passive_safety,
                config.perception.observation_noise,
                config.episode.collision_distance,
            ),
            sightings: Vec::new(),
            pedestrians,
            trajectory: vec![[pose[0], pose[1]]],
            nearest: Vec::with_capacity(max_steps),
            world,
            sinks,
        })
    }

    fn now(&self, step: usize) -> f64 {
        self.world.start_time() + step as f64 * self.dt
    }

    /// Observes, solves and adapts the weight; returns the weight scale the solve used.
    fn plan(&mut self, step: usize) -> Result<Option<f32>, EpisodeError> {
        let now = self.now(step);
        self.times.clear();
        self.times.extend(
            self.controller
                .prediction_offsets()
                .map(|o| (now + f64::from(o)) as f32),
        );
        self.world
            .observe(step, now, &self.times, &mut self.agents)
            .map_err(|source| EpisodeError::Predict { step, source })?;
        let pose = self.pose;
        let state = [pose[0] as f32, pose[1] as f32, pose[2] as f32];
        let solved = match self
            .controller
            .solve(&SolveContext::new(now as f32, &state).with_agents(&self.agents))
        {
            Ok(_) => true,
            // Keep executing the previous plan, as a robot would, and count it.
            Err(e) if e.is_non_finite() => {
                self.meter.result.failed_solves += 1;
                false
            }
            Err(source) => return Err(EpisodeError::Solve { step, source }),
        };
        // Before `adapt`, so a scaled term is evaluated at the scale this solve used.
        let field = self.field.map(|grid| grid.evaluate(self.controller.problem(), pose));
        let scale = if solved {
            self.optimal.copy_from_slice(&self.controller.report().optimal);
            adapt(
                self.setup.method.adaptive_weight.as_ref(),
                self.scaled.as_ref(),
                &mut self.controller,
            )?
        } else {
            None
        };
        let report = solved.then(|| self.controller.report());
        let view = Planned {
            step,
            time: now,
            pose,
            agents: &self.agents,
            report,
            rollout_costs: self.controller.rollout_costs(),
            weight_scale: scale,
            cost_field: field.as_ref(),
        };
        for s in self.sinks.iter_mut() {
            s.planned(&view);
        }
        Ok(scale)
    }

    /// Runs `filter` on the planned command; true when it replaced the command.
    fn filter(&mut self, step: usize, filter: &mut dyn CommandFilter) -> Result<bool, EpisodeError> {
        let config = self.setup.config;
        let input = FilterInput {
            step,
            time: self.now(step),
            dt: self.dt,
            pose: self.pose,
            command: [
                f64::from(self.optimal[0]),
                applied_yaw_rate(&self.optimal, config.episode.heading_yaw_rates),
            ],
            optimal: &self.optimal,
            agents: &self.agents,
        };
        let Some([v, omega]) = filter.filter(&input) else {
            return Ok(false);
        };
        self.replace_first(v as f32, omega as f32)?;
        Ok(true)
    }

    /// Runs the passive-safety stage, if on, on the command about to execute: the speed it
    /// cannot keep is lowered, the yaw rate kept.
    fn secure(&mut self) -> Result<(), EpisodeError> {
        let Some(stage) = &mut self.passive else {
            return Ok(());
        };
        self.world.sightings(&mut self.sightings);
        let [speed, yaw_rate] = [self.optimal[0], self.optimal[1]];
        match stage.secure(self.pose, speed, yaw_rate, self.dt, &self.sightings) {
            Some(v) => self.replace_first(v, yaw_rate),
            None => Ok(()),
        }
    }

    /// Executes (`speed`, `yaw_rate`) as the first control, written back into the nominal
    /// unless the nominal is shifted between solves.
    fn replace_first(&mut self, speed: f32, yaw_rate: f32) -> Result<(), EpisodeError> {
        self.optimal[0] = speed;
        self.optimal[1] = yaw_rate;
        if !self.setup.config.mppi.shift_nominal {
            self.controller.set_nominal(&self.optimal)?;
        }
        Ok(())
    }

    /// Moves the robot and the pedestrians, measures, then checks collision and goal.
    fn advance(&mut self, step: usize, filtered: bool) -> Option<Outcome> {
        let (dt, rules) = (self.dt, &self.setup.config.episode);
        let yaw_rates = if filtered { 1 } else { rules.heading_yaw_rates };
        let from = self.pose;
        let to = robot_step(from, &self.optimal, dt, yaw_rates);
        self.meter.moved(from, to, dt);
        self.pose = to;
        self.trajectory.push([to[0], to[1]]);
        let later = self.now(step) + dt;
        let velocity = [(to[0] - from[0]) / dt, (to[1] - from[1]) / dt];
        let robot = RobotMotion {
            position: [to[0], to[1]],
            velocity,
        };
        self.world.advance(later, &robot);
        self.world.pedestrians(later, &mut self.pedestrians);
        let closest = closest(&self.pedestrians, [to[0], to[1]]);
        let nearest = closest.map_or(f64::INFINITY, |c| c.1);
        self.nearest.push(nearest);
        let result = &mut self.meter.result;
        result.min_distance = result.min_distance.min(nearest);
        let speed = (to[0] - from[0]).hypot(to[1] - from[1]) / dt;
        let goal = self.world.goal();
        let goal_distance = (to[0] - goal[0]).hypot(to[1] - goal[1]);
        self.metrics.step(speed, goal_distance, nearest);
        let view = Moved {
            step,
            time: later,
            command: [f64::from(self.optimal[0]), applied_yaw_rate(&self.optimal, yaw_rates)],
            filtered,
            pose: to,
            pedestrians: &self.pedestrians,
        };
        for s in self.sinks.iter_mut() {
            s.moved(&view);
        }
        if let Some((k, d)) = closest
            && d < rules.collision_distance
        {
            let p = self.pedestrians[k];
            self.metrics.collided(Contact {
                pedestrian: p.id,
                time: later,
                seen_for: later - self.world.first_seen(p.id).unwrap_or(later),
                robot_speed: speed,
                robot_velocity: velocity,
                pedestrian_velocity: p.velocity,
                offset: [p.position[0] - to[0], p.position[1] - to[1]],
                passive: self.passive.as_ref().map(|s| s.verdict(p.id, p.position)),
            });
            return Some(Outcome::Collision);
        }
        (goal_distance < rules.goal_tolerance).then_some(Outcome::Success)
    }

    fn finish(self) -> Driven {
        let mut result = self.meter.finish();
        result.metrics = self.metrics.finish();
        result.metrics.passive = self.passive.map(|s| s.stats());
        Driven {
            result,
            trajectory: self.trajectory,
            nearest: self.nearest,
        }
    }
}

/// Index (into `pedestrians`) and centre distance of the pedestrian nearest to `point`, the
/// first among ties; `None` with none.
fn closest(pedestrians: &[PedestrianState], point: [f64; 2]) -> Option<(usize, f64)> {
    let mut best: Option<(usize, f64)> = None;
    for (k, p) in pedestrians.iter().enumerate() {
        let d = (p.position[0] - point[0]).hypot(p.position[1] - point[1]);
        if best.is_none_or(|(_, b)| d < b) {
            best = Some((k, d));
        }
    }
    best
}
