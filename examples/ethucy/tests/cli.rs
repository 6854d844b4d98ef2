//! Replay options: none is silently ignored or duplicated, a config named like a built-in
//! preset must be that preset, the merge reads with a bound, and a summary with no
//! pedestrian ever present says "none" instead of NaN.

use std::path::PathBuf;
use std::process::{Command, Output};

use mppi_ethucy::benchmark::summarize;
use mppi_ethucy::report::replay_table;
use mppi_ethucy::scenarios::ScenarioKind;
use mppi_ethucy::setup::{ReplayOptions, ReplaySetup};
use mppi_social::benchmark::Hooks;
use mppi_social::config::BenchmarkConfig;

const HOTEL: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/biwi_hotel.txt");

/// Runs the binary with `args`; it must fail. Returns stderr.
fn fails(args: &[&str]) -> String {
    let Output { status, stderr, .. } = Command::new(env!("CARGO_BIN_EXE_ethucy")).args(args).output().unwrap();
    let stderr = String::from_utf8_lossy(&stderr).into_owned();
    assert!(!status.success(), "{args:?} succeeded: {stderr}");
    stderr
}

#[test]
fn replay_options_without_replay_are_errors() {
    for option in [&["--shard", "0/2"][..], &["--windows", "3"], &["--filter"]] {
        let err = fails(&[&["--data", HOTEL][..], option].concat());
        assert!(err.contains("--replay"), "{option:?}: {err}");
    }
    // The recordings' options need --record, which itself needs --replay.
    for option in [&["--record-stride", "4"][..], &["--viewer"]] {
        let err = fails(&[&["--data", HOTEL][..], option].concat());
        assert!(err.contains("--record"), "{option:?}: {err}");
    }
}

#[test]
fn replay_options_without_the_option_they_refine_are_errors() {
    let err = fails(&["--replay", "--data", HOTEL, "--record-stride", "4"]);
    assert!(err.contains("--record-stride") && err.contains("--record"), "{err}");
    let err = fails(&["--replay", "--data", HOTEL, "--filter-config", "f.toml"]);
    assert!(err.contains("--filter-config") && err.contains("--filter"), "{err}");
}

#[test]
fn duplicated_list_items_and_zero_strides_are_errors() {
    let replay = ["--replay", "--data", HOTEL, "--windows", "1"];
    let err = fails(&[&replay[..], &["--methods", "vanilla@paper,vanilla@paper"]].concat());
    assert!(
        err.contains("invalid methods = \"vanilla@paper\": given twice"),
        "{err}"
    );
    let err = fails(&[&replay[..], &["--kinds", "along,along"]].concat());
    assert!(err.contains("invalid kinds = \"along\": given twice"), "{err}");
    let err = fails(&["--replay", "--data", HOTEL, HOTEL]);
    assert!(err.contains("invalid data = ") && err.contains("given twice"), "{err}");
    let err = fails(&[&replay[..], &["--record-stride", "0"]].concat());
    assert!(err.contains("--record-stride") && err.contains("zero"), "{err}");
}

#[test]
fn the_merge_reads_shard_files_with_a_bound() {
    let err = fails(&["merge", "/dev/zero"]);
    assert!(err.contains("/dev/zero: larger than the"), "{err}");
}

/// One crossing window of biwi_hotel with vanilla MPPI of `config`.
fn one_window(configs: Vec<PathBuf>, method: &str) -> ReplayOptions {
    ReplayOptions {
        windows: 1,
        kinds: vec![ScenarioKind::Crossing],
        methods: vec![method.into()],
        configs,
        ..ReplayOptions::new(vec![HOTEL.into()])
    }
}

