//! The replay driver's command stages: the safety filter, and the passive-safety stage (the
//! world passes each pedestrian's last annotation and its age; a config's
//! `[passive_safety]` switches it on); and the truth the fair metrics read (pedestrian
//! velocities between annotations).

mod common;

use common::{CROSSING, walker};
use mppi::{AgentPredictions, SerialBackend};
use mppi_ethucy::benchmark::{ReplayScene, run_replays};
use mppi_ethucy::ground_truth::GroundTruth;
use mppi_ethucy::methods::{NamedConfig, ReplayMethod, select};
use mppi_ethucy::parse;
use mppi_ethucy::replay::{Perception, ReplayEpisode, ReplayWorld, run_replay};
use mppi_predictors::ConstantVelocity;
use mppi_safety_filter::SafetyFilterConfig;
use mppi_safety_filter::benchmark::{EpisodeFilter, TracedFilter};
use mppi_social::benchmark::Hooks;
use mppi_social::config::BenchmarkConfig;
use mppi_social::crowd::{CrowdConfig, PedestrianMode};
use mppi_social::driver::Outcome;
use mppi_social::driver::passive::SetVerdict;
use mppi_social::driver::{
    CommandFilter, NoFilter, PassiveSafetyConfig, PedestrianState, Planned, Sighting, StepSink, World,
};

const CV: ConstantVelocity = ConstantVelocity { window: 1 };

fn perception() -> Perception<'static> {
    Perception {
        predictor: &CV,
        history: 8,
    }
}

/// A walker along +y at 1.2 m/s through (5, `offset` + 1.2 `meet`) at time 0, annotated
/// every 0.4 s.
fn crossing_walker(meet: f64, offset: f64) -> String {
    walker(1, 100, |t| [5.0, offset + 1.2 * (t - meet)])
}

/// `method`'s episode of the crossing in `data`, with `filter`.
fn crossing(method: &ReplayMethod<'_>, data: &mppi_ethucy::Dataset, filter: &mut dyn CommandFilter) -> ReplayEpisode {
    let backend = SerialBackend::default();
    run_replay(method, data, &CROSSING, perception(), 0, backend, filter, &mut []).unwrap()
}

/// A recording whose walker crosses x = 5 when `method` does (found with the walker 50 m
/// away).
fn walker_meeting(method: &ReplayMethod<'_>) -> mppi_ethucy::Dataset {
    let free = crossing(
        method,
        &parse(&crossing_walker(0.0, 50.0), "far", 0.4).unwrap(),
        &mut NoFilter,
    );
    let k = free.trajectory.iter().position(|p| p[0] >= 5.0).unwrap();
    parse(&crossing_walker(k as f64 * 0.1, 0.0), "walker", 0.4).unwrap()
}

#[test]
fn the_safety_filter_runs_in_a_replay_episode() {
    let configs = NamedConfig::presets();
    let labels = vec!["vanilla@paper".to_string()];
    let vanilla = select(&configs, &labels).unwrap()[0];
    let run = |data: &mppi_ethucy::Dataset, filter: &mut dyn CommandFilter| crossing(&vanilla, data, filter);
    let data = walker_meeting(&vanilla);
    let plain = run(&data, &mut NoFilter);
    assert_eq!(plain.result.episode.outcome, Outcome::Collision, "{:?}", plain.result);
    let config = SafetyFilterConfig::paper();
    let mut filter = EpisodeFilter::new(&config).unwrap();
    let filtered = run(&data, &mut filter);
    // The filter saw every step and changed some commands.
    assert_eq!(filter.stats.steps, filtered.result.episode.steps);
    assert!(filter.stats.changed > 0, "{:?}", filter.stats);
    assert_ne!(
        filtered.result.episode.outcome,
        Outcome::Collision,
        "{:?}",
        filtered.result
    );
    assert!(filtered.result.episode.min_distance > plain.result.episode.min_distance);

    // Through the runner: a filtered method is its own row, labelled `+cbf`.
    let methods = [vanilla, vanilla.filtered(&config)];
    let scenes = [ReplayScene {
        name: "walker".into(),
        data: &data,
        scenarios: vec![CROSSING],
    }];
    let records = run_replays(&scenes, &methods, perception(), 1, Hooks::NONE).unwrap();
    assert_eq!(records[1].method, "vanilla@paper+cbf");
    assert_eq!(records[0].result.episode.outcome, plain.result.episode.outcome);
    assert_eq!(records[1].result.episode.steps, filtered.result.episode.steps);
}

