//! The conservatism study on fixed seeds: a hard scene of the tuning set (seeds 100..199)
//! where published PGIF waits until it times out and the study's best variant reaches the
//! goal without a collision, both from their shipped presets.

use std::path::Path;

use mppi_social::ablation::PerceptionMode;
use mppi_social::benchmark::noise_seed;
use mppi_social::config::BenchmarkConfig;
use mppi_social::driver::{EpisodeResult, Outcome};
use mppi_social::episode::{Recording, run_episode};
use mppi_social::scenario::{Level, generate};

/// The study's best combination (chosen on seeds 100..199).
const BEST: &str = "11-pgif-best.toml";

fn preset(name: &str) -> BenchmarkConfig {
    let path = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples/social-nav/configs/ablation")
        .join(name);
    BenchmarkConfig::load(&path).unwrap()
}

fn run(config: &BenchmarkConfig, level: Level, seed: u32) -> EpisodeResult {
    run_episode(
        config,
        &config.methods[0],
        &generate(level, seed),
        noise_seed(seed, 0),
        mppi::SerialBackend::default(),
        Recording::default(),
    )
    .unwrap()
    .result
}

#[test]
fn published_pgif_times_out_where_the_best_variant_arrives_on_hard_seed_101() {
    let published = run(&preset("04-pgif.toml"), Level::Hard, 101);
    assert_eq!(published.outcome, Outcome::Timeout, "{published:?}");
    assert_eq!(published.weight_scale_mean, 1.0);
    let best_config = preset(BEST);
    let best = run(&best_config, Level::Hard, 101);
    assert_eq!(best.outcome, Outcome::Success, "{best:?}");
    assert!(best.min_distance >= best_config.episode.collision_distance, "{best:?}");
    // It got there by lowering the human weight for part of the way.
    assert!(best.weight_scale_mean < 1.0, "{best:?}");
}

#[test]
fn observed_perception_is_deterministic_and_differs_from_the_oracle() {
    let mut config = preset("04-pgif.toml");
    PerceptionMode::Observed { sigma: 0.1 }.apply(&mut config);
    let (a, b) = (run(&config, Level::Medium, 3), run(&config, Level::Medium, 3));
    assert_eq!((a.outcome, a.steps, a.path_length), (b.outcome, b.steps, b.path_length));
    let oracle = run(&preset("04-pgif.toml"), Level::Medium, 3);
    assert_ne!(a.path_length, oracle.path_length);
}
