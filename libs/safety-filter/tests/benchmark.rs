//! The filter in the paper's episode loop.

use mppi_safety_filter::SafetyFilterConfig;
use mppi_safety_filter::benchmark::run_one;
use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::driver::{CommandFilter, FilterInput};
use mppi_social::episode::{Recording, run_episode_with_filter};
use mppi_social::scenario::{Level, generate};

#[test]
fn the_filter_prevents_vanilla_s_collision_on_medium_seed_0() {
    let config = BenchmarkConfig::paper();
    let scene = generate(Level::Medium, 0);
    let vanilla = config.method("vanilla").unwrap();
    let filter = SafetyFilterConfig::paper();
    let run = |f| {
        run_one(
            &config,
            vanilla,
            &scene,
            noise_seed(0, 0),
            f,
            mppi::SerialBackend::default(),
            Recording::default(),
        )
        .unwrap()
    };
    let (plain, none) = run(None);
    assert!(none.is_none());
    assert_eq!(plain.result.outcome, Outcome::Collision, "{:?}", plain.result);
    let (filtered, stats) = run(Some(&filter));
    let stats = stats.unwrap();
    assert_eq!(
        filtered.result.outcome,
        Outcome::Success,
        "{:?} {stats:?}",
        filtered.result
    );
    assert!(filtered.result.min_distance >= config.episode.collision_distance);
    assert!(stats.changed > 0 && stats.steps == filtered.result.steps);
    assert_eq!((stats.slack_steps, stats.fallbacks), (0, 0), "{stats:?}");
}

/// A hook's command is executed exactly: one unicycle step with that speed and yaw rate.
#[test]
fn a_returned_command_is_what_the_robot_executes() {
    struct Constant(Vec<[f64; 3]>);
    impl CommandFilter for Constant {
        fn filter(&mut self, input: &FilterInput<'_>) -> Option<[f64; 2]> {
            self.0.push(input.pose);
            Some([1.0, 0.5])
        }
    }
    let mut config = BenchmarkConfig::paper();
    config.episode.max_steps = 4;
    let scene = generate(Level::Easy, 0);
    let mut hook = Constant(Vec::new());
    let recording = Recording {
        trace: true,
        ..Recording::default()
    };
    let method = config.method("vanilla").unwrap();
    let episode = run_episode_with_filter(
        &config,
        method,
        &scene,
        0,
        mppi::SerialBackend::default(),
        recording,
        &mut hook,
    )
    .unwrap();
    let dt = f64::from(config.mppi.dt);
    let mut pose = [0.0f64, 0.0, 0.0];
    for (k, seen) in hook.0.iter().enumerate() {
        assert!(
            seen.iter().zip(&pose).all(|(a, b)| (a - b).abs() < 1e-12),
            "step {k}: {seen:?} vs {pose:?}"
        );
        let psi = pose[2] + 0.5 * dt;
        pose = [pose[0] + dt * psi.cos(), pose[1] + dt * psi.sin(), psi];
    }
    let end = episode.trace.unwrap().robot.last().copied().unwrap();
    assert!((end[0] - pose[0]).abs() < 1e-12 && (end[1] - pose[1]).abs() < 1e-12);
    assert_eq!(episode.result.steps, 4);
}

/// Each mode of a pedestrian is a pedestrian of the filter, with its own chord velocity to
/// its first prediction; one mode is one pedestrian, as before modes existed.
#[test]
fn every_mode_is_a_pedestrian_of_the_filter() {
    use mppi::{AgentPredictions, AgentState};
    use mppi_safety_filter::benchmark::pedestrians_of;
    let current = [
        AgentState::new(1.0, 2.0, 1.0, 0.0),
        AgentState::new(-3.0, 0.0, 0.0, 0.0),
    ];
    let mut agents = AgentPredictions::new();
    agents.reset(&[0.5], &current);
    fn input(agents: &AgentPredictions) -> FilterInput<'_> {
        FilterInput {
            step: 0,
            time: 0.0,
            dt: 0.1,
            pose: [0.0; 3],
            command: [0.0; 2],
            optimal: &[],
            agents,
        }
    }
    let mut out = Vec::new();
    pedestrians_of(&input(&agents), &mut out);
    assert_eq!(out.len(), 2);
    agents.set_modes(2);
    for (i, a) in current.iter().enumerate() {
        // Mode 0 walks +x at 1 m/s, mode 1 -y at 2 m/s, over the 0.5 s to the prediction.
        let c = a.position;
        agents.mode_mut(i, 0).0[0].position = [c[0] + 0.5, c[1]];
        agents.mode_mut(i, 1).0[0].position = [c[0], c[1] - 1.0];
    }
    pedestrians_of(&input(&agents), &mut out);
    let got: Vec<([f64; 2], [f64; 2])> = out.iter().map(|p| (p.position, p.velocity)).collect();
    assert_eq!(
        got,
        [
            ([1.0, 2.0], [1.0, 0.0]),
            ([1.0, 2.0], [0.0, -2.0]),
            ([-3.0, 0.0], [1.0, 0.0]),
            ([-3.0, 0.0], [0.0, -2.0]),
        ]
    );
}
