//! Replay episodes: deterministic on a shared scene (twice, and on 1 vs 2 threads), scenario
//! placement from the data, retargeted methods, and a closed-loop encounter with a recorded
//! walker.

mod common;

use common::{CROSSING, walker};
use mppi::SerialBackend;
use mppi_ethucy::benchmark::{ReplayRecord, ReplayScene, run_replays, summarize};
use mppi_ethucy::ground_truth::GroundTruth;
use mppi_ethucy::methods::{NamedConfig, ReplayMethod, retarget, select};
use mppi_ethucy::replay::{Perception, run_replay};
use mppi_ethucy::scenarios::{ScenarioKind, ScenarioPlan, SceneGeometry, scenarios};
use mppi_ethucy::{load, parse};
use mppi_predictors::ConstantVelocity;
use mppi_social::benchmark::Hooks;
use mppi_social::driver::NoFilter;
use mppi_social::driver::Outcome;

/// A shared data file, relative to this package (tests only; the library never needs it).
macro_rules! shared {
    ($file:literal) => {
        concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/", $file)
    };
}

const CV: ConstantVelocity = ConstantVelocity { window: 1 };

fn perception() -> Perception<'static> {
    Perception {
        predictor: &CV,
        history: 8,
    }
}

fn labels(names: &[&str]) -> Vec<String> {
    names.iter().map(|s| s.to_string()).collect()
}

/// The records without the wall-clock planning times.
fn untimed(mut records: Vec<ReplayRecord>) -> Vec<ReplayRecord> {
    for r in &mut records {
        r.result.episode.step_ms.clear();
    }
    records
}

#[test]
fn replay_on_a_shared_scene_is_deterministic() {
    let data = load(shared!("crowds_zara01.txt"), 0.4).unwrap();
    let geometry = SceneGeometry::estimate(&data).unwrap();
    let plan = ScenarioPlan {
        windows: 2,
        ..ScenarioPlan::default()
    };
    let set = scenarios(&data, &geometry, ScenarioKind::Crossing, &plan).unwrap();
    assert_eq!(set.scenarios.len() + set.skipped, 2);
    let configs = NamedConfig::presets();
    let methods = select(&configs, &labels(&["vanilla@paper", "pgif@library-default"])).unwrap();
    let scenario = &set.scenarios[0];
    let run = || {
        run_replay(
            &methods[1],
            &data,
            scenario,
            perception(),
            7,
            SerialBackend::default(),
            &mut NoFilter,
            &mut [],
        )
        .unwrap()
    };
    let (a, b) = (run(), run());
    assert_eq!(a.trajectory, b.trajectory);
    assert_eq!(a.result.episode.outcome, b.result.episode.outcome);
    assert_eq!(a.trajectory.len(), a.result.episode.steps + 1);
    assert!(a.result.episode.steps > 10, "{:?}", a.result.episode.outcome);

    let scenes = [ReplayScene {
        name: "zara01".into(),
        data: &data,
        scenarios: set.scenarios.clone(),
    }];
    let one = untimed(run_replays(&scenes, &methods, perception(), 1, Hooks::NONE).unwrap());
    let two = untimed(run_replays(&scenes, &methods, perception(), 2, Hooks::NONE).unwrap());
    assert_eq!(one, two);
    assert_eq!(one.len(), 2 * set.scenarios.len());
    let summaries = summarize(&one);
    assert_eq!(summaries.len(), 2);
    assert!(summaries.iter().all(|s| s.stats.episodes == set.scenarios.len()));
}

#[test]
fn scenarios_follow_the_main_flow_and_start_free() {
    // zara flows along x, hotel along y (data README).
    for (file, axis) in [(shared!("crowds_zara01.txt"), 0), (shared!("biwi_hotel.txt"), 1)] {
        let data = load(file, 0.4).unwrap();
        let g = SceneGeometry::estimate(&data).unwrap();
        assert!(g.flow[axis] > 0.99 && g.flow_share > 0.9, "{file}: {g:?}");
        let plan = ScenarioPlan::default();
        let last = *data.frame_times.last().unwrap();
        let truth = GroundTruth::new(&data);
        for kind in ScenarioKind::ALL {
            let set = scenarios(&data, &g, kind, &plan).unwrap();
            assert_eq!(set.scenarios.len() + set.skipped, 100);
            assert!(set.scenarios.len() >= 90, "{file} {kind:?}: {} skipped", set.skipped);
            for s in &set.scenarios {
                assert!(s.start_time + s.max_steps as f64 * plan.dt <= last + 1e-9);
                assert!(truth.nearest(s.start_time, s.start) >= plan.free_radius);
                let d = [s.goal[0] - s.start[0], s.goal[1] - s.start[1]];
                let along = (d[0] * g.flow[0] + d[1] * g.flow[1]).abs() / s.distance();
                assert!(if kind == ScenarioKind::Along {
                    along > 0.999
                } else {
                    along < 1e-9
                });
                assert_eq!(s.max_steps, (s.distance() * 200.0 / 14.0).ceil() as usize);
            }
            assert!(set.scenarios.windows(2).all(|w| w[1].start_time > w[0].start_time));
        }
    }
}