#[test]
fn a_config_named_like_a_preset_must_be_that_preset() {
    let dir = std::env::temp_dir().join(format!("ethucy-stem-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("paper.toml");
    let library_default = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../social-nav/configs/library-default.toml"
    );
    std::fs::copy(library_default, &path).unwrap();
    let Err(e) = ReplaySetup::new(one_window(vec![path.clone()], "vanilla@paper"), &mut |_| {}) else {
        panic!("a differing config named `paper` was accepted");
    };
    assert!(
        e.to_string().contains("its file stem `paper` names a built-in preset"),
        "{e}"
    );
    // The preset's own contents under its name shadow nothing.
    std::fs::write(&path, BenchmarkConfig::paper().to_toml()).unwrap();
    ReplaySetup::new(one_window(vec![path], "vanilla@paper"), &mut |_| {}).unwrap();
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_summary_without_any_pedestrian_says_none_instead_of_nan() {
    let setup = ReplaySetup::new(one_window(Vec::new(), "vanilla@paper"), &mut |_| {}).unwrap();
    let mut records = setup.run(None, 1, Hooks::NONE).unwrap();
    // As if no pedestrian had been present at any step of any episode.
    for r in &mut records {
        r.result.min_clearance = f64::INFINITY;
        r.result.mean_jerk = None;
    }
    let summaries = summarize(&records);
    assert_eq!(summaries[0].min_clearance_mean, None);
    assert_eq!(summaries[0].episodes_without_pedestrians, records.len());
    assert_eq!(summaries[0].mean_jerk_mean, None);
    let table = replay_table(&summaries);
    assert!(!table.contains("NaN") && table.contains("| none |"), "{table}");
    let json = serde_json::to_value(&summaries[0]).unwrap();
    assert!(json["min_clearance_mean"].is_null(), "{json}");
}

/// `hypotheses` predicts three modes per pedestrian: the run says so, runs, and differs from
/// constant velocity alone; off, the run's description has no such key.
#[test]
fn the_hypotheses_predictor_is_named_only_when_on() {
    let plain = ReplaySetup::new(one_window(Vec::new(), "pgif@paper"), &mut |_| {}).unwrap();
    assert!(plain.run_info().get("hypotheses").is_none());
    let modes = ReplaySetup::new(
        ReplayOptions {
            hypotheses: true,
            ..one_window(Vec::new(), "pgif@paper")
        },
        &mut |_| {},
    )
    .unwrap();
    assert_eq!(modes.run_info()["hypotheses"], true);
    let (a, b) = (
        plain.run(None, 1, Hooks::NONE).unwrap(),
        modes.run(None, 1, Hooks::NONE).unwrap(),
    );
    assert_eq!(a.len(), b.len());
    assert!(
        a.iter().zip(&b).any(|(a, b)| a.result != b.result),
        "three modes change the plan"
    );
}

/// A config whose predictor is `hypotheses` switches the replay to the three modes as
/// `--hypotheses` does; selected beside a config that does not, the run is refused by name.
#[test]
fn a_config_naming_the_hypotheses_predictor_switches_it_on() {
    let crowds = concat!(env!("CARGO_MANIFEST_DIR"), "/../social-nav/configs/crowds");
    let modes = PathBuf::from(format!("{crowds}/modes-cv-0.1.toml"));
    let study = PathBuf::from(format!("{crowds}/study-cv-0.1.toml"));
    let method = "pgif+adaptive+uncertainty+core";
    let setup = ReplaySetup::new(
        one_window(vec![modes.clone()], &format!("{method}@modes-cv-0.1")),
        &mut |_| {},
    );
    assert_eq!(setup.unwrap().run_info()["hypotheses"], true);
    let both = ReplayOptions {
        methods: vec![format!("{method}@modes-cv-0.1"), format!("{method}@study-cv-0.1")],
        ..one_window(vec![modes, study], method)
    };
    let err = ReplaySetup::new(both.clone(), &mut |_| {}).unwrap_err().to_string();
    assert!(err.contains("@modes-cv-0.1") && err.contains("hypotheses"), "{err}");
    let all = ReplayOptions {
        hypotheses: true,
        ..both
    };
    assert_eq!(
        ReplaySetup::new(all, &mut |_| {}).unwrap().run_info()["hypotheses"],
        true
    );
}
