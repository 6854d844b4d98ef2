//! The episode driver on hand-made worlds: the fault rules on staged encounters, a backend
//! failure coming back as an error, and the step recording's JSON round trip.

use mppi::{AgentPredictions, Backend, ConfigError, Problem, RolloutJob, SerialBackend, SolveError};
use mppi_predictors::PredictError;
use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::driver::record::EpisodeRecording;
use mppi_social::driver::{
    CommandFilter, Driven, EpisodeError, FilterInput, NoFilter, PedestrianState, Setup, Sighting, World, drive,
};
use mppi_social::episode::{Recording, run_episode};
use mppi_social::scenario::{Level, generate};

/// One pedestrian walking at a constant velocity from `start`; the robot at the origin heading
/// along +x to `goal`, blind (the planner sees no one).
struct Encounter {
    start: [f64; 2],
    velocity: [f64; 2],
    goal: [f64; 2],
}

impl World for Encounter {
    fn start_pose(&self) -> [f64; 3] {
        [0.0, 0.0, 0.0]
    }
    fn goal(&self) -> [f64; 2] {
        self.goal
    }
    fn max_steps(&self) -> usize {
        100
    }
    fn observe(&mut self, _: usize, _: f64, times: &[f32], agents: &mut AgentPredictions) -> Result<(), PredictError> {
        agents.reset(times, &[]);
        Ok(())
    }
    fn pedestrians(&self, time: f64, out: &mut Vec<PedestrianState>) {
        let [x, y] = self.start;
        let [vx, vy] = self.velocity;
        *out = vec![PedestrianState {
            id: 7,
            position: [x + vx * time, y + vy * time],
            velocity: self.velocity,
        }];
    }
    fn first_seen(&self, _: usize) -> Option<f64> {
        Some(0.0)
    }
    fn sightings(&self, out: &mut Vec<Sighting>) {
        out.clear();
    }
}

/// Keeps the robot standing: speed and yaw rate zero at every step.
struct Stand;

impl CommandFilter for Stand {
    fn filter(&mut self, _: &FilterInput<'_>) -> Option<[f64; 2]> {
        Some([0.0, 0.0])
    }
}

fn drive_vanilla(world: &mut Encounter, filter: &mut dyn CommandFilter) -> Driven {
    let config = BenchmarkConfig::paper();
    let setup = Setup {
        config: &config,
        method: config.method("vanilla").unwrap(),
        noise_seed: 1,
    };
    drive(&setup, world, SerialBackend::default(), filter, &mut []).unwrap()
}

#[test]
fn a_robot_driving_into_a_standing_pedestrian_is_at_fault() {
    let mut world = Encounter {
        start: [3.0, 0.0],
        velocity: [0.0, 0.0],
        goal: [8.0, 0.0],
    };
    let driven = drive_vanilla(&mut world, &mut NoFilter);
    assert_eq!(driven.result.outcome, Outcome::Collision);
    let contact = driven.result.metrics.contact.expect("a collision has a contact");
    assert_eq!(contact.pedestrian, 7);
    assert!(contact.robot_speed > 0.1, "{contact:?}");
    assert!(contact.at_fault_by_speed() && contact.at_fault_by_velocity() && contact.at_fault());
    // The last step's end is the contact: centre distance under 0.55 m.
    let end = driven.trajectory.last().unwrap();
    assert!((3.0 - end[0]).hypot(end[1]) < 0.55);
    assert!(!contact.just_seen(), "seen since t = 0, contact at {}", contact.time);
}

#[test]
fn a_pedestrian_walking_into_a_standing_robot_is_not_its_fault() {
    let mut world = Encounter {
        start: [3.0, 0.0],
        velocity: [-1.0, 0.0],
        goal: [8.0, 0.0],
    };
    let driven = drive_vanilla(&mut world, &mut Stand);
    assert_eq!(driven.result.outcome, Outcome::Collision);
    let contact = driven.result.metrics.contact.unwrap();
    assert_eq!(contact.robot_speed, 0.0);
    assert!(!contact.at_fault_by_speed() && !contact.at_fault_by_velocity() && !contact.at_fault());
    // 3 m at 1 m/s down to 0.55 m: the first step end after 2.45 s.
    // (dt is the f32 0.1.)
    assert!((contact.time - 2.5).abs() < 1e-6, "{}", contact.time);
    // Every step was frozen 8 m from the goal.
    assert_eq!(driven.result.metrics.freezing, 1.0);
    assert!(driven.result.metrics.stopped_at_end);
}

