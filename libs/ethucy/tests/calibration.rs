//! The replay reads its own world's calibration table and refuses a file without it.

use std::path::PathBuf;

use mppi_ethucy::setup::{ReplayOptions, ReplaySetup};

/// The planner of the `calibrated-cv-0.1` preset (written to `name` in a temporary folder, its
/// replay table left out when `strip_replay`) on one window of biwi_hotel.
fn options(name: &str, strip_replay: bool) -> ReplayOptions {
    let configs = concat!(env!("CARGO_MANIFEST_DIR"), "/../../examples/social-nav/configs/crowds");
    let text = std::fs::read_to_string(format!("{configs}/calibrated-cv-0.1.toml")).unwrap();
    let text = match text.find("[perception.calibration.replay]") {
        Some(at) if strip_replay => text[..at].to_string(),
        _ => text,
    };
    let dir = std::env::temp_dir().join(format!("ethucy-calibration-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path: PathBuf = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let data = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/ethucy/biwi_hotel.txt");
    ReplayOptions {
        windows: 1,
        methods: vec![format!("pgif+adaptive+uncertainty+core@{name}")],
        configs: vec![path],
        ..ReplayOptions::new(vec![data.into()])
    }
}

#[test]
fn an_enabled_file_without_the_replay_table_is_refused_by_name() {
    let err = ReplaySetup::new(options("no-replay-table", true), &mut |_| {}).unwrap_err();
    let text = err.to_string();
    assert!(text.contains("perception.calibration.replay"), "{text}");
    assert!(ReplaySetup::new(options("with-replay-table", false), &mut |_| {}).is_ok());
}