#[test]
fn a_pedestrian_on_the_start_moves_or_skips_the_window() {
    // Two walkers along y for 60 s, at x = 0 (upwards) and x = 4 (downwards): the flow is y,
    // across is -x, so even crossing windows start at (4, median y), odd ones at (0, median y).
    let walkers = walker(1, 150, |t| [0.0, 0.25 * t]) + &walker(2, 150, |t| [4.0, 15.0 - 0.25 * t]);
    let median = SceneGeometry::estimate(&parse(&walkers, "walkers", 0.4).unwrap())
        .unwrap()
        .along[1];
    // Someone stands on the even windows' start for the first 12 s (copies of the median
    // leave the median and the across-percentiles as they were).
    let text = walkers + &walker(3, 31, |_| [4.0, median]);
    let data = parse(&text, "standing", 0.4).unwrap();
    let g = SceneGeometry::estimate(&data).unwrap();
    assert!(g.flow[1] > 0.999 && (g.along[1] - median).abs() < 1e-9, "{g:?}");
    let plan = ScenarioPlan {
        windows: 4,
        ..ScenarioPlan::default()
    };
    let set = scenarios(&data, &g, ScenarioKind::Crossing, &plan).unwrap();
    let [w0, w1] = [&set.scenarios[0], &set.scenarios[1]];
    assert!(
        (w0.start[0] - 4.0).abs() < 1e-6 && w1.start[0].abs() < 1e-6,
        "{w0:?} {w1:?}"
    );
    // The module's start-time rule: first + (k + 0.5) / n * (last - duration - first).
    let span = 149.0 * 0.4 - w0.max_steps as f64 * plan.dt;
    let base = |k: usize| (k as f64 + 0.5) / 4.0 * span;
    // Window 0 waits, one frame step at a time, until the stander has gone (after 12 s).
    let moved = w0.start_time - base(0);
    assert!(w0.start_time > 12.0 && w0.start_time <= 12.4 + 1e-9, "{w0:?}");
    assert!((moved / 0.4 - (moved / 0.4).round()).abs() < 1e-9);
    assert_eq!((w1.window, w1.start_time), (1, base(1)));
    let truth = GroundTruth::new(&data);
    assert!(
        set.scenarios
            .iter()
            .all(|s| truth.nearest(s.start_time, s.start) >= 1.0)
    );
    // With nowhere free, every window is skipped and counted.
    let blocked = ScenarioPlan {
        free_radius: 100.0,
        ..plan
    };
    let none = scenarios(&data, &g, ScenarioKind::Crossing, &blocked).unwrap();
    assert_eq!((none.scenarios.len(), none.skipped), (0, 4));
}

#[test]
fn methods_are_retargeted_and_unknown_labels_named() {
    let configs = NamedConfig::presets();
    let pgif = configs[0].config.method("pgif").unwrap();
    let moved = retarget(pgif, [1.0, 2.0], [5.0, -1.0]).unwrap();
    let json = serde_json::to_value(&moved).unwrap();
    let costs = json["costs"].as_array().unwrap();
    assert_eq!(costs[0]["goal"], serde_json::json!([5.0, -1.0]));
    assert_eq!(costs[1]["goal"], serde_json::json!([5.0, -1.0]));
    assert_eq!(costs[2]["path"], serde_json::json!([[1.0, 2.0], [5.0, -1.0]]));
    assert_eq!(costs[3]["kind"], "pgif");
    assert_eq!(costs.len(), pgif.costs.len());
    let err = select(&configs, &labels(&["pgif@paper", "pgif@papr"]))
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("pgif@papr") && err.contains("vanilla@library-default"),
        "{err}"
    );
}

#[test]
fn vanilla_hits_a_recorded_crossing_walker_that_pgif_avoids() {
    let configs = NamedConfig::presets();
    let methods = select(&configs, &labels(&["vanilla@paper", "pgif@paper"])).unwrap();
    let scenario = CROSSING;
    let run = |m: &ReplayMethod<'_>, text: &str| {
        let data = parse(text, "walker", 0.4).unwrap();
        run_replay(
            m,
            &data,
            &scenario,
            perception(),
            0,
            SerialBackend::default(),
            &mut NoFilter,
            &mut [],
        )
        .unwrap()
    };
    // Free run (the walker 50 m away): when does vanilla pass x = 5?
    let free = run(&methods[0], &walker(1, 100, |t| [5.0, 50.0 + t]));
    assert_eq!(free.result.episode.outcome, Outcome::Success);
    let k = free.trajectory.iter().position(|p| p[0] >= 5.0).unwrap();
    let meet = k as f64 * 0.1;
    // A walker at 1.2 m/s along +y that reaches (5, 0) exactly then.
    let text = walker(1, 100, |t| [5.0, 1.2 * (t - meet)]);
    let vanilla = run(&methods[0], &text);
    let pgif = run(&methods[1], &text);
    assert_eq!(
        vanilla.result.episode.outcome,
        Outcome::Collision,
        "{:?}",
        vanilla.result
    );
    assert_eq!(pgif.result.episode.outcome, Outcome::Success, "{:?}", pgif.result);
    assert!(pgif.result.min_clearance > 0.0 && pgif.result.collision.is_none());
    // Vanilla drove into a walker it had seen since the start (the robot step is f32 0.1).
    let hit = vanilla.result.collision.unwrap();
    let t = vanilla.result.episode.steps as f64 * 0.1;
    assert_eq!(hit.pedestrian, 0);
    assert!((hit.seen_for - t).abs() < 1e-6 && hit.robot_speed > 0.2, "{hit:?}");
}
