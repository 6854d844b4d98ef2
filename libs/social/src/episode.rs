//! The paper's simulator as a driver world ([`SceneWorld`]): one episode of a synthetic scene
//! ([`run_episode`]), its outcome and measurements, and what it records for the figures.

use mppi::{AgentPredictions, Backend, ConfigError};
use mppi_predictors::{MotionModel, PredictError};

use crate::config::{BenchmarkConfig, MethodConfig};
use crate::crowd::Crowd;
use crate::driver::record::{EpisodeRecording, Recorder};
use crate::driver::{
    CommandFilter, EpisodeError, EpisodeResult, Moved, NoFilter, PedestrianState, Planned, RobotMotion, Setup,
    Sighting, StepSink, World, drive,
};
use crate::figure_data::{EpisodeTrace, Heatmap, PlanningSnapshot};
use crate::perception::Observer;
use crate::scenario::{PedestrianMotion, Scene};

/// What to record besides the measurements.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Recording {
    /// Keep the robot and pedestrian traces.
    pub trace: bool,
    /// Take a planning snapshot (rollouts every `rollout_stride`, field) at this step.
    pub snapshot_step: Option<usize>,
    /// Stride of the recorded rollouts in the snapshot and the step recording.
    pub rollout_stride: usize,
    /// Record every step ([`crate::driver::record`]).
    pub steps: bool,
}

impl Recording {
    /// Every step recorded, with every `rollout_stride`-th rollout.
    pub fn every_step(rollout_stride: usize) -> Self {
        Self {
            steps: true,
            rollout_stride,
            ..Self::default()
        }
    }
}

/// An episode's measurements and what was recorded.
#[derive(Debug, Clone)]
pub struct Episode {
    /// The measurements.
    pub result: EpisodeResult,
    /// Robot and pedestrian traces, if recorded.
    pub trace: Option<EpisodeTrace>,
    /// The planning snapshot, if recorded and reached.
    pub snapshot: Option<PlanningSnapshot>,
    /// The step recording, if recorded.
    pub recording: Option<EpisodeRecording>,
}

impl Episode {
    /// The planning snapshot asked for by `--figure-step STEP` (`Recording::snapshot_step`);
    /// an error naming the option when the episode (`label`) ended before that step, instead
    /// of a figure silently missing.
    pub fn figure_snapshot(&mut self, step: usize, label: &str) -> Result<PlanningSnapshot, String> {
        self.snapshot.take().ok_or_else(|| {
            format!(
                "--figure-step {step}: the {label} episode ended after {} steps; give a step below that",
                self.result.steps
            )
        })
    }
}

/// The scene's pedestrians as the oracle's exact motion models.
pub fn motion_models(scene: &Scene) -> Vec<MotionModel> {
    scene.pedestrians.iter().map(PedestrianMotion::model).collect()
}

/// A paper scene as a driver [`World`]: the robot starts at the scene's start, the
/// pedestrians follow their motion models (or, with `[crowd] mode = "reactive"`, keep their
/// scripted velocity as the preferred one of a [`Crowd`]), the planner sees them through an
/// [`Observer`] (the oracle or noisy observations of their true positions) and knows every
/// one from the start.
pub struct SceneWorld<'a> {
    scene: &'a Scene,
    observer: Observer,
    max_steps: usize,
    /// The reactive pedestrians and the time they are at.
    crowd: Option<(Crowd, f64)>,
    /// The last observations of the latest observe.
    sightings: Vec<Sighting>,
}

impl<'a> SceneWorld<'a> {
    /// The world of `scene` under `config`'s perception, pedestrian mode and step limit, with
    /// the observation noise of planner noise seed `noise_seed`; reactive pedestrians need a
    /// perception predictor (they have no exact future for the oracle to give).
    pub fn new(config: &BenchmarkConfig, scene: &'a Scene, noise_seed: u64) -> Result<Self, ConfigError> {
        let reactive = config.crowd.is_reactive();
        if reactive && config.perception.is_oracle() {
            let reason = "needs a [perception] predictor: reactive pedestrians have no exact future";
            return Err(ConfigError::invalid("crowd.mode", "reactive", reason));
        }
        let dt = f64::from(config.mppi.dt);
        let mut world = Self {
            scene,
            observer: Observer::new(&config.perception, motion_models(scene), noise_seed, dt)?,
            max_steps: config.episode.max_steps,
            crowd: None,
            sightings: Vec::new(),
        };
        if reactive {
            let mut start = Vec::new();
            world.scripted(0.0, &mut start);
            world.crowd = Some((Crowd::new(&config.crowd, start), 0.0));
        }
        Ok(world)
    }

