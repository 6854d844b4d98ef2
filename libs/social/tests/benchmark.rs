//! Closed-loop behaviour of the paper benchmark on fixed seeds.

use mppi_social::backend::Backends;
use mppi_social::benchmark::{Hooks, RunPlan, noise_seed, run_benchmark, summarize};
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::Outcome;
use mppi_social::episode::{Recording, run_episode};
use mppi_social::output::episodes_csv;
use mppi_social::scenario::{Level, generate};

/// episodes.csv without its last column (ms per step, a wall-clock measurement).
fn without_timing(csv: &str) -> String {
    csv.lines()
        .map(|l| l.rsplit_once(',').map_or(l, |(head, _)| head))
        .collect::<Vec<_>>()
        .join("\n")
}

#[test]
fn vanilla_collides_where_pgif_reaches_the_goal() {
    let config = BenchmarkConfig::paper();
    let scene = generate(Level::Medium, 0);
    let run = |name: &str| {
        let method = config.method(name).unwrap();
        run_episode(
            &config,
            method,
            &scene,
            noise_seed(0, 0),
            mppi::SerialBackend::default(),
            Recording::default(),
        )
        .unwrap()
        .result
    };
    let (vanilla, pgif) = (run("vanilla"), run("pgif"));
    assert_eq!(vanilla.outcome, Outcome::Collision, "{vanilla:?}");
    assert!(vanilla.min_distance < config.episode.collision_distance);
    assert_eq!(pgif.outcome, Outcome::Success, "{pgif:?}");
    assert!(pgif.min_distance >= config.episode.collision_distance);
}

#[test]
fn summaries_are_consistent_and_runs_repeat_exactly() {
    let config = BenchmarkConfig::paper();
    let plan = RunPlan {
        levels: vec![Level::Easy, Level::Hard],
        seeds: vec![3, 4],
        noise_seeds: 2,
    };
    let first = run_benchmark(&config, &plan, &Backends::Cpu, 2, Hooks::NONE).unwrap();
    let second = run_benchmark(&config, &plan, &Backends::Cpu, 1, Hooks::NONE).unwrap();
    assert_eq!(first.len(), 2 * 2 * 2 * 2);
    assert_eq!(
        without_timing(&episodes_csv(&first)),
        without_timing(&episodes_csv(&second))
    );
    let summaries = summarize(&config, &plan, &first);
    assert_eq!(summaries.len(), 4);
    for s in &summaries {
        assert!(
            (s.stats.success_rate + s.stats.collision_rate + s.stats.timeout_rate - 1.0).abs() < 1e-12,
            "{s:?}"
        );
        assert_eq!(s.stats.episodes, 4);
        let st = &s.stats;
        for ci in [
            st.success_rate_ci95,
            st.collision_rate_ci95,
            st.timeout_rate_ci95.unwrap(),
        ] {
            assert!(0.0 <= ci[0] && ci[0] <= ci[1] && ci[1] <= 1.0, "{ci:?}");
        }
        assert!(s.paper.is_some());
    }
    // The same scene with another noise seed is a different run of the same scene.
    assert!(first.iter().all(|r| r.noise_seed == noise_seed(r.seed, r.repeat)));
}

#[test]
fn a_run_asked_to_stop_runs_no_further_episode_and_fails() {
    use std::sync::atomic::{AtomicUsize, Ordering};
    let config = BenchmarkConfig::paper();
    let plan = RunPlan {
        levels: vec![Level::Easy],
        seeds: vec![0, 1, 2],
        noise_seeds: 1,
    };
    let done = AtomicUsize::new(0);
    let hooks = Hooks {
        done: &|| {
            done.fetch_add(1, Ordering::Relaxed);
        },
        stop: &|| done.load(Ordering::Relaxed) >= 2,
    };
    let err = run_benchmark(&config, &plan, &Backends::Cpu, 1, hooks).unwrap_err();
    assert_eq!(err, mppi_social::driver::EpisodeError::Stopped);
    assert_eq!(
        done.load(Ordering::Relaxed),
        2,
        "one thread: two episodes of six, then the stop"
    );
}
