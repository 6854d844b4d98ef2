//! Command-line numbers and lists are checked before any work: no wrapping seed arithmetic,
//! no aliased noise seeds, no duplicates, no unknown `--compare` row found after the run.

use std::path::Path;

use mppi_social::ablation::{compared_presets, load_presets};
use mppi_social::backend::BackendKind;
use mppi_social::cli::{MAX_NOISE_SEEDS, RunArgs};
use mppi_social::crowd::PedestrianMode;
use mppi_social::scenario::Level;

fn args() -> RunArgs {
    RunArgs {
        config: None,
        seeds: 2,
        first_seed: 0,
        levels: vec![Level::Easy],
        noise_seeds: 1,
        threads: 1,
        backend: BackendKind::Cpu,
        pedestrians: None,
    }
}

#[test]
fn the_pedestrian_mode_option_sets_the_config() {
    assert!(!args().benchmark_config().unwrap().crowd.is_reactive());
    let reactive = RunArgs {
        pedestrians: Some(PedestrianMode::Reactive),
        ..args()
    };
    assert!(reactive.benchmark_config().unwrap().crowd.is_reactive());
}

fn plan_error(args: RunArgs) -> String {
    args.plan().expect_err("the plan was accepted")
}

#[test]
fn seeds_past_the_largest_are_an_error_not_an_empty_run() {
    let last = RunArgs {
        first_seed: u32::MAX,
        seeds: 1,
        ..args()
    };
    assert!(plan_error(last).contains("--first-seed 4294967295 + --seeds 1"));
    let fits = RunArgs {
        first_seed: u32::MAX - 1,
        seeds: 1,
        ..args()
    };
    assert_eq!(fits.plan().unwrap().seeds, [u32::MAX - 1]);
}

#[test]
fn noise_seeds_that_would_repeat_the_next_scenes_are_rejected() {
    let most = RunArgs {
        noise_seeds: MAX_NOISE_SEEDS,
        ..args()
    };
    assert_eq!(most.plan().unwrap().noise_seeds, 1000);
    let over = RunArgs {
        noise_seeds: MAX_NOISE_SEEDS + 1,
        ..args()
    };
    assert!(plan_error(over).contains("--noise-seeds 1001"));
}

#[test]
fn a_level_given_twice_is_rejected() {
    let twice = RunArgs {
        levels: vec![Level::Easy, Level::Hard, Level::Easy],
        ..args()
    };
    assert_eq!(plan_error(twice), "--levels: `easy` is given twice");
}

#[test]
fn compare_names_are_checked_against_the_presets_before_a_run() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/social-nav/configs/ablation");
    let presets = load_presets(&dir).unwrap();
    let names = |v: &[&str]| v.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    let [(published, _), (variant, _)] =
        compared_presets(&names(&["pgif", "pgif+adaptive+uncertainty+core"]), &presets).unwrap();
    assert_eq!((published, variant), ("pgif", "pgif+adaptive+uncertainty+core"));
    let typo = compared_presets(&names(&["pgif", "pgfi"]), &presets).unwrap_err();
    assert!(typo.contains("`pgfi`"), "{typo}");
    assert!(compared_presets(&names(&["pgif"]), &presets).is_err());
    assert!(compared_presets(&names(&["pgif", "pgif"]), &presets).is_err());
}