/// A backend whose every evaluation fails, as a lost GPU device would.
struct Broken(SerialBackend);

impl Backend for Broken {
    fn name(&self) -> &str {
        "broken"
    }
    fn prepare(&mut self, problem: &Problem, samples: usize, horizon: usize) -> Result<(), ConfigError> {
        self.0.prepare(problem, samples, horizon)
    }
    fn evaluate(&mut self, _: &RolloutJob<'_>, _: &mut [f32]) -> Result<(), SolveError> {
        Err(SolveError::Backend {
            backend: "broken".into(),
            message: "device lost".into(),
        })
    }
}

#[test]
fn a_backend_failure_is_returned_as_an_episode_error() {
    let config = BenchmarkConfig::paper();
    let scene = generate(Level::Easy, 0);
    let method = config.method("pgif").unwrap();
    let backend = Broken(SerialBackend::default());
    let err = run_episode(&config, method, &scene, noise_seed(0, 0), backend, Recording::default()).unwrap_err();
    assert!(
        matches!(
            &err,
            EpisodeError::Solve {
                step: 0,
                source: SolveError::Backend { .. }
            }
        ),
        "{err:?}"
    );
    let message = err.to_string();
    assert!(
        message.contains("step 0") && message.contains("device lost"),
        "{message}"
    );
}

#[test]
fn a_step_recording_round_trips_through_json() {
    let config = BenchmarkConfig::paper();
    let scene = generate(Level::Medium, 2);
    let recording = Recording::every_step(128);
    let method = config.method("pgif").unwrap();
    let seed = noise_seed(2, 0);
    let episode = run_episode(&config, method, &scene, seed, SerialBackend::default(), recording).unwrap();
    let recorded = episode.recording.expect("recorded");
    let parsed = EpisodeRecording::from_json(&recorded.to_json()).unwrap();
    assert_eq!(parsed, recorded);
    assert_eq!(recorded.format, mppi_social::driver::record::FORMAT);
    assert_eq!(recorded.steps.len(), episode.result.steps);
    assert_eq!(recorded.result.as_ref(), Some(&episode.result));
    let first = &recorded.steps[0];
    assert_eq!(first.robot, scene.robot_start);
    assert_eq!(first.pedestrians.len(), scene.pedestrians.len());
    assert_eq!(first.observed.len(), scene.pedestrians.len());
    assert_eq!(first.predicted[0].len(), config.mppi.horizon);
    assert_eq!(first.plan.len(), config.mppi.horizon);
    assert_eq!(first.rollouts.len(), config.mppi.samples.div_ceil(128));
    assert_eq!(first.rollout_costs.len(), first.rollouts.len());
    let solve = first.solve.expect("a finite solve");
    assert!(solve.min_cost <= solve.mean_cost && solve.effective_sample_size >= 1.0);
    let field = first.cost_field.as_ref().expect("a cost field");
    assert_eq!(field.values.len(), field.cells * field.cells);
    assert!(
        field.values.iter().flatten().any(|&v| v > 0.0),
        "no pedestrian cost near the start"
    );
    // A version-1 file (no rollout costs, statistics, weight scale or field) still reads.
    let mut v1: serde_json::Value = serde_json::from_str(&recorded.to_json()).unwrap();
    v1["format"] = "mppi-episode-recording/1".into();
    for step in v1["steps"].as_array_mut().unwrap() {
        for key in ["rollout_costs", "solve", "weight_scale", "cost_field"] {
            step.as_object_mut().unwrap().remove(key);
        }
    }
    let old = EpisodeRecording::from_json(&v1.to_string()).unwrap();
    assert_eq!(
        (old.steps[0].plan.as_slice(), old.steps[0].solve),
        (first.plan.as_slice(), None)
    );
    let end = recorded.end.as_ref().unwrap();
    assert!((end.time - episode.result.steps as f64 * 0.1).abs() < 1e-6);
    // Recording changes nothing.
    let plain = run_episode(
        &config,
        method,
        &scene,
        seed,
        SerialBackend::default(),
        Recording::default(),
    )
    .unwrap();
    let untimed = |mut r: mppi_social::driver::EpisodeResult| {
        r.step_ms.clear();
        r
    };
    assert_eq!(untimed(plain.result), untimed(episode.result));
}