    /// The scripted pedestrians at `time`.
    fn scripted(&self, time: f64, out: &mut Vec<PedestrianState>) {
        out.clear();
        out.extend(self.observer.models().iter().enumerate().map(|(id, m)| {
            let (position, velocity) = m.state_at(time);
            PedestrianState { id, position, velocity }
        }));
    }
}

impl World for SceneWorld<'_> {
    fn start_pose(&self) -> [f64; 3] {
        self.scene.robot_start
    }

    fn goal(&self) -> [f64; 2] {
        self.scene.goal
    }

    fn max_steps(&self) -> usize {
        self.max_steps
    }

    fn observe(
        &mut self,
        step: usize,
        now: f64,
        times: &[f32],
        agents: &mut AgentPredictions,
    ) -> Result<(), PredictError> {
        let current: Option<Vec<[f64; 2]>> = self
            .crowd
            .as_ref()
            .map(|(c, _)| c.pedestrians().iter().map(|p| p.position).collect());
        self.observer.fill_from(step, now, times, agents, current.as_deref())?;
        self.observer.sightings(now, &mut self.sightings);
        Ok(())
    }

    /// Steps the crowd, if reactive; each pedestrian prefers its scripted velocity at the
    /// step's start.
    fn advance(&mut self, time: f64, robot: &RobotMotion) {
        let models = self.observer.models();
        if let Some((crowd, at)) = &mut self.crowd {
            let from = *at;
            crowd.step(robot, time - from, |p| models[p.id].state_at(from).1);
            *at = time;
        }
    }

    fn pedestrians(&self, time: f64, out: &mut Vec<PedestrianState>) {
        match &self.crowd {
            Some((crowd, _)) => {
                out.clear();
                out.extend_from_slice(crowd.pedestrians());
            }
            None => self.scripted(time, out),
        }
    }

    fn first_seen(&self, _id: usize) -> Option<f64> {
        Some(0.0)
    }

    fn sightings(&self, out: &mut Vec<Sighting>) {
        out.clone_from(&self.sightings);
    }
}

/// Runs `method` on `scene` with planner noise seed `noise_seed`, with `backend`.
pub fn run_episode<B: Backend>(
    config: &BenchmarkConfig,
    method: &MethodConfig,
    scene: &Scene,
    noise_seed: u64,
    backend: B,
    recording: Recording,
) -> Result<Episode, EpisodeError> {
    run_episode_with_filter(config, method, scene, noise_seed, backend, recording, &mut NoFilter)
}

/// [`run_episode`] with `filter` applied at every step between planning and moving; its time
/// counts as planning time.
pub fn run_episode_with_filter<B: Backend>(
    config: &BenchmarkConfig,
    method: &MethodConfig,
    scene: &Scene,
    noise_seed: u64,
    backend: B,
    recording: Recording,
    filter: &mut dyn CommandFilter,
) -> Result<Episode, EpisodeError> {
    let mut world = SceneWorld::new(config, scene, noise_seed)?;
    let dt = f64::from(config.mppi.dt);
    let title = format!("{} on {} seed {}", method.name, scene.level, scene.seed);
    let mut trace = recording.trace.then(|| TraceSink::new(title.clone(), scene.goal, dt));
    let mut snapshot = recording.snapshot_step.map(|step| SnapshotSink {
        method,
        scene,
        step,
        stride: recording.rollout_stride,
        snapshot: None,
    });
    let mut recorder = recording.steps.then(|| {
        let title = format!("{title}, noise seed {noise_seed}");
        let distance = config.episode.collision_distance;
        Recorder::new(title, dt, scene.goal, distance, recording.rollout_stride)
    });
    let mut sinks: Vec<&mut dyn StepSink> = Vec::new();
    sinks.extend(trace.as_mut().map(|s| s as &mut dyn StepSink));
    sinks.extend(snapshot.as_mut().map(|s| s as &mut dyn StepSink));
    sinks.extend(recorder.as_mut().map(|s| s as &mut dyn StepSink));
    let setup = Setup {
        config,
        method,
        noise_seed,
    };
    let result = drive(&setup, &mut world, backend, filter, &mut sinks)?.result;
    drop(sinks);
    Ok(Episode {
        trace: trace.map(|t| t.finish(&result, dt)),
        snapshot: snapshot.and_then(|s| s.snapshot),
        recording: recorder.map(|r| r.finish(&result)),
        result,
    })
}

/// Keeps the robot's and pedestrians' positions for [`EpisodeTrace`].
struct TraceSink {
    trace: EpisodeTrace,
}

impl TraceSink {
    fn new(title: String, goal: [f64; 2], dt: f64) -> Self {
        Self {
            trace: EpisodeTrace {
                title,
                robot: Vec::new(),
                pedestrians: Vec::new(),
                goal,
                outcome: String::new(),
                dt,
            },
        }
    }