/// Keeps the planner's current view of the pedestrians at every step.
#[derive(Default)]
struct PlannerView(Vec<Vec<[f64; 2]>>);

impl StepSink for PlannerView {
    fn planned(&mut self, view: &Planned<'_>) {
        let current = view.agents.current().iter();
        self.0.push(
            current
                .map(|a| [f64::from(a.position[0]), f64::from(a.position[1])])
                .collect(),
        );
    }
}

#[test]
fn the_replay_filter_uses_the_planners_view_never_the_recording_when_reactive() {
    let mut configs = NamedConfig::presets();
    let data = parse(&crossing_walker(3.0, 0.0), "walker", 0.4).unwrap();
    for mode in [PedestrianMode::Scripted, PedestrianMode::Reactive] {
        configs[0].config.crowd.mode = mode;
        let vanilla = select(&configs, &["vanilla@paper".to_string()]).unwrap()[0];
        let inner = EpisodeFilter::new(&SafetyFilterConfig::paper()).unwrap();
        let mut filter = TracedFilter {
            inner,
            used: Vec::new(),
        };
        let mut view = PlannerView::default();
        let backend = SerialBackend::default();
        run_replay(
            &vanilla,
            &data,
            &CROSSING,
            perception(),
            0,
            backend,
            &mut filter,
            &mut [&mut view],
        )
        .unwrap();
        let used: Vec<Vec<[f64; 2]>> = filter
            .used
            .iter()
            .map(|(_, p)| p.iter().map(|q| q.position).collect())
            .collect();
        assert_eq!(used, view.0, "{mode:?}");
        // The recording keeps the walker exactly on x = 5; reactive, it steps off the line
        // for the robot and the filter sees it there.
        let farthest = filter
            .used
            .iter()
            .flat_map(|(_, p)| p.iter().map(|q| (q.position[0] - 5.0).abs()))
            .fold(0.0, f64::max);
        assert_eq!(
            farthest > 0.0,
            mode == PedestrianMode::Reactive,
            "{mode:?}: {farthest} m"
        );
    }
}

#[test]
fn ground_truth_velocity_is_the_slope_of_the_annotations() {
    // Walker 1: (0, 0) at 0 s, (1, 0) at 0.4 s, (1, 2) at 0.8 s; walker 2 annotated once.
    let text = "0\t1\t0\t0\n0\t2\t5\t5\n10\t1\t1\t0\n20\t1\t1\t2\n";
    let data = parse(text, "inline", 0.4).unwrap();
    let truth = GroundTruth::new(&data);
    let (position, velocity) = truth.state(0, 0.2).unwrap();
    assert_eq!(position, [0.5, 0.0]);
    assert!((velocity[0] - 2.5).abs() < 1e-12 && velocity[1] == 0.0);
    let (position, velocity) = truth.state(0, 0.8).unwrap();
    assert_eq!(position, [1.0, 2.0]);
    assert!(velocity[0] == 0.0 && (velocity[1] - 5.0).abs() < 1e-12, "{velocity:?}");
    assert_eq!(truth.state(1, 0.0), Some(([5.0, 5.0], [0.0, 0.0])));
    assert_eq!(truth.state(0, 0.9), None);
    let p = truth.position(0, 0.6).unwrap();
    assert!((p[0] - 1.0).abs() < 1e-12 && (p[1] - 1.0).abs() < 1e-12, "{p:?}");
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
            state: PedestrianState { id, position, velocity },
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
    let data = walker_meeting(&methods[0]);
    let plain = crossing(&methods[0], &data, &mut NoFilter);
    let staged = crossing(&methods[1], &data, &mut NoFilter);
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
