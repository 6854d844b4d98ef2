//! What the replay planner sees of reactive pedestrians: the simulated samples, never the
//! recording.

mod common;

use common::{CROSSING, walker};
use mppi::AgentPredictions;
use mppi_ethucy::parse;
use mppi_ethucy::replay::{Perception, ReplayWorld};
use mppi_predictors::ConstantVelocity;
use mppi_social::crowd::CrowdConfig;
use mppi_social::driver::{RobotMotion, World};

#[test]
fn the_planner_sees_the_simulated_samples_not_the_recording() {
    // A walker along y = 0.05 at 1 m/s from x = -3, at the robot standing at the origin.
    let data = parse(&walker(1, 16, |t| [-3.0 + t, 0.05]), "walker", 0.4).unwrap();
    let predictor = ConstantVelocity { window: 1 };
    let perception = Perception {
        predictor: &predictor,
        history: 8,
    };
    let mut world = ReplayWorld::new(&data, &CROSSING, perception, &CrowdConfig::reactive(), 0.1);
    let standing = RobotMotion {
        position: [0.0, 0.0],
        velocity: [0.0, 0.0],
    };
    let mut agents = AgentPredictions::new();
    let mut truth = Vec::new();
    for k in 1..=28usize {
        let t = 0.1 * k as f64;
        world.advance(t, &standing);
        world.pedestrians(t, &mut truth);
        world.observe(k, t, &[t as f32], &mut agents).unwrap();
    }
    // The last sample was taken at 2.8 s (every 4 steps): the simulated position there,
    // off the recorded line y = 0.05.
    let seen = agents.current()[0].position;
    let simulated = truth[0].position.map(|c| c as f32);
    assert_eq!(seen, simulated);
    assert!((simulated[1] - 0.05).abs() > 0.05, "{simulated:?}");
}