    fn finish(mut self, result: &EpisodeResult, dt: f64) -> EpisodeTrace {
        self.trace.outcome = format!(
            "{} after {} steps ({:.1} s)",
            result.outcome.as_str(),
            result.steps,
            result.steps as f64 * dt
        );
        self.trace
    }
}

impl StepSink for TraceSink {
    fn start(&mut self, _time: f64, pose: [f64; 3], pedestrians: &[PedestrianState]) {
        self.trace.robot = vec![[pose[0], pose[1]]];
        self.trace.pedestrians = pedestrians.iter().map(|p| vec![p.position]).collect();
    }

    fn moved(&mut self, view: &Moved<'_>) {
        self.trace.robot.push([view.pose[0], view.pose[1]]);
        for (t, p) in self.trace.pedestrians.iter_mut().zip(view.pedestrians) {
            t.push(p.position);
        }
    }
}

/// Takes the [`PlanningSnapshot`] of one step.
struct SnapshotSink<'a> {
    method: &'a MethodConfig,
    scene: &'a Scene,
    step: usize,
    stride: usize,
    snapshot: Option<PlanningSnapshot>,
}

impl StepSink for SnapshotSink<'_> {
    fn rollout_stride(&self) -> Option<usize> {
        Some(self.stride)
    }

    fn planned(&mut self, view: &Planned<'_>) {
        if view.step == self.step
            && let Some(report) = view.report
        {
            self.snapshot = Some(planning_snapshot(
                self.method,
                self.scene,
                view.step,
                view.time,
                view.pose,
                report,
                view.agents,
            ));
        }
    }
}

