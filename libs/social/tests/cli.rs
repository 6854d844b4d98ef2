//! Command-line numbers and lists are checked before any work: no wrapping seed arithmetic,
//! no aliased noise seeds, no duplicates, no unknown `--compare` row found after the run.

use std::path::Path;

use mppi_social::ablation::{compared_presets, load_presets};
use mppi_social::cli::{MAX_NOISE_SEEDS, RunArgs, SweepArgs};
use mppi_social::crowd::PedestrianMode;
use mppi_social::scenario::Level;

fn args() -> RunArgs {
    RunArgs {
        seeds: 2,
        levels: vec![Level::Easy],
        sweep: SweepArgs {
            threads: 1,
            ..SweepArgs::default()
        },
        ..RunArgs::default()
    }
}

/// A command line of the options alone.
#[derive(Debug, clap::Parser)]
struct Cli {
    #[command(flatten)]
    run: RunArgs,
}

#[test]
fn the_options_default_is_the_command_lines_and_serde_reads_what_is_given() {
    use clap::Parser;
    assert_eq!(Cli::parse_from(["run"]).run, RunArgs::default());
    let given = Cli::parse_from([
        "run",
        "--seeds",
        "3",
        "--levels",
        "hard",
        "--threads",
        "2",
        "--shard",
        "1/2",
    ])
    .run;
    let json = serde_json::json!({"seeds": 3, "levels": ["hard"], "threads": 2, "shard": "1/2"});
    assert_eq!(serde_json::from_value::<RunArgs>(json).unwrap(), given);
    let round_trip = serde_json::to_value(&given).unwrap();
    assert_eq!(
        (round_trip["shard"].as_str(), round_trip["backend"].as_str()),
        (Some("1/2"), Some("cpu"))
    );
    assert_eq!(serde_json::from_value::<RunArgs>(round_trip).unwrap(), given);
    let bad = serde_json::from_value::<RunArgs>(serde_json::json!({"shard": "2/2"})).unwrap_err();
    assert!(bad.to_string().contains("--shard 2/2"), "{bad}");
}

#[test]
fn the_pedestrian_mode_option_sets_the_config() {
    assert!(!args().benchmark_config().unwrap().crowd.is_reactive());
    let reactive = RunArgs {
        sweep: SweepArgs {
            pedestrians: Some(PedestrianMode::Reactive),
            ..args().sweep
        },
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
