//! The exit-code convention (docs/contributing.md, "Exit codes") of `social-nav`, `ablation`
//! and `viewer`: 0 for `--help`, 2 for a bad command line (clap's or found after parsing), 1
//! for a run error; every case fails before any episode.

use mppi_harness::exit::run_binary;

const SOCIAL_NAV: &str = env!("CARGO_BIN_EXE_social-nav");
const ABLATION: &str = env!("CARGO_BIN_EXE_ablation");
const VIEWER: &str = env!("CARGO_BIN_EXE_viewer");

/// Runs `binary` with `args`: its exit code and stderr.
fn run(binary: &str, args: &[&str]) -> (Option<i32>, String) {
    let ran = run_binary(binary, args);
    (ran.code, ran.stderr)
}

/// `binary` with `args` exits with `code`, printing `error: ...` that contains `message`.
fn exits(code: i32, binary: &str, args: &[&str], message: &str) {
    let (got, err) = run(binary, args);
    assert_eq!(got, Some(code), "{binary} {args:?}: {err}");
    assert!(
        err.starts_with("error: ") && err.contains(message),
        "{binary} {args:?}: {err}"
    );
}

/// A path that does not exist.
fn missing(name: &str) -> String {
    format!("{}/tests/no-such-{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn help_and_version_exit_0() {
    for binary in [SOCIAL_NAV, ABLATION, VIEWER] {
        assert_eq!(run(binary, &["--help"]).0, Some(0), "{binary}");
    }
    for binary in [SOCIAL_NAV, ABLATION] {
        assert_eq!(run(binary, &["--version"]).0, Some(0), "{binary}");
    }
}

#[test]
fn a_bad_command_line_exits_2() {
    exits(2, SOCIAL_NAV, &["--levels", "nope"], "--levels");
    exits(2, SOCIAL_NAV, &["--seeds", "0"], "--seeds");
    exits(
        2,
        SOCIAL_NAV,
        &["--first-seed", "4294967295", "--seeds", "2"],
        "--first-seed",
    );
    exits(2, SOCIAL_NAV, &["merge"], "<FILES>");
    exits(2, ABLATION, &["--config", "x.toml"], "--config");
    exits(
        2,
        ABLATION,
        &["--levels", "easy,easy"],
        "--levels: `easy` is given twice",
    );
    let presets = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/ablation");
    exits(
        2,
        ABLATION,
        &["--presets", presets, "--rows", "no-such-row", "--no-figures"],
        "no-such-row",
    );
    exits(2, VIEWER, &["recording.json"], "--out");
}

#[test]
fn a_run_error_exits_1() {
    let config = missing("config.toml");
    exits(1, SOCIAL_NAV, &["--config", &config], &config);
    let presets = missing("presets");
    exits(1, ABLATION, &["--presets", &presets, "--no-figures"], &presets);
    let recording = missing("recording.json");
    let page = missing("page.html");
    exits(1, VIEWER, &[&recording, "--out", &page], &recording);
    let shard = missing("shard.toml");
    exits(1, SOCIAL_NAV, &["merge", &shard, "--out", &missing("out")], &shard);
}
