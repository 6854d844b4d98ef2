//! The passive-safety stage in the replay: the world passes each pedestrian's last annotation
//! and its age, and a config's `[passive_safety]` section switches the stage on.

mod common;

use common::{CROSSING, walker};
use ethucy::methods::{NamedConfig, select};
use ethucy::parse;
use ethucy::replay::{Perception, ReplayWorld, run_replay};
use mppi::{AgentPredictions, SerialBackend};
use mppi_predictors::ConstantVelocity;
use social_nav::config::BenchmarkConfig;
use social_nav::crowd::CrowdConfig;
use social_nav::driver::passive::SetVerdict;
use social_nav::driver::{NoFilter, PassiveSafetyConfig, Sighting, World};
use social_nav::episode::Outcome;

const CV: ConstantVelocity = ConstantVelocity { window: 1 };

fn perception() -> Perception<'static> {
    Perception {
        predictor: &CV,
        history: 8,
    }
}

/// A walker along +y at 1.2 m/s through (5, `offset` + 1.2 (t - `meet`)), annotated every
/// 0.4 s.
fn crossing_walker(meet: f64, offset: f64) -> String {
    walker(1, 100, |t| [5.0, offset + 1.2 * (t - meet)])
}

#[test]
fn a_sighting_is_the_last_annotation_with_its_age() {
    let data = parse(&crossing_walker(5.0, 0.0), "walker", 0.4).unwrap();
    let mut world = ReplayWorld::new(&data, &CROSSING, perception(), &CrowdConfig::default(), 0.1);
    let mut agents = AgentPredictions::new();
    let mut seen = Vec::new();
    for (step, age) in [(0, 0.0), (1, 0.1), (3, 0.3), (4, 0.0), (6, 0.2)] {
        let now = 0.1 * step as f64;
        world.observe(step, now, &[(now + 0.1) as f32], &mut agents).unwrap();
        world.sightings(&mut seen);
        let Sighting {
            id,
            position,
            velocity,
            age: got,
        } = seen[0];
        assert_eq!((seen.len(), id), (1, 0));
        assert!((got - age).abs() < 1e-6, "step {step}: age {got}");
        // The annotation at now - age.
        let at = now - age;
        assert!((position[1] - 1.2 * (at - 5.0)).abs() < 1e-5, "{position:?}");
        // Seen once at the start: estimated standing; later, walking at 1.2 m/s.
        let expected = if step < 4 { 0.0 } else { 1.2 };
        assert!((velocity[1] - expected).abs() < 1e-4, "step {step}: {velocity:?}");
    }
}

#[test]
fn the_config_section_switches_the_stage_on_in_the_replay() {
    let mut guarded = BenchmarkConfig::paper();
    guarded.passive_safety = PassiveSafetyConfig {
        enabled: true,
        ..PassiveSafetyConfig::default()
    };
    let mut configs = NamedConfig::presets();
    configs.push(NamedConfig {
        name: "passive".into(),
        config: guarded,
    });
    let labels = ["vanilla@paper".to_string(), "vanilla@passive".to_string()];
    let methods = select(&configs, &labels).unwrap();
    let run = |k: usize, data: &ethucy::Dataset| {
        let backend = SerialBackend::default();
        run_replay(
            &methods[k],
            data,
            &CROSSING,
            perception(),
            0,
            backend,
            &mut NoFilter,
            &mut [],
        )
        .unwrap()
    };
    // The walker reaches the robot's line at x = 5 when vanilla does (filter.rs's encounter).
    let free = run(0, &parse(&crossing_walker(0.0, 50.0), "far", 0.4).unwrap());
    let k = free.trajectory.iter().position(|p| p[0] >= 5.0).unwrap();
    let data = parse(&crossing_walker(k as f64 * 0.1, 0.0), "walker", 0.4).unwrap();
    let (plain, staged) = (run(0, &data), run(1, &data));
    assert_eq!(plain.result.episode.outcome, Outcome::Collision);
    let hit = plain.result.episode.metrics.contact.unwrap();
    assert!(hit.robot_speed > 0.1 && hit.passive.is_none(), "{hit:?}");
    let metrics = &staged.result.episode.metrics;
    let stats = metrics.passive.expect("the stage ran");
    assert!(stats.slowed + stats.stopped > 0, "{stats:?}");
    if let Some(c) = metrics.contact {
        assert!(c.robot_speed <= 0.1 && c.passive == Some(SetVerdict::Inside), "{c:?}");
    }
}