/// The paper's Fig. 1 data at one planning step: rollouts, the chosen trajectory, the
/// pedestrians with their predictions, and the PGIF field at the first prediction step.
fn planning_snapshot(
    method: &MethodConfig,
    scene: &Scene,
    step: usize,
    now: f64,
    pose: [f64; 3],
    report: &mppi::SolveReport,
    agents: &AgentPredictions,
) -> PlanningSnapshot {
    let xy = |s: &[f32]| [f64::from(s[0]), f64::from(s[1])];
    let rollouts = report
        .recorded_rollouts()
        .map(|(_, points)| points.map(xy).collect())
        .collect();
    let chosen = (0..report.points()).map(|t| xy(report.trajectory_point(t))).collect();
    let pgif = mppi_costs::PgifConfig {
        weight: 1.0,
        ..mppi_costs::PgifConfig::paper()
    }
    .build()
    .expect("paper parameters are valid");
    let fields: Vec<_> = agents
        .current()
        .iter()
        .map(|a| pgif.field(a.position, a.velocity))
        .collect();
    let field = Heatmap::from_fn(-1.0..16.0, -5.0..5.0, 170, 100, |x, y| {
        fields
            .iter()
            .map(|f| f64::from(mppi_costs::Pgif::value(f, x as f32, y as f32)))
            .sum()
    });
    let f64s = |p: [f32; 2]| [f64::from(p[0]), f64::from(p[1])];
    PlanningSnapshot {
        title: format!(
            "{} on {} seed {}, step {step} (t = {now:.1} s)",
            method.name, scene.level, scene.seed
        ),
        robot: pose,
        goal: scene.goal,
        rollouts,
        chosen,
        pedestrians: agents.current().iter().map(|a| f64s(a.position)).collect(),
        pedestrian_velocities: agents.current().iter().map(|a| f64s(a.velocity)).collect(),
        predictions: (0..agents.len())
            .map(|i| agents.agent(i).iter().map(|a| f64s(a.position)).collect())
            .collect(),
        field,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::crowd::CrowdConfig;
    use crate::scenario::{Level, LinearPedestrian};
    use mppi_predictors::ConstantVelocity;

    /// One walker heading down the line x = 0.05 at 1 m/s, from 3 m away, at a robot standing
    /// at the origin (5 cm off its line: ORCA stalls in an exactly symmetric meeting).
    fn head_on() -> Scene {
        let walker = PedestrianMotion::Linear(LinearPedestrian {
            x0: 0.05,
            y0: 3.0,
            vx: 0.0,
            vy: -1.0,
        });
        Scene::on_course(Level::Easy, 0, vec![walker])
    }

    /// The walker's positions over 6 s with the robot standing at the origin, and where the
    /// planner then sees it.
    fn walk_past_a_standing_robot(config: &BenchmarkConfig) -> (Vec<[f64; 2]>, [f32; 2]) {
        let scene = head_on();
        let mut world = SceneWorld::new(config, &scene, 7).unwrap();
        let robot = RobotMotion {
            position: [0.0, 0.0],
            velocity: [0.0, 0.0],
        };
        let mut out = Vec::new();
        let mut agents = AgentPredictions::new();
        let path = (1..=60)
            .map(|k| {
                let t = 0.1 * f64::from(k);
                world.advance(t, &robot);
                world.pedestrians(t, &mut out);
                world.observe(k as usize, t, &[t as f32], &mut agents).unwrap();
                out[0].position
            })
            .collect();
        (path, agents.current()[0].position)
    }

    fn reactive(observation_noise: f64) -> BenchmarkConfig {
        let mut config = BenchmarkConfig::paper();
        config.perception.predictor = Some(Box::new(ConstantVelocity { window: 3 }));
        config.perception.observation_noise = observation_noise;
        config.crowd = CrowdConfig::reactive();
        config
    }

    #[test]
    fn a_reactive_walker_steps_aside_for_a_standing_robot_and_a_scripted_one_does_not() {
        let nearest = |path: &[[f64; 2]]| path.iter().map(|p| p[0].hypot(p[1])).fold(f64::INFINITY, f64::min);
        let (scripted, _) = walk_past_a_standing_robot(&BenchmarkConfig::paper());
        assert!(nearest(&scripted) < 0.1 && scripted.iter().all(|p| p[0] == 0.05));
        let (walked, seen) = walk_past_a_standing_robot(&reactive(0.0));
        let aside = walked.iter().map(|p| (p[0] - 0.05).abs()).fold(0.0, f64::max);
        assert!(nearest(&walked) >= 0.55 - 1e-3, "{}", nearest(&walked));
        assert!(
            aside > 0.3 && walked[59][1] < -1.0,
            "aside {aside}, ended {:?}",
            walked[59]
        );
        // Noiseless observations are the simulated positions, not the script's.
        assert_eq!(seen, walked[59].map(|c| c as f32));
        // With noise, the planner sees the simulated position plus the stated draw.
        let (noisy, seen) = walk_past_a_standing_robot(&reactive(0.1));
        assert_eq!(noisy, walked);
        let off = (f64::from(seen[0]) - noisy[59][0]).hypot(f64::from(seen[1]) - noisy[59][1]);
        assert!(off > 0.0 && off < 0.6, "{off}");
    }

    #[test]
    fn reactive_episodes_repeat_and_pedestrians_leave_their_script_without_overlapping() {
        let config = reactive(0.1);
        let scene = crate::scenario::generate(Level::Hard, 3);
        let pgif = config.method("pgif").unwrap();
        let run = || {
            let recording = Recording {
                trace: true,
                ..Recording::default()
            };
            run_episode(&config, pgif, &scene, 11, mppi::SerialBackend::default(), recording).unwrap()
        };
        let (a, b) = (run(), run());
        let (ta, tb) = (a.trace.unwrap(), b.trace.unwrap());
        assert_eq!((ta.robot.clone(), ta.pedestrians.clone()), (tb.robot, tb.pedestrians));
        // Some pedestrian left its script (the robot is in the way of at least one of seven).
        let models = motion_models(&scene);
        let off_script = ta.pedestrians.iter().zip(&models).any(|(track, m)| {
            track.iter().enumerate().any(|(k, p)| {
                let (q, _) = m.state_at(0.1 * k as f64);
                (p[0] - q[0]).hypot(p[1] - q[1]) > 0.05
            })
        });
        assert!(off_script);
        // Scripted, two of the seven pass within 6 cm of each other; reactive, no two ever
        // overlap.
        let script_closest = (0..ta.robot.len())
            .map(|k| closest_pair(&models.iter().map(|m| m.state_at(0.1 * k as f64).0).collect::<Vec<_>>()))
            .fold(f64::INFINITY, f64::min);
        let crowd_closest = (0..ta.robot.len())
            .map(|k| closest_pair(&ta.pedestrians.iter().map(|p| p[k]).collect::<Vec<_>>()))
            .fold(f64::INFINITY, f64::min);
        let apart = 2.0 * config.crowd.pedestrian_radius - 1e-3;
        assert!(
            script_closest < 0.1 && crowd_closest >= apart,
            "scripted {script_closest} m, reactive {crowd_closest} m"
        );
    }

    /// The smallest distance between two of `positions`.
    fn closest_pair(positions: &[[f64; 2]]) -> f64 {
        let pairs = positions
            .iter()
            .enumerate()
            .flat_map(|(i, a)| positions[i + 1..].iter().map(move |b| (a[0] - b[0]).hypot(a[1] - b[1])));
        pairs.fold(f64::INFINITY, f64::min)
    }

    #[test]
    fn reactive_pedestrians_need_a_predictor() {
        let mut config = BenchmarkConfig::paper();
        config.crowd = CrowdConfig::reactive();
        let scene = head_on();
        let err = SceneWorld::new(&config, &scene, 0).err().unwrap();
        assert_eq!(err.field(), Some("crowd.mode"));
        assert!(SceneWorld::new(&reactive(0.1), &scene, 0).is_ok());
    }
}
